"""Play the hunt with a random, a scripted and the paper's policy, and compare them.

The learners are one side (``--side predators`` or ``prey``); the other side follows
the paper's behaviour. Three policies drive the learners:

- ``random``: uniform desired velocities from the action space;
- ``scripted``: predators pursue the nearest prey they see at full speed (pure pursuit,
  no ring, no turns); prey flee the nearest predator they see and otherwise fly to their
  own food estimate. Both read only their observation;
- ``paper``: the built-in behaviour (``info["builtin_action"]``), which replays
  ``baitball run`` exactly.

Run from the repository root (point-mass mode by default, for speed)::

    python examples/random_and_scripted.py --side predators --seeds 3
    python examples/random_and_scripted.py --side prey --mode unicycle
"""

from __future__ import annotations

import argparse

import numpy as np

from baitball.envs import parallel_env


def scripted_action(env, agent, obs):
    """Pure pursuit for a predator, flee-or-forage for a prey, from the observation."""
    lay = env.observation_layout
    v_max = env.action_space(agent).high[0]
    if agent.startswith("predator"):
        prey = obs[lay["prey"]].reshape(-1, 5)
        target = prey[0, :2] if prey[0, 4] else obs[lay["estimates"]][:2]  # else x^g
        direction = target
    else:
        pred = obs[lay["predators"]].reshape(-1, 5)
        est = obs[lay["estimates"]]
        direction = -pred[0, :2] if pred[0, 4] else est[:2]              # else food
    n = np.hypot(*direction)
    return (v_max * direction / n if n > 0 else np.zeros(2)).astype(np.float64)


def play(env, policy, seed, rng):
    obs, infos = env.reset(seed=seed)
    for a in env.possible_agents:
        env.action_space(a).seed(int(rng.integers(2**31)))
    total = 0.0
    while env.agents:
        if policy == "random":
            actions = {a: env.action_space(a).sample() for a in env.agents}
        elif policy == "scripted":
            actions = {a: scripted_action(env, a, obs[a]) for a in env.agents}
        else:
            actions = {a: infos[a]["builtin_action"] for a in env.agents}
        obs, rewards, _, _, infos = env.step(actions)
        total += sum(rewards.values())
    st = env.core.st
    # t_left: when the last learner left the game (the episode may go on without them)
    return {"return": total, "killed": int((~st.alive[0]).sum()),
            "escaped": int(st.escaped[0].sum()), "t_left": float(st.t[0])}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--side", choices=("predators", "prey"), default="predators")
    p.add_argument("--mode", choices=("point-mass", "unicycle"), default="point-mass")
    p.add_argument("--seeds", type=int, default=3, help="episodes per policy (seeds 0..n-1)")
    p.add_argument("--t-max", type=float, default=120.0, help="episode time limit [s]")
    args = p.parse_args(argv)
    env = parallel_env(learners=args.side, sim__mode=args.mode, sim__t_max=args.t_max)
    rng = np.random.default_rng(0)
    print(f"learners: {args.side} ({len(env.possible_agents)} agents), {args.mode}, "
          f"t_max {args.t_max:g} s")
    print(f"{'policy':<9} {'return':>9} {'killed':>7} {'escaped':>8} {'t_left':>7}")
    for policy in ("random", "scripted", "paper"):
        res = [play(env, policy, seed, rng) for seed in range(args.seeds)]
        mean = {k: np.mean([r[k] for r in res]) for k in res[0]}
        print(f"{policy:<9} {mean['return']:>9.1f} {mean['killed']:>7.1f} "
              f"{mean['escaped']:>8.1f} {mean['t_left']:>7.1f}")
    env.close()
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
