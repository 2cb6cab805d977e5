"""Topic table and QoS profiles: unique valid names, resolvable standard types, remapping, profiles.

Name validity is checked with rclpy's own validator; types against both the rosbags Jazzy
typestore (the evaluator's view) and the installed rclpy message packages (the nodes' view).
"""
from __future__ import annotations

import pytest

from auv_msgs_py import conversions as conv, frames as fr, qos, topics
from auv_msgs_py.vector_layouts import THRUSTER_NAMES
from auv_msgs_py import cdr
from auv_msgs_py.topics import TF_KEYS, TOPICS, WHEELLESS_PACKAGES
from ros_fixtures import ros_env  # noqa: F401 - fixture

NAMESPACES = ["/auv", "", "/", "fleet/auv2", "/sim_1/"]


def test_keys_and_names_unique():
    assert len({s.key for s in TOPICS.values()}) == len(TOPICS)
    for namespace in NAMESPACES:
        names = topics.concrete_topics(namespace)  # raises on duplicates
        assert len(names) == len(TOPICS) - 1 + len(THRUSTER_NAMES)


@pytest.mark.parametrize("namespace", NAMESPACES)
def test_names_are_valid_ros_topic_names(namespace):
    from rclpy.validate_full_topic_name import validate_full_topic_name
    from rclpy.validate_topic_name import validate_topic_name

    for name in topics.concrete_topics(namespace):
        assert validate_full_topic_name(name) is True, name
    for name in topics.node_topics():
        assert validate_topic_name(name) is True, name


def test_required_rows_and_types():
    expected = {
        "clock": "rosgraph_msgs/msg/Clock",
        "odom_true": "nav_msgs/msg/Odometry",
        "odom_measured": "nav_msgs/msg/Odometry",
        "reference_state": "nav_msgs/msg/Odometry",
        "reference_path": "nav_msgs/msg/Path",
        "disturbance_wrench": "geometry_msgs/msg/WrenchStamped",
        "commanded_wrench": "geometry_msgs/msg/WrenchStamped",
        "thruster_forces": "std_msgs/msg/Float64MultiArray",
        "thruster_cmd_thrust": "std_msgs/msg/Float64",
        "thruster_forces_stamped": "sensor_msgs/msg/JointState",
        "reference_model_state": "sensor_msgs/msg/JointState",
        "membership_degrees": "sensor_msgs/msg/JointState",
        "adaptive_gain_norms": "sensor_msgs/msg/JointState",
        "diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    }
    assert {k: TOPICS[k].msg_type for k in expected} == expected
    assert TOPICS["reference_path"].qos == "latched"
    assert TOPICS["commanded_wrench"].name == "thruster_manager/input_stamped"


def test_every_type_resolves_in_rosbags_and_rclpy():
    ts = cdr.jazzy_typestore()
    for spec in TOPICS.values():
        assert spec.msg_type in ts.fielddefs, spec.msg_type
        if spec.msg_type.split("/")[0] in WHEELLESS_PACKAGES:  # tf2_msgs: only in a ROS installation
            try:
                spec.msg_class()
            except ImportError:
                continue
        cls = spec.msg_class()
        assert cdr.ros_type_name(cls) == spec.msg_type
        assert cdr.ros_type_name(cls()) == spec.msg_type


def test_frames_of_the_table_follow_the_ned_convention():
    for spec in TOPICS.values():
        if spec.key in TF_KEYS:  # REP 105: the tf tree is ENU/FLU, with static edges to the NED/FRD frames
            assert (spec.frame_id, fr.frame_convention(spec.frame_id)) == ("odom", "ENU"), spec.key
            continue
        if spec.frame_id:
            assert fr.frame_convention(spec.frame_id) == "NED", spec.key
        if spec.msg_type == "nav_msgs/msg/Odometry":
            assert (spec.frame_id, spec.child_frame_id) == ("odom_ned", "base_link_frd")
        if spec.msg_type == "geometry_msgs/msg/WrenchStamped":
            assert spec.frame_id == "base_link_frd"


def test_names_are_relative_to_the_node_namespace():
    assert topics.topic_name("odom_true") == "odometry/true"
    assert topics.topic_name("clock") == "/clock" and topics.topic_name("diagnostics") == "/diagnostics"
    assert topics.TOPICS["odom_true"].resolve() == "/auv/odometry/true"
    assert topics.resolve_name("odometry/true", "fleet/auv2/") == "/fleet/auv2/odometry/true"
    assert topics.resolve_name("odometry/true", "") == topics.resolve_name("odometry/true", "/") == "/odometry/true"
    assert topics.TOPICS["clock"].resolve("/other") == "/clock"
    assert topics.TOPICS["diagnostics"].resolve("/other") == "/diagnostics"
    assert topics.concrete_topics("/rexrov", keys=["odom_true", "clock"]) == {
        "/rexrov/odometry/true": topics.TOPICS["odom_true"], "/clock": topics.TOPICS["clock"]}
    with pytest.raises(ValueError):
        topics.resolve_name("odometry/true", "/1bad")
    with pytest.raises(ValueError):
        topics.topic_name("thruster_cmd_thrust")
    with pytest.raises(KeyError):
        topics.topic_name("nope")


@pytest.mark.ros
def test_names_resolve_as_rclpy_resolves_them(ros_env):
    """resolve_name is rcl's rule: the bag side and the nodes agree on every name."""
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(args=[], context=context)
    try:
        for namespace in ("/auv", "/rexrov", "/fleet/auv2", "/"):
            node = rclpy.create_node("probe", namespace=namespace, context=context)
            try:
                for name in topics.node_topics():
                    assert node.resolve_topic_name(name) == topics.resolve_name(name, namespace), name
            finally:
                node.destroy_node()
    finally:
        rclpy.shutdown(context=context)


def test_thruster_topics_follow_gz_naming():
    assert topics.thruster_cmd_topic("port") == "model/auv/joint/port_joint/cmd_thrust"
    assert topics.resolve_name(topics.thruster_cmd_topic("port"), "/") == "/model/auv/joint/port_joint/cmd_thrust"
    assert topics.thruster_cmd_topic("fore_v", model="rexrov", pattern="{model}/thrusters/{thruster}/input") \
        == "rexrov/thrusters/fore_v/input"
    assert topics.thruster_cmd_topic("port", pattern="/model/{model}/{thruster}") == "/model/auv/port"  # absolute
    names = topics.thruster_cmd_topics()
    assert list(names) == list(THRUSTER_NAMES) and len(set(names.values())) == 6
    with pytest.raises(ValueError):
        topics.thruster_cmd_topic("bad name")
    with pytest.raises(ValueError, match="no {prefix}"):
        topics.thruster_cmd_topic("port", pattern="{prefix}/model/{model}/joint/{thruster}_joint/cmd_thrust")


@pytest.mark.parametrize("key", sorted(topics.QOS_SETTINGS))
def test_qos_profiles_match_settings(key):
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    s = qos.qos_settings(key)
    p = qos.qos_profile(key)
    assert p.depth == s.depth
    assert p.history == {"keep_last": HistoryPolicy.KEEP_LAST, "keep_all": HistoryPolicy.KEEP_ALL}[s.history]
    assert p.reliability == {"reliable": ReliabilityPolicy.RELIABLE,
                             "best_effort": ReliabilityPolicy.BEST_EFFORT}[s.reliability]
    assert p.durability == {"volatile": DurabilityPolicy.VOLATILE,
                            "transient_local": DurabilityPolicy.TRANSIENT_LOCAL}[s.durability]
    d = qos.rosbag2_qos_dict(key)
    assert (d["history"], d["depth"], d["reliability"], d["durability"]) == (s.history, s.depth, s.reliability,
                                                                              s.durability)


def test_named_profiles_match_ros_conventions():
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy, qos_profile_sensor_data

    sd = qos.qos_profile("sensor_data")
    assert (sd.reliability, sd.durability, sd.depth) == (qos_profile_sensor_data.reliability,
                                                         qos_profile_sensor_data.durability,
                                                         qos_profile_sensor_data.depth)
    assert qos.qos_profile("latched").durability == DurabilityPolicy.TRANSIENT_LOCAL
    assert qos.qos_profile("lockstep").reliability == ReliabilityPolicy.RELIABLE
    # rclpy's TimeSource subscribes /clock best-effort depth 1; a reliable publisher is compatible.
    assert qos.qos_profile("clock").depth == 1
    assert TOPICS["odom_true"].qos_key(realtime=True) == "sensor_data"
    assert TOPICS["reference_path"].qos_key(realtime=True) == "latched"
    with pytest.raises(KeyError):
        qos.qos_profile("fast")


def test_rosbags_qos_matches_rosbag2_dict():
    from rosbags.rosbag2.metadata import dump_qos_v9

    for key in topics.QOS_SETTINGS:
        assert dump_qos_v9([qos.rosbags_qos(key)]) == [qos.rosbag2_qos_dict(key)]
