"""The networks' imperfect links in the step (docs/model.md §9): with every message
lost each node runs on its own measurements (the non-cooperative estimate, computed by
hand); a delayed message is the sender's of that many steps ago; the pod's ring uses the
positions each predator heard. With perfect links the runs are today's bit for bit
(tests/golden)."""

from __future__ import annotations

import math

import numpy as np

from baitball.config import load_config
from baitball.engine import decide, init, step

PREY = np.array([[-1.0, 0.0], [1.0, 0.0]])
PRED = np.array([[-1.0, 2.8], [0.5, 2.8]])
QUIET = ["prey.kappa=0", "prey.sigma_p=0", "predators.sigma_g=0", "predators.sigma_d=0",
         "predators.sigma_u=0", "sim.mode=point-mass", "prey.count=2", "predators.count=2",
         "prey.start.cols=2", "predators.start.cols=2"]


def _scene(*links):
    cfg = load_config("paper", overrides=QUIET + list(links))
    eng, st = init(cfg, [0], backend="fast")
    st.pos[0] = np.vstack([PREY, PRED])
    st.w[0] = [[0.0, 0.0], [10.0, 10.0]]
    st.xg[0] = [[0.0, 0.3], [0.0, -0.3]]  # both prey within the school's diameter of each
    return cfg, eng, st


def test_with_every_message_lost_each_node_runs_alone():
    cfg, eng, st = _scene("prey.links.loss=1", "predators.links.loss=1")
    dec = decide(eng, st)
    g = 1 - math.exp(-cfg.prey.mu * cfg.sim.dt)
    food = np.array(cfg.food.position)
    np.testing.assert_allclose(dec.memory["w"][0], st.w[0] + g * (food - st.w[0]),
                               rtol=0, atol=1e-12)
    gg = 1 - math.exp(-cfg.predators.mu_g * cfg.sim.dt)
    psi = st.xg[0] + gg * (PREY.mean(axis=0) - st.xg[0])
    np.testing.assert_allclose(dec.memory["xg"][0], psi, rtol=0, atol=1e-12)
    # nothing heard of the other predator: its last heard position is kept
    heard = dec.memory["heard"][0]
    np.testing.assert_array_equal(heard[0, 1], st.heard[0, 0, 1])
    np.testing.assert_array_equal(heard[0, 0], PRED[0])


def test_with_perfect_links_everyone_combines_and_hears_everyone_now():
    cfg, eng, st = _scene()
    dec = decide(eng, st)
    g = 1 - math.exp(-cfg.prey.mu * cfg.sim.dt)
    psi = st.w[0] + g * (np.array(cfg.food.position) - st.w[0])
    np.testing.assert_allclose(dec.memory["w"][0], np.repeat(psi.mean(0, keepdims=True), 2, 0),
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(dec.memory["heard"][0], np.stack([PRED, PRED]))


def test_a_delayed_message_is_the_senders_of_that_many_steps_ago():
    # prey links delayed 3 steps: after s steps, prey 0 combines prey 1's psi of step
    # s - 3 (the message history holds it), and its own of now
    cfg, eng, st = _scene("prey.links.delay=3")
    states = [st]
    for _ in range(6):
        states.append(step(eng, states[-1]))
    s = 5
    new = states[s + 1]
    H = new.msg.shape[1]
    assert H == 4
    slot, slot_then = s % H, (s - 3) % H
    own = new.msg[0, slot, 0, 0:2]
    then = new.msg[0, slot_then, 1, 0:2]
    # the Metropolis weights of two linked nodes: 1/2 each
    np.testing.assert_allclose(new.w[0, 0], 0.5 * own + 0.5 * then, rtol=0, atol=1e-12)
    assert not np.allclose(then, new.msg[0, slot, 1, 0:2])  # a stale message indeed


def test_the_estimate_error_grows_with_the_loss():
    # the school's food-estimate error, averaged over the run, at loss 0, 0.5, 1
    from baitball.recorder import simulate
    errs = []
    for loss in (0.0, 0.5, 1.0):
        cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=40",
                                              f"prey.links.loss={loss}"])
        runs = simulate(cfg, list(range(6)), record=False)
        errs.append(np.mean([r.summary["food_estimate_error"]["mean"] for r in runs]))
    assert errs[0] < errs[1] < errs[2], errs
