"""An output path never destroys what the command did not write: a directory is replaced
only when it is empty or carries the command's marker and nothing else, a single output
file only when baitball wrote it (or with --force), lock files are never followed, modes
are kept, a file added during a run is kept, and only names a holder recorded are ever
removed as leftovers. Real command lines in subprocesses."""

from __future__ import annotations

import json
import os
import signal
import stat
import subprocess
import sys
import time
from pathlib import Path

import pytest

from baitball.storage import MARKER, DirLock, lock_path, staged_dir

SHORT = ["--set", "sim.mode=point-mass", "--set", "sim.t_max=3", "--set", "prey.count=4",
         "--set", "predators.count=2", "--quiet"]


def bb(*args, cwd=None, timeout=300):
    p = subprocess.run([sys.executable, "-m", "baitball.cli", *map(str, args)],
                       capture_output=True, text=True, cwd=cwd, timeout=timeout)
    return p.returncode, p.stdout, p.stderr


def refused(result, code, *needles):
    rc, out, err = result
    assert rc == code, err
    assert out == "" and "Traceback" not in err
    assert len(err.splitlines()) == 1, err
    for n in needles:
        assert n in err, err
    return err


def tree(root: Path) -> dict:
    """Every entry under root: bytes of files, modes of everything."""
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() and not p.is_symlink()
                                       else None, stat.S_IMODE(os.lstat(p).st_mode))
            for p in sorted(root.rglob("*"))}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    """A real run directory (no figures), written by `baitball run`."""
    d = tmp_path_factory.mktemp("outputs") / "run"
    rc, _, err = bb("run", *SHORT, "--no-plots", "--out", d)
    assert rc == 0, err
    return d


# -- directories ------------------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("own", [
    {"clip.mp4": b"my video"},
    {"index.html": b"<p>my page</p>"},
    {"cat.gif": b"GIF89a mine"},
    {"figures/mine.png": b"my figure"},
    {".photos.old-2019": b"my photos"},
    {".draft.tmp": b"a draft"},
    {"config.yaml": b"# my comments\nprey: {count: 4}\n"},
    {"summary.json": b'{"mine": true}\n'},
], ids=lambda own: next(iter(own)))
def test_run_refuses_a_directory_of_the_users(tmp_path, own):
    d = tmp_path / "mine"
    for name, data in own.items():
        (d / name).parent.mkdir(parents=True, exist_ok=True)
        (d / name).write_bytes(data)
    before = tree(d)
    err = refused(bb("run", *SHORT, "--no-plots", "--out", d), 2,
                  f"--out {d}", repr(next(iter(own)).split("/")[0]))
    assert f"has no {MARKER} marker" in err
    assert tree(d) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine"]


@pytest.mark.slow
def test_a_changed_file_inside_a_run_directory_is_the_users(tmp_path, run_dir):
    import shutil
    d = tmp_path / "run"
    shutil.copytree(run_dir, d)
    assert bb("view", d)[0] == 0            # replay.html, into the run directory
    assert bb("plot", d, "--format", "png", "--quiet")[0] == 0
    # a file baitball wrote and the user changed is the user's now
    original = (d / "config.yaml").read_bytes()
    (d / "config.yaml").write_bytes(original + b"# my comment\n")
    refused(bb("run", *SHORT, "--no-plots", "--out", d), 2, "'config.yaml'")
    assert (d / "config.yaml").read_bytes().endswith(b"# my comment\n")
    (d / "notes.txt").write_text("keep me")
    (d / "config.yaml").write_bytes(original)  # the same bytes: baitball's again
    refused(bb("run", *SHORT, "--no-plots", "--out", d), 2, "'notes.txt'")
    (d / "notes.txt").unlink()
    # what baitball added (the page, the figures) is replaced with the run
    rc, _, err = bb("run", *SHORT, "--no-plots", "--seed", "5", "--out", d)
    assert rc == 0, err
    assert json.loads((d / "summary.json").read_text())["seed"] == 5
    assert not (d / "replay.html").exists() and not (d / "figures").exists()
    assert json.loads((d / MARKER).read_text())["command"] == "run"


@pytest.mark.slow
def test_an_empty_private_directory_keeps_its_mode(tmp_path):
    d = tmp_path / "private"
    d.mkdir()
    d.chmod(0o700)
    rc, _, err = bb("run", *SHORT, "--no-plots", "--out", d)
    assert rc == 0, err
    assert stat.S_IMODE(d.stat().st_mode) == 0o700
    assert (d / "summary.json").is_file()


@pytest.mark.slow
def test_report_refuses_a_directory_of_the_users(tmp_path, tiny_sweep_dir):
    out = tmp_path / "plots"
    out.mkdir()
    (out / "summary.png").write_bytes(b"my plot")
    refused(bb("report", tiny_sweep_dir, "--out", out), 2, "'summary.png'")
    assert (out / "summary.png").read_bytes() == b"my plot"


@pytest.mark.slow
def test_a_sweep_does_not_write_into_a_directory_that_is_not_a_sweep(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("base: {set: {sim.mode: point-mass, sim.t_max: 2, prey.count: 3, "
                    "predators.count: 2}}\nseeds: 1\n")
    out = tmp_path / "results"
    out.mkdir()
    (out / "thesis.tex").write_text("chapter one")
    refused(bb("sweep", spec, "--out", out, "--workers", "1", "--quiet"), 2,
            "'thesis.tex'", "not a sweep directory")
    assert sorted(p.name for p in out.iterdir()) == ["thesis.tex"]


# -- lock files and leftovers -----------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("command", ["run", "sweep", "view"])
def test_a_symlink_where_the_lock_goes_is_never_followed(tmp_path, run_dir, command):
    import shutil
    victim = tmp_path / "victim.txt"
    victim.write_text("precious")
    if command == "run":
        target, argv = tmp_path / "out", ["run", *SHORT, "--no-plots", "--out", tmp_path / "out"]
    elif command == "sweep":
        spec = tmp_path / "s.yaml"
        spec.write_text("base: {set: {sim.t_max: 1}}\nseeds: 1\n")
        target = tmp_path / "sw"
        argv = ["sweep", spec, "--out", target, "--workers", "1", "--quiet"]
    else:
        target = tmp_path / "run"
        shutil.copytree(run_dir, target)
        argv = ["view", target, "--out", tmp_path / "page.html"]
    lock_path(target).symlink_to(victim)
    refused(bb(*argv), 2, "is a symbolic link")
    assert victim.read_text() == "precious"
    assert lock_path(target).is_symlink()


@pytest.mark.slow
def test_leftover_names_of_someone_elses_are_kept(tmp_path):
    out = tmp_path / "run"
    theirs = [tmp_path / ".run.stage-12345678", tmp_path / ".run.old-abcdef12"]
    for p in theirs:
        p.mkdir()
        (p / "data").write_text("theirs")
    rc, _, err = bb("run", *SHORT, "--no-plots", "--out", out)
    assert rc == 0, err
    for p in theirs:  # neither removed nor renamed into place
        assert (p / "data").read_text() == "theirs"
    assert not (out / "data").exists()


def test_a_lock_file_of_someone_elses_is_refused_and_kept(tmp_path):
    target = tmp_path / "run"
    lock_path(target).write_text("my own notes, named like a lock\n")
    with pytest.raises(Exception, match="is not a baitball lock file"):
        DirLock(target, "run").acquire()
    assert lock_path(target).read_text() == "my own notes, named like a lock\n"


@pytest.mark.parametrize("content", ["", "my notes\n"], ids=["empty", "notes"])
def test_a_hard_link_where_the_lock_goes_is_never_written(tmp_path, content):
    from baitball.errors import UsageError
    victim = tmp_path / "mine.txt"
    victim.write_text(content)  # an empty file would pass for a lock left empty
    target = tmp_path / "run"
    os.link(victim, lock_path(target))
    for shared in (False, True):
        with pytest.raises(UsageError, match="has other names"):
            DirLock(target, "run", shared=shared).acquire()
    assert victim.read_text() == content
    assert lock_path(target).exists()


def test_a_file_put_in_the_directory_during_the_run_is_kept(tmp_path):
    from baitball.errors import UsageError
    target = tmp_path / "run"
    target.mkdir()
    with pytest.raises(UsageError, match="'late.txt'.*appeared while the command ran"):
        with DirLock(target, "run"), staged_dir(target) as d:
            (d / "summary.json").write_text("new")
            (target / "late.txt").write_text("put there meanwhile")
    assert sorted(p.name for p in target.iterdir()) == ["late.txt"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # no stage, no lock


@pytest.mark.slow
def test_a_file_put_in_the_directory_during_a_real_run_is_kept(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    # a hunt that never resolves: the run lasts its whole t_max (a few seconds)
    p = subprocess.Popen([sys.executable, "-m", "baitball.cli", "run", "--set",
                          "sim.mode=point-mass", "--set", "sim.t_max=1500", "--set",
                          "predators.v_max=0.01", "--no-plots", "--quiet", "--out", str(out)],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not lock_path(out).exists() and time.time() < deadline:
        time.sleep(0.02)
    assert p.poll() is None, p.communicate()
    (out / "late.txt").write_text("mine")
    _, err = p.communicate(timeout=300)
    assert (out / "late.txt").read_text() == "mine"
    assert p.returncode == 2 and "'late.txt'" in err and len(err.splitlines()) == 1, err


# -- single output files ----------------------------------------------------------------

@pytest.mark.slow
@pytest.mark.parametrize("command", ["view", "animate"])
def test_a_file_the_command_did_not_write_is_refused_without_force(tmp_path, run_dir,
                                                                   command):
    name = "notes.gif" if command == "animate" else "notes.txt"
    notes = tmp_path / name
    notes.write_text("my notes")
    extra = ["--size", "64", "--fps", "2", "--speed", "20", "--quiet"] \
        if command == "animate" else []
    refused(bb(command, run_dir, "--out", notes, *extra), 2, f"--out {notes}", "--force")
    assert notes.read_text() == "my notes"
    # its own file, written before, is recognised and replaced without --force
    own = tmp_path / ("own.gif" if command == "animate" else "own.html")
    assert bb(command, run_dir, "--out", own, *extra)[0] == 0
    first = own.read_bytes()
    rc, _, err = bb(command, run_dir, "--out", own, *extra)
    assert rc == 0, err
    # changed by the user, it is the user's
    own.write_bytes(first + b"\n")
    refused(bb(command, run_dir, "--out", own, *extra), 2, "--force")
    rc, _, err = bb(command, run_dir, "--out", notes, *extra, "--force")
    assert rc == 0, err
    assert notes.read_bytes() != b"my notes"


# -- train ------------------------------------------------------------------------------

def _fake_learner(monkeypatch, fail: bool, evaluated: bool = True):
    """The learner replaced by one that writes what a training writes, fast; ``fail``:
    stopped by Ctrl-C, after its first evaluation or (``evaluated`` False) before."""
    from baitball.learning import train as tr

    def learn(team_kwargs, session, meta, steps, seed, every, hp, *rest):
        (session.out / "tb" / "sb3_1").mkdir(parents=True)
        (session.out / "tb" / "sb3_1" / "events.new").write_text("new logs")
        (session.out / "policy.pt").write_bytes(b"new policy")
        if evaluated:
            session.rows.append({"steps": steps})
        if fail:
            raise KeyboardInterrupt  # stopped half way through

    monkeypatch.setattr(tr, "_train_sb3", learn)


@pytest.fixture
def old_training(tmp_path):
    from baitball.storage import write_marker
    d = tmp_path / "train"
    (d / "tb" / "sb3_1").mkdir(parents=True)
    (d / "tb" / "sb3_1" / "events.old").write_text("old logs")
    (d / "train.json").write_text('{"task": "evade"}')
    (d / "policy.pt").write_bytes(b"old policy")
    with DirLock(d, "train"):
        write_marker(d, "train")
    return d, tree(d)


@pytest.mark.slow
def test_a_killed_training_leaves_the_previous_one_whole(old_training, monkeypatch):
    # stopped before it had evaluated anything: nothing of it is worth keeping
    from baitball.learning.train import train
    d, before = old_training
    _fake_learner(monkeypatch, fail=True, evaluated=False)
    with pytest.raises(KeyboardInterrupt):
        train("hunt", d, steps=64, episodes=2, eval_episodes=1)
    assert tree(d) == before
    assert sorted(p.name for p in d.parent.iterdir()) == ["train"]


@pytest.mark.slow
def test_a_training_stopped_after_an_evaluation_is_kept_whole_to_resume(old_training,
                                                                       monkeypatch):
    # Ctrl-C after an evaluation: the training as it stood replaces the old one whole
    # (no old logs beside the new), and says where it stopped, for --resume
    from baitball.learning.train import train
    d, before = old_training
    _fake_learner(monkeypatch, fail=True)
    with pytest.raises(KeyboardInterrupt, match="interrupted at 64 steps"):
        train("hunt", d, steps=64, episodes=2, eval_episodes=1)
    meta = json.loads((d / "train.json").read_text())
    assert meta["task"] == "hunt" and meta["interrupted"] == 64
    assert (d / "policy.pt").read_bytes() == b"new policy"
    assert not (d / "tb" / "sb3_1" / "events.old").exists()
    assert sorted(p.name for p in d.parent.iterdir()) == ["train"]


@pytest.mark.slow
def test_a_retrain_keeps_no_old_logs_beside_the_new(old_training, monkeypatch):
    from baitball.learning.train import train
    d, _ = old_training
    _fake_learner(monkeypatch, fail=False)
    train("hunt", d, steps=64, episodes=2, eval_episodes=1)
    assert not (d / "tb" / "sb3_1" / "events.old").exists()
    assert (d / "tb" / "sb3_1" / "events.new").read_text() == "new logs"
    assert json.loads((d / "train.json").read_text())["task"] == "hunt"
    assert (d / "policy.pt").read_bytes() == b"new policy"
    assert json.loads((d / MARKER).read_text())["command"] == "train"
    assert sorted(p.name for p in d.parent.iterdir()) == ["train"]


def test_a_killed_holders_stage_is_removed_and_no_one_elses(tmp_path):
    """A holder killed right after making its staging directory: the next holder removes
    it, since the lock file named it before it existed, and keeps the look-alikes."""
    target = tmp_path / "run"
    ready = tmp_path / "ready"
    theirs = [tmp_path / ".run.stage-12345678", tmp_path / ".run.old-abcdef12"]
    for p in theirs:
        p.mkdir()
    code = (f"import os, sys, time\nfrom baitball.storage import DirLock, staged_dir\n"
            f"with DirLock({str(target)!r}, 'run'), staged_dir({str(target)!r}) as d:\n"
            f"    (d / 'half').write_text('x')\n    open({str(ready)!r}, 'w').close()\n"
            f"    time.sleep(60)\n")
    p = subprocess.Popen([sys.executable, "-c", code])
    deadline = time.time() + 60
    while not ready.exists() and time.time() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGKILL)
    p.wait(timeout=30)
    assert len([x for x in tmp_path.iterdir() if x.name.startswith(".run.stage-")]) == 2
    with DirLock(target, "run"):
        assert sorted(x.name for x in tmp_path.iterdir()) == sorted(
            [".run.lock", "ready"] + [x.name for x in theirs])


@pytest.mark.slow
def test_evaluate_refuses_a_file_it_did_not_write(tmp_path):
    import torch

    from baitball.envs.observations import ObsSpec
    from baitball.learning.policy import Policy, mlp, policy_meta
    torch.manual_seed(0)
    spec = ObsSpec()
    meta = {**policy_meta("evade", "prey", spec), "obs_dim": spec.dim, "hidden": [8, 8],
            "activation": "tanh", "squash": "clip"}
    Policy(mlp(spec.dim, [8, 8], 2), meta).save(tmp_path / "p.pt")
    notes = tmp_path / "notes.json"
    notes.write_text('{"mine": true}')
    argv = ["evaluate", tmp_path / "p.pt", "--episodes", "1", "--out", notes, "--set",
            "sim.mode=point-mass", "--set", "sim.t_max=2", "--set", "prey.count=4",
            "--set", "predators.count=2"]
    refused(bb(*argv), 2, f"--out {notes}", "--force")
    assert notes.read_text() == '{"mine": true}'
    rc, _, err = bb(*argv, "--force")
    assert rc == 0, err
    assert json.loads(notes.read_text())["policy"] == str(tmp_path / "p.pt")
    rc, _, err = bb(*argv)        # now its own file: replaced without --force
    assert rc == 0, err


def test_bench_refuses_a_json_file_it_did_not_write(tmp_path):
    mine = tmp_path / "notes.json"
    mine.write_text('{"mine": true}\n')
    refused(bb("bench", "--quick", "--no-peers", "--json", mine), 2, "--force")
    assert mine.read_text() == '{"mine": true}\n'
