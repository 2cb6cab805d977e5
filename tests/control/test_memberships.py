"""Yaw memberships (MODEL.md section 5.3): breakpoints and coverage of the whole yaw circle."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_control.memberships import normalized_yaw_memberships, yaw_memberships, yaw_memberships_deg


def test_sum_positive_on_dense_sweep():
    for deg in np.linspace(-360.0, 360.0, 200_001):
        mu = yaw_memberships_deg(float(deg))
        assert sum(mu) > 0.0, deg
        assert all(0.0 <= m <= 1.0 for m in mu)


@pytest.mark.parametrize("deg, rule, value", [
    (1.0, 1, 0.0), (90.0, 1, 1.0), (179.0, 1, 0.0), (45.5, 1, 0.5),
    (-89.0, 2, 0.0), (0.0, 2, 1.0), (89.0, 2, 0.0), (-44.5, 2, 0.5),
    (-179.0, 3, 0.0), (-90.0, 3, 1.0), (-1.0, 3, 0.0), (-134.5, 3, 0.5),
    (91.0, 0, 0.0), (-91.0, 0, 0.0), (180.0, 0, 1.0), (-180.0, 0, 1.0), (135.5, 0, 0.5), (250.0, 0, 1.0),
])
def test_breakpoints(deg, rule, value):
    assert math.isclose(yaw_memberships_deg(deg)[rule], value, abs_tol=1e-12)


def test_only_adjacent_rules_overlap():
    for deg in np.linspace(-180.0, 180.0, 7201):
        active = np.flatnonzero(np.array(yaw_memberships_deg(float(deg))) > 0)
        assert len(active) <= 2
        if len(active) == 2:
            assert (active[1] - active[0]) in (1, 3)  # neighbours on the circle (1-2, 2-3, 3-4, 4-1)


def test_radians_and_normalisation():
    np.testing.assert_allclose(yaw_memberships(math.pi / 2), [0, 1, 0, 0], atol=1e-12)
    mu = normalized_yaw_memberships(math.radians(45.0))
    assert math.isclose(mu.sum(), 1.0, rel_tol=1e-15)
    np.testing.assert_allclose(mu, [0, 0.5, 0.5, 0], atol=1e-12)  # 44/89 each before normalising
