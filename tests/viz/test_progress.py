"""The fraction bar of runs and renders: silent unless on a terminal, after its delay,
and not with quiet."""

import io

from baitball.progress import progress_bar


class Tty(io.StringIO):
    def isatty(self):
        return True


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


def test_a_bar_in_place_that_ends_its_line():
    out = Tty()
    bar = progress_bar("run", stream=out, delay=0.0)
    bar(0.5)
    bar.close()
    text = out.getvalue()
    assert text.startswith("\rrun [") and text.endswith("\n") and text.count("\n") == 1
    last = text.rsplit("\r", 1)[1]
    assert last.startswith("run [" + "#" * 15 + "-" * 15 + "]  50%")
    bar(0.9)                               # closed: silent
    bar.close()
    assert out.getvalue() == text


def test_a_task_shorter_than_the_delay_prints_nothing():
    out = Tty()
    with progress_bar("x", stream=out, delay=60.0) as bar:
        bar(0.3)
        bar(1.0)
    assert out.getvalue() == ""


def test_fraction_is_clipped():
    out = Tty()
    with progress_bar("x", stream=out, delay=0.0) as bar:
        bar(7.0)
        assert bar.n == 1.0
        bar(-1.0)
        assert bar.n == 0.0
        bar(7.0)
    assert out.getvalue().rsplit("\r", 1)[1].startswith("x [" + "#" * 30 + "] 100%")


def test_delay_from_the_environment(monkeypatch):
    monkeypatch.setenv("BAITBALL_PROGRESS_DELAY", "0")
    assert progress_bar("x", stream=Tty()).delay == 0.0
    monkeypatch.setenv("BAITBALL_PROGRESS_DELAY", "soon")
    assert progress_bar("x", stream=Tty()).delay == 1.0
    monkeypatch.delenv("BAITBALL_PROGRESS_DELAY")
    assert progress_bar("x", stream=Tty()).delay == 1.0
