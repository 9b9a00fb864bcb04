"""The progress bar: silent unless on a terminal, after its delay, and not with quiet."""

import io

from baitball.progress import Progress, progress_bar


class Tty(io.StringIO):
    def isatty(self):
        return True


class Clock:
    def __init__(self):
        self.now = 100.0

    def __call__(self):
        return self.now


def test_silent_when_not_a_terminal():
    out = io.StringIO()
    with progress_bar("run", stream=out, delay=0.0) as bar:
        bar(0.5)
        bar(1.0)
    assert out.getvalue() == ""


def test_silent_with_quiet_even_on_a_terminal():
    out = Tty()
    with progress_bar("run", quiet=True, stream=out, delay=0.0) as bar:
        bar(0.5)
    assert out.getvalue() == ""


def test_nothing_before_the_delay_then_a_bar_in_place():
    out, clock = Tty(), Clock()
    bar = progress_bar("run", stream=out, delay=1.0, clock=clock, width=10)
    bar(0.3)
    clock.now += 0.5
    bar(0.4)
    assert out.getvalue() == ""           # a task shorter than the delay prints nothing
    clock.now += 0.6
    bar(0.5)
    assert out.getvalue() == "\rrun [#####-----]  50%  1.1 s"
    clock.now += 0.05
    bar(0.51)                              # same cells, too soon: not redrawn
    assert out.getvalue().count("\r") == 1
    bar(0.7)                               # two more cells: redrawn
    assert out.getvalue().rsplit("\r", 1)[1].startswith("run [#######---]  70%")
    bar.close()
    assert out.getvalue().endswith("\n")
    before = out.getvalue()
    bar(0.9)                               # closed: silent
    bar.close()
    assert out.getvalue() == before


def test_a_short_task_closes_without_a_stray_newline():
    out, clock = Tty(), Clock()
    with Progress("x", stream=out, delay=1.0, clock=clock) as bar:
        bar(1.0)
    assert out.getvalue() == ""


def test_fraction_is_clipped():
    out, clock = Tty(), Clock()
    bar = Progress("x", stream=out, delay=0.0, clock=clock, width=4)
    bar(7.0)
    assert "[####] 100%" in out.getvalue()
    bar(-1.0)
    assert bar.fraction == 0.0


def test_delay_from_the_environment(monkeypatch):
    monkeypatch.setenv("BAITBALL_PROGRESS_DELAY", "0")
    assert Progress("x").delay == 0.0
    monkeypatch.setenv("BAITBALL_PROGRESS_DELAY", "soon")
    assert Progress("x").delay == 1.0
