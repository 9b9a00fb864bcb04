"""The configuration's schema: every parameter of the model, typed and validated.

The keys follow the symbols of MODEL.md, grouped by section: ``sim`` (§1-2 and the
episode), ``vehicle`` (§1), ``controller`` (§3), ``prey`` (§4), ``predators`` (§5),
``food`` and ``world``. Every DECISION of MODEL.md is a named field with its default
here; the ``paper`` preset (``presets/paper.yaml``) states the scenario of §6 explicitly.
Validation here is of each value and of the values together; the world's geometry is
checked above it (:func:`baitball.world.check`) and a configuration is read from files
in :mod:`baitball.config`, which re-exports every name of this module.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Annotated, Any, Literal, Optional, Union

import numpy as np
from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Field,
                      model_validator)

from .errors import short


__all__ = [
    "geometry", "Each", "Sim", "Vehicle", "PaperGains", "KanayamaGains",
    "JiangNijmeijerGains", "Controller", "Start", "Links", "Couzin", "Vicsek", "Boids",
    "Domenici", "WolfPack", "Janosov", "Prey", "Predators", "FoodMotion", "Food",
    "CircleObstacle", "PolygonObstacle", "ObstacleField", "World", "Config",
    "MAX_MAGNITUDE", "MAX_TIME", "MIN_DT", "MAX_EPISODE_STEPS", "MAX_SUBSTEPS",
    "MAX_OBSTACLES", "MAX_VERTICES", "MAX_WAYPOINTS", "Items", "Position",
    "ControllerKind", "WeightRule", "MAX_DELAY", "PreyStrategy", "PredatorStrategy",
    "Obstacle",
]

#: Largest magnitude of any length [m], speed [m/s], gain or rate in a configuration:
#: squares and products of a few such values stay far from float64's 1.8e308, so the
#: arithmetic of a step cannot overflow into infinity or NaN (docs/reliability.md)
MAX_MAGNITUDE = 1e6
#: Largest duration [s] (t_max and the model's time constants)
MAX_TIME = 1e7
#: Smallest navigation step [s], and most steps an episode may have (t_max / dt)
MIN_DT = 1e-6
MAX_EPISODE_STEPS = 10 ** 9
#: Most controller sub-steps in one navigation step (``sim.dt / vehicle.h``)
MAX_SUBSTEPS = 1000
#: Most obstacles a world may hold (listed and generated), and vertices of one polygon
MAX_OBSTACLES = 10_000
MAX_VERTICES = 1_000
#: Most waypoints of a moving food source
MAX_WAYPOINTS = 10_000


def geometry(**kw: Any) -> Any:
    """A field the kernels read as arrays of the world (:mod:`baitball.world`), not as a
    column of the parameter record (:mod:`baitball.engine.params`)."""
    return Field(json_schema_extra={"geometry": True}, **kw)


def _plain(v: Any) -> Any:
    """A numpy integer or float as Python's, before strict validation (np.bool_ stays)."""
    return v.item() if isinstance(v, (np.integer, np.floating)) else v


def _plain_scalars(data: Any) -> Any:
    """The numpy scalars of a mapping (the API's) as Python's."""
    if isinstance(data, dict):
        return {k: _plain(v) for k, v in data.items()}
    return data


class _Section(BaseModel):
    # strict: a boolean is no count, a string no number (YAML and TOML give numbers as
    # numbers; an int is still a float), a tuple field takes a list or tuple only
    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True,
                              allow_inf_nan=False, strict=True)

    @model_validator(mode="before")
    @classmethod
    def _numpy_scalars(cls, data: Any) -> Any:
        return _plain_scalars(data)


def _pos(default: float, **kw: Any) -> Any:
    kw.setdefault("le", MAX_MAGNITUDE)
    return Field(default, gt=0, **kw)


def _nonneg(default: float, **kw: Any) -> Any:
    kw.setdefault("le", MAX_MAGNITUDE)
    return Field(default, ge=0, **kw)


def _pair(value: Any) -> Any:
    """A position: a list or tuple of two numbers, nothing else (a set has no order)."""
    if isinstance(value, list):
        value = tuple(value)
    if not isinstance(value, tuple):
        raise ValueError(f"expected a list of two numbers [x, y], got {type(value).__name__}")
    return tuple(_plain(v) for v in value)


def _items(value: Any) -> Any:
    """A list of items: a list or tuple, nothing else."""
    if isinstance(value, list):
        value = tuple(value)
    if not isinstance(value, tuple):
        raise ValueError(f"expected a list, got {type(value).__name__}")
    return value


#: A list field (YAML and TOML give lists; the schema keeps tuples, hashable)
Items = BeforeValidator(_items)


@dataclass(frozen=True)
class Each:
    """Bounds of every element of a tuple field (read by its validator and the doc)."""

    ge: float
    le: float

    def __call__(self, value: tuple) -> tuple:
        for v in value:
            if not self.ge <= v <= self.le:
                raise ValueError(f"each coordinate must be within [{self.ge:g}, {self.le:g}], "
                                 f"got {short(v)}")
        return value


_COORDINATE = Each(-MAX_MAGNITUDE, MAX_MAGNITUDE)
#: A point of the plane: [x, y], each coordinate within +-MAX_MAGNITUDE [m]
Position = Annotated[tuple[float, float], BeforeValidator(_pair), AfterValidator(_COORDINATE),
                     _COORDINATE]


class Sim(_Section):
    """Time, mode and the episode's end (MODEL.md §1-2, §4.7)."""

    dt: float = Field(0.1, ge=MIN_DT, le=0.5, description="navigation step dt [s]")
    t_max: float = Field(300.0, gt=0, le=MAX_TIME, description="episode time limit [s]")
    mode: Literal["point-mass", "unicycle"] = Field(
        "unicycle", description="point-mass: agents move with v; unicycle: reference, "
        "tracking controller and unicycle kinematics")
    arena: float = _pos(10.0, description="half side of the square arena [-arena, arena]^2")
    escape_band: float = _pos(0.5, description="escaped prey hover this far outside the arena")
    home_tol: float = _pos(0.3, description="predator counts as home within this distance")
    food_tol: float = _pos(1.5, description="survivor counts as at the food within this distance")
    v_eps: float = _pos(1e-6, description="below this desired speed the command has no "
                        "heading: the reference keeps its own")
    noise_hold: float = Field(0.1, ge=0, le=MAX_TIME, description="correlation time [s] "
                              "of the measurement noise: each observer-target pair's noise "
                              "is drawn once in a window this long and held (0: every step)")

    @model_validator(mode="after")
    def _steps(self) -> "Sim":
        steps = math.ceil(self.t_max / self.dt)
        if steps > MAX_EPISODE_STEPS:
            raise ValueError(f"t_max / dt = {steps:.3g} steps, more than an episode "
                             f"may have ({MAX_EPISODE_STEPS:.0e}): raise dt or lower t_max")
        return self


class Vehicle(_Section):
    """Unicycle limits (MODEL.md §1-2)."""

    omega_max: float = _pos(3.0, description="turn-rate limit |u2| [rad/s]")
    u1_margin: float = Field(1.2, ge=1.0, le=10.0, description=(
        "headroom of the tracking law: commands at most v_max / u1_margin, the forward "
        "input saturates at v_max"))
    integrator: Literal["arc", "rk4"] = Field(
        "arc", description="exact arc for constant inputs, or RK4")
    h: float = Field(0.01, gt=0, le=0.5, description="controller sub-step [s]: each dt is "
                     "cut into ceil(dt / h) equal sub-steps")
    tau_omega: float = _pos(0.2, description="time constant [s] smoothing the command's "
                            "turn rate omega_d")
    lead_max: float = _pos(0.5, description="largest lead [m] of the reference over its "
                           "vehicle")
    t_brake: float = _pos(0.2, description="brake time [s]: a vehicle closes on another "
                          "no faster than it would cover the gap beyond its clearance in "
                          "this time (docs/model.md §2, \"No collisions\")")


class PaperGains(_Section):
    """Gains of the paper's backstepping law (eqs. 5, 6, 10)."""

    k1: float = _pos(0.8, description="heading gain k1 (eq. 5)")
    k2: float = _pos(0.5, description="backstepping gain k2 on chi (eq. 6)")
    eps: float = _nonneg(0.05, description="regularisation of 1/u2 (0: exact law)")


class KanayamaGains(_Section):
    """Gains of Kanayama et al. 1990."""

    kx: float = _pos(1.0, description="along-track gain K_x")
    ky: float = _pos(2.0, description="cross-track gain K_y")
    kth: float = _pos(2.0, description="heading gain K_theta")


class JiangNijmeijerGains(_Section):
    """Gains of Jiang & Nijmeijer 1997 (``gamma`` is their ``g``)."""

    c1: float = _pos(1.0, description="along-track gain c1")
    gamma: float = _pos(2.0, description="cross-track gain gamma")
    c2: float = _pos(2.0, description="heading gain c2")


ControllerKind = Literal["paper", "kanayama", "jiang-nijmeijer"]


class Controller(_Section):
    """Tracking controllers (MODEL.md §3)."""

    kind: ControllerKind = Field("jiang-nijmeijer", description="tracking law of every vehicle")
    kind_predators: Optional[ControllerKind] = Field(
        None, description="controller of the predators; null: the same as kind")
    paper: PaperGains = PaperGains()
    kanayama: KanayamaGains = KanayamaGains()
    jiang_nijmeijer: JiangNijmeijerGains = Field(JiangNijmeijerGains(), alias="jiang-nijmeijer")

    def gains(self, kind: str) -> dict[str, float]:
        """Gains of controller ``kind`` as keyword arguments of its law."""
        return getattr(self, kind.replace("-", "_")).model_dump()


WeightRule = Literal["uniform", "metropolis", "relative-degree"]


class Start(_Section):
    """A jittered grid of start positions."""

    center: Position = Field(description="grid centre [m]")
    spacing: float = _pos(1.0, description="grid spacing [m]")
    cols: Optional[int] = Field(None, ge=1, le=1_000_000,
                                description="grid columns; null: ceil(sqrt(count))")
    jitter: float = _nonneg(0.1, description="std of the seeded start jitter [m]")


#: Longest message delay of a network [steps]
MAX_DELAY = 1000


class Links(_Section):
    """A network's links (docs/model.md §9): perfect by default."""

    loss: float = Field(0.0, ge=0, le=1, description="probability that a message on a "
                        "link is lost, each link and step on its own")
    burst: bool = Field(False, description="Gilbert-Elliott bursts: a receiver's radio "
                        "goes bad (hears nothing) for bursts of mean burst_s")
    burst_s: float = Field(1.0, gt=0, le=MAX_TIME, description="mean length of a bad "
                           "burst [s]")
    bad_share: float = Field(0.1, ge=0, lt=1, description="share of the time a receiver "
                             "is in a bad burst")
    delay: int = Field(0, ge=0, le=MAX_DELAY, description="age of a message when it "
                       "arrives [steps]; the bound when delay_random")
    delay_random: bool = Field(False, description="each message's delay drawn uniformly "
                               "in 0..delay")


# -- plug-in strategies (docs/strategies.md): each rule's parameters, scaled to metres ---

PreyStrategy = Literal["paper", "couzin", "vicsek", "boids", "domenici"]
PredatorStrategy = Literal["paper", "pure-pursuit", "predictive-pursuit", "wolf-pack",
                           "janosov"]


class Couzin(_Section):
    """Couzin et al. 2002 zones (``prey.strategy = couzin``). Lengths in metres, one body
    length = 1 m (the school's rest spacing ``prey.r``); the zones end at the network's
    radius (the source's r_o = 6 and r_a = 14 body lengths do not fit in ``r_c``)."""

    r_r: float = _pos(1.0, description="zone of repulsion [m] (source: 1 body length), at "
                      "most r_o")
    r_o: float = _pos(2.0, description="outer edge of the zone of orientation [m], between "
                      "r_r and r_a")
    r_a: float = _pos(3.0, description="outer edge of the zone of attraction [m], at least "
                      "r_o; under prey.strategy couzin at most the neighbour lists' "
                      "max(prey.r_c, prey.r)")
    alpha: float = Field(270.0, gt=0, le=360, description="field of perception [deg] "
                         "(source: 270, a blind sector of 90 behind)")
    theta: float = Field(40.0, gt=0, le=36000, description="turn rate limit [deg/s] "
                         "(source: 40, kept in seconds)")
    sigma: float = Field(0.05, ge=0, le=10, description="std of the wrapped-Gaussian "
                         "angular noise [rad] per step (source: 0.05)")

    @model_validator(mode="after")
    def _zones(self) -> "Couzin":
        if not self.r_r <= self.r_o <= self.r_a:
            raise ValueError(f"the zones must nest: r_r ({self.r_r}) <= r_o ({self.r_o}) "
                             f"<= r_a ({self.r_a})")
        return self


class Vicsek(_Section):
    """Vicsek et al. 1995 (``prey.strategy = vicsek``): constant speed ``prey.v_max``, the
    mean heading within ``r`` plus a uniform angular noise of width ``eta``."""

    eta: float = Field(2.0, ge=0, le=2 * math.pi, description="width of the uniform "
                       "angular noise [rad] per step, U[-eta/2, eta/2] (source: 2)")
    r: float = _pos(1.0, description="interaction radius [m] (source: 1 unit, here the "
                    "school's rest spacing prey.r); under prey.strategy vicsek at most the "
                    "neighbour lists' max(prey.r_c, prey.r)")


class Boids(_Section):
    """Reynolds' boids (``prey.strategy = boids``), Processing.org's defaults scaled: 25 px
    = 1 m (the separation radius = ``prey.r``), 2 px/frame = ``prey.v_max`` = 1 m/s, so
    a frame is 0.08 s and the steering limit 0.03 px/frame^2 is 0.19 m/s^2."""

    r_sep: float = _pos(1.0, description="separation radius [m] (source: 25 px); under "
                        "prey.strategy boids at most the neighbour lists' max(prey.r_c, "
                        "prey.r)")
    r_nbr: float = _pos(2.0, description="alignment and cohesion radius [m] (source: 50 px); "
                        "under prey.strategy boids at most max(prey.r_c, prey.r)")
    w_sep: float = _nonneg(1.5, description="weight of separation (source: 1.5)")
    w_ali: float = _nonneg(1.0, description="weight of alignment (source: 1.0)")
    w_coh: float = _nonneg(1.0, description="weight of cohesion (source: 1.0)")
    a_max: float = _pos(0.19, description="limit of each steering force [m/s^2] (source: "
                        "0.03 px/frame^2)")


class Domenici(_Section):
    """Domenici et al. 2011's optimal escape angle (``prey.strategy = domenici``)."""

    speed_ratio: Optional[float] = Field(
        None, gt=0, le=MAX_MAGNITUDE, description="v_prey / v_predator of the escape angle "
        "90 + arcsin(ratio) deg, held at 1 (straight away) above 1; null: prey.v_max / "
        "predators.v_max")


class WolfPack(_Section):
    """Muro et al. 2011's two rules (``predators.strategy = wolf-pack``)."""

    r_s: float = _pos(1.0, description="minimum safe distance to the prey [m] (the "
                      "pod's trap radius r3)")
    band: float = _nonneg(0.5, description="a teammate within r_s + band of the prey is "
                          "'in position' [m]")


class Janosov(_Section):
    """The chaser of Janosov et al. 2017 as re-implemented (``predators.strategy =
    janosov``): the source's R = 0.2 and C = 0.5 scaled to the pod's separation radius."""

    tau: float = Field(1.0, ge=0, le=MAX_TIME, description="prediction time [s] of the "
                       "escaper's point r_e + v_max^e v_e/|v_e| tau (source: 1)")
    r_rep: float = _pos(0.8, description="chaser-chaser repulsion range R [m] (source: "
                        "0.2; here predators.r_sep)")
    c_rep: float = _nonneg(8.0, description="repulsion strength C [m^2] of C v_max (r_i - "
                           "r_j)/d^3 (source: 0.5 at R = 0.2, the same C/R^2 = 12.5)")


class Prey(_Section):
    """The prey swarm as a mobile adaptive network (MODEL.md §4)."""

    count: int = Field(16, ge=1, le=1_000_000, description="number of prey N")
    r_c: float = _pos(3.0, description="communication radius of N_k")
    kappa: float = _nonneg(0.01, description="food sensing noise grows as sqrt(kappa)*distance")
    mu: float = Field(7.0, gt=0, le=1e4, description="ATC step size of the food estimate "
                      "w_k, per second [1/s]")
    nu: float = Field(7.0, gt=0, le=1e4, description="ATC step size of the school velocity "
                      "v^g, per second [1/s]")
    weights: WeightRule = Field("metropolis", description="ATC combination rule of A")
    r: float = _pos(1.0, description="spacing rest length r of delta_k")
    lambda_: float = _nonneg(1.0, alias="lambda", description="food attraction gain")
    beta: float = _nonneg(0.3, description="alignment gain on v^g")
    gamma: float = _nonneg(1.0, description="spacing gain (eq. 2)")
    gamma_sep: float = _nonneg(3.0, description="separation gain, within r")
    v_max: float = _pos(1.0, description="prey speed limit v_max [m/s]")
    r_d: float = _pos(2.0, description="predator detection radius")
    sigma_p: float = _nonneg(0.1, description="noise of measured predator positions [m]")
    lambda_e: float = _nonneg(1.35, description="evasion gain")
    eta: float = _nonneg(0.5, description="fountain (sideways) share of the evasion")
    t_alarm: float = _nonneg(0.3, description="lifetime of a one-hop alarm [s]")
    r_kill: float = _pos(0.25, description="a prey this close to a predator is killed")
    clearance: float = _nonneg(0.15, description="the closest [m] a prey flies at another "
                               "prey (the brake, vehicle.t_brake)")
    strategy: PreyStrategy = Field(
        "paper", description="the prey's rule (docs/strategies.md): the paper's forage and "
        "evade, or a published schooling or escape rule")
    couzin: Couzin = Couzin()
    vicsek: Vicsek = Vicsek()
    boids: Boids = Boids()
    domenici: Domenici = Domenici()
    start: Start = Field(Start(center=(-6.0, -6.0), spacing=0.8),
                         description="start grid (third quadrant)")
    links: Links = Links()


class Predators(_Section):
    """The pod of predators (MODEL.md §5, paper eqs. 1-3, Table I)."""

    count: int = Field(6, ge=1, le=100_000, description="number of predators P")
    lambda_: float = _nonneg(1.3, alias="lambda", description="lambda^p, gain of v^d")
    gamma: float = _nonneg(0.4, description="gamma^p, spacing gain (eq. 2)")
    gamma_sep: float = _nonneg(3.0, description="separation gain")
    r_p: float = _pos(2.5, description="spacing radius and rest length r_p of eq. 2")
    r_sep: float = _pos(0.8, description="separation radius")
    clearance: float = _nonneg(0.3, description="the closest [m] a predator flies at another "
                               "predator or at an escaped prey (the brake, vehicle.t_brake)")
    v_max: float = _pos(1.3, description="predator speed limit v^p_max [m/s]")
    r_sense: float = _pos(40.0, description="prey sensing radius")
    r_comm: float = _pos(40.0, description="communication radius of the predator network")
    sigma_g: float = _nonneg(0.1, description="noise of measured prey positions for x^g [m]")
    mu_g: float = Field(7.0, gt=0, le=1e4, description="ATC step size of x^g, per second "
                        "[1/s]")
    weights: WeightRule = Field("metropolis", description="ATC combination rule for x^g")
    nu: float = Field(7.0, gt=0, le=1e4, description="LMS step size of eq. 3, per second "
                      "[1/s]")
    estimator: Literal["q-lms", "eq3"] = Field(
        "q-lms", description="node-of-interest estimator: LMS on the measured position "
        "(q-lms) or the paper's rank-one eq. 3")
    sigma_d: float = _nonneg(0.1, description="noise of the measured distance d [m]")
    sigma_u: float = _nonneg(0.05, description="noise of the measured direction u")
    tau_vw: float = _pos(0.15, description="time constant [s] smoothing the target "
                         "velocity v_w")
    t_intercept: float = _nonneg(0.1, description="S3 aims this long [s] ahead of the "
                                 "target, at w + t_intercept v_w")
    r1: float = _pos(4.0, description="S0 -> S1 distance to x^g")
    t_lead: float = _nonneg(14.0, description="S0 heads for where the school will be this "
                            "long on [s] (0: straight at x^g)")
    tau_vs: float = _pos(2.0, description="time constant [s] smoothing the school's "
                         "velocity a predator sees")
    r2: float = _pos(2.5, description="encircle radius (the tight ring's)")
    ring_clear: float | None = Field(
        0.35, ge=0, le=1e3, description="the tight ring clears the school's extent by at "
        "least this [m], as far as the pod holds a ring (radius P r_d / pi), r1 and r_lost "
        "growing with it; null: the radii as given (docs/model.md §5.6)")
    k_rad: float = _nonneg(2.0, description="radial gain holding the orbit r2")
    k_slot: float = _pos(2.0, description="gain [1/m] on the arc from an encircling "
                         "predator to its slot on the orbit")
    r3: float = _pos(1.0, description="trap radius")
    c3_rule: Literal["away", "printed"] = Field(
        "away", description="the trap: 'away' comes round the short way to the outlier's "
        "side away from x^g and drives it back from there; 'printed' circles by the sign "
        "printed in Table I")
    r_g: float = _nonneg(1.0, description="a prey is an outlier (trapped) beyond the "
                         "school's radius R plus r_g from x^g, up to one r_g farther, and "
                         "back once within R [m]")
    after_attack: Literal["chase", "encircle-near"] = Field(
        "chase", description="when an attack ends: the whole pod chases again (the paper), "
        "or encircles again where the school is within r1")
    ring_tol: float = _pos(1.0, description="ring closed: all within this of the orbit")
    gap_tol: float = _nonneg(0.3, description="ring closed: largest angular gap at most "
                             "(1 + gap_tol) 2 pi / (predators on the ring)")
    t_attack: float = _pos(6.0, description="longest attack [s]")
    t_hunt: float = Field(120.0, gt=0, le=MAX_TIME, description="the pod goes home after "
                          "hunting this long [s]; the prey still in play are then survivors "
                          "(a pod too small for its school would hunt on to t_max)")
    t_wait: float = Field(80.0, ge=0, le=MAX_TIME, description="a closed ring attacks only "
                          "in open water (the tight ring whole inside the square the pod "
                          "hunts in) until its turn's predator has encircled this long [s]")
    t_dwell: float = _nonneg(1.0, description="least time in a state [s]")
    r_lost: float = _pos(6.0, description="any -> S0 beyond this distance to x^g")
    wall: float = _pos(1.0, description=(
        "the arena's wall for the hunting pod: within this distance [m] of an edge a "
        "predator's velocity out across it fades to zero at the edge"))
    strategy: PredatorStrategy = Field(
        "paper", description="the pod's rule (docs/strategies.md): the paper's state machine, "
        "or a published pursuit rule (S0 while any prey is in sight, else RETURN)")
    wolf_pack: WolfPack = WolfPack()
    janosov: Janosov = Janosov()
    start: Start = Start(center=(5.0, -6.0), spacing=2.0, cols=3)
    links: Links = Links()


class FoodMotion(_Section):
    """How the food source moves (the paper's future work: moving targets). Each kind reads
    its own keys; the others are ignored."""

    kind: Literal["static", "linear", "circle", "waypoints", "random-walk"] = Field(
        "static", description="static: fixed at position; linear: position + velocity t; "
        "circle: around center at radius, once a period; waypoints: from position through "
        "the waypoints at speed; random-walk: seeded Brownian steps of sigma")
    velocity: Position = Field((0.0, 0.0), description="linear: velocity [m/s]")
    center: Position = Field((0.0, 0.0), description="circle: centre [m]; the food starts "
                             "on the circle at the bearing of position from it")
    radius: float = _pos(3.0, description="circle: radius [m]")
    period: float = Field(120.0, gt=0, le=MAX_TIME, description="circle: time of one turn "
                          "[s], counter-clockwise")
    waypoints: Annotated[tuple[Position, ...], Items] = geometry(
        default=(), max_length=MAX_WAYPOINTS,
        description="waypoints: the points visited after position, in order [m]")
    speed: float = _pos(0.1, description="waypoints: speed along the path [m/s]")
    loop: bool = Field(True, description="waypoints: back to position and round again; "
                       "false: stop at the last waypoint")
    sigma: float = _nonneg(0.1, description="random-walk: standard deviation of the "
                           "displacement in one second [m/s^0.5]")

    @model_validator(mode="after")
    def _needs(self) -> "FoodMotion":
        if self.kind == "waypoints" and not self.waypoints:
            raise ValueError("kind waypoints needs at least one waypoint")
        return self


class Food(_Section):
    """The food source ``w_o`` the prey forage for (paper Sec. V: at (6, 6))."""

    position: Position = Field((6.0, 6.0), description="food position w_o [m] (where it "
                               "starts when it moves)")
    motion: FoodMotion = FoodMotion()


class CircleObstacle(_Section):
    """A disc the vehicles fly around and cannot see through."""

    kind: Literal["circle"] = "circle"
    center: Position = Field(description="centre [m]")
    radius: float = _pos(1.0, description="radius [m]")


class PolygonObstacle(_Section):
    """A simple polygon, convex or not (its points in order, not repeated at the end)."""

    kind: Literal["polygon"] = "polygon"
    points: Annotated[tuple[Position, ...], Items] = Field(min_length=3, max_length=MAX_VERTICES,
                                         description="vertices [m], in order")


Obstacle = Annotated[Union[CircleObstacle, PolygonObstacle], Field(discriminator="kind")]


class ObstacleField(_Section):
    """A seeded "unstructured" field of obstacles (:func:`baitball.world.generate`): discs
    and irregular, mostly non-convex polygons placed at random in the arena."""

    count: int = Field(0, ge=0, le=MAX_OBSTACLES, description="obstacles to place (0: none)")
    size: Annotated[tuple[float, float], Items] = Field(
        (0.5, 1.5), description="least and largest radius [m] (a polygon's radius from its "
        "centre varies within it)")
    polygons: float = Field(0.5, ge=0, le=1, description="share of polygons (the rest "
                            "discs)")
    clearance: float = _nonneg(1.0, description="least distance [m] between two obstacles, "
                               "and from the start grids and the food's path (from the "
                               "food: clearance + sim.food_tol)")
    margin: float = _nonneg(1.0, description="least distance [m] from the arena's edge")
    seed: int = Field(0, ge=0, le=2 ** 63 - 1, description="seed of the field's generator "
                      "(the field is part of the scenario: the same for every episode)")

    @model_validator(mode="after")
    def _sizes(self) -> "ObstacleField":
        lo, hi = self.size
        if not 0 < lo <= hi <= MAX_MAGNITUDE:
            raise ValueError(f"size must be [least, largest] with 0 < least <= largest, "
                             f"got [{lo:g}, {hi:g}]")
        return self


class World(_Section):
    """Obstacles in the arena (the paper's future work: unstructured obstacles)."""

    obstacles: Annotated[tuple[Obstacle, ...], Items] = geometry(
        default=(), max_length=MAX_OBSTACLES,
        description="obstacles listed one by one: {kind: circle, center, radius} or "
        "{kind: polygon, points}")
    field: ObstacleField = geometry(default=ObstacleField(),
                                    description="a generated field of obstacles")
    occlusion: Optional[bool] = Field(
        None, description="obstacles block sensing and the networks' links; null: true "
        "when there are obstacles")
    r_avoid: float = _pos(1.0, description="distance [m] from an obstacle's surface within "
                          "which a vehicle steers around it")
    k_avoid: float = _nonneg(0.5, description="gain [m/s] of the push off an obstacle, "
                             "growing from 0 at r_avoid to k_avoid at the surface")
    skin: float = Field(1e-3, gt=0, le=1.0, description="a vehicle driven into an obstacle "
                        "stops this far [m] outside its surface and slides along it")


class Config(_Section):
    """The whole configuration of an episode."""

    sim: Sim = Sim()
    vehicle: Vehicle = Vehicle()
    controller: Controller = Controller()
    prey: Prey = Prey()
    predators: Predators = Predators()
    food: Food = Food()
    world: World = World()

    @model_validator(mode="after")
    def _consistent(self) -> "Config":
        pr, pd = self.prey, self.predators
        if self.sim.dt / self.vehicle.h > MAX_SUBSTEPS:
            raise ValueError(f"sim.dt / vehicle.h ({self.sim.dt / self.vehicle.h:.4g}) must "
                             f"be at most {MAX_SUBSTEPS} controller sub-steps a step")
        if not pd.r2 > pr.r_kill:
            raise ValueError(f"predators.r2 ({pd.r2}) must exceed prey.r_kill ({pr.r_kill})")
        if not pr.r_d < pd.r2:
            raise ValueError(f"prey.r_d ({pr.r_d}) must stay below predators.r2 ({pd.r2}), "
                             "or the whole swarm panics when the ring forms")
        if not pd.r3 > pr.r_kill:
            raise ValueError(f"predators.r3 ({pd.r3}) must exceed prey.r_kill ({pr.r_kill})")
        return self

    @model_validator(mode="after")
    def _strategy_radii(self) -> "Config":
        # a prey's rule sees its neighbours in the kernel's lists, max(r_c, r) long
        pr = self.prey
        reach = max(pr.r_c, pr.r)
        radii = {"couzin": (("couzin.r_a", pr.couzin.r_a),),
                 "vicsek": (("vicsek.r", pr.vicsek.r),),
                 "boids": (("boids.r_sep", pr.boids.r_sep), ("boids.r_nbr", pr.boids.r_nbr))
                 }.get(pr.strategy, ())
        for key, r in radii:
            if r > reach:
                raise ValueError(f"prey.{key} ({r}) must be at most max(prey.r_c, prey.r) "
                                 f"({reach}): the prey see their neighbours that far")
        return self
