"""Sweep specifications: what to run, and the seed of every run.

A spec (YAML or TOML) names a base configuration, the keys to sweep and how many seeds
to run at each point::

    base:                      # the configuration every point starts from
      preset: paper            # a bundled preset (null: the model defaults)
      config: tuned.yaml       # optional file merged over it (relative to the spec)
      set:                     # optional overrides: {dotted.key: value} or ["key=value"]
        sim.mode: point-mass
    grid:                      # optional: every combination of these values
      predators.count: [4, 6, 8]
    random:                    # optional: `samples` points drawn from these ranges
      samples: 5
      ranges:
        predators.lambda: {uniform: [1.0, 1.6]}
    seeds: 20                  # runs per point
    root_seed: 2024            # the one root every seed derives from
    common_seeds: false        # true: replicate k has the same seed at every point

The canonical enumeration: grid points in the order of ``itertools.product`` over the
grid keys as written, each crossed with the random samples ``0..samples-1``; point
``p`` holds runs ``p * seeds + k`` for replicates ``k = 0..seeds-1``. Run ``i``'s seed
is drawn from ``SeedSequence(root_seed, spawn_key=(0, i))`` (``(0, k)`` with
``common_seeds``), random sample ``j`` from ``SeedSequence(root_seed, spawn_key=(1,
j))``: neither depends on the order in which runs execute, the backend or the number of
workers.

Every problem (unknown key, empty grid, bad seed count, malformed file) is raised as
:class:`~baitball.errors.ConfigError` with one line naming the file and the key, before
anything runs. A sweep has at most :data:`MAX_POINTS` points (each one's configuration
is validated up front, and the manifest lists them); its runs, ``points x seeds`` of
them, are enumerated lazily (:meth:`Spec.iter_runs`), so a sweep of 10^9 seeds starts
its first runs at once.
"""

from __future__ import annotations

import copy
import itertools
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np

from ..config import Config, load_config, merge, preset_names, read_mapping, to_dict, validate
from ..errors import ConfigError, short, shown
from ..seeds import check_seed

SPEC_KEYS = ("description", "base", "grid", "random", "seeds", "root_seed", "common_seeds")
BASE_KEYS = ("preset", "config", "set")
RANDOM_KEYS = ("samples", "ranges")
#: Random range kinds and what their parameters mean.
DISTRIBUTIONS = {
    "uniform": "[low, high]: a float drawn uniformly",
    "loguniform": "[low, high], 0 < low: a float whose log is uniform",
    "integers": "[low, high]: an integer, both ends included",
    "choice": "[a, b, ...]: one of the listed values, equally likely",
}
_RUN_STREAM, _SAMPLE_STREAM = 0, 1
#: Most points of a sweep (grid combinations x random samples)
MAX_POINTS = 100_000
#: Most runs of a sweep: run indices stay exact integers in any table (< 2^53)
MAX_RUNS = 10 ** 15


@dataclass(frozen=True)
class Point:
    """One point of the sweep: its index and the value of every swept key."""

    index: int
    values: dict[str, Any]
    config: Config


@dataclass(frozen=True)
class RunSpec:
    """One run: its index in the canonical enumeration, point, replicate and seed."""

    index: int
    point: int
    replicate: int
    seed: int


@dataclass
class Spec:
    """A parsed, fully validated sweep specification."""

    source: str
    data: dict[str, Any]               # the spec as written (plain data)
    base: dict[str, Any]               # the resolved base configuration (to_dict)
    grid: dict[str, list]              # dotted key -> values
    ranges: dict[str, tuple[str, list]]  # dotted key -> (distribution, parameters)
    samples: int
    seeds: int
    root_seed: int
    common_seeds: bool
    points: list[Point] = field(default_factory=list)

    @property
    def keys(self) -> list[str]:
        """The swept keys: grid keys as written, then random keys (sorted)."""
        return list(self.grid) + sorted(self.ranges)

    @property
    def n_runs(self) -> int:
        return len(self.points) * self.seeds

    def run(self, i: int) -> RunSpec:
        """Run ``i`` of the canonical enumeration."""
        p, k = divmod(i, self.seeds)
        return RunSpec(i, p, k, run_seed(self.root_seed, k if self.common_seeds else i))

    def iter_runs(self, skip=()) -> "Iterator[RunSpec]":
        """Every run in canonical order, lazily, but those whose index is in ``skip``."""
        for i in range(self.n_runs):
            if i not in skip:
                yield self.run(i)

    def runs(self) -> list[RunSpec]:
        """Every run in canonical order, as a list (:meth:`iter_runs` for a large sweep)."""
        return list(self.iter_runs())

    def manifest_spec(self) -> dict[str, Any]:
        """What identifies the sweep: a resumed sweep must match it exactly."""
        return {"spec": self.data, "base_config": self.base,
                "points": [p.values for p in self.points]}


def run_seed(root: int, key: int) -> int:
    """The episode seed of run (or replicate) ``key``: 63 bits of its SeedSequence child.

    Equal to ``SeedSequence(root).spawn(1)[0].spawn(key + 1)[key]``'s first 64-bit word,
    halved so it fits a signed 64-bit column; ``baitball run --seed`` reproduces it.
    """
    ss = np.random.SeedSequence(root, spawn_key=(_RUN_STREAM, key))
    return int(ss.generate_state(1, dtype=np.uint64)[0] >> np.uint64(1))


def _sample_rng(root: int, j: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(
        np.random.SeedSequence(root, spawn_key=(_SAMPLE_STREAM, j))))


# -- reading ----------------------------------------------------------------------------

def _read(path: Path) -> dict[str, Any]:
    data = read_mapping(path, "sweep spec")
    try:  # the spec goes into manifest.json verbatim
        return json.loads(json.dumps(data, allow_nan=False))
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{path}: holds a value JSON cannot keep ({exc})") from None


def _count(where: str, value: Any, least: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise ConfigError(f"{where}: must be an integer, got {short(value)}")
    if value < least:
        raise ConfigError(f"{where}: must be >= {least}, got {value}")
    return value


def _once(where: str, name: str, out: dict) -> None:
    """Refuse a swept key written twice (``a.b`` and ``a: {b: ...}``): one would be
    dropped without a word."""
    if not isinstance(name, str) or not name:
        raise ConfigError(f"{where}: {short(name)}: a key must be a non-empty string")
    if name in out:
        raise ConfigError(f"{where}.{shown(name)}: given twice (as a dotted key and in a "
                          "nested table, or twice in one)")


def _flatten_grid(where: str, node: Any, prefix: str, out: dict[str, list]) -> None:
    """Dotted keys (``a.b: [...]``) and nested tables (``[grid.a] b = [...]``) alike."""
    for key, value in node.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            if not value:
                raise ConfigError(f"{where}.{shown(name)}: empty table")
            _flatten_grid(where, value, f"{name}.", out)
        elif isinstance(value, list):
            if not value:
                raise ConfigError(f"{where}.{shown(name)}: empty list of values")
            _once(where, name, out)
            out[name] = value
        else:
            raise ConfigError(f"{where}.{shown(name)}: expected a list of values, got {short(value)}")


def _flatten_ranges(where: str, node: Any, prefix: str, out: dict) -> None:
    for key, value in node.items():
        name = f"{prefix}{key}"
        if not isinstance(value, dict) or not value:
            raise ConfigError(f"{where}.{shown(name)}: expected a range such as "
                              f"{{uniform: [low, high]}}, got {short(value)}")
        kinds = set(value) & set(DISTRIBUTIONS)
        if not kinds:  # a nested table of keys
            _flatten_ranges(where, value, f"{name}.", out)
            continue
        if len(value) != 1:
            raise ConfigError(f"{where}.{shown(name)}: one distribution per key, got {short(sorted(value))}")
        kind, params = next(iter(value.items()))
        _once(where, name, out)
        out[name] = (kind, _check_range(f"{where}.{shown(name)}.{kind}", kind, params))


#: Bounds of an ``integers`` range: numpy draws int64
_INT64 = (-2 ** 63, 2 ** 63 - 1)


def _is_number(x: Any) -> bool:
    # an int past float's range is no number of a range (math.isfinite would overflow)
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        return False
    return _INT64[0] <= x <= _INT64[1] if isinstance(x, int) else math.isfinite(x)


def _check_range(where: str, kind: str, params: Any) -> list:
    if not isinstance(params, list) or not params:
        raise ConfigError(f"{where}: expected {DISTRIBUTIONS[kind]}, got {short(params)}")
    if kind == "choice":
        return params
    if len(params) != 2 or not all(_is_number(p) for p in params):
        raise ConfigError(f"{where}: expected {DISTRIBUTIONS[kind]} (integers within "
                          f"+-2^63, finite floats), got {short(params)}")
    lo, hi = params
    if kind == "integers":
        if not all(isinstance(p, int) for p in params) or lo > hi:
            raise ConfigError(f"{where}: expected integers low <= high, got {short(params)}")
    elif not lo < hi:
        raise ConfigError(f"{where}: expected low < high, got {short(params)}")
    if kind == "loguniform" and lo <= 0:
        raise ConfigError(f"{where}: low must be > 0, got {short(lo)}")
    return params


def _uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    """``rng.uniform(lo, hi)``, and within [lo, hi] even when ``hi - lo`` overflows
    (ranges near +-1.8e308): the same draw, weighted per end instead."""
    lo, hi = float(lo), float(hi)
    if math.isfinite(hi - lo):
        x = float(rng.uniform(lo, hi))
    else:
        u = float(rng.random())
        x = (1.0 - u) * lo + u * hi
    return min(max(x, lo), hi)


def _draw(rng: np.random.Generator, kind: str, params: list) -> Any:
    if kind == "uniform":
        return _uniform(rng, params[0], params[1])
    if kind == "loguniform":
        lo, hi = float(params[0]), float(params[1])
        return min(max(float(np.exp(_uniform(rng, math.log(lo), math.log(hi)))), lo), hi)
    if kind == "integers":
        return int(rng.integers(params[0], params[1], endpoint=True))
    return copy.deepcopy(params[int(rng.integers(len(params)))])


def _nest(key: str, value: Any) -> dict[str, Any]:
    for part in reversed(key.split(".")):
        value = {part: value}
    return value


def _check_key(where: str, key: str, base: dict[str, Any]) -> None:
    """A swept key must name a field of the configuration."""
    node: Any = base
    parts = key.split(".")
    for i, part in enumerate(parts):
        if not isinstance(node, dict) or part not in node:
            known = ", ".join(sorted(node)) if isinstance(node, dict) else "none"
            head = ".".join(parts[:i]) or "the configuration"
            raise ConfigError(f"{where}: {shown(key)}: unknown key (fields of "
                              f"{shown(head)}: {known})")
        node = node[part]


def _base_config(path: Path, base: Any) -> dict[str, Any]:
    where = f"{path}: base"
    if base is None:
        base = {}
    if not isinstance(base, dict):
        raise ConfigError(f"{where}: expected a mapping, got {short(base)}")
    extra = sorted(set(base) - set(BASE_KEYS))
    if extra:
        raise ConfigError(f"{where}.{shown(extra[0])}: unknown key (known: {', '.join(BASE_KEYS)})")
    preset = base.get("preset", "paper")
    cfg_path = base.get("config")
    if cfg_path is not None:
        if not isinstance(cfg_path, str):
            raise ConfigError(f"{where}.config: expected a file name, got {short(cfg_path)}")
        cfg_path = Path(cfg_path)
        if not cfg_path.is_absolute():
            cfg_path = path.parent / cfg_path
    sets = base.get("set") or {}
    overrides: list[str] = []
    mapping: dict[str, Any] = {}
    if isinstance(sets, list) and all(isinstance(s, str) for s in sets):
        overrides = sets
    elif isinstance(sets, dict):
        mapping = sets
    else:
        raise ConfigError(f"{where}.set: expected {{key: value}} or a list of 'key=value'")
    if preset is not None and preset not in preset_names():
        raise ConfigError(f"{where}.preset: {short(preset)}: unknown preset "
                          f"(known: {', '.join(preset_names())})")
    for item in overrides:
        if "=" not in item:
            raise ConfigError(f"{where}.set: {short(item)}: expected key=value")
    try:
        data = to_dict(load_config(preset, cfg_path, overrides))
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None
    for key, value in mapping.items():
        _check_key(f"{where}.set", key, data)
        data = merge(data, _nest(key, value))
    try:
        return to_dict(validate(data))
    except ConfigError as exc:
        raise ConfigError(f"{where}.set: {exc}") from None


def parse_spec(path: str | Path) -> Spec:
    """Read and validate a sweep spec; every point's configuration is validated too.

    Raises
    ------
    ConfigError
        One line naming the file, the key and the problem.
    """
    path = Path(path)
    data = _read(path)
    extra = [k for k in data if k not in SPEC_KEYS]
    if extra:
        raise ConfigError(f"{path}: {shown(extra[0])}: unknown key (known: {', '.join(SPEC_KEYS)})")
    if "seeds" not in data:
        raise ConfigError(f"{path}: seeds: missing (how many runs per point)")
    seeds = _count(f"{path}: seeds (runs per point)", data["seeds"], 1)
    root = check_seed(data.get("root_seed", 0), f"{path}: root_seed")
    common = data.get("common_seeds", False)
    if not isinstance(common, bool):
        raise ConfigError(f"{path}: common_seeds: must be true or false, got {short(common)}")
    base = _base_config(path, data.get("base"))

    grid: dict[str, list] = {}
    if "grid" in data:
        if not data["grid"]:
            raise ConfigError(f"{path}: grid: empty (give keys with lists of values, "
                              "or leave grid out)")
        if not isinstance(data["grid"], dict):
            raise ConfigError(f"{path}: grid: expected a mapping of keys to lists of values")
        _flatten_grid(f"{path}: grid", data["grid"], "", grid)

    ranges: dict[str, tuple[str, list]] = {}
    samples = 1
    if "random" in data:
        rnd = data["random"]
        if not isinstance(rnd, dict) or not rnd:
            raise ConfigError(f"{path}: random: expected samples and ranges")
        extra = sorted(set(rnd) - set(RANDOM_KEYS))
        if extra:
            raise ConfigError(f"{path}: random.{shown(extra[0])}: unknown key "
                              f"(known: {', '.join(RANDOM_KEYS)})")
        if "samples" not in rnd:
            raise ConfigError(f"{path}: random.samples: missing (how many random points)")
        samples = _count(f"{path}: random.samples", rnd["samples"], 1)
        if not isinstance(rnd.get("ranges"), dict) or not rnd["ranges"]:
            raise ConfigError(f"{path}: random.ranges: empty (give keys with ranges such as "
                              "{uniform: [low, high]})")
        _flatten_ranges(f"{path}: random.ranges", rnd["ranges"], "", ranges)

    both = sorted(set(grid) & set(ranges))
    if both:
        raise ConfigError(f"{path}: {shown(both[0])}: swept by both grid and random")
    for key in grid:
        _check_key(f"{path}: grid", key, base)
    for key in ranges:
        _check_key(f"{path}: random.ranges", key, base)
    for a in list(grid) + list(ranges):
        for b in list(grid) + list(ranges):
            if b.startswith(a + "."):
                raise ConfigError(f"{path}: {shown(b)}: swept inside {shown(a)}, which is "
                                  "swept too")

    n_points = (samples if ranges else 1) * math.prod(len(v) for v in grid.values())
    if n_points > MAX_POINTS:
        raise ConfigError(f"{path}: {n_points:,} points (grid combinations x random "
                          f"samples), more than a sweep may have ({MAX_POINTS:,}); sweep "
                          "fewer values, or more seeds per point")
    if n_points * seeds > MAX_RUNS:
        raise ConfigError(f"{path}: seeds: {n_points:,} points x {seeds:,} seeds = "
                          f"{n_points * seeds:.3g} runs, more than a sweep may have "
                          f"({MAX_RUNS:.0e})")
    spec = Spec(str(path), data, base, grid, ranges, samples if ranges else 1, seeds, root,
                common)
    spec.points.extend(_points(spec, path))
    return spec


def _points(spec: Spec, path: Path) -> list[Point]:
    rkeys = sorted(spec.ranges)
    draws = []
    for j in range(spec.samples if rkeys else 1):
        rng = _sample_rng(spec.root_seed, j)
        draws.append({k: _draw(rng, *spec.ranges[k]) for k in rkeys})
    combos = itertools.product(*spec.grid.values()) if spec.grid else [()]
    points = []
    for combo in combos:
        for drawn in draws:
            values = dict(zip(spec.grid, combo)) | drawn
            data = spec.base
            for key, value in values.items():
                data = merge(data, _nest(key, value))
            try:
                cfg = validate(data)
            except ConfigError as exc:
                what = ", ".join(f"{k}={short(v)}" for k, v in values.items())
                raise ConfigError(f"{path}: point {len(points)} ({what}): {exc}") from None
            points.append(Point(len(points), values, cfg))
    return points
