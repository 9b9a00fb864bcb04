"""Tests of the diffusion ATC / LMS estimators against independent references."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest

from baitball.models.estimation import (
    RULES,
    atc_step,
    combination_weights,
    lms_init,
    lms_step,
    noisy_target,
)

# ---------------------------------------------------------------- helpers


def graph(n_nodes, edges, members=None):
    """Adjacency (1, N, N) of an undirected graph; ``members`` default all."""
    adj = np.zeros((n_nodes, n_nodes), dtype=bool)
    members = range(n_nodes) if members is None else members
    for k in members:
        adj[k, k] = True
    for k, l in edges:
        adj[k, l] = adj[l, k] = True
    return adj[None]


def reference_weights(adj, rule):
    """Sayed's rules written node by node in exact rational arithmetic."""
    n_nodes = adj.shape[0]
    members = [k for k in range(n_nodes) if adj[k, k]]
    nbrs = {k: [l for l in members if adj[l, k]] for k in members}
    n = {k: len(nbrs[k]) for k in members}
    A = [[Fraction(0)] * n_nodes for _ in range(n_nodes)]
    for k in range(n_nodes):
        if k not in members:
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


def random_graphs(rng, batch, n_nodes, radius, p_member=0.8):
    """Random geometric graphs with some non-members, shape (B, N, N)."""
    pos = rng.uniform(0.0, 3.0, (batch, n_nodes, 2))
    dist = np.sqrt(((pos[:, :, None] - pos[:, None]) ** 2).sum(-1))
    member = rng.uniform(size=(batch, n_nodes)) < p_member
    return (dist <= radius) & member[:, :, None] & member[:, None, :]


def connected_geometric_graph(rng, n_nodes, radius, side):
    """Node positions and adjacency of a connected random geometric graph."""
    while True:
        pos = rng.uniform(0.0, side, (n_nodes, 2))
        adj = np.sqrt(((pos[:, None] - pos[None]) ** 2).sum(-1)) <= radius
        seen, front = {0}, [0]
        while front:
            for l in np.flatnonzero(adj[front.pop()]):
                if l not in seen:
                    seen.add(int(l))
                    front.append(int(l))
        if len(seen) == n_nodes:
            return pos, adj


# ---------------------------------------------------------------- combination weights

PATH3 = graph(3, [(0, 1), (1, 2)])  # n = (2, 3, 2)
STAR4 = graph(4, [(0, 1), (0, 2), (0, 3)])  # centre 0: n = (4, 2, 2, 2)

HAND = {
    ("uniform", "path"): [[1 / 2, 1 / 3, 0], [1 / 2, 1 / 3, 1 / 2], [0, 1 / 3, 1 / 2]],
    ("metropolis", "path"): [[2 / 3, 1 / 3, 0], [1 / 3, 1 / 3, 1 / 3], [0, 1 / 3, 2 / 3]],
    ("relative-degree", "path"): [[2 / 5, 2 / 7, 0], [3 / 5, 3 / 7, 3 / 5], [0, 2 / 7, 2 / 5]],
    ("uniform", "star"): [
        [1 / 4, 1 / 2, 1 / 2, 1 / 2],
        [1 / 4, 1 / 2, 0, 0],
        [1 / 4, 0, 1 / 2, 0],
        [1 / 4, 0, 0, 1 / 2],
    ],
    ("metropolis", "star"): [
        [1 / 4, 1 / 4, 1 / 4, 1 / 4],
        [1 / 4, 3 / 4, 0, 0],
        [1 / 4, 0, 3 / 4, 0],
        [1 / 4, 0, 0, 3 / 4],
    ],
    ("relative-degree", "star"): [
        [4 / 10, 4 / 6, 4 / 6, 4 / 6],
        [2 / 10, 2 / 6, 0, 0],
        [2 / 10, 0, 2 / 6, 0],
        [2 / 10, 0, 0, 2 / 6],
    ],
}


@pytest.mark.parametrize("rule", RULES)
@pytest.mark.parametrize("name, adj", [("path", PATH3), ("star", STAR4)])
def test_rules_match_hand_computed_graphs(rule, name, adj):
    A = combination_weights(adj, rule)
    assert A.shape == adj.shape
    np.testing.assert_allclose(A[0], HAND[(rule, name)], rtol=0, atol=1e-15)


@pytest.mark.parametrize("rule", RULES)
def test_non_member_gets_unit_column_and_is_unused(rule):
    # Path 0-1-2 plus node 3 that is not a member; a stale link 3-1 must be ignored.
    adj = graph(4, [(0, 1), (1, 2)], members=[0, 1, 2])
    adj[0, 3, 1] = adj[0, 1, 3] = True
    A = combination_weights(adj, rule)[0]
    np.testing.assert_array_equal(A[:, 3], [0, 0, 0, 1])
    np.testing.assert_array_equal(A[3, :3], [0, 0, 0])
    np.testing.assert_allclose(A[:3, :3], HAND[(rule, "path")], rtol=0, atol=1e-15)


@pytest.mark.parametrize("rule", RULES)
def test_isolated_member_keeps_its_estimate(rule):
    A = combination_weights(graph(3, [(0, 1)]), rule)[0]
    np.testing.assert_array_equal(A[:, 2], [0, 0, 1])


@pytest.mark.parametrize("rule", RULES)
def test_rules_on_random_graphs(rule):
    rng = np.random.default_rng(7)
    adj = random_graphs(rng, batch=12, n_nodes=9, radius=1.2)
    A = combination_weights(adj, rule)
    eye = np.eye(adj.shape[1], dtype=bool)
    for b in range(adj.shape[0]):
        np.testing.assert_allclose(A[b], reference_weights(adj[b], rule), rtol=0, atol=1e-15)
        # Support only on neighbours (plus the unit diagonal of non-members).
        assert np.all(A[b][~(adj[b] | eye)] == 0.0)
    np.testing.assert_allclose(A.sum(axis=1), 1.0, rtol=0, atol=1e-14)
    assert np.all(A >= 0.0)
    if rule == "metropolis":
        np.testing.assert_array_equal(A, A.transpose(0, 2, 1))
        np.testing.assert_allclose(A.sum(axis=2), 1.0, rtol=0, atol=1e-14)


@pytest.mark.parametrize("rule", RULES)
def test_weights_batch_equals_each_alone(rule):
    rng = np.random.default_rng(11)
    adj = random_graphs(rng, batch=7, n_nodes=13, radius=1.0)
    A = combination_weights(adj, rule)
    for b in range(adj.shape[0]):
        assert np.array_equal(A[b : b + 1], combination_weights(adj[b : b + 1], rule))


def test_weights_reject_bad_input():
    with pytest.raises(ValueError):
        combination_weights(PATH3, "max-degree")
    with pytest.raises(ValueError):
        combination_weights(PATH3[0], "uniform")


# ---------------------------------------------------------------- ATC


def run_atc(A, x, w_o, kappa, mu, eps, keep_from):
    """Run ATC from the first measurement; return MSD and mean estimate per row."""
    w_o_b = np.broadcast_to(w_o, (A.shape[0], w_o.shape[-1]))
    w = noisy_target(w_o_b, x, kappa, eps[0])
    msd, mean = [], []
    for i in range(1, eps.shape[0]):
        w = atc_step(w, noisy_target(w_o_b, x, kappa, eps[i]), A, mu)
        if i >= keep_from:
            msd.append(((w - w_o) ** 2).sum(-1).mean(-1))
            mean.append(w.mean(axis=1))
    return np.mean(msd, axis=0), np.mean(mean, axis=0), w


def test_atc_cooperation_beats_going_alone_under_noise():
    rng = np.random.default_rng(2024)
    n_nodes, n_iter = 20, 500
    pos, adj = connected_geometric_graph(rng, n_nodes, radius=1.5, side=4.0)
    x = pos - 8.0  # school ~ 12 m from the food: noise std ~ 1.7 m per axis
    w_o = np.array([6.0, 6.0])
    # Rows: the three rules, then no cooperation (A = I: each node alone).
    A = np.stack([combination_weights(adj[None], r)[0] for r in RULES] + [np.eye(n_nodes)])
    xb = np.broadcast_to(x, (A.shape[0], n_nodes, 2))
    # Same draws for every row, so the rows differ only by A.
    eps = np.broadcast_to(
        rng.standard_normal((n_iter, 1, n_nodes, 2)), (n_iter, A.shape[0], n_nodes, 2)
    )
    msd, mean, _ = run_atc(A, xb, w_o, kappa=0.01, mu=0.5, eps=eps, keep_from=n_iter - 200)
    ratio = msd[-1] / msd[:-1]
    # Measured (rows in RULES order): MSD alone 1.94 m^2; ratios 6.6 (uniform),
    # 5.5 (metropolis), 6.0 (relative-degree). Seeds 1-5 gave 4.7-7.2.
    assert np.all(ratio >= 3.0), ratio
    np.testing.assert_allclose(mean, np.broadcast_to(w_o, mean.shape), rtol=0, atol=0.1)
    # Metropolis is doubly stochastic: combining keeps the node average, so it
    # equals the average of the nodes going alone (up to rounding).
    np.testing.assert_allclose(mean[RULES.index("metropolis")], mean[-1], rtol=0, atol=1e-9)


@pytest.mark.parametrize("rule", RULES)
def test_atc_noise_free_converges_exactly(rule):
    rng = np.random.default_rng(5)
    n_nodes = 20
    pos, adj = connected_geometric_graph(rng, n_nodes, radius=1.5, side=4.0)
    A = combination_weights(adj[None], rule)
    w_o = np.array([6.0, 6.0])
    w = rng.uniform(-10, 10, (1, n_nodes, 2))
    q = np.broadcast_to(w_o, w.shape)
    for _ in range(500):
        w = atc_step(w, q, A, 0.5)
    np.testing.assert_allclose(w, q, rtol=0, atol=1e-12)


def test_unmeasured_nodes_do_not_adapt():
    rng = np.random.default_rng(3)
    B, N = 2, 5
    w = rng.normal(size=(B, N, 2))
    q = rng.normal(size=(B, N, 2))
    measured = np.array([[True, False, True, False, True], [False, True, True, True, False]])
    q[~measured] = np.nan  # never read
    A = np.broadcast_to(np.eye(N), (B, N, N))  # combine is the identity: see psi
    psi = atc_step(w, q, A, 0.3, has_measurement=measured)
    np.testing.assert_array_equal(psi[~measured], w[~measured])
    np.testing.assert_allclose(psi[measured], 0.7 * w[measured] + 0.3 * q[measured], rtol=1e-15)


def test_atc_with_adaptation_weights_matches_loops():
    rng = np.random.default_rng(8)
    B, N, d = 3, 6, 2
    adj = random_graphs(rng, B, N, radius=1.5, p_member=1.0)
    A = combination_weights(adj, "metropolis")
    C = combination_weights(adj, "uniform")
    w = rng.normal(size=(B, N, d))
    q = rng.normal(size=(B, N, d))
    measured = rng.uniform(size=(B, N)) < 0.7
    q[~measured] = np.nan
    mu = rng.uniform(0.2, 0.8, (B, N))
    got = atc_step(w, q, A, mu, has_measurement=measured, C=C)
    want = np.zeros_like(w)
    for b in range(B):
        psi = w[b].copy()
        for k in range(N):
            if measured[b, k]:
                s = sum(C[b, l, k] * (q[b, l] - w[b, k]) for l in range(N)
                        if measured[b, l] and C[b, l, k] != 0)
                psi[k] = w[b, k] + mu[b, k] * s
        for k in range(N):
            want[b, k] = sum(A[b, l, k] * psi[l] for l in range(N) if A[b, l, k] != 0)
    np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)


def test_atc_identity_C_equals_default():
    rng = np.random.default_rng(9)
    B, N = 2, 7
    A = combination_weights(random_graphs(rng, B, N, 1.5), "relative-degree")
    w, q = rng.normal(size=(2, B, N, 2))
    measured = rng.uniform(size=(B, N)) < 0.6
    C = np.broadcast_to(np.eye(N), (B, N, N))
    assert np.array_equal(
        atc_step(w, q, A, 0.5, measured), atc_step(w, q, A, 0.5, measured, C=C)
    )


def test_atc_ignores_non_neighbour_values():
    # A non-member's estimate may be NaN; it must not reach anyone.
    adj = graph(4, [(0, 1), (1, 2)], members=[0, 1, 2])
    A = combination_weights(adj, "metropolis")
    w = np.arange(8.0).reshape(1, 4, 2)
    w[0, 3] = np.nan
    out = atc_step(w, w.copy(), A, 0.5)
    assert np.all(np.isfinite(out[0, :3]))
    np.testing.assert_allclose(out[0, :3], A[0, :3, :3].T @ w[0, :3], rtol=1e-15)


# ---------------------------------------------------------------- LMS (eq. 3)


def exact_range_bearing(w_o, x):
    diff = w_o - x
    d = np.sqrt((diff**2).sum(-1))
    return d, diff / d[..., None]


def test_lms_error_along_u_shrinks_by_one_minus_nu():
    rng = np.random.default_rng(4)
    B, P, nu = 2, 3, 0.3
    w_o = rng.uniform(-5, 5, (B, P, 2))
    x = rng.uniform(-5, 5, (B, P, 2))
    d, u = exact_range_bearing(w_o, x)
    w0 = w_o + rng.normal(size=(B, P, 2))
    u_perp = np.stack([-u[..., 1], u[..., 0]], axis=-1)
    along0 = ((w0 - w_o) * u).sum(-1)
    across0 = ((w0 - w_o) * u_perp).sum(-1)
    w = w0
    for i in range(1, 6):
        w = lms_step(w, x, d, u, nu)
        np.testing.assert_allclose(((w - w_o) * u).sum(-1), (1 - nu) ** i * along0,
                                   rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(((w - w_o) * u_perp).sum(-1), across0, rtol=1e-9, atol=1e-12)


def test_lms_converges_with_rotating_geometry():
    w_o = np.array([[[1.0, -2.0], [4.0, 3.0]]])  # (B=1, P=2, 2)
    w = w_o + np.array([[[3.0, -2.5], [-1.5, 2.0]]])
    err = np.sqrt(((w - w_o) ** 2).sum(-1))
    for i in range(300):
        # Predators circling the target at 0.3 rad per step: each step sees
        # the error from a new bearing. (At 0.1 rad per step the cross-range
        # error still decays, but only to ~3e-2 after 300 steps.)
        ang = 0.3 * i + np.array([0.0, 2.0])
        x = w_o + 2.5 * np.stack([np.cos(ang), np.sin(ang)], -1)
        d, u = exact_range_bearing(w_o, x)
        w = lms_step(w, x, d, u, 0.5)
        # I - nu u^T u is a contraction for 0 < nu < 2: the error never grows.
        new_err = np.sqrt(((w - w_o) ** 2).sum(-1))
        assert np.all(new_err <= err + 1e-15)
        err = new_err
    np.testing.assert_allclose(w, w_o, rtol=0, atol=1e-12)


def test_lms_tracks_under_measurement_noise():
    # The defaults of MODEL.md §5.3: range noise 0.1 m, direction noise 0.05.
    rng = np.random.default_rng(6)
    w_o = np.array([[[1.0, -2.0]]])
    w, errs = w_o + 3.0, []
    for i in range(400):
        x = w_o + 2.5 * np.array([np.cos(0.1 * i), np.sin(0.1 * i)])
        d, u = exact_range_bearing(w_o, x)
        d = d + 0.1 * rng.standard_normal(d.shape)
        u = u + 0.05 * rng.standard_normal(u.shape)
        u = u / np.sqrt((u**2).sum(-1, keepdims=True))
        w = lms_step(w, x, d, u, 0.5)
        if i >= 200:
            errs.append(np.sqrt(((w - w_o) ** 2).sum()))
    assert np.mean(errs) < 0.2


def test_lms_init_recovers_target():
    rng = np.random.default_rng(10)
    w_o = rng.uniform(-8, 8, (3, 4, 2))
    x = rng.uniform(-8, 8, (3, 4, 2))
    d, u = exact_range_bearing(w_o, x)
    np.testing.assert_allclose(lms_init(x, d, u), w_o, rtol=0, atol=1e-12)


# ---------------------------------------------------------------- noisy target


def test_noisy_target_scale():
    rng = np.random.default_rng(12)
    x = rng.uniform(-5, 5, (2, 6, 2))
    w_o = np.array([[6.0, 6.0], [-1.0, 2.0]])
    eps = rng.standard_normal(x.shape)
    q = noisy_target(w_o, x, 0.04, eps)
    dist = np.hypot(*(w_o[:, None, :] - x).transpose(2, 0, 1))
    np.testing.assert_allclose(q, w_o[:, None, :] + 0.2 * dist[..., None] * eps, rtol=1e-14)
    # A per-node target gives the same as a shared one; kappa = 0 is exact.
    full = np.broadcast_to(w_o[:, None, :], x.shape)
    assert np.array_equal(noisy_target(full, x, 0.04, eps), q)
    assert np.array_equal(noisy_target(w_o, x, 0.0, eps), full)


# ---------------------------------------------------------------- batch bit-identity


def test_atc_step_batch_equals_each_row_alone():
    rng = np.random.default_rng(13)
    B, N = 6, 17
    adj = random_graphs(rng, B, N, radius=1.1)
    A = combination_weights(adj, "metropolis")
    C = combination_weights(adj, "relative-degree")
    w, q = rng.normal(scale=5.0, size=(2, B, N, 2))
    measured = rng.uniform(size=(B, N)) < 0.8
    mu = rng.uniform(0.1, 0.9, (B, N))
    for kwargs in ({}, {"has_measurement": measured}, {"has_measurement": measured, "C": C}):
        batch = atc_step(w, q, A, mu, **kwargs)
        for b in range(B):
            one = {k: v[b : b + 1] for k, v in kwargs.items()}
            assert np.array_equal(batch[b : b + 1], atc_step(w[b : b + 1], q[b : b + 1],
                                                             A[b : b + 1], mu[b : b + 1], **one))


def test_lms_and_noise_batch_equal_each_row_alone():
    rng = np.random.default_rng(14)
    B, P = 5, 6
    w, x, u = rng.normal(scale=4.0, size=(3, B, P, 2))
    d = rng.uniform(0.5, 9.0, (B, P))
    nu = rng.uniform(0.1, 0.9, (B, P))
    eps = rng.standard_normal((B, P, 2))
    batch_lms = lms_step(w, x, d, u, nu)
    batch_q = noisy_target(w, x, 0.01, eps)
    for b in range(B):
        s = slice(b, b + 1)
        assert np.array_equal(batch_lms[s], lms_step(w[s], x[s], d[s], u[s], nu[s]))
        assert np.array_equal(batch_q[s], noisy_target(w[s], x[s], 0.01, eps[s]))
