"""The progress bar: rate and ETA from this session's runs, silent off a terminal."""

import io

from baitball.sweep.progress import Progress, format_duration


class Clock:
    def __init__(self):
        self.t = 0.0

    def __call__(self):
        return self.t


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_format_duration():
    assert format_duration(0) == "0:00"
    assert format_duration(59.6) == "1:00"
    assert format_duration(3725) == "1:02:05"
    assert format_duration(float("nan")) == "--:--"


def test_eta_counts_only_this_sessions_runs():
    clock = Clock()
    bar = Progress(100, done=20, stream=Tty(), clock=clock, min_interval=0)
    assert bar.eta() != bar.eta()  # NaN before the first new run
    clock.t = 10.0
    bar.update(20)  # 20 new runs in 10 s: 2 run/s, 60 left -> 30 s
    assert bar.eta() == 30.0
    line = bar.line()
    assert "40/100" in line and " 40%" in line and "2.0 run/s" in line and "ETA 0:30" in line
    assert line.count("#") == int(0.4 * bar.width)


def test_draws_on_a_terminal_and_ends_the_line():
    clock, tty = Clock(), Tty()
    bar = Progress(3, stream=tty, clock=clock, min_interval=0)
    for _ in range(3):
        clock.t += 1
        bar.update()
    bar.close()
    out = tty.getvalue()
    assert out.count("\r") == 4 and out.endswith("\n") and "3/3" in out and "in 0:03" in out


def test_silent_off_a_terminal_or_when_disabled():
    for stream, enabled in ((io.StringIO(), None), (Tty(), False)):
        bar = Progress(5, stream=stream, enabled=enabled)
        bar.draw()
        bar.update(5)
        bar.close()
        assert stream.getvalue() == ""
