"""What a vehicle senses (MODEL.md §4.6, §5.2): the radii, with their edges."""

from __future__ import annotations

from numba import njit


@njit(cache=True)
def sees(d, r_sense):
    """A predator sees a prey at distance ``d`` within ``predators.r_sense`` (edge in)."""
    return d <= r_sense


@njit(cache=True)
def detects(d, r_d):
    """A prey detects a predator at distance ``d`` strictly within ``prey.r_d``."""
    return d < r_d
