"""What a learner sees: one flat vector per agent, and the global state.

Every learner's observation has the same length ``D`` and layout (so one policy can
serve a whole team, or every agent):

==============  =========================  ==============================================
block           size                       content
==============  =========================  ==============================================
self            8                          ``x, y, cos theta, sin theta, v_x, v_y,
                                           t / t_max, is_predator``
prey            5 ``k_prey``               the ``k_prey`` nearest other active prey within
                                           range, nearest first: ``dx, dy, dv_x, dv_y,
                                           present``; zeros (present 0) pad the block
predators       5 ``k_predators``          the same for the other predators
estimates       7                          the agent's own estimates (below)
obstacles       4 ``k_obstacles``          the ``k_obstacles`` nearest obstacle surfaces
                                           within range, nearest first: ``dx, dy,
                                           distance, present``; zeros (present 0) pad
==============  =========================  ==============================================

Positions and velocities are true (noise-free) values relative to the observer:
``dx = x_j - x_i``, ``dv = v_j - v_i`` with ``v`` the velocity achieved over the last
step. The estimates are the model's own, noisy ones, after this step's sensing
(MODEL.md §4-5):

- prey: ``w_k - x_k`` (food estimate, §4.2), ``v^g_k`` (school velocity, §4.3), the
  position of the nearest predator the prey knows of (own detection or a one-hop alarm,
  §4.6) relative to it, and a flag (1 when it knows of one);
- predator: ``x^g_l - x^p`` (centre of gravity, §5.2), ``w_l - x^p`` and ``v_w`` (node
  of interest and its velocity, §5.3, zeros when it has no target), and a flag (1 when
  it has a target).

Range: by default each pair of groups uses the model's own radius: a prey sees prey
within ``prey.r_c`` and predators within ``prey.r_d``; a predator sees prey within
``predators.r_sense`` and predators within ``predators.r_comm``. ``radius`` replaces all
four. Escaped and dead prey are never seen, nor, when obstacles block sight
(``world.occlusion``), a vehicle behind one (:func:`hide_unseen`).

Obstacles (:mod:`baitball.world`): ``(dx, dy)`` is the vector from the agent to the
nearest point of the obstacle's surface and ``distance`` the signed distance to it
(negative inside), both in metres; a prey senses the surfaces within ``prey.r_d``, a
predator those within ``predators.r_sense`` (``radius`` replaces both). ``k_obstacles``
None (the default) lists :data:`K_OBSTACLES` when the world has obstacles and none
otherwise, so the layout of an obstacle-free world is unchanged (:meth:`ObsSpec.for_world`).

The global state appends, per obstacle in the order of :func:`baitball.world.obstacles`,
a bounding disc and its fill (:func:`obstacle_state`).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit

from ..models.events import in_play
from .. import world as world_mod
from ..parameters import MAX_MAGNITUDE, CircleObstacle, Config
from ..errors import short
from ..geometry import norm
from ..engine.state import State, alarm_table
from ..models.obstacles import BOX, blocked, count, surface

SELF = ("x", "y", "cos_theta", "sin_theta", "vx", "vy", "t_frac", "is_predator")
NEIGHBOUR = ("dx", "dy", "dvx", "dvy", "present")
ESTIMATES = {
    "prey": ("food_dx", "food_dy", "school_vx", "school_vy", "threat_dx", "threat_dy",
             "threat_known"),
    "predator": ("cog_dx", "cog_dy", "target_dx", "target_dy", "target_vx", "target_vy",
                 "has_target"),
}
OBSTACLE = ("dx", "dy", "distance", "present")
#: Obstacle surfaces listed by default when the world has obstacles
K_OBSTACLES = 3
#: Most neighbours or obstacle surfaces an observation lists (each group): an
#: observation of more is padding, and its arrays would take the memory of the machine
MAX_NEIGHBOURS = 1024
STATE_PER_VEHICLE = ("x", "y", "cos_theta", "sin_theta", "vx", "vy", "in_play")
STATE_PER_OBSTACLE = ("cx", "cy", "radius", "fill")
_TINY = 1e-9


@dataclass(frozen=True)
class ObsSpec:
    """Observation options.

    Attributes
    ----------
    k_prey, k_predators : int
        Number of nearest prey / predators listed (padded and masked).
    radius : float or None
        One sensing range for every pair of groups and for the obstacles; None: the
        model's radii.
    k_obstacles : int or None
        Number of nearest obstacle surfaces listed (padded and masked); None: resolved
        by :meth:`for_world` (``K_OBSTACLES`` with obstacles, 0 without). An unresolved
        spec lays out no obstacle block.
    """

    k_prey: int = 4
    k_predators: int = 3
    radius: float | None = None
    k_obstacles: int | None = None

    def __post_init__(self):
        for name in ("k_prey", "k_predators", "k_obstacles"):
            k = getattr(self, name)
            if k is None and name == "k_obstacles":
                continue
            if isinstance(k, bool) or not isinstance(k, (int, np.integer)) \
                    or not 0 <= k <= MAX_NEIGHBOURS:
                raise ValueError(f"{name}: must be an integer within 0..{MAX_NEIGHBOURS}, "
                                 f"got {short(k)}")
        r = self.radius
        if r is not None and (isinstance(r, (bool, np.bool_))
                              or not isinstance(r, (int, float, np.integer, np.floating))
                              or not (np.isfinite(r) and 0 < r <= MAX_MAGNITUDE)):
            raise ValueError(f"obs_radius: must be a number within (0, {MAX_MAGNITUDE:g}], "
                             f"got {short(r)}")

    def for_world(self, cfg: Config) -> "ObsSpec":
        """This spec with ``k_obstacles`` resolved for the world of ``cfg``: an explicit
        value is kept; None lists ``K_OBSTACLES`` surfaces when the world has obstacles
        and none otherwise (the obstacle-free layout stays as it was)."""
        if self.k_obstacles is not None:
            return self
        return replace(self, k_obstacles=K_OBSTACLES if world_mod.obstacles(cfg) else 0)

    @property
    def dim(self) -> int:
        """Length ``D`` of one observation."""
        return self.layout()["obstacles"].stop

    def layout(self) -> dict[str, slice]:
        """Slices of the blocks ``self``, ``prey``, ``predators``, ``estimates``,
        ``obstacles`` (empty when ``k_obstacles`` is 0 or None)."""
        a = len(SELF)
        b = a + len(NEIGHBOUR) * self.k_prey
        c = b + len(NEIGHBOUR) * self.k_predators
        d = c + len(ESTIMATES["prey"])
        return {"self": slice(0, a), "prey": slice(a, b), "predators": slice(b, c),
                "estimates": slice(c, d),
                "obstacles": slice(d, d + len(OBSTACLE) * (self.k_obstacles or 0))}

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high) of one observation: flags in [0, 1], unit vectors in [-1, 1]."""
        low = np.full(self.dim, -np.inf, dtype=np.float32)
        high = np.full(self.dim, np.inf, dtype=np.float32)
        lay = self.layout()
        s = lay["self"].start
        low[s + 2:s + 4], high[s + 2:s + 4] = -1.0, 1.0          # cos, sin
        low[s + 6:s + 8], high[s + 6:s + 8] = 0.0, 1.0           # t_frac, is_predator
        for block in ("prey", "predators"):
            present = np.arange(lay[block].start + 4, lay[block].stop, len(NEIGHBOUR))
            low[present], high[present] = 0.0, 1.0
        low[lay["estimates"].stop - 1], high[lay["estimates"].stop - 1] = 0.0, 1.0
        present = np.arange(lay["obstacles"].start + 3, lay["obstacles"].stop, len(OBSTACLE))
        low[present], high[present] = 0.0, 1.0
        return low, high

    def radii(self, cfg: Config) -> np.ndarray:
        """(2, 2) ranges ``r[observer group, observed group]``, 0 = prey, 1 = predators."""
        if self.radius is not None:
            return np.full((2, 2), float(self.radius))
        pr, pd = cfg.prey, cfg.predators
        return np.array([[pr.r_c, pr.r_d], [pd.r_sense, pd.r_comm]], dtype=float)

    def obstacle_radii(self, cfg: Config) -> np.ndarray:
        """(2,) ranges at which prey and predators sense obstacle surfaces: the
        group's own sight (``prey.r_d``, ``predators.r_sense``), or ``radius``."""
        r = self.radii(cfg)
        return np.array([r[0, 1], r[1, 0]])


@njit(cache=True)
def nearest_surfaces(world, pos, r, out):
    """The ``k`` nearest obstacle surfaces within range of each point, nearest first.

    Parameters
    ----------
    world : tuple
        The world's arrays (:func:`baitball.world.arrays`).
    pos : (n, 2) float array
        The points.
    r : (n,) float array
        Each point's range: a surface counts when its signed distance is at most ``r``.
    out : (n, k, 4) float array, zeroed
        Filled in place: row ``j`` of point ``i`` is ``dx, dy, distance, 1`` for its
        ``j``-th nearest surface, ``(dx, dy)`` the vector to the surface's nearest point
        (:func:`baitball.models.obstacles.surface`); rows beyond those found stay zero.

    Notes
    -----
    An obstacle whose bounding box lies beyond the range, or beyond the ``k``-th surface
    found so far, is skipped (the box is never farther than the obstacle). Equal
    distances keep the lower obstacle index first.
    """
    n, k = out.shape[0], out.shape[1]
    O = count(world)
    if k == 0 or O == 0:
        return
    box = world[BOX]
    for i in range(n):
        px, py = pos[i, 0], pos[i, 1]
        m = 0
        for o in range(O):
            lim = r[i] if m < k else min(r[i], out[i, k - 1, 2])
            gx = max(box[o, 0] - px, 0.0, px - box[o, 2])
            gy = max(box[o, 1] - py, 0.0, py - box[o, 3])
            if math.sqrt(gx * gx + gy * gy) > lim:
                continue
            d, nx, ny = surface(world, o, px, py)
            if d > r[i] or (m == k and d >= out[i, k - 1, 2]):
                continue
            j = min(m, k - 1)
            while j > 0 and out[i, j - 1, 2] > d:
                out[i, j, :] = out[i, j - 1, :]
                j -= 1
            out[i, j, 0], out[i, j, 1], out[i, j, 2], out[i, j, 3] = -d * nx, -d * ny, d, 1.0
            m = min(m + 1, k)


@njit(cache=True)
def hide_unseen(world, pos, vehicles, ok):
    """Clear ``ok[b, a, j]`` where an obstacle cuts the line of sight from vehicle
    ``vehicles[a]`` to vehicle ``j`` of episode ``b``: the pairs the model's neighbour
    lists leave out (:func:`baitball.models.obstacles.blocked`, each pair tested from
    its lower vehicle index, as the step tests it, so both ends agree)."""
    B, A, M = ok.shape
    for b in range(B):
        for a in range(A):
            i = vehicles[a]
            for j in range(M):
                if ok[b, a, j]:
                    lo, hi = (i, j) if i < j else (j, i)
                    if blocked(world, pos[b, lo, 0], pos[b, lo, 1], pos[b, hi, 0],
                               pos[b, hi, 1]):
                        ok[b, a, j] = False


def obstacle_block(cfg: Config, pos: np.ndarray, r, k: int) -> np.ndarray:
    """The obstacle block of any batch of points (:func:`nearest_surfaces`).

    Parameters
    ----------
    cfg : Config
        The world's configuration.
    pos : (..., 2) array
        The points (agents' positions) [m].
    r : float or array
        Ranges [m], broadcast to ``pos.shape[:-1]``.
    k : int
        Surfaces listed per point.

    Returns
    -------
    (..., 4 k) float64 array
        ``dx, dy, distance, present`` of each surface, nearest first, zero padded.
    """
    lead = pos.shape[:-1]
    flat = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
    out = np.zeros((flat.shape[0], k, len(OBSTACLE)))
    if k == 0:
        return out.reshape(lead + (0,))
    nearest_surfaces(world_mod.arrays(cfg), flat,
                     np.ascontiguousarray(np.broadcast_to(r, lead), dtype=float).ravel(), out)
    return out.reshape(lead + (k * len(OBSTACLE),))


def _nearest(d, ok, rel, relv, k):
    """The ``k`` nearest admissible vehicles: (B, A, k, 5) blocks, zero padded."""
    B, A, n = d.shape
    out = np.zeros((B, A, k, len(NEIGHBOUR)))
    m = min(k, n)
    if m == 0:
        return out.reshape(B, A, -1)
    dd = np.where(ok, d, np.inf)
    order = np.argsort(dd, axis=-1, kind="stable")[..., :m]
    present = np.isfinite(np.take_along_axis(dd, order, axis=-1))
    take = lambda z: np.take_along_axis(z, order[..., None], axis=2)
    block = np.concatenate([take(rel), take(relv), np.ones((B, A, m, 1))], axis=-1)
    out[:, :, :m] = np.where(present[..., None], block, 0.0)
    return out.reshape(B, A, -1)


def estimates(st: State, memory: dict) -> np.ndarray:
    """(B, M, 7) estimate block of every vehicle (prey first, then predators)."""
    N = st.n_prey
    x, xp = st.pos[:, :N], st.pos[:, N:]
    pos, ttl = alarm_table(memory["alarm_key"], memory["alarm_pos"], memory["alarm_ttl"], N,
                           xp.shape[1])
    known = ttl > _TINY                                                  # (B, N, P)
    threat = pos - x[:, :, None]                                         # (B, N, P, 2)
    near = np.argmin(np.where(known, norm(threat), np.inf), axis=-1)     # (B, N)
    threat = np.take_along_axis(threat, near[..., None, None], axis=2)[:, :, 0]
    any_known = known.any(axis=-1)
    prey = np.concatenate([memory["w"] - x, memory["vg"],
                           np.where(any_known[..., None], threat, 0.0),
                           any_known[..., None].astype(float)], axis=-1)
    has = (memory["target"] >= 0)[..., None]
    pred = np.concatenate([memory["xg"] - xp, np.where(has, memory["wp"] - xp, 0.0),
                           np.where(has, memory["vw"], 0.0), has.astype(float)], axis=-1)
    return np.concatenate([prey, pred], axis=1)


def observe(cfg: Config, spec: ObsSpec, st: State, memory: dict,
            vehicles: np.ndarray) -> np.ndarray:
    """(B, A, D) float32 observations of the vehicles ``vehicles`` (A,).

    ``memory`` is the ``Decision.memory`` of the coming step: the estimates after this
    step's sensing, those the built-in behaviour acts on.
    """
    N = st.n_prey
    B, M = st.theta.shape
    vehicles = np.asarray(vehicles)
    is_pred = vehicles >= N
    me_pos, me_vel = st.pos[:, vehicles], st.vel[:, vehicles]
    rel = st.pos[:, None] - me_pos[:, :, None]                           # (B, A, M, 2)
    relv = st.vel[:, None] - me_vel[:, :, None]
    d = norm(rel)                                                        # (B, A, M)
    r = spec.radii(cfg)[is_pred.astype(int)]                             # (A, 2)
    r_col = np.where(np.arange(M) < N, r[:, :1], r[:, 1:])               # (A, M)
    seen = np.concatenate([in_play(st.alive, st.escaped), np.ones((B, M - N), dtype=bool)],
                          axis=1)
    # the model's edges (models.sensing): a prey detects a predator strictly within r_d,
    # every other radius takes its edge in
    detecting = ~is_pred[:, None] & (np.arange(M) >= N)[None, :]
    within = np.where(detecting, d < r_col, d <= r_col)
    ok = seen[:, None] & (np.arange(M) != vehicles[:, None]) & within
    if world_mod.occluding(cfg):  # what an obstacle hides is not seen
        hide_unseen(world_mod.arrays(cfg), np.ascontiguousarray(st.pos, dtype=float),
                    np.asarray(vehicles, dtype=np.int64), ok)
    theta = st.theta[:, vehicles]
    t_frac = np.minimum(st.t / cfg.sim.t_max, 1.0)
    own = np.concatenate([me_pos, np.cos(theta)[..., None], np.sin(theta)[..., None], me_vel,
                          np.broadcast_to(t_frac[:, None, None], theta.shape + (1,)),
                          np.broadcast_to(is_pred[None, :, None], theta.shape + (1,))],
                         axis=-1)
    prey = _nearest(d[..., :N], ok[..., :N], rel[:, :, :N], relv[:, :, :N], spec.k_prey)
    pred = _nearest(d[..., N:], ok[..., N:], rel[:, :, N:], relv[:, :, N:], spec.k_predators)
    est = estimates(st, memory)[:, vehicles]
    near = obstacle_block(cfg, me_pos, spec.obstacle_radii(cfg)[is_pred.astype(int)],
                          spec.k_obstacles or 0)
    return np.concatenate([own, prey, pred, est, near], axis=-1).astype(np.float32)


@functools.lru_cache(maxsize=64)
def obstacle_state(cfg: Config) -> np.ndarray:
    """The obstacles' part of the global state.

    Parameters
    ----------
    cfg : Config

    Returns
    -------
    (4 O,) float64 array, read-only
        Per obstacle, in the order of :func:`baitball.world.obstacles`, ``cx, cy,
        radius`` of a disc holding it (a disc is its own; a polygon's is centred on its
        bounding box and passes through its farthest vertex) and ``fill``, the share of
        that disc it covers (1 for a disc, ``area / (pi radius^2)`` for a polygon).
    """
    rows = []
    for ob in world_mod.obstacles(cfg):
        if isinstance(ob, CircleObstacle):
            rows.append((*ob.center, ob.radius, 1.0))
            continue
        pts = np.asarray(ob.points, dtype=float)
        c = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
        R = float(np.hypot(*(pts - c).T).max())
        fill = min(world_mod.shape(ob).area / (math.pi * R * R), 1.0)
        rows.append((c[0], c[1], R, fill))
    out = np.array(rows, dtype=float).reshape(-1)
    out.setflags(write=False)
    return out


def state_dim(cfg: Config) -> int:
    """Length of the global state: 7 per vehicle, the time fraction, 4 per obstacle."""
    return (len(STATE_PER_VEHICLE) * (cfg.prey.count + cfg.predators.count) + 1
            + obstacle_state(cfg).size)


def global_state(cfg: Config, st: State) -> np.ndarray:
    """(B, S) float32 global state for centralised critics.

    Per vehicle (prey first, then predators) ``x, y, cos theta, sin theta, v_x, v_y,
    in_play`` (a living prey in the arena; always 1 for predators), then ``t / t_max``,
    then the obstacles (:func:`obstacle_state`; the same at every step).
    """
    B, M = st.theta.shape
    N = st.n_prey
    playing = np.concatenate([in_play(st.alive, st.escaped), np.ones((B, M - N), dtype=bool)],
                             axis=1)
    per = np.concatenate([st.pos, np.cos(st.theta)[..., None], np.sin(st.theta)[..., None],
                          st.vel, playing[..., None].astype(float)], axis=-1)
    t_frac = np.minimum(st.t / cfg.sim.t_max, 1.0)[:, None]
    obs = obstacle_state(cfg)
    return np.concatenate([per.reshape(B, -1), t_frac, np.broadcast_to(obs, (B, obs.size))],
                          axis=1).astype(np.float32)


def state_bounds(cfg: Config) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the global state; an obstacle lies in the arena ``[-A, A]^2``, so
    its disc's centre does and its radius is below the arena's side ``2 A``."""
    M = cfg.prey.count + cfg.predators.count
    O = obstacle_state(cfg).size // len(STATE_PER_OBSTACLE)
    A = cfg.sim.arena
    per_low = np.array([-np.inf, -np.inf, -1, -1, -np.inf, -np.inf, 0], dtype=np.float32)
    per_high = np.array([np.inf, np.inf, 1, 1, np.inf, np.inf, 1], dtype=np.float32)
    low = np.concatenate([np.tile(per_low, M), [0.0], np.tile([-A, -A, 0.0, 0.0], O)])
    high = np.concatenate([np.tile(per_high, M), [1.0], np.tile([A, A, 2 * A, 1.0], O)])
    return low.astype(np.float32), high.astype(np.float32)


# what each observation component measures: L metres, V speed, 1 a pure number
_UNITS = {"x": "L", "y": "L", "vx": "V", "vy": "V", "dx": "L", "dy": "L", "dvx": "V",
          "dvy": "V", "distance": "L"}


def _unit(name: str) -> str:
    if name.endswith(("_dx", "_dy")):
        return "L"
    if name.endswith(("_vx", "_vy")):
        return "V"
    return _UNITS.get(name, "1")


def obs_scale(cfg: Config, spec: ObsSpec, is_prey: np.ndarray) -> np.ndarray:
    """(A, D) float32 scale of each learner's observation in the learners' convention
    (docs/learning.md): metres by the arena's half side, speeds by the fastest
    ``v_max``, pure numbers by 1, so that a policy sees values of order one."""
    units = {"L": cfg.sim.arena, "V": max(cfg.prey.v_max, cfg.predators.v_max),
             "1": 1.0}
    rows = []
    for team in ("predator", "prey"):
        names = (list(SELF) + list(NEIGHBOUR) * (spec.k_prey + spec.k_predators)
                 + list(ESTIMATES[team]) + list(OBSTACLE) * (spec.k_obstacles or 0))
        rows.append(np.array([units[_unit(n)] for n in names], dtype=np.float32))
    return np.where(np.asarray(is_prey)[:, None], rows[1], rows[0])
