"""The school's radius and the clearance of one team from another (models/spacing.py),
against closed forms."""

from __future__ import annotations

import math

import numpy as np
import pytest

from baitball.models.spacing import clearance, school_radius


def test_school_radius_holds_n_prey_packed_hexagonally():
    # a disc of radius R holds n cells of sqrt(3) r^2 / 2: pi R^2 = n sqrt(3) r^2 / 2
    for n, r in ((1, 1.0), (16, 1.0), (48, 0.8), (100, 1.5)):
        R = school_radius(n, r)
        assert math.pi * R * R == pytest.approx(n * math.sqrt(3) * r * r / 2)
    assert school_radius(16, 1.0) == pytest.approx(2.1, abs=0.01)   # MODEL.md §5.5
    assert school_radius(0, 1.0) == 0.0


def test_clearance_pushes_away_from_those_within_r_sep_only():
    xs = np.array([[1.0, 0.0], [0.0, -0.5], [5.0, 5.0]])
    sx, sy = clearance(0.0, 0.0, xs, 0.8)
    # only the second, 0.5 away below: pushed up by 0.8 - 0.5
    assert (sx, sy) == pytest.approx((0.0, 0.3))
    assert clearance(0.0, 0.0, xs[[2]], 0.8) == (0.0, 0.0)
    assert clearance(0.0, 0.0, np.empty((0, 2)), 0.8) == (0.0, 0.0)


def test_clearance_of_a_coincident_agent_is_full_strength_never_nan():
    sx, sy = clearance(1.0, 1.0, np.array([[1.0, 1.0]]), 0.8)
    assert math.hypot(sx, sy) == pytest.approx(0.8) and np.isfinite([sx, sy]).all()
