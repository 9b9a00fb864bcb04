"""Strategies for valid configurations, the per-step invariants, and the example budget.

A drawn configuration is any point of the validated parameter space (MODEL.md names
every parameter; ``baitball.config`` gives its bounds): team sizes 1..64 each (small
most of the time, to keep the suite short), every radius, gain, speed and noise level,
``dt`` up to its largest allowed value, both modes, every controller for each group,
both integrators, both estimators, every weight rule, start grids anywhere (inside the
kill radius, outside the arena, on top of each other) and short episodes.

The consistency rules of the configuration (``r2 > r_kill``, ``r_d < r2``,
``r3 > r_kill``, a prey strategy's radii nested and within ``max(r_c, r)``) are satisfied
by construction: the strategy draws only what the
validator accepts, it never discards a configuration because the simulation misbehaves.
"""

from __future__ import annotations

import math
from typing import Literal, get_args, get_origin

import numpy as np
from hypothesis import settings, strategies as st

from baitball.config import Config, validate
from baitball.world import obstacles
from baitball.engine import init, step
from baitball.engine.entries import LISTED, LISTS
from baitball.engine.params import leaves
from baitball.geometry import norm
from baitball.models.predators import RETURN, S2, S3
from baitball.engine.state import RESOLVED, RUNNING, T_MAX, State

#: Examples per test in the ``baitball-ci`` profile (see conftest.py): the suite takes
#: about 45 s on two quiet cores, up to 2.5 minutes when they are shared and loaded.
BUDGET = {"invariants": 100, "summary": 20, "determinism": 15, "batch": 15,
          "backends": 20, "sparse": 60, "sparse_batch": 30, "worlds": 60,
          "world_backends": 20}

#: Longest episode drawn, in steps of ``dt`` (``DT_MIN <= dt <= 0.5``).
MAX_STEPS_DRAWN = 300
DT_MIN = 0.02


def profile(name: str) -> settings:
    """Settings of one test: the active profile with this test's example budget."""
    import os
    chosen = settings.get_profile(os.environ.get("BAITBALL_HYPOTHESIS", "baitball-ci"))
    n = BUDGET[name] * (20 if chosen.derandomize is False else 1)
    return settings(chosen, max_examples=n)


# -- strategies -----------------------------------------------------------------------

def _f(lo: float, hi: float) -> st.SearchStrategy[float]:
    return st.floats(lo, hi, allow_nan=False, allow_infinity=False)


def team_size() -> st.SearchStrategy[int]:
    """1..64, mostly small: two branches of three draw at most 12."""
    return st.one_of(st.integers(1, 4), st.integers(1, 12), st.integers(1, 64))


@st.composite
def starts(draw, count: int, arena: float) -> dict:
    """A start grid anywhere inside the arena (a start outside it is a configuration
    error): its spacing and jitter drawn, then held to what the arena holds."""
    start = {"spacing": draw(st.one_of(st.just(1e-6), _f(1e-3, 2.0))),
             "cols": draw(st.one_of(st.none(), st.integers(1, count + 1))),
             "jitter": min(draw(st.one_of(st.just(0.0), _f(0.0, 1.0))), arena / 10)}
    start, free = fit_start(start, count, arena)
    return {**start, "center": [draw(_f(-1.0, 1.0)) * free[0], draw(_f(-1.0, 1.0)) * free[1]]}


def fit_start(start: dict, count: int, arena: float) -> tuple[dict, np.ndarray]:
    """``start`` (no centre) with its grid's spacing shrunk to what the arena holds,
    keeping the check's margin (3 x the jitter, default 0.1) and a millimetre; and how
    far (x, y) its centre may go from the arena's centre."""
    from baitball.geometry import grid_positions
    from baitball.world import JITTER_SIGMAS
    room = arena - JITTER_SIGMAS * start.get("jitter", 0.1) - 1e-3
    half = np.abs(grid_positions(count, (0.0, 0.0), 1.0, start.get("cols"))).max(axis=0)
    spacing = min(start.get("spacing", 0.8), 0.9 * room / max(half.max(), 1e-9))
    return {**start, "spacing": spacing}, room - spacing * half


#: every choice among names of the schema (``Literal`` leaves), with its options: drawn
#: for every configuration, so a new option is drawn the moment it is declared
CHOICES = {".".join(path): list(get_args(ann)) + ([None] if optional else [])
           for path, ann, optional in leaves() if get_origin(ann) is Literal}


def _with_choices(draw, d: dict) -> dict:
    for key, options in CHOICES.items():
        *sections, name = key.split(".")
        node = d
        for part in sections:
            node = node.setdefault(part, {})
        node[name] = draw(st.sampled_from(options))
    return _moving_food_inside(d)


def _moving_food_inside(d: dict) -> dict:
    """A drawn moving food given what its kind needs, inside the arena (the checks refuse
    one that leaves it): a slow drift, a small circle, one waypoint near its start."""
    motion = d.get("food", {}).get("motion", {})
    if motion.get("kind", "static") == "static":
        return d
    A = d.get("sim", {}).get("arena", 10.0)
    fx, fy = (float(np.clip(v, -0.5 * A, 0.5 * A)) for v in d["food"]["position"])
    d["food"]["position"] = [fx, fy]
    motion.update(velocity=[0.0, 0.0], center=[fx - 0.1 * A, fy], radius=0.1 * A,
                  waypoints=[[fx + 0.1 * A, fy]])
    return d


@st.composite
def config_dicts(draw, prey_count=None, pred_count=None) -> dict:
    """A nested mapping the validator accepts (see the module docstring)."""
    n = prey_count if prey_count is not None else draw(team_size())
    p = pred_count if pred_count is not None else draw(team_size())
    dt = draw(st.one_of(st.just(0.5), st.just(0.1), _f(DT_MIN, 0.5)))
    arena = draw(_f(2.0, 15.0))
    # t_max as a number of steps, sometimes with a fraction of a step
    n_steps = draw(st.one_of(st.integers(1, 40), st.integers(1, MAX_STEPS_DRAWN)))
    t_max = dt * (n_steps - draw(st.one_of(st.just(0.0), _f(0.0, 0.99))))
    sim = {"dt": dt, "t_max": t_max, "arena": arena,
           "escape_band": draw(_f(0.01, 2.0)), "home_tol": draw(_f(0.01, 2.0)),
           "food_tol": draw(_f(0.01, 3.0)), "v_eps": draw(st.sampled_from([1e-9, 1e-6, 1e-2]))}
    vehicle = {"omega_max": draw(_f(0.1, 8.0)), "u1_margin": draw(_f(1.0, 3.0)),
               "h": dt / draw(st.integers(1, 12)), "tau_omega": draw(_f(0.01, 2.0)),
               "lead_max": draw(_f(0.01, 3.0))}
    controller = {
        "paper": {"k1": draw(_f(0.05, 5.0)), "k2": draw(_f(0.05, 5.0)),
                  "eps": draw(st.one_of(st.just(0.0), _f(0.0, 0.5)))},
        "kanayama": {"kx": draw(_f(0.05, 5.0)), "ky": draw(_f(0.05, 5.0)),
                     "kth": draw(_f(0.05, 5.0))},
        "jiang-nijmeijer": {"c1": draw(_f(0.05, 5.0)), "gamma": draw(_f(0.05, 5.0)),
                            "c2": draw(_f(0.05, 5.0))},
    }
    r_kill = draw(_f(0.01, 1.5))
    r_d = draw(_f(0.05, 4.0))
    prey = {"count": n, "r_c": draw(_f(0.05, 6.0)), "kappa": draw(_f(0.0, 0.2)),
            "mu": draw(_f(0.1, 50.0)), "nu": draw(_f(0.1, 50.0)), "r": draw(_f(0.05, 3.0)),
            "lambda": draw(_f(0.0, 3.0)), "beta": draw(_f(0.0, 2.0)),
            "gamma": draw(_f(0.0, 3.0)), "v_max": draw(_f(0.05, 3.0)), "r_d": r_d,
            "sigma_p": draw(_f(0.0, 0.5)), "lambda_e": draw(_f(0.0, 3.0)),
            "eta": draw(_f(0.0, 2.0)), "t_alarm": draw(_f(0.0, 2.0)), "r_kill": r_kill,
            "start": draw(starts(n, arena))}
    r2 = max(r_kill, r_d) + draw(_f(1e-3, 4.0))
    predators = {
        "count": p, "lambda": draw(_f(0.0, 3.0)), "gamma": draw(_f(0.0, 2.0)),
        "gamma_sep": draw(_f(0.0, 6.0)), "r_p": draw(_f(0.05, 5.0)),
        "r_sep": draw(_f(0.05, 2.0)), "v_max": draw(_f(0.05, 3.0)),
        "r_sense": draw(_f(0.1, 60.0)), "r_comm": draw(_f(0.1, 60.0)),
        "sigma_g": draw(_f(0.0, 0.5)), "mu_g": draw(_f(0.1, 50.0)), "nu": draw(_f(0.1, 50.0)),
        "sigma_d": draw(_f(0.0, 0.5)), "sigma_u": draw(_f(0.0, 0.5)),
        "tau_vw": draw(_f(0.01, 2.0)), "t_intercept": draw(_f(0.0, 2.0)),
        "r1": draw(_f(0.1, 8.0)), "r2": r2,
        "k_rad": draw(_f(0.0, 5.0)), "r3": r_kill + draw(_f(1e-3, 3.0)),
        "r_g": draw(_f(0.1, 5.0)), "ring_tol": draw(_f(0.05, 3.0)),
        "t_attack": draw(_f(0.05, 8.0)), "t_dwell": draw(_f(0.0, 2.0)),
        "r_lost": draw(_f(0.5, 12.0)), "start": draw(starts(p, arena))}
    food = {"position": [draw(_f(-1.5 * arena, 1.5 * arena)),
                         draw(_f(-1.5 * arena, 1.5 * arena))]}
    prey.update(draw(strategy_params(max(prey["r_c"], prey["r"]))))
    predators.update({
        "wolf_pack": {"r_s": draw(_f(0.05, 4.0)), "band": draw(_f(0.0, 2.0))},
        "janosov": {"tau": draw(_f(0.0, 3.0)), "r_rep": draw(_f(0.05, 2.0)),
                    "c_rep": draw(_f(0.0, 20.0))}})
    return _with_choices(draw, {"sim": sim, "vehicle": vehicle, "controller": controller,
                                "prey": prey, "predators": predators, "food": food})


@st.composite
def strategy_params(draw, reach: float) -> dict:
    """The prey strategies' sections, their radii nested and within ``reach`` (the
    neighbour lists' ``max(r_c, r)``), whichever strategy is drawn."""
    r_r, r_o, r_a = sorted(draw(_f(0.05, 1.0)) * reach for _ in range(3))
    r_sep, r_nbr = (draw(_f(0.05, 1.0)) * reach for _ in range(2))
    return {"couzin": {"r_r": r_r, "r_o": r_o, "r_a": r_a, "alpha": draw(_f(1.0, 360.0)),
                       "theta": draw(_f(1.0, 720.0)), "sigma": draw(_f(0.0, 1.0))},
            "vicsek": {"eta": draw(_f(0.0, 2 * math.pi)),
                       "r": draw(_f(0.05, 1.0)) * reach},
            "boids": {"r_sep": r_sep, "r_nbr": r_nbr, "w_sep": draw(_f(0.0, 3.0)),
                      "w_ali": draw(_f(0.0, 3.0)), "w_coh": draw(_f(0.0, 3.0)),
                      "a_max": draw(_f(0.01, 5.0))},
            "domenici": {"speed_ratio": draw(st.one_of(st.none(), _f(0.1, 2.0)))}}


def _paper_pod_start(p: int, x: float, y: float) -> dict:
    # the paper's pod grid at (x, y), held inside the arena: moved in, shrunk if wider
    from baitball.parameters import Config
    start, free = fit_start({"spacing": 2.0}, p, Config().sim.arena)
    return {**start, "center": [float(np.clip(x, -free[0], free[0])),
                                float(np.clip(y, -free[1], free[1]))]}


@st.composite
def paper_like_dicts(draw) -> dict:
    """The paper's parameters with drawn teams, mode, controllers, ``dt`` and starts.

    The teams start a few metres apart so chase, ring, trap and attack all happen
    within a short episode.
    """
    n, p = draw(team_size()), draw(team_size())
    dt = draw(st.one_of(st.just(0.5), st.just(0.1), _f(DT_MIN, 0.5)))
    cx, cy = draw(_f(-4.0, 4.0)), draw(_f(-4.0, 4.0))
    ang, dist = draw(_f(-np.pi, np.pi)), draw(_f(2.0, 9.0))
    return _with_choices(draw, {
        "sim": {"dt": dt, "t_max": dt * draw(st.integers(1, MAX_STEPS_DRAWN))},
        "vehicle": {"h": dt / draw(st.integers(1, 12))},
        "prey": {"count": n, "start": {"center": [cx, cy], "spacing": 0.8}},
        "predators": {"count": p, "start": _paper_pod_start(p, cx + dist * np.cos(ang),
                                                            cy + dist * np.sin(ang))},
        "food": {"position": [draw(_f(-8.0, 8.0)), draw(_f(-8.0, 8.0))]}})


@st.composite
def world_dicts(draw) -> dict:
    """A paper-like configuration (:func:`paper_like_dicts`) in a drawn world: a seeded
    field of 0-14 discs and polygons of drawn sizes, perhaps a listed wall, occlusion on,
    off or by default, drawn avoidance gains, a drawn food motion of every kind, and now
    and then imperfect links in either network."""
    d = draw(paper_like_dicts())
    lo = draw(_f(0.1, 1.0))
    d["sim"]["arena"] = 12.0
    d["world"] = {
        "field": {"count": draw(st.integers(0, 14)), "size": [lo, lo + draw(_f(0.0, 1.0))],
                  "polygons": draw(_f(0.0, 1.0)), "clearance": draw(_f(0.2, 1.5)),
                  "seed": draw(st.integers(0, 2 ** 32))},
        "occlusion": draw(st.sampled_from([None, True, False])),
        "r_avoid": draw(_f(0.2, 2.0)), "k_avoid": draw(_f(0.0, 1.5)),
        "skin": draw(st.sampled_from([1e-4, 1e-3, 1e-2]))}
    if draw(st.booleans()):  # a thin wall somewhere off the start grids
        y = draw(_f(9.0, 10.5)) * draw(st.sampled_from([-1.0, 1.0]))
        d["world"]["obstacles"] = [{"kind": "polygon", "points": [[-5.0, y], [5.0, y],
                                                                 [5.0, y + 0.2], [-5.0, y + 0.2]]}]
    for net in ("prey", "predators"):  # imperfect links, now and then
        if draw(st.booleans()):
            d[net]["links"] = {"loss": draw(st.sampled_from([0.0, 0.3, 1.0])),
                               "burst": draw(st.booleans()), "burst_s": draw(_f(0.05, 3.0)),
                               "bad_share": draw(_f(0.0, 0.9)),
                               "delay": draw(st.integers(0, 6)),
                               "delay_random": draw(st.booleans())}
    kind = draw(st.sampled_from(["static", "linear", "circle", "waypoints", "random-walk"]))
    fx, fy = d["food"]["position"]
    d["food"]["motion"] = {"kind": kind, "velocity": [draw(_f(-0.01, 0.01)), draw(_f(-0.01, 0.01))],
                           "center": [fx * 0.5, fy * 0.5], "radius": draw(_f(0.5, 3.0)),
                           "period": draw(_f(5.0, 200.0)),
                           "waypoints": [[fx * 0.5, fy], [fx, fy * 0.5]],
                           "speed": draw(_f(0.01, 1.0)), "loop": draw(st.booleans()),
                           "sigma": draw(_f(0.0, 0.5))}
    return d


def world_configs() -> st.SearchStrategy[Config]:
    """Validated configurations of :func:`world_dicts`: a drawn world the checks refuse
    (an obstacle on a start position, a field that does not fit, a food's path across an
    obstacle) is no configuration, and is drawn again."""
    from baitball.config import ConfigError

    def valid(d):
        try:
            return validate(d)
        except ConfigError:
            return None
    return world_dicts().map(valid).filter(lambda c: c is not None)


def configs(**kw) -> st.SearchStrategy[Config]:
    """Validated :class:`~baitball.config.Config` objects: anywhere in the parameter
    space, or the paper's parameters with drawn teams and starts."""
    if kw:
        return config_dicts(**kw).map(validate)
    return st.one_of(config_dicts(), paper_like_dicts()).map(validate)


def seeds() -> st.SearchStrategy[int]:
    return st.integers(0, 2**63 - 1)


# -- running and checking ----------------------------------------------------------------

def max_steps(cfg: Config) -> int:
    """The step by which every episode must have ended: the first with ``t >= t_max``."""
    return math.ceil(cfg.sim.t_max / cfg.sim.dt - 1e-9)


def run(cfg: Config, seeds_: list[int], check: bool = True,
        backend: str = "fast") -> list[State]:
    """Drive the engine to the end, checking every state; returns all states."""
    eng, st_ = init(cfg, seeds_, backend=backend)
    states = [st_]
    if check:
        check_state(cfg, st_, first=True)
    while not st_.done.all():
        assert len(states) <= max_steps(cfg), "episode ran past t_max"
        new = step(eng, st_)
        if check:
            check_state(cfg, new)
            check_step(cfg, st_, new)
        states.append(new)
        st_ = new
    return states


_NAN_BY_DESIGN = ("kill_time", "escape_time")


def check_state(cfg: Config, s: State, first: bool = False) -> None:
    """Invariants of one state (see docs/reliability.md)."""
    N, P = cfg.prey.count, cfg.predators.count
    B = s.batch
    for name, a in s.arrays().items():
        if a.dtype.kind == "f" and name not in _NAN_BY_DESIGN:
            assert np.isfinite(a).all(), f"non-finite values in State.{name}"
    # NaN exactly until the event, finite and in the past after it
    killed = ~s.alive
    assert np.array_equal(np.isfinite(s.kill_time), killed), "kill_time vs alive"
    assert np.array_equal(np.isfinite(s.escape_time), s.escaped), "escape_time vs escaped"
    assert (s.kill_time[killed] <= s.t[:, None].repeat(N, 1)[killed] + 1e-9).all()
    assert (s.escape_time[s.escaped] <= s.t[:, None].repeat(N, 1)[s.escaped] + 1e-9).all()
    # killed, escaped and in play partition the prey
    assert not (s.escaped & killed).any(), "a prey both killed and escaped"
    in_play = s.alive & ~s.escaped
    assert ((killed.sum(1) + (s.alive & s.escaped).sum(1) + in_play.sum(1)) == N).all()
    assert np.array_equal(s.killer >= 0, killed), "killer vs alive"
    assert (s.killer < P).all()
    # predator states and their bookkeeping
    assert s.mode.dtype == np.int8 and ((s.mode >= 0) & (s.mode <= RETURN)).all(), \
        f"predator state outside 0..4: {np.unique(s.mode)}"
    assert ((s.mode == S3).sum(axis=1) <= 1).all(), "two predators attack at once"
    assert np.array_equal(s.trap >= 0, s.mode == S2), "trap target vs S2"
    for b in range(B):
        t = s.trap[b][s.trap[b] >= 0]
        assert len(np.unique(t)) == len(t), "two predators trap the same outlier"
    assert ((s.target >= -1) & (s.target < N)).all()
    assert ((s.trap >= -1) & (s.trap < N)).all()
    assert (s.target[s.mode == RETURN] == -1).all()
    assert np.isin(s.c2, (-1.0, 1.0)).all()
    if s.alarm_key is None:
        ttl = s.alarm_ttl
    else:  # backend "sparse": the alarm memory as a list of entries k * P + p
        used = s.alarm_key >= 0
        ttl = s.alarm_ttl[used]
        assert (s.alarm_key < N * P).all()
        for b in range(B):
            keys = s.alarm_key[b][used[b]]
            assert (np.diff(keys) > 0).all(), "alarm entries not unique and ascending"
    assert ((ttl >= 0) & (ttl <= cfg.prey.t_alarm + 1e-12)).all()
    assert np.array_equal(s.rr, s.attacks)
    # headings in the principal range (atan2 may give +pi, the integrator wraps to -pi)
    for name, a in (("theta", s.theta), ("the reference's heading", s.ref[..., 2])):
        assert ((a >= -np.pi) & (a <= np.pi)).all(), f"{name} not wrapped"
    # the reference: on its leash in unicycle mode, the vehicle itself in point-mass mode
    lead = np.hypot(*(s.ref[..., :2] - s.pos).transpose(2, 0, 1))
    bound = cfg.vehicle.lead_max if cfg.sim.mode == "unicycle" else 0.0
    assert (lead <= bound * (1 + 1e-9) + 1e-12).all(), "reference beyond its leash"
    # time and the end of the episode
    assert np.array_equal(s.t, np.round(s.steps * cfg.sim.dt, 10))
    assert np.array_equal(s.done, s.end_reason != RUNNING)
    assert (s.steps <= max_steps(cfg)).all(), "episode ran past t_max"
    assert (s.t[~s.done] < cfg.sim.t_max - 1e-9).all(), "running past t_max"
    assert (s.t[s.end_reason == T_MAX] >= cfg.sim.t_max - 1e-9).all()
    res = s.end_reason == RESOLVED
    if res.any():
        food = s.food[:, None]
        # the hunt over: no prey in play, or the pod's t_hunt spent
        over = ~in_play.any(axis=1) | (s.t >= cfg.predators.t_hunt - 1e-9)
        assert over[res].all(), "resolved with the hunt on"
        assert (norm(s.pred_pos - s.home)[res] <= cfg.sim.home_tol).all()
        near = norm(s.prey_pos - food) <= food_reach(cfg, s.alive)
        assert (near | ~s.alive)[res].all(), "resolved with a survivor away from the food"
    # speeds: commands within v_max / u1_margin, achieved within v_max
    tol = 1e-9
    limit = np.r_[np.full(N, cfg.prey.v_max), np.full(P, cfg.predators.v_max)]
    assert (norm(s.vel_cmd) <= limit / cfg.vehicle.u1_margin * (1 + tol) + 1e-12).all(), \
        "command above v_max / u1_margin"
    slack = 1e-12 * (np.abs(s.pos).max() + 1.0) / cfg.sim.dt
    speed = norm(s.vel)
    assert (speed <= limit * (1 + tol) + slack).all(), \
        f"achieved speed {speed.max()} above its limit"
    if not first:
        # a living prey in play has no predator within the kill radius
        x, xp = s.prey_pos, s.pred_pos
        d = norm(x[:, :, None] - xp[:, None]).min(axis=-1)
        assert (d[in_play] > cfg.prey.r_kill - 1e-9).all(), "a predator sits on a living prey"
        # in play means inside the arena
        assert (np.abs(x[in_play]) <= cfg.sim.arena).all(), "a prey in play is outside"


def check_step(cfg: Config, old: State, new: State) -> None:
    """Invariants between consecutive states."""
    # finished episodes are frozen
    sparse = new.alarm_key is not None
    for name, a in old.arrays().items():
        if sparse and name in LISTED:
            continue  # a list whose capacity follows the batch: compared as entries below
        b = getattr(new, name)
        assert np.array_equal(a[old.done], b[old.done], equal_nan=a.dtype.kind == "f"), \
            f"finished episode changed State.{name}"
    if sparse:
        for b in np.flatnonzero(old.done):
            for names in LISTS:
                assert _entries(old, b, names) == _entries(new, b, names), \
                    f"finished episode changed its {names[0]}"
    run_ = ~old.done
    assert (new.steps[run_] == old.steps[run_] + 1).all()
    # killed and escaped prey stay so, and their times do not change
    assert not (~old.alive & new.alive).any(), "a killed prey came back to life"
    assert not (old.escaped & ~new.escaped).any(), "an escaped prey came back"
    was = ~old.alive
    assert np.array_equal(old.kill_time[was], new.kill_time[was])
    assert np.array_equal(old.killer[was], new.killer[was])
    assert np.array_equal(old.escape_time[old.escaped], new.escape_time[old.escaped])
    # a killed prey does not move; only prey in play can be killed
    N = cfg.prey.count
    assert np.array_equal(new.prey_pos[was], old.prey_pos[was]), "a dead prey moved"
    newly = old.alive & ~new.alive
    assert not (newly & old.escaped).any(), "an escaped prey was killed"
    # each kill is credited to one predator in the step it happens
    k = new.kills.sum(axis=1)
    assert np.array_equal(np.where(run_, k, 0), np.where(run_, newly.sum(axis=1), 0))
    assert (new.attacks >= old.attacks).all()
    assert new.pos.shape[1] == N + cfg.predators.count
    old_play = old.alive & ~old.escaped
    assert not (newly & ~old_play).any(), "a prey out of play was killed"
    # every kill is justified: some predator came within r_kill along the step. In
    # point-mass mode both move on straight segments; sample the relative motion finely
    # (a reference apart from the engine's closed form), allowing the sampling gap
    if cfg.sim.mode == "point-mass" and newly.any():
        b, k = np.nonzero(newly)
        s_ = np.linspace(0.0, 1.0, 401)[:, None, None, None]
        d0 = old.pred_pos[b] - old.prey_pos[b, k][:, None]              # (K, P, 2)
        d1 = new.pred_pos[b] - new.prey_pos[b, k][:, None]
        gap = norm(d1 - d0) / 400
        dmin = norm(d0 + s_ * (d1 - d0)).min(axis=0)                    # (K, P)
        slack = cfg.prey.r_kill + gap + 1e-9
        assert (dmin <= slack).any(axis=-1).all(), "a kill with no predator within r_kill"
        i, killer = np.arange(len(b)), new.killer[b, k]
        assert (dmin[i, killer] <= slack[i, killer]).all(), \
            "a kill credited to a predator that was not within r_kill"
    if cfg.sim.mode == "point-mass" and not obstacles(cfg):
        # agents move along their desired velocity (MODEL.md §2), the brake taking off
        # some of its length and none of its direction (docs/model.md §2, "No
        # collisions"); an obstacle stops or slides a move (checked in test_obstacles.py)
        moved, want = new.pos[run_] - old.pos[run_], cfg.sim.dt * new.vel_cmd[run_]
        tol = 1e-9 * (1 + np.abs(old.pos).max())
        share = (moved * want).sum(-1) / np.maximum((want * want).sum(-1), 1e-300)
        np.testing.assert_allclose(moved, np.clip(share, 0.0, 1.0)[..., None] * want,
                                   rtol=0, atol=tol,
                                   err_msg="a point mass moved off its command or beyond it")
    # a prey that escapes this step ends it outside the arena
    esc = new.escaped & ~old.escaped
    assert (np.abs(new.prey_pos[esc]).max(axis=-1) > cfg.sim.arena).all()
    # predators target only prey in play when they decide (escaped prey are invisible)
    t = new.target
    b, l = np.nonzero(t >= 0)
    assert old_play[b, t[b, l]].all(), "a predator targets a prey out of play"
    b, l = np.nonzero(new.trap >= 0)
    assert old_play[b, new.trap[b, l]].all(), "a predator traps a prey out of play"
    # the episode ends as soon as it is resolved: a running episode is not resolved
    food = new.food[:, None]
    in_play = new.alive & ~new.escaped
    resolved = ((~in_play.any(axis=1) | (new.t >= cfg.predators.t_hunt - 1e-9))
                & (norm(new.pred_pos - new.home) <= cfg.sim.home_tol).all(axis=1)
                & (~new.alive | (norm(new.prey_pos - food) <= food_reach(cfg, new.alive)))
                .all(axis=1))
    assert not (resolved & ~new.done).any(), "a resolved episode kept running"


def food_reach(cfg, alive: np.ndarray) -> np.ndarray:
    """(B, 1) how near the food each survivor must be: ``food_tol``, or for a school too
    large to fit in it its radius ``r sqrt(n sqrt(3) / (2 pi))`` (n survivors packed at
    spacing ``r``) plus ``r / 2`` (docs/model.md §4.7)."""
    r, n = cfg.prey.r, alive.sum(axis=1, keepdims=True)
    return np.maximum(cfg.sim.food_tol, r * np.sqrt(n * np.sqrt(3) / (2 * np.pi)) + r / 2)


def _entries(s: State, b: int, names) -> dict:
    """Episode ``b``'s list ``names`` (keys first, as ``entries.LISTS``) as {key: values}."""
    return {int(k): tuple(np.ravel(getattr(s, n)[b, i]).tolist() for n in names[1:])
            for i, k in enumerate(getattr(s, names[0])[b]) if k >= 0}


def assert_states_equal(a: State, b: State, where: str = "") -> None:
    """Bit-for-bit equality of two states (NaN equal to NaN); the lists (the alarm
    memory, the held noise) are compared entry by entry (their capacity follows the
    backend and the batch)."""
    assert a.n_prey == b.n_prey and a.batch == b.batch
    for r in range(a.batch):
        for names in LISTS:
            assert _entries(a, r, names) == _entries(b, r, names), f"{where}{names[0]} differs"
    for name, x in a.arrays().items():
        if name in LISTED:
            continue
        y = getattr(b, name)
        assert x.dtype == y.dtype and x.shape == y.shape, f"{where}State.{name} shape/dtype"
        assert np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), \
            f"{where}State.{name} differs"
