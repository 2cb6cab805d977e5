"""NED/FRD <-> ENU/FLU conversions and ZYX Euler/quaternion maths of auv_msgs_py.frames (pure numpy).

Expected values come from geometry (where a body axis points in the world), from elementary
rotation matrices built here independently, and from REP-103's axis definitions.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_msgs_py import frames as fr

PI = math.pi


def rx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def ry(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def r_zyx(e) -> np.ndarray:
    return rz(e[2]) @ ry(e[1]) @ rx(e[0])


def angle_diff(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + PI) % (2 * PI) - PI)


def random_euler(rng: np.random.Generator, n: int, theta_margin: float = 1e-3) -> np.ndarray:
    return np.column_stack([
        rng.uniform(-PI, PI, n),
        rng.uniform(-PI / 2 + theta_margin, PI / 2 - theta_margin, n),
        rng.uniform(-PI, PI, n),
    ])


# Axes of REP-103, written out: NED (x north, y east, z down), ENU (x east, y north, z up).
NORTH_NED, EAST_NED, DOWN_NED = np.eye(3)
NORTH_ENU, EAST_ENU, UP_ENU = np.array([0.0, 1, 0]), np.array([1.0, 0, 0]), np.array([0.0, 0, 1])


def test_world_axes_map_per_rep103():
    np.testing.assert_array_equal(fr.position_ned_to_enu(NORTH_NED), NORTH_ENU)
    np.testing.assert_array_equal(fr.position_ned_to_enu(EAST_NED), EAST_ENU)
    np.testing.assert_array_equal(fr.position_ned_to_enu(DOWN_NED), -UP_ENU)
    np.testing.assert_array_equal(fr.position_ned_to_enu([1.5, -2.0, 10.0]), [-2.0, 1.5, -10.0])
    assert np.linalg.det(fr.R_ENU_NED) == pytest.approx(1.0)  # a proper rotation, not a reflection


def test_body_axes_map_per_rep103():
    # FRD: forward, right, down; FLU: forward, left, up.
    np.testing.assert_array_equal(fr.body_frd_to_flu([1.0, 2.0, 3.0]), [1.0, -2.0, -3.0])
    assert np.linalg.det(fr.R_FLU_FRD) == pytest.approx(1.0)


def test_euler_to_quat_matches_elementary_rotations():
    rng = np.random.default_rng(1)
    for e in random_euler(rng, 200, 0.0):
        np.testing.assert_allclose(fr.quat_to_rotation_matrix(fr.euler_to_quat(e)), r_zyx(e), atol=1e-15)
        np.testing.assert_allclose(fr.euler_to_rotation_matrix(e), r_zyx(e), atol=1e-15)


def test_quaternion_order_is_w_first():
    # Rotation by a about z: q = (cos a/2, 0, 0, sin a/2).
    q = fr.euler_to_quat([0.0, 0.0, 0.8])
    np.testing.assert_allclose(q, [math.cos(0.4), 0.0, 0.0, math.sin(0.4)], atol=1e-16)
    assert fr.QUATERNION_ORDER == ("w", "x", "y", "z")


def test_euler_quaternion_round_trip_1e15():
    # |theta| < 1: every angle comes back within a few ulps.
    rng = np.random.default_rng(2)
    e = random_euler(rng, 5000, theta_margin=PI / 2 - 1.0)
    back = fr.quat_to_euler(fr.euler_to_quat(e))
    assert angle_diff(back, e).max() < 1.5e-15


def test_euler_round_trip_error_is_conditioning_limited_near_lock():
    # Roll and yaw are ill-conditioned by 1/cos(theta) (their sum/difference becomes the only
    # observable); the round trip must stay within a few eps / cos(theta), pitch within a few eps.
    eps = np.finfo(np.float64).eps
    rng = np.random.default_rng(9)
    e = random_euler(rng, 20000, theta_margin=1e-6)
    back = fr.quat_to_euler(fr.euler_to_quat(e))
    d = angle_diff(back, e)
    assert np.all(d[:, [0, 2]] <= 4 * eps / np.cos(e[:, 1:2]))
    assert d[:, 1].max() <= 4 * eps


def test_euler_quaternion_round_trip_full_pitch_range_1e12():
    rng = np.random.default_rng(3)
    e = random_euler(rng, 5000, theta_margin=1e-3)
    back = fr.quat_to_euler(fr.euler_to_quat(e))
    assert angle_diff(back, e).max() < 1e-12
    assert np.all(back > -PI) and np.all(back <= PI)


def test_scalar_and_batch_paths_agree():
    rng = np.random.default_rng(4)
    e = random_euler(rng, 300)
    qb = fr.euler_to_quat(e)
    eb = fr.quat_to_euler(qb)
    for i in range(len(e)):
        # math vs numpy libm calls may differ in the last bit: allow ~2 ulps of pi.
        np.testing.assert_allclose(fr.euler_to_quat(e[i]), qb[i], rtol=0, atol=1e-15)
        np.testing.assert_allclose(fr.quat_to_euler(qb[i]), eb[i], rtol=0, atol=1e-15)


@pytest.mark.parametrize("theta", [PI / 2, -PI / 2, PI / 2 - 1e-10, -PI / 2 + 1e-12, PI / 2 - 1e-6])
@pytest.mark.parametrize("phi,psi", [(0.3, -1.2), (-2.0, 2.9), (0.0, 0.0)])
def test_gimbal_lock_is_graceful(theta, phi, psi):
    e = np.array([phi, theta, psi])
    back = fr.quat_to_euler(fr.euler_to_quat(e))
    assert np.all(np.isfinite(back))
    # The rotation is reproduced; near lock individual angles are not identifiable.
    tol = 1e-12 if math.cos(theta) > 1e-4 else 5e-8
    np.testing.assert_allclose(r_zyx(back), r_zyx(e), atol=tol)
    if math.cos(theta) < fr.GIMBAL_LOCK_COS:
        assert back[0] == 0.0


def test_non_unit_quaternion_is_normalised_and_zero_is_refused():
    q = fr.euler_to_quat([0.1, 0.2, 0.3])
    np.testing.assert_allclose(fr.quat_to_euler(3.0 * q), [0.1, 0.2, 0.3], atol=1e-15)
    with pytest.raises(ValueError):
        fr.quat_to_euler([0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError):
        fr.quat_to_euler([math.nan, 0.0, 0.0, 1.0])


def test_orientation_conversion_equals_matrix_composition():
    # R_enu_flu = R_ENU_NED R_ned_frd R_FRD_FLU with R_FRD_FLU = diag(1, -1, -1).
    rng = np.random.default_rng(5)
    for e in random_euler(rng, 200):
        q_enu = fr.quat_ned_frd_to_enu_flu(fr.euler_to_quat(e))
        expected = fr.R_ENU_NED @ r_zyx(e) @ np.diag([1.0, -1.0, -1.0])
        np.testing.assert_allclose(fr.quat_to_rotation_matrix(q_enu), expected, atol=1e-15)
        # Also the stated product of quaternions.
        prod = fr.quat_multiply(fr.quat_multiply(fr.Q_ENU_NED, fr.euler_to_quat(e)), fr.Q_FRD_FLU)
        np.testing.assert_allclose(q_enu, prod, atol=1e-16)


def test_quaternion_round_trip_returns_plus_q():
    rng = np.random.default_rng(6)
    q = fr.quat_normalize(rng.normal(size=(1000, 4)))
    back = fr.quat_enu_flu_to_ned_frd(fr.quat_ned_frd_to_enu_flu(q))
    np.testing.assert_allclose(back, q, atol=3e-16)


@pytest.mark.parametrize(
    "psi_ned,psi_enu",
    [(0.0, PI / 2), (PI / 2, 0.0), (PI, -PI / 2), (-PI / 2, PI)],  # north, east, south, west
)
def test_known_headings(psi_ned, psi_enu):
    e_enu = fr.euler_ned_frd_to_enu_flu([0.0, 0.0, psi_ned])
    assert angle_diff(e_enu[2], psi_enu) < 1e-15
    assert abs(e_enu[0]) < 1e-15 and abs(e_enu[1]) < 1e-15


def test_body_axes_point_the_same_way_in_both_conventions():
    # Nose-up pitch and right-wing-down roll: the forward axis and the right axis are the same
    # physical directions in both conventions; NED nose-up is theta > 0, ENU nose-up is theta < 0.
    e_ned = np.array([0.25, 0.4, 1.1])
    e_enu = fr.euler_ned_frd_to_enu_flu(e_ned)
    r_ned, r_enu = r_zyx(e_ned), r_zyx(e_enu)
    forward_ned, right_ned = r_ned[:, 0], r_ned[:, 1]
    forward_enu, left_enu = r_enu[:, 0], r_enu[:, 1]
    np.testing.assert_allclose(fr.position_ned_to_enu(forward_ned), forward_enu, atol=1e-15)
    np.testing.assert_allclose(fr.position_ned_to_enu(right_ned), -left_enu, atol=1e-15)
    assert forward_ned @ DOWN_NED < 0  # nose up in NED
    assert forward_enu @ UP_ENU > 0  # and in ENU
    np.testing.assert_allclose(e_enu, [0.25, -0.4, PI / 2 - 1.1], atol=1e-15)


def test_state_conversion_preserves_physical_velocities():
    rng = np.random.default_rng(7)
    x = np.concatenate([rng.normal(size=3), random_euler(rng, 1)[0], rng.normal(size=6)])
    y = fr.state_ned_to_enu(x)
    # World-frame linear and angular velocity vectors must be the same physical vectors.
    v_world_ned = r_zyx(x[3:6]) @ x[6:9]
    v_world_enu = r_zyx(y[3:6]) @ y[6:9]
    np.testing.assert_allclose(fr.position_ned_to_enu(v_world_ned), v_world_enu, atol=1e-14)
    w_world_ned = r_zyx(x[3:6]) @ x[9:12]
    w_world_enu = r_zyx(y[3:6]) @ y[9:12]
    np.testing.assert_allclose(fr.position_ned_to_enu(w_world_ned), w_world_enu, atol=1e-14)
    np.testing.assert_array_equal(y[0:3], [x[1], x[0], -x[2]])


def test_round_trips_positions_twists_wrenches_states():
    rng = np.random.default_rng(8)
    p = rng.normal(size=(100, 3))
    np.testing.assert_array_equal(fr.position_enu_to_ned(fr.position_ned_to_enu(p)), p)
    v = rng.normal(size=(100, 6))
    np.testing.assert_array_equal(fr.twist_flu_to_frd(fr.twist_frd_to_flu(v)), v)
    np.testing.assert_array_equal(fr.wrench_flu_to_frd(fr.wrench_frd_to_flu(v)), v)
    np.testing.assert_array_equal(fr.wrench_frd_to_flu([1.0, 2, 3, 4, 5, 6]), [1.0, -2, -3, 4, -5, -6])
    x = np.column_stack([rng.normal(size=(500, 3)), random_euler(rng, 500), rng.normal(size=(500, 6))])
    back = fr.state_enu_to_ned(fr.state_ned_to_enu(x))
    np.testing.assert_allclose(back[:, [0, 1, 2, 6, 7, 8, 9, 10, 11]], x[:, [0, 1, 2, 6, 7, 8, 9, 10, 11]], atol=0)
    assert angle_diff(back[:, 3:6], x[:, 3:6]).max() < 1e-12


def test_wrap_and_unwrap():
    assert fr.wrap_angle(PI) == PI
    assert fr.wrap_angle(-PI) == PI
    assert fr.wrap_angle(3 * PI / 2) == pytest.approx(-PI / 2)
    a = np.linspace(-20, 20, 1001)
    w = fr.wrap_angle(a)
    assert np.all(w > -PI) and np.all(w <= PI)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    assert fr.unwrap_to(-PI + 0.1, PI - 0.1) == pytest.approx(PI + 0.1)
    assert fr.unwrap_to(0.5, 4 * PI) == pytest.approx(4 * PI + 0.5)


@pytest.mark.parametrize(
    "frame_id,convention",
    [("odom_ned", "NED"), ("base_link_frd", "NED"), ("auv/odom_ned", "NED"), ("/auv/base_link_frd", "NED"),
     ("odom", "ENU"), ("base_link", "ENU"), ("map", "ENU"), ("odom_ned/x", "ENU"), ("ODOM_NED", "NED")],
)
def test_frame_convention(frame_id, convention):
    assert fr.frame_convention(frame_id) == convention


def test_frame_id_helpers():
    assert fr.world_frame_id("NED") == "odom_ned" and fr.body_frame_id("NED") == "base_link_frd"
    assert fr.world_frame_id("enu") == "odom" and fr.body_frame_id("ENU") == "base_link"
    assert fr.frame_convention(fr.world_frame_id("NED")) == "NED"
    with pytest.raises(ValueError):
        fr.check_convention("NWU")
