"""numpy's ``PCG64`` + ``Generator.standard_normal``, compiled, as arrays (numba).

The kernels draw every episode's noise inside their loops, on the worker threads, from a ``(B, 4)`` array of generator states instead of B ``Generator`` objects:
a Python call per episode per step cost more than the step itself at large batches.
The numbers are numpy's bit for bit: the same 128-bit LCG and XSL-RR output as numpy's
``PCG64``, ``next_double`` as numpy's, and numpy's 256-step ziggurat for the normals
(its tables, as numba ships them). ``tests/engine/test_streams.py`` compares against
numpy. numba's own support for ``numpy.random.Generator`` serves a batch worse
(docs/performance.md, ``benchmarks/generator_vs_streams.py``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numba.np.random._constants import (fi_double, ki_double, wi_double, ziggurat_nor_inv_r,
                                        ziggurat_nor_r)

_U = np.uint64
_M_HI, _M_LO = _U(0x2360ED051FC65DA4), _U(0x4385DF649FCCF645)  # PCG_DEFAULT_MULTIPLIER_128
_MASK32, _MASK52, _MASK = _U(0xFFFFFFFF), _U(0x000FFFFFFFFFFFFF), _U(0xFFFFFFFFFFFFFFFF)
_S1, _S8, _S11, _S32, _S58, _S63 = _U(1), _U(8), _U(11), _U(32), _U(58), _U(63)
_KI = ki_double.astype(np.uint64)
_WI, _FI = wi_double.astype(np.float64), fi_double.astype(np.float64)
_NOR_R, _NOR_INV_R = float(ziggurat_nor_r), float(ziggurat_nor_inv_r)
_2_53 = 1.0 / 9007199254740992.0


def states(generators) -> np.ndarray:
    """``(B, 4)`` uint64 ``(state_hi, state_lo, inc_hi, inc_lo)`` of PCG64 generators."""
    out = np.empty((len(generators), 4), dtype=np.uint64)
    for b, g in enumerate(generators):
        s = g.bit_generator.state
        if s["bit_generator"] != "PCG64":
            raise ValueError(f"generator {b}: compiled backends need PCG64, "
                             f"not {s['bit_generator']}")
        st, inc = s["state"]["state"], s["state"]["inc"]
        out[b] = (st >> 64, st & 0xFFFFFFFFFFFFFFFF, inc >> 64, inc & 0xFFFFFFFFFFFFFFFF)
    return out


def generator(row: np.ndarray) -> np.random.Generator:
    """A numpy Generator at the state ``row`` (the inverse of :func:`states`)."""
    bg = np.random.PCG64()
    hi, lo, ihi, ilo = (int(v) for v in row)
    bg.state = {"bit_generator": "PCG64", "state": {"state": hi << 64 | lo,
                                                    "inc": ihi << 64 | ilo},
                "has_uint32": 0, "uinteger": 0}
    return np.random.Generator(bg)


@njit(cache=True, nogil=True)
def _mulhi(a, b):
    # high 64 bits of the 128-bit product a * b
    a_lo, a_hi = a & _MASK32, a >> _S32
    b_lo, b_hi = b & _MASK32, b >> _S32
    lo_lo, hi_lo = a_lo * b_lo, a_hi * b_lo
    cross = (lo_lo >> _S32) + (hi_lo & _MASK32) + a_lo * b_hi
    return (hi_lo >> _S32) + (cross >> _S32) + a_hi * b_hi


@njit(cache=True, nogil=True, inline="always")
def _next(hi, lo, ihi, ilo):
    # numpy's pcg64 next_uint64: state = state * MULT + inc (mod 2^128), XSL-RR output
    n_lo = lo * _M_LO
    n_hi = _mulhi(lo, _M_LO) + hi * _M_LO + lo * _M_HI
    lo = n_lo + ilo
    hi = n_hi + ihi + (_S1 if lo < n_lo else _U(0))
    x = hi ^ lo
    rot = hi >> _S58
    return (x >> rot) | (x << ((_U(64) - rot) & _S63)), hi, lo


@njit(cache=True, nogil=True, inline="always")
def _double(hi, lo, ihi, ilo):
    r, hi, lo = _next(hi, lo, ihi, ilo)
    return float(r >> _S11) * _2_53, hi, lo


@njit(cache=True, nogil=True)
def _normal(hi, lo, ihi, ilo):
    # numpy's random_standard_normal (256-step ziggurat)
    while True:
        r, hi, lo = _next(hi, lo, ihi, ilo)
        idx = r & _U(0xFF)
        r >>= _S8
        rabs = (r >> _S1) & _MASK52
        x = float(rabs) * _WI[idx]
        if r & _S1:
            x = -x
        if rabs < _KI[idx]:
            return x, hi, lo
        if idx == 0:
            while True:
                u, hi, lo = _double(hi, lo, ihi, ilo)
                xx = -_NOR_INV_R * math.log1p(-u)
                u, hi, lo = _double(hi, lo, ihi, ilo)
                yy = -math.log1p(-u)
                if yy + yy > xx * xx:
                    return (-(_NOR_R + xx) if (rabs >> _S8) & _S1 else _NOR_R + xx), hi, lo
        else:
            u, hi, lo = _double(hi, lo, ihi, ilo)
            if (_FI[idx - 1] - _FI[idx]) * u + _FI[idx] < math.exp(-0.5 * x * x):
                return x, hi, lo


@njit(cache=True, nogil=True)
def fill(s, b, out, start, n):
    """``out[start:start + n]`` = the next ``n`` standard normals of stream ``b``.

    The same numbers as ``Generator.standard_normal(n)`` of the generator whose state
    row ``b`` of ``s`` holds; the row is advanced.
    """
    hi, lo, ihi, ilo = s[b, 0], s[b, 1], s[b, 2], s[b, 3]
    for i in range(start, start + n):
        out[i], hi, lo = _normal(hi, lo, ihi, ilo)
    s[b, 0], s[b, 1] = hi, lo


@njit(cache=True, nogil=True)
def fill_rows(s, out):
    """Row ``b`` of ``out`` (B, n) from stream ``b``: ``Engine.normals`` compiled."""
    for b in range(out.shape[0]):
        fill(s, b, out[b], 0, out.shape[1])
