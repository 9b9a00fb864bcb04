"""Per-step rewards of the learners, with configurable weights.

Predators (paper: the pod hunts cooperatively, §5):

- ``capture`` for each prey this predator kills in the step;
- ``team_capture`` to every predator for each prey any predator kills;
- ``team_escape`` to every predator for each prey that leaves the arena in the step
  (negative by default: a prey driven out of the arena is a prey lost to the pod);
- ``closing`` per metre the predator closes on its quarry over the step: the nearest
  active prey at the start of the step (the same prey at both ends, so a change of
  nearest prey gives no jump); once no prey is in play, its home (MODEL.md §5.4
  RETURN), so the pod is paid for going home and ending the episode;
- ``hunting`` per second while any prey is in play (0 by default; negative, it charges
  the pod for time, so that kills sooner pay: the figure of merit ``kill_rate``).

Prey (MODEL.md §4: forage, evade, survive):

- ``survival`` per second survived (``survival * dt`` each step the prey is not killed);
- ``food`` per metre the prey closes on the food (where the food is at each end of the
  step: it may move);
- ``at_food`` per second spent at the food while in play (:func:`baitball.metrics.at_food`:
  within ``sim.food_tol``, or the school's own radius for a school too large to fit in
  it), so that its sum over a run is the figure of merit ``food_time`` times the weight;
- ``lived`` once, to each prey at the food when the episode ends (resolved or at
  ``sim.t_max``): the figure of merit ``at_food``, the survivors at the food at the end
  (0 by default);
- ``death`` once, when killed; ``escape`` once, when it leaves the arena (negative by
  default, as much as a death: a prey that leaves is lost to the school, and a school
  paid only for not being killed learns to flee the arena).

Agents are paid only while they are in the game; the step that removes an agent pays
its ``death`` or ``escape``.

Why these defaults: with a closing term that outweighed everything and no cost for an
escape, a learned pod herded the school out of the arena and killed nothing
(docs/learning.md). Kills pay ten times a metre's closing would over a whole chase,
an escape costs the pod what a kill pays, and the closing term only breaks the
initial silence of a sparse reward.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from ..metrics import at_food
from ..models.events import in_play
from ..parameters import Config
from ..errors import short, shown
from ..geometry import norm
from ..engine.state import State


@dataclass(frozen=True)
class RewardWeights:
    """Weights of the reward terms (see the module docstring)."""

    capture: float = 1.0
    team_capture: float = 1.0
    team_escape: float = -1.0
    closing: float = 0.02
    hunting: float = 0.0
    survival: float = 0.01
    food: float = 0.02
    at_food: float = 0.01
    lived: float = 0.0
    death: float = -1.0
    escape: float = -1.0

    @classmethod
    def from_mapping(cls, weights) -> RewardWeights:
        """Defaults updated by ``weights`` (a mapping, a RewardWeights or None)."""
        if weights is None:
            return cls()
        if isinstance(weights, RewardWeights):
            return weights
        if not isinstance(weights, Mapping):
            raise TypeError(f"rewards: must be a mapping of reward terms to numbers, got "
                            f"{short(weights)} ({type(weights).__name__})")
        known = {f.name for f in dataclasses.fields(cls)}
        values = {}
        for key, value in weights.items():
            if key not in known:
                raise ValueError(f"rewards.{shown(str(key))}: unknown reward term (known: "
                                 f"{', '.join(sorted(known))})")
            # strict: a string ("1") or a boolean is no weight, though float() takes both
            if isinstance(value, (bool, np.bool_)) or not isinstance(
                    value, (int, float, np.integer, np.floating)):
                raise TypeError(f"rewards.{key}: must be a number, got {short(value)} "
                                f"({type(value).__name__})")
            try:
                v = float(value)
            except OverflowError:
                raise ValueError(f"rewards.{key}: must be finite, got {short(value)}") from None
            if not np.isfinite(v):
                raise ValueError(f"rewards.{key}: must be finite, got {short(value)}")
            values[key] = v
        return cls(**values)


def step_rewards(cfg: Config, w: RewardWeights, old: State, new: State,
                 vehicles: np.ndarray) -> np.ndarray:
    """(B, A) rewards of the step ``old -> new`` for the vehicles ``vehicles`` (A,)."""
    N = old.n_prey

    # --- predators ---------------------------------------------------------------
    kills = new.kills                                               # (B, P) this step
    x0, x1 = old.pos[:, :N], new.pos[:, :N]
    p0, p1 = old.pos[:, N:], new.pos[:, N:]
    active = in_play(old.alive, old.escaped)                               # (B, N)
    d0 = norm(x0[:, None] - p0[:, :, None])                         # (B, P, N)
    quarry = np.argmin(np.where(active[:, None], d0, np.inf), axis=-1)
    q0 = np.take_along_axis(x0, quarry[..., None], axis=1)          # (B, P, 2)
    q1 = np.take_along_axis(x1, quarry[..., None], axis=1)
    hunting = active.any(axis=1)[:, None, None]
    q0 = np.where(hunting, q0, old.home)
    q1 = np.where(hunting, q1, old.home)
    closing = norm(q0 - p0) - norm(q1 - p1)
    killed = old.alive & ~new.alive
    escaped = ~old.escaped & new.escaped
    r_pred = (w.capture * kills + w.team_capture * kills.sum(axis=1, keepdims=True)
              + w.team_escape * escaped.sum(axis=1, keepdims=True) + w.closing * closing
              + w.hunting * cfg.sim.dt * hunting[..., 0])

    # --- prey --------------------------------------------------------------------
    d1 = norm(x1 - new.food[:, None])
    there = at_food(cfg, new)
    ending = (~old.done & new.done)[:, None]
    r_prey = (w.survival * cfg.sim.dt * ~killed
              + w.food * (norm(x0 - old.food[:, None]) - d1)
              + w.at_food * cfg.sim.dt * there + w.lived * (ending & there)
              + w.death * killed + w.escape * escaped)

    return np.concatenate([r_prey, r_pred], axis=1)[:, vehicles]
