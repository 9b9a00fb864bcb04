"""Prey behaviour: a mobile adaptive network that forages, evades and self-organises.

MODEL.md §4, after Tu & Sayed (mobile adaptive networks) and El Ferik (multi-threat
evasion). Every function maps arrays with a leading batch axis ``(B, N, ...)`` to the
desired velocities of the navigation layer; nothing here draws random numbers (noise
is passed in) or knows of files.
"""

from __future__ import annotations

import numpy as np

from ..geometry import cross, differences, norm, perp, saturate_unit, unit, clip_norm


def neighbourhood(x: np.ndarray, member: np.ndarray, r_c: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Neighbourhoods ``N_k``: members within ``r_c`` of ``k``, ``k`` included.

    Returns
    -------
    adj : (B, N, N) bool, symmetric, ``adj[k, k]`` iff ``k`` is a member.
    diff : (B, N, N, 2) ``x_l - x_k``.
    dist : (B, N, N) ``||x_l - x_k||``.
    """
    diff, dist = differences(x, x)
    adj = (dist <= r_c) & member[:, :, None] & member[:, None, :]
    return adj, diff, dist


def spacing(diff: np.ndarray, dist: np.ndarray, adj: np.ndarray, r: float) -> np.ndarray:
    """Spacing term ``delta_k`` (paper eq. 2, MODEL.md §4.4), a spring of rest length ``r``.

    ``delta_k = 1/(|N_k| - 1) sum_{l in N_k, l != k} (||x_l - x_k|| - r) u(x_l - x_k)``,
    zero when alone. ``diff[..., k, l] = x_l - x_k``.
    """
    n = diff.shape[-2]
    others = adj & ~np.eye(n, dtype=bool)
    coef = np.where(others, dist - r, 0.0)
    total = (coef[..., None] * unit(diff)).sum(axis=-2)
    count = others.sum(axis=-1)[..., None]
    return np.divide(total, count, out=np.zeros_like(total), where=count > 0)


def separation(diff: np.ndarray, dist: np.ndarray, physical: np.ndarray, r: float) -> np.ndarray:
    """Short-range separation ``s_k = sum_{||x_l - x_k|| < r} (r - ||x_l - x_k||) u(x_k - x_l)``.

    Summed, not averaged (MODEL.md §4.4 DECISION): averaging dilutes close repulsion.
    ``physical`` (B, N) marks bodies that can be collided with. Coincident agents
    (``u(0) = 0`` gives no direction) are pushed apart along a fixed direction per pair,
    opposite for the two, so a stack of agents on one point spreads out instead of
    moving as one body forever.
    """
    n = diff.shape[-2]
    close = (dist < r) & physical[:, :, None] & physical[:, None, :] & ~np.eye(n, dtype=bool)
    coef = np.where(close, r - dist, 0.0)
    toward = unit(diff)
    if (close & (dist == 0)).any():
        toward = np.where((dist == 0)[..., None], _tie_directions(n), toward)
    return -(coef[..., None] * toward).sum(axis=-2)


def _tie_directions(n: int) -> np.ndarray:
    """(n, n, 2) stand-in for ``u(x_l - x_k)`` of coincident ``k, l``: antisymmetric,
    at golden-angle steps over the pairs so a stack spreads in the plane."""
    k = np.arange(n)
    ang = 2.399963229728653 * (k[:, None] + k[None, :])
    side = np.sign(k[None, :] - k[:, None])[..., None]
    return side * np.stack((np.cos(ang), np.sin(ang)), axis=-1)


def forage(x: np.ndarray, w: np.ndarray, vg: np.ndarray, push: np.ndarray, p) -> np.ndarray:
    """Foraging velocity (MODEL.md §4.5).

    ``v = lambda h(w_k - x_k) + beta v^g_k + gamma (delta_k + s_k)``, clipped to ``v_max``.
    ``push`` is ``delta_k + s_k``.
    """
    v = p.lambda_ * saturate_unit(w - x) + p.beta * vg + p.gamma * push
    return clip_norm(v, p.v_max)


def evade(x: np.ndarray, threat: np.ndarray, threat_on: np.ndarray, threat_vel: np.ndarray,
          push: np.ndarray, p) -> np.ndarray:
    """Multi-threat evasion with the fountain side (MODEL.md §4.6).

    Parameters
    ----------
    x : (B, N, 2) prey positions.
    threat : (B, N, P, 2) measured predator positions as prey ``k`` knows them.
    threat_on : (B, N, P) bool, predator ``p`` is a live threat to ``k``.
    threat_vel : (B, P, 2) predator velocities ``v_p``.
    push : (B, N, 2) ``delta_k + s_k``.

    Notes
    -----
    ``e_k = sum_p u(x_k - x_p)/||x_k - x_p||``; ``c_k = sign(e^T (v_p*)^perp)`` of the
    nearest threat ``p*``; ``v = lambda_e u(e_k + eta c_k e_k^perp) + gamma push``.
    """
    away = x[:, :, None, :] - threat
    d = norm(away)
    weight = np.divide(1.0, d, out=np.zeros_like(d), where=threat_on & (d > 0))
    e = (weight[..., None] * unit(away)).sum(axis=-2)
    nearest = np.argmin(np.where(threat_on, d, np.inf), axis=-1)
    v_near = np.take_along_axis(threat_vel, nearest[..., None], axis=1)
    # dodge to the side of the predator's track the prey is already on
    c = np.sign(cross(v_near, e))  # = e^T (v_p*)^perp
    v = p.lambda_e * unit(e + p.eta * c[..., None] * perp(e)) + p.gamma * push
    return clip_norm(v, p.v_max)


def hover_target(x: np.ndarray, arena: float, band: float) -> np.ndarray:
    """The nearest point of the band ``band`` outside the square ``[-arena, arena]^2``.

    Escaped prey hover there (MODEL.md §4.7): safe, out of the predators' sight.
    """
    edge = arena + band
    target = np.clip(x, -edge, edge)
    axis = np.argmax(np.abs(x), axis=-1)[..., None]
    on_edge = np.sign(np.take_along_axis(x, axis, axis=-1)) * edge
    np.put_along_axis(target, axis, on_edge, axis=-1)
    return target


def alarm_sources(adj: np.ndarray, dist: np.ndarray, detect: np.ndarray) -> np.ndarray:
    """For each prey ``k`` and predator ``p``, the neighbour whose measurement ``k`` uses.

    One-hop alarm (MODEL.md §4.6): ``k`` takes its own measurement when it detects ``p``
    itself, else that of its nearest neighbour that does; -1 when none does.
    ``detect`` is (B, N, P) bool; returns (B, N, P) int.
    """
    # (B, k, l, p): l is a neighbour of k (or k itself) that detects p
    cand = adj[..., None] & detect[:, None, :, :]
    score = np.where(cand, dist[..., None], np.inf)
    src = np.argmin(score, axis=2)
    return np.where(cand.any(axis=2), src, -1)
