"""The engine: ``init(config, seeds)`` and ``step(engine, state)`` for a batch of episodes.

One step is MODEL.md's navigation step ``dt``: ``decide`` (sense -> estimate -> behave,
for prey and predators) then ``advance`` (reference -> control -> integrate -> events),
both compiled (:mod:`.kernel`, composing the behaviours of :mod:`baitball.models`). Every
array has a leading batch axis; each episode draws its noise from its own generator, so
an episode gives the same result bit for bit alone or in a batch of any size.

Layout, bottom up: :mod:`.state` (State, Actions, Decision), :mod:`.params` (the
configuration as the kernels read it), :mod:`.streams` (the episodes' generators,
compiled), :mod:`.neighbours` (how neighbours are found), :mod:`.kernel` (one episode's
step), :mod:`.batch` (the batch over threads), and this module on top.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field

import numpy as np

from .. import world
from ..parameters import Config
from ..errors import NonFiniteError
from ..geometry import grid_positions
from ..models import food as food_motion, obstacles
from ..seeds import check_seeds
from . import entries, first_run, layout, params, streams
from .state import Actions, Decision, State

__all__ = ["Engine", "init", "step", "decide", "advance", "Runner", "Actions", "Decision",
           "State", "BACKENDS", "episode_rng", "check_finite", "GUARD_EVERY"]

#: How neighbours are found (the results are the same bit for bit): "fast", all pairs
#: or cell lists afresh every step, the batch over threads; "sparse", cell and Verlet
#: lists, episode by episode, memory that grows with the pairs in range rather than
#: with N x P; "auto" picks by swarm size (docs/performance.md)
BACKENDS = ("auto", "fast", "sparse")
#: Largest N x P "auto" runs on "fast"
AUTO_PAIRS = 1 << 16
#: Largest N x P of any engine: every predator may see every prey, and a step costs (and
#: the sensing lists hold) that many pairs
MAX_PAIRS = 1 << 31


def check_pairs(n_prey: int, n_pred: int) -> None:
    """Refuse teams whose ``N x P`` exceeds :data:`MAX_PAIRS` with a MemoryError (numpy's
    own refusal of an array too large is one too: the CLI words both as one line naming
    the team sizes)."""
    pairs = n_prey * n_pred
    if pairs > MAX_PAIRS:
        raise MemoryError(f"prey.count x predators.count = {pairs:.3g} prey-predator "
                          f"pairs, more than a step can hold ({MAX_PAIRS:.3g})")


def pick_backend(n_prey: int, n_pred: int) -> str:
    """The backend "auto" stands for: "fast" up to AUTO_PAIRS prey-predator pairs."""
    return "fast" if n_prey * n_pred <= AUTO_PAIRS else "sparse"


def episode_rng(seed: int) -> np.random.Generator:
    """The generator of one episode, from ``SeedSequence(seed)``."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


@dataclass
class Engine:
    """A configuration bound to a batch of episode generators.

    The kernels draw inside their loops from ``streams``, a ``(B, 4)`` array of the
    episodes' PCG64 states (:mod:`.streams`), taken from ``rngs`` when the engine is
    made: from then on ``streams`` is where the episodes' generators are, and ``rngs``
    are not advanced. Use :meth:`adopt` to hand an episode another episode's generator.
    """

    cfg: Config
    rngs: list[np.random.Generator]
    #: one of BACKENDS; "auto" is replaced by the backend it picks
    backend: str = "auto"
    #: some episode goes on with another's generator (:meth:`adopt`): no replay
    adopted: bool = False
    #: the sparse backend's Verlet lists, by episode (``entries._sparse_lists``)
    verlet: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.backend not in BACKENDS:
            raise ValueError(f"backend {self.backend!r}: expected one of {BACKENDS}")
        check_pairs(self.cfg.prey.count, self.cfg.predators.count)
        if self.backend == "auto":
            self.backend = pick_backend(self.cfg.prey.count, self.cfg.predators.count)
        self._prm = params.table(self.cfg)   # what the kernels take
        self._params = params.record(self.cfg)
        self._world = world.arrays(self.cfg)  # the obstacles and the food's path
        self.streams = streams.states(self.rngs)

    @property
    def n_prey(self) -> int:
        return self.cfg.prey.count

    @property
    def n_pred(self) -> int:
        return self.cfg.predators.count

    def normals(self, size: int) -> np.ndarray:
        """(B, size) standard normals, ``size`` from each episode's generator."""
        out = np.empty((len(self.rngs), size))
        streams.fill_rows(self.streams, out)
        return out

    def adopt(self, rows, other: "Engine", other_rows) -> None:
        """Episodes ``rows`` go on with the generators of ``other``'s ``other_rows``.

        For respawning finished episodes in place: ``other`` is a fresh ``init`` of the
        new seeds on the same backend.
        """
        for b, j in zip(rows, other_rows):
            self.rngs[b] = other.rngs[j]
            self.streams[b] = other.streams[j]
        self.adopted = True


#: Steps between two checks of a Runner's state for NaN and infinity: a check of every
#: float array costs about one step of the paper episode (two views of one buffer on the
#: packed path, a tenth of that), so it is made every GUARD_EVERY steps (0.1% of the
#: stepping measured, docs/reliability.md), and a failed check replays the run from its
#: start to name the first step at which a value went non-finite
GUARD_EVERY = 128

#: Float State fields that are NaN by design: until their event
_NAN_UNTIL_EVENT = ("kill_time", "escape_time")
#: Names and agent groups of the float State fields, for the guard's line; every other
#: float field of the State is checked too, named by its field name and grouped by its
#: shape ("vehicles": prey then predators; "prey"; "predators")
_QUANTITY = {
    "t": ("time", None), "pos": ("position", "vehicles"), "theta": ("heading", "vehicles"),
    "vel": ("velocity", "vehicles"), "vel_cmd": ("commanded velocity", "vehicles"),
    "ref": ("reference (x_r, y_r, theta_d, omega_d)", "vehicles"),
    "err_pos": ("position tracking error", "vehicles"),
    "err_head": ("heading tracking error", "vehicles"),
    "track_sq": ("sum of squared tracking errors", "vehicles"),
    "track_n": ("count of tracking sub-steps", "vehicles"),
    "w": ("food estimate w", "prey"), "vg": ("school velocity estimate v^g", "prey"),
    "alarm_pos": ("alarm position", "alarms"), "alarm_ttl": ("alarm lifetime", "alarms"),
    "t_entered": ("time the state was entered", "predators"),
    "c2": ("encircle direction c2", "predators"),
    "wp": ("node-of-interest estimate w_l", "predators"),
    "vw": ("target velocity estimate v_w", "predators"),
    "xg": ("centre-of-gravity estimate x^g", "predators"), "home": ("home", "predators"),
    "vs": ("school velocity as seen", "predators"),
    "xm": ("pod's track of the prey", "prey"), "food": ("food position w_o", None),
    "detour": ("side round an obstacle", "vehicles"),
    "msg": ("network message", None), "heard": ("position heard by a predator", "predators"),
    "held": ("held measurement noise", None),
}


def _guarded(st: State) -> list[tuple[str, np.ndarray]]:
    """The float fields of ``st`` that must be finite at every step, in State order."""
    return [(k, a) for k, a in st.arrays().items()
            if a.dtype.kind == "f" and k not in _NAN_UNTIL_EVENT]


def _describe(st: State, name: str, a: np.ndarray) -> tuple[str, str | None]:
    if name in _QUANTITY:
        return _QUANTITY[name]
    N, P = st.n_prey, st.mode.shape[1]
    n = a.shape[1] if a.ndim > 1 else None
    group = {N + P: "vehicles", N: "prey", P: "predators"}.get(n) if N != P or n == N + P \
        else None
    return name, group


def _agent(st: State, group: str | None, j: int) -> str:
    N = st.n_prey
    if group == "vehicles":
        return f"prey {j}" if j < N else f"predator {j - N}"
    if group == "prey":
        return f"prey {j}"
    if group == "predators":
        return f"predator {j}"
    return f"entry {j}"


def _finite_views(st: State) -> list[np.ndarray] | None:
    """The guarded float fields (:func:`_guarded`) as a few flat views of the one buffer they
    share on the packed path (adjacent fields merged), or None when they do not share
    one: checking two views costs a tenth of checking twenty-one arrays."""
    arrays = [a for _, a in _guarded(st)]
    base = arrays[0].base
    if base is None or not all(a.base is base and a.flags.c_contiguous for a in arrays) \
            or base.ndim != 1 or base.dtype != np.float64:
        return None
    start = base.__array_interface__["data"][0]
    spans = sorted(((a.__array_interface__["data"][0] - start) // 8, a.size) for a in arrays)
    merged: list[list[int]] = []
    for o, n in spans:
        if merged and merged[-1][0] + merged[-1][1] == o:
            merged[-1][1] += n
        else:
            merged.append([o, n])
    return [base[o:o + n] for o, n in merged]


def check_finite(st: State, rows=None, names=None) -> None:
    """Raise :class:`~baitball.errors.NonFiniteError` at the first NaN or infinity of a
    float State field (every one but kill_time and escape_time, which are NaN until their
    event; in State order), naming the quantity, agent and time.

    The error's ``row`` is the episode's index in the batch; its ``detail`` the line
    without the episode, for callers that name it by its seed. ``names``: the fields to
    check, if known (a Runner finds them once).
    """
    fields = _guarded(st) if names is None else [(k, getattr(st, k)) for k in names]
    for name, a in fields:
        if np.isfinite(a).all():
            continue
        what, group = _describe(st, name, a)
        bad = np.argwhere(~np.isfinite(a))
        if rows is not None:
            bad = bad[np.isin(bad[:, 0], rows)]
            if not len(bad):
                continue
        b, j = int(bad[0][0]), (int(bad[0][1]) if a.ndim > 1 else -1)
        value = float(a[tuple(bad[0])])
        who = _agent(st, group, j) if a.ndim > 1 else "the episode"
        detail = (f"the {what} of {who} became {value} at t = {float(st.t[b]):.6g} s "
                  f"(step {int(st.steps[b])})")
        exc = NonFiniteError(f"{detail}, episode {b} of the batch")
        exc.row, exc.detail = b, detail
        raise exc


_ANNOUNCED = []


def _announce_compilation() -> bool:
    # the first run of a version compiles the kernels for a while: say so, once
    from ..models import cache_is_cold
    cold = not _ANNOUNCED and cache_is_cold()
    if cold:
        print("baitball: compiling the model's kernels, once for this version "
              "(numba caches them on disk)", file=sys.stderr, flush=True)
    _ANNOUNCED.append(True)
    return cold


def init(cfg: Config, seeds: list[int] | int, backend: str = "auto") -> tuple[Engine, State]:
    """Start a batch of episodes, one per seed (MODEL.md §6), on ``backend`` (see Engine)."""
    seeds = check_seeds(seeds)
    cold = _announce_compilation()
    eng = Engine(cfg, [episode_rng(s) for s in seeds], backend)
    B, N, P = len(seeds), cfg.prey.count, cfg.predators.count
    pr, pd = cfg.prey, cfg.predators
    jit = eng.normals(2 * N + 2 * P)
    x = grid_positions(N, pr.start.center, pr.start.spacing, pr.start.cols)[None] \
        + pr.start.jitter * jit[:, : 2 * N].reshape(B, N, 2)
    xp = grid_positions(P, pd.start.center, pd.start.spacing, pd.start.cols)[None] \
        + pd.start.jitter * jit[:, 2 * N:].reshape(B, P, 2)
    pos = np.concatenate([x, xp], axis=1)
    W = eng._world
    if obstacles.count(W):  # a start its jitter put into an obstacle is moved out
        for b, i in np.ndindex(pos.shape[:2]):
            pos[b, i] = obstacles.push_out(W, pos[b, i, 0], pos[b, i, 1], cfg.world.skin)
        x, xp = pos[:, :N], pos[:, N:]
    m = cfg.food.motion
    food = np.array(food_motion.position(
        params.option("food.motion.kind", m.kind), *cfg.food.position, *m.velocity,
        *m.center, m.radius, m.period, m.speed, m.loop, W[obstacles.PATH],
        W[obstacles.PATHS], 0.0))
    # prey face the food, predators the school: the first command needs no U-turn
    face = np.concatenate([food - x, x.mean(axis=1, keepdims=True) - xp], axis=1)
    theta = np.arctan2(face[..., 1], face[..., 0])
    # the first estimates: the first measurements (MODEL.md §4.2, §5.2)
    w, xg = np.zeros((B, N, 2)), np.zeros((B, P, 2))
    entries.init_estimates(eng.streams, food[0], food[1], math.sqrt(pr.kappa), pd.r_sense,
                         pd.sigma_g, x, xp, x.mean(axis=1), w, xg)
    # the lists (alarms, held noise): room for every entry on the fast backend; the
    # sparse backend grows them as they fill
    sparse = eng.backend == "sparse"
    arrays = layout.blank(layout.sizes(B, N, P, entries.history(eng._params),
                                       1 if sparse else N * P,
                                       1 if sparse else layout.held_room(N, P)))
    arrays.update(pos=pos, theta=theta, w=w, xg=xg, wp=xp.copy(), home=xp.copy(),
                  xm=x.copy(), food=np.repeat(food[None], B, axis=0),
                  heard=np.repeat(xp[:, None], P, axis=1).copy(),
                  ref=np.concatenate([pos, theta[..., None], np.zeros((B, N + P, 1))], axis=2))
    st = State(n_prey=N, **arrays).copy()  # packed
    if cold:
        first_run.compile(eng, st)
    return eng, st


def step(eng: Engine, st: State, actions: Actions | None = None,
         out: State | None = None) -> State:
    """Advance every running episode of the batch by one navigation step ``dt``.

    ``actions`` lets some vehicles follow external commands (learning interfaces);
    the rest follow MODEL.md's behaviours. Same as ``advance(eng, st, decide(eng, st),
    actions)``.

    ``out``, another State of the same batch (``st.copy()``), receives the result and is
    returned: the kernels write into its arrays instead of allocating new ones. Two
    states stepped in turn, ``a, b = step(eng, a, out=b), a``, allocate nothing per
    step. ``out`` must not share arrays with ``st``; its old values are lost.
    """
    if out is not None:
        _check_out(eng, st, out)
    return entries.step(eng, st, actions, out)


def decide(eng: Engine, st: State) -> Decision:
    """Sense, estimate and behave: the desired velocity of every vehicle (one noise draw)."""
    return entries.decide(eng, st)


def advance(eng: Engine, st: State, dec: Decision, actions: Actions | None = None) -> State:
    """Move every vehicle by its decided (or external) command and apply the events."""
    return entries.advance(eng, st, dec, actions)


class Runner:
    """Steps a batch with no allocation, in two states of its own taken in turn.

    ``run = Runner(eng, st)`` copies ``st``; each ``run.step(actions=None)`` advances the
    batch one step and returns the new state, ``run.state``. A returned state is the
    runner's: it stays valid until the step after next overwrites it (``copy()`` it to
    keep it longer), and its fields are read or written in place, never reassigned. On the
    ``fast`` backend in point-mass mode each state's fields are views of one buffer per
    dtype, so a step's kernel call carries eight arrays instead of 77; otherwise a step is
    ``step(eng, state, actions, out=spare)``. The results are ``step``'s, bit for bit.

    The runner guards the state: it checks the state it starts from and, every
    ``check_every`` steps (:data:`GUARD_EVERY`), every float array for NaN and infinity
    (:func:`check_finite`); a failed check replays the batch from its start, one step at
    a time, and raises :class:`~baitball.errors.NonFiniteError` for the first step at
    which a value went non-finite. ``check()`` checks the current state at once (at the
    end of a run). ``check_every=0`` turns the guard off.
    """

    def __init__(self, eng: Engine, st: State, check_every: int = GUARD_EVERY):
        check_finite(st)
        self.eng = eng
        self.check_every = int(check_every)
        self._taken = 0            # steps since the start
        self._replayable = True    # no external actions: the start and streams say all
        self._start, self._streams0 = st.copy(), eng.streams.copy()
        # two states of its own, taken in turn, sharing the message ring
        self.state, self._spare = st.copy(), st.copy()
        for k in layout.SHARED:
            setattr(self._spare, k, getattr(self.state, k))
        self._packed = eng.backend == "fast"
        if self._packed:  # the kernel's arguments both ways, made once
            self._calls = (entries.packed_args(eng, self.state, self._spare),
                           entries.packed_args(eng, self._spare, self.state))
        self._views = {id(s): _finite_views(s) for s in (self.state, self._spare)}
        self._names = [k for k, _ in _guarded(st)]

    def step(self, actions: Actions | None = None) -> State:
        """Advance the batch one step; the new state (also ``self.state``)."""
        if self._packed and actions is None:
            entries.step_packed(self._calls[0], self.state, self._spare)
        else:
            step(self.eng, self.state, actions, out=self._spare)
        if self._packed:
            self._calls = self._calls[::-1]
        self.state, self._spare = self._spare, self.state
        if actions is not None:
            self._replayable = False
        self._taken += 1
        if self.check_every and self._taken % self.check_every == 0:
            self.check()
        return self.state

    def check(self) -> None:
        """Check the current state now (see the class); raises NonFiniteError."""
        views = self._views.get(id(self.state))
        if views is not None and all(np.isfinite(v).all() for v in views):
            return
        try:
            check_finite(self.state, names=self._names)
        except NonFiniteError as exc:
            if not self._replayable or self.eng.adopted:
                raise
            self._replay(exc.row)
            raise  # pragma: no cover - the replay raises the earlier step's error

    def _replay(self, row: int) -> None:
        # the batch again from its start, checked at every step, up to the failure
        now = self.eng.streams.copy()
        self.eng.streams[...] = self._streams0
        try:
            a, b = self._start.copy(), self._start.copy()
            for _ in range(self._taken):
                a, b = step(self.eng, a, out=b), a
                check_finite(a, rows=[row])
        finally:
            self.eng.streams[...] = now


def _check_out(eng: Engine, st: State, out: State) -> None:
    # the kernels write out's arrays unchecked: another shape would write past their ends
    if out is st or out.pos is st.pos:
        raise ValueError("out must not share arrays with st")
    shapes = lambda s: (s.pos.shape, s.mode.shape,  # noqa: E731
                        None if eng.backend == "sparse" else s.alarm_key.shape)
    if shapes(out) != shapes(st):
        raise ValueError(f"out: a state of batch {out.pos.shape[0]}, {out.n_prey} prey and "
                         f"{out.mode.shape[1]} predators, not {st.pos.shape[0]}, "
                         f"{st.n_prey} and {st.mode.shape[1]}")
