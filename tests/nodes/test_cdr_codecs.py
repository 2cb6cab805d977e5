"""The raw CDR fast paths put on the wire exactly what auv_msgs_py.conversions builds, and read back
exactly what its readers return (value by value; padding bytes are not compared: Fast-CDR leaves
them uninitialised)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rclpy.serialization import deserialize_message, serialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime import cdr_codecs as cc
from auv_msgs_py.vector_layouts import THRUSTER_NAMES

RNG = np.random.default_rng(20240601)
STAMPS = [0, 5_000_000, 125_000_000_000, 2**31 * 10**9 - 1]


def _states(n: int = 40) -> list[np.ndarray]:
    out = [np.zeros(12), np.array([2.5, -2.5, 0, 0, 0, math.pi, 0, 0, 0, 0, 0, 0])]
    out += [RNG.normal(scale=4.0, size=12) for _ in range(n)]  # angles beyond +-pi included
    return out


def _odom_fields(m: Odometry) -> list[float]:
    p, o, tw = m.pose.pose.position, m.pose.pose.orientation, m.twist.twist
    return [p.x, p.y, p.z, o.x, o.y, o.z, o.w, tw.linear.x, tw.linear.y, tw.linear.z,
            tw.angular.x, tw.angular.y, tw.angular.z, *m.pose.covariance, *m.twist.covariance]


@pytest.mark.parametrize("stamp", STAMPS)
def test_odometry_encoder_equals_state_to_odometry(stamp: int) -> None:
    pose_cov = np.diag([0.1, 0.2, 0.3, 0.4, 0.5, 0.6])
    twist_cov = np.full((6, 6), 0.0225)
    enc = cc.OdometryEncoder("odom_ned", "base_link_frd", pose_cov, twist_cov)
    for x in _states():
        ref = conv.state_to_odometry(x, stamp, frame_id="odom_ned", child_frame_id="base_link_frd",
                                     pose_covariance=pose_cov, twist_covariance=twist_cov)
        got = deserialize_message(enc.encode(x, stamp), Odometry)
        assert (got.header.stamp.sec, got.header.stamp.nanosec) == (ref.header.stamp.sec, ref.header.stamp.nanosec)
        assert (got.header.frame_id, got.child_frame_id) == ("odom_ned", "base_link_frd")
        assert _odom_fields(got) == _odom_fields(ref)


def test_odometry_decoder_equals_odometry_to_state_and_covariances() -> None:
    pose_cov = np.arange(36.0).reshape(6, 6)
    for x in _states():
        msg = conv.state_to_odometry(x, 77, frame_id="odom_ned", child_frame_id="base_link_frd",
                                     pose_covariance=pose_cov)
        sample = cc.decode_odometry(bytes(serialize_message(msg)))
        assert sample.stamp_ns == 77
        assert sample.state().tolist() == conv.odometry_to_state(msg).tolist()  # bit for bit
        assert sample.state_list() == sample.state().tolist()
        assert sample.problem("odom_ned", "base_link_frd") is None
        pose, twist = cc.decode_odometry_covariances(bytes(serialize_message(msg)))
        assert (pose == pose_cov).all() and (twist == 0).all()


def test_odometry_problems_name_the_fault() -> None:
    msg = conv.state_to_odometry(np.zeros(12), 0, frame_id="odom", child_frame_id="base_link_frd")
    assert "frame_id 'odom'" in cc.decode_odometry(bytes(serialize_message(msg))).problem("odom_ned", "base_link_frd")
    msg = conv.state_to_odometry(np.zeros(12), 0, frame_id="odom_ned", child_frame_id="base_link_frd")
    msg.twist.twist.angular.y = float("nan")
    assert "angular.y" in cc.decode_odometry(bytes(serialize_message(msg))).problem()
    msg = conv.state_to_odometry(np.zeros(12), 0)
    o = msg.pose.pose.orientation
    o.w = o.x = o.y = o.z = 0.0
    assert "norm" in cc.decode_odometry(bytes(serialize_message(msg))).problem()
    with pytest.raises(ValueError):
        cc.decode_odometry(b"\x00\x01\x00\x00\x01")


def test_wrench_stamped_round_trips_both_ways() -> None:
    enc = cc.WrenchStampedEncoder("base_link_frd")
    for _ in range(20):
        tau = RNG.normal(size=6)
        got = deserialize_message(enc.encode(tau, 123_456_789), WrenchStamped)
        assert conv.wrench_stamped_to_wrench(got).tolist() == tau.tolist()
        assert got.header.frame_id == "base_link_frd" and conv.header_stamp_ns(got) == 123_456_789
        raw = bytes(serialize_message(conv.wrench_to_wrench_stamped(tau, 42, frame_id="base_link_frd")))
        assert cc.decode_wrench_stamped(raw) == (42, b"base_link_frd", tuple(tau.tolist()))


def test_thrust_array_encoder_and_decoder_follow_the_layout_label() -> None:
    enc, dec = cc.ThrustArrayEncoder(THRUSTER_NAMES), cc.ThrustArrayDecoder(THRUSTER_NAMES)
    f = RNG.normal(size=6)
    got = deserialize_message(enc.encode(f), Float64MultiArray)
    assert conv.float64_multi_array_to_thrusts(got).tolist() == f.tolist()
    assert got.layout.dim[0].label == "thrusters:port,stbd,fore_h,aft_h,fore_v,aft_v"
    reordered = conv.thrusts_to_float64_multi_array(f[::-1], THRUSTER_NAMES[::-1])
    assert dec.decode(bytes(serialize_message(reordered))) == f.tolist()  # matched by name
    unlabelled = Float64MultiArray(data=f.tolist())
    assert dec.decode(bytes(serialize_message(unlabelled))) == f.tolist()
    with pytest.raises(ValueError, match="expected 6"):
        dec.decode(bytes(serialize_message(Float64MultiArray(data=[1.0, 2.0]))))
    with pytest.raises(ValueError, match="not in layout"):
        dec.decode(bytes(serialize_message(conv.thrusts_to_float64_multi_array(f, ["a", "b", "c", "d", "e", "g"]))))


def test_joint_state_encoder_equals_labelled_vector_builders() -> None:
    labels = ("x_m.x", "x_m.psi", "mu_1")
    enc = cc.JointStateEncoder(labels, frame_id="odom_ned")
    v = RNG.normal(size=3)
    got = deserialize_message(enc.encode(v, 9), JointState)
    ref = conv.labelled_vector_to_joint_state(labels, v, 9, frame_id="odom_ned")
    assert list(got.name) == list(ref.name) and got.header.frame_id == "odom_ned"
    assert list(got.position) == v.tolist()
    assert np.isnan(got.velocity).all() and np.isnan(got.effort).all() and len(got.effort) == 3
    thr = cc.thrust_joint_state_encoder(THRUSTER_NAMES, "base_link_frd")
    f = RNG.normal(size=6)
    got = deserialize_message(thr.encode(f, 11), JointState)
    assert conv.joint_state_to_thrusts(got).tolist() == f.tolist() and np.isnan(got.position).all()


def test_clock_and_float64() -> None:
    for t in STAMPS:
        assert conv.clock_to_ns(deserialize_message(cc.encode_clock(t), Clock)) == t
        assert cc.decode_clock_ns(bytes(serialize_message(conv.ns_to_clock(t)))) == t
    assert deserialize_message(cc.encode_float64(-1.75), Float64).data == -1.75
    assert cc.decode_float64(bytes(serialize_message(conv.thrust_to_float64(0.3)))) == 0.3


def test_wire_state_is_what_a_node_decodes() -> None:
    """ros_runtime.wire_state reproduces the nodes' decode (+ angle continuity) bit for bit without ROS,
    so an in-process run can apply the same round trip."""
    from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
    from auv_msgs_py.ros_runtime.wire_state import wire_reference, wire_state

    enc = cc.OdometryEncoder("odom_ned", "base_link_frd")
    node_side, pure_side = AngleContinuity([0.0, 0.0, math.pi]), AngleContinuity([0.0, 0.0, math.pi])
    x = np.array([2.5, -2.5, 0, 0, 0, math.pi, 0, 0, 0, 0, 0, 0])
    for k in range(300):  # yaw turning past pi (wrapped on the wire) with some roll and pitch
        x = x + np.concatenate([RNG.normal(scale=0.01, size=3), [0.001, -0.002, 0.02], RNG.normal(size=6)])
        decoded = np.array(node_side.apply(cc.decode_odometry(enc.encode(x, k)).state_list()))
        assert np.array_equal(decoded, wire_state(x, pure_side))
        assert abs(decoded[5] - x[5]) < 1e-12  # continued, not wrapped
        eta = RNG.normal(size=6)
        assert np.array_equal(cc.decode_odometry(enc.encode(np.concatenate([eta, np.zeros(6)]), k)).state()[:6],
                              wire_reference(eta))
