"""The result store of a sweep directory: a manifest and an append-only run journal.

``DIR/manifest.json``
    Written once (atomically) before the first run: the spec as written, the resolved
    base configuration, every point's swept values, the seed of every run, the version.
``DIR/runs.jsonl``
    The table: one JSON object per line and per finished run, appended with a single
    ``write`` and ``fsync``'d before the next batch is accepted. A row holds ``run``
    (index in the canonical enumeration), ``point``, ``replicate``, the swept keys
    (dotted names, e.g. ``predators.count``) and every figure of ``summary.json``,
    nested mappings flattened to dotted columns (``time_in_state.S3``,
    ``path_length.prey``); list-valued figures (``kill_times``, ``transitions``...)
    stay lists. A SIGKILL at any moment leaves at worst a last line without its
    newline: :func:`read_runs` ignores it and :class:`Journal` cuts it off before
    appending again, so a finished run is never lost once its line is complete, and
    never written twice.
``DIR/runs.parquet``
    Written (atomically) when a sweep completes: the same table, sorted by ``run``,
    list-valued figures as JSON text.
``DIR/runs/<run>/``
    With ``--keep-runs``: ``summary.json``, ``trajectory.npz`` and ``config.yaml`` of
    each run (:func:`baitball.recorder.write_run`), written before its row.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path
from typing import Any, Iterable

from ..errors import RunDataError, StoreError, short
from ..recorder import json_bytes
from ..schema import check_summary
from ..storage import atomic_write, named, read_regular

MANIFEST = "manifest.json"
JOURNAL = "runs.jsonl"
PARQUET = "runs.parquet"
RUNS_DIR = "runs"
#: Largest manifest read (one of 100,000 points takes a few MB)
MAX_MANIFEST_BYTES = 64 << 20
#: Largest table read (100,000 rows of some 1.5 kB take 150 MB)
MAX_JOURNAL_BYTES = 256 << 20
FORMAT = 1
#: Columns every row starts with, before the swept keys and the figures.
INDEX_COLUMNS = ("run", "point", "replicate")


def _clean(x: Any) -> Any:
    """Strict JSON: non-finite floats become null."""
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, (list, tuple)):
        return [_clean(v) for v in x]
    if isinstance(x, dict):
        return {k: _clean(v) for k, v in x.items()}
    return x


def flatten(summary: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mappings of ``summary.json`` as dotted columns; lists and scalars as is."""
    out: dict[str, Any] = {}
    for key, value in summary.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            out.update(flatten(value, f"{name}."))
        else:
            out[name] = _clean(value)
    return out


def make_row(run: int, point: int, replicate: int, values: dict[str, Any],
             summary: dict[str, Any]) -> dict[str, Any]:
    """One row of the table."""
    row: dict[str, Any] = {"run": run, "point": point, "replicate": replicate}
    row.update(_clean(values))
    for key, value in flatten(summary).items():
        if key in row:  # a swept key named like a figure: keep both, apart
            key = f"summary.{key}"
        row[key] = value
    return row


def _fsync_dir(path: Path) -> None:
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:  # pragma: no cover - platforms without directory fds
        return
    try:
        os.fsync(fd)
    except OSError:  # pragma: no cover
        pass
    finally:
        os.close(fd)


# -- manifest ---------------------------------------------------------------------------

def write_manifest(out: Path, manifest: dict[str, Any]) -> None:
    """Write the manifest, checked as a reader checks it (a key swept twice is refused
    before a run, not found by the report)."""
    _check_manifest(Path(out) / MANIFEST, json.loads(json_bytes(manifest)))
    atomic_write(out / MANIFEST, json_bytes(manifest))
    _fsync_dir(out)


def read_manifest(out: Path) -> dict[str, Any] | None:
    path = Path(out) / MANIFEST
    if not path.exists():
        return None
    raw = read_regular(path, MAX_MANIFEST_BYTES, StoreError, "a manifest")
    try:
        data = json.loads(raw.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        raise StoreError(f"{path}: unreadable manifest ({' '.join(str(exc).split())[:120]})") \
            from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise StoreError(f"{path}: not a baitball sweep manifest (format {FORMAT})")
    _check_manifest(path, data)
    return data


def _check_manifest(path: Path, m: dict[str, Any]) -> None:
    """The fields a reader of the table relies on, with their types."""
    def bad(key, what):
        raise StoreError(f"{path}: {key}: {what}")

    for key in ("n_points", "n_runs", "seeds_per_point"):
        if not _is_index(m.get(key)) or m[key] < 1:
            bad(key, "must be an integer >= 1")
    if not _is_index(m.get("root_seed")):
        bad("root_seed", "must be an integer >= 0")
    if m["n_runs"] != m["n_points"] * m["seeds_per_point"]:
        bad("n_runs", "must be n_points x seeds_per_point")
    points, keys = m.get("points"), m.get("keys", [])
    if not isinstance(points, list) or len(points) != m["n_points"] or \
            not all(isinstance(p, dict) for p in points):
        bad("points", "must list the swept values of every point")
    for name in ("keys", "random_keys", "grid_keys"):
        v = m.get(name, [])
        if not isinstance(v, list) or not all(isinstance(k, str) for k in v):
            bad(name, "must be a list of key names")
    if len(set(keys)) != len(keys):
        bad("keys", "a key is swept twice")
    if set(m.get("grid_keys", [])) & set(m.get("random_keys", [])):
        bad("keys", "a key is both on the grid and drawn at random")
    if any(set(p) != set(keys) for p in points):
        bad("points", "every point must give a value to every swept key")
    seeds = m.get("seeds")
    if seeds is not None and (not isinstance(seeds, list) or len(seeds) != m["n_runs"]):
        bad("seeds", "must list one seed per run")


# -- journal ----------------------------------------------------------------------------

def _no_constant(name: str):
    raise ValueError(f"{name} is not strict JSON")


def _parse(path: Path, data: bytes) -> tuple[list[dict[str, Any]], int]:
    """Rows of a journal's bytes and the length of its whole-line prefix."""
    end = data.rfind(b"\n") + 1  # a last line without its newline was torn
    rows = []
    for n, line in enumerate(data[:end].splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line, parse_constant=_no_constant)
        except (UnicodeDecodeError, ValueError, RecursionError):
            raise StoreError(f"{path}: line {n} is damaged") from None
        if not isinstance(row, dict) or not _is_index(row.get("run")):
            raise StoreError(f"{path}: line {n} is not a run row")
        row["_line"] = n
        rows.append(row)
    return rows, end


def _is_index(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def check_row(path: Path, row: dict[str, Any], manifest: dict[str, Any]) -> None:
    """A row of the table against the sweep's manifest: its run, point, replicate, seed
    and swept values are the manifest's, and its figures pass the summary schema."""
    from .spec import run_seed

    n = row.get("_line", "?")
    where = f"{path}: line {n}"
    try:
        spp, n_runs = int(manifest["seeds_per_point"]), int(manifest["n_runs"])
        points = manifest["points"]
        run = row["run"]
        if not run < n_runs:
            raise StoreError(f"{where}: run {run} is not in this sweep (0..{n_runs - 1})")
        p, k = divmod(run, spp)
        if row.get("point") != p or row.get("replicate") != k:
            raise StoreError(f"{where}: run {run} is point {p}, replicate {k} in this sweep, "
                             f"not {short(row.get('point'))}, {short(row.get('replicate'))}")
        if row.get("version") != manifest.get("version"):
            raise StoreError(f"{where}: run {run} was written by baitball "
                             f"{short(row.get('version'))}, this sweep by "
                             f"{short(manifest.get('version'))}: results would mix versions")
        seeds = manifest.get("seeds")
        expect = seeds[run] if isinstance(seeds, list) and run < len(seeds) else run_seed(
            int(manifest["root_seed"]), k if manifest.get("common_seeds") else run)
        if row.get("seed") != expect:
            raise StoreError(f"{where}: run {run} has seed {short(row.get('seed'))}, "
                             "this sweep's "
                             f"is {expect}")
        for key, value in points[p].items():
            if key not in row or json.dumps(row[key]) != json.dumps(value):
                raise StoreError(f"{where}: run {run}: {key} is {short(row.get(key))}, its point "
                                 f"has {short(value)}")
    except (KeyError, TypeError, ValueError, IndexError, AttributeError):
        raise StoreError(f"{path}: the manifest does not describe this table") from None
    try:
        check_summary({k: v for k, v in row.items() if "." not in k}, where)
    except RunDataError as exc:
        raise StoreError(str(exc)) from None


def read_rows(out: str | os.PathLike,
              manifest: dict[str, Any] | None = None) -> list[dict[str, Any]]:
    """The finished runs of a sweep directory, one dict per run, sorted by ``run``.

    A torn last line is ignored; should a run appear twice, its first row is kept. With
    the sweep's ``manifest``, every row is checked against it (:func:`check_row`): a
    row of another sweep or with figures out of range is a :class:`StoreError`.
    """
    path = Path(out) / JOURNAL
    if not path.exists():
        return []
    data = read_regular(path, MAX_JOURNAL_BYTES, StoreError, "a sweep's table")
    rows, _ = _parse(path, data)
    seen: dict[int, dict[str, Any]] = {}
    for row in rows:
        if manifest is not None:
            check_row(path, row, manifest)
        seen.setdefault(row["run"], row)
    for row in seen.values():
        row.pop("_line", None)
    return [seen[k] for k in sorted(seen)]


def read_runs(out: str | os.PathLike, manifest: dict[str, Any] | None = None):
    """The table of a sweep directory as a :class:`pandas.DataFrame` (one row per run);
    with the sweep's ``manifest`` every row is checked against it (:func:`read_rows`)."""
    import pandas as pd

    rows = read_rows(out, manifest)
    if not rows:
        return pd.DataFrame(columns=list(INDEX_COLUMNS))
    return pd.DataFrame.from_records(rows)


class Journal:
    """The append-only table ``runs.jsonl``; a torn last line is cut off on opening."""

    def __init__(self, out: Path):
        self.path = Path(out) / JOURNAL
        existed = os.path.lexists(self.path)
        data = b""
        if existed:  # a FIFO or a device is refused, not read for ever
            data = read_regular(self.path, MAX_JOURNAL_BYTES, StoreError, "a sweep's table")
        self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_APPEND | os.O_NOFOLLOW
                          | os.O_CLOEXEC, 0o666)
        try:
            rows, end = _parse(self.path, data)
            if end < len(data):
                os.ftruncate(self.fd, end)
                os.fsync(self.fd)
            if not existed:
                _fsync_dir(self.path.parent)
        except BaseException:
            os.close(self.fd)
            raise
        #: run -> seed of every run in the table (two ints a run, not the row)
        self.done: dict[int, Any] = {}
        #: run -> the version that wrote its row (a resume refuses another's)
        self.versions: dict[int, Any] = {}
        for row in rows:
            self.done.setdefault(row["run"], row.get("seed"))
            self.versions.setdefault(row["run"], row.get("version"))

    def append(self, rows: Iterable[dict[str, Any]]) -> int:
        """Append the rows of runs not yet in the table; returns how many were new."""
        new = [r for r in rows if r["run"] not in self.done]
        if not new:
            return 0
        # a journal removed or replaced under the sweep would take rows nobody reads
        try:
            same = os.stat(self.path).st_ino == os.fstat(self.fd).st_ino
        except FileNotFoundError:
            same = False
        if not same:
            raise StoreError(f"{self.path}: removed or replaced while the sweep ran; "
                             f"the rows of {len(new)} finished runs are not written")
        blob = b"".join(json.dumps(r, allow_nan=False, separators=(",", ":")).encode() + b"\n"
                        for r in new)
        end = os.lseek(self.fd, 0, os.SEEK_END)
        view = memoryview(blob)
        try:
            while view:
                view = view[os.write(self.fd, view):]
            os.fsync(self.fd)
        except OSError as exc:  # a full disk: the table as it was, not a torn row
            try:
                os.ftruncate(self.fd, end)
            except OSError:
                pass
            raise named(exc, self.path) from None
        for r in new:
            self.done[r["run"]] = r.get("seed")
            self.versions[r["run"]] = r.get("version")
        return len(new)

    def close(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)
            self.fd = -1

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def export_parquet(out: Path) -> Path:
    """Write ``runs.parquet`` (list-valued figures as JSON text) from the journal."""
    import io

    df = read_runs(out)
    for col in df.columns:
        if df[col].dtype == object and df[col].map(lambda v: isinstance(v, (list, dict))).any():
            df[col] = df[col].map(lambda v: json.dumps(v) if isinstance(v, (list, dict)) else None)
    buf = io.BytesIO()
    df.to_parquet(buf, index=False)
    path = Path(out) / PARQUET
    atomic_write(path, buf.getvalue())
    return path
