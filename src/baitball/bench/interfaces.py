"""The learning interfaces' ``step`` (``case="env"``)."""

from __future__ import annotations

import time

from .cases import PAPER_N, PAPER_P
from .timing import make_row, repeat


def env_case(spec):
    """The learning interfaces' ``step`` with actions drawn in advance, every vehicle
    counted (one PettingZoo ``parallel_env`` episode, every agent learning; or
    ``gymnasium.make_vec("baitball/Hunt-v0")``, the pod learning)."""
    import gymnasium
    import numpy as np

    from ..envs import parallel_env
    K, B, mode = spec["steps"], spec["batch"], spec["mode"]
    rng = np.random.default_rng(0)
    if spec["api"] == "parallel":
        env = parallel_env(learners="all", sim__mode=mode)
        pool = [{a: env.action_space(a).sample() for a in env.possible_agents}
                for _ in range(K)]
        step = env.step
    else:
        env = gymnasium.make_vec("baitball/Hunt-v0", num_envs=B, sim__mode=mode)
        sp = env.action_space
        pool = rng.uniform(sp.low, sp.high, size=(K,) + sp.shape).astype(sp.dtype)
        step = env.step

    def run():
        env.reset(seed=0)
        t0 = time.perf_counter()
        for a in pool:
            step(a)
        return (time.perf_counter() - t0,)

    run()  # load the kernels
    walls = [w for w, in repeat(run, spec)]
    return make_row(spec, PAPER_N, PAPER_P, B, K, walls, api=spec["api"],
                    note=f"{spec['api']} env, {mode}, actions drawn in advance")
