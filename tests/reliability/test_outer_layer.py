"""Every command's outer layer: OS errors, broken pipes and interrupts as one line and
the right exit status (2 bad input, 1 failure, 130 interrupted), never a traceback."""

from __future__ import annotations

import errno
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from baitball import cli

SHORT = ["--set", "sim.mode=point-mass", "--set", "sim.t_max=5", "--set", "prey.count=4",
         "--no-plots", "--quiet"]


def _tree(root):
    return {str(p.relative_to(root)): (p.read_bytes() if p.is_file() else None)
            for p in sorted(root.rglob("*"))}


def one_line(capsys, code, rc, *needles):
    out, err = capsys.readouterr()
    assert code == rc, err
    assert "Traceback" not in out + err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("baitball"), err
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


@pytest.fixture
def old_run(tmp_path, capsys):
    out = tmp_path / "old"
    assert cli.main(["run", *SHORT, "--seed", "1", "--out", str(out)]) == 0
    capsys.readouterr()
    return out, _tree(out)


def _failing_write(monkeypatch, name, err):
    real = pathlib.Path.write_bytes

    def write_bytes(self, data):
        if self.name == name:
            raise OSError(err, os.strerror(err), str(self))
        return real(self, data)

    monkeypatch.setattr(pathlib.Path, "write_bytes", write_bytes)


@pytest.mark.parametrize("err, rc", [(errno.ENOSPC, 1), (errno.EDQUOT, 1), (errno.EIO, 1),
                                     (errno.EROFS, 2), (errno.EACCES, 2)])
def test_an_os_error_mid_write_is_one_line_and_the_old_run_stays(old_run, monkeypatch, capsys,
                                                                 err, rc):
    out, before = old_run
    _failing_write(monkeypatch, "trajectory.npz", err)
    code = cli.main(["run", *SHORT, "--seed", "2", "--out", str(out)])
    one_line(capsys, code, rc, os.strerror(err), "trajectory.npz")
    assert _tree(out) == before
    assert sorted(p.name for p in out.parent.iterdir()) == ["old"]  # no stage, no lock


def test_a_dangling_symlink_as_out_is_refused(tmp_path, capsys):
    link = tmp_path / "link"
    link.symlink_to(tmp_path / "nowhere")
    one_line(capsys, cli.main(["run", *SHORT, "--out", str(link)]), 2, "dangling symbolic link")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["link"]


def test_a_symlink_to_a_run_directory_writes_the_directory(old_run, capsys):
    out, _ = old_run
    link = out.parent / "latest"
    link.symlink_to(out)
    assert cli.main(["run", *SHORT, "--seed", "3", "--out", str(link)]) == 0
    assert link.is_symlink() and '"seed": 3' in (out / "summary.json").read_text()


def test_a_name_too_long_is_refused(tmp_path, capsys):
    code = cli.main(["run", *SHORT, "--out", str(tmp_path / ("x" * 300))])
    one_line(capsys, code, 2, "too long")


def test_a_directory_of_the_users_is_not_replaced(tmp_path, capsys):
    d = tmp_path / "mine"
    d.mkdir()
    (d / "notes.txt").write_text("keep me")
    one_line(capsys, cli.main(["run", *SHORT, "--out", str(d)]), 2, "'notes.txt'")
    assert (d / "notes.txt").read_text() == "keep me"
    one_line(capsys, cli.main(["run", *SHORT, "--out", "."]), 2, "name a directory")


def test_a_device_is_never_replaced(tmp_path, capsys):
    one_line(capsys, cli.main(["bench", "--quick", "--json", "/dev/null"]), 2,
             "not a regular file")
    assert pathlib.Path("/dev/null").is_char_device()


def test_an_unexpected_error_is_one_line_unless_debugging(monkeypatch, capsys):
    import baitball.commands.sweep as sweep_cmd

    def boom(args):
        raise TypeError("a bug")

    monkeypatch.setattr(sweep_cmd, "main", boom)
    code = cli.main(["sweep", "x.yaml"])
    one_line(capsys, code, 1, "internal error: TypeError: a bug", "BAITBALL_DEBUG=1")
    monkeypatch.setenv("BAITBALL_DEBUG", "1")
    with pytest.raises(TypeError):
        cli.main(["sweep", "x.yaml"])


def test_library_warnings_do_not_break_the_one_line(monkeypatch, capsys):
    import warnings

    import baitball.commands.sweep as sweep_cmd

    def warns(args):
        warnings.warn("overflow encountered", RuntimeWarning)
        raise sweep_cmd.UsageError("the one line")

    monkeypatch.setattr(sweep_cmd, "main", warns)
    one_line(capsys, cli.main(["sweep", "x.yaml"]), 2, "the one line")


# -- across processes ---------------------------------------------------------------------

def _interruptible():
    # A command started from a background job of a non-interactive shell inherits SIGINT
    # ignored, and Python then never raises KeyboardInterrupt: these tests send Ctrl-C
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _bb(*args, **kw):
    return subprocess.Popen([sys.executable, "-m", "baitball.cli", *map(str, args)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_interruptible, **kw)


def _into_closed_pipe(argv):
    r, w = os.pipe()
    os.close(r)  # the reader is gone before the first byte: `| head -0`
    try:
        return subprocess.run([sys.executable, "-m", "baitball.cli", *argv], stdout=w,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(w)


def test_output_into_a_closed_pipe_is_one_line(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("seeds: 3\n")
    p = _into_closed_pipe(["sweep", str(spec), "--dry-run"])
    assert p.returncode == 1, p.stderr
    assert "Traceback" not in p.stderr and "Exception ignored" not in p.stderr
    assert p.stderr.splitlines() == ["baitball sweep: error: output closed before the end "
                                     "(broken pipe)"]


@pytest.mark.parametrize("argv", [["--help"], ["run", "--help"]])
def test_help_into_a_closed_pipe_says_nothing(argv):
    # argparse drops the help of a closed stdout by itself: nothing to report
    p = _into_closed_pipe(argv)
    assert p.returncode == 0 and p.stderr == ""


def test_ctrl_c_is_one_line_status_130_and_the_old_run_stays(old_run):
    out, before = old_run
    # a pod that barely moves never ends the hunt: the run lasts its whole t_max (seconds)
    p = _bb("run", "--set", "sim.mode=point-mass", "--set", "sim.t_max=2000", "--set",
            "predators.v_max=0.01", "--no-plots", "--quiet", "--out", out)
    lock = out.parent / ".old.lock"
    deadline = time.time() + 60
    while not lock.exists() and time.time() < deadline:
        time.sleep(0.05)
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    assert err.splitlines() == ["baitball run: interrupted"]
    assert _tree(out) == before
    assert sorted(x.name for x in out.parent.iterdir()) == ["old"]


# -- names of any bytes, printed safely -----------------------------------------------------

@pytest.mark.parametrize("name,env,shown", [
    (b"bad\xffname", {}, b"bad\\udcffname"),  # not UTF-8: Linux takes any bytes
    ("clear\x1b[2Jscreen".encode(), {}, b"clear\\x1b[2Jscreen"),
    ("caf\u00e9".encode(), {"PYTHONIOENCODING": "ascii"}, b"caf\\xe9"),
], ids=["non-utf8", "escape-sequence", "ascii-locale"])
def test_an_output_name_of_any_bytes_is_written_and_printed_escaped(tmp_path, name, env,
                                                                     shown):
    p = subprocess.run([sys.executable, "-m", "baitball.cli", "run", *SHORT, "--out",
                        os.fsdecode(name)], cwd=tmp_path, capture_output=True,
                       env={**os.environ, **env}, timeout=300)
    assert p.returncode == 0 and p.stderr == b"", p.stderr
    assert os.path.isdir(tmp_path / os.fsdecode(name))  # the very name asked for
    assert p.stdout.endswith(b"-> " + shown + b"\n"), p.stdout  # no raw escape, no error
    assert b"\x1b" not in p.stdout
