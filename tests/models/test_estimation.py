"""Diffusion estimation (MODEL.md §4.1-4.3, §5.2-5.3): combination weights over CSR
neighbour lists, ATC, the food measurement, and the node-of-interest LMS."""

import math
from fractions import Fraction

import numpy as np
import pytest

from baitball.engine.params import option
from baitball.models import estimation as est

from neighbour_lists import csr

RULES = {"uniform": est.UNIFORM, "metropolis": est.METROPOLIS,
         "relative-degree": est.RELATIVE_DEGREE}


# ---------------------------------------------------------------- helpers


def weights(rule, member, pos, radius, list_radius=None):
    """``network_weights`` as a dense matrix ``A[l, k] = a_lk``."""
    member = np.asarray(member, dtype=np.bool_)
    ptr, idx, dist = csr(pos, radius if list_radius is None else list_radius)
    a = np.full(idx.shape[0], np.nan)
    est.network_weights(RULES[rule], member, ptr, idx, dist, radius, a)
    N = member.shape[0]
    A = np.zeros((N, N))
    for k in range(N):
        for q in range(ptr[k], ptr[k + 1]):
            A[idx[q], k] = a[q]
    return A, (ptr, idx, a)


def reference_weights(adj, member, rule):
    """Sayed's rules node by node in exact rational arithmetic; ``A[l, k]``."""
    N = adj.shape[0]
    nbrs = {k: [l for l in range(N) if member[l] and adj[l, k]] for k in range(N)
            if member[k]}
    n = {k: len(v) for k, v in nbrs.items()}
    A = [[Fraction(0)] * N for _ in range(N)]
    for k in range(N):
        if not member[k]:
            A[k][k] = Fraction(1)
            continue
        for l in nbrs[k]:
            if rule == "uniform":
                A[l][k] = Fraction(1, n[k])
            elif rule == "metropolis" and l != k:
                A[l][k] = Fraction(1, max(n[k], n[l]))
            elif rule == "relative-degree":
                A[l][k] = Fraction(n[l], sum(n[m] for m in nbrs[k]))
        if rule == "metropolis":
            A[k][k] = 1 - sum(A[l][k] for l in nbrs[k] if l != k)
    return np.array([[float(a) for a in row] for row in A])


def connected_positions(rng, n_nodes, radius, side):
    """Positions of a connected random geometric graph."""
    while True:
        pos = rng.uniform(0.0, side, (n_nodes, 2))
        adj = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1)) <= radius
        seen, front = {0}, [0]
        while front:
            for l in np.flatnonzero(adj[front.pop()]):
                if int(l) not in seen:
                    seen.add(int(l))
                    front.append(int(l))
        if len(seen) == n_nodes:
            return pos


# ---------------------------------------------------------------- schema codes


def test_codes_follow_the_schema():
    for name, code in RULES.items():
        assert option("prey.weights", name) == code
        assert option("predators.weights", name) == code
    assert option("predators.estimator", "q-lms") == est.Q_LMS
    assert option("predators.estimator", "eq3") == est.EQ3


# ---------------------------------------------------------------- weight rules


def test_weight_formulas():
    # n_k = 3, n_l = 5, total_k = 12
    assert est.weight(est.UNIFORM, 3.0, 5.0, 12.0) == 1 / 3
    assert est.weight(est.METROPOLIS, 3.0, 5.0, 12.0) == 1 / 5
    assert est.weight(est.METROPOLIS, 5.0, 3.0, 12.0) == 1 / 5
    assert est.weight(est.RELATIVE_DEGREE, 3.0, 5.0, 12.0) == 5 / 12


def test_self_weight_formulas():
    assert est.self_weight(est.METROPOLIS, 3.0, 12.0, 0.45) == pytest.approx(0.55)
    assert est.self_weight(est.UNIFORM, 4.0, 12.0, 0.45) == 0.25
    assert est.self_weight(est.RELATIVE_DEGREE, 3.0, 12.0, 0.45) == 3 / 12


# path 0-1-2 (n = 2, 3, 2) and a star with centre 0 (n = 4, 2, 2, 2), radius 1.2
PATH3 = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]
STAR4 = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [-1.0, 0.0]]
HAND = {  # A[l][k]
    ("uniform", "path"): [[1 / 2, 1 / 3, 0], [1 / 2, 1 / 3, 1 / 2], [0, 1 / 3, 1 / 2]],
    ("metropolis", "path"): [[2 / 3, 1 / 3, 0], [1 / 3, 1 / 3, 1 / 3], [0, 1 / 3, 2 / 3]],
    ("relative-degree", "path"): [[2 / 5, 2 / 7, 0], [3 / 5, 3 / 7, 3 / 5], [0, 2 / 7, 2 / 5]],
    ("uniform", "star"): [[1 / 4, 1 / 2, 1 / 2, 1 / 2], [1 / 4, 1 / 2, 0, 0],
                          [1 / 4, 0, 1 / 2, 0], [1 / 4, 0, 0, 1 / 2]],
    ("metropolis", "star"): [[1 / 4, 1 / 4, 1 / 4, 1 / 4], [1 / 4, 3 / 4, 0, 0],
                             [1 / 4, 0, 3 / 4, 0], [1 / 4, 0, 0, 3 / 4]],
    ("relative-degree", "star"): [[4 / 10, 4 / 6, 4 / 6, 4 / 6], [2 / 10, 2 / 6, 0, 0],
                                  [2 / 10, 0, 2 / 6, 0], [2 / 10, 0, 0, 2 / 6]],
}


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("name, pos", [("path", PATH3), ("star", STAR4)])
def test_network_weights_of_hand_computed_graphs(rule, name, pos):
    A, _ = weights(rule, [True] * len(pos), pos, 1.2)
    np.testing.assert_allclose(A, HAND[(rule, name)], rtol=0, atol=1e-15)
    np.testing.assert_allclose(A.sum(axis=0), 1.0, rtol=0, atol=1e-15)


@pytest.mark.parametrize("name, pos", [("path", PATH3), ("star", STAR4)])
def test_metropolis_weights_sum_to_one_and_are_symmetric(name, pos):
    A, _ = weights("metropolis", [True] * len(pos), pos, 1.2)
    np.testing.assert_allclose(A.sum(axis=0), 1.0, rtol=0, atol=1e-15)   # each node
    np.testing.assert_array_equal(A, A.T)
    np.testing.assert_allclose(A.sum(axis=1), 1.0, rtol=0, atol=1e-15)   # doubly stochastic


@pytest.mark.parametrize("rule", RULES)
def test_links_beyond_the_radius_get_no_weight(rule):
    # lists built to 2.5 (0-2 at distance 2 listed), linked only within 1.2: the path
    A, (ptr, idx, a) = weights(rule, [True] * 3, PATH3, 1.2, list_radius=2.5)
    assert idx.shape[0] == 9
    np.testing.assert_allclose(A, HAND[(rule, "path")], rtol=0, atol=1e-15)


@pytest.mark.parametrize("rule", RULES)
def test_non_member_keeps_its_estimate_and_is_unused(rule):
    # path 0-1-2 plus node 3 next to node 1 that is not a member
    pos = PATH3 + [[1.0, 0.5]]
    A, _ = weights(rule, [True, True, True, False], pos, 1.2)
    np.testing.assert_array_equal(A[:, 3], [0, 0, 0, 1])
    np.testing.assert_array_equal(A[3, :3], [0, 0, 0])
    np.testing.assert_allclose(A[:3, :3], HAND[(rule, "path")], rtol=0, atol=1e-15)


@pytest.mark.parametrize("rule", RULES)
def test_isolated_member_keeps_its_estimate(rule):
    A, _ = weights(rule, [True] * 3, [[0.0, 0.0], [1.0, 0.0], [5.0, 0.0]], 1.2)
    np.testing.assert_array_equal(A[:, 2], [0, 0, 1])


@pytest.mark.parametrize("rule", RULES)
def test_network_weights_on_random_graphs(rule):
    rng = np.random.default_rng(7)
    for _ in range(12):
        pos = rng.uniform(0.0, 3.0, (9, 2))
        member = rng.uniform(size=9) < 0.8
        A, _ = weights(rule, member, pos, 1.2, list_radius=1.6)
        adj = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1)) <= 1.2
        np.testing.assert_allclose(A, reference_weights(adj, member, rule), rtol=0, atol=1e-15)
        np.testing.assert_allclose(A.sum(axis=0), 1.0, rtol=0, atol=1e-14)
        assert np.all(A >= 0.0)
        if rule == "metropolis":
            np.testing.assert_array_equal(A, A.T)


# ---------------------------------------------------------------- adapt, combine


@pytest.mark.parametrize("rate", [0.5, 7.0, 100.0])
def test_gain_is_a_rate_per_second(rate):
    dt = 0.1
    assert est.gain(rate, dt) == pytest.approx(1 - math.exp(-rate * dt), rel=1e-15)
    assert 0 < est.gain(rate, dt) < 1
    # n steps of dt / n leave the same share of the old estimate as one step of dt: a
    # smaller dt changes how often an estimate is updated, not how fast it follows
    for n in (2, 4, 10):
        assert (1 - est.gain(rate, dt / n)) ** n == pytest.approx(1 - est.gain(rate, dt),
                                                                 rel=1e-12)
    # rate dt for small dt
    assert est.gain(rate, 1e-9) == pytest.approx(rate * 1e-9, rel=1e-6)


def test_smooth_rate_means_the_same_at_any_dt():
    # a constant true rate 2.0 seen from zero: after 1 s every dt has come the same way
    got = []
    for dt in (0.1, 0.05, 0.025):
        v = (0.0, 0.0)
        for _ in range(int(round(1.0 / dt))):
            v = est.smooth_rate(*v, 2.0 * dt, -1.0 * dt, dt, 0.3)
        got.append(v)
    np.testing.assert_allclose(got, [[2.0 * (1 - math.exp(-1 / 0.3)),
                                      -1.0 * (1 - math.exp(-1 / 0.3))]] * 3, rtol=1e-12)


def test_adapt_formula():
    assert est.adapt(1.0, -2.0, 3.0, 2.0, 0.25) == (1.5, -1.0)
    assert est.adapt(1.0, -2.0, 3.0, 2.0, 1.0) == (3.0, 2.0)
    assert est.adapt(1.0, -2.0, 3.0, 2.0, 0.0) == (1.0, -2.0)


def test_combine_is_the_weighted_sum_over_the_list():
    ptr, idx, _ = csr(PATH3, 1.2)
    a = np.array([0.6, 0.4, 0.2, 0.3, 0.5, 0.1, 0.9])   # rows: 0:{0,1} 1:{0,1,2} 2:{1,2}
    psi = np.array([[1.0, 2.0], [3.0, -1.0], [-2.0, 5.0]])
    assert est.combine(ptr, idx, a, psi, 0) == pytest.approx((0.6 + 1.2, 1.2 - 0.4))
    assert est.combine(ptr, idx, a, psi, 1) == pytest.approx((0.2 + 0.9 - 1.0, 0.4 - 0.3 + 2.5))
    assert est.combine(ptr, idx, a, psi, 2) == pytest.approx((0.3 - 1.8, -0.1 + 4.5))


def test_combine_ignores_zero_weight_entries():
    # a listed non-member's psi may be NaN; its zero weight must keep it out
    pos = PATH3 + [[1.0, 0.5]]
    A, (ptr, idx, a) = weights("metropolis", [True, True, True, False], pos, 1.2)
    psi = np.arange(8.0).reshape(4, 2)
    psi[3] = np.nan
    for k in range(3):
        got = est.combine(ptr, idx, a, psi, k)
        assert np.all(np.isfinite(got))
        assert got == pytest.approx(tuple(A[:3, k] @ psi[:3]), rel=1e-15)


# ---------------------------------------------------------------- ATC


def atc(rule_a, pos, food, x, kappa, mu, eps, keep_from):
    """Run ATC from the first measurement; returns (MSD, mean estimate) over the tail.

    ``rule_a``: a rule name, or None for no cooperation (``a_kk = 1``)."""
    N = pos.shape[0]
    if rule_a is None:
        ptr, idx, _ = csr(pos, 1.5)
        a = (idx == np.repeat(np.arange(N), np.diff(ptr))).astype(np.float64)
    else:
        _, (ptr, idx, a) = weights(rule_a, [True] * N, pos, 1.5)
    sk = math.sqrt(kappa)
    w = np.array([est.noisy_food(*food, *x[k], sk, *eps[0, k]) for k in range(N)])
    psi = np.empty((N, 2))
    msd, mean = [], []
    for i in range(1, eps.shape[0]):
        for k in range(N):
            q = est.noisy_food(food[0], food[1], x[k, 0], x[k, 1], sk, eps[i, k, 0],
                               eps[i, k, 1])
            psi[k] = est.adapt(w[k, 0], w[k, 1], q[0], q[1], mu)
        w = np.array([est.combine(ptr, idx, a, psi, k) for k in range(N)])
        if i >= keep_from:
            msd.append(((w - food) ** 2).sum(-1).mean())
            mean.append(w.mean(axis=0))
    return np.mean(msd), np.mean(mean, axis=0)


def test_atc_cooperation_beats_going_alone_under_noise():
    rng = np.random.default_rng(2024)
    n_nodes, n_iter = 20, 500
    pos = connected_positions(rng, n_nodes, radius=1.5, side=4.0)
    x = pos - 8.0                 # school ~ 12 m from the food: noise std ~ 1.7 m per axis
    food = np.array([6.0, 6.0])
    eps = rng.standard_normal((n_iter, n_nodes, 2))   # the same draws for every rule
    alone_msd, alone_mean = atc(None, pos, food, x, 0.01, 0.5, eps, n_iter - 200)
    for rule in RULES:
        msd, mean = atc(rule, pos, food, x, 0.01, 0.5, eps, n_iter - 200)
        # measured (docs/model.md §4): 5.5x (metropolis) to 6.6x (uniform)
        assert alone_msd / msd >= 3.0, (rule, alone_msd / msd)
        np.testing.assert_allclose(mean, food, rtol=0, atol=0.1)
        if rule == "metropolis":
            # doubly stochastic: combining keeps the node average, which then evolves
            # exactly as the average of the nodes alone
            np.testing.assert_allclose(mean, alone_mean, rtol=0, atol=1e-9)


@pytest.mark.parametrize("rule", RULES)
def test_atc_noise_free_converges_exactly(rule):
    rng = np.random.default_rng(5)
    N = 20
    pos = connected_positions(rng, N, radius=1.5, side=4.0)
    _, (ptr, idx, a) = weights(rule, [True] * N, pos, 1.5)
    food = (6.0, 6.0)
    w = rng.uniform(-10, 10, (N, 2))
    psi = np.empty((N, 2))
    for _ in range(300):
        for k in range(N):
            psi[k] = est.adapt(w[k, 0], w[k, 1], *food, 0.5)
        w = np.array([est.combine(ptr, idx, a, psi, k) for k in range(N)])
    np.testing.assert_allclose(w, np.broadcast_to(food, w.shape), rtol=0, atol=1e-12)


# ---------------------------------------------------------------- measurements


def test_noisy_food_scale_grows_with_distance():
    # food 5 m away, kappa = 0.04: q = w_o + 0.2 * 5 * eps
    q = est.noisy_food(6.0, 6.0, 3.0, 2.0, 0.2, 0.5, -1.5)
    assert q == pytest.approx((6.0 + 0.5, 6.0 - 1.5), rel=1e-15)
    assert est.noisy_food(6.0, 6.0, 3.0, 2.0, 0.0, 0.5, -1.5) == (6.0, 6.0)
    # at the food itself the measurement is exact
    assert est.noisy_food(6.0, 6.0, 6.0, 6.0, 0.2, 0.5, -1.5) == (6.0, 6.0)


def test_measure_target_noise_free_is_range_and_bearing():
    d, ux, uy = est.measure_target(1.0, 1.0, 4.0, 5.0, 0.1, 0.05, 0.0, 0.0, 0.0)
    assert d == 5.0
    assert (ux, uy) == pytest.approx((0.6, 0.8), rel=1e-15)
    # the measured position x^p + d u is the target: the estimate's reset
    assert (1.0 + d * ux, 1.0 + d * uy) == pytest.approx((4.0, 5.0), rel=1e-15)


def test_measure_target_noise():
    d, ux, uy = est.measure_target(1.0, 1.0, 4.0, 5.0, 0.1, 0.05, 2.0, 1.0, -3.0)
    assert d == pytest.approx(5.0 + 0.2, rel=1e-15)
    # direction: u((0.6, 0.8) + 0.05 (1, -3)) = u(0.65, 0.65)
    assert (ux, uy) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)), rel=1e-15)


# ---------------------------------------------------------------- eq. 3 and q-LMS


def exact_measurement(w_o, x):
    d = math.hypot(w_o[0] - x[0], w_o[1] - x[1])
    return d, (w_o[0] - x[0]) / d, (w_o[1] - x[1]) / d


def test_eq3_error_along_u_shrinks_by_one_minus_nu_across_unchanged():
    rng = np.random.default_rng(4)
    nu = 0.3
    for _ in range(6):
        w_o, x = rng.uniform(-5, 5, (2, 2))
        d, ux, uy = exact_measurement(w_o, x)
        w0 = w_o + rng.normal(size=2)
        along0 = (w0 - w_o) @ [ux, uy]
        across0 = (w0 - w_o) @ [-uy, ux]
        w = tuple(w0)
        for i in range(1, 6):
            w = est.lms_eq3(*w, *x, d, ux, uy, nu)
            err = np.array(w) - w_o
            assert err @ [ux, uy] == pytest.approx((1 - nu) ** i * along0, rel=1e-9, abs=1e-12)
            assert err @ [-uy, ux] == pytest.approx(across0, rel=1e-9, abs=1e-12)


def test_eq3_converges_to_a_fixed_target_with_rotating_geometry():
    w_o = np.array([1.0, -2.0])
    w = tuple(w_o + [3.0, -2.5])
    err = math.hypot(*(np.array(w) - w_o))
    for i in range(300):
        # a predator circling the target at 0.3 rad per step: each step a new bearing
        x = w_o + 2.5 * np.array([math.cos(0.3 * i), math.sin(0.3 * i)])
        w = est.lms_eq3(*w, *x, *exact_measurement(w_o, x), 0.5)
        # I - nu u u^T is a contraction for 0 < nu < 2: the error never grows
        new = math.hypot(*(np.array(w) - w_o))
        assert new <= err + 1e-15
        err = new
    assert w == pytest.approx(tuple(w_o), abs=1e-12)


def test_eq3_tracks_under_measurement_noise():
    # the defaults of MODEL.md §5.3: range noise 0.1 m, direction noise 0.05
    rng = np.random.default_rng(6)
    w_o = (1.0, -2.0)
    w, errs = (4.0, 1.0), []
    for i in range(400):
        x = (w_o[0] + 2.5 * math.cos(0.1 * i), w_o[1] + 2.5 * math.sin(0.1 * i))
        d, ux, uy = est.measure_target(*x, *w_o, 0.1, 0.05, *rng.standard_normal(3))
        w = est.node_of_interest(est.EQ3, *w, *x, d, ux, uy, 0.5)
        if i >= 200:
            errs.append(math.hypot(w[0] - w_o[0], w[1] - w_o[1]))
    assert np.mean(errs) < 0.2


def test_q_lms_shrinks_the_whole_error_by_one_minus_nu():
    # unlike eq. 3, the q-form corrects across the measured direction too
    w_o, x = np.array([2.0, 1.0]), np.array([-1.0, 0.5])
    d, ux, uy = exact_measurement(w_o, x)
    e0 = np.array([0.7, -1.9])
    w = tuple(w_o + e0)
    for i in range(1, 8):
        w = est.node_of_interest(est.Q_LMS, *w, *x, d, ux, uy, 0.4)
        np.testing.assert_allclose(np.array(w) - w_o, 0.6 ** i * e0, rtol=1e-9, atol=1e-13)


def test_node_of_interest_dispatch():
    args = (0.3, -1.0, 2.0, 2.0, 3.1, 0.6, -0.8, 0.5)
    assert est.node_of_interest(est.EQ3, *args) == est.lms_eq3(*args)
    w = est.node_of_interest(est.Q_LMS, *args)
    # q = x^p + d u = (3.86, -0.48)
    assert w == pytest.approx((0.3 + 0.5 * (3.86 - 0.3), -1.0 + 0.5 * (-0.48 + 1.0)), rel=1e-14)


# ---------------------------------------------------------------- smooth_rate


def test_smooth_rate_is_a_first_order_filter_in_seconds():
    tau, c = 2.0, (0.4, -0.3)   # a school moving steadily: its x^g changes by c dt
    v = est.smooth_rate(0.0, 0.0, c[0] * 0.1, c[1] * 0.1, 0.1, tau)
    np.testing.assert_allclose(v, np.multiply(c, 1 - math.exp(-0.1 / tau)), rtol=1e-14)
    # the same time in two half steps gives the same estimate: the rate is per second
    h = est.smooth_rate(0.0, 0.0, c[0] * 0.05, c[1] * 0.05, 0.05, tau)
    h = est.smooth_rate(*h, c[0] * 0.05, c[1] * 0.05, 0.05, tau)
    np.testing.assert_allclose(h, v, rtol=1e-12)
    # and it converges to the rate
    for _ in range(400):
        v = est.smooth_rate(*v, c[0] * 0.1, c[1] * 0.1, 0.1, tau)
    np.testing.assert_allclose(v, c, rtol=1e-8)


# ---------------------------------------------------------------- noise held in time


@pytest.mark.parametrize("dt, per", [(0.1, 1), (0.05, 2), (0.025, 4), (0.02, 5)])
def test_noise_window_holds_whole_steps_of_hold_seconds(dt, per):
    # the engine's clock: t = round(steps dt, 10)
    got = [est.noise_window(round(k * dt, 10), dt, 0.1) for k in range(2000)]
    assert got == [k // per for k in range(2000)]


def test_noise_window_of_long_steps_and_of_no_hold():
    # steps longer than a window are each in a window of their own; hold 0 is one
    # window a step
    assert [est.noise_window(0.2 * k, 0.2, 0.1) for k in range(4)] == [1, 3, 5, 7]
    assert [est.noise_window(round(0.05 * k, 10), 0.05, 0.0) for k in range(5)] == \
        [0, 1, 2, 3, 4]


def test_held_keys_are_distinct_for_every_pair_and_kind():
    N, P = 5, 3
    keys = [est.held_key(est.FOOD, N, P, k, 0) for k in range(N)]
    keys += [est.held_key(est.THREAT, N, P, k, q) for k in range(N) for q in range(P)]
    keys += [est.held_key(kind, N, P, q, n) for kind in (est.SIGHT, est.TARGET)
             for q in range(P) for n in range(N)]
    assert sorted(keys) == list(range(N + 3 * N * P))


def test_held_noise_keeps_a_draw_while_measured_within_its_window():
    old_key = np.array([3, 7, 12])
    old = np.array([[1.0, 2.0, 3.0, 5.0], [4.0, 5.0, 6.0, 5.0], [7.0, 8.0, 9.0, 4.0]])
    new_key, new = np.full(4, -1), np.zeros((4, 4))
    fresh = (-1.0, -2.0, -3.0)
    # measured at the last step in this window (5): held
    assert est.held_noise(old_key, old, new_key, new, 0, 7, 5, *fresh) == (4.0, 5.0, 6.0)
    # measured at the last step, in the window before: fresh
    assert est.held_noise(old_key, old, new_key, new, 1, 12, 5, *fresh) == fresh
    # not measured at the last step: fresh
    assert est.held_noise(old_key, old, new_key, new, 2, 8, 5, *fresh) == fresh
    # this step's list: each key with what it used and the window
    assert new_key.tolist() == [7, 12, 8, -1]
    np.testing.assert_array_equal(new[:3], [[4, 5, 6, 5], [-1, -2, -3, 5], [-1, -2, -3, 5]])


# ------------------------------------------------------------------------- focus


def _focus(g, xs, w):
    xs = np.asarray(xs, float)
    return np.array(est.focus(g[0], g[1], xs[:, 0].copy(), xs[:, 1].copy(), 0, len(xs), w))


def test_focus_is_the_mean_of_a_whole_school_within_reach():
    xs = [[-1.0, 0.0], [1.0, 0.0], [0.0, 1.5]]
    np.testing.assert_allclose(_focus((0.2, 0.1), xs, 2.0), [0.0, 0.5], atol=1e-15)


def test_focus_takes_the_part_within_reach_of_the_estimate():
    # a school split in two, 10 m apart: x^g near the left part sees it alone
    left, right = [[-5.0, 0.0], [-5.0, 1.0]], [[5.0, 0.0], [5.0, 1.0], [6.0, 0.0]]
    np.testing.assert_allclose(_focus((-4.0, 0.0), left + right, 2.0), [-5.0, 0.5])
    np.testing.assert_allclose(_focus((4.5, 0.5), left + right, 2.0), [16 / 3, 1 / 3])


def test_focus_between_the_parts_moves_onto_the_nearer():
    # none within w of x^g: the part about the prey nearest it
    xs = [[-5.0, 0.0], [-5.0, 1.0], [4.0, 0.0], [4.0, 1.0]]
    np.testing.assert_allclose(_focus((0.0, 0.0), xs, 2.0), [4.0, 0.5])
