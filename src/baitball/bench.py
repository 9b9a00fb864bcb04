"""Benchmarks: steps per second of the paper scenario, of batches and of large swarms,
side by side with the simulators a user would pick instead (VMAS, MPE2).

Every case runs in a fresh Python process (``python -m baitball.bench --case JSON``), so
its ``peak_rss_mb`` is its own and no case warms the next one's caches; a case first runs
once untimed (compiled kernels load from numba's cache, or compile), then ``repeats``
timed times, and reports the median. Peers are imported only here, and only when the
optional extra ``[bench]`` is installed.

Rows (one JSON object a line) carry ``case, mode, backend, n_prey, n_predators, batch,
steps, steps_per_s, agent_steps_per_s, wall_s, peak_rss_mb``; peer rows add ``peer`` and
``ratio`` = baitball's agent-steps/s over the peer's at the same agent counts and batch,
both timed in turns in the peer's process (``ours_agent_steps_per_s``), so that a change of
load on a shared machine hits both sides of the ratio.
"""

from __future__ import annotations

import json
import math
import os
import re
import statistics
import subprocess
import sys
import time
from dataclasses import asdict, dataclass

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # as the command line does (cli.py)

import numpy as np  # noqa: E402

PAPER_N, PAPER_P = 16, 6
#: Obstacles of the scale case among obstacles (``--quick``: a smaller one)
OBSTACLES, OBSTACLES_QUICK = 200, 20
#: Steps a batch case times, by batch size (``baitball bench`` without --quick).
BATCH_STEPS = {1: 300, 64: 100, 1024: 30}


@dataclass(frozen=True)
class ScaleScenario:
    """Layout of the scale cases: the paper's school density on a larger arena.

    Attributes
    ----------
    spacing : float
        Prey grid spacing [m], the paper's 0.8 (same school density).
    gap : float
        Distance from the school's edge to the predators' grid centre [m]; the paper's
        predators start about 10 m from the school.
    food_gap : float
        Distance from the school's edge to the food [m].
    pred_spacing : float
        Predator grid spacing [m], the paper's 2.0.
    margin : float
        Room between the outermost start position and the arena's edge [m].
    obstacle_size : tuple of float
        Least and largest radius [m] of the obstacles of a case among obstacles (a field
        of ``world.field``, discs and polygons, placed around the teams).
    """

    spacing: float = 0.8
    gap: float = 10.0
    food_gap: float = 6.0
    pred_spacing: float = 2.0
    margin: float = 5.0
    obstacle_size: tuple = (0.5, 1.5)

    def overrides(self, n_prey: int, n_pred: int, mode: str, obstacles: int = 0) -> list[str]:
        """``--set`` items of a scale case: school at the origin, predators to its right,
        food above, the arena the smallest square (at least the paper's) that holds them;
        ``obstacles`` of a seeded field around them."""
        half = self.spacing * (math.ceil(math.sqrt(n_prey)) - 1) / 2
        p_half = self.pred_spacing * (math.ceil(math.sqrt(n_pred)) - 1) / 2
        px = half + self.gap
        arena = max(10.0, px + p_half + self.margin, half + self.food_gap + self.margin)
        return [f"sim.mode={mode}", f"prey.count={n_prey}", f"predators.count={n_pred}",
                "prey.start.center=[0.0, 0.0]", f"prey.start.spacing={self.spacing}",
                "prey.start.cols=null", f"predators.start.center=[{px}, 0.0]",
                f"predators.start.spacing={self.pred_spacing}", "predators.start.cols=null",
                f"food.position=[0.0, {half + self.food_gap}]", f"sim.arena={arena}"] + \
            ([f"world.field.count={obstacles}",
              f"world.field.size=[{self.obstacle_size[0]}, {self.obstacle_size[1]}]"]
             if obstacles else [])


def strategy_sets() -> list[str]:
    """The ``--set`` item of every plug-in strategy (docs/strategies.md), prey first."""
    from typing import get_args

    from .config import PredatorStrategy, PreyStrategy
    return [f"{key}={s}" for key, choice in (("prey.strategy", PreyStrategy),
                                             ("predators.strategy", PredatorStrategy))
            for s in get_args(choice) if s != "paper"]


def plan(quick: bool = False, peers: bool = True, repeats: int = 3,
         strategies_only: bool = False) -> list[dict]:
    """The cases of ``baitball bench`` (``quick``: each small enough for CI;
    ``strategies_only``: the paper episode, point-mass, under each strategy and the
    paper's, nothing else)."""
    r = 1 if quick else repeats
    cases = []
    for mode in ("point-mass",) if strategies_only else ("point-mass", "unicycle"):
        cases.append(dict(case="paper", mode=mode, backend="fast", repeats=r,
                          max_steps=40 if quick else None))
    for item in strategy_sets():  # the paper episode under each plug-in strategy
        cases.append(dict(case="paper", mode="point-mass", backend="fast", repeats=r,
                          max_steps=40 if quick else None, strategy=item))
    if strategies_only:
        if quick:
            for c in cases:
                c["min_s"] = 0.0
        return cases
    for B in ((1, 4, 16) if quick else (1, 64, 1024)):
        for mode in ("point-mass", "unicycle"):
            steps = 5 if quick else BATCH_STEPS[B]
            cases.append(dict(case="batch", mode=mode, backend="fast", batch=B, steps=steps,
                              repeats=r))
    sizes = ((200, 4, 3), (400, 4, 3), (800, 8, 3)) if quick else \
        ((1_000, 10, 50), (10_000, 100, 20), (100_000, 100, 5))
    for n, p, steps in sizes:
        for mode in ("point-mass",) if quick or n > 10_000 else ("point-mass", "unicycle"):
            cases.append(dict(case="scale", mode=mode, backend="sparse", n_prey=n,
                              n_predators=p, steps=steps, repeats=1 if n > 10_000 else r))
            if n == sizes[1][0] and mode == "point-mass":  # beside it, among obstacles
                cases.append(dict(cases[-1], obstacles=OBSTACLES_QUICK if quick
                                  else OBSTACLES))
    for api, B in (("parallel", 1), ("make_vec", 4 if quick else 256)):
        cases.append(dict(case="env", api=api, mode="point-mass", batch=B,
                          steps=5 if quick else (300 if B == 1 else 30), repeats=r))
    if not quick:
        cases.append(dict(case="compile", repeats=1))
    if peers:
        for B in ((1, 4) if quick else (1, 64, 1024)):
            steps = 3 if quick else (100 if B == 1 else 30 if B == 64 else 10)
            cases.append(dict(case="peer", peer="vmas", batch=B, steps=steps, repeats=r,
                              ours_steps=5 if quick else None))
        for api in ("parallel", "aec"):
            cases.append(dict(case="peer", peer="mpe2", api=api, batch=1,
                              steps=5 if quick else 200, repeats=r,
                              ours_steps=5 if quick else None))
    if quick:  # one timed run each
        for c in cases:
            c["min_s"] = 0.0
    return cases


# --- finding the peers ------------------------------------------------------------------
# Peers rename their scenarios between releases (MPE2 1.2 made simple_tag_v3 simple_tag_v4),
# so the benchmark looks the name up in what the installed release ships instead of fixing it.

#: Packages that ship MPE's ``simple_tag_v<N>``, in the order they are tried: MPE2, then
#: PettingZoo before 1.25 (``pettingzoo.mpe``; later releases keep only a stub there that
#: points to MPE2, which lists no module and so does not count).
MPE_HOMES = ("mpe2", "pettingzoo.mpe")


class PeerScenarioMissing(LookupError):
    """A peer's package is installed but ships no scenario of the name the benchmark runs.

    Kept apart from ``ImportError``, which means the package is not installed at all.
    """


def pick_version(names, base: str, where: str) -> str:
    """The newest version of a scenario among a package's names.

    Parameters
    ----------
    names : iterable of str
        Module or scenario names, e.g. ``["simple_tag_v3", "simple_tag_v4", "simple_v3"]``.
    base : str
        The scenario's unversioned name, e.g. ``"simple_tag"``.
    where : str
        The package and its version (``"mpe2 1.2.0"``), for the error message.

    Returns
    -------
    str
        ``base_v<N>`` with the highest ``N`` (compared as numbers: ``v10`` beats ``v9``);
        else ``base`` itself when it is among ``names``.

    Raises
    ------
    PeerScenarioMissing
        When ``names`` holds neither.
    """
    names = sorted(set(names))
    pattern = re.compile(rf"{re.escape(base)}_v(\d+)")
    found = [(int(m.group(1)), name) for name in names if (m := pattern.fullmatch(name))]
    if found:
        return max(found)[1]
    if base in names:
        return base
    listed = ", ".join(n for n in names if not n.startswith("_")) or "nothing"
    raise PeerScenarioMissing(f"{where} is installed but ships no {base} (looked for "
                              f"{base}_v<N> and {base}; it has: {listed})")


def _package_dirs(name: str) -> list[str]:
    """The folders of package ``name`` (dotted names too), found without importing it
    (its parent package is not imported either); ``[]`` when it is not installed."""
    import importlib.util
    top, *rest = name.split(".")
    try:
        spec = importlib.util.find_spec(top)
    except (ImportError, ValueError):
        return []
    if spec is None or not spec.submodule_search_locations:
        return []
    dirs = [os.path.join(d, *rest) for d in spec.submodule_search_locations]
    return [d for d in dirs if os.path.isdir(d)]


def _distribution_version(package: str) -> str:
    from importlib.metadata import PackageNotFoundError, version
    try:
        return version(package)
    except PackageNotFoundError:
        return "(version unknown)"


def _mpe_homes() -> list[tuple[str, str, list[str]]]:
    """``(package, "name version", module names)`` of each installed home of MPE that
    lists modules, in the order of :data:`MPE_HOMES`."""
    import pkgutil
    out = []
    for home in MPE_HOMES:
        dirs = _package_dirs(home)
        names = [m.name for m in pkgutil.iter_modules(dirs)] if dirs else []
        if names:
            top = home.split(".")[0]
            out.append((home, f"{top} {_distribution_version(top)}", names))
    return out


def simple_tag_source() -> tuple[str, str]:
    """Where MPE's ``simple_tag`` comes from, without importing it.

    Returns
    -------
    module : str
        The module of the newest ``simple_tag_v<N>``, e.g. ``"mpe2.simple_tag_v4"``.
    where : str
        The package that ships it and its version, e.g. ``"mpe2 1.2.0"``.

    Raises
    ------
    ModuleNotFoundError
        When no package of :data:`MPE_HOMES` is installed (``name`` is ``"mpe2"``).
    PeerScenarioMissing
        When one is, but none ships a ``simple_tag``.
    """
    missing = None
    for home, where, names in _mpe_homes():
        try:
            return f"{home}.{pick_version(names, 'simple_tag', where)}", where
        except PeerScenarioMissing as exc:
            missing = missing or exc
    if missing is not None:
        raise missing
    raise ModuleNotFoundError("MPE2 is not installed (pip install mpe2)", name="mpe2")


def simple_tag():
    """MPE's ``simple_tag`` module, the newest version the installed MPE2 ships.

    Returns
    -------
    module
        A module with ``env`` and ``parallel_env`` (see :func:`simple_tag_source`).

    Raises
    ------
    ModuleNotFoundError
        When MPE2 is not installed.
    PeerScenarioMissing
        When it is, but ships no ``simple_tag`` (or one without ``env``/``parallel_env``).
    """
    import importlib
    module, where = simple_tag_source()
    mod = importlib.import_module(module)
    if not all(hasattr(mod, f) for f in ("env", "parallel_env")):
        raise PeerScenarioMissing(f"{where}: {module} has no env/parallel_env")
    return mod


def vmas_simple_tag() -> str:
    """The name of VMAS's ``simple_tag`` scenario in the installed VMAS.

    ``vmas.make_env`` loads a scenario by file name from anywhere under its
    ``vmas/scenarios`` folder; this looks there the same way, without importing VMAS.

    Returns
    -------
    str
        ``simple_tag`` (VMAS 1.x), or the newest ``simple_tag_v<N>`` should VMAS version it.

    Raises
    ------
    ModuleNotFoundError
        When VMAS is not installed.
    PeerScenarioMissing
        When it is, but ships no such scenario.
    """
    if not _package_dirs("vmas"):
        raise ModuleNotFoundError("VMAS is not installed (pip install vmas)", name="vmas")
    roots = _package_dirs("vmas.scenarios")
    names = [os.path.splitext(f)[0] for root in roots for _, _, files in os.walk(root)
             for f in files if f.endswith(".py") and not f.startswith("_")]
    return pick_version(names, "simple_tag", f"vmas {_distribution_version('vmas')}")


def _check_agents(what: str, n: int) -> None:
    """Refuse a peer env that did not take the agent counts asked for (a renamed keyword
    would leave the scenario's defaults, and the ratios would compare unlike sizes)."""
    if n != PAPER_N + PAPER_P:
        raise RuntimeError(f"{what} built {n} agents, not {PAPER_N} good + {PAPER_P} "
                           "adversaries: its keywords changed")


def peer_source(peer: str) -> str:
    """What a peer case runs, for the printed rows: the package, its version and the
    scenario found in it.

    Parameters
    ----------
    peer : {"vmas", "mpe2"}
        The peer of a ``case="peer"`` spec.

    Returns
    -------
    str
        E.g. ``"vmas 1.5.2, scenario simple_tag"`` or ``"mpe2 1.2.0, mpe2.simple_tag_v4"``.

    Raises
    ------
    ModuleNotFoundError
        When the peer is not installed.
    PeerScenarioMissing
        When it is, but ships no ``simple_tag``.
    """
    if peer == "vmas":
        scenario = vmas_simple_tag()
        return f"vmas {_distribution_version('vmas')}, scenario {scenario}"
    module, where = simple_tag_source()
    return f"{where}, {module}"


def peers_available() -> dict[str, bool]:
    """Which peers are installed (without importing them); an installed one that ships
    no ``simple_tag`` counts, and its case fails with :class:`PeerScenarioMissing`."""
    return {"vmas": bool(_package_dirs("vmas")), "mpe2": bool(_mpe_homes())}


# --- running one case (in the child process) --------------------------------------------

def _peak_rss_mb() -> float:
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


#: Timed repeats go on until they add up to this many seconds (at most MAX_REPEATS): one
#: paper episode takes 0.05 s, too short for a median of 3 on a shared machine.
MIN_TIMED_S = 1.0
MAX_REPEATS = 25


def _repeat(fn, spec: dict) -> list:
    """Results of ``fn() -> (wall_s, ...)``, at least ``spec["repeats"]`` of them."""
    out = [fn() for _ in range(spec["repeats"])]
    least = spec.get("min_s", MIN_TIMED_S)
    while sum(r[0] for r in out) < least and len(out) < MAX_REPEATS:
        out.append(fn())
    return out


def _row(spec: dict, n: int, p: int, B: int, steps: int, walls: list[float], **extra) -> dict:
    wall = statistics.median(walls)
    row = dict(case=spec["case"], mode=spec.get("mode"), backend=spec.get("backend"),
               n_prey=n, n_predators=p, batch=B, steps=steps,
               steps_per_s=steps / wall, agent_steps_per_s=steps * B * (n + p) / wall,
               wall_s=wall, peak_rss_mb=_peak_rss_mb(), repeats=len(walls),
               wall_s_all=walls)
    row.update(extra)
    return row


def _paper(spec):
    from .config import load_config
    from .engine import Runner, init
    strategy = [spec["strategy"]] if spec.get("strategy") else []
    cfg = load_config("paper", overrides=[f"sim.mode={spec['mode']}", *strategy])
    cap = spec.get("max_steps") or 10 ** 9

    def episode():
        t0 = time.perf_counter()
        run, n = Runner(*init(cfg, [0], backend=spec["backend"])), 0
        while not run.state.done.all() and n < cap:
            run.step()
            n += 1
        return time.perf_counter() - t0, n

    t0 = time.perf_counter()
    episode()  # load (or compile) the kernels
    warm = time.perf_counter() - t0
    runs = _repeat(episode, spec)
    extra = {"strategy": spec["strategy"]} if strategy else {}
    return _row(spec, PAPER_N, PAPER_P, 1, runs[0][1], [w for w, _ in runs], warmup_s=warm,
                note="init + whole episode, seed 0" if cap > 10 ** 8 else "first steps",
                **extra)


def _batch_runner(mode: str, backend: str, B: int, K: int):
    """``run() -> (wall_s,)``: the first K steps of paper episodes 0..B-1 (kernels loaded)."""
    from .config import load_config
    from .engine import Runner, init
    cfg = load_config("paper", overrides=[f"sim.mode={mode}"])
    seeds = list(range(B))
    for batch in {1, B}:  # load the kernels, the threaded path too
        warm = Runner(*init(cfg, seeds[:batch], backend=backend))
        warm.step()
        warm.step()

    def run():
        runner = Runner(*init(cfg, seeds, backend=backend))
        t0 = time.perf_counter()
        for _ in range(K):
            runner.step()
        return (time.perf_counter() - t0,)
    return run


def _batch(spec):
    B, K = spec["batch"], spec["steps"]
    run = _batch_runner(spec["mode"], spec["backend"], B, K)
    walls = [w for w, in _repeat(run, spec)]
    return _row(spec, PAPER_N, PAPER_P, B, K, walls, note=f"first {K} steps of seeds 0..{B - 1}")


def _side_by_side(spec, peer_run, row: dict) -> dict:
    """Time baitball's batch case in turns with the peer's (same process, same minutes),
    so that a change of load on a shared machine hits both; set the row's ratios."""
    B = spec["batch"]
    K = spec.get("ours_steps") or BATCH_STEPS.get(B, 30)
    ours = {m: _batch_runner(m, "fast", B, K) for m in ("point-mass", "unicycle")}
    walls = {"peer": [], "point-mass": [], "unicycle": []}
    least = spec.get("min_s", MIN_TIMED_S)
    while (len(walls["peer"]) < spec["repeats"]
           or sum(walls["peer"]) < least and len(walls["peer"]) < MAX_REPEATS):
        walls["peer"].append(peer_run()[0])
        for m, run in ours.items():  # ours for a quarter of the peer's time, at least once
            spent = 0.0
            while spent == 0.0 or spent < walls["peer"][-1] / 4 and len(walls[m]) < 400:
                walls[m].append(run()[0])
                spent += walls[m][-1]
    per_step = B * (PAPER_N + PAPER_P)
    peer = spec["steps"] * per_step / statistics.median(walls["peer"])
    got = {m: K * per_step / statistics.median(walls[m]) for m in ours}
    return _row(spec, PAPER_N, PAPER_P, B, spec["steps"], walls["peer"], **row, ours_steps=K,
                ours_agent_steps_per_s=got["point-mass"],
                ours_unicycle_agent_steps_per_s=got["unicycle"],
                ratio=got["point-mass"] / peer, ratio_unicycle=got["unicycle"] / peer)


def scale_check(cfg, states) -> dict:
    """Validity figures of a scale run: summary, no NaN, counts, speeds within limits."""
    from .metrics import Monitor, summary
    mon = Monitor(cfg, states[0])
    vmax = 0.0
    pr, pd, veh = cfg.prey, cfg.predators, cfg.vehicle
    N = states[0].n_prey
    margin = veh.u1_margin if cfg.sim.mode == "unicycle" else 1.0
    speed_ok, finite = True, True
    for old, new in zip(states, states[1:]):
        mon.update(old, new)
        sp = np.sqrt((new.vel ** 2).sum(axis=-1))
        vmax = max(vmax, float(sp.max()))
        speed_ok &= bool((sp[:, :N] <= margin * pr.v_max + 1e-9).all()
                         and (sp[:, N:] <= margin * pd.v_max + 1e-9).all())
        finite &= all(np.isfinite(new.__dict__[k]).all() for k in
                      ("pos", "theta", "vel", "w", "vg", "xg", "wp", "vw"))
    s = summary(cfg, states[-1], mon, 0, 0)
    counts = s["killed"] + s["escaped"] + s["alive"] == N
    json.dumps(s, allow_nan=False)  # no NaN in the summary
    return dict(valid=bool(finite and counts and speed_ok), killed=s["killed"],
                escaped=s["escaped"], alive=s["alive"], max_speed=vmax,
                min_prey_distance=s["min_prey_distance"])


def _scale(spec):
    from .config import load_config
    from .engine import init, step
    n, p, K = spec["n_prey"], spec["n_predators"], spec["steps"]
    cfg = load_config("paper", overrides=ScaleScenario().overrides(n, p, spec["mode"],
                                                                 spec.get("obstacles", 0)))
    small = load_config("paper", overrides=ScaleScenario().overrides(100, 4, spec["mode"]))
    eng, st = init(small, [0], backend=spec["backend"])  # load the kernels
    step(eng, step(eng, st))
    walls, t_init = [], []
    for _ in range(spec["repeats"]):
        t0 = time.perf_counter()
        eng, st = init(cfg, [0], backend=spec["backend"])
        t1 = time.perf_counter()
        states = [st]
        for _ in range(K):
            states.append(step(eng, states[-1]))
        walls.append(time.perf_counter() - t1)
        t_init.append(t1 - t0)
        if len(walls) < spec["repeats"]:
            del states
    row = _row(spec, n, p, 1, K, walls, init_s=statistics.median(t_init),
               ms_per_step=1e3 * statistics.median(walls) / K,
               arena=cfg.sim.arena, note=f"first {K} steps, seed 0, school spacing 0.8")
    row["obstacles"] = spec.get("obstacles", 0)
    row["peak_rss_mb"] = _peak_rss_mb()
    row.update(scale_check(cfg, states))
    return row


def _vmas(spec):
    import torch
    import vmas
    B, K = spec["batch"], spec["steps"]
    scenario = vmas_simple_tag()
    env = vmas.make_env(scenario, num_envs=B, device="cpu", continuous_actions=True,
                        seed=0, num_good_agents=PAPER_N, num_adversaries=PAPER_P,
                        num_landmarks=0)
    _check_agents(f"vmas {vmas.__version__} {scenario}", env.n_agents)
    env.reset()
    actions = env.get_random_actions()
    for _ in range(2):
        env.step(actions)
    def run():
        t0 = time.perf_counter()
        for _ in range(K):
            env.step(actions)
        return (time.perf_counter() - t0,)

    return _side_by_side(spec, run, dict(
        mode="holonomic", backend="torch-cpu", peer="VMAS simple_tag",
        peer_version=vmas.__version__, peer_source=peer_source("vmas"),
        torch_threads=torch.get_num_threads(),
        note="env.step with fixed random actions, 16 good agents v 6 adversaries, "
             "no landmarks"))


def _mpe2(spec):
    module, where = simple_tag_source()
    simple_tag_env = simple_tag()
    K = spec["steps"]
    kw = dict(num_good=PAPER_N, num_adversaries=PAPER_P, num_obstacles=0,
              max_cycles=10 ** 9, continuous_actions=True)
    aec = spec.get("api") == "aec"
    env = simple_tag_env.env(**kw) if aec else simple_tag_env.parallel_env(**kw)
    env.reset(seed=0)
    _check_agents(f"{where} {module}", len(env.agents))
    rng = np.random.default_rng(0)
    actions = {a: rng.uniform(0.0, 1.0, env.action_space(a).shape).astype(np.float32)
               for a in env.agents}

    def cycle():
        # one step of every agent: parallel_env.step once, or env.step once per agent
        if aec:
            for _ in range(len(actions)):
                env.step(actions[env.agent_selection])
        else:
            env.step(actions)

    cycle()
    def run():
        env.reset(seed=0)
        t0 = time.perf_counter()
        for _ in range(K):
            cycle()
        return (time.perf_counter() - t0,)

    how = "env.step once per agent (AEC)" if aec else "parallel_env.step"
    return _side_by_side(spec, run, dict(
        mode="point-mass", backend="numpy", peer=f"MPE2 simple_tag ({spec.get('api', 'parallel')})",
        peer_version=where.split()[-1], peer_source=f"{where}, {module}",
        note=f"{how} with fixed actions, 16 good v 6 adversaries, no obstacles"))


def _env(spec):
    """The learning interfaces' ``step`` with actions drawn in advance, every vehicle
    counted (one PettingZoo ``parallel_env`` episode, every agent learning; or
    ``gymnasium.make_vec("baitball/Hunt-v0")``, the pod learning)."""
    import gymnasium
    import numpy as np

    from .envs import parallel_env
    K, B, mode = spec["steps"], spec["batch"], spec["mode"]
    rng = np.random.default_rng(0)
    if spec["api"] == "parallel":
        env = parallel_env(learners="all", sim__mode=mode)
        pool = [{a: env.action_space(a).sample() for a in env.possible_agents}
                for _ in range(K)]
        step = env.step
    else:
        env = gymnasium.make_vec("baitball/Hunt-v0", num_envs=B, sim__mode=mode)
        sp = env.action_space
        pool = rng.uniform(sp.low, sp.high, size=(K,) + sp.shape).astype(sp.dtype)
        step = env.step

    def run():
        env.reset(seed=0)
        t0 = time.perf_counter()
        for a in pool:
            step(a)
        return (time.perf_counter() - t0,)

    run()  # load the kernels
    walls = [w for w, in _repeat(run, spec)]
    return _row(spec, PAPER_N, PAPER_P, B, K, walls, api=spec["api"],
                note=f"{spec['api']} env, {mode}, actions drawn in advance")


def _compile(spec):
    """``baitball run --no-plots`` of the paper scenario in a fresh process, with an empty
    kernel cache (it compiles) and again with that cache: the wall times."""
    import os
    import tempfile
    with tempfile.TemporaryDirectory() as tmp:
        env = dict(os.environ, NUMBA_CACHE_DIR=os.path.join(tmp, "cache"))
        cmd = [sys.executable, "-m", "baitball.cli", "run", "--no-plots", "--quiet",
               "--out", os.path.join(tmp, "run")]
        walls = []
        for _ in range(2):
            t0 = time.perf_counter()
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            walls.append(time.perf_counter() - t0)
    return dict(case="compile", cold_s=walls[0], cached_s=walls[1], peak_rss_mb=None,
                note="baitball run --no-plots, paper preset: empty cache, then cached")


def run_case(spec: dict) -> dict:
    """Run one case in this process and return its row."""
    fn = {"paper": _paper, "batch": _batch, "scale": _scale, "env": _env,
          "compile": _compile}.get(spec["case"])
    if fn is None:
        fn = {"vmas": _vmas, "mpe2": _mpe2}[spec["peer"]]
    return fn(spec)


def run_isolated(spec: dict, timeout: float = 1800) -> dict:
    """Run one case in a fresh interpreter; a failure becomes a row with ``error``."""
    cmd = [sys.executable, "-m", "baitball.bench", "--case", json.dumps(spec)]
    try:
        res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return dict(spec, error=f"timed out after {timeout:.0f} s")
    lines = [ln for ln in res.stdout.splitlines() if ln.startswith("{")]
    if res.returncode != 0 or not lines:
        err = (res.stderr.strip().splitlines() or ["no output"])[-1]
        return dict(spec, error=err)
    return json.loads(lines[-1])


# --- the whole run ----------------------------------------------------------------------

def add_ratios(rows: list[dict]) -> None:
    """Give each peer row without them ``ratio`` = baitball / peer agent-steps/s at the same
    batch (baitball's point-mass ``batch`` row; ``ratio_unicycle`` its unicycle row). Peer
    cases measure theirs side by side, which these rows keep."""
    ours = {(r["mode"], r["batch"]): r for r in rows
            if r.get("case") == "batch" and r.get("backend") == "fast" and "error" not in r}
    for r in rows:
        if r.get("case") != "peer" or "error" in r or "ratio" in r:
            continue
        for mode, key in (("point-mass", "ratio"), ("unicycle", "ratio_unicycle")):
            o = ours.get((mode, r["batch"]))
            r[key] = o["agent_steps_per_s"] / r["agent_steps_per_s"] if o else None


def _exponents(a: dict, b: dict) -> tuple[float, float]:
    ratio = b["n_prey"] / a["n_prey"]
    grow = math.log(b["ms_per_step"] / a["ms_per_step"]) / math.log(ratio)
    nlogn = math.log(b["n_prey"] * math.log(b["n_prey"])
                     / (a["n_prey"] * math.log(a["n_prey"]))) / math.log(ratio)
    return grow, nlogn


def add_growth(rows: list[dict]) -> None:
    """Cost per step against N on the scale rows: the exponent ``a`` of ``t ~ N^a``
    from the previous size (``growth_exponent``) and from the smallest
    (``growth_exponent_total``), beside the exponents of ``N log N`` over the same spans."""
    for mode in ("point-mass", "unicycle"):
        sc = sorted((r for r in rows if r.get("case") == "scale" and r.get("mode") == mode
                     and "error" not in r and not r.get("obstacles")),
                    key=lambda r: r["n_prey"])
        for a, b in zip(sc, sc[1:]):
            b["growth_exponent"], b["nlogn_exponent"] = _exponents(a, b)
            b["growth_exponent_total"], b["nlogn_exponent_total"] = _exponents(sc[0], b)


def _find(rows, **match):
    for r in rows:
        if "error" not in r and all(r.get(k) == v for k, v in match.items()):
            return r
    return None


def targets(rows: list[dict]) -> list[dict]:
    """The issue's targets against the rows of a full run: one row each with ``target``,
    ``value``, ``need`` and ``met`` (None when a row it needs is missing)."""
    out = []

    def add(name, value, need, ok):
        out.append(dict(case="target", target=name, value=value, need=need,
                        met=None if value is None else bool(ok(value, need))))

    ge, le = (lambda v, n: v >= n), (lambda v, n: v <= n)
    for mode, need in (("point-mass", 30_000), ("unicycle", 10_000)):
        r = _find(rows, case="paper", mode=mode, backend="fast", strategy=None)
        add(f"paper episode, {mode}, steps/s", r and r["steps_per_s"], need, ge)
    vmas = _find(rows, case="peer", peer="VMAS simple_tag", batch=1024)
    add("B = 1024, point-mass agent-steps/s over VMAS simple_tag's", vmas and vmas["ratio"],
        20, ge)
    for api in ("parallel", "aec"):
        r = _find(rows, case="peer", peer=f"MPE2 simple_tag ({api})")
        add(f"B = 1, point-mass agent-steps/s over MPE2 simple_tag's ({api})",
            r and r["ratio"], 100, ge)
    for mode, need in (("point-mass", 25), ("unicycle", 20)):
        r = _find(rows, case="scale", mode=mode, n_prey=10_000, obstacles=0)
        add(f"10,000 prey + 100 predators, {mode}, steps/s", r and r["steps_per_s"], need, ge)
    r = _find(rows, case="scale", mode="point-mass", n_prey=10_000, obstacles=OBSTACLES)
    add(f"10,000 prey + 100 predators among {OBSTACLES} obstacles, point-mass, steps/s",
        r and r["steps_per_s"], 15, ge)
    r = _find(rows, case="scale", mode="point-mass", n_prey=100_000)
    add("100,000 prey, peak RSS MB", r and r["peak_rss_mb"], 1024, le)
    if r is not None and "growth_exponent_total" in r:
        add("cost per step from 1,000 to 100,000 prey: exponent of N (N log N's)",
            r["growth_exponent_total"], round(r["nlogn_exponent_total"], 3), le)
    r = _find(rows, case="env", api="parallel")
    add("PettingZoo parallel_env, one point-mass episode, agent-steps/s",
        r and r["agent_steps_per_s"], 30_000, ge)
    r = _find(rows, case="env", api="make_vec", batch=256)
    add("gymnasium.make_vec Hunt-v0 x256, point-mass, agent-steps/s",
        r and r["agent_steps_per_s"], 400_000, ge)
    r = _find(rows, case="compile")
    add("first run, compiling, wall s", r and r["cold_s"], 20, le)
    add("cached run of the paper scenario, wall s", r and r["cached_s"], 1.5, le)
    return out


def format_target(t: dict) -> str:
    met = {True: "met", False: "MISSED", None: "not measured"}[t["met"]]
    value = "-" if t["value"] is None else f"{t['value']:,.2f}"
    sign = "<=" if any(w in t["target"] for w in ("RSS", "exponent", "wall s")) else ">="
    return f"  {met:<12} {t['target']}: {value} (need {sign} {t['need']:,})"


_COLS = [("case", "{:<6}"), ("mode", "{:<10}"), ("backend", "{:<9}"), ("n_prey", "{:>7}"),
         ("n_predators", "{:>4}"), ("batch", "{:>5}"), ("steps", "{:>5}"),
         ("steps_per_s", "{:>10.1f}"), ("agent_steps_per_s", "{:>12.0f}"),
         ("wall_s", "{:>8.3f}"), ("peak_rss_mb", "{:>7.0f}"), ("peer", "{:<26}"),
         ("ratio", "{:>7.1f}")]
_HEAD = ["case", "mode", "backend", "N", "P", "B", "steps", "steps/s", "agent-steps/s",
         "wall s", "RSS MB", "peer", "ratio"]


def format_row(r: dict) -> str:
    if "error" in r:
        what = r.get("peer") or r.get("mode")
        return f"{r['case']:<6} {what:<10} ERROR: {r['error']}"
    out = []
    for (key, fmt), head in zip(_COLS, _HEAD):
        v = r.get(key)
        width = int("".join(c for c in fmt.split(":")[1] if c.isdigit() or c == ".")
                    .split(".")[0] or 0)
        out.append(" " * width if v is None else fmt.format(v))
    line = " ".join(out)
    if r.get("case") == "scale":
        line += f"  {r['ms_per_step']:.1f} ms/step, valid={r['valid']}"
        if r.get("obstacles"):
            line += f", among {r['obstacles']} obstacles"
        if "growth_exponent" in r:
            line += (f", N^{r['growth_exponent']:.2f} from the last size (N log N: "
                     f"^{r['nlogn_exponent']:.2f}), N^{r['growth_exponent_total']:.2f} from "
                     f"the first (^{r['nlogn_exponent_total']:.2f})")
    if r.get("ratio_unicycle") is not None:
        line += f"  (unicycle ratio {r['ratio_unicycle']:.1f})"
    if r.get("peer_source"):
        line += f"  {r['peer_source']}"
    if r.get("case") == "env":
        line += f"  {r['api']}"
    if r.get("strategy"):
        line += f"  {r['strategy']}"
    if r.get("case") == "compile":
        line = (f"compile  first run {r['cold_s']:.1f} s (compiling), then "
                f"{r['cached_s']:.2f} s (cached)")
    return line


def header() -> str:
    widths = []
    for key, fmt in _COLS:
        spec = fmt.split(":")[1].rstrip("}")
        digits = "".join(c for c in spec if c.isdigit() or c == ".").split(".")[0]
        widths.append(int(digits or 0))
    return " ".join(h.ljust(w) if "<" in f else h.rjust(w)
                    for h, w, (_, f) in zip(_HEAD, widths, _COLS))


def machine() -> dict:
    """What the figures were measured on."""
    import os
    import platform
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            cpu = next(ln.split(":", 1)[1].strip() for ln in f if ln.startswith("model name"))
    except (OSError, StopIteration):
        pass
    import numba

    from .engine import batch
    return dict(cpu=cpu, cores=os.cpu_count(), kernel_threads=batch.THREADS,
                python=platform.python_version(), numpy=np.__version__,
                numba=numba.__version__)


def strategy_table(rows: list[dict]) -> list[str]:
    """The paper episode's steps/s (point-mass, fast) under each strategy, beside the
    paper's and as a share of it."""
    paper = [r for r in rows if r.get("case") == "paper" and r.get("mode") == "point-mass"
             and r.get("backend") == "fast"]
    ref = _find(paper, strategy=None)
    out = ["the paper episode under each strategy (point-mass, fast backend, seed 0):",
           f"  {'strategy':<38} {'steps':>6} {'steps/s':>10} {'of the paper':>13}"]
    for r in paper:
        name = r.get("strategy") or "paper"
        if "error" in r:
            out.append(f"  {name:<38} ERROR: {r['error']}")
            continue
        share = f"{r['steps_per_s'] / ref['steps_per_s']:.2f}x" if ref else "-"
        out.append(f"  {name:<38} {r['steps']:>6} {r['steps_per_s']:>10.1f} {share:>13}")
    return out


def run(quick: bool = False, peers: bool = True, repeats: int = 3, echo=print,
        strategies_only: bool = False) -> list[dict]:
    """Run every case (peers when installed), print the table, return the rows."""
    have = peers_available()
    cases = plan(quick, peers, repeats, strategies_only)
    skipped = sorted({c["peer"] for c in cases if c["case"] == "peer" and not have[c["peer"]]})
    cases = [c for c in cases if c["case"] != "peer" or have[c["peer"]]]
    found = {}  # peer -> what its cases run, or why they cannot
    for peer in sorted({c["peer"] for c in cases if c["case"] == "peer"}):
        try:
            found[peer] = peer_source(peer)
        except PeerScenarioMissing as exc:
            found[peer] = exc
    echo(header())
    rows = []
    for spec in cases:
        why = found.get(spec.get("peer")) if spec["case"] == "peer" else None
        # a peer installed without its scenario: an error row, no process started
        row = dict(spec, error=str(why)) if isinstance(why, Exception) else run_isolated(spec)
        rows.append(row)
        echo(format_row(row))
    add_ratios(rows)
    add_growth(rows)
    echo("")
    for line in strategy_table(rows):
        echo(line)
    echo("")
    for r in rows:
        if r.get("case") in ("peer", "scale") and "error" not in r:
            echo(format_row(r))
    for peer, what in found.items():
        echo(f"peer {peer}: {what}")
    if skipped:
        echo(f"peers not installed: {', '.join(skipped)} (pip install 'baitball[bench]')")
    if not quick and not strategies_only:
        goals = targets(rows)
        echo("targets:")
        for t in goals:
            echo(format_target(t))
        rows.extend(goals)
    echo(f"figures: median of at least {1 if quick else repeats} timed repeats (more until "
         f"they add up to {MIN_TIMED_S:g} s) after one untimed run, each case in a fresh "
         "process; on a shared machine expect noise")
    return rows


def _child() -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m baitball.bench")
    ap.add_argument("--case", required=True, help="JSON case spec")
    spec = json.loads(ap.parse_args().case)
    try:
        row = run_case(spec)
    except PeerScenarioMissing as exc:  # the message alone, the last line the parent reads
        print(exc, file=sys.stderr)
        return 1
    print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(_child())


__all__ = ["ScaleScenario", "plan", "run", "run_case", "run_isolated", "add_ratios",
           "PeerScenarioMissing", "pick_version", "simple_tag", "simple_tag_source",
           "vmas_simple_tag", "peer_source", "peers_available",
           "strategy_sets", "strategy_table",
           "add_growth", "targets", "format_row", "format_target", "machine", "scale_check",
           "asdict"]
