"""Step throughput of the learning environments, beside MPE2's simple_tag.

Reports agent-steps per second (one acting agent advanced by one step) with random
actions drawn in advance, so only the environments' ``step`` is timed:

- baitball's PettingZoo parallel env, every agent learning (6 predators, 16 prey), in
  point-mass and in unicycle mode (10 controller sub-steps a step);
- baitball's vector env over the engine batch (``num_envs`` episodes in one step), also
  as ``gymnasium.make_vec("baitball/Hunt-v0", num_envs=256)`` (the predator team);
- MPE2 ``simple_tag`` (continuous actions), at its default size (3 adversaries, 1
  good agent) and at baitball's (6 adversaries, 16 good agents): the newest
  ``simple_tag_v<N>`` the installed MPE2 ships (1.2 renamed v3 to v4), named in the output.

MPE2 is optional: ``pip install mpe2`` (it is imported only here). Without it the MPE2
rows say "not installed"; with an MPE2 that ships no ``simple_tag`` they say so and the
script exits 1. Run from the repository root::

    python benchmarks/env_throughput.py [--seconds 3] [--json results.json]
"""

from __future__ import annotations

import argparse
import json
import platform
import sys
import time

import numpy as np


def _timed(step, seconds):
    """Call ``step()`` (returning the agents it advanced) for about ``seconds``."""
    n_agents = n_steps = 0
    t0 = time.perf_counter()
    while True:
        n_agents += step()
        n_steps += 1
        el = time.perf_counter() - t0
        if el >= seconds:
            return n_agents / el, n_steps / el


def _parallel_case(env, seconds, seed=0):
    """A PettingZoo parallel env with pre-drawn uniform actions; resets are not timed."""
    rng = np.random.default_rng(seed)
    spaces = {a: env.action_space(a) for a in env.possible_agents}
    pool = {a: rng.uniform(sp.low, sp.high, size=(4096,) + sp.shape).astype(sp.dtype)
            for a, sp in spaces.items()}
    state = {"i": 0, "reset_time": 0.0}
    env.reset(seed=seed)

    def step():
        if not env.agents:
            t = time.perf_counter()
            env.reset()
            state["reset_time"] += time.perf_counter() - t
        i = state["i"] = (state["i"] + 1) % 4096
        agents = env.agents
        env.step({a: pool[a][i] for a in agents})
        return len(agents)

    t0 = time.perf_counter()
    rate, steps = _timed(step, seconds)
    # take the reset time out of the figure
    wall = time.perf_counter() - t0
    return rate * wall / max(wall - state["reset_time"], 1e-9), steps


def baitball_parallel(mode, seconds):
    from baitball.envs import parallel_env

    env = parallel_env(learners="all", sim__mode=mode)
    return _parallel_case(env, seconds)


def baitball_vector(mode, num_envs, seconds):
    from baitball.envs import HuntVectorEnv

    envs = HuntVectorEnv(num_envs, learners="all", sim__mode=mode)
    rng = np.random.default_rng(0)
    sp = envs.action_space
    pool = rng.uniform(sp.low, sp.high, size=(64,) + sp.shape)
    envs.reset(seed=0)
    state = {"i": 0}

    def step():
        state["i"] = (state["i"] + 1) % 64
        _, _, _, _, info = envs.step(pool[state["i"]])
        return int(info["present"].sum())

    return _timed(step, seconds)


def gym_make_vec(num_envs, seconds):
    import gymnasium

    import baitball.envs  # noqa: F401  (registers baitball/Hunt-v0)

    envs = gymnasium.make_vec("baitball/Hunt-v0", num_envs=num_envs)
    rng = np.random.default_rng(0)
    sp = envs.action_space
    pool = rng.uniform(sp.low, sp.high, size=(64,) + sp.shape).astype(sp.dtype)
    envs.reset(seed=0)
    agents = int(np.prod(envs.single_action_space.shape[:-1])) or 1
    state = {"i": 0}

    def step():
        state["i"] = (state["i"] + 1) % 64
        envs.step(pool[state["i"]])
        return num_envs * agents

    return _timed(step, seconds)


def mpe2_simple_tag(num_good, num_adversaries, seconds):
    """MPE2's simple_tag (:func:`baitball.bench.simple_tag`: its newest version)."""
    from baitball.bench import simple_tag

    env = simple_tag().parallel_env(num_good=num_good, num_adversaries=num_adversaries,
                                     continuous_actions=True, max_cycles=10**9)
    return _parallel_case(env, seconds)


def mpe2_found():
    """The MPE2 simple_tag the cases run.

    Returns
    -------
    tag : str or None
        Its module's name, e.g. ``"simple_tag_v4"``; None when there is none.
    note : str
        What was found (``"mpe2 1.2.0, mpe2.simple_tag_v4"``), or why nothing was.
    broken : bool
        True when MPE2 is installed but ships no simple_tag (not installed: False).
    """
    from baitball.bench import PeerScenarioMissing, simple_tag_source

    try:
        module, where = simple_tag_source()
    except ModuleNotFoundError as exc:
        return None, f"{exc.name} not installed: pip install mpe2", False
    except PeerScenarioMissing as exc:
        return None, str(exc), True
    return module.rsplit(".", 1)[-1], f"{where}, {module}", False


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seconds", type=float, default=3.0, help="time per case (default 3)")
    p.add_argument("--json", metavar="FILE", help="also write the figures to FILE")
    args = p.parse_args(argv)
    tag, mpe2_note, mpe2_broken = mpe2_found()
    label = f"MPE2 {tag or 'simple_tag'}"
    cases = [
        ("baitball parallel, point-mass, 22 agents", lambda: baitball_parallel("point-mass", args.seconds)),
        ("baitball parallel, unicycle, 22 agents", lambda: baitball_parallel("unicycle", args.seconds)),
        ("baitball vector x16, point-mass, 22 agents", lambda: baitball_vector("point-mass", 16, args.seconds)),
        ("baitball vector x64, point-mass, 22 agents", lambda: baitball_vector("point-mass", 64, args.seconds)),
        ("baitball vector x16, unicycle, 22 agents", lambda: baitball_vector("unicycle", 16, args.seconds)),
        ("gymnasium.make_vec Hunt-v0 x256, predators", lambda: gym_make_vec(256, args.seconds)),
        (f"{label}, default, 4 agents", lambda: mpe2_simple_tag(1, 3, args.seconds)),
        (f"{label}, 16 good + 6 adversaries", lambda: mpe2_simple_tag(16, 6, args.seconds)),
    ]
    rows = []
    print(f"python {platform.python_version()}, numpy {np.__version__}, {platform.machine()}")
    print(f"MPE2: {mpe2_note}")
    print(f"{'case':<46} {'agent-steps/s':>14} {'env steps/s':>12}")
    baitball_parallel("point-mass", 0.2)  # load (or compile) the kernels before timing
    for name, run in cases:
        if name.startswith("MPE2") and tag is None:
            print(f"{name:<46} {'failed' if mpe2_broken else 'skipped':>14}  ({mpe2_note})")
            continue
        agent_rate, step_rate = run()
        row = {"case": name, "agent_steps_per_s": agent_rate, "steps_per_s": step_rate}
        if name.startswith("MPE2"):
            row["peer_source"] = mpe2_note
        rows.append(row)
        print(f"{name:<46} {agent_rate:>14,.0f} {step_rate:>12,.0f}")
        sys.stdout.flush()
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=2)
    return 1 if mpe2_broken else 0  # not installed is no failure


if __name__ == "__main__":
    sys.exit(main())
