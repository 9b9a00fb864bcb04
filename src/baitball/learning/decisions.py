"""A team's decisions: the free parameters of its behaviour that a policy may learn.

The paper fixes the pod's state machine (MODEL.md §5: chase, encircle, trap, attack) but
not the numbers its transitions and targets are written with: when an attack is given up,
how tight the trap is, how far ahead the chase aims, what the pod does after an attack.
MODEL.md chose them once, by hand. Those choices are the pod's tactics, and a policy may
learn them: a policy file may carry ``decisions``, values of the keys of :data:`SPACE`
for its own team, with which that team flies wherever the policy flies
(:meth:`baitball.learning.policy.Policy.configure`). What the team cannot do by its
decisions is fixed: its speed, its senses, its estimators, when it goes home.

Each decision is a coordinate of the unit cube for a learner (:func:`encode`,
:func:`decode`): a number linearly between its bounds, a choice by equal bins.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..config import merge, nest, to_dict, validate


@dataclass(frozen=True)
class Decision:
    """One free parameter: a number within ``[low, high]``, or one of ``choices``."""

    low: float = 0.0
    high: float = 1.0
    choices: tuple = ()

    def decode(self, u: float):
        u = min(max(float(u), 0.0), 1.0)
        if self.choices:
            return self.choices[min(int(u * len(self.choices)), len(self.choices) - 1)]
        return self.low + u * (self.high - self.low)

    def encode(self, value) -> float:
        if self.choices:
            return (self.choices.index(value) + 0.5) / len(self.choices)
        return (float(value) - self.low) / (self.high - self.low)

    def check(self, key: str, value) -> None:
        if self.choices:
            if value not in self.choices:
                raise ValueError(f"{key}: {value!r} is not one of {', '.join(self.choices)}")
            return
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"{key}: expected a number, got {type(value).__name__}")
        if not (math.isfinite(value) and self.low <= value <= self.high):
            raise ValueError(f"{key}: {value!r} is not within [{self.low:g}, {self.high:g}]")


#: The decisions a team may learn, ``section.key`` of the configuration (MODEL.md §5's
#: symbols), with the bounds a learner searches within; the paper's values (the
#: configuration's defaults) lie inside them
SPACE: dict[str, dict[str, Decision]] = {
    "predators": {
        "predators.after_attack": Decision(choices=("chase", "encircle-near")),
        "predators.t_attack": Decision(2.0, 15.0),   # longest attack [s]
        "predators.r3": Decision(0.3, 2.0),          # trap radius r3
        "predators.lambda": Decision(0.5, 3.0),      # lambda^p, the gain of v^d
        "predators.t_lead": Decision(0.0, 20.0),     # how far ahead S0 aims [s]
        "predators.t_wait": Decision(0.0, 120.0),    # a closed ring's wait for open water
        "predators.r2": Decision(2.1, 3.5),          # encircle radius r2 (above prey r_d)
        "predators.ring_tol": Decision(0.3, 2.0),    # ring closed within this of r2
        "predators.gap_tol": Decision(0.0, 1.0),     # ... with gaps at most this wide
    },
}


def space(team: str) -> dict[str, Decision]:
    """The decisions of ``team`` (``predators``; ``prey`` and ``all`` have none yet)."""
    return SPACE.get(team, {})


def check(decisions: dict, team: str) -> dict:
    """``decisions`` if every key is one of ``team``'s and every value within its
    bounds; ValueError naming the first that is not."""
    known = space(team)
    for key, value in decisions.items():
        if key not in known:
            raise ValueError(f"decisions.{key}: not a decision of the {team} team (known: "
                             f"{', '.join(known) or 'none'})")
        known[key].check(f"decisions.{key}", value)
    return decisions


def current(cfg, team: str) -> dict:
    """The values of ``team``'s decisions in ``cfg``."""
    data = to_dict(cfg)
    out = {}
    for key in space(team):
        section, name = key.split(".")
        out[key] = data[section][name]
    return out


def encode(decisions: dict, team: str) -> np.ndarray:
    """``decisions`` (all of ``team``'s, in :data:`SPACE`'s order) as unit-cube
    coordinates."""
    return np.array([d.encode(decisions[k]) for k, d in space(team).items()])


def decode(u, team: str) -> dict:
    """Unit-cube coordinates ``u`` as ``team``'s decisions (clipped to the cube)."""
    return {k: d.decode(x) for (k, d), x in zip(space(team).items(), u)}


def describe(decisions: dict) -> str:
    """``decisions`` on one line, numbers to three digits."""
    return ", ".join(f"{k} {v:.3g}" if isinstance(v, float) else f"{k} {v}"
                     for k, v in decisions.items())


def apply(cfg, decisions: dict):
    """``cfg`` with ``decisions`` set (a new, validated :class:`~baitball.config.Config`;
    ``cfg`` itself when there are none)."""
    if not decisions:
        return cfg
    data = to_dict(cfg)
    for key, value in decisions.items():
        data = merge(data, nest(key, value))
    return validate(data)
