"""The world as the figures and the animation draw it: the obstacles and the food.

Obstacles are the configuration's (:func:`baitball.world.obstacles`), drawn filled in
``style.OBSTACLE_COLOR`` beneath the trails and the vehicles. The food's position at
each frame is the trajectory's ``food_pos`` when it has one, else the constant ``food``.
"""

from __future__ import annotations

from typing import Iterable

import numpy as np
from matplotlib.patches import Circle, Patch, Polygon

from ..parameters import CircleObstacle
from .style import OBSTACLE_COLOR, OBSTACLE_EDGE

__all__ = ["obstacle_patches", "obstacle_handle", "food_positions", "food_moves"]

#: Drawn beneath every other artist of the arena (lines are at 2, patches at 1)
OBSTACLE_ZORDER = 0.5


def obstacle_patches(obstacles: Iterable) -> list[Patch]:
    """New matplotlib patches of the obstacles, one each, in order.

    Parameters
    ----------
    obstacles : iterable of CircleObstacle or PolygonObstacle
        As :func:`baitball.world.obstacles` returns them.

    Returns
    -------
    list of Patch
        A :class:`~matplotlib.patches.Circle` per disc, a closed
        :class:`~matplotlib.patches.Polygon` per polygon, filled in the obstacle colour;
        fresh on every call (a patch belongs to one axes).
    """
    style = dict(fc=OBSTACLE_COLOR, ec=OBSTACLE_EDGE, lw=0.6, zorder=OBSTACLE_ZORDER)
    return [Circle(ob.center, ob.radius, **style) if isinstance(ob, CircleObstacle)
            else Polygon(np.asarray(ob.points, dtype=float), closed=True, **style)
            for ob in obstacles]


def obstacle_handle() -> Patch:
    """The legend entry of the obstacles."""
    return Patch(fc=OBSTACLE_COLOR, ec=OBSTACLE_EDGE, lw=0.6, label="obstacle")


def food_positions(traj: dict) -> np.ndarray:
    """The food's position at every frame, ``(T, 2)``: ``food_pos`` when recorded, else
    ``food`` repeated (a read-only view)."""
    T = len(traj["t"])
    if "food_pos" in traj:
        return np.asarray(traj["food_pos"], dtype=float).reshape(T, 2)
    return np.broadcast_to(np.ravel(traj["food"]).astype(float), (T, 2))


def food_moves(traj: dict) -> bool:
    """Does the food move during the run (``food_pos`` not constant)?"""
    fp = food_positions(traj)
    return bool(len(fp)) and bool((fp != fp[0]).any())
