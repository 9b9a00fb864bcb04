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
four. Escaped and dead prey are never seen.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..config import Config
from ..geometry import norm
from ..engine.state import State, alarm_table

SELF = ("x", "y", "cos_theta", "sin_theta", "vx", "vy", "t_frac", "is_predator")
NEIGHBOUR = ("dx", "dy", "dvx", "dvy", "present")
ESTIMATES = {
    "prey": ("food_dx", "food_dy", "school_vx", "school_vy", "threat_dx", "threat_dy",
             "threat_known"),
    "predator": ("cog_dx", "cog_dy", "target_dx", "target_dy", "target_vx", "target_vy",
                 "has_target"),
}
STATE_PER_VEHICLE = ("x", "y", "cos_theta", "sin_theta", "vx", "vy", "in_play")
_TINY = 1e-9


@dataclass(frozen=True)
class ObsSpec:
    """Observation options.

    Attributes
    ----------
    k_prey, k_predators : int
        Number of nearest prey / predators listed (padded and masked).
    radius : float or None
        One sensing range for every pair of groups; None: the model's radii.
    """

    k_prey: int = 4
    k_predators: int = 3
    radius: float | None = None

    def __post_init__(self):
        for name in ("k_prey", "k_predators"):
            k = getattr(self, name)
            if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 0:
                raise ValueError(f"{name}: must be an integer >= 0, got {k!r}")
        if self.radius is not None and not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"obs_radius: must be a positive number, got {self.radius!r}")

    @property
    def dim(self) -> int:
        """Length ``D`` of one observation."""
        return len(SELF) + len(NEIGHBOUR) * (self.k_prey + self.k_predators) + 7

    def layout(self) -> dict[str, slice]:
        """Slices of the blocks ``self``, ``prey``, ``predators``, ``estimates``."""
        a = len(SELF)
        b = a + len(NEIGHBOUR) * self.k_prey
        c = b + len(NEIGHBOUR) * self.k_predators
        return {"self": slice(0, a), "prey": slice(a, b), "predators": slice(b, c),
                "estimates": slice(c, c + 7)}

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
        return low, high

    def radii(self, cfg: Config) -> np.ndarray:
        """(2, 2) ranges ``r[observer group, observed group]``, 0 = prey, 1 = predators."""
        if self.radius is not None:
            return np.full((2, 2), float(self.radius))
        pr, pd = cfg.prey, cfg.predators
        return np.array([[pr.r_c, pr.r_d], [pd.r_sense, pd.r_comm]], dtype=float)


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
    seen = np.concatenate([st.alive & ~st.escaped, np.ones((B, M - N), dtype=bool)], axis=1)
    ok = seen[:, None] & (np.arange(M) != vehicles[:, None]) & (d <= r_col)
    theta = st.theta[:, vehicles]
    t_frac = np.minimum(st.t / cfg.sim.t_max, 1.0)
    own = np.concatenate([me_pos, np.cos(theta)[..., None], np.sin(theta)[..., None], me_vel,
                          np.broadcast_to(t_frac[:, None, None], theta.shape + (1,)),
                          np.broadcast_to(is_pred[None, :, None], theta.shape + (1,))],
                         axis=-1)
    prey = _nearest(d[..., :N], ok[..., :N], rel[:, :, :N], relv[:, :, :N], spec.k_prey)
    pred = _nearest(d[..., N:], ok[..., N:], rel[:, :, N:], relv[:, :, N:], spec.k_predators)
    est = estimates(st, memory)[:, vehicles]
    return np.concatenate([own, prey, pred, est], axis=-1).astype(np.float32)


def state_dim(cfg: Config) -> int:
    """Length of the global state: 7 per vehicle and the time fraction."""
    return len(STATE_PER_VEHICLE) * (cfg.prey.count + cfg.predators.count) + 1


def global_state(cfg: Config, st: State) -> np.ndarray:
    """(B, S) float32 global state for centralised critics.

    Per vehicle (prey first, then predators) ``x, y, cos theta, sin theta, v_x, v_y,
    in_play`` (a living prey in the arena; always 1 for predators), then ``t / t_max``.
    """
    B, M = st.theta.shape
    N = st.n_prey
    in_play = np.concatenate([st.alive & ~st.escaped, np.ones((B, M - N), dtype=bool)], axis=1)
    per = np.concatenate([st.pos, np.cos(st.theta)[..., None], np.sin(st.theta)[..., None],
                          st.vel, in_play[..., None].astype(float)], axis=-1)
    t_frac = np.minimum(st.t / cfg.sim.t_max, 1.0)[:, None]
    return np.concatenate([per.reshape(B, -1), t_frac], axis=1).astype(np.float32)


def state_bounds(cfg: Config) -> tuple[np.ndarray, np.ndarray]:
    """(low, high) of the global state."""
    M = cfg.prey.count + cfg.predators.count
    per_low = np.array([-np.inf, -np.inf, -1, -1, -np.inf, -np.inf, 0], dtype=np.float32)
    per_high = np.array([np.inf, np.inf, 1, 1, np.inf, np.inf, 1], dtype=np.float32)
    low = np.concatenate([np.tile(per_low, M), [0.0]]).astype(np.float32)
    high = np.concatenate([np.tile(per_high, M), [1.0]]).astype(np.float32)
    return low, high
