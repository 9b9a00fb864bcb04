"""The peers' ``simple_tag`` timed in turns with baitball's batch (``case="peer"``)."""

from __future__ import annotations

import statistics
import time

import numpy as np

from .episode import batch_runner
from .peers import (check_agents, peer_source, simple_tag, simple_tag_source,
                    vmas_simple_tag)
from .cases import BATCH_STEPS, PAPER_N, PAPER_P
from .timing import MAX_REPEATS, MIN_TIMED_S, make_row


def side_by_side(spec, peer_run, row: dict) -> dict:
    """Time baitball's batch case in turns with the peer's (same process, same minutes),
    so that a change of load on a shared machine hits both; set the row's ratios."""
    B = spec["batch"]
    K = spec.get("ours_steps") or BATCH_STEPS.get(B, 30)
    ours = {m: batch_runner(m, "fast", B, K) for m in ("point-mass", "unicycle")}
    walls = {"peer": [], "point-mass": [], "unicycle": []}
    least = spec.get("min_s", MIN_TIMED_S)
    while (len(walls["peer"]) < spec["repeats"]
           or sum(walls["peer"]) < least and len(walls["peer"]) < MAX_REPEATS):
        walls["peer"].append(peer_run()[0])
        for m, run in ours.items():  # ours for a quarter of the peer's time, at least once
            spent = 0.0
            while spent == 0.0 or spent < walls["peer"][-1] / 4 and len(walls[m]) < 400:
                walls[m].append(run()[0])
                spent += walls[m][-1]
    per_step = B * (PAPER_N + PAPER_P)
    peer = spec["steps"] * per_step / statistics.median(walls["peer"])
    got = {m: K * per_step / statistics.median(walls[m]) for m in ours}
    return make_row(spec, PAPER_N, PAPER_P, B, spec["steps"], walls["peer"], **row, ours_steps=K,
                    ours_agent_steps_per_s=got["point-mass"],
                    ours_unicycle_agent_steps_per_s=got["unicycle"],
                    ratio=got["point-mass"] / peer, ratio_unicycle=got["unicycle"] / peer)



def vmas_case(spec):
    import torch
    import vmas
    B, K = spec["batch"], spec["steps"]
    scenario = vmas_simple_tag()
    env = vmas.make_env(scenario, num_envs=B, device="cpu", continuous_actions=True,
                        seed=0, num_good_agents=PAPER_N, num_adversaries=PAPER_P,
                        num_landmarks=0)
    check_agents(f"vmas {vmas.__version__} {scenario}", env.n_agents)
    env.reset()
    actions = env.get_random_actions()
    for _ in range(2):
        env.step(actions)
    def run():
        t0 = time.perf_counter()
        for _ in range(K):
            env.step(actions)
        return (time.perf_counter() - t0,)

    return side_by_side(spec, run, dict(
        mode="holonomic", backend="torch-cpu", peer="VMAS simple_tag",
        peer_version=vmas.__version__, peer_source=peer_source("vmas"),
        torch_threads=torch.get_num_threads(),
        note="env.step with fixed random actions, 16 good agents v 6 adversaries, "
             "no landmarks"))


def mpe2_case(spec):
    module, where = simple_tag_source()
    simple_tag_env = simple_tag()
    K = spec["steps"]
    kw = dict(num_good=PAPER_N, num_adversaries=PAPER_P, num_obstacles=0,
              max_cycles=10 ** 9, continuous_actions=True)
    aec = spec.get("api") == "aec"
    env = simple_tag_env.env(**kw) if aec else simple_tag_env.parallel_env(**kw)
    env.reset(seed=0)
    check_agents(f"{where} {module}", len(env.agents))
    rng = np.random.default_rng(0)
    actions = {a: rng.uniform(0.0, 1.0, env.action_space(a).shape).astype(np.float32)
               for a in env.agents}

    def cycle():
        # one step of every agent: parallel_env.step once, or env.step once per agent
        if aec:
            for _ in range(len(actions)):
                env.step(actions[env.agent_selection])
        else:
            env.step(actions)

    cycle()
    def run():
        env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(K):
            cycle()
        return (time.perf_counter() - t0,)

    how = "env.step once per agent (AEC)" if aec else "parallel_env.step"
    return side_by_side(spec, run, dict(
        mode="point-mass", backend="numpy", peer=f"MPE2 simple_tag ({spec.get('api', 'parallel')})",
        peer_version=where.split()[-1], peer_source=f"{where}, {module}",
        note=f"{how} with fixed actions, 16 good v 6 adversaries, no obstacles"))
