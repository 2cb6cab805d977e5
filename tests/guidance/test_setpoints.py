"""Regulation schedule and initial state (MODEL.md section 3)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_guidance import paper_initial_state, regulation_setpoints

ETA1 = np.array([2.0, -2.0, 1.0, 0.0, 0.0, math.pi])
ETA2 = np.array([1.2, -1.2, 2.0, 0.0, 0.0, math.pi])
ETA3 = np.array([0.6, 0.8, 3.0, 0.0, 0.0, 110.0 * math.pi / 180.0])


def test_paper_initial_state() -> None:
    x0 = paper_initial_state()
    assert x0.shape == (12,)
    np.testing.assert_array_equal(x0, [2.5, -2.5, 0, 0, 0, math.pi, 0, 0, 0, 0, 0, 0])


@pytest.fixture(scope="module")
def reg() -> object:
    return regulation_setpoints()


@pytest.mark.parametrize(
    "t, expected",
    [
        (0.0, ETA1),
        (125.0 / 4, ETA1),  # end of the stated eta1 interval
        (40.0, ETA1),  # (tf/4, tf/3]: the code keeps eta1
        (41.665, ETA1),  # last step <= tf/3 = 41.6667
        (41.670, ETA2),  # first step > tf/3
        (83.330, ETA2),  # last step <= 2 tf/3 = 83.3333
        (83.335, ETA3),
        (125.0, ETA3),
    ],
)
def test_schedule_values_at_the_boundaries(reg: object, t: float, expected: np.ndarray) -> None:
    eta, nu = reg.at_time(t)
    np.testing.assert_allclose(eta, expected, atol=1e-15)
    np.testing.assert_array_equal(nu, 0.0)


def test_sample_count_and_switch_counts(reg: object) -> None:
    assert len(reg) == 25_001
    # 0 .. 41.665 s: 8334 steps of eta1; 41.670 .. 83.330 s: 8333 of eta2; the rest eta3
    assert np.sum(np.all(reg.eta == ETA1, axis=1)) == 8334
    assert np.sum(np.all(reg.eta == ETA2, axis=1)) == 8333
    assert np.sum(np.isclose(reg.eta[:, 5], ETA3[5], atol=1e-15)) == 25_001 - 8334 - 8333
    assert np.all(reg.nu_dot == 0.0)


def test_boundaries_on_the_grid_are_closed_on_the_right() -> None:
    """tf = 3, dt = 0.5: t = tf/3 = 1 still has eta1, t = 2 tf/3 = 2 still eta2."""
    ref = regulation_setpoints(dt=0.5, tf=3.0)
    expected = [ETA1, ETA1, ETA1, ETA2, ETA2, ETA3, ETA3]  # t = 0, 0.5, ..., 3
    np.testing.assert_allclose(ref.eta, np.array(expected), atol=1e-15)


def test_custom_setpoints_are_wrapped() -> None:
    ref = regulation_setpoints(dt=0.5, tf=3.0, eta3=[0, 0, 0, 0, 0, math.radians(270.0)])
    assert ref.eta[-1, 5] == pytest.approx(-math.pi / 2, abs=1e-12)
    with pytest.raises(ValueError):
        regulation_setpoints(eta1=[1.0, 2.0])
