"""Planar geometry on arrays with any leading shape, for the layers above the model
(start grids, metrics, observations); vectors live on the last axis. The model's own
scalar helpers are :mod:`baitball.models.planar`.
"""

from __future__ import annotations

import math

import numpy as np


def norm(z: np.ndarray) -> np.ndarray:
    """Euclidean norm over the last axis."""
    return np.sqrt(z[..., 0] * z[..., 0] + z[..., 1] * z[..., 1])


def differences(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """All pairwise differences ``d[..., i, j] = b_j - a_i`` and their norms.

    ``a`` has shape (..., Na, 2), ``b`` (..., Nb, 2); the result (..., Na, Nb, 2).
    """
    d = b[..., None, :, :] - a[..., :, None, :]
    return d, norm(d)


def grid_shape(count: int, cols: int | None = None) -> tuple[int, int]:
    """Columns and rows of :func:`grid_positions`' grid of ``count`` points."""
    cols = min(cols or math.ceil(math.sqrt(count)), count)
    return cols, math.ceil(count / cols)


def grid_corner(count: int, center: tuple[float, float], spacing: float,
                cols: int | None = None) -> tuple[float, float]:
    """The point of :func:`grid_positions`' grid farthest out along each axis (a corner
    of its box), without making the grid (a team of millions is refused for its memory,
    not by the start check)."""
    cols, rows = grid_shape(count, cols)
    hx, hy = spacing * (cols - 1) / 2.0, spacing * (rows - 1) / 2.0
    return center[0] + math.copysign(hx, center[0]), center[1] + math.copysign(hy, center[1])


def grid_positions(count: int, center: tuple[float, float], spacing: float,
                   cols: int | None = None) -> np.ndarray:
    """``count`` points on a centred grid of ``cols`` columns (default ceil(sqrt(count))).

    A grid with fewer points than columns shrinks to one row, so it stays centred.
    """
    cols, rows = grid_shape(count, cols)
    i = np.arange(count)
    gx = (i % cols) - (cols - 1) / 2.0
    gy = (i // cols) - (rows - 1) / 2.0
    return np.stack((center[0] + spacing * gx, center[1] + spacing * gy), axis=-1)
