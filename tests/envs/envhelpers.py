"""Shared helpers of the environment tests: small configurations and built-in rollouts."""

from __future__ import annotations

import numpy as np

import baitball.envs  # noqa: F401  (registers baitball/Hunt-v0)
from baitball.config import load_config

#: A small, quick configuration: 6 prey, 3 predators, point-mass, 12 s.
SMALL = {"sim.mode": "point-mass", "sim.t_max": 12.0, "prey.count": 6,
         "predators.count": 3, "prey.start.cols": 3, "predators.start.cols": 3}


def small_config(**extra):
    items = {**SMALL, **extra}
    return load_config(overrides=[f"{k}={v}" for k, v in items.items()])


def builtin_rollout(env, seed, max_steps=10_000):
    """Run a parallel env with every learner sending its built-in action.

    Returns the list of step records (state copies and the step's dicts).
    """
    obs, infos = env.reset(seed=seed)
    steps = []
    while env.agents and len(steps) < max_steps:
        agents = list(env.agents)
        actions = {a: infos[a]["builtin_action"] for a in agents}
        obs, rew, term, trunc, infos = env.step(actions)
        steps.append({"agents": agents, "obs": obs, "rewards": rew, "term": term,
                      "trunc": trunc, "infos": infos, "pos": env.core.st.pos[0].copy(),
                      "alive": env.core.st.alive[0].copy(),
                      "escaped": env.core.st.escaped[0].copy()})
    return steps


def assert_same_trajectory(steps, traj, n_prey):
    """Positions after every step equal the recorded frames bit for bit."""
    assert len(steps) == len(traj["t"]) - 1
    for k, s in enumerate(steps, start=1):
        np.testing.assert_array_equal(s["pos"][:n_prey], traj["prey_pos"][k])
        np.testing.assert_array_equal(s["pos"][n_prey:], traj["pred_pos"][k])
        np.testing.assert_array_equal(s["alive"], traj["prey_alive"][k])
        np.testing.assert_array_equal(s["escaped"], traj["prey_escaped"][k])
