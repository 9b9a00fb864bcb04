"""Edge cases handled on purpose (docs/reliability.md, "Edge cases").

Each test builds the corner case, checks every step with the invariants of the
property suite (:func:`baitball_strategies.check_state`, ``check_step``) and then
the behaviour the model prescribes for it, from MODEL.md or a closed form.
Cost: about 15 s in all on two shared cores.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.config import ConfigError, load_config
from baitball.engine import Actions, init, step
from baitball.geometry import norm
from baitball.models import control, planar
from baitball.models.spacing import spacing_separation
from baitball.models.predators import RETURN, S0, S1, S3
from baitball.engine.state import RESOLVED, T_MAX

from baitball_strategies import check_state, check_step, run

wrap = np.vectorize(planar.wrap)


def _separation(x, r):
    """s_k of every agent of ``x`` (n, 2), all of them neighbours of all."""
    n = x.shape[0]
    ptr = np.arange(0, n * n + 1, n)
    idx = np.tile(np.arange(n), n)
    dist = np.linalg.norm(x[idx] - np.repeat(x, n, axis=0), axis=1)
    member = np.ones(n, dtype=np.bool_)
    return np.array([spacing_separation(k, x, ptr, idx, dist, member, r, 0.0, r)[2:]
                     for k in range(n)])

MODES = ["point-mass", "unicycle"]


def _cfg(*overrides: str):
    return load_config(overrides=list(overrides))


def _steps(cfg, eng, st, n, actions=None):
    """``n`` checked steps; returns every state."""
    out = [st]
    for _ in range(n):
        new = step(eng, st, actions)
        check_state(cfg, new)
        check_step(cfg, st, new)
        out.append(new)
        st = new
    return out


# -- one prey, one predator -------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_one_prey(mode):
    """A school of one: no spacing term (alone), and the hunt still resolves."""
    cfg = _cfg("prey.count=1", f"sim.mode={mode}", "sim.t_max=120")
    states = run(cfg, [0])
    last = states[-1]
    assert last.end_reason[0] == RESOLVED
    assert (~last.alive).sum() + last.escaped.sum() == 1
    # until a threat shows up, a lone prey with exact sensing forages straight at the
    # food: v = lambda h(food - x) (delta = s = 0 alone, v^g starts at zero), held to the
    # command's limit
    cfg = _cfg("prey.count=1", "sim.mode=point-mass", "prey.kappa=0", "prey.beta=0",
               "prey.start.center=[-5.0, 0.0]", "predators.start.center=[6.0, -7.0]",
               "food.position=[5.0, 0.0]")
    eng, st = init(cfg, [3])
    food = np.asarray(cfg.food.position)
    for st_next in _steps(cfg, eng, st, 20)[1:]:
        x0 = st.prey_pos
        z = food - x0   # h(z): z, scaled down to unit length where longer
        expected = cfg.prey.lambda_ * z / np.maximum(norm(z), 1.0)[..., None]
        # then held to the command's limit v_max / u1_margin
        v_cmd = cfg.prey.v_max / cfg.vehicle.u1_margin
        expected *= np.minimum(1.0, v_cmd / norm(expected))[..., None]
        np.testing.assert_allclose(st_next.vel_cmd[:, :1], expected, rtol=1e-12, atol=1e-12)
        st = st_next


@pytest.mark.parametrize("mode", MODES)
def test_one_predator(mode):
    """A pod of one: the ring of one closes, it attacks in turn (rr % 1) and kills."""
    cfg = _cfg("predators.count=1", f"sim.mode={mode}", "sim.t_max=60")
    states = run(cfg, [0])
    modes = {int(s.mode[0, 0]) for s in states}
    assert {S0, S1, S3} <= modes
    last = states[-1]
    assert last.attacks[0] >= 1
    assert (~last.alive).sum() >= 1
    assert (last.killer[~last.alive] == 0).all()
    # with nobody else on the ring the encircle direction is a seeded coin
    assert np.isin(np.array([s.c2[0, 0] for s in states]), (-1.0, 1.0)).all()


def test_one_prey_one_predator():
    cfg = _cfg("prey.count=1", "predators.count=1", "sim.mode=unicycle", "sim.t_max=100")
    last = run(cfg, [0])[-1]
    assert last.done[0]
    assert (~last.alive).sum() + last.escaped.sum() + (last.alive & ~last.escaped).sum() == 1


# -- starts ----------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_prey_starting_inside_the_kill_radius(mode):
    """Alive at t = 0 (nothing is judged before the first step), killed by the first."""
    cfg = _cfg(f"sim.mode={mode}", "prey.count=4", "predators.count=2",
               "prey.start.center=[5.0, -6.0]", "prey.start.spacing=0.05",
               "prey.start.jitter=0", "predators.start.jitter=0",
               "predators.start.center=[5.0, -6.0]", "predators.start.spacing=0.1")
    eng, st = init(cfg, [0])
    check_state(cfg, st, first=True)
    assert st.alive.all()
    d0 = norm(st.prey_pos[:, :, None] - st.pred_pos[:, None]).min(axis=-1)
    assert (d0 < cfg.prey.r_kill).all()
    st1 = _steps(cfg, eng, st, 1)[-1]
    assert not st1.alive.any()
    np.testing.assert_array_equal(st1.kill_time, np.full((1, 4), cfg.sim.dt))
    # each kill is credited to the predator nearest the prey along the step
    assert st1.kills.sum() == 4
    assert set(st1.killer[0]) <= {0, 1}


@pytest.mark.parametrize("group", ["prey", "predators"])
def test_a_start_outside_the_arena_is_refused(group):
    with pytest.raises(ConfigError, match=rf"^{group}\.start: a start position .* outside "
                       r"the arena \[-10, 10\]\^2"):
        _cfg(f"{group}.start.center=[-12.0, -12.0]")
    with pytest.raises(ConfigError, match="within 0.3 m of its edge"):  # 3 x the jitter
        _cfg(f"{group}.start.center=[-9.4, 0.0]", f"{group}.start.spacing=0.3",
             f"{group}.start.jitter=0.1")


def _outside(cfg, st):
    # st with every prey moved 2 m beyond the south-west corner of the arena (a state
    # no configuration starts: prey that left the arena before the first step)
    A, N = cfg.sim.arena, cfg.prey.count
    st.pos[:, :N] += -(A + 2.0) - st.pos[:, :N].max(axis=1, keepdims=True)
    return st


@pytest.mark.parametrize("mode", MODES)
def test_all_prey_outside_the_arena(mode):
    """They escape at the first step, nobody is killed, the predators go home and
    the survivors fly back to the food: the episode resolves."""
    cfg = _cfg(f"sim.mode={mode}", "sim.t_max=200")
    eng, st = init(cfg, [0])
    states = _steps(cfg, eng, _outside(cfg, st), int(round(cfg.sim.t_max / cfg.sim.dt)))
    st1, last = states[1], states[-1]
    assert st1.escaped.all() and st1.alive.all()
    np.testing.assert_array_equal(st1.escape_time, np.full((1, 16), cfg.sim.dt))
    # escaped prey are invisible: no prey left to hunt, every predator returns
    assert (states[2].mode == RETURN).all()
    assert last.end_reason[0] == RESOLVED
    assert last.alive.all() and last.escaped.all()
    food = np.asarray(cfg.food.position)
    # 16 survivors cannot all fit within food_tol: within their school's radius + r / 2
    reach = cfg.prey.r * math.sqrt(16 * math.sqrt(3) / (2 * math.pi)) + cfg.prey.r / 2
    assert (norm(last.prey_pos - food) <= reach).all()
    assert (norm(last.pred_pos - last.home) <= cfg.sim.home_tol).all()


@pytest.mark.parametrize("n", [2, 3, 16])
def test_coincident_agents_are_pushed_apart(n):
    """u(0) has no direction: coincident bodies get opposite pushes of full strength
    ``r`` per pair (a fixed direction per pair), never NaN and never nothing."""
    s = _separation(np.zeros((n, 2)), 1.0)
    assert np.isfinite(s).all()
    np.testing.assert_allclose(s.sum(axis=0), 0.0, atol=1e-12)   # action = reaction
    assert (norm(s) > 0).all()
    if n == 2:
        np.testing.assert_allclose(norm(s), 1.0)                    # (r - 0) u
        np.testing.assert_allclose(s[0], -s[1])
    # two coincident, one apart: the usual term from the third, the tie-break between
    # the pair
    s = _separation(np.array([[0.0, 0.0], [0.0, 0.0], [0.5, 0.0]]), 1.0)
    np.testing.assert_allclose(s[2], [1.0, 0.0])                    # 2 x 0.5 pushed +x
    np.testing.assert_allclose(s[0] + s[1], [-1.0, 0.0])


@pytest.mark.parametrize("mode", MODES)
@pytest.mark.parametrize("who", ["all", "prey-and-predators-apart"])
def test_coincident_agents(mode, who):
    """Zero distances everywhere: u(0) = 0, so no NaN; agents on a predator die."""
    cfg = _cfg(f"sim.mode={mode}", "sim.t_max=10")
    eng, st = init(cfg, [0])
    N = cfg.prey.count
    if who == "all":
        st.pos[:] = 0.0
    else:
        st.pos[:, :N] = [-3.0, -3.0]
        st.pos[:, N:] = [3.0, 3.0]
        st.home[:] = [3.0, 3.0]
    st.wp[:] = st.pos[:, N:]
    states = _steps(cfg, eng, st, int(round(cfg.sim.t_max / cfg.sim.dt)))
    if who == "all":
        assert not states[1].alive.any()
        assert (states[1].killer >= 0).all()
    else:
        assert states[1].alive.all()
        # noise and the food pull break the tie: the school spreads out
        x = states[-1].prey_pos[0]
        assert norm(x[:, None] - x[None]).max() > 0.1
        xp = states[-1].pred_pos[0]
        assert norm(xp[:, None] - xp[None]).max() > 0.1


@pytest.mark.parametrize("mode", MODES)
def test_a_predator_already_at_home(mode):
    """Returning from home: ``h(0) = 0``, so it stays put with its heading held.

    Every prey has escaped before the first step (outside the arena), so the pod has
    nothing to hunt and returns at once, from its start: its home.
    """
    cfg = _cfg(f"sim.mode={mode}", "sim.t_max=60")
    eng, st = init(cfg, [0])
    st = _outside(cfg, st)
    st.escaped[:] = True
    st.escape_time[:] = 0.0
    N = cfg.prey.count
    states = _steps(cfg, eng, st, 40)
    for s in states[1:]:
        assert (s.mode == RETURN).all()
        np.testing.assert_array_equal(s.pred_pos, st.home)
        np.testing.assert_array_equal(s.vel[:, N:], 0.0)
        np.testing.assert_array_equal(s.vel_cmd[:, N:], 0.0)
        # the heading is held, not reset by atan2(0, 0)
        np.testing.assert_array_equal(s.theta[:, N:], st.theta[:, N:])


# -- time step ---------------------------------------------------------------------------

@pytest.mark.parametrize("mode", MODES)
def test_dt_at_its_largest_allowed_value(mode):
    cfg = _cfg(f"sim.mode={mode}", "sim.dt=0.5", "sim.t_max=150")
    last = run(cfg, [0])[-1]
    assert last.done[0]
    assert last.t[0] <= cfg.sim.t_max
    assert last.end_reason[0] in (RESOLVED, T_MAX)
    with pytest.raises(ConfigError, match="sim.dt"):
        _cfg("sim.dt=0.5000001")


@pytest.mark.parametrize("mode", MODES)
def test_a_fast_pass_at_the_largest_dt_still_kills(mode):
    """At dt = 0.5 a predator moves 0.65 m a step, more than 2 r_kill: a pass that
    starts and ends outside the kill radius kills along the path (MODEL.md §4.7)."""
    cfg = _cfg(f"sim.mode={mode}", "sim.dt=0.5", "prey.count=1", "predators.count=1",
               "prey.start.jitter=0", "predators.start.jitter=0", "prey.start.center=[0.0, 0.0]",
               "predators.start.center=[-0.33, 0.0]", "vehicle.u1_margin=1")  # at v_max
    eng, st = init(cfg, [0])
    st.theta[:] = 0.0
    st.ref[..., 2] = 0.0
    v = np.array([[[0.0, 0.0], [1.3, 0.0]]])
    act = Actions(mask=np.ones((1, 2), dtype=bool), velocity=v)
    if mode == "unicycle":
        act = Actions(mask=np.ones((1, 2), dtype=bool), inputs=v)  # (u1, u2) = (1.3, 0)
    st1 = step(eng, st, act)
    check_step(cfg, st, st1)
    check_state(cfg, st1)
    end = norm(st1.prey_pos - st1.pred_pos)[0, 0]
    assert end > cfg.prey.r_kill and 0.33 > cfg.prey.r_kill
    assert not st1.alive[0, 0] and st1.killer[0, 0] == 0


# -- controllers -------------------------------------------------------------------------

@pytest.mark.parametrize("eps", [0.0, 0.05])
def test_u2_exactly_zero_in_the_paper_law(eps):
    """``u2 = k1 theta_e + omega_d = 0`` exactly: ``1/u2`` is replaced by
    ``u2/(u2^2 + eps^2)``, which is 0 at ``u2 = 0`` (also for the exact law, eps = 0).
    Then ``psi = 0``, ``chi = x_e`` and ``u1 = v_d + k2 x_e``."""
    k1, k2 = 0.8, 0.5
    x_e, y_e = np.array([0.3, -1.0, 0.0]), np.array([0.2, 0.7, 0.0])
    theta_e = np.array([0.0, 0.25, -0.5])
    omega_d = -k1 * theta_e  # u2 = 0 exactly
    v_d = 0.7
    u1, u2 = np.vectorize(control.paper)(x_e, y_e, theta_e, v_d, omega_d, k1, k2, eps)
    np.testing.assert_array_equal(u2, 0.0)
    assert np.isfinite(u1).all()
    # psi = v_d sin(theta_e) * 0 + 0 * y_e = 0
    np.testing.assert_allclose(u1, v_d * np.cos(theta_e) + k2 * x_e, rtol=0, atol=1e-15)
    V = np.vectorize(control.lyapunov_paper)(x_e, y_e, theta_e, v_d, omega_d, k1, k2, eps)
    assert np.isfinite(V).all()


def test_u2_exactly_zero_in_a_run_with_the_exact_law():
    """Straight flight under the exact paper law (eps = 0): u2 = 0 at the first
    sub-step of every vehicle; the run stays finite."""
    cfg = _cfg("controller.kind=paper", "controller.paper.eps=0", "sim.t_max=20",
               "prey.start.jitter=0", "predators.start.jitter=0")
    eng, st = init(cfg, [0])
    # heading already on the reference, straight command: theta_e = omega_d = 0
    v = np.zeros(st.pos.shape)
    v[..., 0] = 0.5
    st.theta[:] = 0.0
    st.ref[..., 2] = 0.0  # the reference on the vehicle, heading along the command
    act = Actions(mask=np.ones(st.theta.shape, dtype=bool), velocity=v)
    st1 = step(eng, st, act)
    check_state(cfg, st1)
    # a straight reference tracked from on the reference: exact straight motion
    np.testing.assert_allclose(st1.pos - st.pos, np.broadcast_to([0.05, 0.0], st.pos.shape),
                               atol=1e-12)
    run(cfg, [0])  # and the whole episode, every step checked


@pytest.mark.parametrize("kind", sorted(control.CONTROLLERS))
def test_a_reference_with_zero_speed(kind):
    """``v = 0``: theta_d is held, omega_d = 0, the reference sits on the vehicle and
    stays there, so u1 = 0: the vehicle never moves; the paper's and Jiang-Nijmeijer's
    laws turn it in place towards theta_d, Kanayama's (u2 proportional to v_d) holds its
    heading."""
    cfg = _cfg("sim.mode=unicycle", f"controller.kind={kind}", "sim.t_max=10")
    eng, st = init(cfg, [0])
    st.ref[..., 2] = wrap(st.theta + 0.6)  # a pending turn
    theta_d = np.vectorize(control.command_heading)(0.0, 1.0, st.ref[..., 2], cfg.sim.v_eps)
    omega_d = np.vectorize(control.command_rate)(0.0, theta_d, st.ref[..., 2], cfg.sim.dt,
                                                 cfg.vehicle.tau_omega)
    np.testing.assert_array_equal(omega_d, 0.0)
    np.testing.assert_array_equal(theta_d, st.ref[..., 2])
    act = Actions(mask=np.ones(st.theta.shape, dtype=bool), velocity=np.zeros(st.pos.shape))
    states = _steps(cfg, eng, st, 10, act)
    for s in states[1:]:
        np.testing.assert_array_equal(s.pos, st.pos)
        np.testing.assert_array_equal(s.ref, st.ref)
    err = np.stack([np.abs(wrap(s.ref[..., 2] - s.theta)) for s in states])
    if kind == "kanayama":
        # u2 = omega_d + v_d (ky y_e + kth sin theta_e) = 0: no turn without speed
        np.testing.assert_array_equal(states[-1].theta, st.theta)
    else:
        # u2 = k theta_e (+ omega_d = 0): turning in place towards theta_d
        assert (np.diff(err, axis=0) <= 1e-12).all()
        assert err[-1].max() < 0.5 * err[0].max()
