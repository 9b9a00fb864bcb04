"""Scalar 2-D helpers of the behaviours (compiled; plain Python under NUMBA_DISABLE_JIT).

MODEL.md's notation: ``u(z) = z/||z||`` with ``u(0) = 0``, ``z^perp = [-z_y, z_x]``.
Each helper is written to give numpy's result bit for bit (``np.remainder``, ``np.sinc``,
``np.sign``), so the model does not depend on which of the two computes it.
"""

from __future__ import annotations

import math

import numpy as np

from numba import njit

PI = math.pi
TWO_PI = 2.0 * math.pi
#: Tolerance of the model's time comparisons [s]
TINY = 1e-9


@njit(cache=True)
def remainder(a, b):
    """``np.remainder(a, b)`` (numpy's ``npy_divmod``)."""
    mod = np.fmod(a, b)
    if mod != 0.0:
        if (b < 0) != (mod < 0):
            mod += b
    else:
        mod = math.copysign(0.0, b)
    return mod


@njit(cache=True)
def wrap(a):
    """Angle ``a`` wrapped to ``[-pi, pi)``; angles in range are returned unchanged
    (``(a + pi) - pi`` rounds, so a held heading would drift by an ulp a step)."""
    if a >= -PI and a < PI:
        return a
    w = remainder(a + PI, TWO_PI) - PI
    if w >= PI:
        w = w - TWO_PI
    return w


@njit(cache=True)
def sinc(x):
    """``sin(x)/x`` with ``sinc(0) = 1``, as ``np.sinc(x / pi)`` computes it."""
    t = x / PI
    if t == 0.0:
        t = 1.0e-20
    y = PI * t
    return math.sin(y) / y


@njit(cache=True)
def norm(x, y):
    """``||(x, y)||``."""
    return math.sqrt(x * x + y * y)


@njit(cache=True)
def unit(x, y):
    """``u(z)``, with ``u(0) = 0``."""
    n = math.sqrt(x * x + y * y)
    if n > 0:
        return x / n, y / n
    return 0.0, 0.0


@njit(cache=True)
def clip(x, y, v_max):
    """``z`` scaled down to norm ``v_max`` when longer."""
    n = math.sqrt(x * x + y * y)
    s = v_max / n if n > v_max else 1.0
    return x * s, y * s


#: Relative slack of :func:`clip_command`
COMMAND_SLACK = 1e-9


@njit(cache=True)
def clip_command(x, y, v_max):
    """An external command ``z`` (a policy's, a user's) held to ``v_max``: :func:`clip`
    beyond a relative ``COMMAND_SLACK``, so that a command the model itself clipped
    passes unchanged whatever its rounding."""
    n = math.sqrt(x * x + y * y)
    if n > v_max * (1.0 + COMMAND_SLACK):
        return x * (v_max / n), y * (v_max / n)
    return x, y


@njit(cache=True)
def saturate_unit(x, y):
    """``h(z)``: ``z`` when ``||z|| <= 1``, else ``u(z)`` (a saturated approach)."""
    n = math.sqrt(x * x + y * y)
    s = 1.0 / n if n > 1.0 else 1.0
    return x * s, y * s


@njit(cache=True)
def sign(v):
    """``np.sign``: +-1, 0.0 for either zero, NaN for NaN."""
    if v > 0:
        return 1.0
    if v < 0:
        return -1.0
    if v == 0:
        return 0.0
    return v


@njit(cache=True)
def tie_direction(k, l):
    """Stand-in for ``u(x_l - x_k)`` of coincident agents ``k != l``: antisymmetric, at
    golden-angle steps over the pairs, so a stack of agents spreads in the plane."""
    ang = 2.399963229728653 * (k + l)
    side = 1.0 if l > k else -1.0
    return side * math.cos(ang), side * math.sin(ang)


@njit(cache=True)
def segment_distance(p0x, p0y, p1x, p1y, q0x, q0y, q1x, q1y):
    """Least distance between two points moving linearly from ``p0, q0`` to ``p1, q1``
    over the same interval (the distance of the relative motion's segment to 0)."""
    d0x, d0y = q0x - p0x, q0y - p0y
    ddx, ddy = (q1x - p1x) - d0x, (q1y - p1y) - d0y
    a = ddx * ddx + ddy * ddy
    s = -(d0x * ddx + d0y * ddy) / a if a > 0 else 0.0
    s = min(max(s, 0.0), 1.0)
    ex, ey = d0x + s * ddx, d0y + s * ddy
    return math.sqrt(ex * ex + ey * ey)


@njit(cache=True, inline="always")
def find(a, lo, hi, v):
    """Position of ``v`` in the ascending ``a[lo:hi]``, -1 if absent: a bisection written
    out, because numba's ``searchsorted`` costs a quarter second of compile time; inlined,
    so that its callers stay leaves (:mod:`baitball.models`: reference counts)."""
    end = hi
    while lo < hi:
        mid = (lo + hi) // 2
        if a[mid] < v:
            lo = mid + 1
        else:
            hi = mid
    return lo if lo < end and a[lo] == v else -1


@njit(cache=True, inline="always")
def sort_small(a):
    """Sort the 1-D array ``a`` in place, ascending: insertion sort (quick on the short,
    nearly sorted lists of neighbours), heapsort beyond 64 items. Written out because
    numba's ``np.sort`` and slice assignment cost two seconds of compile time."""
    n = a.shape[0]
    if n > 64:
        _heapsort(a)
        return
    for i in range(1, n):
        v = a[i]
        j = i - 1
        while j >= 0 and a[j] > v:
            a[j + 1] = a[j]
            j -= 1
        a[j + 1] = v


@njit(cache=True)
def _heapsort(a):
    # heapify, then pop the largest to the end, with one sift-down loop for both
    start, end = a.shape[0] // 2, a.shape[0]
    while end > 1:
        if start > 0:
            start -= 1
        else:
            end -= 1
            a[0], a[end] = a[end], a[0]
        i = start
        while 2 * i + 1 < end:
            c = 2 * i + 1
            if c + 1 < end and a[c + 1] > a[c]:
                c += 1
            if a[i] >= a[c]:
                break
            a[i], a[c] = a[c], a[i]
            i = c
