"""Faults reported cleanly: every write checked and flushed where a transaction depends on
it (a full disk is one line, status 1, nothing half-written), and a sweep worker killed by
SIGKILL leaves no traceback on the terminal."""

from __future__ import annotations

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from baitball import cli, storage

SHORT = ["--set", "sim.mode=point-mass", "--set", "sim.t_max=3", "--set", "prey.count=4",
         "--set", "predators.count=2", "--no-plots", "--quiet"]


def _tree(root: Path) -> dict:
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(root.rglob("*"))}


def _full_disk(monkeypatch, call: str):
    real = getattr(os, call)

    def full(fd, *rest):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(os, call, full)
    return real


def test_a_full_disk_at_the_flush_is_one_line_and_the_old_run_stays(tmp_path, capsys,
                                                                    monkeypatch):
    out = tmp_path / "run"
    assert cli.main(["run", *SHORT, "--seed", "1", "--out", str(out)]) == 0
    before = _tree(out)
    capsys.readouterr()
    # the data reached the page cache; the disk refuses it when it is flushed
    _full_disk(monkeypatch, "fsync")
    code = cli.main(["run", *SHORT, "--seed", "2", "--out", str(out)])
    _, err = capsys.readouterr()
    assert code == 1, err
    assert err.splitlines() == [err.strip()] and os.strerror(errno.ENOSPC) in err
    assert _tree(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no stage, no lock


@pytest.mark.parametrize("call", ["write", "fsync"])
def test_a_failed_write_leaves_the_file_as_it_was(tmp_path, monkeypatch, call):
    path = tmp_path / "replay.html"
    path.write_bytes(b"the old page")
    _full_disk(monkeypatch, call)
    with pytest.raises(OSError) as err:
        storage.atomic_write(path, b"the new page")
    assert err.value.errno == errno.ENOSPC
    assert path.read_bytes() == b"the old page"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["replay.html"]


# -- a killed sweep worker ----------------------------------------------------------------

SPEC = """\
base: {set: {sim.mode: point-mass, sim.t_max: 8, prey.count: 4, predators.count: 2}}
seeds: 24
root_seed: 5
"""


def _workers(pid: int) -> list[int]:
    kids = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        kids += [int(c) for c in (task / "children").read_text().split()]
    return [k for k in kids
            if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()]


def _rows(out: Path) -> int:
    path = out / "runs.jsonl"
    return path.read_bytes().count(b"\n") if path.exists() else 0


@pytest.mark.slow
def test_a_killed_worker_leaves_no_traceback_on_the_terminal(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC)
    out = tmp_path / "sweep"
    p = subprocess.Popen([sys.executable, "-m", "baitball.cli", "sweep", str(spec), "--out",
                          str(out), "--workers", "2", "--batch", "1", "--quiet"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for kills in (1, 2):  # two workers killed, each once the table has grown
            deadline = time.time() + 300
            while _rows(out) < 3 * kills:
                assert p.poll() is None, p.communicate()
                assert time.time() < deadline, "no rows"
                time.sleep(0.05)
            workers = _workers(p.pid)
            assert workers
            os.kill(workers[0], signal.SIGKILL)
        stdout, err = p.communicate(timeout=600)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 0, err
    assert "Traceback" not in err and "KeyError" not in err and "resource_tracker" not in err
    assert all("worker process died" in line for line in err.splitlines()), err
    assert stdout.startswith("24/24 runs")
    rows = [json.loads(x)["run"] for x in (out / "runs.jsonl").read_text().splitlines()]
    assert sorted(rows) == list(range(24))


TRACKER = """
import sys
from multiprocessing import resource_tracker
from baitball.sweep.backends import LocalBackend, Task
from baitball.sweep.spec import parse_spec
from baitball.sweep.runner import iter_tasks

spec = parse_spec(sys.argv[1])
seen = []

def on_done(task, payload):
    # what a worker killed mid-way leaves the tracker: a name it never registered
    resource_tracker.unregister(f"/mp-gone{len(seen)}", "semaphore")
    seen.append(task.id)

LocalBackend(2).execute(iter_tasks(spec, (), 1, False), on_done)
print(len(seen))
"""


@pytest.mark.slow
def test_the_resource_tracker_says_nothing_on_the_terminal(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text(SPEC.replace("seeds: 24", "seeds: 2").replace("t_max: 8", "t_max: 1"))
    # a tracker left on the terminal would hold the stderr pipe open until it exits, so
    # whatever it prints after this process ends is still captured
    p = subprocess.run([sys.executable, "-c", TRACKER, str(spec)], capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split() == ["2"]
    assert p.stderr == ""


def test_a_sweep_directory_lost_during_the_sweep_is_reported(tmp_path):
    import shutil

    from baitball.errors import StoreError
    from baitball.sweep.store import Journal
    out = tmp_path / "sweep"
    out.mkdir()
    with Journal(out) as journal:
        assert journal.append([{"run": 0, "seed": 1}]) == 1
        shutil.rmtree(out)  # the directory removed under the running sweep
        with pytest.raises(StoreError, match="removed or replaced while the sweep ran"):
            journal.append([{"run": 1, "seed": 2}])
