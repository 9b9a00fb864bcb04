"""The lock and the atomic directory (baitball.storage), in-process and across processes."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import textwrap

import pytest

from baitball import storage
from baitball.errors import BusyError
from baitball.storage import MARKER, DirLock, lock_path, staged_dir, write_marker


def _tree(root):
    """Every file under root with its bytes, every directory by name (not the marker)."""
    out = {}
    for p in sorted(root.rglob("*")):
        if p.name != MARKER:
            out[str(p.relative_to(root))] = p.read_bytes() if p.is_file() else "dir"
    return out


def _old_run(d):
    (d / "figures").mkdir(parents=True)
    (d / "summary.json").write_text('{"old": true}\n')
    (d / "figures" / "a.png").write_bytes(b"old figure")
    write_marker(d, "run")
    return _tree(d)


def _hold_lock_in_child(target, ready):
    """A child process holding target's lock until its stdin closes."""
    code = textwrap.dedent(f"""
        import sys
        from baitball.storage import DirLock
        with DirLock({str(target)!r}, "run"):
            open({str(ready)!r}, "w").close()
            sys.stdin.read()
    """)
    p = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE)
    for _ in range(400):
        if ready.exists():
            return p
        p.poll()
        assert p.returncode is None, "the child died"
        import time
        time.sleep(0.025)
    raise AssertionError("the child never took the lock")


def test_a_second_writer_is_refused_naming_the_holder(tmp_path):
    target = tmp_path / "run"
    child = _hold_lock_in_child(target, tmp_path / "ready")
    try:
        with pytest.raises(BusyError) as err:
            DirLock(target, "plot").acquire()
        line = str(err.value)
        assert "\n" not in line and str(target) in line
        assert f"baitball run (pid {child.pid} on {socket.gethostname()}" in line
    finally:
        child.stdin.close()
        child.wait(timeout=30)
    with DirLock(target, "plot"):  # free again once the holder is gone
        info = json.loads(lock_path(target).read_text())
        assert info["pid"] == os.getpid() and info["command"] == "plot"
        assert info["host"] == socket.gethostname()
    assert not lock_path(target).exists()


def test_the_lock_of_a_dead_holder_is_taken_over(tmp_path):
    target = tmp_path / "run"
    child = _hold_lock_in_child(target, tmp_path / "ready")
    child.kill()  # SIGKILL: the lock file stays, naming a dead pid
    child.wait(timeout=30)
    stale = json.loads(lock_path(target).read_text())
    assert stale["pid"] == child.pid
    with DirLock(target, "run"):
        assert json.loads(lock_path(target).read_text())["pid"] == os.getpid()
        with pytest.raises(BusyError, match=f"pid {os.getpid()}"):
            DirLock(target, "run").acquire()  # and it holds against the next one


def test_a_staged_directory_replaces_the_target_whole(tmp_path):
    target = tmp_path / "run"
    _old_run(target)
    with DirLock(target, "run"), staged_dir(target) as d:
        assert d.parent == tmp_path and d.name.startswith(".run.stage-")
        (d / "summary.json").write_text('{"new": true}\n')
        assert json.loads((target / "summary.json").read_text()) == {"old": True}
    assert _tree(target) == {"summary.json": b'{"new": true}\n'}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two-renames"])
def test_a_failure_leaves_the_previous_directory_exactly(tmp_path, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(storage, "_exchange", lambda a, b: False)
    target = tmp_path / "run"
    before = _old_run(target)
    for failure in (RuntimeError("boom"), KeyboardInterrupt()):
        with pytest.raises(type(failure)):
            with DirLock(target, "run"), staged_dir(target) as d:
                (d / "summary.json").write_text("half")
                raise failure
        assert _tree(target) == before
        assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    with DirLock(target, "run"), staged_dir(target) as d:
        (d / "x").write_text("new")
    assert _tree(target) == {"x": b"new"}


def test_leftovers_of_a_killed_writer_are_cleaned_or_completed(tmp_path):
    target = tmp_path / "run"
    new = _old_run(target)
    # killed between the two renames of the fallback: the target is away as .old-,
    # and the lock file it left names what it made
    os.rename(target, tmp_path / ".run.old-1234abcd")
    (tmp_path / ".run.stage-deadbeef").mkdir()
    (tmp_path / ".run.stage-deadbeef" / "half").write_text("x")
    lock_path(target).write_text(json.dumps(
        {"pid": 1, "host": "h", "command": "run", "since": "then",
         "stages": [".run.stage-deadbeef"], "olds": [[".run.old-1234abcd", "run"]]}))
    # names of the same pattern that the lock does not name are someone else's
    (tmp_path / ".run.stage-mine").mkdir()
    (tmp_path / ".run.old-mine").mkdir()
    with DirLock(target, "run"):
        assert _tree(target) == new
        assert sorted(p.name for p in tmp_path.iterdir()) == [
            ".run.lock", ".run.old-mine", ".run.stage-mine", "run"]


def test_a_long_name_gets_legal_lock_and_staging_names(tmp_path):
    target = tmp_path / ("r" * 240)
    with DirLock(target, "run"), staged_dir(target) as d:
        assert len(d.name) <= 255 and len(lock_path(target).name) <= 255
        (d / "f").write_text("1")
    assert (target / "f").read_text() == "1"
