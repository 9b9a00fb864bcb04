"""Distributed and single-node estimators: diffusion ATC and the LMS of eq. 3.

The prey school is a mobile adaptive network (Tu & Sayed 2011): each node ``k``
keeps an estimate ``w_k`` of a common target ``w^o`` (the food, or for the
predators the prey centre of gravity) and refines it by diffusion
adapt-then-combine (ATC, Cattivelli & Sayed 2010)::

    psi_k = w_k + mu * sum_l c_lk (q_l - w_k)      # adapt
    w_k   = sum_l a_lk psi_l                       # combine

Each predator also tracks its own prey of interest alone, with the LMS update of
the paper's eq. 3 (:func:`lms_step`).

Conventions
-----------
* Every array carries a leading batch axis ``B``: graphs ``(B, N, N)``, node
  vectors ``(B, N, d)``, node scalars ``(B, N)``.
* Weight matrices are indexed ``A[b, l, k] = a_lk``: the weight node ``k``
  gives to node ``l``'s value. Column ``k`` holds node ``k``'s weights, so
  columns sum to one (left-stochastic ``A``).
* No randomness and no I/O: noise draws are passed in.

Every sum over nodes or vector components is an explicit left-to-right
accumulation of elementwise products, never a BLAS product or an
``np.sum`` whose reduction order numpy may pick by shape. Row ``b`` of a batch
is therefore bit-for-bit the result of computing that row alone, which is what
makes a seeded run independent of its batch size.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "RULES",
    "atc_step",
    "combination_weights",
    "lms_init",
    "lms_step",
    "noisy_target",
]

#: Combination rules understood by :func:`combination_weights`.
RULES = ("uniform", "metropolis", "relative-degree")


def _node_param(value, shape: tuple[int, int], name: str) -> np.ndarray:
    """A step size given as a scalar or per node ``(B, N)``, ready to scale ``(B, N, d)``."""
    value = np.asarray(value, dtype=np.float64)
    if value.ndim == 0:
        return value
    try:
        return np.broadcast_to(value, shape)[..., None]
    except ValueError:
        raise ValueError(
            f"{name} must be a scalar or broadcastable to {shape}, got shape {value.shape}"
        ) from None


def combination_weights(adj: np.ndarray, rule: str = "metropolis") -> np.ndarray:
    """Combination matrix ``A`` (``a_lk``) of a batch of graphs.

    Parameters
    ----------
    adj : ndarray of bool, shape (B, N, N)
        Symmetric adjacency. ``adj[b, k, k]`` is True iff node ``k`` is a
        member of the network (alive, not escaped); ``adj[b, l, k]`` for
        ``l != k`` is True iff both are members and neighbours. Entries that
        touch a non-member are ignored.
    rule : {"uniform", "metropolis", "relative-degree"}
        Sayed's combination rules, with ``n_k = |N_k|`` counting ``k`` itself:

        * ``"uniform"``: ``a_lk = 1 / n_k`` for ``l in N_k``.
        * ``"metropolis"``: ``a_lk = 1 / max(n_k, n_l)`` for neighbours
          ``l != k``, ``a_kk = 1 - sum_{l != k} a_lk``. Symmetric on a
          symmetric graph, hence doubly stochastic.
        * ``"relative-degree"``: ``a_lk = n_l / sum_{m in N_k} n_m``.

    Returns
    -------
    A : ndarray of float, shape (B, N, N)
        ``A[b, l, k] = a_lk``, zero outside ``N_k``; every column sums to one.
        A non-member ``k`` gets column ``e_k`` (``a_kk = 1``): it keeps its own
        estimate, and since every other column is zero in row ``k`` nobody
        uses it.

    Raises
    ------
    ValueError
        If ``adj`` is not ``(B, N, N)`` or ``rule`` is not in :data:`RULES`.
    """
    adj = np.asarray(adj, dtype=bool)
    if adj.ndim != 3 or adj.shape[1] != adj.shape[2]:
        raise ValueError(f"adj must have shape (B, N, N), got {adj.shape}")
    if rule not in RULES:
        raise ValueError(f"unknown combination rule {rule!r}; expected one of {RULES}")
    n_nodes = adj.shape[1]
    eye = np.eye(n_nodes, dtype=bool)

    member = adj[:, eye]  # (B, N): the diagonal
    # Drop links to non-members so that a stale entry cannot leak a dead
    # node's estimate into the network.
    link = adj & member[:, :, None] & member[:, None, :]
    n = link.sum(axis=1)  # n_k, integer: exact whatever the order
    n_f = n.astype(np.float64)

    if rule == "uniform":
        with np.errstate(divide="ignore", invalid="ignore"):
            A = np.where(link, 1.0 / n_f[:, None, :], 0.0)
    elif rule == "metropolis":
        off = link & ~eye
        with np.errstate(divide="ignore"):
            A = np.where(off, 1.0 / np.maximum(n_f[:, :, None], n_f[:, None, :]), 0.0)
        A[:, eye] = 1.0 - A.sum(axis=1)
    else:  # relative-degree
        deg = np.where(link, n_f[:, :, None], 0.0)  # n_l at (l, k) for l in N_k
        total = deg.sum(axis=1)  # sum_{m in N_k} n_m (integers: exact)
        with np.errstate(divide="ignore", invalid="ignore"):
            A = np.where(link, deg / total[:, None, :], 0.0)

    # Non-members keep their own estimate (Metropolis already gives 1 there).
    A[:, eye] = np.where(member, A[:, eye], 1.0)
    return A


def _combine(A: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """``w_k = sum_l a_lk psi_l``.

    Terms with ``a_lk = 0`` are dropped rather than multiplied by zero, so a
    non-neighbour's value (even NaN or inf) cannot reach ``w_k``. The sum runs over a
    non-contiguous axis, which numpy reduces elementwise in index order: each batch
    row gets the same result alone or in a batch.
    """
    a = A[..., None]  # (B, l, k, 1)
    with np.errstate(invalid="ignore", over="ignore"):
        return np.where(a != 0.0, a * psi[:, :, None, :], 0.0).sum(axis=1)


def atc_step(
    w: np.ndarray,
    q: np.ndarray,
    A: np.ndarray,
    mu,
    has_measurement: np.ndarray | None = None,
    C: np.ndarray | None = None,
) -> np.ndarray:
    """One diffusion adapt-then-combine step (mobile form of Tu & Sayed).

    Adapt, then combine (MODEL.md §4.2)::

        psi_k = w_k + mu * sum_l c_lk (q_l - w_k)
        w_k   = sum_l a_lk psi_l

    Parameters
    ----------
    w : ndarray, shape (B, N, d)
        Current estimates ``w_{k,i-1}``.
    q : ndarray, shape (B, N, d)
        This step's measurements ``q_{k,i}`` of the target (noisy positions,
        see :func:`noisy_target`). Rows of unmeasured nodes are never read, so
        they may hold anything, NaN included.
    A : ndarray, shape (B, N, N)
        Combination weights, ``A[b, l, k] = a_lk`` (:func:`combination_weights`).
    mu : float or ndarray of shape (B, N)
        Adaptation step ``mu`` (per node ``mu_k`` if an array). For the
        default ``C = I`` the adapt step is stable for ``0 < mu < 2``.
    has_measurement : ndarray of bool, shape (B, N), optional
        Which nodes measured this step; default all. A node without a
        measurement does not adapt (``psi_k = w_k``) but still combines.
    C : ndarray, shape (B, N, N), optional
        Adaptation weights ``C[b, l, k] = c_lk``. None (the default) means
        ``C = I``: ``psi_k = w_k + mu (q_k - w_k)``, so nodes exchange only
        their intermediate estimates ``psi``, never raw data ``q``. With a
        ``C``, a measured node ``k`` sums over the measured ``l`` with
        ``c_lk != 0`` only; the weights are not renormalised, so missing data
        shrinks the effective step to ``mu * sum c_lk`` over what arrived.

    Returns
    -------
    w_new : ndarray, shape (B, N, d)
        ``w_{k,i}``.
    """
    w = np.asarray(w, dtype=np.float64)
    q = np.asarray(q, dtype=np.float64)
    A = np.asarray(A, dtype=np.float64)
    if w.ndim != 3 or q.shape != w.shape:
        raise ValueError(f"w and q must share a shape (B, N, d), got {w.shape} and {q.shape}")
    B, N, _ = w.shape
    if A.shape != (B, N, N):
        raise ValueError(f"A must have shape {(B, N, N)}, got {A.shape}")
    mu = _node_param(mu, (B, N), "mu")
    if has_measurement is None:
        measured = np.ones((B, N), dtype=bool)
    else:
        measured = np.asarray(has_measurement, dtype=bool)
        if measured.shape != (B, N):
            raise ValueError(f"has_measurement must have shape {(B, N)}, got {measured.shape}")

    with np.errstate(invalid="ignore", over="ignore"):
        if C is None:
            step = q - w
        else:
            C = np.asarray(C, dtype=np.float64)
            if C.shape != (B, N, N):
                raise ValueError(f"C must have shape {(B, N, N)}, got {C.shape}")
            c = C[..., None]  # (B, l, k, 1): c_lk
            use = (c != 0.0) & measured[:, :, None, None]
            step = np.where(use, c * (q[:, :, None, :] - w[:, None, :, :]), 0.0).sum(axis=1)
        psi = np.where(measured[:, :, None], w + mu * step, w)
    return _combine(A, psi)


def lms_step(w: np.ndarray, x: np.ndarray, d: np.ndarray, u: np.ndarray, nu) -> np.ndarray:
    """One LMS step of the paper's eq. 3 (node of interest, one predator alone).

    ``w <- w + nu * u^T [d - u (w - x)]``: the linear model ``d = u (w^o - x)``
    of a range ``d`` along a unit direction ``u``. With exact ``d`` and ``u``
    the error ``w - w^o`` is multiplied by ``I - nu u^T u``: its component
    along ``u`` shrinks by ``1 - nu ||u||^2``, the cross-range component is
    untouched, so it decays only as the geometry turns.

    Parameters
    ----------
    w : ndarray, shape (B, P, 2)
        Current estimates ``w_{l,i-1}`` of each predator's target.
    x : ndarray, shape (B, P, 2)
        Positions ``x^p_{l,i}`` of the estimating predators.
    d : ndarray, shape (B, P)
        Measured distances ``d_l(i)`` to the targets.
    u : ndarray, shape (B, P, 2)
        Measured directions ``u_{l,i}`` (the row regressor, nominally unit).
    nu : float or ndarray of shape (B, P)
        Step size ``nu``; ``0 < nu < 2`` for unit ``u``.

    Returns
    -------
    w_new : ndarray, shape (B, P, 2)
        ``w_{l,i}``.
    """
    w = np.asarray(w, dtype=np.float64)
    x = np.asarray(x, dtype=np.float64)
    d = np.asarray(d, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    if w.ndim != 3 or x.shape != w.shape or u.shape != w.shape or d.shape != w.shape[:2]:
        raise ValueError(
            "expected w, x, u of shape (B, P, dim) and d of shape (B, P), got "
            f"{w.shape}, {x.shape}, {u.shape}, {d.shape}"
        )
    nu = _node_param(nu, w.shape[:2], "nu")
    err = d - (u * (w - x)).sum(axis=-1)  # d - u (w - x): innovation, (B, P)
    return w + nu * (u * err[..., None])


def lms_init(x: np.ndarray, d: np.ndarray, u: np.ndarray) -> np.ndarray:
    """First-measurement estimate ``w = x + d u^T`` (Tu & Sayed's ``q`` form).

    Parameters
    ----------
    x : ndarray, shape (B, P, 2)
        Positions of the estimating nodes.
    d : ndarray, shape (B, P)
        Measured distances.
    u : ndarray, shape (B, P, 2)
        Measured unit directions.

    Returns
    -------
    w : ndarray, shape (B, P, 2)
        The target position implied by one range-and-bearing measurement.
    """
    x = np.asarray(x, dtype=np.float64)
    d = np.asarray(d, dtype=np.float64)
    u = np.asarray(u, dtype=np.float64)
    return x + d[..., None] * u


def noisy_target(w_o: np.ndarray, x: np.ndarray, kappa, eps: np.ndarray) -> np.ndarray:
    """Noisy target positions ``q_k = w^o + sqrt(kappa) ||w^o - x_k|| eps_k``.

    Tu & Sayed's sensing model (MODEL.md §4.1): the noise covariance
    ``kappa ||w^o - x_k||^2 I`` grows with the node's distance to the target.

    Parameters
    ----------
    w_o : ndarray, shape (B, N, d), or (B, d) for one target per batch row
        True target ``w^o``.
    x : ndarray, shape (B, N, d)
        Node positions ``x_k``.
    kappa : float or ndarray broadcastable to (B, N)
        Noise scale ``kappa``.
    eps : ndarray, shape (B, N, d)
        Standard normal draws ``eps_k``.

    Returns
    -------
    q : ndarray, shape (B, N, d)
        Measurements ``q_k``.
    """
    x = np.asarray(x, dtype=np.float64)
    w_o = np.asarray(w_o, dtype=np.float64)
    eps = np.asarray(eps, dtype=np.float64)
    if w_o.ndim == x.ndim - 1:
        w_o = w_o[:, None, :]  # one target shared by the row's nodes
    if eps.shape != x.shape:
        raise ValueError(f"eps must have the shape of x {x.shape}, got {eps.shape}")
    diff = w_o - x
    dist = np.sqrt((diff * diff).sum(axis=-1))
    scale = np.sqrt(np.asarray(kappa, dtype=np.float64)) * dist
    return w_o + scale[..., None] * eps


def q_lms_step(w: np.ndarray, x: np.ndarray, d: np.ndarray, u: np.ndarray, nu) -> np.ndarray:
    """LMS on the measured target position ``q = x + d u^T`` (Tu & Sayed's q-form).

    ``w <- w + nu (x + d u^T - w)``. Unlike :func:`lms_step` (paper eq. 3), which corrects
    only along ``u``, this uses the measured direction too, so a cross-range error does
    not build up while the geometry turns slowly (MODEL.md §5.3, refined in
    docs/model.md). Shapes as in :func:`lms_step`.
    """
    nu = _node_param(nu, np.shape(w)[:2], "nu")
    return w + nu * (lms_init(x, d, u) - w)
