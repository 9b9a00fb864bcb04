"""Planar geometry on arrays with any leading shape; vectors live on the last axis.

Every function is NaN-free by construction: ``unit(0) = 0`` as MODEL.md requires.
"""

from __future__ import annotations

import numpy as np


def norm(z: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis."""
    return np.sqrt(z[..., 0] * z[..., 0] + z[..., 1] * z[..., 1])


def unit(z: np.ndarray) -> np.ndarray:
    """``u(z) = z / ||z||`` with ``u(0) = 0``."""
    n = norm(z)[..., None]
    return np.divide(z, n, out=np.zeros_like(z), where=n > 0)


def perp(z: np.ndarray) -> np.ndarray:
    """``z^perp = [-z_y, z_x]``: ``z`` turned by +90 degrees."""
    return np.stack((-z[..., 1], z[..., 0]), axis=-1)


def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Scalar cross product ``a_x b_y - a_y b_x`` (positive when b is left of a)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Dot product over the last axis."""
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def saturate_unit(z: np.ndarray, s: float = 1.0) -> np.ndarray:
    """``h(z) = z`` if ``||z|| <= s``, else ``s u(z)`` (Tu & Sayed's attraction)."""
    n = norm(z)[..., None]
    scale = np.divide(s, n, out=np.ones_like(n), where=n > s)
    return z * scale


def clip_norm(v: np.ndarray, v_max: float | np.ndarray) -> np.ndarray:
    """Scale ``v`` down to norm ``v_max`` where it is longer."""
    n = norm(v)
    vm = np.broadcast_to(v_max, n.shape)
    scale = np.divide(vm, n, out=np.ones_like(n), where=n > vm)
    return v * scale[..., None]


def differences(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All pairwise differences ``d[..., i, j] = b_j - a_i`` and their norms.

    ``a`` has shape (..., Na, 2), ``b`` (..., Nb, 2); the result (..., Na, Nb, 2).
    """
    d = b[..., None, :, :] - a[..., :, None, :]
    return d, norm(d)


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray, q1: np.ndarray) -> np.ndarray:
    """Least distance between two points moving linearly from p0 to p1 and q0 to q1.

    Both move over the same interval, so this is the least norm of the relative
    position ``d(s) = d0 + s (d1 - d0)``, ``d = q - p``, over ``s`` in [0, 1]: a fast
    pass cannot jump over a prey between two samples (MODEL.md §4.7).
    """
    d0 = q0 - p0
    dd = (q1 - p1) - d0
    a = dot(dd, dd)
    s = np.clip(np.divide(-dot(d0, dd), a, out=np.zeros_like(a), where=a > 0), 0.0, 1.0)
    return norm(d0 + s[..., None] * dd)


def grid_positions(count: int, center: tuple[float, float], spacing: float,
                   cols: int | None = None) -> np.ndarray:
    """``count`` points on a centred grid of ``cols`` columns (default ceil(sqrt(count))).

    A grid with fewer points than columns shrinks to one row, so it stays centred.
    """
    cols = min(cols or int(np.ceil(np.sqrt(count))), count)
    rows = int(np.ceil(count / cols))
    i = np.arange(count)
    gx = (i % cols) - (cols - 1) / 2.0
    gy = (i // cols) - (rows - 1) / 2.0
    return np.stack((center[0] + spacing * gx, center[1] + spacing * gy), axis=-1)
