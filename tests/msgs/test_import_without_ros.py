"""auv_msgs_py's topic table, frames and message -> numpy functions work with no ROS importable.

A child interpreter installs a meta-path finder that refuses rclpy, rosidl, the ROS message packages
and rosbags, then uses the package on plain Python objects shaped like messages (the evaluator's
situation on a machine without ROS).
"""
from __future__ import annotations

import json
import subprocess
import sys
import textwrap

_CHILD = textwrap.dedent(
    r"""
    import importlib.abc, json, sys
    from types import SimpleNamespace as NS

    BLOCKED = ("rclpy", "rpyutils", "rosidl_parser", "rosidl_runtime_py", "builtin_interfaces", "std_msgs",
               "geometry_msgs", "nav_msgs", "sensor_msgs", "diagnostic_msgs", "rosgraph_msgs", "rosbags",
               "ament_index_python")

    class Block(importlib.abc.MetaPathFinder):
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise ImportError(f"blocked for this test: {name}")
            return None

    sys.meta_path.insert(0, Block())

    import numpy as np
    import auv_msgs_py
    from auv_msgs_py import frames, topics, conversions, qos, vector_layouts

    out = {}
    out["topics"] = sorted(topics.concrete_topics("/auv"))
    out["qos"] = qos.rosbag2_qos_dict("latched")["durability"]
    out["enu"] = frames.state_ned_to_enu(np.zeros(12)).tolist()

    def v3(x, y, z): return NS(x=x, y=y, z=z)
    stamp = NS(sec=12, nanosec=345)
    odom = NS(header=NS(stamp=stamp, frame_id="odom_ned"), child_frame_id="base_link_frd",
              pose=NS(pose=NS(position=v3(1.0, 2.0, 3.0), orientation=NS(x=0.0, y=0.0, z=0.0, w=1.0)),
                      covariance=np.zeros(36)),
              twist=NS(twist=NS(linear=v3(0.1, 0.2, 0.3), angular=v3(0.4, 0.5, 0.6)), covariance=np.zeros(36)))
    out["state"] = conversions.odometry_to_state(odom).tolist()
    out["problem"] = conversions.stamp_problem(stamp)
    odom.pose.pose.orientation.w = 0.0
    try:
        conversions.odometry_to_state(odom)
        out["zero_q"] = "read"
    except ValueError as exc:
        out["zero_q"] = str(exc)
    out["ns"] = conversions.stamp_to_ns(stamp)
    js = NS(header=NS(stamp=stamp, frame_id=""), name=list(vector_layouts.THRUSTER_NAMES),
            position=np.full(6, np.nan), velocity=np.full(6, np.nan), effort=np.arange(6.0))
    out["thrusts"] = conversions.joint_state_to_thrusts(js, ["aft_v", "port"]).tolist()
    try:
        conversions.state_to_odometry(np.zeros(12), 0)
        out["builder"] = "built"
    except ImportError as exc:
        out["builder"] = "ImportError"
    out["leaked"] = sorted(m for m in sys.modules if m.split(".")[0] in BLOCKED)
    print(json.dumps(out))
    """
)


def test_package_works_without_ros(tmp_path):
    proc = subprocess.run([sys.executable, "-P", "-c", _CHILD], cwd=tmp_path, capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout.strip().splitlines()[-1])
    assert "/auv/odometry/true" in out["topics"] and "/clock" in out["topics"]
    assert out["qos"] == "transient_local"
    assert out["enu"][5] == 1.5707963267948966  # heading north is ENU yaw pi/2
    assert out["state"] == [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6]
    assert out["problem"] is None
    assert "zero" in out["zero_q"]
    assert out["ns"] == 12_000_000_345
    assert out["thrusts"] == [5.0, 0.0]
    assert out["builder"] == "ImportError"  # the blocker really blocked the message packages
    assert out["leaked"] == []
