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


# -- a lost directory ---------------------------------------------------------------------

def _one_line(capsys, code, *needles):
    out, err = capsys.readouterr()
    assert code == 1, err
    assert "Traceback" not in err and err.splitlines() == [err.strip()], err
    for n in needles:
        assert n in err, err
    return err


@pytest.mark.parametrize("remade", [False, True], ids=["removed", "removed-and-remade"])
def test_an_output_parent_lost_during_a_run_is_one_line_and_never_made_again(
        tmp_path, capsys, monkeypatch, remade):
    import shutil

    from baitball.commands import run as run_command
    parent = tmp_path / "results"
    real = run_command.simulate

    def then_lose_the_parent(*args, **kwargs):
        runs = real(*args, **kwargs)
        shutil.rmtree(parent)  # the user removes the directory while the run runs
        if remade:
            parent.mkdir()  # ... and makes another of the same name
        return runs

    monkeypatch.setattr(run_command, "simulate", then_lose_the_parent)
    code = cli.main(["run", *SHORT, "--out", str(parent / "run")])
    _one_line(capsys, code, f"{parent}: removed or replaced while the command ran")
    if remade:
        assert list(parent.iterdir()) == []  # nothing written into the new one
    else:
        assert not parent.exists()  # not silently made again


def test_a_staging_directory_lost_during_a_run_leaves_nothing_half_written(
        tmp_path, capsys, monkeypatch):
    import shutil

    from baitball.viz import figures
    out = tmp_path / "run"
    assert cli.main(["run", *SHORT, "--seed", "1", "--out", str(out)]) == 0
    before = _tree(out)
    capsys.readouterr()

    def lose_the_stage(trajectory, summary, d, *args, **kwargs):
        shutil.rmtree(d.parent)  # the staging directory, with the run written so far
        d.mkdir(parents=True)  # what a figure writer does: makes its directory
        (d / "frames.png").write_bytes(b"a figure")

    monkeypatch.setattr(figures, "write_figures", lose_the_stage)
    args = [a for a in SHORT if a != "--no-plots"]
    code = cli.main(["run", *args, "--seed", "2", "--out", str(out)])
    _one_line(capsys, code, ".run.stage-", "removed or replaced while the command ran")
    assert _tree(out) == before  # not a run of figures only
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]


def test_a_run_directory_lost_while_plot_draws_is_not_made_again(tmp_path, capsys,
                                                                   monkeypatch):
    import shutil

    from baitball.viz import figures
    out = tmp_path / "run"
    assert cli.main(["run", *SHORT, "--out", str(out)]) == 0
    capsys.readouterr()
    real = figures.write_figures

    def lose_the_run(*args, **kwargs):
        shutil.rmtree(out)  # the run directory, with the staging directory in it
        return real(*args, **kwargs)

    monkeypatch.setattr(figures, "write_figures", lose_the_run)
    code = cli.main(["plot", str(out), "--format", "png", "--quiet"])
    _one_line(capsys, code, "removed or replaced while the command ran")
    assert not out.exists()  # not a run directory of figures only


def test_a_run_directory_lost_while_view_reads_it_gets_no_page(tmp_path, capsys,
                                                                 monkeypatch):
    import shutil

    from baitball.viz import rundata
    out = tmp_path / "run"
    assert cli.main(["run", *SHORT, "--out", str(out)]) == 0
    capsys.readouterr()
    real = rundata.load_run

    def read_then_lose(*args, **kwargs):
        run = real(*args, **kwargs)
        shutil.rmtree(out)
        out.mkdir()  # another directory of the same name
        return run

    monkeypatch.setattr(rundata, "load_run", read_then_lose)
    code = cli.main(["view", str(out)])
    _one_line(capsys, code, f"{out}: removed or replaced while the command ran")
    assert list(out.iterdir()) == []  # the page of a run that is gone is not put there


def test_a_sweep_whose_parent_is_lost_before_it_starts_is_not_made_again(tmp_path,
                                                                         monkeypatch):
    import shutil

    from baitball.errors import RunError
    from baitball.sweep import runner
    from baitball.sweep.spec import parse_spec
    spec_path = tmp_path / "spec.yaml"
    spec_path.write_text(SPEC.replace("seeds: 24", "seeds: 1").replace("t_max: 8", "t_max: 1"))
    parent = tmp_path / "sweeps"
    real = runner.make_backend

    def connect_then_lose(*args, **kwargs):
        backend = real(*args, **kwargs)
        shutil.rmtree(parent)  # removed while the backend was connecting
        return backend

    monkeypatch.setattr(runner, "make_backend", connect_then_lose)
    with pytest.raises(RunError, match="removed or replaced while the command ran"):
        runner.run_sweep(parse_spec(spec_path), parent / "s", workers=1, quiet=True)
    assert not parent.exists()


# -- a read-only file system, for real ------------------------------------------------------

#: Runs in a mount namespace of its own (``unshare``: nothing is seen outside it, and it
#: goes with the process): a tmpfs holding a copy of a run, remounted read-only (``RO``
#: ``all``), or with the run directory alone mounted read-only (``run``); prints
#: the tree's listing (its root aside: a lock file comes and goes there), the
#: command's status and stderr, and the listing again
READ_ONLY = """
set -e
mount -t tmpfs none "$MNT"
cp -a "$RUN" "$MNT/run"
mkdir "$MNT/runs"
if [ "$RO" = all ]; then
    mount -o remount,ro "$MNT"
else  # the run directory alone, a read-only mount in a writable directory
    mount --bind "$MNT/run" "$MNT/run" && mount -o remount,ro,bind "$MNT/run"
fi
list() {  # directories' times aside: a temporary file comes and goes there
    (cd "$MNT" && find . -mindepth 1 \\( -type d -printf '%p %m\\n' \\) \\
        -o -printf '%p %s %m %T@\\n' | sort)
}
list
echo "--"
set +e
"$@" 2>"$TMPDIR/err" >/dev/null
echo "status $?"
cat "$TMPDIR/err"
echo "--"
list
"""

RO_COMMANDS = {
    "run": ["run", *SHORT, "--out", "{m}/run"],
    "run-new": ["run", *SHORT, "--out", "{m}/runs/new"],
    "view": ["view", "{m}/run"],
    "animate": ["animate", "{m}/run", "--quiet", "--size", "64"],
    "plot": ["plot", "{m}/run", "--format", "png", "--quiet"],
    "track": ["track", "--out", "{m}/track"],
    "sweep": ["sweep", "{spec}", "--out", "{m}/sweep", "--quiet"],
}
#: The commands that write into the run directory, when it alone is read-only
RO_RUN_COMMANDS = ("view", "animate", "plot")


@pytest.fixture(scope="module")
def ro_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("ro")
    assert cli.main(["run", *SHORT, "--out", str(root / "run")]) == 0
    (root / "spec.yaml").write_text(SPEC.replace("seeds: 24", "seeds: 1"))
    return root


@pytest.mark.slow
@pytest.mark.parametrize("ro,command", [("all", c) for c in RO_COMMANDS]
                         + [("run", c) for c in RO_RUN_COMMANDS])
def test_a_read_only_file_system_is_one_line_naming_the_path(ro_run, tmp_path, ro, command):
    # root is not stopped by chmod: a real read-only mount, in a namespace of the test's
    # own (unshare maps the user to root in a user namespace: no privilege needed)
    mnt = tmp_path / "ro"
    mnt.mkdir()
    argv = [a.format(m=mnt, spec=ro_run / "spec.yaml") for a in RO_COMMANDS[command]]
    env = {**os.environ, "TMPDIR": str(tmp_path), "MNT": str(mnt), "RUN": str(ro_run / "run"),
           "RO": ro}
    p = subprocess.run(["unshare", "--map-root-user", "--mount", "sh", "-c", READ_ONLY, "sh",
                        sys.executable, "-m", "baitball.cli", *argv],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr  # the namespace and the mount were made
    before, result, after = p.stdout.split("--\n")
    status, *err = result.splitlines()
    assert status != "status 0", err
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert str(mnt) in err[0] and os.strerror(errno.EROFS) in err[0], err
    assert "./run/summary.json" in before
    assert after == before  # nothing on it changed, no temporary left


# -- a full disk, for real ----------------------------------------------------------------

#: A tmpfs of ``SIZE`` bytes (a mount namespace of its own, as above) holding a copy of a
#: run, nearly full; prints its listing, the command's status and stderr, the listing
FULL = READ_ONLY.replace('mount -t tmpfs none "$MNT"', 'mount -t tmpfs -o size="$SIZE" none "$MNT"')

FULL_COMMANDS = {
    "run": ["run", *SHORT[:3], "sim.t_max=30", *SHORT[4:], "--out", "{m}/run"],
    "view": ["view", "{m}/run"],
    "track": ["track", "--out", "{m}/track"],
    "sweep": ["sweep", "{spec}", "--out", "{m}/sweep", "--keep-runs", "--quiet"],
}


@pytest.mark.slow
@pytest.mark.parametrize("command", list(FULL_COMMANDS))
def test_a_full_disk_is_one_line_naming_the_path_and_the_old_output_stays(ro_run, tmp_path,
                                                                          command):
    mnt = tmp_path / "full"
    mnt.mkdir()
    pages = sum(-(-p.stat().st_size // 4096) for p in (ro_run / "run").rglob("*"))
    argv = [a.format(m=mnt, spec=ro_run / "spec.yaml") for a in FULL_COMMANDS[command]]
    env = {**os.environ, "TMPDIR": str(tmp_path), "MNT": str(mnt), "RUN": str(ro_run / "run"),
           "RO": "none", "SIZE": str((pages + 6) * 4096)}  # room for a few small files
    script = FULL.replace('if [ "$RO" = all ]', 'if false').replace(
        'mount --bind "$MNT/run" "$MNT/run" && mount -o remount,ro,bind "$MNT/run"', ':')
    p = subprocess.run(["unshare", "--map-root-user", "--mount", "sh", "-c", script, "sh",
                        sys.executable, "-m", "baitball.cli", *argv],
                       capture_output=True, text=True, env=env, timeout=300)
    assert p.returncode == 0, p.stderr
    before, result, after = p.stdout.split("--\n")
    status, *err = result.splitlines()
    assert status == "status 1", err
    assert len(err) == 1 and "Traceback" not in err[0], err
    assert f"error: {mnt}/" in err[0] and os.strerror(errno.ENOSPC) in err[0], err
    assert ".stage-" not in err[0] and ".tmp" not in err[0]  # the user's name, not ours
    if command in ("run", "view"):
        assert after == before  # the old run exactly, no temporary left
    assert ".stage-" not in after and ".tmp" not in after


def test_a_full_disk_mid_row_leaves_the_sweep_table_as_it_was(tmp_path, monkeypatch):
    from baitball.sweep.store import Journal
    out = tmp_path / "sweep"
    out.mkdir()
    with Journal(out) as journal:
        journal.append([{"run": 0, "seed": 1}])
        before = (out / "runs.jsonl").read_bytes()
        real = os.write

        def half_then_full(fd, data):
            if fd != journal.fd:
                return real(fd, data)
            if len(data) > 4:
                return real(fd, bytes(data[:4]))  # part of the row reached the disk
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

        monkeypatch.setattr(os, "write", half_then_full)
        with pytest.raises(OSError) as err:
            journal.append([{"run": 1, "seed": 2}])
        monkeypatch.undo()
        assert err.value.errno == errno.ENOSPC and err.value.filename == str(journal.path)
        assert (out / "runs.jsonl").read_bytes() == before  # no torn row
        assert journal.append([{"run": 1, "seed": 2}]) == 1  # and it goes on when it can
