"""The authors' waypoint generator (MODEL.md section 3): splines of s, grid lookup, stepping order."""
from __future__ import annotations

import numpy as np
import pytest

from auv_guidance import waypoint_trajectory
from auv_guidance.waypoint_trajectory import (
    arc_length_splines,
    grid_size,
    horizontal_chord_lengths,
    nearest_grid_index,
)

LINE = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.5], [2.0, 0.0, 1.0]])  # along +x, s = x, z = s / 2


def test_s_is_cumulative_horizontal_chord_length() -> None:
    wp = np.array([[0.0, 0.0, 0.0], [3.0, 4.0, 7.0], [3.0, 5.0, -2.0]])
    np.testing.assert_allclose(horizontal_chord_lengths(wp), [0.0, 5.0, 6.0])  # z does not count


def test_splines_are_not_a_knot() -> None:
    """Not-a-knot: the first two and the last two cubic pieces are one cubic (third derivative
    continuous across the second and the second-to-last knots), unlike a natural spline."""
    wp = np.array([[0, 0, 0], [1.0, 0.7, 0.2], [2.2, 0.1, 0.5], [3.0, 1.5, 0.4], [4.1, 1.0, 1.0], [5.0, 2.0, 1.2]])
    sp = arc_length_splines(wp, 1.0)
    eps = 1e-9
    for knot in (sp.s_knots[1], sp.s_knots[-2]):
        np.testing.assert_allclose(sp.position(knot - eps, 3), sp.position(knot + eps, 3), rtol=1e-6, atol=1e-9)
    # and it interpolates the waypoints
    np.testing.assert_allclose(sp.position(sp.s_knots), wp, atol=1e-12)


def test_grid_stops_at_or_before_the_path_end() -> None:
    assert grid_size(2.0, 0.001) == 2001
    assert grid_size(15.30733729, 0.001) == 15308  # last grid point 15.307 <= L


def test_nearest_grid_index_rounds_and_breaks_ties_low() -> None:
    idx = nearest_grid_index(np.array([0.0, 0.0004, 0.0006, 0.0005, 0.0123, 5.0, -1.0]), 0.001, 100)
    np.testing.assert_array_equal(idx, [0, 0, 1, 0, 12, 99, 0])  # 0.0005 is an exact tie -> lower


def test_stepping_looks_up_then_advances_and_first_sample_repeats_second() -> None:
    """Straight line, v = 0.3 m/s, dt = 0.01 s: each step advances s_check by 3 grid points.
    Sample k >= 1 is at s = 0.003 (k - 1) (lookup before advance); sample 0 repeats sample 1."""
    ref = waypoint_trajectory(LINE, 0.3, dt=0.01, tf=2.0)
    k = np.arange(1, len(ref))
    np.testing.assert_allclose(ref.eta[1:, 0], 0.003 * (k - 1), atol=1e-12)
    np.testing.assert_array_equal(ref.eta[0], ref.eta[1])
    np.testing.assert_array_equal(ref.nu[0], ref.nu[1])
    np.testing.assert_allclose(ref.eta[:, 2], ref.eta[:, 0] / 2.0, atol=1e-12)  # z(s) is linear
    np.testing.assert_allclose(ref.eta[:, 5], 0.0, atol=1e-12)  # tangent along +x


def test_advance_first_moves_one_step_earlier() -> None:
    ref = waypoint_trajectory(LINE, 0.3, dt=0.01, tf=2.0, advance_first=True)
    k = np.arange(1, len(ref))
    np.testing.assert_allclose(ref.eta[1:, 0], 0.003 * k, atol=1e-12)
    np.testing.assert_array_equal(ref.eta[0], ref.eta[1])


def test_reference_holds_the_path_end_with_zero_feed_forward() -> None:
    """v = 0.5 m/s over 2 m: s_check passes the grid end (2.0 m) at t = 4 s + dt; then it holds."""
    ref = waypoint_trajectory(LINE, 0.5, dt=0.01, tf=6.0)
    after = ref.t > 4.02
    np.testing.assert_allclose(ref.eta[after, 0], 2.0, atol=1e-12)
    np.testing.assert_allclose(ref.eta[after, 2], 1.0, atol=1e-12)
    np.testing.assert_array_equal(ref.nu[after], 0.0)
    moving = ref.t < 3.9
    np.testing.assert_allclose(ref.nu[moving, 0], 0.5, rtol=1e-12)  # u = ds/dt along a straight line
    np.testing.assert_allclose(ref.nu[moving, 2], 0.25, rtol=1e-12)  # w = dz/ds * ds/dt


def test_variable_speed_advances_by_the_speed_at_the_selected_grid_point() -> None:
    """Speeds 0.2 -> 0.6 m/s along a straight 2 m line: the loop path (not the constant-speed
    shortcut). Each step's advance is v(s_grid) dt of the point just selected, so over any window
    the distance travelled equals the sum of those speeds times dt, up to one grid step."""
    speeds = np.array([0.2, 0.4, 0.6])
    ref = waypoint_trajectory(LINE, speeds, dt=0.01, tf=4.0)
    sp = arc_length_splines(LINE, speeds)
    s = ref.eta[:, 0]
    v = sp.speed(s)
    for a, b in ((1, 101), (101, 201), (150, 380)):
        travelled = s[b] - s[a]
        predicted = np.sum(v[a:b]) * 0.01
        assert abs(travelled - predicted) <= 0.0011
    # the speed spline is quadratic through (0, .2), (1, .4), (2, .6): a line, so v(1 m) = 0.4
    assert sp.speed(1.0) == pytest.approx(0.4, abs=1e-12)
    moving = ref.t < 3.0
    np.testing.assert_allclose(ref.nu[moving, 0], v[moving], rtol=1e-12)


@pytest.mark.parametrize(
    "waypoints, speeds",
    [
        (np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 1.0]]), 0.1),  # vertical leg: s stalls
        (LINE, -0.1),
        (LINE, np.array([0.1, 0.2])),
        (LINE[:1], 0.1),
    ],
)
def test_invalid_inputs_are_rejected(waypoints: np.ndarray, speeds: object) -> None:
    with pytest.raises(ValueError):
        waypoint_trajectory(waypoints, speeds, dt=0.01, tf=1.0)


def test_step_by_step_loop_and_vectorised_schedule_agree_bit_for_bit() -> None:
    """The constant-speed shortcut (a cumulative sum) must reproduce the authors' loop exactly."""
    import dataclasses

    from auv_guidance import spiral_waypoints
    from auv_guidance.waypoint_trajectory import arc_length_schedule

    wp = spiral_waypoints()
    sp = arc_length_splines(wp.position, wp.speed)
    assert sp.constant_speed is not None
    as_loop = dataclasses.replace(sp, constant_speed=None)
    for advance_first in (False, True):
        fast = arc_length_schedule(sp, 25_001, 0.005, advance_first=advance_first)
        slow = arc_length_schedule(as_loop, 25_001, 0.005, advance_first=advance_first)
        np.testing.assert_array_equal(fast.grid_index, slow.grid_index)
        np.testing.assert_array_equal(fast.s_check, slow.s_check)
