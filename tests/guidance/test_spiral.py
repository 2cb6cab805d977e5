"""The paper's spiral reference (MODEL.md section 3): geometry, timing, heading, feed-forward."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_guidance import authors_heading, paper_spiral, spiral_waypoints, tangent_heading, waypoint_trajectory

TF = 125.0
DT = 0.005
R = 2.5
CX, CY = 2.5, 0.0


def chord_speed(segments: int) -> float:
    """Geometry: a chord of the 2.5 m circle spanning 2 pi / n, over the segment time tf / n."""
    return 2.0 * R * math.sin(math.pi / segments) / (TF / segments)


@pytest.fixture(scope="module")
def spiral() -> object:
    return paper_spiral()


@pytest.fixture(scope="module")
def spiral16() -> object:
    return paper_spiral(segments=16)


@pytest.fixture(scope="module")
def spiral_tangent() -> object:
    return paper_spiral(heading="spline_tangent")


def _wrap(a: np.ndarray) -> np.ndarray:
    return np.angle(np.exp(1j * a))


def _J(eta: np.ndarray) -> np.ndarray:
    """Fossen's ZYX kinematics J(eta) (eq. 1), written out here independently of the package."""
    phi, th, psi = eta[3], eta[4], eta[5]
    c, s = np.cos, np.sin
    Rm = np.array(
        [
            [c(psi) * c(th), -s(psi) * c(phi) + c(psi) * s(th) * s(phi), s(psi) * s(phi) + c(psi) * c(phi) * s(th)],
            [s(psi) * c(th), c(psi) * c(phi) + s(phi) * s(th) * s(psi), -c(psi) * s(phi) + s(th) * s(psi) * c(phi)],
            [-s(th), c(th) * s(phi), c(th) * c(phi)],
        ]
    )
    T = np.array(
        [[1, s(phi) * np.tan(th), c(phi) * np.tan(th)], [0, c(phi), -s(phi)], [0, s(phi) / c(th), c(phi) / c(th)]]
    )
    J = np.zeros((6, 6))
    J[:3, :3] = Rm
    J[3:, 3:] = T
    return J


# ---- waypoints and speed -------------------------------------------------------------------------


def test_waypoints_follow_the_published_formula() -> None:
    wp = spiral_waypoints()
    np.testing.assert_allclose(wp.t, np.arange(9) * 15.625)
    # quarter turns worked out by hand: theta = 2 pi t / tf = 0, pi/2, pi, 3 pi/2, 2 pi
    expected = {0: (2.5, -2.5, 0.0), 2: (0.0, 0.0, 2.5), 4: (2.5, 2.5, 5.0), 6: (5.0, 0.0, 7.5), 8: (2.5, -2.5, 10.0)}
    for k, p in expected.items():
        np.testing.assert_allclose(wp.position[k], p, atol=1e-12)
    np.testing.assert_allclose(wp.position[:, 2], 0.08 * wp.t, atol=1e-12)  # z_k = 0.08 t_k


@pytest.mark.parametrize("segments, published, digits", [(8, 0.122, 3), (16, 0.1248, 4)])
def test_speed_is_chord_over_segment_time_and_matches_the_published_value(
    segments: int, published: float, digits: int
) -> None:
    speed = spiral_waypoints(segments=segments).speed
    assert speed == pytest.approx(chord_speed(segments), rel=1e-12)
    # the paper's numbers are this value truncated to the printed digits
    assert math.floor(speed * 10**digits) / 10**digits == pytest.approx(published, abs=1e-12)


def test_speed_can_be_overridden() -> None:
    assert spiral_waypoints(speed=0.122).speed == 0.122
    with pytest.raises(ValueError):
        spiral_waypoints(speed=0.0)


# ---- sampling --------------------------------------------------------------------------------------


def test_sample_count_and_time_grid(spiral: object) -> None:
    assert len(spiral) == 25_001
    assert spiral.t[0] == 0.0
    assert spiral.t[-1] == pytest.approx(TF, abs=1e-9)
    assert spiral.dt == pytest.approx(DT, abs=1e-15)


def test_first_sample_repeats_the_second(spiral: object) -> None:
    np.testing.assert_array_equal(spiral.eta[0], spiral.eta[1])
    np.testing.assert_array_equal(spiral.nu[0], spiral.nu[1])
    np.testing.assert_allclose(spiral.eta[0, :3], (2.5, -2.5, 0.0), atol=1e-12)  # the first waypoint


def test_starts_at_the_paper_initial_pose(spiral: object) -> None:
    from auv_guidance import paper_initial_state

    np.testing.assert_allclose(spiral.eta[0], paper_initial_state()[:6], atol=1e-12)


@pytest.mark.parametrize("fixture, tol", [("spiral", 0.03), ("spiral16", 0.03 / 8)])
def test_radius_is_2_5_m_about_the_centre(fixture: str, tol: float, request: pytest.FixtureRequest) -> None:
    """A cubic interpolant of r cos(s / r) with knot spacing h errs by about (5/384) h^4 / r^3 per
    coordinate (complete-spline bound): 1.1 cm for h = 1.91 m (8 segments); the not-a-knot ends and
    the chord (not arc) parametrisation add to that, so 3 cm (1.2 % of r) bounds 8 segments. The
    error is O(h^4): halving h (16 segments) must shrink it ~16 x, so 3 cm / 8 leaves a factor 2."""
    ref = request.getfixturevalue(fixture)
    radius = np.hypot(ref.eta[:, 0] - CX, ref.eta[:, 1] - CY)
    assert np.max(np.abs(radius - R)) < tol
    assert np.mean(radius) == pytest.approx(R, abs=tol / 3)


def test_reaches_10_m_depth_at_125_s(spiral: object) -> None:
    """z(s) is linear (the waypoint depths are linear in s), so z_k = 0.08 (t_k - dt) for k >= 1
    (one-step lag of the lookup-before-advance loop) up to the grid quantisation of s: half a grid
    step (0.5 mm) times dz/ds = 10 / 15.31 -> 0.33 mm; at the end the grid stops <= 1 mm short."""
    z = spiral.eta[:, 2]
    np.testing.assert_allclose(z[1:], 0.08 * (spiral.t[1:] - DT), atol=4e-4)
    assert z[-1] == pytest.approx(10.0, abs=1.5e-3)
    assert np.all(np.diff(z) >= 0.0)


def test_passes_each_waypoint_at_its_time(spiral: object) -> None:
    """Speed = chord / segment time, so the sample at t_k + dt (one-step lag) is waypoint k,
    within half a grid step of s (|dp/ds| <= 1.09 -> 0.6 mm)."""
    wp = spiral_waypoints()
    for k in range(8):
        i = spiral.index_at(wp.t[k] + DT)
        assert np.linalg.norm(spiral.eta[i, :3] - wp.position[k]) < 1e-3
    # the last waypoint would be at t = tf + dt; the final sample is within v dt + grid of it
    assert np.linalg.norm(spiral.eta[-1, :3] - wp.position[-1]) < 2e-3


def test_horizontal_speed_measured_from_the_samples(spiral: object) -> None:
    """Chord speed between consecutive waypoint passages is 0.122 m/s (the paper's figure); the
    speed along the curved path is that times arc/chord, ~ the circle's 2 pi r / tf = 0.1257 m/s."""
    wp = spiral_waypoints()
    idx = [spiral.index_at(t + DT) for t in wp.t[:8]] + [len(spiral) - 1]
    xy = spiral.eta[idx, :2]
    chord = np.hypot(*np.diff(xy, axis=0).T)
    seg_time = np.diff(spiral.t[idx])
    measured = chord[:7] / seg_time[:7]
    # half a grid step of s at each passage: <= 1 mm over a 1.91 m chord
    np.testing.assert_allclose(measured, chord_speed(8), rtol=6e-4)
    assert np.mean(measured) == pytest.approx(0.122, abs=5e-4)
    travelled = np.sum(np.hypot(*np.diff(spiral.eta[:, :2], axis=0).T))
    assert travelled / TF == pytest.approx(2 * math.pi * R / TF, rel=0.01)


def test_authors_rounded_speed_stops_short_of_the_end() -> None:
    """With v = 0.122 the last sample is at s = 0.122 (tf - dt) = 15.2494 m of L = 15.3073 m, so the
    depth ends at 10 s / L = 9.962 m instead of 10 m."""
    ref = paper_spiral(speed=0.122)
    length = 8 * 2 * R * math.sin(math.pi / 8)
    assert ref.eta[-1, 2] == pytest.approx(10.0 * 0.122 * (TF - DT) / length, abs=1e-3)


def test_holds_the_end_after_the_path_is_done() -> None:
    wp = spiral_waypoints()
    ref = waypoint_trajectory(wp.position, wp.speed, DT, TF + 5.0)
    held = ref.t > TF + 0.1
    np.testing.assert_array_equal(ref.eta[held, :3], np.broadcast_to(ref.eta[-1, :3], (int(held.sum()), 3)))
    np.testing.assert_array_equal(ref.nu[held], 0.0)
    assert ref.eta[-1, 2] == pytest.approx(10.0, abs=1e-3)


# ---- direction and heading -------------------------------------------------------------------------


def test_one_clockwise_turn_in_the_ned_axes(spiral: object) -> None:
    """Clockwise in the NED x-y axes: the polar angle about the centre, atan2(y - cy, x - cx),
    decreases monotonically by one full turn; so does the heading, and the yaw rate r is negative.
    (Seen from above, looking down +z, this is a counter-clockwise turn to port.)"""
    polar = np.unwrap(np.arctan2(spiral.eta[:, 1] - CY, spiral.eta[:, 0] - CX))
    assert np.all(np.diff(polar) <= 1e-12)
    assert polar[-1] - polar[0] == pytest.approx(-2 * math.pi, abs=2e-3)
    psi = np.unwrap(spiral.eta[:, 5])
    assert psi[-1] - psi[0] == pytest.approx(-2 * math.pi, abs=2e-3)
    assert np.all(spiral.nu[:, 5] < 0.0)


def test_heading_is_pi_at_start_and_wrapped(spiral: object) -> None:
    assert spiral.eta[0, 5] == math.pi
    for ref in (spiral, paper_spiral(heading="spline_tangent")):
        assert np.all(ref.eta[:, 5] > -math.pi) and np.all(ref.eta[:, 5] <= math.pi)
    np.testing.assert_array_equal(spiral.eta[:, 3:5], 0.0)


def test_authors_heading_is_the_tangent_of_the_circle() -> None:
    theta = np.linspace(0.0, 2 * math.pi, 721)
    x = CX - R * np.sin(theta)  # the waypoint formula as a continuous circle
    y = CY - R * np.cos(theta)
    dx, dy = -R * np.cos(theta), R * np.sin(theta)  # d/dtheta
    np.testing.assert_allclose(_wrap(authors_heading(x, y) - tangent_heading(dx, dy)), 0.0, atol=1e-12)
    assert authors_heading(2.5, -2.5) == math.pi
    assert tangent_heading(-1.0, 0.0) == math.pi  # (-pi, pi]: never -pi


@pytest.mark.parametrize("segments, max_tol, rms_tol", [(8, 0.07, 0.02), (16, 0.07 / 4, 0.02 / 4)])
def test_path_tangent_agrees_with_authors_heading(segments: int, max_tol: float, rms_tol: float) -> None:
    """The tangent of the sampled path, measured by finite differences of the samples 1 s apart,
    against atan2(cx - x, y - cy) at the mid-point. They differ because the spline through n + 1
    waypoints is not the circle; the angle error of a cubic interpolant is O(h^3), largest at the
    not-a-knot ends. 4 deg (0.07 rad) bounds 8 segments; halving h must cut it by >= 4 (theory: 8)."""
    ref = paper_spiral(segments=segments, heading="spline_tangent")
    w = 200  # 1 s
    a, b = ref.eta[:-w:10, :2], ref.eta[w::10, :2]
    measured = np.arctan2(b[:, 1] - a[:, 1], b[:, 0] - a[:, 0])
    mid = 0.5 * (a + b)
    diff = _wrap(measured - authors_heading(mid[:, 0], mid[:, 1]))
    assert np.max(np.abs(diff)) < max_tol
    assert np.sqrt(np.mean(diff**2)) < rms_tol
    # and the spline-tangent reference's own heading matches the measured direction of travel
    psi_mid = ref.eta[w // 2 : -w // 2 : 10, 5][: measured.size]
    assert np.max(np.abs(_wrap(measured - psi_mid))) < 2e-3


# ---- feed-forward velocities -----------------------------------------------------------------------


@pytest.mark.parametrize("fixture", ["spiral", "spiral_tangent", "spiral16"])
def test_feed_forward_velocities_integrate_back_to_the_path(fixture: str, request: pytest.FixtureRequest) -> None:
    """Integrate eta_dot = J(eta) nu (trapezoid) and compare with the sampled eta (psi unwrapped).
    Error budget: the samples sit on a 1 mm grid of s (<= 0.55 mm of position, <= 0.3 mrad of
    psi), and nu_0 = nu_1 while eta_0 = eta_1 (one step of v dt = 0.6 mm); 2 mm / 2 mrad bound it."""
    ref = request.getfixturevalue(fixture)
    eta = ref.eta.copy()
    eta[:, 5] = np.unwrap(eta[:, 5])
    eta_dot = np.einsum("nij,nj->ni", np.array([_J(e) for e in ref.eta]), ref.nu)
    integral = np.concatenate([np.zeros((1, 6)), np.cumsum(0.5 * (eta_dot[1:] + eta_dot[:-1]) * DT, axis=0)])
    err = integral - (eta - eta[0])
    assert np.max(np.abs(err[:, :3])) < 2e-3
    assert np.max(np.abs(err[:, 5])) < 2e-3


def test_spline_tangent_feed_forward_has_no_sway(spiral_tangent: object) -> None:
    """Heading along the velocity: the body velocity is all surge, u = |d(x, y)/dt| > 0, v = 0."""
    np.testing.assert_allclose(spiral_tangent.nu[:, 1], 0.0, atol=1e-12)
    horizontal = np.hypot(*(np.diff(spiral_tangent.eta[:, :2], axis=0) / DT).T)
    assert np.mean(spiral_tangent.nu[:, 0]) == pytest.approx(np.mean(horizontal), rel=1e-3)
    np.testing.assert_allclose(spiral_tangent.nu[:, 2], 0.08, rtol=1e-9)  # w = dz/dt


@pytest.mark.parametrize("fixture", ["spiral", "spiral_tangent"])
def test_feed_forward_accelerations_integrate_to_the_velocities(fixture: str, request: pytest.FixtureRequest) -> None:
    ref = request.getfixturevalue(fixture)
    integral = np.cumsum(0.5 * (ref.nu_dot[1:] + ref.nu_dot[:-1]) * DT, axis=0)
    np.testing.assert_allclose(integral, ref.nu[1:] - ref.nu[0], atol=2e-5)
    assert np.max(np.abs(ref.nu_dot)) > 1e-4  # not trivially zero


def test_authors_speeds_are_the_truncated_chord_speeds() -> None:
    """MODEL.md section 3: 0.122 m/s (8 segments) and 0.1248 m/s (16) are the chord speeds
    2 r sin(pi/n) n / tf = 0.12246 and 0.12486 m/s truncated to the published digits."""
    from auv_guidance import AUTHORS_SPIRAL_SPEED
    from auv_guidance.spiral import spiral_chord_speed

    assert AUTHORS_SPIRAL_SPEED == {8: 0.122, 16: 0.1248}
    assert math.floor(spiral_chord_speed(8) * 1e3) / 1e3 == AUTHORS_SPIRAL_SPEED[8]
    assert math.floor(spiral_chord_speed(16) * 1e4) / 1e4 == AUTHORS_SPIRAL_SPEED[16]
