"""The replay page: one self-contained HTML file that plays a run in the browser.

The page (template ``replay.html`` beside this module) has no external resource: its
script, style and data are inside it, so it works from a file URL with no network.
Positions are stored as little-endian integers in centimetres (``int16`` while they fit,
else ``int32``), headings in 1e-4 rad, all base64-encoded; a 300 s paper run stays
well under a megabyte.

The world's obstacles are in the page's data as ``obstacles``: ``discs`` ``[x, y, r]``
and ``polygons`` (lists of ``[x, y]``), in metres, with ``occlusion``
(:func:`baitball.world.occluding`), and the page draws them. What it draws of the
networks and the predators' sight is computed here, frame by frame, with the model's own
rule (:func:`baitball.models.obstacles.blocked` on :func:`baitball.world.arrays`, the
pair's lower index first as the engine passes it) and embedded (:func:`sight_data`): the
page holds no rule of its own. A moving food's positions are the array ``food_pos``; a
static food is the point ``food``.

The page exposes ``window.baitball.state()``: the time, step, drawn positions of prey,
predators and the food, predator states, counts (alive, killed, escaped), the links and
sight lines drawn, playback state and the measured frame rate, for scripts and the
browser test.
"""

from __future__ import annotations

import base64
import json
from importlib import resources
from pathlib import Path

import numpy as np

from ..parameters import CircleObstacle
from ..errors import BudgetError
from ..recorder import atomic_write
from ..world import obstacles, occluding
from .arena import food_moves, food_positions
from .rundata import RunData
from .style import palette

__all__ = ["replay_data", "obstacle_data", "sight_data", "pairs_of", "replay_html",
           "write_replay", "script_json", "page_bytes", "POSITION_SCALE", "MAX_PAGE_BYTES"]

#: Largest page :func:`replay_html` writes [bytes] (checked before it is built): a
#: browser loads little more, and a 300 s paper run takes under a megabyte
MAX_PAGE_BYTES = 256 << 20

#: Positions are stored as integers of 1 / POSITION_SCALE metres (1 cm).
POSITION_SCALE = 100
ANGLE_SCALE = 10_000
_NAN = -(2 ** 15)


def _pack(a: np.ndarray, scale: float = 1.0, dtype: str | None = None) -> dict:
    """Quantise ``a * scale`` to integers; NaN is stored as the smallest integer."""
    a = np.asarray(a, dtype=float)
    q = np.round(a * scale)
    finite = np.isfinite(q)
    if dtype is None:
        lim = np.abs(q[finite]).max(initial=0.0)
        dtype = "i2" if lim < 2 ** 15 - 1 else "i4"
    nan = {"i1": -128, "i2": _NAN, "i4": -(2 ** 31), "u1": None}[dtype]
    if nan is not None:
        q = np.where(finite, q, nan)
    elif not finite.all():
        raise ValueError("u1 arrays cannot hold NaN")
    out = {"dtype": dtype, "scale": scale, "shape": list(a.shape),
           "b64": base64.b64encode(q.astype("<" + dtype).tobytes()).decode("ascii")}
    if nan is not None:
        out["nan"] = nan
    return out


def obstacle_data(obs) -> dict:
    """The obstacles as the page takes them: ``discs`` ``[[x, y, r], ...]`` and
    ``polygons`` ``[[[x, y], ...], ...]``, each in the order of ``obs``."""
    discs = [[float(o.center[0]), float(o.center[1]), float(o.radius)]
             for o in obs if isinstance(o, CircleObstacle)]
    polys = [[[float(x), float(y)] for x, y in o.points]
             for o in obs if not isinstance(o, CircleObstacle)]
    return {"discs": discs, "polygons": polys}


def _pair_lists(lists: list, n: int) -> dict:
    """Pairs ``(a, b)``, ``a < b`` of ``n`` agents, a list per frame, as the page reads them:
    ``{"bits": [T, W] u1}``, a bit per pair (row-major over ``a < b``, the highest bit of a
    byte first), or ``{"ptr": [T + 1] i4, "code": [M] a * n + b}``, whichever is smaller."""
    T, npairs = len(lists), n * (n - 1) // 2
    total = sum(len(x) for x in lists)
    code_size = 2 if n * n < 2 ** 15 - 1 else 4
    if T * ((npairs + 7) // 8) <= total * code_size + 4 * (T + 1):
        bits = np.zeros((T, max(npairs, 1)), dtype=bool)
        for j, pairs in enumerate(lists):
            for a, b in pairs:
                bits[j, a * n - a * (a + 1) // 2 + (b - a - 1)] = True
        return {"n": n, "bits": _pack(np.packbits(bits, axis=1), 1, "u1")}
    ptr = np.cumsum([0] + [len(x) for x in lists])
    code = np.array([a * n + b for pairs in lists for a, b in pairs], dtype=float)
    return {"n": n, "ptr": _pack(ptr, 1, "i4"),
            "code": _pack(code, 1, "i2" if code_size == 2 else "i4")}


def pairs_of(enc: dict, j: int) -> list[tuple[int, int]]:
    """The pairs of frame ``j`` of a :func:`_pair_lists` encoding (for tests and scripts;
    the page decodes the same way)."""
    n = enc["n"]

    def unpack(a):
        raw = np.frombuffer(base64.b64decode(a["b64"]), dtype="<" + a["dtype"])
        return raw.reshape(a["shape"])
    if "bits" in enc:
        row = np.unpackbits(unpack(enc["bits"])[j])
        flat = [(a, b) for a in range(n) for b in range(a + 1, n)]
        return [flat[q] for q in np.flatnonzero(row[:len(flat)])]
    ptr, code = unpack(enc["ptr"]), unpack(enc["code"])
    return [divmod(int(c), n) for c in code[ptr[j]:ptr[j + 1]]]


def sight_data(run: RunData) -> dict:
    """The links and sight lines the page draws, frame by frame, cut by the model's rule.

    Links: the pairs within range (the prey's ``r_c`` among the prey network's members:
    the prey in the arena while any is, then the survivors; the pod's ``r_comm``) that no
    obstacle hides, and per frame the number hidden. Sight lines: each predator to its
    prey of interest, ``sight_cut`` 1 where an obstacle hides it. Visibility is
    :func:`baitball.models.obstacles.blocked` on the world's arrays, the lower index of a
    pair first as the engine passes it (prey before predators); without occlusion
    nothing is hidden.
    """
    from ..models.obstacles import blocked
    from ..world import arrays
    tr, cfg = run.trajectory, run.config
    world = arrays(cfg) if occluding(cfg) else None
    prey, pred = tr["prey_pos"], tr["pred_pos"]
    alive, esc = tr["prey_alive"], tr["prey_escaped"]
    target = tr.get("pred_target", np.full(tr["pred_state"].shape, -1))
    T, N, P = prey.shape[0], prey.shape[1], pred.shape[1]

    def cut(a, b):
        return world is not None and bool(blocked(world, a[0], a[1], b[0], b[1]))

    def links(pos, member, r):
        seen, hidden = [], 0
        d = np.hypot(*(pos[:, None, :] - pos[None, :, :]).transpose(2, 0, 1))
        for a, b in zip(*np.nonzero(np.triu(d <= r, 1) & member[:, None] & member[None, :])):
            if cut(pos[a], pos[b]):
                hidden += 1
            else:
                seen.append((int(a), int(b)))
        return seen, hidden

    prey_links, pred_links = [], []
    hidden = np.zeros((T, 2))
    sight = np.zeros((T, P))
    everyone = np.ones(P, dtype=bool)
    for j in range(T):
        active = alive[j] & ~esc[j]
        member = active if active.any() else alive[j]
        seen, hidden[j, 0] = links(prey[j], member, cfg.prey.r_c)
        prey_links.append(seen)
        seen, hidden[j, 1] = links(pred[j], everyone, cfg.predators.r_comm)
        pred_links.append(seen)
        for q in range(P):
            k = int(target[j, q])
            if 0 <= k < N:
                sight[j, q] = cut(prey[j, k], pred[j, q])
    return {"prey_links": _pair_lists(prey_links, N), "pred_links": _pair_lists(pred_links, P),
            "links_hidden": _pack(hidden, 1), "sight_cut": _pack(sight, 1, "u1")}


def replay_data(run: RunData, trail: float = 4.0) -> dict:
    """The JSON object embedded in the page."""
    tr, s, cfg = run.trajectory, run.summary, run.config
    alive, esc = tr["prey_alive"], tr["prey_escaped"]
    status = np.where(~alive, 2, np.where(esc, 1, 0))      # 0 active, 1 escaped, 2 killed
    P = tr["pred_pos"].shape[1]
    target = tr.get("pred_target", np.full(tr["pred_state"].shape, -1))
    arrays = {
        "prey_pos": _pack(tr["prey_pos"], POSITION_SCALE),
        "pred_pos": _pack(tr["pred_pos"], POSITION_SCALE),
        "pred_cog_est": _pack(tr.get("pred_cog_est", tr["pred_pos"]), POSITION_SCALE),
        "pred_target_est": _pack(tr.get("pred_target_est", tr["pred_pos"]), POSITION_SCALE),
        "prey_food_est": _pack(tr.get("prey_food_est", tr["prey_pos"]), POSITION_SCALE),
        "pred_theta": _pack(tr.get("pred_theta", np.zeros(tr["pred_state"].shape)),
                            ANGLE_SCALE),
        "pred_state": _pack(tr["pred_state"], 1, "u1"),
        "prey_status": _pack(status, 1, "u1"),
        "pred_target": _pack(target, 1, "i2"),
    }
    if food_moves(tr):
        arrays["food_pos"] = _pack(food_positions(tr), POSITION_SCALE)
    keys = ("seed", "mode", "controller", "killed", "escaped", "alive", "t_end",
            "end_reason", "attacks")
    return {
        "title": f"baitball replay: seed {s.get('seed', '?')}",
        "subtitle": f"{s.get('mode', cfg.sim.mode)}, {s.get('controller', cfg.controller.kind)}"
                    f" controller; {s.get('end_reason', '?')} at t = "
                    f"{float(tr['t'][-1]):.1f} s, {s.get('attacks', '?')} attacks",
        "t": [round(float(v), 6) for v in tr["t"]],
        "n_prey": int(tr["prey_pos"].shape[1]), "n_pred": int(P),
        "arena": float(np.ravel(tr["arena"])[0]),
        "food": [float(v) for v in np.ravel(tr["food"])],
        "r_c": float(cfg.prey.r_c), "r_comm": float(cfg.predators.r_comm),
        "r2": float(cfg.predators.r2), "trail": float(trail),
        "obstacles": obstacle_data(obstacles(cfg)), "occlusion": occluding(cfg),
        "colors": palette(), "seen": sight_data(run),
        "summary": {k: s[k] for k in keys if k in s},
        "arrays": arrays,
    }


def page_bytes(run: RunData) -> int:
    """An upper bound of the page's size [bytes], from the trajectory's shapes alone:
    every position at 4 bytes, a bit per pair of vehicles (the links and sight lines,
    :func:`sight_data`), base64's 4/3, each time at 16 characters."""
    tr = run.trajectory
    T, N = tr["prey_pos"].shape[:2]
    P = tr["pred_pos"].shape[1]
    M = N + P
    per_frame = 4 * (2 * N * 2 + 3 * P * 2 + P + 2) + P + N + 2 * P + 2 * (M * M // 16 + 1)
    return int(T) * (per_frame * 4 // 3 + 16) + (1 << 16)


def script_json(data) -> str:
    """``data`` as JSON safe inside a ``<script>`` element: ``<``, ``>`` and ``&`` as
    ``\\u`` escapes, so that no string (a summary's) can close the element (``</``) or
    put the parser in its escaped states (``<!--``); every non-ASCII character
    (U+2028, U+2029) is escaped too. ``JSON.parse`` reads it back unchanged."""
    text = json.dumps(data, separators=(",", ":"), allow_nan=False, ensure_ascii=True)
    return text.replace("<", "\\u003c").replace(">", "\\u003e").replace("&", "\\u0026")


def _template() -> str:
    return resources.files(__package__).joinpath("replay.html").read_text(encoding="utf-8")


def replay_html(run: RunData, trail: float = 4.0) -> str:
    """The complete page of a run."""
    need = page_bytes(run)
    if need > MAX_PAGE_BYTES:
        T = run.trajectory["t"].shape[0]
        raise BudgetError(f"{run.path}: the replay page of {T:,} frames would take up to "
                          f"{need / 2**20:,.0f} MB, more than a page may "
                          f"({MAX_PAGE_BYTES / 2**20:,.0f} MB): replay a shorter run")
    data = replay_data(run, trail)
    payload = script_json(data)
    title = data["title"].replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    head, _, tail = _template().partition("__DATA__")
    return head.replace("__TITLE__", title) + payload + tail


def write_replay(run: RunData, path, trail: float = 4.0) -> dict:
    """Write the page to ``path`` atomically; returns ``path`` and its size in bytes."""
    path = Path(path)
    html = replay_html(run, trail).encode("utf-8")
    atomic_write(path, html)
    return {"path": path, "bytes": len(html)}
