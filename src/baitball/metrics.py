"""The figures every run reports (MODEL.md §7), accumulated over the state stream.

:class:`Monitor` watches consecutive states of a batch and keeps, per episode, what the
final state alone cannot tell: time in each predator state, the transition sequence,
the closest approaches, path lengths. :func:`summary` turns it and the final state into
the plain data of ``summary.json``.
"""

from __future__ import annotations

import numpy as np

from . import __version__
from .engine.state import END_REASONS, State
from .geometry import differences, norm
from .models.estimation import focus
from .models.events import at, food_reach, hunt_on, in_play
from .models.predators import (RETURN, S0, S1, S2, S3, STATE_NAMES, ring_gap, ring_hold,
                               ring_radii, school_extent)
from .models.spacing import school_radius
from .parameters import Config

#: Agent counts from which the closest pair is found with a KD-tree, not all N^2 pairs.
KDTREE_FROM = 2000


def _min_pair_distance(pos: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """(B,) least distance between two masked agents (inf if fewer than two)."""
    if pos.shape[1] >= KDTREE_FROM:  # large swarms: O(N log N), no N x N array
        from scipy.spatial import cKDTree
        out = np.full(pos.shape[0], np.inf)
        for b in range(pos.shape[0]):
            pts = pos[b, mask[b]]
            if len(pts) > 1:
                out[b] = cKDTree(pts).query(pts, k=2)[0][:, 1].min()
        return out
    _, d = differences(pos, pos)
    n = pos.shape[1]
    pair = mask[:, :, None] & mask[:, None, :] & ~np.eye(n, dtype=bool)
    return np.where(pair, d, np.inf).min(axis=(1, 2))


#: Arena sides, in the order ``escape_side`` numbers them.
SIDES = ("west", "east", "south", "north")
#: Largest angular gap [deg] of a ring that surrounds the school (issue: 90 for six).
RING_CLOSED_DEG = 90.0


def largest_gap_deg(points: np.ndarray, centre: np.ndarray) -> float:
    """The largest angle [deg] between angularly consecutive ``points`` (n, 2) seen from
    ``centre``: 360 / n for an even ring, 360 for fewer than two (the model's own
    ``predators.ring_gap``, over every point)."""
    pts = np.ascontiguousarray(points, dtype=float)
    ringed = np.ones(len(pts), dtype=np.bool_)
    return float(np.degrees(ring_gap(ringed, pts, float(centre[0]), float(centre[1]))))


def escape_side(x: float, y: float) -> int:
    """The side (index into SIDES) of the square arena a point outside it crossed."""
    if abs(x) >= abs(y):
        return 1 if x > 0 else 0
    return 3 if y > 0 else 2


def food_estimate_error(st: State) -> np.ndarray:
    """(B,) the prey network's food-estimate error, ``mean_k ||w_k - w_o||`` over the
    living prey (0 when none): how well the diffusion estimate tracks the (moving) food."""
    alive = st.alive
    err = np.where(alive, norm(st.w - st.food[:, None]), 0.0).sum(axis=1)
    return err / np.maximum(alive.sum(axis=1), 1)


def hunted_centre(cfg: Config, st: State, b: int) -> np.ndarray:
    """The true centre of the part of the school the pod hunts in episode ``b``: the rule
    of its ``x^g`` (``estimation.focus``, within the school's diameter of the pod's mean
    estimate) on the true positions of the prey in play; all prey when none is."""
    active = in_play(st.alive[b], st.escaped[b])
    if not active.any():
        return st.prey_pos[b].mean(axis=0)
    x = st.prey_pos[b, active]
    g = st.xg[b].mean(axis=0)
    w = 2.0 * school_radius(len(x), cfg.prey.r)
    return np.array(focus(g[0], g[1], x[:, 0].copy(), x[:, 1].copy(), 0, len(x), w))


def tight_radius(cfg: Config, st: State, b: int) -> float:
    """The tight ring's radius ``r2`` about the school of episode ``b``
    (``predators.ring_radii``), of its extent on the true positions of its prey in play
    about :func:`hunted_centre` (``predators.school_extent``)."""
    pd, active = cfg.predators, in_play(st.alive[b], st.escaped[b])
    d = norm(st.prey_pos[b, active] - hunted_centre(cfg, st, b))
    r = school_radius(len(d), cfg.prey.r)
    e = school_extent(0, np.array([0, len(d)]), d, r, r + pd.r_g)
    clear = -1.0 if pd.ring_clear is None else pd.ring_clear
    hold = ring_hold(pd.count, cfg.prey.r_d)
    return ring_radii(e, pd.r1, pd.r2, pd.r_lost, clear, hold)[1]


def at_food_within(cfg: Config, alive: np.ndarray) -> float:
    """How near the food each survivor must be (``events.food_reach`` of their count)."""
    return food_reach(int(alive.sum()), cfg.prey.r, cfg.sim.food_tol)


def at_food(cfg: Config, st: State) -> np.ndarray:
    """(B, N) the prey in play at the food: within :func:`at_food_within` of it, for the
    count in play (an escaped prey is at no food while it is out). The school's figures
    of merit count them (docs/learning.md, "Figures of merit")."""
    play = in_play(st.alive, st.escaped)
    reach = np.array([at_food_within(cfg, p) for p in play])
    x, food = st.prey_pos, st.food
    return play & at(x[..., 0], x[..., 1], food[:, :1], food[:, 1:], reach[:, None])


def unresolved(cfg: Config, st: State, b: int) -> list[str]:
    """Why episode ``b`` is not resolved (empty when it is): the conditions of the end
    (MODEL.md §4.7) it misses, for a run that reached ``t_max``."""
    alive, play = st.alive[b], in_play(st.alive[b], st.escaped[b])
    over = not hunt_on(bool(play.any()), float(st.t[b]), cfg.predators.t_hunt)
    why = []
    if not over:
        lost = (st.mode[b] == RETURN).all()
        why.append(f"{int(play.sum())} prey in play, "
                   + ("hidden from the pod, gone home with none in sight" if lost
                      else "the hunt still on"))
    x, xp, food, home = st.prey_pos[b], st.pred_pos[b], st.food[b], st.home[b]
    away = alive & ~at(x[:, 0], x[:, 1], food[0], food[1], at_food_within(cfg, alive))
    if away.any() and over:
        why.append(f"{int(away.sum())} survivors not at the food")
    far = ~at(xp[:, 0], xp[:, 1], home[:, 0], home[:, 1], cfg.sim.home_tol)
    if far.any() and over:
        why.append(f"{int(far.sum())} predators not home")
    return why


class Monitor:
    """Per-episode accumulators over a batch run.

    Besides the times and distances, the story of the hunt: at every attack start the
    largest angular gap of the ring (the predators encircling just before, seen from the
    centre of the prey in play) and that centre's distance to the arena's edge; the side
    each escape left by; predator-seconds in S0 after the first attack (the re-chases).
    """

    def __init__(self, cfg: Config, st: State):
        B, P = st.mode.shape
        self.cfg = cfg
        self.time_in_state = np.zeros((B, len(STATE_NAMES)))
        self.transitions: list[list[list]] = [[] for _ in range(B)]
        self.min_prey = _min_pair_distance(st.prey_pos, st.alive)
        self.min_pred = _min_pair_distance(st.pred_pos, np.ones((B, P), dtype=bool))
        self.path = np.zeros(st.pos.shape[:2])
        self.speed_cmd = np.zeros(st.pos.shape[:2])
        self.speed_got = np.zeros(st.pos.shape[:2])
        self.attack_starts: list[list[dict]] = [[] for _ in range(B)]
        self.escape_sides = np.zeros((B, len(SIDES)), dtype=np.int64)
        self.rechase = np.zeros(B)
        self.hunt = Hunt(B)
        # the food-estimate error: its time integral and its largest value
        self.food_err_sum = np.zeros(B)
        self.food_err_max = food_estimate_error(st)
        # prey-seconds at the food (at_food), the school's figure of merit
        self.food_time = np.zeros(B)

    def update(self, old: State, new: State) -> None:
        """Account for the step from ``old`` to ``new`` (frozen episodes add nothing)."""
        run = ~old.done
        dt = self.cfg.sim.dt
        counts = (new.mode[:, :, None] == np.arange(len(STATE_NAMES))).sum(axis=1)
        self.time_in_state += np.where(run[:, None], dt * counts, 0.0)
        for b, l in zip(*np.nonzero((new.mode != old.mode) & run[:, None])):
            self.transitions[b].append([float(old.t[b]), int(l), STATE_NAMES[old.mode[b, l]],
                                        STATE_NAMES[new.mode[b, l]]])
        self.min_prey = np.where(run, np.minimum(self.min_prey,
                                 _min_pair_distance(new.prey_pos, new.alive)), self.min_prey)
        P = new.mode.shape[1]
        self.min_pred = np.where(run, np.minimum(self.min_pred, _min_pair_distance(
            new.pred_pos, np.ones((new.batch, P), dtype=bool))), self.min_pred)
        moved = norm(new.pos - old.pos)
        self.path += np.where(run[:, None], moved, 0.0)
        self.speed_cmd += np.where(run[:, None], norm(new.vel_cmd), 0.0)
        self.speed_got += np.where(run[:, None], moved / dt, 0.0)
        err = food_estimate_error(new)
        self.food_err_sum += np.where(run, dt * err, 0.0)
        self.food_time += np.where(run, dt * at_food(self.cfg, new).sum(axis=1), 0.0)
        self.food_err_max = np.where(run, np.maximum(self.food_err_max, err), self.food_err_max)
        self._story(old, new, run)

    def _story(self, old: State, new: State, run: np.ndarray) -> None:
        arena = self.cfg.sim.arena
        self.rechase += np.where(run & (old.attacks > 0), self.cfg.sim.dt
                                 * (new.mode == S0).sum(axis=1), 0.0)
        for b in np.flatnonzero(run & (new.attacks > old.attacks)):
            centre = hunted_centre(self.cfg, old, b)
            ring = old.pred_pos[b, old.mode[b] == S1]
            self.attack_starts[b].append({
                "t": float(new.t[b]),
                "ring_gap_deg": largest_gap_deg(ring, centre),
                "edge_distance": float(arena - np.abs(centre).max()),
                "ring_radius": float(tight_radius(self.cfg, old, b))})
        for b, k in zip(*np.nonzero(new.escaped & ~old.escaped & run[:, None])):
            self.escape_sides[b, escape_side(*new.prey_pos[b, k])] += 1
        self.hunt.update(self.cfg, old, new, run)


#: The pod's phase in a step, for the cycle (:class:`Hunt`): an attack (a predator in
#: S3), a chase (none in S3, one in S0), a ring (all in S1 or S2).
ATTACK, CHASE, RING = 1, 2, 3
#: The cycle's beats in order: attack, chase, ring, attack again.
CYCLE = (ATTACK, CHASE, RING, ATTACK)


def pod_phase(mode: np.ndarray) -> np.ndarray:
    """(B,) the pod's phase of each episode (:data:`ATTACK`, :data:`CHASE`, :data:`RING`,
    0 otherwise) from the predators' states ``mode`` (B, P)."""
    attack, chase = (mode == S3).any(axis=1), (mode == S0).any(axis=1)
    ring = ((mode == S1) | (mode == S2)).all(axis=1)
    return np.where(attack, ATTACK, np.where(chase, CHASE, np.where(ring, RING, 0)))


class Hunt:
    """The beats of the paper's story (Fig. 3) per episode, step by step: when the first
    ring closed (every predator in S1, the largest gap at most 1.5 x 360/P about the prey
    in play) and when the school's centre first came within ``food_tol`` of the food; how
    far the cycle got (attack, chase, ring, attack again: 0-4); the farthest a hunting
    predator (S0-S3) went outside the arena; the closest a predator came to an escaped
    prey; the largest achieved speed over ``v_max``, prey and predators; the traps and
    their returns (a trap that ends with its outlier back in the school, S2 -> S1 with
    the outlier in play, not killed, escaped nor cut short by a chase)."""

    def __init__(self, B: int):
        self.t_ring, self.t_food = np.full(B, np.nan), np.full(B, np.nan)
        self.cycle = np.zeros(B, dtype=np.int64)
        self.outside = np.zeros(B)
        self.near_escaped = np.full(B, np.inf)
        self.speed = np.zeros((B, 2))
        self.traps, self.returns = np.zeros(B, dtype=np.int64), np.zeros(B, dtype=np.int64)

    def update(self, cfg: Config, old: State, new: State, run: np.ndarray) -> None:
        N, P = new.n_prey, new.mode.shape[1]
        active = in_play(new.alive, new.escaped)
        n_act = active.sum(axis=1)
        centre = (new.prey_pos * active[..., None]).sum(axis=1) / np.maximum(n_act, 1)[:, None]
        fresh = run & np.isnan(self.t_food) & (n_act > 0)
        fresh &= at(centre[:, 0], centre[:, 1], new.food[:, 0], new.food[:, 1],
                    cfg.sim.food_tol)
        self.t_food[fresh] = new.t[fresh]
        ringed = (new.mode == S1).all(axis=1) & run & np.isnan(self.t_ring) & (n_act > 0)
        for b in np.flatnonzero(ringed):
            if largest_gap_deg(new.pred_pos[b], centre[b]) <= 1.5 * 360.0 / P:
                self.t_ring[b] = new.t[b]
        self.traps += ((new.mode == S2) & (old.mode != S2)).sum(axis=1) * run
        outlier = np.take_along_axis(active, np.maximum(old.trap, 0), axis=1)
        self.returns += ((old.mode == S2) & (new.mode == S1) & outlier).sum(axis=1) * run
        phase = pod_phase(new.mode)
        beat = np.array(CYCLE + (-1,))[np.minimum(self.cycle, len(CYCLE))]
        self.cycle += run & (phase == beat)
        hunting = (new.mode != RETURN) & run[:, None]
        out = np.abs(new.pred_pos).max(axis=2) - cfg.sim.arena
        self.outside = np.maximum(self.outside, np.where(hunting, out, 0.0).max(axis=1))
        esc = new.alive & new.escaped
        if esc.any():
            _, d = differences(new.pred_pos, new.prey_pos)  # (B, P, N)
            d = np.where(esc[:, None, :] & run[:, None, None], d, np.inf)
            self.near_escaped = np.minimum(self.near_escaped, d.min(axis=(1, 2)))
        moved = norm(new.pos - old.pos) / cfg.sim.dt
        for g, (part, v_max) in enumerate(((slice(0, N), cfg.prey.v_max),
                                           (slice(N, N + P), cfg.predators.v_max))):
            top = np.where(run, moved[:, part].max(axis=1), 0.0) / v_max
            self.speed[:, g] = np.maximum(self.speed[:, g], top)


def _finite_or_none(x: float):
    return float(x) if np.isfinite(x) else None


def _times(t: np.ndarray) -> list[float]:
    return sorted(float(v) for v in t[np.isfinite(t)])


def summary(cfg: Config, st: State, mon: Monitor, b: int, seed: int) -> dict:
    """The figures of ``summary.json`` for episode ``b`` of a batch."""
    N = st.n_prey
    food = st.food[b]
    alive, escaped = st.alive[b], st.escaped[b]
    home_err = norm(st.pred_pos[b] - st.home[b])
    food_err = norm(st.prey_pos[b] - food)[alive]
    unicycle = cfg.sim.mode == "unicycle"

    def rms(group: slice) -> dict:
        sq, n = st.track_sq[b, group], st.track_n[b, group]
        tot = max(float(n.sum()), 1.0)
        cmd = mon.speed_cmd[b, group].sum()
        return {"position": float(np.sqrt(sq[:, 0].sum() / tot)),
                "heading": float(np.sqrt(sq[:, 1].sum() / tot)),
                "speed_ratio": float(mon.speed_got[b, group].sum() / cmd) if cmd > 0 else None}

    return {
        "seed": int(seed),
        "version": __version__,
        "mode": cfg.sim.mode,
        "controller": cfg.controller.kind,
        "n_prey": N,
        "n_predators": st.mode.shape[1],
        "killed": int((~alive).sum()),
        "escaped": int(escaped.sum()),
        "alive": int(in_play(alive, escaped).sum()),
        "at_food": int(at_food(cfg, st)[b].sum()),
        "food_time": float(mon.food_time[b]),
        "t_end": float(st.t[b]),
        "steps": int(st.steps[b]),
        "end_reason": END_REASONS[st.end_reason[b]],
        "unresolved": unresolved(cfg, st, b),
        "kill_times": _times(st.kill_time[b]),
        "escape_times": _times(st.escape_time[b]),
        "attacks": int(st.attacks[b]),
        "time_in_state": {name: float(v) for name, v in zip(STATE_NAMES, mon.time_in_state[b])},
        "transitions": mon.transitions[b],
        "min_prey_distance": _finite_or_none(mon.min_prey[b]),
        "min_predator_distance": _finite_or_none(mon.min_pred[b]),
        "max_home_error": float(home_err.max()),
        "max_food_error": float(food_err.max()) if food_err.size else 0.0,
        "home_errors": [float(v) for v in home_err],
        "food_errors": [float(v) for v in food_err],
        "food": [float(v) for v in food],
        "food_estimate_error": {
            "mean": float(mon.food_err_sum[b] / st.t[b]) if st.t[b] > 0 else 0.0,
            "max": float(mon.food_err_max[b]),
            "final": float(food_estimate_error(st)[b])},
        "path_length": {"prey": float(mon.path[b, :N].mean()),
                        "predators": float(mon.path[b, N:].mean())},
        "tracking_rms": {"prey": rms(slice(0, N)), "predators": rms(slice(N, None))}
        if unicycle else None,
        "attack_starts": mon.attack_starts[b],
        "escapes_by_side": {side: int(n) for side, n in zip(SIDES, mon.escape_sides[b])},
        "story": _story(cfg, st, mon, b),
    }


def _story(cfg: Config, st: State, mon: Monitor, b: int) -> dict:
    # per-run figures of the hunt's story, for the sweep report
    starts = mon.attack_starts[b]
    gaps = [a["ring_gap_deg"] for a in starts]
    return {
        "ring_gap_deg": float(np.median(gaps)) if gaps else None,
        "ring_closed_share": float(np.mean([g <= RING_CLOSED_DEG for g in gaps]))
        if gaps else None,
        "first_attack_open_water": bool(starts[0]["edge_distance"] >= starts[0]["ring_radius"])
        if starts else None,
        "escapes_west_share": float(mon.escape_sides[b, 0] / mon.escape_sides[b].sum())
        if mon.escape_sides[b].sum() else None,
        "trap_time": float(mon.time_in_state[b, STATE_NAMES.index("S2")]),
        "rechase_time": float(mon.rechase[b]),
        **_beats(cfg, st, mon, b),
    }


def _beats(cfg: Config, st: State, mon: Monitor, b: int) -> dict:
    # the story's beats (Hunt) of episode b
    h, starts = mon.hunt, mon.attack_starts[b]
    kills = st.kill_time[b][np.isfinite(st.kill_time[b])]
    x, food = st.prey_pos[b], st.food[b]
    at_food = st.alive[b] & at(x[:, 0], x[:, 1], food[0], food[1],
                               at_food_within(cfg, st.alive[b]))
    return {
        "first_ring_time": _finite_or_none(h.t_ring[b]),
        "school_at_food_time": _finite_or_none(h.t_food[b]),
        "ring_before_food": bool(np.isfinite(h.t_ring[b]) and not h.t_food[b] < h.t_ring[b]),
        "cycle_beats": int(h.cycle[b]),
        "full_cycle": bool(h.cycle[b] >= len(CYCLE)),
        "kill_before_attack": bool(kills.size and (not starts or kills.min() < starts[0]["t"])),
        "both_fates": bool(kills.size and at_food.any()),
        "predator_outside_m": float(h.outside[b]),
        "min_predator_escaped_distance": _finite_or_none(h.near_escaped[b]),
        "max_speed_ratio": {"prey": float(h.speed[b, 0]), "predators": float(h.speed[b, 1])},
        "traps": int(h.traps[b]),
        "trap_returns": int(h.returns[b]),
    }
