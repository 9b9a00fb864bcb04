"""Run a sweep into a directory, resumably."""

from __future__ import annotations

import datetime as _dt
import json
import math
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator, TextIO

from .. import __version__
from ..config import to_dict
from ..errors import BudgetError, StoreError, SweepError
from ..progress import count_bar
from ..recorder import MAX_RECORD_MB, Run, check_budget, megabytes, write_run
from ..storage import DirLock, held_lock
from .backends import Task, make_backend
from .spec import RunSpec, Spec
from .store import (FORMAT, RUNS_DIR, Journal, export_parquet, make_row, read_manifest,
                    write_manifest)

#: Most episodes batched into one simulate call: past ~64 point-mass episodes a batch
#: gains nothing more (docs/sweeps.md); recorded trajectories cost memory per episode.
MAX_BATCH, MAX_BATCH_RECORD = 64, 8
#: A sweep of at most this many runs lists every seed in its manifest; a larger one's
#: seeds follow from root_seed (spec.run_seed), and its runs are enumerated lazily
MANIFEST_SEEDS = 100_000


@dataclass
class Outcome:
    """What a sweep session did."""

    total: int
    before: int      # runs found done when it started (resume)
    new: int         # runs it finished
    elapsed: float   # wall-clock seconds of the runs
    backend: str
    cpu: float = 0.0  # CPU seconds the accepted batches took on their workers

    @property
    def done(self) -> int:
        return self.before + self.new


def _jsonable(x: Any) -> Any:
    return json.loads(json.dumps(x))


def build_manifest(spec: Spec) -> dict[str, Any]:
    """The manifest of a sweep: what it is, and the seed of every run."""
    return {
        "format": FORMAT,
        "version": __version__,
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "spec_file": Path(spec.source).name,
        "keys": spec.keys,
        "grid_keys": list(spec.grid),
        "random_keys": sorted(spec.ranges),
        "seeds_per_point": spec.seeds,
        "root_seed": spec.root_seed,
        "common_seeds": spec.common_seeds,
        "n_points": len(spec.points),
        "n_runs": spec.n_runs,
        "spec": spec.data,
        "base_config": spec.base,
        "points": [p.values for p in spec.points],
        **({"seeds": [r.seed for r in spec.iter_runs()]} if spec.n_runs <= MANIFEST_SEEDS
           else {}),
    }


_IDENTITY = ("version", "spec", "base_config", "points", "seeds")


def _check_same(out: Path, old: dict[str, Any], new: dict[str, Any]) -> None:
    new = _jsonable(new)
    for key in _IDENTITY:
        if old.get(key) != new.get(key):
            if key == "version":
                raise StoreError(f"{out}: started with baitball {old.get('version')}, this is "
                                 f"{__version__}: results would mix versions (use another --out)")
            raise StoreError(f"{out}: holds a different sweep ({key} differs from this spec's);"
                             " use another --out")


def batch_size(n_runs: int, slots: int, record: bool, batch: int | None = None) -> int:
    """Runs per batch: about two batches per worker, at most :data:`MAX_BATCH`.

    A simulate call costs a fixed ~1.5 ms a step plus ~0.1 ms per point-mass episode a
    step, so big batches pay; two per worker still keep every worker busy to the end.
    """
    cap = MAX_BATCH_RECORD if record else MAX_BATCH
    if batch is not None:
        return max(1, batch)
    return max(1, min(cap, math.ceil(n_runs / (2 * max(1, slots)))))


def make_tasks(spec: Spec, runs: list[RunSpec], size: int, record: bool,
               engine: str = "auto") -> list[Task]:
    """Split each point's remaining runs into near-equal batches of at most ``size``."""
    by_point: dict[int, list[RunSpec]] = {}
    for r in runs:
        by_point.setdefault(r.point, []).append(r)
    tasks = []
    for p, rs in by_point.items():
        config = to_dict(spec.points[p].config)  # plain data travels to any worker
        n = math.ceil(len(rs) / size)
        q, rem = divmod(len(rs), n)
        start = 0
        for j in range(n):
            stop = start + q + (j < rem)
            tasks.append(Task(len(tasks), p, config, tuple(rs[start:stop]), record, engine))
            start = stop
    return tasks


def iter_tasks(spec: Spec, done: Iterable[int], size: int, record: bool,
               engine: str = "auto", max_steps: int | None = None) -> Iterator[Task]:
    """:func:`make_tasks` of every run not in ``done``, lazily: a sweep of 10^9 runs
    yields its first batch at once, and memory holds one batch at a time."""
    done = set(done)
    left = [spec.seeds] * len(spec.points)
    for i in done:
        if 0 <= i < spec.n_runs:
            left[i // spec.seeds] -= 1
    n_task = 0
    for p, rem in enumerate(left):
        if rem <= 0:
            continue
        config = to_dict(spec.points[p].config)  # plain data travels to any worker
        n = math.ceil(rem / size)
        q, extra = divmod(rem, n)
        k, j, chunk = 0, 0, []
        while k < spec.seeds:
            i = p * spec.seeds + k
            k += 1
            if i in done:
                continue
            chunk.append(spec.run(i))
            if len(chunk) == q + (j < extra):
                yield Task(n_task, p, config, tuple(chunk), record, engine, max_steps)
                n_task, j, chunk = n_task + 1, j + 1, []


def run_sweep(spec: Spec, out: str | Path, backend: str = "local", workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, keep_runs: bool = False,
              batch: int | None = None, quiet: bool = False,
              stream: TextIO | None = None, engine: str = "auto",
              max_steps: int | None = None, timeout: float = 10.0,
              max_record_mb: float | None = None) -> Outcome:
    """Run every run of ``spec`` not yet in ``out``'s table.

    Parameters
    ----------
    spec : Spec
        From :func:`~baitball.sweep.spec.parse_spec`.
    out : path-like
        The sweep directory (created if missing).
    backend : {"local", "dask"}
    workers : int, optional
        Local processes, or LocalCluster workers (default: one per core).
    scheduler : str, optional
        Address of a running Dask scheduler (backend dask).
    resume : bool
        Finish the sweep already in ``out``; without it, a sweep there is refused.
    keep_runs : bool
        Also write each run's summary.json, trajectory.npz and config.yaml.
    batch : int, optional
        Runs per simulate call (default: :func:`batch_size`); results do not depend on it.
    quiet : bool
        No progress bar.
    engine : {"auto", "fast", "sparse"}
        The engine backend of every batch (:func:`baitball.engine.init`).
    max_steps : int, optional
        The budget of steps a run may take (:func:`baitball.recorder.check_budget`),
        checked for every point before anything runs.
    timeout : float
        Seconds to wait for a Dask scheduler and its first worker.
    max_record_mb : float, optional
        The budget of recorded trajectories in memory (``keep_runs``): a run's, and a
        batch's, which holds its runs' at once; batches are made no larger than fit.

    Raises
    ------
    StoreError, SweepError, UsageError, BudgetError, BusyError
        One line each; what is in the table stays valid. A sweep directory has one
        writer at a time (:class:`baitball.storage.DirLock`).
    """
    out = Path(out)
    # a point beyond the budget is refused before any run
    per_run_mb = max(check_budget(p.config, 1, keep_runs, max_steps, max_record_mb)
                     ["record_mb"] for p in spec.points)
    budget = (per_run_mb, MAX_RECORD_MB if max_record_mb is None else max_record_mb)
    if batch is not None:
        fit_record(batch, batch, *budget)  # a --batch too large: refused before writing
    with DirLock(out, "sweep"):
        return _run_locked(spec, out, backend, workers, scheduler, resume, keep_runs, batch,
                           quiet, stream, engine, max_steps, timeout, budget)


def fit_record(size: int, given: int | None, per_run_mb: float, budget_mb: float) -> int:
    """A batch of ``size`` runs held to the record budget: a batch keeps the trajectories
    of its runs (``per_run_mb`` each) at once. A ``--batch`` given larger is refused."""
    if per_run_mb <= 0:
        return size
    fits = max(1, int(budget_mb // per_run_mb))
    if given is not None and given > fits:
        raise BudgetError(f"--batch {given}: {given} recorded runs at once would take "
                          f"{megabytes(given * per_run_mb)} MB, over the budget of {budget_mb:g} MB "
                          f"(at most {fits} fit; raise it with --max-record-mb)")
    return min(size, fits)


def _make_dirs(out: Path, keep_runs: bool) -> None:
    """The sweep directory (and its ``runs/``), in the directory its lock was taken in:
    one lost meanwhile is reported, never made again (:class:`baitball.storage.Ground`)."""
    with held_lock(out).ground() as ground:
        ground.check()
    out.mkdir(exist_ok=True)
    if keep_runs:
        (out / RUNS_DIR).mkdir(exist_ok=True)


def _run_locked(spec, out, backend, workers, scheduler, resume, keep_runs, batch, quiet,
                stream, engine, max_steps, timeout, budget) -> Outcome:
    manifest = build_manifest(spec)
    old = read_manifest(out) if out.exists() else None
    if old is not None and not resume:
        raise StoreError(f"{out}: holds a sweep already ({old.get('n_runs')} runs); "
                         "--resume to finish it, or choose another --out")
    if old is not None:
        _check_same(out, old, manifest)
    elif (out / "runs.jsonl").exists():
        raise StoreError(f"{out}: has runs.jsonl but no manifest.json; use another --out")
    elif out.is_dir():
        names = sorted(os.listdir(out))
        if names:  # a sweep starts only in an empty directory: nothing there is lost
            raise StoreError(f"{out}: holds {names[0]!r} and is not a sweep directory (no "
                             "manifest.json); a sweep starts in an empty or new directory")

    n_runs = spec.n_runs
    with make_backend(backend, workers, scheduler, timeout) as be:  # connects before writing
        _make_dirs(out, keep_runs)
        if old is None:
            write_manifest(out, manifest)
        with Journal(out) as journal:
            for n, seed in journal.done.items():
                if not 0 <= n < n_runs or seed != spec.run(n).seed:
                    raise StoreError(f"{journal.path}: run {n} does not belong to this sweep "
                                     "(index or seed differs from the manifest)")
            for n, version in journal.versions.items():
                if version != __version__:
                    raise StoreError(f"{journal.path}: run {n} was written by baitball "
                                     f"{version}, this is {__version__}: results would mix "
                                     "versions (use another --out)")
            before = len(journal.done)
            size = fit_record(batch_size(n_runs - before, be.slots, keep_runs, batch), batch,
                              *budget)
            tasks = iter_tasks(spec, journal.done, size, keep_runs, engine, max_steps)
            bar = count_bar("sweep", n_runs, before, quiet=quiet, stream=stream)
            width = max(6, len(str(n_runs - 1)))
            new, cpu = 0, 0.0

            def on_done(task: Task, payload: tuple) -> None:
                nonlocal new, cpu
                point = spec.points[task.point]
                rows = []
                cpu_s, results = payload
                for rs, (summary, traj) in zip(task.runs, results, strict=True):
                    if summary.get("seed") != rs.seed:
                        raise SweepError(f"run {rs.index}: got seed {summary.get('seed')}, "
                                         f"expected {rs.seed}")
                    if summary.get("version") != __version__:
                        raise SweepError(f"run {rs.index}: a worker runs baitball "
                                         f"{summary.get('version')}, this is {__version__}")
                    if keep_runs:
                        write_run(Run(rs.seed, point.config, summary, traj),
                                  out / RUNS_DIR / f"{rs.index:0{width}d}")
                    rows.append(make_row(rs.index, rs.point, rs.replicate, point.values,
                                         summary))
                added = journal.append(rows)
                new += added
                cpu += cpu_s
                bar.update(added)

            t0 = time.perf_counter()
            try:
                if before < n_runs:
                    be.execute(tasks, on_done)
            finally:
                bar.close()
            elapsed = time.perf_counter() - t0
            desc = be.describe()
    if len(journal.done) == n_runs:
        try:  # a convenience copy: the table itself is runs.jsonl
            export_parquet(out)
        except ImportError:  # pragma: no cover - pandas/pyarrow are in the sweep extra
            print("note: pandas/pyarrow missing, runs.parquet not written", file=sys.stderr)
        except (TypeError, ValueError) as exc:  # e.g. a swept key of mixed types
            print(f"note: runs.parquet not written ({type(exc).__name__}: {exc})",
                  file=sys.stderr)
    return Outcome(n_runs, before, new, elapsed, desc, cpu)
