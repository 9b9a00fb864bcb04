"""Every parameter of the configuration reaches the step (the record is built from the
schema, so a key the kernels never read would otherwise drift silently)."""

from __future__ import annotations

import hashlib
from typing import Literal, get_args, get_origin

import numpy as np
import pytest

from baitball.config import load_config
from baitball.engine import Runner, init
from baitball.engine.params import DTYPE, leaves, option, record

#: key -> (probe value, overrides that make the key matter), where the default probe
#: (see _probe) would not show an effect on the paper scenario
PROBES = {
    "sim.t_max": (30.0, []),
    "sim.v_eps": (0.5, []),
    # at the preset's dt every step opens a window: holding over two shows
    "sim.noise_hold": (0.2, []),
    # the preset's school is eaten whole: a stronger evasion lets some escape and survive
    "sim.food_tol": (3.0, ["prey.lambda_e=2"]),   # beyond R(16) + r / 2 = 2.6 m
    "sim.escape_band": (None, ["prey.lambda_e=2"]),
    "controller.kind_predators": ("paper", []),
    "predators.weights": ("uniform", ["predators.r_comm=3"]),
    "predators.r_comm": (3.0, []),
    "prey.start.cols": (8, []),
    "predators.start.cols": (2, []),
    "predators.c3_rule": ("printed", []),
    "sim.mode": ("point-mass", []),
    "sim.home_tol": (0.05, ["sim.food_tol=20"]),
    "vehicle.u1_margin": (1.0, []),
    "prey.t_alarm": (1.0, []),
    "predators.r_sense": (5.0, []),
    "predators.r2": (3.0, []),
    "predators.t_attack": (2.0, []),
    # the preset's hunts end before 0.8 t_hunt; cut them short
    "predators.t_hunt": (30.0, []),
    # the preset's rings are in open water; a food by the wall makes the ring wait for it
    "predators.t_wait": (0.0, ["food.position=[8.5, 8.5]"]),
    "predators.r_lost": (3.5, []),
    # the preset's school reaches some 1.7 m: a clearance of 1 m grows its rings
    "predators.ring_clear": (1.0, []),
    # the preset's vehicles seldom close fast enough for the brake to bind: make it wider
    "prey.clearance": (0.6, []),
    "predators.clearance": (1.0, []),
    "vehicle.t_brake": (2.0, []),
}
_WAYPOINTS = ["food.motion.kind=waypoints", "food.motion.waypoints=[[0, 6]]"]
_FIELD = ["world.field.count=6"]
PROBES.update({
    "food.motion.kind": ("circle", []),
    "food.motion.velocity": ([-0.02, -0.02], ["food.motion.kind=linear"]),
    "food.motion.center": (None, ["food.motion.kind=circle"]),
    "food.motion.radius": (None, ["food.motion.kind=circle"]),
    "food.motion.period": (None, ["food.motion.kind=circle"]),
    "food.motion.speed": (None, _WAYPOINTS),
    "food.motion.loop": (False, _WAYPOINTS),
    "food.motion.sigma": (None, ["food.motion.kind=random-walk"]),
    "world.occlusion": (False, _FIELD),
    "world.r_avoid": (None, _FIELD),
    "world.k_avoid": (None, _FIELD),
    "world.skin": (0.05, _FIELD + ["world.k_avoid=0", "world.r_avoid=0.05"]),
})
for _net in ("prey", "predators"):
    PROBES.update({
        f"{_net}.links.loss": (0.5, []),
        f"{_net}.links.burst": (True, []),
        f"{_net}.links.burst_s": (None, [f"{_net}.links.burst=true"]),
        f"{_net}.links.bad_share": (None, [f"{_net}.links.burst=true"]),
        f"{_net}.links.delay": (3, []),
        f"{_net}.links.delay_random": (True, [f"{_net}.links.delay=3"]),
    })
for _k in ("k1", "k2", "eps"):
    PROBES[f"controller.paper.{_k}"] = (None, ["controller.kind=paper"])
for _k in ("kx", "ky", "kth"):
    PROBES[f"controller.kanayama.{_k}"] = (None, ["controller.kind=kanayama"])
# each strategy's parameters, with that strategy selected (and a shorter episode)
for _s, _keys in (("couzin", ("r_r", "r_o", "r_a", "alpha", "theta", "sigma")),
                  ("vicsek", ("eta", "r")),
                  ("boids", ("r_sep", "r_nbr", "w_sep", "w_ali", "w_coh", "a_max"))):
    for _k in _keys:
        PROBES[f"prey.{_s}.{_k}"] = (None, [f"prey.strategy={_s}", "sim.t_max=60"])
PROBES["prey.domenici.speed_ratio"] = (0.5, ["prey.strategy=domenici", "sim.t_max=60"])
for _s, _keys in (("wolf_pack", ("r_s", "band")), ("janosov", ("tau", "r_rep", "c_rep"))):
    for _k in _keys:
        PROBES[f"predators.{_s}.{_k}"] = (None, [f"predators.strategy={_s.replace('_', '-')}",
                                                  "sim.t_max=60"])
#: keys that do not reach the step, with the reason (none today)
NOT_IN_STEP: dict[str, str] = {}
KEYS = [".".join(p) for p, _, _ in leaves()]
SEEDS = [0, 1, 2]


def _spelled(key):
    # the schema's attribute names as the files spell them
    return ".".join({"lambda_": "lambda", "jiang_nijmeijer": "jiang-nijmeijer"}.get(part, part)
                    for part in key.split("."))


def _probe(key, ann, value):
    if get_origin(ann) is Literal:
        return next(o for o in get_args(ann) if o != value)
    if get_origin(ann) is tuple:
        return [v + 0.5 for v in value]
    if ann is int:
        return value + 1
    return value * 0.8 if value > 0 else 0.05


def _fingerprint(overrides):
    cfg = load_config("paper", overrides=overrides)
    run = Runner(*init(cfg, SEEDS))
    h = hashlib.sha256()
    while not run.state.done.all():
        st = run.step()
        h.update(st.pos.tobytes())
        h.update(st.mode.tobytes())
    h.update(st.alive.tobytes())
    return h.hexdigest()


def _get(cfg, key):
    v = cfg
    for part in key.split("."):
        v = getattr(v, part)
    return v


BASE = {}


@pytest.mark.slow  # some 140 whole episodes: the full suite's
@pytest.mark.parametrize("key", KEYS)
def test_every_config_leaf_changes_the_episode(key):
    if key in NOT_IN_STEP:
        pytest.fail(f"{key} does not reach the step: {NOT_IN_STEP[key]}")
    ann = next(a for p, a, _ in leaves() if ".".join(p) == key)
    value, extra = PROBES.get(key, (None, []))
    if value is None:
        value = _probe(key, ann, _get(load_config("paper", overrides=extra), key))
    if isinstance(value, list):
        value = "[" + ", ".join(map(repr, value)) + "]"
    base = BASE.setdefault(tuple(extra), _fingerprint(extra))
    changed = _fingerprint(extra + [f"{_spelled(key)}={value}"])
    assert changed != base, f"changing {key} to {value} does not change the episode"


def test_record_has_every_leaf_and_its_value():
    cfg = load_config("paper", overrides=["controller.kind_predators=kanayama"])
    rec = record(cfg)
    assert rec.prey_r_c == cfg.prey.r_c and rec.predators_r2 == cfg.predators.r2
    assert (rec.food_position_0, rec.food_position_1) == cfg.food.position
    assert rec.controller_kind_predators == option("controller.kind", "kanayama")
    assert rec.prey_start_cols == 4 and record(load_config(None)).prey_start_cols == -1
    assert len(DTYPE.names) == sum(2 if get_origin(a) is tuple else 1 for _, a, _ in leaves())


def test_option_codes_follow_the_schema():
    assert option("predators.c3_rule", "away") == 0
    assert option("predators.c3_rule", "printed") == 1
    with pytest.raises(KeyError):
        option("predators.nope", "x")
    assert np.dtype(DTYPE["sim_dt"]) == np.float64
