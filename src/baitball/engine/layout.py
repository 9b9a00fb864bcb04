"""The state's layout, declared once: every field's name, group, dtype, shape and meaning.

Everything else is made from :data:`FIELDS`: the :class:`~.state.State` of a batch, its
zeros at ``init`` (:func:`blank`), the groups the kernels take (namedtuples of arrays:
:data:`GROUPS`, :func:`groups`), the packed buffers of the fast backend and the compiled
function that cuts them back into groups (:data:`PACKED`, :func:`unpack`), the keys the
recorder writes each frame (:data:`RECORDED`), and the table of ``docs/architecture.md``
(:func:`table`).

Shapes are written in symbols: ``B`` episodes, ``M = N + P`` vehicles (prey first),
``N`` prey, ``P`` predators, ``C`` entries of the alarm list (``N * P`` on the fast
backend, grown as needed on the sparse one), ``D`` entries of the held-noise list
(:func:`held_room` on the fast backend, grown on the sparse one), ``H`` steps of messages
(the longest link delay + 1).
"""

from __future__ import annotations

from collections import namedtuple
from typing import NamedTuple

import numpy as np
from numba import njit

F8, I8, B1, S1 = np.float64, np.int64, np.bool_, np.int8


class Field(NamedTuple):
    """One field of the state."""

    name: str
    group: str
    dtype: type
    shape: tuple
    #: its value at the start of an episode, where ``init`` does not compute one
    fill: float
    meaning: str
    #: the keys of ``trajectory.npz`` it is recorded under, each frame: one, or a field
    #: of every vehicle the prey's and the predators' (``prey_pos``, ``pred_pos``)
    record: tuple = ()


_ = Field
#: Every field of the state, by group (the order of the groups' namedtuples).
FIELDS = (
    _("t", "clock", F8, ("B",), 0.0, "time [s]"),
    _("steps", "clock", I8, ("B",), 0, "navigation steps taken"),
    _("done", "clock", B1, ("B",), False, "episode finished (frozen from then on)"),
    _("end_reason", "clock", S1, ("B",), 0, "0 running, 1 resolved, 2 t_max"),
    _("pos", "vehicles", F8, ("B", "M", 2), 0.0, "vehicle positions x",
      record=("prey_pos", "pred_pos")),
    _("theta", "vehicles", F8, ("B", "M"), 0.0, "headings theta",
      record=("prey_theta", "pred_theta")),
    _("vel", "vehicles", F8, ("B", "M", 2), 0.0, "achieved velocity over the last step",
      record=("prey_vel", "pred_vel")),
    _("vel_cmd", "vehicles", F8, ("B", "M", 2), 0.0,
      "desired velocity v of the navigation layer",
      record=("prey_vel_cmd", "pred_vel_cmd")),
    _("ref", "vehicles", F8, ("B", "M", 4), 0.0,
      "each vehicle's reference, its virtual leader (MODEL.md §2): x_r, y_r, theta_d, "
      "omega_d"),
    _("err_pos", "vehicles", F8, ("B", "M"), 0.0,
      "RMS position tracking error over the last step's sub-steps",
      record=("prey_track_err", "pred_track_err")),
    _("err_head", "vehicles", F8, ("B", "M"), 0.0,
      "RMS heading tracking error over the last step's sub-steps",
      record=("prey_head_err", "pred_head_err")),
    _("track_sq", "vehicles", F8, ("B", "M", 2), 0.0,
      "running sums of squared position / heading error"),
    _("track_n", "vehicles", F8, ("B", "M"), 0.0, "number of sub-steps in those sums"),
    _("detour", "vehicles", F8, ("B", "M"), 0.0,
      "side each vehicle goes round the obstacles near it: +1 counter-clockwise, -1 "
      "clockwise, 0 none near"),
    _("alive", "school", B1, ("B", "N"), True, "prey not killed",
      record=("prey_alive",)),
    _("escaped", "school", B1, ("B", "N"), False, "prey that left the arena",
      record=("prey_escaped",)),
    _("kill_time", "school", F8, ("B", "N"), np.nan, "time of the kill (NaN if alive)"),
    _("killer", "school", I8, ("B", "N"), -1, "predator that killed it (-1 if alive)"),
    _("escape_time", "school", F8, ("B", "N"), np.nan,
      "time of the escape (NaN if not escaped)"),
    _("w", "school", F8, ("B", "N", 2), 0.0, "food estimate w_k (ATC)",
      record=("prey_food_est",)),
    _("vg", "school", F8, ("B", "N", 2), 0.0, "school velocity estimate v^g_k (ATC)"),
    _("mode", "pod", S1, ("B", "P"), 0, "predator state S0..S3, RETURN",
      record=("pred_state",)),
    _("t_entered", "pod", F8, ("B", "P"), 0.0, "time the state was entered"),
    _("c2", "pod", F8, ("B", "P"), 1.0, "encircle direction (+1 counter-clockwise)",
      record=("pred_c2",)),
    _("target", "pod", I8, ("B", "P"), -1, "prey of interest (-1 none)",
      record=("pred_target",)),
    _("trap", "pod", I8, ("B", "P"), -1, "outlier trapped in S2 (-1 none)"),
    _("wp", "pod", F8, ("B", "P", 2), 0.0, "node-of-interest estimate w_l (paper eq. 3)",
      record=("pred_target_est",)),
    _("vw", "pod", F8, ("B", "P", 2), 0.0, "its velocity estimate v_w"),
    _("xg", "pod", F8, ("B", "P", 2), 0.0, "centre-of-gravity estimate x^g_l (ATC)",
      record=("pred_cog_est",)),
    _("vs", "pod", F8, ("B", "P", 2), 0.0,
      "the school's velocity as predator l sees it (x^g_l's)"),
    _("xm", "pod", F8, ("B", "N", 2), 0.0,
      "the pod's track of each prey: its measured positions, averaged and adapted"),
    _("heard", "pod", F8, ("B", "P", "P", 2), 0.0,
      "where predator k last heard predator l was (its own position for l = k)"),
    _("home", "pod", F8, ("B", "P", 2), 0.0, "start positions, where predators return"),
    _("kills", "pod", I8, ("B", "P"), 0, "kills by each predator in the last step"),
    _("rr", "pod", I8, ("B",), 0, "round-robin pointer of the next attacker"),
    _("attacks", "pod", I8, ("B",), 0, "attacks started"),
    _("tight", "pod", B1, ("B",), False,
      "the ring closed at r1 and tightened to r2 (until the pod chases again)"),
    _("alarm_key", "alarms", I8, ("B", "C"), -1,
      "the alarm memory as a list: k * P + p of each entry, prey k's knowledge of "
      "predator p (ascending, -1 after the last)"),
    _("alarm_pos", "alarms", F8, ("B", "C", 2), 0.0,
      "that predator's last known position, own or alarm"),
    _("alarm_ttl", "alarms", F8, ("B", "C"), 0.0, "remaining life of that knowledge [s]"),
    _("held_key", "held", I8, ("B", "D"), -1,
      "the last step's measurements as a list: the key of each observer-target pair "
      "(estimation.held_key; ascending, -1 after the last)"),
    _("held", "held", F8, ("B", "D", 4), 0.0,
      "the noise each holds in its window, and the window (sim.noise_hold)"),
    _("msg", "messages", F8, ("B", "H", "M", 4), 0.0,
      "the networks' messages of the last H steps, a ring by step (docs/model.md §9): "
      "prey psi of w_k and v^g_k, predators psi of x^g and position"),
    _("bad", "messages", B1, ("B", "M"), False, "receiver in a bad burst (Gilbert-Elliott)"),
    _("food", "food", F8, ("B", 2), 0.0, "the food's position w_o (docs/model.md §7)",
      record=("food_pos",)),
)
del _

NAMES = tuple(f.name for f in FIELDS)
#: The recorder's keys of ``trajectory.npz``, each frame: key -> (field, the vehicles it
#: takes: "prey", "pred", or None for the whole field)
RECORDED = {key: (f.name, side if "M" in f.shape else None)
            for f in FIELDS for key, side in zip(f.record, ("prey", "pred"))}
BY_NAME = {f.name: f for f in FIELDS}
#: The groups in order, each with its fields' names.
GROUP_FIELDS = {}
for _f in FIELDS:
    GROUP_FIELDS.setdefault(_f.group, []).append(_f.name)
GROUP_FIELDS = {g: tuple(n) for g, n in GROUP_FIELDS.items()}


def _namedtuple(name: str, fields) -> type:
    cls = namedtuple(name, fields)
    cls.__module__ = __name__  # pickled by reference: numba's cache keys on the type
    return cls


#: The namedtuple of each group, by group (``Clock``, ``Vehicles``, ``School``...).
GROUPS = {g: _namedtuple(g.capitalize(), names) for g, names in GROUP_FIELDS.items()}
globals().update({cls.__name__: cls for cls in GROUPS.values()})
#: The whole state as the kernels take it: a namedtuple of the groups.
Groups = _namedtuple("Groups", tuple(GROUPS))
#: The fields that are lists (keys first): the sparse backend grows them as a step needs.
LISTS = (GROUP_FIELDS["alarms"], GROUP_FIELDS["held"])
LISTED = sum(LISTS, ())
#: The fields ``decide`` writes (the behaviours' memory); ``advance`` writes the rest but
#: ``home``, which stays as ``init`` made it, and the messages, a ring written in place.
ADVANCED = ("t", "steps", "done", "end_reason", "pos", "theta", "vel", "vel_cmd", "ref",
            "err_pos", "err_head", "track_sq", "track_n", "alive", "escaped", "kill_time",
            "killer", "escape_time", "kills")
DECIDED = tuple(n for n in NAMES if n not in ADVANCED + ("home",))
#: The fields of the packed buffers, by dtype (:func:`pack`): all but the messages, which
#: the two states of a runner share.
SHARED = GROUP_FIELDS["messages"]
PACKED = tuple((dt, tuple(f.name for f in FIELDS if f.dtype is dt and f.name not in SHARED))
               for dt in (F8, I8, B1, S1))


@njit(cache=True)
def held_room(N, P):
    """Entries of the held noise a step can fill (the fast backend's ``D``): each prey's
    food, each predator's node of interest, every prey-predator pair's detection and
    sighting (``estimation.held_noise``)."""
    return N + P + 2 * N * P


def sizes(B: int, N: int, P: int, H: int, C: int, D: int) -> dict:
    """The symbols' values."""
    return {"B": B, "M": N + P, "N": N, "P": P, "H": H, "C": C, "D": D}


def shape(field: Field, size: dict) -> tuple:
    """``field``'s shape for the symbols' values ``size`` (:func:`sizes`)."""
    return tuple(size[d] if isinstance(d, str) else d for d in field.shape)


def blank(size: dict) -> dict:
    """Every field at its ``fill`` value, by name."""
    return {f.name: np.full(shape(f, size), f.fill, dtype=f.dtype) for f in FIELDS}


def groups(arrays) -> Groups:
    """The kernels' view of a state: ``arrays`` (a State, or anything with the fields
    as attributes) as a namedtuple of group namedtuples; no copy."""
    return Groups(*(cls(*(getattr(arrays, n) for n in cls._fields))
                    for cls in GROUPS.values()))


def _unpack_source() -> str:
    # the compiled cut of the packed buffers back into groups: one view per field, in
    # PACKED's order within each buffer
    lines = ["def unpack(bufs, messages, B, N, P, H):",
             "    size = (B, N + P, N, P, H, N * P, held_room(N, P))"]
    sym = {"B": "size[0]", "M": "size[1]", "N": "size[2]", "P": "size[3]", "H": "size[4]",
           "C": "size[5]", "D": "size[6]"}
    for j, (_, names) in enumerate(PACKED):
        lines.append("    o = 0")
        for n in names:
            dims = ", ".join(sym.get(d, str(d)) for d in BY_NAME[n].shape)
            lines.append(f"    {n}, o = cut(bufs[{j}], o, ({dims},))")
    for g, cls in GROUPS.items():
        if g != "messages":
            lines.append(f"    g_{g} = {cls.__name__}({', '.join(cls._fields)})")
    lines.append("    g_messages = messages")
    lines.append(f"    return Groups({', '.join('g_' + g for g in GROUPS)})")
    return "\n".join(lines) + "\n"


@njit(cache=True)
def cut(buf, o, shape):
    """The next field of a buffer: a view of ``shape`` at offset ``o``, and the next
    offset."""
    n = 1
    for d in shape:
        n *= d
    return buf[o:o + n].reshape(shape), o + n


_ns = {"cut": cut, "held_room": held_room, "Groups": Groups,
       **{cls.__name__: cls for cls in GROUPS.values()}}
exec(compile(_unpack_source(), f"<{__name__}.unpack>", "exec"), _ns)
#: ``unpack(bufs, messages, B, N, P, H)``: the groups of a packed state (:func:`pack`) as
#: views of its buffers, and its ``messages``, compiled (the alarm and held lists at the
#: fast backend's room).
unpack = njit(_ns["unpack"])


def pack(arrays: dict, copy: bool = True) -> tuple[tuple, dict]:
    """The fields of :data:`PACKED` (``arrays`` by name, for their shapes; their values
    copied unless not ``copy``) as views of one buffer per dtype: ``(buffers, views by
    name)``. A kernel then takes the buffers, not one argument per field (numba unboxes
    each array argument at every call)."""
    bufs, views = [], {}
    for dtype, names in PACKED:
        buf = np.empty(sum(arrays[k].size for k in names), dtype=dtype)
        o = 0
        for k in names:
            a = arrays[k]
            views[k] = buf[o:o + a.size].reshape(a.shape)
            if copy:
                views[k][...] = a
            o += a.size
        bufs.append(buf)
    return tuple(bufs), views


def buffers(arrays) -> tuple | None:
    """The buffers a packed state's fields are views of (:func:`pack`), or None."""
    out = []
    for _, names in PACKED:
        first = getattr(arrays, names[0])
        base = first.base
        if base is None or base.ndim != 1:
            return None
        o = 0
        for k in names:
            a = getattr(arrays, k)
            if a.base is not base or not a.flags.c_contiguous or \
                    a.__array_interface__["data"][0] != base.__array_interface__["data"][0] \
                    + o * base.itemsize:
                return None
            o += a.size
        if o != base.size:
            return None
        out.append(base)
    return tuple(out)


def table() -> str:
    """The fields as the reStructuredText table of ``docs/architecture.md``."""
    rows = [(f.name, f.group, np.dtype(f.dtype).name,
             "(" + ", ".join(map(str, f.shape)) + ("," if len(f.shape) == 1 else "") + ")",
             f.meaning) for f in FIELDS]
    head = ("field", "group", "dtype", "shape", "meaning")
    w = [max(len(r[i]) for r in rows + [head]) for i in range(5)]
    line = lambda r: "| " + " | ".join(c.ljust(w[i]) for i, c in enumerate(r)) + " |"  # noqa
    return "\n".join([line(head), "|" + "|".join("-" * (x + 2) for x in w) + "|"]
                     + [line(r) for r in rows]) + "\n"


if __name__ == "__main__":  # docs/architecture.md's table: python -m baitball.engine.layout
    print(table(), end="")
