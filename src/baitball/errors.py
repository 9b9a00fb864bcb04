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

__all__ = ["ConfigError", "UsageError", "BudgetError", "SweepError", "StoreError",
           "RunDataError", "RunError", "NonFiniteError", "BusyError"]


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
