"""estimator_node (auv_sim): measured odometry + applied thrusts -> filtered odometry (the scenario's EKF).

Run: ``ros2 run auv_sim estimator_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node name
``estimator``, on sim time unless ``-p use_sim_time:=false``. A thin adapter over
auv_sim.estimator_stage.FeedbackEstimator, the stage the in-process runner calls: estimate k is
predict(f_{k-1}, dt) + update(z_k) of the EKF on the scenario's (nominal) vehicle, the first sample
starting the filter at the measured pose. A scenario whose ``estimator`` section is off leaves
nothing to do: the node says so and exits 0.

Parameters: scenario_file (required), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout, time_mode ('' = the scenario's), frame_convention (NED | ENU,
of all three topics).

Topics (relative to the namespace, /auv by default): subscribes odometry/measured (nav_msgs/Odometry) and thrusters/forces
(std_msgs/Float64MultiArray: the saturated forces the plant applies; the controller publishes one
per step, so message k is the command of step k); publishes odometry/filtered
(nav_msgs/Odometry, stamp t_k and the measured odometry's frames, covariance = the pose and twist
blocks of the filter's P). Angles are continued from simulation.initial_state as the noise injector
does; the estimate's own angles are continuous.

Lockstep: estimate k is made once measurement k and command k - 1 are both in (they come over
different connections, so either may arrive first). The thrust subscription exists from the start
(the controller's start-up gate counts this reader), the measured one only after odometry/filtered
has its readers (controller [+ recorder]). Ends (exit 0) after publishing sample N, or when the noise
injector's publisher has been gone for 1 s; a non-finite estimate stops it with exit 4 (the
in-process runner stops the run there as diverged). Realtime: each measurement is fused at once with
the newest command (zero before the first). Exit codes: 0, 1, 2 (bad file / parameter), 3, 4.
"""
from __future__ import annotations

import math
import sys
from typing import Any, Sequence

import numpy as np

from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
from auv_msgs_py.ros_runtime.cdr_codecs import OdometryEncoder, ThrustArrayDecoder, decode_step_odometry
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_DIVERGED, EXIT_OK, EXIT_RUNTIME_ERROR, run_node
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import declare_frame_convention
from auv_msgs_py.ros_runtime.suite_node import SuiteNode
from auv_msgs_py.topics import topic_name

from ..vehicle import Vehicle
from .scenario_sections import read_sim_scenario

NODE_NAME = "estimator"


class EstimatorNode(SuiteNode):
    """Owns the rclpy node ``estimator``; pairs measurement k with command k - 1 and publishes estimate k."""

    NODE_NAME = NODE_NAME

    def _setup(self, node: Any) -> None:
        from nav_msgs.msg import Odometry
        from std_msgs.msg import Float64MultiArray

        scenario = self.join_scenario(node, read_sim_scenario)
        sim = scenario.simulation
        vehicle = Vehicle(scenario.vehicle)
        self.stage = scenario.estimator.stage(vehicle, sim.dt_ns * 1e-9, np.array(sim.initial_state))
        self.dt_ns, self.n_steps = sim.dt_ns, sim.n_steps
        self.continuity = AngleContinuity(sim.initial_state[3:6])
        frames = declare_frame_convention(node)
        self.convention, self.frames = frames.convention, (frames.world_frame, frames.body_frame)
        self.encoder = OdometryEncoder(frames.world_frame, frames.body_frame, convention=frames.convention)
        self.decoder = ThrustArrayDecoder(vehicle.allocation.names)
        self.commands: dict[int, np.ndarray] = {}  # command index -> forces (lockstep: until used)
        self.commands_received = 0
        self.held = np.zeros(vehicle.allocation.count)  # realtime: the newest command
        self.pending: dict[int, np.ndarray] = {}  # measured sample k -> z_k, waiting for command k - 1
        self.next_k = 0
        self.pub = self.run.output(Odometry, topic_name("odom_filtered"),
                                   topic_qos("odom_filtered", self.time_mode))
        self.cmd_sub = self.run.input(Float64MultiArray, topic_name("thruster_forces"), self._on_command,
                                      topic_qos("thruster_forces", self.time_mode))
        self.sub: Any = None

    def start(self, executor: Any) -> None:
        if self.stage is None:
            self.run.stop(EXIT_OK, "the scenario's estimator is off: nothing to estimate; exiting")
            return
        rec = 1 if self.common.wait_for_recorder else 0
        lockstep_node = self.node if self.time_mode == "lockstep" else None
        self.run.open_gate(executor, [PublisherReaders(self.pub, 1 + rec, "controller" + (" + recorder" if rec else ""),
                                                       lockstep_node)], self.common.startup_timeout, self._subscribe)
        self.run.watch_upstream(executor)

    def _subscribe(self) -> None:
        from nav_msgs.msg import Odometry

        self.sub = self.run.input(Odometry, topic_name("odom_measured"), self._on_measured,
                                  topic_qos("odom_measured", self.time_mode), upstream=True)

    def _on_command(self, raw: bytes) -> None:
        index = self.commands_received
        self.commands_received += 1
        try:
            forces = np.array(self.decoder.decode(raw), dtype=np.float64)
        except ValueError as exc:
            if self.time_mode == "lockstep":
                self.run.stop(EXIT_RUNTIME_ERROR, f"thruster command {index} is unusable: {exc}")
            return
        if self.time_mode == "realtime":
            self.held = forces
            return
        self.commands[index] = forces
        self._drain()

    def _on_measured(self, raw: bytes) -> None:
        try:
            sample, k = decode_step_odometry(raw, *self.frames, self.dt_ns)
        except ValueError as exc:
            self.node.get_logger().warning(f"ignoring measured odometry: {exc}", throttle_duration_sec=5.0)
            return
        z = np.array(self.continuity.apply(sample.state_list(self.convention)), dtype=np.float64)
        if self.time_mode == "realtime":
            self._publish(k, z, self.held)
            return
        self.pending[k] = z
        self._drain()

    def _drain(self) -> None:
        """Lockstep: publish every estimate whose measurement and previous command are both in, in order."""
        while self.next_k in self.pending and self.commands_received >= self.next_k and self.run.exit_code is None:
            k = self.next_k
            self._publish(k, self.pending.pop(k), self.commands.pop(k - 1, None))
            self.next_k = k + 1

    def _publish(self, k: int, z: np.ndarray, thrusts: np.ndarray | None) -> None:
        x_hat = self.stage.estimate(z, thrusts)
        if not all(map(math.isfinite, x_hat.tolist())):
            self.run.stop(EXIT_DIVERGED, f"the estimate of step {k} is not finite; stopping")
            return
        stamp_ns = k * self.dt_ns
        self.pub.publish(self.encoder.encode_with_covariance(x_hat, stamp_ns, *self.stage.covariance_blocks()))
        self.step_clock.set(stamp_ns)
        if k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the last estimate (k = {k}); exiting")


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = EstimatorNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``estimator_node``."""
    return run_node("estimator_node", __doc__ or "", EstimatorNode, argv)


if __name__ == "__main__":
    sys.exit(main())
