"""The sweep's bar: rate and ETA from this session's runs, silent off a terminal."""

import io

from tqdm import tqdm

from baitball.progress import count_bar


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_eta_counts_only_this_sessions_runs():
    tty = Tty()
    bar = count_bar("sweep", 100, done=20, stream=tty)
    assert tty.getvalue().startswith("\rsweep 20/100 [")
    bar.update(20)
    # as drawn after 10 s: 20 new runs, 2 run/s, 60 left -> 30 s
    line = tqdm.format_meter(**{**bar.format_dict, "elapsed": 10.0})
    bar.close()
    assert line.startswith("sweep 40/100 [") and " 40%" in line
    assert "2.00 run/s" in line and "ETA 00:30" in line
    assert line.count("#") == int(0.4 * 28) and line.count(".") >= 28 - int(0.4 * 28)


def test_draws_at_once_on_a_terminal_and_ends_the_line():
    tty = Tty()
    with count_bar("sweep", 3, stream=tty) as bar:
        assert tty.getvalue().startswith("\rsweep 0/3 [")
        for _ in range(3):
            bar.update()
    out = tty.getvalue()
    assert out.endswith("\n") and out.count("\n") == 1
    assert "sweep 3/3" in out and "100%" in out and "run/s" in out


def test_silent_off_a_terminal_or_when_quiet():
    for stream, quiet in ((io.StringIO(), False), (Tty(), True)):
        with count_bar("sweep", 5, stream=stream, quiet=quiet) as bar:
            bar.update(5)
        assert stream.getvalue() == ""
