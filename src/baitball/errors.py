"""The package's exceptions, one module that imports nothing from the package.

Each is an expected, user-facing failure worded as one line; the command line prints
it after ``baitball COMMAND: error:`` and exits with status 2 for bad input
(:class:`ConfigError`, :class:`UsageError` and its subclasses, :class:`StoreError`,
:class:`RunDataError`), 1 for a failure (:class:`RunError`, :class:`BusyError`,
:class:`SweepError`); see :mod:`baitball.cli`.
The classes are also importable from the modules that raise them (``baitball.config``,
``baitball.cli``, ``baitball.sweep.backends``, ``baitball.sweep.store``,
``baitball.viz.rundata``).
"""

from __future__ import annotations

import reprlib

__all__ = ["ConfigError", "UsageError", "BudgetError", "SweepError", "StoreError",
           "RunDataError", "RunError", "NonFiniteError", "BusyError", "short", "shown", "printable"]

#: Most characters of a user's value quoted in an error line
SHORT = 40


class ConfigError(ValueError):
    """A configuration problem, worded as one line naming the field or file."""


class UsageError(Exception):
    """A problem with the user's input, reported as one line."""


class SweepError(Exception):
    """A sweep that cannot go on, worded as one line (the table stays valid)."""


class StoreError(Exception):
    """A sweep directory that cannot be used as it is, worded as one line."""


class RunDataError(ValueError):
    """A run directory that cannot be read; the message is one line naming the file."""


class BudgetError(UsageError):
    """Work refused up front as beyond its budget; the line names the budget's option."""


class RunError(Exception):
    """A run that started and could not finish, worded as one line (nothing written)."""


class NonFiniteError(RunError, ArithmeticError):
    """A state value became NaN or infinite: the line names the quantity, agent and time."""


class BusyError(Exception):
    """A directory another live process is writing; the line names the holder."""


class _Short(reprlib.Repr):
    """reprlib with every leaf bounded: an integer of thousands of digits is named by its
    length (``repr`` of it raises past Python's 4300-digit limit, and would fill the
    line), a long string by its prefix."""

    def __init__(self, limit: int):
        super().__init__()
        self.maxlevel, self.maxlist, self.maxtuple, self.maxdict = 2, 4, 4, 4
        self.maxset = self.maxfrozenset = self.maxdeque = self.maxarray = 4
        self.maxstring = self.maxother = self.maxlong = limit

    def repr_int(self, x, level):
        digits = x.bit_length() * 0.30103
        if digits > self.maxlong:
            return f"{'-' if x < 0 else ''}<an integer of about {digits:.0f} digits>"
        return super().repr_int(x, level)

    def repr_str(self, x, level):
        return super().repr_str(x[:self.maxstring + 8], level)

    def repr_bytes(self, x, level):
        return repr(x[:self.maxstring]) + ("..." if len(x) > self.maxstring else "")


def short(value, limit: int = SHORT) -> str:
    """A short, printable representation of a user's ``value`` for an error line.

    At most about ``limit`` characters of any one string or number, at most a few items
    of a container, control and invisible characters escaped: a bad value of megabytes
    (a YAML alias bomb, a 2 MB string, a 5,000-digit integer) is never echoed whole,
    and a terminal is never sent the value's escape sequences.
    """
    try:
        text = _Short(limit).repr(value)
    except Exception:  # noqa: BLE001 - a hostile __repr__: name the type only
        text = f"<{type(value).__name__}>"
    return printable(text[:4 * limit + 20])


def printable(text: str) -> str:
    """``text`` with control, format and separator characters (ESC, CR, U+2028, bidi
    overrides) written as escapes, so that printing it cannot move the cursor, clear
    the screen or reorder the line."""
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() or c == " " else
                   c.encode("unicode_escape").decode("ascii") for c in text)


def shown(name: str, limit: int = 64) -> str:
    """A name the user wrote (a key, an option's word) as it is when short and
    printable, else as :func:`short` quotes it."""
    if isinstance(name, str) and len(name) <= limit and name.isprintable():
        return name
    return short(name)


def directory_problem(path, kind: str = "a run directory") -> str | None:
    """Why ``path`` is not a directory to read from, as the one line a command prints
    (None when it is one): it does not exist, or it is something else than ``kind``."""
    import os
    if os.path.isdir(path):
        return None
    if not os.path.lexists(path):
        return f"{path}: no such directory"
    return f"{path}: not {kind}"
