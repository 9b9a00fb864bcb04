"""Episode seeds: one rule for the command line, the API, the sweeps and the environments.

A seed is any non-negative integer, as :class:`numpy.random.SeedSequence` takes it: a
Python ``int`` (of any size) or a numpy integer. Everything else is refused with a
:class:`~baitball.errors.ConfigError` (a ``ValueError``) rather than converted: a
boolean, a float (``1.5`` would run episode 1, ``1.0`` looks like a measurement), a
string, None, a negative number.
"""

from __future__ import annotations

from typing import Any, Iterable

import numpy as np

from .errors import ConfigError, short

__all__ = ["check_seed", "check_seeds", "parse_seed", "MAX_SEED_DIGITS"]

#: Most decimal digits of a seed written as text (2^128 has 39; Python reads at most 4300)
MAX_SEED_DIGITS = 100


def check_seed(seed: Any, where: str = "seed") -> int:
    """``seed`` as a Python int, or :class:`ConfigError` naming ``where``."""
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise ConfigError(f"{where}: must be a non-negative integer, got "
                          f"{short(seed)} ({type(seed).__name__})")
    seed = int(seed)
    if seed < 0:
        raise ConfigError(f"{where}: must be a non-negative integer (>= 0), got {short(seed)}")
    return seed


def check_seeds(seeds: Any, where: str = "seeds") -> list[int]:
    """One seed (a scalar) or an iterable of seeds, as a list of ints."""
    if isinstance(seeds, (int, np.integer, bool, np.bool_)):
        return [check_seed(seeds, where)]
    if isinstance(seeds, (str, bytes, dict, set, frozenset)) or not isinstance(seeds, Iterable):
        raise ConfigError(f"{where}: expected a seed or a sequence of seeds, got "
                          f"{type(seeds).__name__}")
    if isinstance(seeds, np.ndarray) and seeds.ndim != 1:
        raise ConfigError(f"{where}: expected a one-dimensional sequence of seeds")
    return [check_seed(s, f"{where}[{i}]") for i, s in enumerate(seeds)]


def parse_seed(text: str, where: str = "--seed") -> int:
    """A seed written as decimal digits (``--seed 7``)."""
    t = text.strip()
    if not t.isdigit() or not t.isascii():
        if t.startswith("-") and t[1:].isdigit():
            raise ConfigError(f"{where}: must be a non-negative integer (>= 0), got "
                              f"{short(t)}")
        raise ConfigError(f"{where}: must be a non-negative integer, got {short(text)}")
    if len(t) > MAX_SEED_DIGITS:
        raise ConfigError(f"{where}: a seed of {len(t):,} digits, more than "
                          f"{MAX_SEED_DIGITS} (got {short(t)})")
    return int(t)
