"""The state of a batch of episodes: plain arrays with a leading batch axis ``B``.

Vehicles (prey first, then predators) share the pose arrays, so the navigation, reference
and control layers run over all ``M = N + P`` vehicles at once; ``pos[:, :N]`` are the
prey, ``pos[:, N:]`` the predators. Group arrays carry the behaviours' memory. The fields,
their shapes and meanings are declared once, in :mod:`.layout` (and tabled in
docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..models.events import END_REASONS, RESOLVED, RUNNING, T_MAX  # noqa: F401
from .layout import NAMES, SHARED, buffers, pack

_FIELDS = frozenset(NAMES)
_UNKNOWN = object()


class State:
    """Arrays of a batch of episodes, one attribute per field of :data:`.layout.FIELDS`.

    ``State(n_prey=N, **arrays)`` takes every field by name, no more, no less.
    """

    def __init__(self, n_prey: int, **arrays: np.ndarray):
        if arrays.keys() != _FIELDS:
            missing, extra = _FIELDS - arrays.keys(), arrays.keys() - _FIELDS
            raise TypeError(f"State: missing {sorted(missing)}, unknown {sorted(extra)}")
        self.n_prey = n_prey
        for k in NAMES:
            setattr(self, k, arrays[k])

    def __setattr__(self, name, value):
        if name in _FIELDS:  # a field replaced: its buffers are found again
            object.__setattr__(self, "_buffers", _UNKNOWN)
        object.__setattr__(self, name, value)

    def buffers(self) -> tuple | None:
        """The packed buffers the fields are views of (:func:`.layout.buffers`), or None;
        found once, until a field is replaced (writes into the arrays keep them)."""
        if self._buffers is _UNKNOWN:
            object.__setattr__(self, "_buffers", buffers(self))
        return self._buffers

    def __getstate__(self):  # a pickled or copied state's arrays share no buffers
        return {k: v for k, v in self.__dict__.items() if k != "_buffers"}

    def __setstate__(self, d):
        object.__setattr__(self, "_buffers", _UNKNOWN)
        self.__dict__.update(d)

    @property
    def batch(self) -> int:
        return self.t.shape[0]

    @property
    def prey_pos(self) -> np.ndarray:
        return self.pos[:, : self.n_prey]

    @property
    def pred_pos(self) -> np.ndarray:
        return self.pos[:, self.n_prey:]

    def arrays(self) -> dict[str, np.ndarray]:
        """The array fields by name, in the layout's order."""
        return {k: getattr(self, k) for k in NAMES}

    def copy(self) -> "State":
        """A deep copy (every array copied; packed, :func:`.layout.pack`)."""
        return _packed(self.n_prey, self.arrays())

    def row(self, b: int) -> "State":
        """Episode ``b`` as a batch of one (copies)."""
        return _packed(self.n_prey, {k: a[b:b + 1] for k, a in self.arrays().items()})


def _packed(n_prey: int, arrays: dict) -> State:
    # a state of copies of arrays, packed
    _, views = pack(arrays)
    views.update({k: arrays[k].copy() for k in SHARED})
    return State(n_prey=n_prey, **views)


@dataclass
class Actions:
    """External commands for some vehicles, replacing their built-in behaviour.

    Attributes
    ----------
    mask : (B, M) bool
        Vehicles (prey first, then predators) that follow these commands.
    velocity : (B, M, 2), optional
        Desired velocity ``v`` for the navigation layer, fed through the same
        reference and controller as the built-in behaviours; clipped to the group's
        ``v_max``.
    inputs : (B, M, 2), optional
        Raw unicycle inputs ``(u1, u2)`` held over the step (unicycle mode only),
        saturated to the vehicle limits. Takes precedence over ``velocity``.
    """

    mask: np.ndarray
    velocity: np.ndarray | None = None
    inputs: np.ndarray | None = None


@dataclass
class Decision:
    """What the navigation layer decided in one step, before anything moves.

    ``memory`` holds the new values of the behaviours' State fields (estimates,
    alarms, predator states; :data:`.layout.DECIDED`); ``v_cmd`` (B, M, 2) the desired
    velocities of every vehicle; ``active`` (B, N) the prey in play at the start of the
    step; ``state``, the engine's: the next state, decided, that ``advance`` completes.
    """

    memory: dict
    v_cmd: np.ndarray
    active: np.ndarray
    state: "State | None" = None


def alarm_table(key: np.ndarray, pos: np.ndarray, ttl: np.ndarray, n_prey: int,
                n_pred: int) -> tuple[np.ndarray, np.ndarray]:
    """The alarm list (``alarm_key, alarm_pos, alarm_ttl``) as tables by prey and
    predator: ``pos (B, N, P, 2)`` and ``ttl (B, N, P)``, zero where nothing is known."""
    B = key.shape[0]
    tab_pos, tab_ttl = np.zeros((B, n_prey * n_pred, 2)), np.zeros((B, n_prey * n_pred))
    rows, cols = np.nonzero(key >= 0)
    tab_pos[rows, key[rows, cols]] = pos[rows, cols]
    tab_ttl[rows, key[rows, cols]] = ttl[rows, cols]
    return tab_pos.reshape(B, n_prey, n_pred, 2), tab_ttl.reshape(B, n_prey, n_pred)
