"""Degenerate schools: what a learned school must beat on the figures of merit.

Each flies every prey in play by one fixed rule, in place of the paper's forage and
evade (docs/learning.md, "Figures of merit"); the pod is the paper's:

==========  ============================================================================
``leave``   out across its nearest edge of the arena at ``v_max``, at once: no kill, and
            no prey-second at the food while it is out
``hold``    hovers where it is (its start, far from the food) until the pod takes it
``edge``    flies to the nearest point ``margin`` inside the arena's edge and hovers there
==========  ============================================================================

A :class:`Degenerate` is a pilot for :func:`baitball.recorder.simulate` (``pilot(state,
decision)``), as a learned policy's :class:`~.team.Pilot` is, so the same figures of
merit (:func:`baitball.learning.evaluate.episode_stats`) score both.
"""

from __future__ import annotations

import numpy as np

from ..engine import Actions
from ..models.events import in_play

#: The degenerate schools, by name
KINDS = ("leave", "hold", "edge")


def nearest_edge(x: np.ndarray, arena: float) -> tuple[np.ndarray, np.ndarray]:
    """For positions ``x`` (..., 2) in the square of half side ``arena``: the outward
    unit normal of the nearest edge (..., 2), and the distance to it (...)."""
    ax = np.abs(x)
    axis = np.argmax(ax, axis=-1)  # the coordinate nearest its edge
    side = np.where(np.take_along_axis(x, axis[..., None], -1)[..., 0] >= 0, 1.0, -1.0)
    normal = np.zeros_like(x)
    np.put_along_axis(normal, axis[..., None], side[..., None], -1)
    return normal, arena - ax.max(axis=-1)


class Degenerate:
    """The degenerate school ``kind`` (:data:`KINDS`) as a pilot of the prey in play.

    Parameters
    ----------
    cfg : Config
    kind : {"leave", "hold", "edge"}
    margin : float
        ``edge``: how far inside the arena's edge the prey hover [m].
    gain : float
        ``edge``: the desired velocity toward the hover point per metre [1/s], held to
        ``v_max``.
    """

    def __init__(self, cfg, kind: str, margin: float = 0.5, gain: float = 1.0):
        if kind not in KINDS:
            raise ValueError(f"kind: {kind!r} is not one of {', '.join(KINDS)}")
        self.kind, self.margin, self.gain = kind, margin, gain
        self.arena, self.v_max = cfg.sim.arena, cfg.prey.v_max

    def velocity(self, x: np.ndarray) -> np.ndarray:
        """The desired velocity (..., 2) of prey at ``x`` (..., 2)."""
        if self.kind == "hold":
            return np.zeros_like(x)
        normal, gap = nearest_edge(x, self.arena)
        if self.kind == "leave":
            return self.v_max * normal
        d = normal * (gap - self.margin)[..., None]  # to the hover point, along the normal
        n = np.linalg.norm(d, axis=-1, keepdims=True)
        return d * np.minimum(self.gain, self.v_max / np.maximum(n, 1e-12))

    def __call__(self, st, dec) -> Actions:
        N = st.n_prey
        mask = np.zeros(st.pos.shape[:2], dtype=bool)
        mask[:, :N] = in_play(st.alive, st.escaped)
        velocity = np.zeros(st.pos.shape)
        velocity[:, :N] = self.velocity(st.prey_pos)
        return Actions(mask, velocity=velocity)
