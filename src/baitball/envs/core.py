"""The batched core behind every environment: engine, learners, actions and events.

:class:`HuntCore` runs ``B`` episodes on one engine (its batch axis) with a set of
learner vehicles. After every reset and step it has already computed the engine's
``Decision`` for the coming step (``engine.decide``: sensing, estimation, behaviour and
that step's only noise draws), so the observation shows the estimates the built-in
behaviour acts on and the built-in command of each learner is known without any extra
draw. A learner that sends its built-in command therefore leaves the episode exactly
as ``baitball run`` plays it, bit for bit.

Nothing here imports Gymnasium or PettingZoo.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .. import engine
from ..config import Config, load_config, merge, nest, to_dict, validate
from ..errors import ConfigError
from ..seeds import check_seed as _check_seed
from ..engine.state import RESOLVED, T_MAX, State
from . import observations as obs_mod
from .observations import ObsSpec
from .rewards import RewardWeights, step_rewards

#: The learners' convention (docs/learning.md), shared by every interface: observations
#: over a fixed scale (:func:`~.observations.obs_scale`), actions in ``[-1, 1]^2`` times
#: the agent's ``v_max``, added to the model's own command (``residual``) or taken as the
#: desired velocity (``absolute``)
LEARNER_MODES = ("residual", "absolute")
#: ``velocity`` [m/s] and ``unicycle`` (raw inputs) in the model's own units
ACTION_MODES = ("velocity", "unicycle") + LEARNER_MODES
#: Why an agent left the game (``reason`` codes of :class:`StepOut`).
REASONS = ("", "killed", "escaped", "resolved", "t_max")
#: Most memory a batch of episodes may take [bytes]: a batch whose engine states (the
#: two a step uses, its decision) and observations would take more is refused before it
#: is allocated (``num_envs``, the learners' batches)
MAX_BATCH_BYTES = 2 << 30


def command(action: np.ndarray, builtin: np.ndarray, v_max: np.ndarray, mode: str) -> np.ndarray:
    """(B, A, 2) desired velocities of (B, A, 2) actions in the learners' convention
    (:data:`LEARNER_MODES`), given the model's own commands ``builtin`` and the agents'
    ``v_max`` (A,): ``clip(a, -1, 1) v_max``, plus ``builtin`` for ``residual``."""
    v = np.clip(action, -1.0, 1.0) * v_max[:, None]
    return builtin + v if mode == "residual" else v


# -- configuration ----------------------------------------------------------------

def build_config(config=None, overrides: dict | None = None, preset: str | None = "paper") -> Config:
    """The environment's configuration, through :func:`baitball.config.load_config`.

    Parameters
    ----------
    config : None, Config, path or mapping
        None: the preset; a :class:`~baitball.config.Config`; a YAML/TOML file merged
        over the preset; or a mapping merged over the preset, nested
        (``{"prey": {"count": 4}}``) or with dotted keys (``{"prey.count": 4}``).
    overrides : mapping, optional
        Dotted keys merged last; ``section__key`` (keyword-argument spelling) is read
        as ``section.key``.
    preset : str or None
        The preset under a path or mapping (default ``paper``).

    Raises
    ------
    ConfigError
        One line naming the field.
    """
    if isinstance(config, Config):
        data = to_dict(config)
    elif config is None:
        data = to_dict(load_config(preset))
    elif isinstance(config, (str, os.PathLike)):
        data = to_dict(load_config(preset, Path(config)))
    elif isinstance(config, dict):
        data = to_dict(load_config(preset))
        for key, value in config.items():
            data = merge(data, nest(key, value))
    else:
        raise ConfigError(f"config: expected None, a Config, a path or a mapping, "
                          f"got {type(config).__name__}")
    for key, value in (overrides or {}).items():
        data = merge(data, nest(key.replace("__", "."), value))
    return validate(data)


def as_actions(action, where: str = "action") -> np.ndarray:
    """``action`` as a float64 array, refusing what is no real number: a complex action
    (its imaginary part would be dropped), strings, booleans, objects (``TypeError``,
    naming ``where`` and the dtype); the shape is the caller's to check."""
    if isinstance(action, np.ndarray):
        a = action
    else:
        try:
            a = np.asarray(action)
        except (TypeError, ValueError) as exc:
            raise TypeError(f"{where}: not an array of numbers ({exc})") from None
    if a.dtype.kind not in "fiu":
        what = {"c": "complex numbers", "b": "booleans", "U": "strings", "S": "bytes",
                "O": "Python objects"}.get(a.dtype.kind, f"dtype {a.dtype}")
        raise TypeError(f"{where}: expected real numbers (a float array), got {what}")
    return a.astype(np.float64, copy=False)


def split_options(kwargs: dict) -> dict:
    """Keyword arguments ``section__key=value`` as dotted overrides; refuse the rest."""
    bad = [k for k in kwargs if "__" not in k]
    if bad:
        raise TypeError(f"unexpected option {bad[0]!r} (configuration overrides are "
                        "spelled section__key, e.g. prey__count=4)")
    return dict(kwargs)


def make_core(config, learners, preset, action_mode, obs: ObsSpec, rewards,
              overrides: dict) -> "HuntCore":
    """The :class:`HuntCore` of an environment's arguments: :func:`build_config` of
    ``config``, ``preset`` and the ``section__key`` keywords ``overrides``."""
    cfg = build_config(config, split_options(overrides), preset)
    return HuntCore(cfg, learners, action_mode, obs, rewards)


# -- seeds ---------------------------------------------------------------------------

def next_episode_seed(rng: np.random.Generator) -> int:
    """An episode seed drawn from an environment's own generator."""
    return int(rng.integers(0, 2**63 - 1))


def new_generator(seed=None) -> np.random.Generator:
    """A generator as Gymnasium builds ``np_random`` (PCG64 over a SeedSequence)."""
    return np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))


def check_seed(seed) -> int:
    """An episode seed: any non-negative integer, the rule of ``baitball run --seed``
    (:func:`baitball.seeds.check_seed`; a ``ValueError`` otherwise)."""
    return _check_seed(seed, "seed")


def _seed_array(seeds) -> np.ndarray:
    """int64 while every seed fits, else Python ints (a seed may have any size)."""
    seeds = [int(s) for s in seeds]
    fits = all(s < 2 ** 63 for s in seeds)
    return np.array(seeds, dtype=np.int64 if fits else object)


# -- agents -------------------------------------------------------------------------

def agent_names(cfg: Config) -> list[str]:
    """Every agent name: ``predator_0..P-1`` then ``prey_0..N-1``."""
    return ([f"predator_{i}" for i in range(cfg.predators.count)]
            + [f"prey_{i}" for i in range(cfg.prey.count)])


def vehicle_index(cfg: Config, name: str) -> int:
    """Engine index of an agent: prey ``k`` is ``k``, predator ``l`` is ``N + l``."""
    return (cfg.prey.count + int(name.split("_")[1]) if name.startswith("predator_")
            else int(name.split("_")[1]))


def resolve_learners(cfg: Config, learners) -> list[str]:
    """Names of the learners: ``"predators"``, ``"prey"``, ``"all"`` or a list of names."""
    names = agent_names(cfg)
    if isinstance(learners, str):
        groups = {"predators": [n for n in names if n.startswith("predator_")],
                  "prey": [n for n in names if n.startswith("prey_")], "all": names}
        if learners in groups:
            return groups[learners]
        if learners in names:
            return [learners]
        raise ValueError(f"learners: {learners!r} is not 'predators', 'prey', 'all' or an "
                         f"agent name (predator_0..{cfg.predators.count - 1}, "
                         f"prey_0..{cfg.prey.count - 1})")
    chosen = list(learners)
    if not chosen:
        raise ValueError("learners: the list is empty")
    for n in chosen:
        if n not in names:
            raise ValueError(f"learners: unknown agent {n!r} (predator_0..{cfg.predators.count - 1}, "
                             f"prey_0..{cfg.prey.count - 1})")
    if len(set(chosen)) != len(chosen):
        raise ValueError("learners: an agent is listed twice")
    return chosen


# -- the core -----------------------------------------------------------------------

@dataclass
class StepOut:
    """Per-learner results of one step, (B, A) arrays."""

    rewards: np.ndarray
    terminated: np.ndarray
    truncated: np.ndarray
    reason: np.ndarray       # index into REASONS, 0 while in the game


class HuntCore:
    """``B`` episodes of the hunt with learner vehicles (see the module docstring).

    Parameters
    ----------
    cfg : Config
    learners : str or list of str
        See :func:`resolve_learners`.
    action_mode : {"velocity", "unicycle", "residual", "absolute"}
        ``velocity``: a desired velocity [m/s] fed through the reference and tracking
        layers like the built-in behaviours (MODEL.md §2); ``unicycle``: raw inputs
        ``(u1, u2)`` held over the step (``sim.mode = unicycle`` only); ``residual``
        and ``absolute``: the learners' convention (:data:`LEARNER_MODES`), its
        observations scaled too, its actions made desired velocities by :func:`command`.
    obs : ObsSpec
        Resolved for the world (:meth:`ObsSpec.for_world`).
    rewards : mapping or RewardWeights, optional
    """

    def __init__(self, cfg: Config, learners="predators", action_mode: str = "velocity",
                 obs: ObsSpec | None = None, rewards=None):
        if action_mode not in ACTION_MODES:
            raise ValueError(f"action_mode: must be one of {', '.join(ACTION_MODES)}, "
                             f"got {action_mode!r}")
        if action_mode == "unicycle" and cfg.sim.mode != "unicycle":
            raise ValueError("action_mode: 'unicycle' (raw inputs) needs sim.mode = unicycle")
        self.cfg = cfg
        self.names = resolve_learners(cfg, learners)
        self.vehicles = np.array([vehicle_index(cfg, n) for n in self.names], dtype=np.int64)
        self.is_prey = self.vehicles < cfg.prey.count
        #: (A,) each learner's speed limit, its group's ``v_max``
        self.v_max = np.where(self.is_prey, cfg.prey.v_max, cfg.predators.v_max)
        self.action_mode = action_mode
        self.obs_spec = (obs or ObsSpec()).for_world(cfg)
        #: (A, D) the observations' scale: the learners' convention's, or ones
        self.scale = (obs_mod.obs_scale(cfg, self.obs_spec, self.is_prey)
                      if action_mode in LEARNER_MODES
                      else np.ones((len(self.names), self.obs_spec.dim), np.float32))
        self.weights = RewardWeights.from_mapping(rewards)
        self.eng: engine.Engine | None = None
        self.st: State | None = None
        self.dec: engine.Decision | None = None
        self.seeds: np.ndarray | None = None
        self.in_game: np.ndarray | None = None
        self._episode_bytes: int | None = None

    # -- spaces -------------------------------------------------------------------
    @property
    def n_learners(self) -> int:
        return len(self.names)

    def action_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high), each (A, 2) float64, of the learners' actions."""
        cfg, v_max = self.cfg, self.v_max
        if self.action_mode in LEARNER_MODES:
            return -np.ones((len(v_max), 2)), np.ones((len(v_max), 2))
        if self.action_mode == "velocity":
            high = np.stack([v_max, v_max], axis=-1)
            return -high, high
        w = np.full_like(v_max, cfg.vehicle.omega_max)  # u1 saturates at v_max
        return np.stack([np.zeros_like(v_max), -w], axis=-1), np.stack([v_max, w], axis=-1)

    def obs_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(low, high), each (A, D) float32, of the learners' observations."""
        low, high = self.obs_spec.bounds()
        return (low / self.scale).astype(np.float32), (high / self.scale).astype(np.float32)

    # -- episodes -----------------------------------------------------------------
    def check_batch(self, n: int, name: str = "num_envs") -> None:
        """Refuse ``n`` episodes at once when they would take more than
        :data:`MAX_BATCH_BYTES` (a ValueError naming ``name``), before anything of that
        size exists: three engine states and the learners' observations an episode."""
        if self._episode_bytes is None:
            _, st = engine.init(self.cfg, [0])
            self._episode_bytes = 3 * sum(a.nbytes for a in st.arrays().values()) \
                + 8 * self.n_learners * (self.obs_spec.dim + 1)
        need = n * self._episode_bytes
        if need > MAX_BATCH_BYTES:
            raise ValueError(f"{name}: {n:,} episodes of this scenario take about "
                             f"{need / 2 ** 30:,.1f} GiB, more than {MAX_BATCH_BYTES >> 30} "
                             "GiB at once: run fewer")

    def reset(self, seeds) -> None:
        """Start ``len(seeds)`` episodes; the engine's episode seeds are ``seeds``."""
        seeds = [check_seed(s) for s in seeds]
        self.check_batch(len(seeds), "seeds")
        self.eng, self.st = engine.init(self.cfg, seeds)
        self.seeds = _seed_array(seeds)
        self.in_game = np.ones((len(seeds), self.n_learners), dtype=bool)
        self._decide()

    def _decide(self) -> None:
        # the generators' states before the draw are kept for restart()
        self._streams_before = self.eng.streams.copy()
        self.dec = engine.decide(self.eng, self.st)

    def restart(self, rows, seeds) -> None:
        """Replace episodes ``rows`` by new ones with ``seeds`` now, between two steps.

        The coming step's decision is made again for the whole batch, every other
        episode's generator first set back to its state before the last decision: those
        episodes draw the same noise again and keep their decision bit for bit, so that
        each episode still draws its noise once a step, as ``baitball run`` does.
        """
        rows = np.asarray(rows, dtype=np.int64)
        if not rows.size:
            return
        keep = np.ones(len(self.in_game), dtype=bool)
        keep[rows] = False
        self.eng.streams[keep] = self._streams_before[keep]
        self._restart_rows(rows, seeds)
        self._decide()

    def _restart_rows(self, rows: np.ndarray, seeds) -> None:
        """Replace episodes ``rows`` by new ones (the caller decides afterwards)."""
        seeds = [check_seed(s) for s in seeds]
        eng1, st1 = engine.init(self.cfg, seeds)
        self.eng.adopt(rows, eng1, range(len(rows)))
        for name, a in self.st.arrays().items():
            a[rows] = getattr(st1, name)
        if self.seeds.dtype != object and any(s >= 2 ** 63 for s in seeds):
            self.seeds = self.seeds.astype(object)
        self.seeds[rows] = seeds
        self.in_game[rows] = True

    def step(self, actions: np.ndarray, given: np.ndarray, restart_rows=(),
             restart_seeds=()) -> StepOut:
        """Advance every episode by one step ``dt``.

        Parameters
        ----------
        actions : (B, A, 2) array
            The learners' actions (read where ``given``).
        given : (B, A) bool
            Learners that act; the others (and learners out of the game) follow their
            built-in behaviour.
        restart_rows, restart_seeds : sequences
            Episodes restarted with these seeds instead of stepped (vector autoreset);
            their results are zeros.
        """
        cfg = self.cfg
        B, A = self.in_game.shape
        given = np.asarray(given, dtype=bool) & self.in_game
        a = as_actions(actions, "actions").reshape(B, A, 2)
        bad = given & ~np.isfinite(a).all(axis=-1)
        if bad.any():
            raise ValueError(f"action of {self.names[np.argwhere(bad)[0][1]]}: not finite")
        old, dec = self.st, self.dec
        M = old.pos.shape[1]
        mask = np.zeros((B, M), dtype=bool)
        mask[:, self.vehicles] = given
        if self.action_mode in LEARNER_MODES:
            a = command(a, self.builtin(), self.v_max, self.action_mode)
        full = np.zeros((B, M, 2))
        full[:, self.vehicles] = a
        if self.action_mode != "unicycle":  # held to v_max by the engine's one rule
            new = engine.advance(self.eng, old, dec, engine.Actions(mask, velocity=full))
        else:
            new = engine.advance(self.eng, old, dec, engine.Actions(mask, inputs=full))

        rewards = step_rewards(cfg, self.weights, old, new, self.vehicles)
        idx = np.where(self.is_prey, self.vehicles, 0)
        killed = self.is_prey & (old.alive & ~new.alive)[:, idx]
        escaped = self.is_prey & (~old.escaped & new.escaped)[:, idx]
        ending = ~old.done & new.done
        resolved = (ending & (new.end_reason == RESOLVED))[:, None]
        t_max = (ending & (new.end_reason == T_MAX))[:, None]
        reason = np.select([killed, escaped, resolved & ~killed & ~escaped,
                            t_max & ~killed & ~escaped], [1, 2, 3, 4], 0).astype(np.int8)
        reason = np.where(self.in_game, reason, 0).astype(np.int8)
        terminated = (reason >= 1) & (reason <= 3)
        truncated = reason == 4
        rewards = np.where(self.in_game, rewards, 0.0)
        self.in_game = self.in_game & (reason == 0)
        self.st = new
        self._stepped = getattr(self, "_stepped", 0) + 1
        if self._stepped % engine.GUARD_EVERY == 0:  # as the Runner: NaN never passes quietly
            engine.check_finite(new)
        rows = np.asarray(restart_rows, dtype=np.int64)
        if rows.size:
            self._restart_rows(rows, restart_seeds)
            for z in (rewards, terminated, truncated, reason):
                z[rows] = 0
        self._decide()
        return StepOut(rewards, terminated, truncated, reason)

    # -- views ------------------------------------------------------------------------
    def observe(self) -> np.ndarray:
        """(B, A, D) float32 observations of the learners (over :attr:`scale`)."""
        o = obs_mod.observe(self.cfg, self.obs_spec, self.st, self.dec.memory, self.vehicles)
        return o / self.scale if self.action_mode in LEARNER_MODES else o

    def builtin(self) -> np.ndarray:
        """(B, A, 2) desired velocities the MODEL.md behaviour gives the learners now."""
        return self.dec.v_cmd[:, self.vehicles].copy()

    def builtin_action(self) -> np.ndarray | None:
        """(B, A, 2) the actions that fly the model's own behaviour, in the action mode's
        units: the velocity itself, zeros for ``residual`` (exactly), the velocity over
        ``v_max`` for ``absolute`` (up to the clip); None for ``unicycle``."""
        if self.action_mode == "unicycle":
            return None
        v = self.builtin()
        if self.action_mode == "residual":
            return np.zeros_like(v)
        if self.action_mode == "absolute":
            return np.clip(v / self.v_max[:, None], -1.0, 1.0)
        return v

    def predator_states(self) -> np.ndarray:
        """(B, A) built-in state (0..4 = S0..S3, RETURN) of predator learners, -1 for prey."""
        N = self.cfg.prey.count
        idx = np.where(self.is_prey, 0, self.vehicles - N)
        return np.where(self.is_prey, -1, self.dec.memory["mode"][:, idx]).astype(np.int64)

    def state(self) -> np.ndarray:
        """(B, S) float32 global state (see :func:`observations.global_state`)."""
        return obs_mod.global_state(self.cfg, self.st)

    @property
    def done(self) -> np.ndarray:
        """(B,) episodes over (resolved or at ``t_max``)."""
        return self.st.done.copy()
