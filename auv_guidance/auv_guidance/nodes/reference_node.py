"""reference_node (auv_guidance): the reference state of every simulator step and the whole planned path.

Run: ``ros2 run auv_guidance reference_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node
name ``guidance``, on sim time unless ``-p use_sim_time:=false``. The reference is
auv_guidance.guidance_config.build_reference of the scenario's ``trajectory`` section (``kind:
spiral`` -> SpiralSpec, ``kind: regulation`` -> RegulationSpec; trajectory.dt defaults to and must
equal simulation.dt); sample k is the reference of step k and the last sample is held after the
end (the in-process runner's rule).

Parameters: scenario_file (required), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout (unused here), time_mode ('' = the scenario's),
path_max_poses (int, 1000): poses in the path message (subsampled, first and last kept; the
runner's bag uses 1000), lead_steps (int, 8, at most 9): lockstep only, publish sample k +
lead_steps on /clock t_k (samples 0 .. lead_steps - 1 as soon as the gate opens), so the controller
has the reference of a step before its measurement arrives (takes the reference off the critical
path; measured here: ~+30 % lockstep steps/s of the five-node graph with a lead of 1); 0 answers
each /clock t_k with sample k. poll_period (double, 0.003 s): with lead_steps >= 2, /clock is taken
every poll_period instead of waking the node for each message while the lead lasts that long
(auv_msgs_py.ros_runtime.lead_pacing); 0 = wake for every /clock.

frame_convention (NED | ENU, default NED): the convention of the reference and the path (REP-103
frames odom_ned + base_link_frd, or odom + base_link).

Topics: publishes <ns>/guidance/path (nav_msgs/Path, latched: reliable + transient local, once
at start, header stamp t_0, pose stamps t_k) and, for every /clock message t_k, <ns>/guidance/
reference (nav_msgs/Odometry stamped t_k, odom_ned -> base_link_frd: pose = eta_ref, twist = the
feed-forward body velocities nu_ref; with lead_steps L the sample k + L, see above); subscribes
/clock (reliable).

Lockstep: subscribes to /clock only once the reference topic has its readers (controller
[+ recorder]); ends by itself (exit 0) after publishing step N (N = simulation.duration / dt), or
when /clock has had no publisher for 1 s. Exit codes: 0, 2 (bad file / parameter), 3 (readers not
matched within startup_timeout), 1 (unexpected).
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

import numpy as np

from auv_msgs_py import conversions as conv
from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.ros_runtime.cdr_codecs import OdometryEncoder
from auv_msgs_py.ros_runtime.lead_pacing import declare_lead_parameters
from auv_msgs_py.ros_runtime.node_main import run_node
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import (
    declare_frame_convention,
    declare_typed,
    load_scenario,
    read_section,
)
from auv_msgs_py.ros_runtime.scenario_timing import step_timing
from auv_msgs_py.ros_runtime.suite_node import StepSamplePublisher, declare_time_mode
from auv_msgs_py.topics import topic_name

from ..guidance_config import build_reference
from ..reference import Reference
from ..trajectory_section import build_trajectory

NODE_NAME = "guidance"
#: Poses of the path message by default (auv_eval's bag writer: PATH_MAX_POSES).
DEFAULT_PATH_MAX_POSES = 1000


def path_message(reference: Reference, max_poses: int, convention: str = "NED") -> Any:
    """nav_msgs/Path of the reference (stamps t_k, header t_0) as the runner's bag writes it (in ``convention``)."""
    n = len(reference.t)
    stamps = np.arange(n, dtype=np.int64) * reference.dt_ns if n > 1 else np.zeros(1, dtype=np.int64)
    return conv.eta_samples_to_path(reference.eta, stamps, header_stamp_ns=0, max_poses=max_poses,
                                    convention=convention)


class ReferenceNode(StepSamplePublisher):
    """Owns the rclpy node ``guidance``."""

    NODE_NAME = NODE_NAME
    sample_name = "reference"

    def _setup(self, node: Any) -> None:
        from nav_msgs.msg import Odometry, Path

        common = self.join_run(node)
        data = load_scenario(common.scenario_file)
        timing = read_section(data, "simulation", common.scenario_file, step_timing)
        dt = timing.dt_ns * 1e-9
        spec = read_section(data, "trajectory", common.scenario_file, lambda d: build_trajectory(d, dt))
        mode = declare_time_mode(node, timing.time_mode)
        max_poses = declare_typed(node, "path_max_poses", DEFAULT_PATH_MAX_POSES, "poses in the path message", True)
        lead = declare_lead_parameters(node, mode, "sample k + lead_steps")
        self.poll_period = lead.poll_period
        self.lead = lead.lead
        if max_poses < 2:
            raise ConfigError("path_max_poses", f"must be >= 2, got {max_poses}")
        self.time_mode = mode
        self.timing = timing
        self.dt_ns, self.n_steps = timing.dt_ns, timing.n_steps
        rec = 1 if common.wait_for_recorder else 0
        self.readers = (1 + rec, "controller" + (" + recorder" if rec else ""))
        try:
            self.reference = build_reference(spec)
        except ValueError as exc:
            raise ConfigError("trajectory", str(exc), common.scenario_file) from None
        frames = declare_frame_convention(node)
        self.encoder = OdometryEncoder(frames.world_frame, frames.body_frame, convention=frames.convention)
        self.path_pub = self.run.output(Path, topic_name("reference_path"),
                                        topic_qos("reference_path", mode))
        self.pub = self.run.output(Odometry, topic_name("reference_state"),
                                   topic_qos("reference_state", mode))
        self.path = path_message(self.reference, max_poses, frames.convention)

    def _before_gate(self) -> None:
        self.path_pub.publish(self.path)

    def _sample(self, k: int) -> bytes:
        eta, nu = self.reference.held_sample(k)
        return self.encoder.encode(np.concatenate((eta, nu)), self.timing.time_ns(k))


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = ReferenceNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``reference_node``."""
    return run_node("reference_node", __doc__ or "", ReferenceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
