"""The bad-input corpus: every case is refused cleanly by the real command line.

Each case of ``manifest.yaml`` runs ``baitball`` as a subprocess
(``python -m baitball.cli ...``) and must:

* exit with a non-zero status,
* print exactly one line on stderr, containing the field or file named in the case,
* print no traceback (stdout empty too: nothing ran),
* leave an existing output directory and an existing file as they were: the same
  entries, the same bytes and modification times (a failed command writes nothing;
  the directory's own mtime may change, since checking that ``--out`` is writable
  creates and removes a probe file in it),
* not execute anything a YAML tag asks for (the marker file of
  ``python_object_tag.yaml`` is never created).

A case with ``setup: lock-out`` runs while this process holds ``{out}``'s lock, as a
running ``baitball run`` would. The crafted run and sweep directories of ``cases/`` are
written by ``make_run_cases.py``.

Cost: one interpreter start per case, about 0.5 s each, 40 s for the corpus.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from baitball.config import ConfigError, load_config
from baitball.storage import DirLock

HERE = Path(__file__).parent
CASES_DIR = HERE / "cases"
MANIFEST = yaml.safe_load((HERE / "manifest.yaml").read_text())


def _snapshot(root: Path) -> dict[str, tuple]:
    """Every entry under ``root``: files by bytes, mode and mtime; directories by name."""
    out = {}
    for p in sorted(root.rglob("*")):
        rel = str(p.relative_to(root))
        if p.is_dir():
            out[rel] = ("dir",)
        else:
            st = p.stat()
            out[rel] = (p.read_bytes(), st.st_mtime_ns, st.st_mode)
    return out


@pytest.fixture
def previous(tmp_path):
    """An output directory holding a previous run, and a plain file beside it."""
    guard = tmp_path / "guard"
    out = guard / "out"
    (out / "figures").mkdir(parents=True)
    (out / "summary.json").write_text('{"killed": 3, "escaped": 1, "alive": 12}\n')
    (out / "config.yaml").write_text("sim:\n  dt: 0.1\n")
    (out / "trajectory.npz").write_bytes(bytes(range(256)) * 4)
    (out / "figures" / "frames.png").write_bytes(b"\x89PNG\r\n\x1a\n" + b"\x00" * 64)
    (guard / "notes.txt").write_text("a file where a directory is expected\n")
    os.utime(out / "summary.json", ns=(1_000_000_000, 1_000_000_000))  # a distinct mtime
    return guard, out, guard / "notes.txt"


def _argv(case: dict, tmp: Path, out: Path, file: Path, big: Path) -> list[str]:
    subst = {"{cases}": str(CASES_DIR), "{out}": str(out), "{file}": str(file),
             "{tmp}": str(tmp), "{big}": str(big)}
    argv = []
    for a in case["args"]:
        a = str(a)
        if a.startswith("{case:"):
            a = str(CASES_DIR / a[len("{case:"):-1])
        for k, v in subst.items():
            a = a.replace(k, v)
        argv.append(a)
    if "--out" not in argv and argv[0] in ("run", "track"):
        argv += ["--out", str(out)]
    return argv


@pytest.mark.parametrize("case", MANIFEST, ids=[c["id"] for c in MANIFEST])
def test_bad_input_is_refused_cleanly(case, previous, tmp_path):
    guard, out, file = previous
    scratch = tmp_path / "scratch"
    scratch.mkdir()
    big = tmp_path / "big.yaml"
    if "{big}" in case["args"]:
        big.write_text("# padding\n" * (2 * 2**20 // 10 + 1))
    before = _snapshot(guard)
    argv = _argv(case, scratch, out, file, big)
    held = DirLock(out, "corpus").acquire() if case.get("setup") == "lock-out" else None
    try:
        proc = subprocess.run([sys.executable, "-m", "baitball.cli", *argv], cwd=scratch,
                              capture_output=True, text=True, timeout=120)
    finally:
        if held is not None:
            held.release()
    err = proc.stderr
    assert proc.returncode != 0, f"accepted: {argv}"
    assert "Traceback" not in err + proc.stdout
    assert proc.stdout == ""
    lines = err.splitlines()
    assert len(lines) == 1 and err.endswith("\n"), f"expected one line, got {err!r}"
    line = lines[0]
    assert line.startswith("baitball") and ": error: " in line, line
    assert len(line) < 600, f"an unreadable line of {len(line)} characters"
    for needle in case["expect"]:
        assert str(needle) in line, f"{needle!r} not named in: {line}"
    assert _snapshot(guard) == before, "an existing output was changed"
    assert not (scratch / "corpus-pwned").exists(), "a YAML tag was executed"
    assert sorted(p.name for p in scratch.iterdir()) == [], "files left behind"


def test_the_corpus_is_complete():
    ids = [c["id"] for c in MANIFEST]
    assert len(ids) >= 30 and len(set(ids)) == len(ids)
    used = {str(a)[len("{case:"):-1] for c in MANIFEST for a in c["args"]
            if str(a).startswith("{case:")}
    on_disk = {p.name for p in CASES_DIR.iterdir()}
    assert used == on_disk, f"unused: {on_disk - used}, missing: {used - on_disk}"


@pytest.mark.parametrize("tag", [
    "!!python/object/apply:os.system ['echo pwned > corpus-pwned']",
    "!!python/object/new:os.system ['echo pwned > corpus-pwned']",
    "!!python/name:os.system",
    "!!python/module:os",
    "!!python/object:builtins.dict {}",
])
def test_config_files_are_read_with_safe_loaders(tag, tmp_path, monkeypatch):
    """No YAML tag can construct a Python object: the file is refused, naming it."""
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "tagged.yaml"
    path.write_text(f"sim:\n  dt: {tag}\n")
    with pytest.raises(ConfigError, match="tagged.yaml: malformed YAML .*python/"):
        load_config(path=path)
    assert not (tmp_path / "corpus-pwned").exists()
