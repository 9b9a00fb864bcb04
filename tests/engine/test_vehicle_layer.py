"""The vehicle layer (MODEL.md §2 REVISED): a continuous reference integrating the
navigation command, on a leash; controller sub-steps of a fixed duration; and the pod's
track of each prey, against closed forms."""

import math

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import Actions, init, step
from baitball.models import estimation


def _pair(*extra):
    return load_config("paper", overrides=[
        "sim.mode=unicycle", "prey.count=1", "predators.count=1", "prey.start.jitter=0",
        "predators.start.jitter=0", "prey.start.center=[0,0]",
        "predators.start.center=[-5,-5]", *extra])


def _commanded(cfg, v_of_t, n_steps, turn=0.0):
    """Both vehicles under the external velocity ``v_of_t(t)`` (the same for both), their
    headings turned by ``turn`` from the command's at the start; the states of every step."""
    eng, st = init(cfg, [0])
    v0 = v_of_t(0.0)
    st.theta[:] = math.atan2(v0[1], v0[0]) + turn
    st.ref[..., 2] = math.atan2(v0[1], v0[0])
    mask = np.ones((1, 2), dtype=bool)
    states = [st]
    for i in range(n_steps):
        v = np.broadcast_to(v_of_t(i * cfg.sim.dt), (1, 2, 2)).copy()
        st = step(eng, st, Actions(mask, velocity=v))
        states.append(st)
    return states


def test_the_reference_integrates_the_command():
    # a vehicle headed 90 deg off a constant command: the reference runs ahead along the
    # command, x_r = x_0 + t v, while the vehicle turns to catch it
    cfg = _pair("vehicle.lead_max=100")
    v = np.array([0.6, -0.3])
    states = _commanded(cfg, lambda t: v, 80, turn=math.pi / 2)
    x0 = states[0].pos[0]
    for i, s in enumerate(states):
        np.testing.assert_allclose(s.ref[0, :, :2], x0 + i * cfg.sim.dt * v, atol=1e-12)
        np.testing.assert_allclose(s.ref[0, :, 2], math.atan2(v[1], v[0]), atol=1e-15)
    # the vehicle lags at first, then closes the gap
    lag = [np.hypot(*(s.ref[0, :, :2] - s.pos[0]).T).max() for s in states]
    assert lag[3] > 0.05 and lag[-1] < 0.2 * max(lag)
    # and the tracking error is real: what the vehicle lags, step by step
    assert states[3].err_pos[0].min() > 0.01


def test_the_reference_is_held_on_its_leash():
    cfg = _pair("vehicle.lead_max=0.2")
    v = np.array([1.0, 0.0])
    states = _commanded(cfg, lambda t: v, 15, turn=math.pi)  # facing away: a U-turn
    lead = np.array([np.hypot(*(s.ref[0, :, :2] - s.pos[0]).T) for s in states])
    assert lead.max() <= 0.2 + 1e-12
    assert np.isclose(lead.max(), 0.2)  # it binds during the turn
    # on the leash the reference is dragged, so it falls behind x_0 + t v
    assert states[-1].ref[0, 0, 0] < states[0].pos[0, 0, 0] + 15 * cfg.sim.dt * v[0] - 0.1


def test_a_vehicle_under_a_smooth_command_converges_in_dt():
    # a command turning at 0.5 rad/s: the path at dt and dt / 2 differs less and less (the
    # command is held over each step, so the error is first order in dt); the controller
    # sub-step is the same 0.01 s throughout
    T, dts = 10.0, [0.1, 0.05, 0.025, 0.0125]
    end = []
    for dt in dts:
        cfg = _pair(f"sim.dt={dt}", "vehicle.h=0.0125")
        states = _commanded(cfg, lambda t: 0.8 * np.array([math.cos(0.5 * t),
                                                           math.sin(0.5 * t)]),
                            int(round(T / dt)), turn=0.5)
        end.append(states[-1].pos[0, 0])
    d = [np.linalg.norm(end[i] - end[i + 1]) for i in range(len(dts) - 1)]
    assert d[1] < 0.7 * d[0] and d[2] < 0.7 * d[1]


@pytest.mark.parametrize("n", [1, 5])
def test_the_pods_track_of_a_prey_follows_its_measurements(n):
    # noise-free measurements of a prey held still: the track closes the gap by
    # 1 - gain(mu_g, dt) a step (closed form), whatever it started from
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "predators.sigma_g=0",
                                          "sim.t_max=5"])
    eng, st = init(cfg, [0])
    N = st.n_prey
    off = np.array([0.7, -0.4])
    st.xm[:] = st.pos[:, :N] + off
    mask = np.zeros((1, st.pos.shape[1]), dtype=bool)
    mask[:, :N] = True
    x = st.pos[:, :N].copy()
    for _ in range(n):
        st = step(eng, st, Actions(mask, velocity=np.zeros(st.pos.shape)))
    np.testing.assert_array_equal(st.pos[:, :N], x)
    keep = (1 - estimation.gain(cfg.predators.mu_g, cfg.sim.dt)) ** n
    np.testing.assert_allclose(st.xm - x, np.broadcast_to(keep * off, x.shape), atol=1e-12)
