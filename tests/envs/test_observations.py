"""Observations against a second, loop-per-agent implementation of the documented layout."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.envs import parallel_env
from baitball.envs.observations import ObsSpec

from envhelpers import SMALL

KW = {k.replace(".", "__"): v for k, v in {**SMALL, "sim.t_max": 60.0}.items()}


def reference_observation(env, name):
    """The documented observation of ``name``, written out agent by agent."""
    cfg, st, mem = env.cfg, env.core.st, env.core.dec.memory
    spec = env.core.obs_spec
    N, P = cfg.prey.count, cfg.predators.count
    i = env.core.vehicles[env.possible_agents.index(name)]
    me_pred = i >= N
    pos, vel, th = st.pos[0], st.vel[0], st.theta[0]
    if spec.radius is not None:
        r_prey = r_pred = spec.radius
    elif me_pred:
        r_prey, r_pred = cfg.predators.r_sense, cfg.predators.r_comm
    else:
        r_prey, r_pred = cfg.prey.r_c, cfg.prey.r_d
    out = [pos[i, 0], pos[i, 1], math.cos(th[i]), math.sin(th[i]), vel[i, 0], vel[i, 1],
           min(st.t[0] / cfg.sim.t_max, 1.0), float(me_pred)]
    for group, k, r in ((range(N), spec.k_prey, r_prey), (range(N, N + P), spec.k_predators, r_pred)):
        cands = []
        for j in group:
            if j == i or (j < N and not (st.alive[0, j] and not st.escaped[0, j])):
                continue
            d = math.hypot(*(pos[j] - pos[i]))
            if d <= r:
                cands.append((d, j))
        cands.sort()
        for slot in range(k):
            if slot < len(cands):
                j = cands[slot][1]
                out += [*(pos[j] - pos[i]), *(vel[j] - vel[i]), 1.0]
            else:
                out += [0.0] * 5
    if me_pred:
        l = i - N
        has = mem["target"][0, l] >= 0
        out += [*(mem["xg"][0, l] - pos[i]),
                *((mem["wp"][0, l] - pos[i]) if has else (0.0, 0.0)),
                *(mem["vw"][0, l] if has else (0.0, 0.0)), float(has)]
    else:
        # the alarm list's entries of prey i: k * P + p
        entries = {int(e) - i * P: j for j, e in enumerate(mem["alarm_key"][0])
                   if i * P <= e < (i + 1) * P}
        known = [(math.hypot(*(mem["alarm_pos"][0, j] - pos[i])), p)
                 for p, j in entries.items() if mem["alarm_ttl"][0, j] > 1e-9]
        thr = (mem["alarm_pos"][0, entries[min(known)[1]]] - pos[i]) if known else (0.0, 0.0)
        out += [*(mem["w"][0, i] - pos[i]), *mem["vg"][0, i], *thr, float(bool(known))]
    return np.array(out, dtype=np.float32)


@pytest.mark.parametrize("options", [{}, {"k_prey": 8, "k_predators": 1},
                                     {"obs_radius": 2.5, "k_prey": 2}])
def test_observations_match_reference(options):
    env = parallel_env(learners="all", **options, **KW)
    obs, infos = env.reset(seed=4)
    seen_threat = seen_target = 0
    for step in range(600):
        if step >= 120 and seen_threat > 0 and seen_target > 0:
            break
        for a in env.agents:
            np.testing.assert_allclose(obs[a], reference_observation(env, a), rtol=0, atol=1e-6)
            assert obs[a] in env.observation_space(a)
        lay = env.observation_layout
        seen_threat += sum(obs[a][lay["estimates"]][-1] for a in env.agents if a.startswith("prey"))
        seen_target += sum(obs[a][lay["estimates"]][-1] for a in env.agents if a.startswith("pred"))
        obs, *_ , infos = env.step({a: infos[a]["builtin_action"] for a in env.agents})
        if not env.agents:
            break
    # the steps covered both flags (a threat seen by some prey, a predator with a target)
    assert seen_threat > 0 and seen_target > 0


def test_padding_when_few_neighbours():
    env = parallel_env(learners="prey", k_prey=10, **KW)
    obs, _ = env.reset(seed=0)
    lay = env.observation_layout
    prey = obs["prey_0"][lay["prey"]].reshape(10, 5)
    assert prey[:, 4].sum() <= 5                 # at most the 5 other prey
    assert np.all(prey[prey[:, 4] == 0] == 0)    # padding rows are zeros
    d = np.hypot(prey[:, 0], prey[:, 1])[prey[:, 4] == 1]
    assert np.all(np.diff(d) >= 0)               # nearest first


def test_layout_and_dim():
    spec = ObsSpec(k_prey=3, k_predators=2)
    lay = spec.layout()
    assert spec.dim == 8 + 5 * 5 + 7
    assert lay["estimates"].stop == spec.dim
    low, high = spec.bounds()
    assert low.shape == (spec.dim,)
    with pytest.raises(ValueError, match="k_prey"):
        ObsSpec(k_prey=-1)
    with pytest.raises(ValueError, match="obs_radius"):
        ObsSpec(radius=0.0)
