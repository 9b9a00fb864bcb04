"""The food source ``w_o`` and how it moves (the paper's future work: moving targets).

docs/model.md §7. The prey measure the food where it is at each step and their
diffusion estimate tracks it, as in Tu and Sayed's mobile adaptive networks (a slowly
moving source, tracked with the constant step size mu). The kinds' codes follow the
options of ``food.motion.kind``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .obstacles import PATH, PATHS, reach, slide
from .planar import TWO_PI, clip

STATIC, LINEAR, CIRCLE, WAYPOINTS, RANDOM_WALK = range(5)


@njit(cache=True)
def on_path(path, s_at, s):
    """The point at arc length ``s`` along the polyline ``path`` (``s_at`` its arc length
    at each point, from 0), held at its ends."""
    n = path.shape[0]
    if s <= 0.0 or n == 1:
        return path[0, 0], path[0, 1]
    for i in range(1, n):
        if s <= s_at[i]:
            L = s_at[i] - s_at[i - 1]
            f = (s - s_at[i - 1]) / L if L > 0 else 1.0
            return (path[i - 1, 0] + f * (path[i, 0] - path[i - 1, 0]),
                    path[i - 1, 1] + f * (path[i, 1] - path[i - 1, 1]))
    return path[n - 1, 0], path[n - 1, 1]


@njit(cache=True)
def position(kind, x0, y0, vx, vy, cx, cy, radius, period, speed, loop, path, s_at, t):
    """Where a food source moving in closed form is at time ``t`` (every kind but the
    random walk, which is stepped, :func:`random_step`; static and the random walk's start
    at ``(x0, y0)``):

    - linear: ``x0 + v t``;
    - circle: on the circle of ``radius`` about ``c``, counter-clockwise once a
      ``period``, from the bearing of ``x0`` from ``c`` (angle 0 when they coincide);
    - waypoints: along ``path`` (``x0``, the waypoints, and ``x0`` again when
      ``loop``) at ``speed``, round again when ``loop``, else held at the last point.
    """
    if kind == LINEAR:
        return x0 + vx * t, y0 + vy * t
    if kind == CIRCLE:
        dx, dy = x0 - cx, y0 - cy
        phi = (math.atan2(dy, dx) if dx != 0.0 or dy != 0.0 else 0.0) + TWO_PI * t / period
        return cx + radius * math.cos(phi), cy + radius * math.sin(phi)
    if kind == WAYPOINTS:
        L = s_at[s_at.shape[0] - 1]
        s = speed * t
        if loop and L > 0:
            s = np.fmod(s, L)
        return on_path(path, s_at, s)
    return x0, y0


@njit(cache=True)
def random_step(world, fx, fy, sigma, dt, n0, n1, arena, reach, skin):
    """One step of the random walk: ``w_o + sigma sqrt(dt) xi`` (``xi = (n0, n1)``
    standard normals), the step no longer than the obstacle grid's ``reach``, reflected
    back into the arena at its edges and slid along any obstacle it meets (as a
    vehicle, :func:`~baitball.models.obstacles.slide`)."""
    a = sigma * math.sqrt(dt)
    dx, dy = clip(a * n0, a * n1, reach)
    x, y = fx + dx, fy + dy
    # reflection at the edges: the step is far shorter than the arena
    if x > arena:
        x = 2.0 * arena - x
    elif x < -arena:
        x = -2.0 * arena - x
    if y > arena:
        y = 2.0 * arena - y
    elif y < -arena:
        y = -2.0 * arena - y
    return slide(world, fx, fy, x, y, skin)


@njit(cache=True)
def moved(p, world, fx, fy, t, n0, n1):
    """The food at time ``t`` (the end of a step), from where it was, ``(fx, fy)``, by its
    kind (``p``: the configuration's record; ``n0, n1``: the random walk's normals)."""
    kind = p.food_motion_kind
    if kind == STATIC:
        return fx, fy
    if kind == RANDOM_WALK:
        return random_step(world, fx, fy, p.food_motion_sigma, p.sim_dt, n0, n1,
                           p.sim_arena, reach(p.world_r_avoid, p.sim_dt,
                                           max(p.prey_v_max, p.predators_v_max),
                                           p.world_skin), p.world_skin)
    return position(kind, p.food_position_0, p.food_position_1, p.food_motion_velocity_0,
                    p.food_motion_velocity_1, p.food_motion_center_0,
                    p.food_motion_center_1, p.food_motion_radius, p.food_motion_period,
                    p.food_motion_speed, p.food_motion_loop != 0, world[PATH], world[PATHS],
                    t)
