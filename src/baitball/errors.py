"""The package's exceptions, one module that imports nothing from the package.

Each is an expected, user-facing failure worded as one line; the command line prints
it after ``baitball COMMAND: error:`` and exits with status 2 (see :mod:`baitball.cli`).
The classes are also importable from the modules that raise them (``baitball.config``,
``baitball.cli``, ``baitball.sweep.backends``, ``baitball.sweep.store``,
``baitball.viz.rundata``).
"""

from __future__ import annotations

__all__ = ["ConfigError", "UsageError", "SweepError", "StoreError", "RunDataError"]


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
