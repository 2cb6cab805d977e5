"""numpy <-> rclpy message conversions, stamp arithmetic and usability checks of auv_msgs_py.conversions.

Builds real rclpy message objects (no rclpy.init, no DDS). Expected values follow from the message
definitions, REP-103 axes and integer arithmetic.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_msgs_py import conversions as conv, frames as fr, vector_layouts as layouts

PI = math.pi
EPS = np.finfo(np.float64).eps


def angle_diff(a, b):
    return np.abs((np.asarray(a) - np.asarray(b) + PI) % (2 * PI) - PI)


def random_states(rng: np.random.Generator, n: int, theta_margin: float = 1e-3) -> np.ndarray:
    return np.column_stack([
        rng.normal(scale=5.0, size=(n, 3)),
        rng.uniform(-PI, PI, n),
        rng.uniform(-PI / 2 + theta_margin, PI / 2 - theta_margin, n),
        rng.uniform(-PI, PI, n),
        rng.normal(size=(n, 6)),
    ])


def assert_state_close(back: np.ndarray, x: np.ndarray, tol: float = 1e-12) -> None:
    lin = [0, 1, 2, 6, 7, 8, 9, 10, 11]
    assert np.abs(back[lin] - x[lin]).max() <= tol * max(1.0, np.abs(x[lin]).max())
    assert angle_diff(back[3:6], x[3:6]).max() <= tol


# ------------------------------------------------------------------ stamps
@pytest.mark.parametrize(
    "ns,sec,nanosec",
    [
        (0, 0, 0),
        (1, 0, 1),
        (999_999_999, 0, 999_999_999),
        (1_000_000_000, 1, 0),
        (125_000_000_000, 125, 0),
        (25_000 * 5_000_000, 125, 0),
        ((2**31 - 1) * 10**9 + 999_999_999, 2**31 - 1, 999_999_999),
        (-1, -1, 999_999_999),
        (-(2**31) * 10**9, -(2**31), 0),
        (1_700_000_000_123_456_789, 1_700_000_000, 123_456_789),
    ],
)
def test_stamp_ns_round_trip_exact(ns, sec, nanosec):
    t = conv.ns_to_time(ns)
    assert (t.sec, t.nanosec) == (sec, nanosec)
    assert conv.stamp_to_ns(t) == ns
    assert conv.clock_to_ns(conv.ns_to_clock(ns)) == ns


def test_stamp_rejects_floats_and_overflow():
    with pytest.raises(TypeError):
        conv.ns_to_time(1.0)
    with pytest.raises(TypeError):
        conv.ns_to_time(True)
    with pytest.raises(OverflowError):
        conv.ns_to_time(2**31 * 10**9)
    assert conv.stamp_to_ns(conv.ns_to_time(np.int64(5_000_000))) == 5_000_000
    with pytest.raises(ValueError):
        conv.sec_nanosec_to_ns(0, 1_000_000_000)


def test_every_step_of_a_run_round_trips():
    dt_ns = 5_000_000
    ks = np.arange(0, 25_001)
    assert all(conv.stamp_to_ns(conv.ns_to_time(int(k) * dt_ns)) == int(k) * dt_ns for k in ks[::97])
    # seconds = ns * 1e-9 (working agreement); 1e-9 is not exact in binary, so ~1 ulp off 125.
    assert conv.ns_to_seconds(25_000 * dt_ns) == 125_000_000_000 * 1e-9 == pytest.approx(125.0, rel=2 * EPS)


# ------------------------------------------------------------------ odometry
@pytest.mark.parametrize("convention", ["NED", "ENU"])
def test_state_odometry_round_trip(convention):
    rng = np.random.default_rng(10 if convention == "NED" else 11)
    for x in random_states(rng, 1000):
        msg = conv.state_to_odometry(x, 123, convention=convention)
        back = conv.odometry_to_state(msg, convention=convention)
        assert_state_close(back, x, 1e-12)
        assert_state_close(conv.odometry_to_state(msg, convention="auto"), x, 1e-12)


def test_ned_odometry_fields():
    x = np.array([1.0, 2.0, 3.0, 0.0, 0.0, PI / 2, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])
    msg = conv.state_to_odometry(x, 1_500_000_000)
    assert msg.header.frame_id == "odom_ned" and msg.child_frame_id == "base_link_frd"
    assert (msg.header.stamp.sec, msg.header.stamp.nanosec) == (1, 500_000_000)
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    assert (p.x, p.y, p.z) == (1.0, 2.0, 3.0)
    # yaw pi/2 about z: (w, z) = (cos pi/4, sin pi/4)
    assert (o.w, o.z) == pytest.approx((math.sqrt(0.5), math.sqrt(0.5)), abs=2e-16)
    assert (o.x, o.y) == pytest.approx((0.0, 0.0), abs=1e-16)
    tw = msg.twist.twist
    assert [tw.linear.x, tw.linear.y, tw.linear.z, tw.angular.x, tw.angular.y, tw.angular.z] == list(x[6:])
    assert np.all(np.asarray(msg.pose.covariance) == 0.0)


def test_enu_odometry_of_a_vehicle_heading_east_at_depth():
    # NED: 2 m north, 3 m east, 4 m deep, heading east (psi = pi/2), surging 1 m/s, yawing right.
    x = np.array([2.0, 3.0, 4.0, 0.0, 0.0, PI / 2, 1.0, 0.0, 0.0, 0.0, 0.0, 0.2])
    msg = conv.state_to_odometry(x, 0, convention="ENU")
    assert msg.header.frame_id == "odom" and msg.child_frame_id == "base_link"
    p, o = msg.pose.pose.position, msg.pose.pose.orientation
    assert (p.x, p.y, p.z) == (3.0, 2.0, -4.0)  # east, north, up
    # ENU yaw 0: identity orientation (up to sign).
    q = np.array([o.w, o.x, o.y, o.z])
    assert abs(abs(q[0]) - 1.0) < 1e-15 and np.abs(q[1:]).max() < 1e-15
    tw = msg.twist.twist
    assert tw.linear.x == 1.0
    assert tw.angular.z == -0.2  # turning right = negative yaw rate about up


def test_enu_heading_north_is_yaw_half_pi():
    msg = conv.state_to_odometry(np.zeros(12), 0, convention="ENU")
    o = msg.pose.pose.orientation
    q = np.array([o.w, o.x, o.y, o.z]) * np.sign(o.w)
    np.testing.assert_allclose(q, [math.cos(PI / 4), 0, 0, math.sin(PI / 4)], atol=1e-16)


def test_custom_frame_ids_and_covariance_conversion():
    cov = np.diag(np.arange(1.0, 7.0))  # var x=1, y=2, z=3, roll=4, pitch=5, yaw=6
    cov[0, 1] = cov[1, 0] = 0.5
    tcov = np.diag(np.arange(11.0, 17.0))
    tcov[1, 5] = tcov[5, 1] = 0.25
    msg = conv.state_to_odometry(np.zeros(12), 0, convention="ENU", pose_covariance=cov, twist_covariance=tcov,
                               frame_id="world", child_frame_id="auv/base_link")
    assert msg.header.frame_id == "world" and msg.child_frame_id == "auv/base_link"
    c = np.asarray(msg.pose.covariance).reshape(6, 6)
    np.testing.assert_array_equal(np.diag(c), [2.0, 1.0, 3.0, 4.0, 5.0, 6.0])  # x_enu = y_ned
    assert c[0, 1] == 0.5
    t = np.asarray(msg.twist.covariance).reshape(6, 6)
    assert t[1, 5] == 0.25  # (-v)(-r) keeps its sign
    assert t[0, 1] == 0.0
    pc, tc = conv.odometry_covariances(msg, "ENU")
    np.testing.assert_array_equal(pc, cov)
    np.testing.assert_array_equal(tc, tcov)
    with pytest.raises(ValueError):
        conv.state_to_odometry(np.zeros(12), 0, pose_covariance=np.eye(5))


def test_reference_round_trip_and_zero_feed_forward():
    eta = np.array([2.5, -2.5, 0.0, 0.0, 0.0, PI])
    msg = conv.reference_to_odometry(eta, None, 7)
    eta_back, nu_back = conv.odometry_to_reference(msg)
    assert_state_close(np.concatenate([eta_back, nu_back]), np.concatenate([eta, np.zeros(6)]))
    nu = np.arange(6.0)
    _, nu2 = conv.odometry_to_reference(conv.reference_to_odometry(eta, nu, 7, convention="ENU"), "ENU")
    np.testing.assert_array_equal(nu2, nu)


def test_shape_errors():
    with pytest.raises(ValueError):
        conv.state_to_odometry(np.zeros(11), 0)
    with pytest.raises(ValueError):
        conv.state_to_odometry(np.zeros(12), 0, convention="NWU")


# ------------------------------------------------------------------ wrench, thrusts, vectors
@pytest.mark.parametrize("convention", ["NED", "ENU"])
def test_wrench_round_trip(convention):
    tau = np.array([1.0, -2.0, 3.0, -0.4, 0.5, -0.6])
    msg = conv.wrench_to_wrench_stamped(tau, 42, convention=convention)
    assert msg.header.frame_id == ("base_link_frd" if convention == "NED" else "base_link")
    np.testing.assert_array_equal(conv.wrench_stamped_to_wrench(msg, convention), tau)
    np.testing.assert_array_equal(conv.wrench_stamped_to_wrench(msg, "auto"), tau)
    if convention == "ENU":
        f, t = msg.wrench.force, msg.wrench.torque
        assert [f.x, f.y, f.z, t.x, t.y, t.z] == [1.0, 2.0, -3.0, -0.4, -0.5, 0.6]


def test_thrust_vector_round_trip_with_layout_label():
    f = np.array([1.75, -1.75, 0.1, -0.2, 0.3, 0.0])
    msg = conv.thrusts_to_float64_multi_array(f)
    assert msg.layout.dim[0].label == "thrusters:port,stbd,fore_h,aft_h,fore_v,aft_v"
    assert (msg.layout.dim[0].size, msg.layout.dim[0].stride, msg.layout.data_offset) == (6, 6, 0)
    np.testing.assert_array_equal(conv.float64_multi_array_to_thrusts(msg), f)
    # Matched by name: ask for a different order.
    np.testing.assert_array_equal(conv.float64_multi_array_to_thrusts(msg, ["stbd", "port"]), [-1.75, 1.75])
    with pytest.raises(ValueError):
        conv.float64_multi_array_to_thrusts(msg, ["port", "bow"])
    with pytest.raises(ValueError):
        conv.thrusts_to_float64_multi_array(np.zeros(5))
    with pytest.raises(ValueError):
        conv.thrusts_to_float64_multi_array([], names=[])


def test_unlabelled_thrust_vector_needs_the_right_size():
    from std_msgs.msg import Float64MultiArray

    msg = Float64MultiArray(data=[1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    np.testing.assert_array_equal(conv.float64_multi_array_to_thrusts(msg), [1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    msg.data = [1.0, 2.0]
    with pytest.raises(ValueError):
        conv.float64_multi_array_to_thrusts(msg)


def test_per_thruster_float64():
    assert conv.float64_to_thrust(conv.thrust_to_float64(-1.25)) == -1.25


def test_thrust_record_joint_state():
    f = np.array([0.5, -0.5, 1.0, -1.0, 1.5, -1.5])
    msg = conv.thrusts_to_joint_state(f, 5_000_000)
    assert list(msg.name) == list(layouts.THRUSTER_NAMES)
    assert list(msg.effort) == f.tolist()
    assert msg.header.frame_id == "base_link_frd" and conv.header_stamp_ns(msg) == 5_000_000
    # Unused arrays are NaN of the same length, never empty (Fast-CDR / rosbags, see module doc).
    assert len(msg.position) == len(msg.velocity) == 6
    assert all(math.isnan(v) for v in list(msg.position) + list(msg.velocity))
    np.testing.assert_array_equal(conv.joint_state_to_thrusts(msg), f)
    np.testing.assert_array_equal(conv.joint_state_to_thrusts(msg, ["aft_v", "port"]), [-1.5, 0.5])


def test_labelled_vector_joint_state():
    labels = layouts.prefixed_labels("x_m.", layouts.STATE_LABELS)
    assert labels == layouts.REFERENCE_MODEL_LABELS and labels[5] == "x_m.psi"
    values = np.linspace(-1, 1, 12)
    msg = conv.labelled_vector_to_joint_state(labels, values, 10, frame_id="odom_ned")
    got_labels, got = conv.joint_state_to_labelled_vector(msg)
    assert got_labels == labels
    np.testing.assert_array_equal(got, values)
    assert all(math.isnan(v) for v in msg.effort)
    with pytest.raises(ValueError):
        conv.labelled_vector_to_joint_state(["a", "a"], [1.0, 2.0], 0)
    with pytest.raises(ValueError):
        conv.labelled_vector_to_joint_state([], [], 0)


# ------------------------------------------------------------------ path
def test_subsample_indices():
    np.testing.assert_array_equal(conv.subsample_indices(10, 3), [0, 3, 6, 9])
    np.testing.assert_array_equal(conv.subsample_indices(11, 3), [0, 3, 6, 9, 10])
    idx = conv.subsample_indices(25_001, 1, max_poses=500)
    assert len(idx) <= 500 and idx[0] == 0 and idx[-1] == 25_000
    assert len(conv.subsample_indices(0)) == 0


@pytest.mark.parametrize("convention", ["NED", "ENU"])
def test_path_from_eta_samples(convention):
    # A helix like the paper's spiral: radius 2.5, centre (2.5, 0), 0.08 m/s descent (MODEL.md 3).
    dt_ns = 5_000_000
    k = np.arange(0, 2001)
    t = k * dt_ns * 1e-9
    ang = 2 * PI * t / 125.0
    eta = np.column_stack([2.5 * np.cos(ang + PI / 2) + 2.5, 2.5 * np.sin(ang - PI / 2), 0.08 * t,
                           np.zeros_like(t), np.zeros_like(t), np.arctan2(np.cos(ang), np.sin(ang))])
    stamps = k * dt_ns
    msg = conv.eta_samples_to_path(eta, stamps, convention=convention, stride=100)
    assert len(msg.poses) == 21
    assert msg.header.frame_id == fr.world_frame_id(convention)
    assert conv.header_stamp_ns(msg) == 0
    got_stamps, got_eta = conv.path_to_eta_samples(msg, convention)
    np.testing.assert_array_equal(got_stamps, stamps[::100])
    np.testing.assert_allclose(got_eta[:, :3], eta[::100, :3], atol=0)
    assert angle_diff(got_eta[:, 3:], eta[::100, 3:]).max() < 1e-14


def test_path_input_checks():
    with pytest.raises(ValueError):
        conv.eta_samples_to_path(np.zeros((3, 5)))
    with pytest.raises(ValueError):
        conv.eta_samples_to_path(np.zeros((3, 6)), stamps_ns=np.zeros(3))  # float stamps refused
    msg = conv.eta_samples_to_path(np.zeros((3, 6)), header_stamp_ns=9)
    assert [conv.header_stamp_ns(p) for p in msg.poses] == [9, 9, 9]


# ------------------------------------------------------------------ diagnostics
def test_diagnostics():
    st = conv.diagnostic_status("controller/watchdog", conv.DIAGNOSTIC_WARN, "stale odometry", {"age_ns": 15_000_000})
    arr = conv.diagnostic_array(1_000, [st])
    assert conv.diagnostic_level(arr.status[0]) == 1
    assert arr.status[0].values[0].key == "age_ns" and arr.status[0].values[0].value == "15000000"
    assert conv.header_stamp_ns(arr) == 1_000
    with pytest.raises(ValueError):
        conv.diagnostic_status("x", 7, "bad")


# ------------------------------------------------------------------ validation
def test_zero_quaternion_is_refused_and_bad_stamps_reported():
    msg = conv.state_to_odometry(np.array([1.0, 2, 3, 0.1, 0.2, 0.3, 0, 0, 0, 0, 0, 0]), 5)
    assert conv.stamp_problem(msg.header.stamp) is None
    msg.header.stamp.nanosec = 1_000_000_000
    assert "nanosec" in conv.stamp_problem(msg.header.stamp)
    o = msg.pose.pose.orientation
    o.x = o.y = o.z = o.w = 0.0
    with pytest.raises(ValueError):
        conv.odometry_to_state(msg)
