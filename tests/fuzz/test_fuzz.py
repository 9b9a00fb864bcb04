"""Fuzzing the command line: every hostile input gets a result or a one-line refusal.

Hypothesis writes configuration files (YAML and TOML documents of random structure and
values, with the schema's keys mixed in so that many of them are valid and run), ``--set``
strings, sweep specs, and crafted run and sweep directories (a real tiny run or sweep
with members, figures, rows or files replaced by drawn ones). Among the drawn values are hostile
strings (:data:`HOSTILE`: mathtext, spreadsheet formulas, script-ending markup, terminal
escapes, values of thousands of characters). It also draws YAML alias bombs, policy
files with damaged metadata or weights, and inputs to the environments. Each goes through the real
command line, in this process (:func:`baitball.cli.main`), under a watchdog. Every one
must end with

* exit status 0, 1 or 2 (130 is an interrupt: never here),
* at most one line on stderr, exactly one when it failed, naming baitball's command,
* no traceback and no "internal error" (an exception the outer layer did not expect),
* no hang: the watchdog gives every example :data:`WATCHDOG` seconds,

and a run that succeeds leaves a run directory its readers accept.

Budget: the profile ``baitball-fuzz-ci`` (the default, in CI) draws a fixed, derandomized
set of :data:`EXAMPLES` examples per test, a few minutes in all on two shared cores;
``BAITBALL_FUZZ=large`` draws random examples, :data:`LARGE` times as many
(docs/reliability.md gives the last large run's figures).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import shutil
import signal
from pathlib import Path

import numpy as np
import pytest
import tomli_w
import yaml
from hypothesis import HealthCheck, event, example, given, settings, strategies as st

from baitball import cli
from baitball.config import Config, load_config
from baitball.recorder import npz_bytes, simulate, write_run
from baitball.schema import SUMMARY, TRAJECTORY
from baitball.storage import DirLock, write_marker
from baitball.viz.rundata import load_run

EXAMPLES = {"config": 80, "set": 80, "spec": 150, "run_dir": 60, "sweep_dir": 60,
            "bomb": 30, "policy": 60, "env": 60}
LARGE = 20
WATCHDOG = 60
LARGE_RUN = os.environ.get("BAITBALL_FUZZ") == "large"

settings.register_profile(
    "baitball-fuzz-ci", derandomize=True, database=None, deadline=None, print_blob=True,
    suppress_health_check=list(HealthCheck))
settings.register_profile(
    "baitball-fuzz-large", derandomize=False, database=None, deadline=None, print_blob=True,
    suppress_health_check=list(HealthCheck))


def budget(name: str):
    profile = "baitball-fuzz-large" if LARGE_RUN else "baitball-fuzz-ci"
    n = EXAMPLES[name] * (LARGE if LARGE_RUN else 1)
    return settings(settings.get_profile(profile), max_examples=n)


#: The bounded work a fuzzed run may take (the budget options are part of what is tried)
SMALL = ["--max-steps", "3500", "--max-record-mb", "8", "--quiet"]


class Hang(BaseException):
    """The watchdog's: a BaseException, so no except clause of the command takes it."""


@contextlib.contextmanager
def watchdog(seconds: int = WATCHDOG):
    def fire(signum, frame):
        raise Hang(f"no answer in {seconds} s")

    old = signal.signal(signal.SIGALRM, fire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def bb(*argv, cwd: Path) -> tuple[int, str, str]:
    """``baitball ARGV`` in this process: (status, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    here = os.getcwd()
    os.chdir(cwd)
    try:
        with watchdog(), contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = cli.main([str(a) for a in argv])
            except SystemExit as exc:  # argparse's own refusal (usage errors)
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        os.chdir(here)
    return code, out.getvalue(), err.getvalue()


def check(result, argv=()) -> int:
    code, out, err = result
    lines = err.splitlines()
    where = f"{list(map(str, argv))!r}: {err!r}"
    assert code in (0, 1, 2), where
    assert "Traceback" not in out + err, where
    assert "internal error" not in err, where
    event(f"status {code}")  # pytest --hypothesis-show-statistics: what the draws reached
    if code == 0:
        assert len(lines) == 0, where
    else:
        assert len(lines) == 1 and lines[0].startswith("baitball"), where
    return code


@pytest.fixture(scope="module")
def scratch(tmp_path_factory):
    d = tmp_path_factory.mktemp("fuzz")
    # load the kernels once, so that no example prints the compile notice
    simulate(load_config("paper", overrides=["sim.t_max=0.2"]), 0, record=False)
    return d


def _fresh(scratch: Path, name: str) -> Path:
    d = scratch / name
    if d.exists():
        shutil.rmtree(d)
    d.mkdir()
    return d


# -- values and documents ---------------------------------------------------------------

def _schema() -> dict:
    """Every dotted key of the schema (by its written name) and its default."""
    out = {}

    def walk(obj, prefix):
        for name, info in type(obj).model_fields.items():
            key, value = prefix + (info.alias or name), getattr(obj, name)
            if hasattr(type(value), "model_fields"):
                walk(value, key + ".")
            else:
                out[key] = value
    walk(Config(), "")
    return out


DEFAULTS = _schema()
KEYS = sorted(DEFAULTS)

NASTY = [0, 1, -1, 2, 16, 10 ** 6, 10 ** 7, 2 ** 63, -(2 ** 63), 2 ** 100, 0.0, -0.0, 0.5,
         1e-7, 1e-300, 5e-324, 1e6, 1e7, 1e300, 1.7976931348623157e308, math.inf, -math.inf,
         math.nan, True, False, None, "", "1", "1e3", "0x10", "nan", ".inf", "paper",
         "point-mass", "unicycle", "kanayama", "uniform", "q-lms", "away", "\x00", "é" * 3,
         [], [0], [1, 2], [1e308, 1e308], [1, 2, 3], ["a", "b"], [True, False], {}, {"a": 1}]
#: Strings that attack what reads them: mathtext, a spreadsheet's formula, a page's
#: script block, a terminal's escapes, Unicode line separators and bidi overrides, and
#: values too long to echo (docs/reliability.md, "Inputs")
HOSTILE = [r"$\frac{a}{$", "$x^$", r"\$$", '=HYPERLINK("http://x","y")', "+1+2", "-cmd", "@SUM(1)",
           "\t=1", "\r=1", "</script><script>x()</script>", "<!--<script>", "\u2028\u2029",
           "\x1b[2J\x1b[31m", "\x07\x08", "\u202eabc", "x" * 5000, "9" * 5000,
           int("9" * 4000)]

scalars = st.one_of(st.sampled_from(NASTY), st.sampled_from(HOSTILE),
                    st.integers(-10 ** 9, 10 ** 9),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=6),
                    st.booleans())


@st.composite
def plausible(draw, key: str):
    """A value near the key's default (often valid), or a hostile one."""
    d = DEFAULTS.get(key)
    if draw(st.integers(0, 4)) == 0:  # one value in five is hostile
        return draw(scalars | st.lists(scalars, max_size=3))
    if isinstance(d, bool) or d is None:
        return draw(st.sampled_from([None, True, False, "paper", "point-mass"]))
    if isinstance(d, int):
        return draw(st.integers(1, 3 * d + 3))
    if isinstance(d, float):
        return d * draw(st.sampled_from([0.0, 0.25, 0.5, 1.0, 1.0, 2.0, 10.0, 1e6]))
    if isinstance(d, tuple):
        return [draw(st.floats(-20, 20)), draw(st.floats(-20, 20))]
    if isinstance(d, str):
        return draw(st.sampled_from([d, "paper", "kanayama", "jiang-nijmeijer", "unicycle",
                                     "point-mass", "rk4", "eq3", "printed", "metropolis"]))
    return draw(scalars)


@st.composite
def overrides(draw, max_size: int = 4) -> dict:
    """A nested mapping of a few schema keys (and some foreign ones) to drawn values."""
    doc: dict = {}
    foreign = st.text("abcdef._-", min_size=1, max_size=12)
    keys = draw(st.lists(st.sampled_from(KEYS) | foreign if draw(st.booleans())
                         else st.sampled_from(KEYS), max_size=max_size))
    for key in keys:
        value = draw(plausible(key))
        node = doc
        parts = [p for p in key.split(".") if p] or ["x"]
        for p in parts[:-1]:
            nxt = node.get(p)
            if not isinstance(nxt, dict):
                nxt = node[p] = {}
            node = nxt
        node[parts[-1]] = value
    if draw(st.integers(0, 9)) == 0:  # a section that is not a mapping
        doc[draw(st.sampled_from(["sim", "prey", "predators", "food"]))] = draw(scalars)
    return doc


def _toml_safe(x):
    if isinstance(x, dict):
        return {str(k): _toml_safe(v) for k, v in x.items() if v is not None}
    if isinstance(x, list):
        items = [_toml_safe(v) for v in x if v is not None and not isinstance(v, (list, dict))]
        return items
    if isinstance(x, int) and not isinstance(x, bool) and not -2 ** 63 <= x < 2 ** 63:
        return str(x)
    return x


@st.composite
def documents(draw) -> tuple[str, str]:
    """(suffix, text) of a configuration file."""
    doc = draw(overrides())
    kind = draw(st.sampled_from(["yaml", "yaml", "yaml", "toml", "toml", "raw"]))
    if kind == "toml":
        return ".toml", tomli_w.dumps(_toml_safe(doc))
    if kind == "raw":  # YAML's own structures: tags, anchors, merges, sets, flow text
        snippet = draw(st.sampled_from([
            "sim: !!set {dt, t_max}\n", "food: {position: !!set {1, 2}}\n",
            "a: &a {dt: 0.05}\nsim:\n  <<: *a\n  <<: *a\n", "sim: {dt: 1e-3, t_max: 5}\n",
            "prey:\n  count: !!int '12'\n", "sim: [1, 2]\n", "- 1\n- 2\n", "42\n",
            "sim: {dt: 0.1}\nsim: {dt: 0.2}\n", "prey: {start: {center: [1, [2]]}}\n",
            "x: " + "[" * 200 + "]" * 200 + "\n", "sim: {dt: !!float 1}\n",
            "sim: {mode: point-mass, t_max: !!binary aGVsbG8=}\n"]))
        return ".yaml", snippet + draw(st.text(max_size=20))
    return ".yaml", yaml.safe_dump(doc, allow_unicode=True)


def _valid_run(out: Path) -> None:
    run = load_run(out)  # whole, and by the schema
    assert run.summary["steps"] == len(run.trajectory["t"]) - 1


# -- the tests ------------------------------------------------------------------------------

@budget("config")
@given(doc=documents(), plots=st.booleans())
def test_config_files(scratch, doc, plots):
    suffix, text = doc
    d = _fresh(scratch, "config")
    cfg = d / f"c{suffix}"
    cfg.write_text(text, encoding="utf-8", errors="surrogateescape")
    argv = ["run", "--config", cfg, "--out", d / "out", *SMALL, *([] if plots else ["--no-plots"])]
    if check(bb(*argv, cwd=d), argv) == 0:
        _valid_run(d / "out")


set_values = st.one_of(
    st.sampled_from(["1", "0", "-1", "1e-3", "1e308", "5e-324", ".nan", ".inf", "true", "yes",
                     "null", "~", "[1, 2]", "[1e308, 1e308]", "!!set {1, 2}", "{a: 1}", "'16'",
                     "[1,", "&a 1", "*a", "!!python/name:os.system", "0x10", "1_000",
                     "point-mass", "", " ", "[[[[[[[[]]]]]]]]", "=", "\t"]),
    st.text(max_size=12), st.integers().map(str), st.floats().map(repr))


@budget("set")
@given(items=st.lists(st.one_of(
           st.tuples(st.sampled_from(KEYS) | st.text(max_size=10), set_values,
                     st.sampled_from(["=", "=", ":", ""])),
           st.sampled_from(KEYS).flatmap(lambda k: st.tuples(
               st.just(k), plausible(k).map(lambda v: json.dumps(v)), st.just("="))),
           st.sampled_from(KEYS).flatmap(lambda k: st.tuples(
               st.just(k), plausible(k).map(lambda v: json.dumps(v)), st.just("=")))),
           max_size=3),
       seed=st.sampled_from(["0", "7", "3", "11", str(2 ** 70), "0", "5", "-1", "1.5", "x"]))
def test_set_strings(scratch, items, seed):
    d = _fresh(scratch, "set")
    argv = ["run", "--out", d / "out", "--no-plots", *SMALL, "--seed", seed]
    for key, value, eq in items:
        argv += ["--set", f"{key}{eq}{value}"]
    if check(bb(*argv, cwd=d), argv) == 0:
        _valid_run(d / "out")


@st.composite
def specs(draw) -> dict:
    spec: dict = {}
    if draw(st.booleans()):
        base = {"preset": draw(st.sampled_from(["paper", "paper", None, "nope", 3]))}
        if draw(st.booleans()):
            base["set"] = {k: draw(plausible(k)) for k in draw(st.lists(st.sampled_from(KEYS),
                                                                         max_size=3))}
        spec["base"] = base
    if draw(st.booleans()):
        grid = {}
        for key in draw(st.lists(st.sampled_from(KEYS) | st.text(max_size=6), max_size=3)):
            grid[key] = draw(st.lists(plausible(key), min_size=1, max_size=4) | scalars)
        spec["grid"] = grid
    if draw(st.booleans()):
        dist = draw(st.sampled_from(["uniform", "loguniform", "integers", "choice", "normal"]))
        key = draw(st.sampled_from(KEYS))
        spec["random"] = {"samples": draw(st.integers(1, 20) | st.integers(-1, 10 ** 7) | scalars),
                          "ranges": {key: {dist: draw(st.lists(plausible(key), min_size=2,
                                                               max_size=2)
                                                      | st.lists(scalars, max_size=3) | scalars)}}}
    spec["seeds"] = draw(st.integers(1, 50) | st.integers(1, 10 ** 12) | scalars)
    if draw(st.booleans()):
        spec["root_seed"] = draw(st.integers(0, 2 ** 80) | scalars)
    if draw(st.booleans()):
        spec["common_seeds"] = draw(st.booleans() | scalars)
    if draw(st.integers(0, 5)) == 0:
        spec[draw(st.text(max_size=6))] = draw(scalars)
    return spec


@budget("spec")
@given(spec=specs(), toml=st.booleans())
def test_sweep_specs(scratch, spec, toml):
    d = _fresh(scratch, "spec")
    path = d / ("s.toml" if toml else "s.yaml")
    path.write_text(tomli_w.dumps(_toml_safe(spec)) if toml else yaml.safe_dump(spec))
    argv = ["sweep", path, "--dry-run", "--max-steps", "3500"]
    check(bb(*argv, cwd=d), argv)


# -- crafted run directories ------------------------------------------------------------

@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    cfg = load_config("paper", overrides=["sim.mode=point-mass", "sim.t_max=3",
                                          "prey.count=3", "predators.count=2"])
    d = tmp_path_factory.mktemp("tiny") / "run"
    with DirLock(d, "run"):
        write_run(simulate(cfg, 1)[0], d)
    return d


SHAPES = [(), (0,), (1,), (2,), (31,), (31, 3), (31, 3, 2), (31, 2), (31, 2, 2), (3,),
          (2, 2), (3, 3, 3), (1, 1, 1, 1)]
DTYPES = ["<f8", "<f4", ">f8", "<i8", "<i1", "<u8", "|b1", "<c16", "<U3", "|S2"]
FILLS = [0, 1, -1, 4, 9, math.nan, math.inf, 1e300, -1e12, 0.5]


@st.composite
def arrays(draw):
    shape = draw(st.sampled_from(SHAPES))
    dtype = np.dtype(draw(st.sampled_from(DTYPES)))
    fill = draw(st.sampled_from(FILLS))
    if dtype.kind in "US":
        return np.full(shape, "x", dtype=dtype)
    with np.errstate(all="ignore"):
        if dtype.kind in "iub" and not math.isfinite(fill):
            fill = 0
        a = np.full(shape, fill).astype(dtype) if dtype.kind != "b" else np.full(shape, bool(fill))
        if a.size and draw(st.booleans()):
            a.reshape(-1)[draw(st.integers(0, a.size - 1))] = \
                draw(st.sampled_from(FILLS)) if dtype.kind in "fc" else 0
    return a


@st.composite
def run_mutations(draw):
    n = draw(st.integers(1, 3))
    muts = []
    for _ in range(n):
        kind = draw(st.sampled_from(["member", "member", "drop", "foreign", "bytes", "summary",
                                     "summary", "summary_text", "config", "truncate"]))
        if kind in ("member", "drop"):
            muts.append((kind, draw(st.sampled_from(sorted(TRAJECTORY))), draw(arrays())))
        elif kind == "summary":
            muts.append((kind, draw(st.sampled_from(sorted(SUMMARY) + ["story", "x"])),
                         draw(scalars | st.lists(scalars, max_size=2))))
        else:
            muts.append((kind, draw(st.integers(0, 10 ** 6)), draw(st.binary(max_size=40))))
    return muts


def _apply(d: Path, muts) -> None:
    npz = d / "trajectory.npz"
    for kind, a, b in muts:
        if kind in ("member", "drop", "foreign"):
            try:  # an archive an earlier mutation damaged stays as it is
                with np.load(npz) as z:
                    arrays_ = {k: z[k] for k in z.files}
            except Exception:  # noqa: BLE001
                continue
            if kind == "member":
                arrays_[a] = b
            elif kind == "drop":
                arrays_.pop(a, None)
            else:
                arrays_[f"foreign{a % 7}"] = np.zeros(a % 1000)
            npz.write_bytes(npz_bytes(arrays_))
        elif kind == "bytes":
            raw = bytearray(npz.read_bytes())
            if raw:
                raw[a % len(raw)] ^= 0xFF
            npz.write_bytes(bytes(raw))
        elif kind == "truncate":
            raw = npz.read_bytes()
            npz.write_bytes(raw[: a % max(1, len(raw))])
        elif kind == "summary":
            try:
                s = json.loads((d / "summary.json").read_text())
            except ValueError:
                continue
            if isinstance(s, dict):
                if isinstance(b, float) and not math.isfinite(b):
                    b = str(b)
                s[a] = b
                (d / "summary.json").write_text(json.dumps(s))
        elif kind == "summary_text":
            (d / "summary.json").write_bytes(b)
        elif kind == "config":
            (d / "config.yaml").write_bytes(b)


@budget("run_dir")
@given(muts=run_mutations(), command=st.sampled_from(["plot", "view", "animate"]))
# found by the large budget: animate read the centre estimates without requiring them
@example(muts=[("drop", "pred_cog_est", np.array(0.0))], command="animate")
def test_crafted_run_directories(scratch, tiny_run, muts, command):
    d = _fresh(scratch, "runs")
    run = d / "run"
    shutil.copytree(tiny_run, run)
    _apply(run, muts)
    # the crafted files as one run's own (a file of another run is refused by the marker,
    # tests/reliability/test_mixing.py): the readers' checks and renderers are fuzzed
    write_marker(run, "run")
    argv = {"plot": ["plot", run, "--format", "png", "--quiet"],
            "view": ["view", run, "--out", d / "r.html"],
            "animate": ["animate", run, "--out", d / "a.gif", "--size", "64", "--fps", "2",
                        "--speed", "10", "--max-frames", "20", "--quiet"]}[command]
    if check(bb(*argv, cwd=d), argv) == 0 and command == "view":
        _page_intact(d / "r.html")


def _page_intact(path: Path) -> None:
    """The page's data block holds the data, and the page's own script follows it: no
    string closed the block early or swallowed the script."""
    from baitball.viz.replay import _template
    html = path.read_text(encoding="utf-8")
    assert html.count("<script") == _template().count("<script")
    assert html.count("</script>") == _template().count("</script>")
    head, _, rest = html.partition('<script id="bb-data" type="application/json">')
    block, _, tail = rest.partition("</script>")
    json.loads(block)
    assert "<" not in block and "\u2028" not in block
    assert tail.count("<script") == _template().partition("__DATA__")[2].count("<script")


# -- crafted sweep directories ----------------------------------------------------------

@st.composite
def sweep_mutations(draw):
    muts = []
    for _ in range(draw(st.integers(1, 3))):
        where = draw(st.sampled_from(["manifest", "row", "row", "line", "append"]))
        key = draw(st.sampled_from(["n_runs", "n_points", "seeds_per_point", "points", "keys",
                                    "root_seed", "seeds", "random_keys", "format", "run",
                                    "point", "replicate", "seed", "killed", "n_prey", "t_end",
                                    "end_reason", "attacks", "predators.lambda", "alive"]))
        muts.append((where, key, draw(scalars | st.lists(scalars, max_size=3)),
                     draw(st.integers(0, 3)), draw(st.binary(max_size=30))))
    return muts


def _apply_sweep(d: Path, muts) -> None:
    for where, key, value, i, raw in muts:
        if isinstance(value, float) and not math.isfinite(value):
            value = str(value)
        if where == "manifest":
            m = json.loads((d / "manifest.json").read_text())
            m[key] = value
            (d / "manifest.json").write_text(json.dumps(m))
            continue
        lines = (d / "runs.jsonl").read_bytes().splitlines()
        if where == "line" and lines:
            lines[i % len(lines)] = raw
        elif where == "append":
            lines.append(lines[i % len(lines)] if lines and i % 2 else raw)
        elif lines:
            try:
                row = json.loads(lines[i % len(lines)])
                row[key] = value
                lines[i % len(lines)] = json.dumps(row).encode()
            except ValueError:
                pass
        (d / "runs.jsonl").write_bytes(b"\n".join(lines) + b"\n")


@budget("sweep_dir")
@given(muts=sweep_mutations(), plots=st.booleans())
def test_crafted_sweep_directories(scratch, tiny_sweep_dir, muts, plots):
    d = _fresh(scratch, "sweeps")
    sw = d / "sweep"
    shutil.copytree(tiny_sweep_dir, sw)
    _apply_sweep(sw, muts)
    argv = ["report", sw, "--out", d / "rep", *([] if plots else ["--no-plots"])]
    code, out, err = result = bb(*argv, cwd=d)
    if check(result, argv) == 0:
        assert out.isprintable() or all(line.isprintable() for line in out.splitlines())
        import csv
        with open(d / "rep" / "report.csv", newline="") as f:
            for row in csv.reader(f):
                for cell in row:
                    assert not cell.startswith(("=", "+", "@", "\t", "\r")), cell


# -- bombs, policy files, environments ---------------------------------------------------

@st.composite
def alias_bombs(draw) -> str:
    """YAML whose aliases expand geometrically (width ** depth nodes) into a drawn place."""
    width, depth = draw(st.integers(2, 12)), draw(st.integers(2, 9))
    leaf = draw(st.sampled_from(["1", "[0.5, 0.5]", "{kind: circle, center: [1, 1], "
                                 "radius: 0.1}", "lol", "0"]))
    lines = [f"a0: &a0 [{', '.join([leaf] * width)}]"]
    for i in range(1, depth):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    target = draw(st.sampled_from(["world:\n  obstacles: *a{d}", "food:\n  position: *a{d}",
                                   "prey:\n  count: *a{d}", "sim: {{dt: *a{d}}}"]))
    return "\n".join(lines) + "\n" + target.format(d=depth - 1) + "\n"


@budget("bomb")
@given(doc=alias_bombs(), sweep=st.booleans())
def test_alias_bombs(scratch, doc, sweep):
    d = _fresh(scratch, "bomb")
    if sweep:
        (d / "s.yaml").write_text("seeds: 1\ngrid:\n  predators.count: *a{}\n".format(
            doc.count("&a") - 1) + doc.rsplit("\n", 2)[0] + "\n")
        argv = ["sweep", d / "s.yaml", "--dry-run"]
    else:
        (d / "c.yaml").write_text(doc)
        argv = ["run", "--config", d / "c.yaml", "--out", d / "out", "--no-plots", *SMALL]
    check(bb(*argv, cwd=d), argv)


# -- output directories holding what the command did not write ----------------------------

EXAMPLES["out_dir"] = 30
#: Names a user's directory may hold: like the command's own, hidden, like its temporary
#: and staging names, a marker of someone else's
USER_NAMES = ["notes.txt", ".hidden", ".draft.tmp", ".out.stage-1a2b3c4d", "clip.mp4",
              "replay.html", "cat.gif", "figures/mine.png", "config.yaml", "summary.json",
              ".baitball.json", "tb/events.out", "frames.png", "tracking.csv",
              "report.csv"]


@budget("out_dir")
@given(names=st.lists(st.sampled_from(USER_NAMES), max_size=3, unique=True),
       data=st.binary(max_size=20), command=st.sampled_from(["run", "track"]),
       link=st.booleans())
def test_an_output_directory_loses_nothing_it_did_not_hold(scratch, names, data, command,
                                                           link):
    d = _fresh(scratch, "outdir")
    out = d / "out"
    out.mkdir()
    for name in names:
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(data)
    victim = d / "victim"
    victim.write_bytes(b"precious")
    if link:  # a symbolic link where the lock file goes
        (d / ".out.lock").symlink_to(victim)
    before = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
              if p.is_file()}
    argv = {"run": ["run", "--set", "sim.mode=point-mass", "--set", "sim.t_max=0.5",
                    "--no-plots", "--out", out, *SMALL],
            "track": ["track", "--t-end", "0.2", "--out", out]}[command]
    code = check(bb(*argv, cwd=d), argv)
    assert victim.read_bytes() == b"precious"
    if names or link:  # something of the user's: refused, and all of it kept
        assert code == 2
        after = {str(p.relative_to(out)): p.read_bytes() for p in sorted(out.rglob("*"))
                 if p.is_file()}
        assert after == before
    else:
        assert code == 0


@pytest.fixture(scope="module")
def shipped_policy():
    import torch
    from baitball.learning.policy import shipped
    return torch.load(shipped()["evade"], weights_only=True)  # an MLP (hunt's is linear)


META_KEYS = ["task", "team", "obs", "obs_dim", "hidden", "activation", "squash", "action",
             "interface", "algo", "seed", "steps", "decisions", "extra"]


@budget("policy")
@given(changes=st.lists(st.tuples(st.sampled_from(META_KEYS), scalars
                                  | st.lists(st.integers(-5, 10 ** 6), max_size=4)
                                  | st.fixed_dictionaries({"k_prey": scalars,
                                                           "k_predators": st.just(3),
                                                           "radius": st.none(),
                                                           "k_obstacles": st.just(0)})),
                        max_size=3),
       drop=st.lists(st.sampled_from(META_KEYS), max_size=2),
       weights=st.sampled_from(["as-is", "shape", "missing", "nan", "junk"]))
def test_policy_files(scratch, shipped_policy, changes, drop, weights):
    import torch
    from baitball.learning.policy import FORMAT, Policy
    from baitball.errors import ConfigError
    meta = {**shipped_policy["meta"], **dict(changes)}
    for k in drop:
        meta.pop(k, None)
    w = dict(shipped_policy["weights"])
    if weights == "shape":
        w["0.weight"] = torch.zeros(3, 3)
    elif weights == "missing":
        w.pop("4.bias")
    elif weights == "nan":
        w["0.bias"] = torch.full((64,), math.nan)
    elif weights == "junk":
        w = {"x": 1}
    d = _fresh(scratch, "policy")
    try:
        torch.save({"format": FORMAT, "meta": meta, "weights": w}, d / "p.pt")
    except Exception:  # noqa: BLE001 - torch cannot write the draw: nothing to read
        return
    with watchdog():
        try:
            p = Policy.load(d / "p.pt")
        except ConfigError as exc:
            line = str(exc)
            assert "\n" not in line and len(line) < 600 and str(d / "p.pt") in line
            event("refused")
            return
    event("loaded")
    assert p.net(torch.zeros(1, p.meta["obs_dim"])).shape == (1, 2)


ACTIONS = [np.zeros(2), np.zeros(2, dtype=np.float32), np.zeros(2, dtype=np.int64),
           np.array([1 + 1j, 0]), np.array(["a", "b"]), np.array([True, False]),
           np.array([0.0, 0.0], dtype=object), [0.0, 0.0], [math.nan, 0.0], [1e308, 1e308],
           np.zeros(3), np.zeros((2, 2)), "ab", None, [[0.0, 0.0]]]


@budget("env")
@given(actions=st.lists(st.sampled_from(range(len(ACTIONS))), min_size=1, max_size=4),
       weight=scalars, k=scalars, seed=scalars)
def test_environment_inputs(actions, weight, k, seed):
    """Every drawn input to an environment gets a result or one clean exception: a
    ValueError, TypeError or RuntimeError of one line, never another failure."""
    from baitball.envs.gym_env import HuntEnv
    small = {"sim.mode": "point-mass", "sim.t_max": 0.5, "prey.count": 3,
             "predators.count": 2}
    with watchdog():
        try:
            env = HuntEnv(small, learners="predator_0", rewards={"capture": weight}, k_prey=k)
            env.reset(seed=seed)
            for i in actions:
                env.step(ACTIONS[i])
        except (ValueError, TypeError, RuntimeError) as exc:
            line = str(exc)
            assert line and "\n" not in line and len(line) < 600, line[:700]
            event(type(exc).__name__)
