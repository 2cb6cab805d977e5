"""rclpy-serialized messages read back through rosbags (Stores.ROS2_JAZZY) give the same numbers.

This is the path of the suite's bags: nodes and the in-process runner serialize rclpy messages, the
offline evaluator decodes them with rosbags (numpy arrays for sequences) and applies the same
message -> numpy functions. Also checks an MCAP bag written with the QoS metadata of qos.py and
the canonical (zero-padding) re-encoding across processes.
"""
from __future__ import annotations

import math
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import yaml

from auv_msgs_py import conversions as conv, qos, topics
from auv_msgs_py import cdr

rosbags = pytest.importorskip("rosbags")
from rclpy.serialization import deserialize_message, serialize_message  # noqa: E402

PI = math.pi


@pytest.fixture(scope="module")
def ts():
    return cdr.jazzy_typestore()


def through_rosbags(ts, msg, msg_type: str):
    return ts.deserialize_cdr(serialize_message(msg), msg_type)


def random_state(rng):
    return np.concatenate([rng.normal(scale=3, size=3), [rng.uniform(-PI, PI), rng.uniform(-1.5, 1.5),
                                                          rng.uniform(-PI, PI)], rng.normal(size=6)])


@pytest.mark.parametrize("convention", ["NED", "ENU"])
def test_odometry_numbers_identical_after_rosbags(ts, convention):
    rng = np.random.default_rng(20)
    cov = np.diag(rng.uniform(0.1, 1.0, 6))
    for _ in range(200):
        x = random_state(rng)
        msg = conv.state_to_odometry(x, int(rng.integers(0, (2**31 - 1) * 10**9)), convention=convention, pose_covariance=cov)
        obj = through_rosbags(ts, msg, "nav_msgs/msg/Odometry")
        assert isinstance(obj.pose.covariance, np.ndarray)  # really a rosbags object, not rclpy
        np.testing.assert_array_equal(conv.odometry_to_state(obj, convention), conv.odometry_to_state(msg, convention))
        assert conv.stamp_to_ns(obj.header.stamp) == conv.stamp_to_ns(msg.header.stamp)
        assert obj.header.frame_id == msg.header.frame_id and obj.child_frame_id == msg.child_frame_id
        np.testing.assert_array_equal(conv.odometry_covariances(obj, convention)[0], cov)


def test_wrench_and_clock_after_rosbags(ts):
    tau = np.array([0.4, -0.4, 0.1, -0.01, 0.02, -0.03])
    w = through_rosbags(ts, conv.wrench_to_wrench_stamped(tau, 11_200_000_000), "geometry_msgs/msg/WrenchStamped")
    np.testing.assert_array_equal(conv.wrench_stamped_to_wrench(w), tau)
    assert conv.header_stamp_ns(w) == 11_200_000_000 and w.header.frame_id == "base_link_frd"
    c = through_rosbags(ts, conv.ns_to_clock(125_000_000_000), "rosgraph_msgs/msg/Clock")
    assert conv.clock_to_ns(c) == 125_000_000_000


def test_thrust_messages_after_rosbags(ts):
    f = np.array([1.75, -1.75, 0.5, -0.5, 0.25, -0.25])
    arr = through_rosbags(ts, conv.thrusts_to_float64_multi_array(f), "std_msgs/msg/Float64MultiArray")
    assert isinstance(arr.data, np.ndarray)
    np.testing.assert_array_equal(conv.float64_multi_array_to_thrusts(arr), f)
    js = through_rosbags(ts, conv.thrusts_to_joint_state(f, 5_000_000), "sensor_msgs/msg/JointState")
    np.testing.assert_array_equal(conv.joint_state_to_thrusts(js), f)
    one = through_rosbags(ts, conv.thrust_to_float64(-0.75), "std_msgs/msg/Float64")
    assert conv.float64_to_thrust(one) == -0.75


@pytest.mark.parametrize("n,frame_id", [(1, ""), (3, "odom_ned"), (4, "x"), (12, "odom_ned")])
def test_labelled_vectors_after_rosbags(ts, n, frame_id):
    labels = [f"l{i}" for i in range(n)]
    values = np.linspace(-2, 2, n)
    js = through_rosbags(ts, conv.labelled_vector_to_joint_state(labels, values, 77, frame_id=frame_id),
                         "sensor_msgs/msg/JointState")
    got_labels, got = conv.joint_state_to_labelled_vector(js)
    assert list(got_labels) == labels
    np.testing.assert_array_equal(got, values)


def test_path_and_diagnostics_after_rosbags(ts):
    eta = np.column_stack([np.linspace(0, 5, 50), np.linspace(0, -5, 50), np.linspace(0, 10, 50),
                           np.zeros(50), np.zeros(50), np.linspace(-3, 3, 50)])
    stamps = np.arange(50) * 15_625_000_000
    msg = conv.eta_samples_to_path(eta, stamps, stride=7)
    obj = through_rosbags(ts, msg, "nav_msgs/msg/Path")
    s1, e1 = conv.path_to_eta_samples(obj)
    s2, e2 = conv.path_to_eta_samples(msg)
    np.testing.assert_array_equal(s1, s2)
    np.testing.assert_array_equal(e1, e2)
    d = conv.diagnostic_array(3, [conv.diagnostic_status("ctl", conv.DIAGNOSTIC_ERROR, "NaN odometry", {"k": 3})])
    dobj = through_rosbags(ts, d, "diagnostic_msgs/msg/DiagnosticArray")
    assert conv.diagnostic_level(dobj.status[0]) == 2 and dobj.status[0].message == "NaN odometry"


def test_canonical_bytes_decode_in_rclpy_and_rosbags(ts):
    from sensor_msgs.msg import JointState

    msg = conv.labelled_vector_to_joint_state(["abc", "de", "f"], [1.0, 2.0, 3.0], 9, frame_id="abc")
    canon = cdr.serialize_canonical(msg)
    assert cdr.ros_type_name(msg) == "sensor_msgs/msg/JointState"
    assert cdr.canonical_cdr(canon, "sensor_msgs/msg/JointState") == canon  # a fixed point
    back = deserialize_message(canon, JointState)
    assert list(back.name) == ["abc", "de", "f"] and list(back.position) == [1.0, 2.0, 3.0]
    assert cdr.rosbags_problem(canon, "sensor_msgs/msg/JointState") is None


_CHILD = textwrap.dedent(
    """
    from auv_msgs_py import conversions as conv, qos, topics
    from auv_msgs_py import cdr
    msgs = [conv.labelled_vector_to_joint_state(["abc", "de"], [1.0, 2.0], 5, frame_id="odom_ned"),
            conv.diagnostic_array(3, [conv.diagnostic_status("ctl", 1, "abc", {"a": "bcd"})]),
            conv.state_to_odometry([1, 2, 3, 0.1, 0.2, 0.3, 0, 0, 0, 0, 0, 0], 7)]
    print(",".join(cdr.serialize_canonical(m).hex() for m in msgs))
    """
)


def test_canonical_bytes_identical_across_processes(tmp_path):
    outs = [
        subprocess.run([sys.executable, "-P", "-c", _CHILD], cwd=tmp_path, capture_output=True, text=True,
                       check=True, timeout=60).stdout.strip()
        for _ in range(2)
    ]
    assert outs[0] and outs[0] == outs[1]


def test_mcap_bag_with_suite_qos_round_trips(tmp_path, ts):
    from rosbags.rosbag2 import Reader, StoragePlugin, Writer

    bag = tmp_path / "bag"
    spec = topics.TOPICS["odom_true"]
    states = [random_state(np.random.default_rng(i)) for i in range(20)]
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection(spec.resolve(), spec.msg_type, typestore=ts,
                                     offered_qos_profiles=[qos.rosbags_qos(spec.qos)])
        for k, x in enumerate(states):
            t_ns = k * 5_000_000
            writer.write(conn, t_ns, serialize_message(conv.state_to_odometry(x, t_ns)))
    meta = yaml.safe_load((bag / "metadata.yaml").read_text())
    topic_meta = meta["rosbag2_bagfile_information"]["topics_with_message_count"][0]["topic_metadata"]
    assert topic_meta["offered_qos_profiles"] == [qos.rosbag2_qos_dict(spec.qos)]
    got = []
    with Reader(bag) as reader:
        (rconn,) = reader.connections
        assert rconn.ext.offered_qos_profiles == [qos.rosbags_qos(spec.qos)]
        for c, _, raw in reader.messages():
            msg = ts.deserialize_cdr(raw, c.msgtype)
            got.append((conv.header_stamp_ns(msg), conv.odometry_to_state(msg)))
    assert [s for s, _ in got] == [k * 5_000_000 for k in range(20)]
    for (_, x_bag), x in zip(got, states):
        np.testing.assert_array_equal(x_bag, conv.odometry_to_state(conv.state_to_odometry(x, 0)))
