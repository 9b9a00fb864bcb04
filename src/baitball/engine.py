"""The engine: ``init(config, seeds)`` and ``step(state, ...)`` for a batch of episodes.

One step is MODEL.md's navigation step ``dt``: ``decide`` (sense -> estimate -> behave,
for prey and predators) then ``advance`` (reference -> control -> integrate -> events). Every array has a leading
batch axis; there is no Python loop over agents. Each episode draws its noise from its
own generator, one call a step, so an episode gives the same result bit for bit alone or
in a batch of any size.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .config import Config
from .geometry import clip_norm, differences, grid_positions, norm, saturate_unit, segment_distance, unit
from .models import control, dynamics, estimation, predators as pm, prey as prm
from .state import RESOLVED, RUNNING, T_MAX, State

_TINY = 1e-9
_LMS = {"eq3": estimation.lms_step, "q-lms": estimation.q_lms_step}
BACKENDS = ("reference", "fast", "sparse")


def episode_rng(seed: int) -> np.random.Generator:
    """The generator of one episode, from ``SeedSequence(seed)``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


@dataclass
class Engine:
    """A configuration bound to a batch of episode generators.

    The reference backend draws from ``rngs``. The compiled backends draw the same
    numbers inside their kernels from ``streams``, a ``(B, 4)`` array of the generators'
    PCG64 states (:mod:`baitball.streams`), taken from ``rngs`` when the engine is made:
    from then on ``streams`` is where the episodes' generators are, and ``rngs`` are not
    advanced. Use :meth:`adopt` to hand an episode another episode's generator.
    """

    cfg: Config
    rngs: list[np.random.Generator]
    #: "reference" (numpy), "fast" (compiled, same results bit for bit) or "sparse"
    #: (compiled, cell lists and sparse noise for large swarms); docs/performance.md
    backend: str = "reference"

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"backend {self.backend!r}: expected one of {BACKENDS}")
        self.streams = None
        if self.backend != "reference":
            from . import kernels
            if kernels.numba is None:
                raise ValueError(f"backend {self.backend!r} needs numba: "
                                 "pip install 'baitball[fast]'")
            self._params = kernels.params(self.cfg)
            self._kernels = kernels
            self.streams = kernels.streams.states(self.rngs)

    @property
    def n_prey(self) -> int:
        return self.cfg.prey.count

    @property
    def n_pred(self) -> int:
        return self.cfg.predators.count

    def normals(self, size: int) -> np.ndarray:
        """(B, size) standard normals, ``size`` from each episode's generator."""
        if self.streams is None:
            return np.stack([g.standard_normal(size) for g in self.rngs])
        from .streams import fill_rows
        out = np.empty((len(self.rngs), size))
        fill_rows(self.streams, out)
        return out

    def adopt(self, rows, other: "Engine", other_rows) -> None:
        """Episodes ``rows`` go on with the generators of ``other``'s ``other_rows``.

        For respawning finished episodes in place: ``other`` is a fresh ``init`` of the
        new seeds on the same backend.
        """
        for b, j in zip(rows, other_rows):
            self.rngs[b] = other.rngs[j]
            if self.streams is not None:
                self.streams[b] = other.streams[j]

    def _noise(self) -> dict[str, np.ndarray]:
        N, P = self.n_prey, self.n_pred
        shapes = {"food": (N, 2), "threat": (N, P, 2), "prey_meas": (P, N, 2),
                  "d": (P,), "u": (P, 2), "tie": (P,)}
        sizes = [int(np.prod(s)) for s in shapes.values()]
        flat = self.normals(sum(sizes))
        out, i = {}, 0
        for (name, shape), n in zip(shapes.items(), sizes):
            out[name] = flat[:, i:i + n].reshape((-1,) + shape)
            i += n
        return out


def init(cfg: Config, seeds: list[int] | int, backend: str = "reference") -> tuple[Engine, State]:
    """Start a batch of episodes, one per seed (MODEL.md §6), on ``backend`` (see Engine)."""
    seeds = [seeds] if np.isscalar(seeds) else list(seeds)
    eng = Engine(cfg, [episode_rng(int(s)) for s in seeds], backend)
    sparse = backend == "sparse"  # no N x P alarm memory
    B, N, P = len(seeds), cfg.prey.count, cfg.predators.count
    pr, pd = cfg.prey, cfg.predators
    jit = eng.normals(2 * N + 2 * P)
    x = grid_positions(N, pr.start.center, pr.start.spacing, pr.start.cols)[None] \
        + pr.start.jitter * jit[:, : 2 * N].reshape(B, N, 2)
    xp = grid_positions(P, pd.start.center, pd.start.spacing, pd.start.cols)[None] \
        + pd.start.jitter * jit[:, 2 * N:].reshape(B, P, 2)
    food = np.asarray(cfg.food.position, dtype=float)
    pos = np.concatenate([x, xp], axis=1)
    # prey face the food, predators the school: the first command needs no U-turn
    face = np.concatenate([food - x, x.mean(axis=1, keepdims=True) - xp], axis=1)
    theta = np.arctan2(face[..., 1], face[..., 0])
    M = N + P
    zeros = lambda *s: np.zeros((B,) + s)  # noqa: E731
    st = State(
        n_prey=N, t=zeros(), steps=np.zeros(B, dtype=np.int64), done=np.zeros(B, dtype=bool),
        end_reason=np.zeros(B, dtype=np.int8), pos=pos, theta=theta, vel=zeros(M, 2),
        vel_cmd=zeros(M, 2), theta_d=theta.copy(), err_pos=zeros(M), err_head=zeros(M),
        track_sq=zeros(M, 2), track_n=zeros(M), alive=np.ones((B, N), dtype=bool),
        escaped=np.zeros((B, N), dtype=bool), kill_time=np.full((B, N), np.nan),
        killer=np.full((B, N), -1, dtype=np.int64), escape_time=np.full((B, N), np.nan),
        w=zeros(N, 2), vg=zeros(N, 2), alarm_pos=zeros(1, 2) if sparse else zeros(N, P, 2),
        alarm_ttl=zeros(1) if sparse else zeros(N, P),
        mode=np.zeros((B, P), dtype=np.int8), t_entered=zeros(P), c2=np.ones((B, P)),
        target=np.full((B, P), -1, dtype=np.int64), trap=np.full((B, P), -1, dtype=np.int64),
        wp=xp.copy(), vw=zeros(P, 2), xg=zeros(P, 2), home=xp.copy(),
        kills=np.zeros((B, P), dtype=np.int64), rr=np.zeros(B, dtype=np.int64),
        attacks=np.zeros(B, dtype=np.int64))
    if sparse:
        return eng, eng._kernels.init_sparse(eng, st)
    # initial estimates: the first measurements (MODEL.md §4.2, §5.2)
    first = eng.normals(2 * N + 2 * P * N)
    st.w = estimation.noisy_target(food, x, pr.kappa, first[:, : 2 * N].reshape(B, N, 2))
    meas = x[:, None] + pd.sigma_g * first[:, 2 * N:].reshape(B, P, N, 2)
    _, d_pn = differences(xp, x)
    visible = d_pn <= pd.r_sense
    st.xg = _visible_mean(meas, visible, fallback=x.mean(axis=1, keepdims=True) + 0 * xp)
    return eng, st


def _visible_mean(meas, visible, fallback):
    n = visible.sum(axis=-1)[..., None]
    total = np.where(visible[..., None], meas, 0.0).sum(axis=-2)
    return np.where(n > 0, total / np.maximum(n, 1), fallback)


@dataclass
class Actions:
    """External commands for some vehicles, replacing their built-in behaviour.

    Attributes
    ----------
    mask : (B, M) bool
        Vehicles (prey first, then predators) that follow these commands.
    velocity : (B, M, 2), optional
        Desired velocity ``v`` for the navigation layer, fed through the same
        reference and controller as the built-in behaviours; clipped to the group's
        ``v_max``.
    inputs : (B, M, 2), optional
        Raw unicycle inputs ``(u1, u2)`` held over the step (unicycle mode only),
        saturated to the vehicle limits. Takes precedence over ``velocity``.
    """

    mask: np.ndarray
    velocity: np.ndarray | None = None
    inputs: np.ndarray | None = None


@dataclass
class Decision:
    """What the navigation layer decided in one step, before anything moves.

    ``memory`` holds the new values of the behaviours' State fields (estimates,
    alarms, predator states); ``v_cmd`` (B, M, 2) the desired velocities of every
    vehicle; ``active`` (B, N) the prey in play at the start of the step.
    """

    memory: dict
    v_cmd: np.ndarray
    active: np.ndarray


def step(eng: Engine, st: State, actions: Actions | None = None,
         out: State | None = None) -> State:
    """Advance every running episode of the batch by one navigation step ``dt``.

    ``actions`` lets some vehicles follow external commands (learning interfaces);
    the rest follow MODEL.md's behaviours. Same as ``advance(eng, st, decide(eng, st),
    actions)``.

    ``out``, another State of the same batch (``st.copy()``), receives the result and is
    returned: the compiled backends write into its arrays instead of allocating new ones
    (the reference backend replaces them). Two states stepped in turn,
    ``a, b = step(eng, a, out=b), a``, allocate nothing per step. ``out`` must not share
    arrays with ``st``; its old values are lost.
    """
    if out is not None:
        _check_out(eng, st, out)
    if eng.backend != "reference":
        return eng._kernels.step(eng, st, actions, out)
    new = advance(eng, st, decide(eng, st), actions)
    if out is None:
        return new
    out.__dict__.update(new.__dict__)
    return out


class Runner:
    """Steps a batch with no allocation, in two states of its own taken in turn.

    ``run = Runner(eng, st)`` copies ``st``; each ``run.step(actions=None)`` advances the
    batch one step and returns the new state, ``run.state``. A returned state is the
    runner's: it stays valid until the step after next overwrites it (``copy()`` it to
    keep it longer), and its fields are read or written in place, never reassigned. On the
    ``fast`` backend in point-mass mode each state's fields are views of one buffer per
    dtype, so a step's kernel call carries eight arrays instead of 77; otherwise a step is
    ``step(eng, state, actions, out=spare)``. The results are ``step``'s, bit for bit.
    """

    def __init__(self, eng: Engine, st: State):
        self.eng = eng
        self._packed = eng.backend == "fast" and eng.cfg.sim.mode == "point-mass"
        if self._packed:
            (self._packs, self.state), (self._spare_packs, self._spare) = \
                eng._kernels.pack(st), eng._kernels.pack(st)
        else:
            self.state, self._spare = st.copy(), st.copy()

    def step(self, actions: Actions | None = None) -> State:
        """Advance the batch one step; the new state (also ``self.state``)."""
        if self._packed and actions is None:
            self.eng._kernels.step_packed(self.eng, self.state, self._spare, self._packs,
                                          self._spare_packs)
        else:
            step(self.eng, self.state, actions, out=self._spare)
        if self._packed:
            self._packs, self._spare_packs = self._spare_packs, self._packs
        self.state, self._spare = self._spare, self.state
        return self.state


def _check_out(eng: Engine, st: State, out: State) -> None:
    # the kernels write out's arrays unchecked: another shape would write past their ends
    if out is st or out.pos is st.pos:
        raise ValueError("out must not share arrays with st")
    shapes = lambda s: (s.pos.shape, s.mode.shape,  # noqa: E731
                        None if eng.backend == "sparse" else s.alarm_ttl.shape)
    if shapes(out) != shapes(st):
        raise ValueError(f"out: a state of batch {out.pos.shape[0]}, {out.n_prey} prey and "
                         f"{out.mode.shape[1]} predators, not {st.pos.shape[0]}, "
                         f"{st.n_prey} and {st.mode.shape[1]}")


def decide(eng: Engine, st: State) -> Decision:
    """Sense, estimate and behave: the desired velocity of every vehicle (one noise draw)."""
    if eng.backend != "reference":
        return eng._kernels.decide(eng, st)
    cfg = eng.cfg
    pr, pd, sim = cfg.prey, cfg.predators, cfg.sim
    dt = sim.dt
    N = st.n_prey
    B, P = st.mode.shape
    food = np.asarray(cfg.food.position, dtype=float)
    nz = eng._noise()

    x, xp = st.pos[:, :N], st.pos[:, N:]
    v_prey_prev, v_pred_prev = st.vel[:, :N], st.vel[:, N:]
    active = st.alive & ~st.escaped
    hunting = active.any(axis=1)
    # during the hunt the network is the prey in the arena; afterwards, the survivors
    member = np.where(hunting[:, None], active, st.alive)

    # --- prey: sense and estimate (§4.1-4.3) -------------------------------------
    adj, diff, dist = prm.neighbourhood(x, member, pr.r_c)
    A = estimation.combination_weights(adj, pr.weights)
    q = estimation.noisy_target(food, x, pr.kappa, nz["food"])
    w = estimation.atc_step(st.w, q, A, pr.mu, has_measurement=st.alive)
    vg = estimation.atc_step(st.vg, v_prey_prev, A, pr.nu, has_measurement=member)

    # --- prey: threats with a one-hop alarm (§4.6) --------------------------------
    _, d_kp = differences(x, xp)                              # (B, N, P)
    detect = (d_kp < pr.r_d) & active[..., None]
    heard_from = prm.alarm_sources(adj, dist, detect)
    heard = heard_from >= 0
    measured = xp[:, None] + pr.sigma_p * nz["threat"]         # (B, N, P, 2)
    relayed = np.take_along_axis(measured, np.maximum(heard_from, 0)[..., None], axis=1)
    alarm_pos = np.where(heard[..., None], relayed, st.alarm_pos)
    alarm_ttl = np.where(heard, pr.t_alarm, np.maximum(st.alarm_ttl - dt, 0.0))
    threat_on = (heard | (alarm_ttl > _TINY)) & active[..., None]

    # --- prey: behave (§4.4-4.7) -------------------------------------------------
    sep = prm.separation(diff, dist, st.alive, pr.r)
    push = prm.spacing(diff, dist, adj, pr.r) + sep
    v_forage = prm.forage(x, w, vg, push, pr)
    v_evade = prm.evade(x, alarm_pos, threat_on, v_pred_prev, push, pr)
    hover = prm.hover_target(x, sim.arena, sim.escape_band)
    v_hover = clip_norm(pr.lambda_ * saturate_unit(hover - x) + pr.gamma * sep, pr.v_max)
    hovering = st.escaped & hunting[:, None]
    v_prey = np.where(hovering[..., None], v_hover,
                      np.where(threat_on.any(axis=-1)[..., None], v_evade, v_forage))
    v_prey = np.where(st.alive[..., None], v_prey, 0.0)

    # --- predators: centre of gravity (§5.2) -------------------------------------
    d_pn = np.swapaxes(d_kp, 1, 2)                             # (B, P, N)
    visible = active[:, None, :] & (d_pn <= pd.r_sense)
    seen = visible.any(axis=-1)
    prey_meas = x[:, None] + pd.sigma_g * nz["prey_meas"]      # (B, P, N, 2)
    q_g = _visible_mean(prey_meas, visible, fallback=st.xg)
    diffp, distp = differences(xp, xp)
    A_p = estimation.combination_weights(distp <= pd.r_comm, pd.weights)
    xg = estimation.atc_step(st.xg, q_g, A_p, pd.mu_g, has_measurement=seen)

    # --- predators: state machine (§5.5) ------------------------------------------
    prey_g = np.where(visible, norm(prey_meas - xg[:, :, None]), np.inf)
    prey_d = np.where(visible, norm(prey_meas - xp[:, :, None]), np.inf)
    target_gone = (st.target >= 0) & ~np.take_along_axis(active, np.maximum(st.target, 0), axis=1)
    trap_gone = (st.trap >= 0) & ~np.take_along_axis(active, np.maximum(st.trap, 0), axis=1)
    attacking = st.mode == pm.S3
    attack_over = attacking & ((st.kills > 0) | target_gone
                               | (st.t[:, None] - st.t_entered >= pd.t_attack - _TINY))
    tr = pm.transition(st.mode, st.t_entered, st.t, pd, norm(xg - xp), prey_g, prey_d,
                       st.trap, trap_gone, st.c2, np.where(nz["tie"] >= 0, 1.0, -1.0),
                       st.rr, visible.any(axis=(1, 2)), attack_over.any(axis=1), xp, xg)
    mode = tr.mode
    t_entered = np.where(tr.entered, st.t[:, None], st.t_entered)

    # --- predators: node of interest (§5.3, paper eq. 3) -------------------------
    nearest = np.argmin(prey_d, axis=-1)
    farthest = np.argmax(np.where(visible, prey_g, -np.inf), axis=-1)
    target = np.where(mode == pm.S2, tr.trap, np.where(mode == pm.S3, nearest, farthest))
    target = np.where(seen & (mode != pm.RETURN), target, -1)
    has_t = target >= 0
    x_t = np.take_along_axis(x, np.maximum(target, 0)[..., None], axis=1)
    d_true = x_t - xp
    d_meas = norm(d_true) + pd.sigma_d * nz["d"]
    u_meas = unit(unit(d_true) + pd.sigma_u * nz["u"])
    reset = (target != st.target)[..., None]
    wp = np.where(reset, estimation.lms_init(xp, d_meas, u_meas),
                  _LMS[pd.estimator](st.wp, xp, d_meas, u_meas, pd.nu))
    vw = np.where(reset, 0.0, st.vw + pd.v_w_smoothing * ((wp - st.wp) / dt - st.vw))
    wp = np.where(has_t[..., None], wp, st.wp)
    vw = np.where(has_t[..., None], vw, 0.0)

    # --- predators: behave (§5.1, §5.4) -------------------------------------------
    v_d = pm.desired_direction(mode, xp, xg, wp, vw, tr.c2, st.home, pd, dt)
    delta_p = prm.spacing(diffp, distp, distp <= pd.r_p, pd.r_p)
    sep_p = prm.separation(diffp, distp, np.ones((B, P), dtype=bool), pd.r_sep)
    v_pred = pm.velocity(v_d, delta_p, sep_p, mode == pm.RETURN, pd)

    memory = dict(w=w, vg=vg, alarm_pos=alarm_pos, alarm_ttl=alarm_ttl, mode=mode,
                  t_entered=t_entered, c2=tr.c2, target=target, trap=tr.trap, wp=wp, vw=vw,
                  xg=xg, rr=tr.rr, attacks=st.attacks + tr.new_attack.sum(axis=1))
    return Decision(memory, np.concatenate([v_prey, v_pred], axis=1), active)


def external_commands(cfg: Config, st: State, v_cmd: np.ndarray, actions: Actions | None):
    """The desired velocities with ``actions``' velocities in (clipped to each group's
    ``v_max``), and the raw unicycle inputs ``(mask, inputs)`` or None."""
    if actions is None:
        return v_cmd, None
    N, P = st.n_prey, st.mode.shape[1]
    raw = None
    if actions.velocity is not None:
        v_max = np.where(np.arange(N + P) < N, cfg.prey.v_max, cfg.predators.v_max)[None, :]
        v_ext = clip_norm(np.asarray(actions.velocity, dtype=float), v_max)
        v_cmd = np.where(actions.mask[..., None], v_ext, v_cmd)
    if actions.inputs is not None:
        if cfg.sim.mode != "unicycle":
            raise ValueError("raw unicycle inputs need sim.mode = unicycle")
        raw = (np.ascontiguousarray(actions.mask, dtype=bool),
               np.ascontiguousarray(actions.inputs, dtype=float))
    return v_cmd, raw


def advance(eng: Engine, st: State, dec: Decision, actions: Actions | None = None) -> State:
    """Move every vehicle by its decided (or external) command and apply the events."""
    if eng.backend != "reference":
        return eng._kernels.advance(eng, st, dec, actions)
    cfg = eng.cfg
    pr, sim = cfg.prey, cfg.sim
    dt, N = sim.dt, st.n_prey
    B, P = st.mode.shape
    rows = np.arange(B)
    food = np.asarray(cfg.food.position, dtype=float)
    active = dec.active

    # --- move and detect kills (§1-3, §4.7) ---------------------------------------
    v_cmd, raw = external_commands(cfg, st, dec.v_cmd, actions)
    movable = np.concatenate([st.alive, np.ones((B, P), dtype=bool)], axis=1)
    v_cmd = np.where(movable[..., None], v_cmd, 0.0)
    if sim.mode == "unicycle":
        pos, theta, theta_d, err, kill_d, sq, n_sq = _move_unicycle(eng, st, v_cmd, movable,
                                                                    active, raw)
    else:
        pos, theta, theta_d, err, kill_d, sq, n_sq = _move_point_mass(eng, st, v_cmd, movable,
                                                                      active)
    killed = active & (kill_d.min(axis=-1) <= pr.r_kill)
    killer = np.argmin(kill_d, axis=-1)
    kills = np.zeros((B, P), dtype=np.int64)
    np.add.at(kills, (np.repeat(rows, N)[killed.ravel()], killer[killed]), 1)
    t_new = np.round((st.steps + 1) * dt, 10)  # no drift from summing dt
    alive = st.alive & ~killed
    x_new = pos[:, :N]
    out = (np.abs(x_new) > sim.arena).any(axis=-1)
    escaped_now = alive & ~st.escaped & out
    escaped = st.escaped | escaped_now

    # --- end of episode (§4.7) ----------------------------------------------------
    resolved = ~(alive & ~escaped).any(axis=1)
    home_ok = (norm(pos[:, N:] - st.home) <= sim.home_tol).all(axis=1)
    food_ok = (~alive | (norm(x_new - food) <= sim.food_tol)).all(axis=1)
    end = np.where(resolved & home_ok & food_ok, RESOLVED,
                   np.where(t_new >= sim.t_max - _TINY, T_MAX, RUNNING)).astype(np.int8)

    new = State(
        n_prey=N, t=t_new, steps=st.steps + 1, done=end != RUNNING, end_reason=end,
        pos=pos, theta=theta, vel=(pos - st.pos) / dt, vel_cmd=v_cmd, theta_d=theta_d,
        err_pos=err[..., 0], err_head=err[..., 1], track_sq=st.track_sq + sq,
        track_n=st.track_n + n_sq, alive=alive, escaped=escaped,
        kill_time=np.where(killed, t_new[:, None], st.kill_time),
        killer=np.where(killed, killer, st.killer),
        escape_time=np.where(escaped_now, t_new[:, None], st.escape_time),
        home=st.home, kills=kills, **dec.memory)
    return new.select(~st.done, st)


def _move_point_mass(eng, st, v_cmd, movable, active):
    """Agents move exactly with their desired velocity (MODEL.md §2)."""
    dt, N = eng.cfg.sim.dt, st.n_prey
    v = np.where(movable[..., None], v_cmd, 0.0)
    pos = st.pos + dt * v
    speed = norm(v)
    theta = np.where(speed > eng.cfg.sim.v_eps, np.arctan2(v[..., 1], v[..., 0]), st.theta)
    kill_d = _kill_distance(st.pos, pos, N, active)
    zeros = np.zeros(st.theta.shape + (2,))
    return pos, theta, theta, zeros, kill_d, zeros, np.zeros_like(st.theta)


def _kill_distance(p0, p1, N, active):
    """(B, N, P) least prey-predator distance along the segment p0 -> p1."""
    d = segment_distance(p0[:, :N, None], p1[:, :N, None], p0[:, None, N:], p1[:, None, N:])
    return np.where(active[..., None], d, np.inf)


def _move_unicycle(eng, st, v_cmd, movable, active, raw=None):
    """Reference, tracking control and exact integration over ``n_sub`` sub-steps.

    The reference of each navigation step is a unicycle moving with ``(v_d, omega_d)``
    from the vehicle's position at heading ``theta_d`` (MODEL.md §2 DECISION).
    """
    cfg = eng.cfg
    sim, veh, N = cfg.sim, cfg.vehicle, st.n_prey
    dt, n_sub = sim.dt, sim.n_sub
    h = dt / n_sub
    B, M = st.theta.shape
    v_d, theta_d, omega_d = control.reference_from_velocity(v_cmd, st.theta_d, dt, sim.v_eps)
    is_prey = np.arange(M) < N
    u1_max = np.where(is_prey, veh.u1_margin * cfg.prey.v_max, veh.u1_margin * cfg.predators.v_max)
    kinds = (cfg.controller.kind, cfg.controller.kind_predators or cfg.controller.kind)
    pos0, pos, theta = st.pos, st.pos, st.theta
    kill_d = np.full((B, N, M - N), np.inf)
    step_sq = np.zeros((B, M, 2))
    for j in range(n_sub):
        pos_r, theta_r = control.reference_pose(pos0, theta_d, v_d, omega_d, j * h)
        x_e, y_e, theta_e = control.tracking_error(pos, theta, pos_r, theta_r)
        u1, u2 = _law(cfg, kinds, is_prey, x_e, y_e, theta_e, v_d, omega_d)
        if raw is not None:
            u1 = np.where(raw[0], raw[1][..., 0], u1)
            u2 = np.where(raw[0], raw[1][..., 1], u2)
        u1, u2 = dynamics.saturate(u1, u2, u1_max, veh.omega_max)
        u1 = np.where(movable, u1, 0.0)
        u2 = np.where(movable, u2, 0.0)
        new_pos, theta = dynamics.integrate(pos, theta, u1, u2, h, method=veh.integrator)
        kill_d = np.minimum(kill_d, _kill_distance(pos, new_pos, N, active))
        pos = new_pos
        e = np.stack([x_e * x_e + y_e * y_e, theta_e * theta_e], axis=-1)
        step_sq += np.where(movable[..., None], e, 0.0)
    n = np.where(movable, float(n_sub), 0.0)
    return pos, theta, theta_d, np.sqrt(step_sq / n_sub), kill_d, step_sq, n


def _law(cfg, kinds, is_prey, x_e, y_e, theta_e, v_d, omega_d):
    """The tracking law of each group (MODEL.md §3), one call when both groups agree."""
    def apply(kind):
        ctrl = control.CONTROLLERS[kind]
        return ctrl.law(x_e, y_e, theta_e, v_d, omega_d, **cfg.controller.gains(kind))
    if kinds[0] == kinds[1]:
        return apply(kinds[0])
    (a1, a2), (b1, b2) = apply(kinds[0]), apply(kinds[1])
    return np.where(is_prey, a1, b1), np.where(is_prey, a2, b2)
