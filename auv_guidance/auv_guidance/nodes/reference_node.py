"""reference_node (auv_guidance): the reference state of every simulator step and the whole planned path.

Run: ``ros2 run auv_guidance reference_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node
name ``guidance``, on sim time unless ``-p use_sim_time:=false``. The reference is
auv_guidance.guidance_config.build_reference of the scenario's ``trajectory`` section (``kind:
spiral`` -> SpiralSpec, ``kind: regulation`` -> RegulationSpec; trajectory.dt defaults to and must
equal simulation.dt); sample k is the reference of step k and the last sample is held after the
end (the in-process runner's rule).

Parameters: scenario_file (required), topic_prefix ('/auv'), wait_for_recorder (false),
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

Topics: publishes <prefix>/guidance/path (nav_msgs/Path, latched: reliable + transient local, once
at start, header stamp t_0, pose stamps t_k) and, for every /clock message t_k, <prefix>/guidance/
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
from typing import Any, Mapping, Sequence

import numpy as np

from auv_msgs_py import conversions as conv
from auv_msgs_py.config_loading import ConfigError, build_dataclass
from auv_msgs_py.ros_runtime.cdr_codecs import OdometryEncoder, decode_clock_ns
from auv_msgs_py.ros_runtime.lead_pacing import LeadPacing, declare_lead_parameters
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_OK, run_node
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import (
    declare_common,
    declare_frame_convention,
    declare_typed,
    load_scenario,
    read_section,
)
from auv_msgs_py.ros_runtime.scenario_timing import step_timing
from auv_msgs_py.topics import topic_name

from ..guidance_config import RegulationSpec, SpiralSpec, build_reference
from ..reference import Reference

NODE_NAME = "guidance"
TRAJECTORY_KINDS: tuple[str, ...] = ("spiral", "regulation")
#: Poses of the path message by default (auv_eval's bag writer: PATH_MAX_POSES).
DEFAULT_PATH_MAX_POSES = 1000


def build_trajectory(data: Any, dt: float, prefix: str = "trajectory") -> SpiralSpec | RegulationSpec:
    """SpiralSpec / RegulationSpec of a trajectory section (auv_eval.scenario_sections' adapter);
    ``dt`` (simulation.dt) is used when the section has none and must match when it has one."""
    if not isinstance(data, Mapping):
        raise ConfigError(prefix, f"expected a mapping, got {type(data).__name__}")
    if "kind" not in data:
        raise ConfigError(f"{prefix}.kind", f"missing required field (one of {list(TRAJECTORY_KINDS)})")
    if data["kind"] not in TRAJECTORY_KINDS:
        raise ConfigError(f"{prefix}.kind", f"must be one of {list(TRAJECTORY_KINDS)}, got {data['kind']!r}")
    fields = {k: v for k, v in data.items() if k != "kind"}
    fields.setdefault("dt", dt)
    spec = build_dataclass(SpiralSpec if data["kind"] == "spiral" else RegulationSpec, fields, prefix=prefix)
    if int(round(spec.dt * 1e9)) != int(round(dt * 1e9)):
        raise ConfigError(f"{prefix}.dt", f"must equal simulation.dt = {dt} s (one reference sample per plant "
                                          f"step), got {spec.dt}")
    return spec


def reference_sample(reference: Reference, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(eta_ref, nu_ref) of sample k, the last one held after the end (auv_eval.closed_loop.reference_sample)."""
    i = min(k, len(reference.t) - 1)
    return reference.eta[i], reference.nu[i]


def path_message(reference: Reference, max_poses: int, convention: str = "NED") -> Any:
    """nav_msgs/Path of the reference (stamps t_k, header t_0) as the runner's bag writes it (in ``convention``)."""
    n = len(reference.t)
    stamps = np.arange(n, dtype=np.int64) * reference.dt_ns if n > 1 else np.zeros(1, dtype=np.int64)
    return conv.eta_samples_to_path(reference.eta, stamps, header_stamp_ns=0, max_poses=max_poses,
                                    convention=convention)


class ReferenceNode:
    """Owns the rclpy node ``guidance``."""

    def __init__(self, context: Any) -> None:
        from rclpy.node import Node

        self.node = node = Node(NODE_NAME, context=context)
        try:
            self._setup(node)
        except BaseException:
            node.destroy_node()
            raise

    def _setup(self, node: Any) -> None:
        from nav_msgs.msg import Odometry, Path
        from auv_msgs_py.ros_runtime.sim_clock import StepClock, default_use_sim_time

        default_use_sim_time(node)
        self.step_clock = StepClock(node)
        self.run = Participant(node)
        self.common = common = declare_common(node)
        self.run.patience = common.step_timeout
        data = load_scenario(common.scenario_file)
        timing = read_section(data, "simulation", common.scenario_file, step_timing)
        dt = timing.dt_ns * 1e-9
        spec = read_section(data, "trajectory", common.scenario_file, lambda d: build_trajectory(d, dt))
        mode = declare_typed(node, "time_mode", "", "lockstep | realtime ('' = the scenario's)", True) or timing.time_mode
        if mode not in ("lockstep", "realtime"):
            raise ConfigError("time_mode", f"must be 'lockstep', 'realtime' or '', got {mode!r}")
        max_poses = declare_typed(node, "path_max_poses", DEFAULT_PATH_MAX_POSES, "poses in the path message", True)
        lead = declare_lead_parameters(node, mode, "sample k + lead_steps")
        self.poll_period = lead.poll_period
        self.pacing: LeadPacing | None = None
        self.lead = lead.lead
        self._next = 0  # next sample to publish (lead > 0)
        if max_poses < 2:
            raise ConfigError("path_max_poses", f"must be >= 2, got {max_poses}")
        self.time_mode = mode
        self.timing = timing
        try:
            self.reference = build_reference(spec)
        except ValueError as exc:
            raise ConfigError("trajectory", str(exc), common.scenario_file) from None
        frames = declare_frame_convention(node)
        self.encoder = OdometryEncoder(frames.world_frame, frames.body_frame, convention=frames.convention)
        self.path_pub = self.run.output(Path, topic_name("reference_path", common.topic_prefix),
                                        topic_qos("reference_path", mode))
        self.pub = self.run.output(Odometry, topic_name("reference_state", common.topic_prefix),
                                   topic_qos("reference_state", mode))
        self.path = path_message(self.reference, max_poses, frames.convention)
        self.sub: Any = None
        self._executor: Any = None

    @property
    def exit_code(self) -> int | None:
        return self.run.exit_code

    def finish(self) -> None:
        self.run.flush()

    def start(self, executor: Any) -> None:
        self._executor = executor
        self.path_pub.publish(self.path)
        rec = 1 if self.common.wait_for_recorder else 0
        who = "controller" + (" + recorder" if rec else "")
        self.run.open_gate(executor, [PublisherReaders(self.pub, 1 + rec, who, self.node if self.time_mode == "lockstep" else None)], self.common.startup_timeout,
                           self._subscribe)
        self.run.watch_upstream(executor)

    def _subscribe(self) -> None:
        from rosgraph_msgs.msg import Clock

        self.sub = self.run.input(Clock, topic_name("clock"), self._on_clock, topic_qos("clock", self.time_mode),
                                  upstream=True)
        if self.lead:
            self.pacing = LeadPacing(self._executor, self.sub, self.lead, self.poll_period)
            self._publish_through(self.lead - 1)

    def _publish_through(self, last: int) -> None:
        """Publish samples self._next .. min(last, N) (lead mode); stop after sample N."""
        for k in range(self._next, min(last, self.timing.n_steps) + 1):
            eta, nu = reference_sample(self.reference, k)
            self.pub.publish(self.encoder.encode(np.concatenate((eta, nu)), self.timing.time_ns(k)))
            self._next = k + 1
        if self._next > self.timing.n_steps:
            self.run.stop(EXIT_OK, f"published the last reference (k = {self.timing.n_steps}); exiting")

    def _on_clock(self, raw: bytes) -> None:
        try:
            t_ns = decode_clock_ns(raw)
        except ValueError as exc:
            self.node.get_logger().warning(f"ignoring /clock: {exc}", throttle_duration_sec=5.0)
            return
        k = self.timing.step_of(t_ns)
        if k is None:
            self.node.get_logger().warning(f"ignoring /clock {t_ns} ns: not on the step grid "
                                           f"(dt {self.timing.dt_ns} ns)", throttle_duration_sec=5.0)
            return
        self.step_clock.set(t_ns)
        if self.lead:
            self._publish_through(k + self.lead)
            if self.pacing is not None and self.run.exit_code is None:
                self.pacing.after_step(k)
            return
        eta, nu = reference_sample(self.reference, k)
        self.pub.publish(self.encoder.encode(np.concatenate((eta, nu)), t_ns))
        if k == self.timing.n_steps:
            self.run.stop(EXIT_OK, f"published the last reference (k = {k}); exiting")


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``reference_node``."""
    return run_node("reference_node", __doc__ or "", ReferenceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
