"""noise_node (auv_sim): true odometry -> measured odometry through the scenario's seeded noise model.

Run: ``ros2 run auv_sim noise_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node name
``noise_injector``, on sim time unless ``-p use_sim_time:=false``. The model is auv_sim.sensor_noise
as the scenario's ``noise`` section gives it: ``none`` (pass-through), ``gaussian`` (per-axis std,
bias, dropout) or ``paper`` (MODEL.md section 4: ONE N(0, 1) draw per step, times the gain, added to
all six eta components); seed = simulation.seed, and each sample's draws depend only on (seed, k),
so the output is the same in every run and process. Modes: ``sensor`` publishes what the
controller's feedback uses (a dropped sample repeats the previous measurement); ``authors``
publishes the noisy sample itself (the controller then takes its feedback from the true odometry
and only the heading position from this topic, MODEL.md section 4).

Parameters: scenario_file (required), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout (unused here), time_mode ('' = the scenario's),
frame_convention (NED | ENU, default NED): the convention of both odometry topics (REP-103 frames
odom_ned + base_link_frd or odom + base_link); the noise is applied to the NED/FRD state.
realtime_priority (int, -1), realtime_gc (bool, true): realtime only, SCHED_FIFO priority of the
process (-1 = 10, 0 = normal; a refusal by the OS is a warning) and the garbage collector run right
after each forwarded sample (auv_msgs_py.ros_runtime.realtime_scheduling).

Topics: subscribes <ns>/odometry/true; publishes <ns>/odometry/measured (nav_msgs/Odometry,
same stamp t_k and frames; pose/twist covariance = the model's covariance(): diagonal std^2 for
gaussian, gain^2 * ones(6, 6) on the pose for paper (one shared draw), zero for none; without a noise model
the true odometry's bytes are forwarded unchanged).

Angles: odometry carries a quaternion, so the true yaw arrives wrapped to (-pi, pi]; the node
continues the angles from the previous sample (from simulation.initial_state at the start) so the
noise is added to the plant's unwrapped angles exactly as the in-process runner does.

Lockstep: publishes nothing and does not subscribe until odometry/measured has its readers
(controller, or the estimator when the scenario's is on [+ recorder]); ends by itself (exit 0) after publishing sample N, or when the
simulator's publisher has been gone for 1 s. Exit codes: 0, 2 (bad file / parameter), 3 (readers
not matched within startup_timeout), 1 (unexpected).
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

import numpy as np

from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
from auv_msgs_py.ros_runtime.cdr_codecs import OdometryEncoder, decode_step_odometry
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_OK, run_node
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.realtime_scheduling import RealtimeLoop, declare_realtime_settings, node_logger
from auv_msgs_py.ros_runtime.scenario_params import declare_frame_convention
from auv_msgs_py.ros_runtime.suite_node import SuiteNode
from auv_msgs_py.topics import topic_name

from ..step_semantics import published_measurement
from .scenario_sections import read_sim_scenario

NODE_NAME = "noise_injector"


class NoiseNode(SuiteNode):
    """Owns the rclpy node ``noise_injector`` and the per-sample measurement."""

    NODE_NAME = NODE_NAME

    def _setup(self, node: Any) -> None:
        from nav_msgs.msg import Odometry

        scenario = self.join_scenario(node, read_sim_scenario)
        sim, mode = scenario.simulation, self.time_mode
        self.realtime = declare_realtime_settings(node)
        self._loop: RealtimeLoop | None = None
        self.noise = scenario.noise_model()
        self.noise_mode = scenario.noise.mode
        self.reader = "estimator" if scenario.estimator.enabled else "controller"
        pose_cov, twist_cov = self.noise.covariance() if self.noise is not None else (np.zeros((6, 6)), np.zeros((6, 6)))
        self.dt_ns = sim.dt_ns
        self.n_steps = sim.n_steps
        self.continuity = AngleContinuity(sim.initial_state[3:6])
        self._last: np.ndarray | None = None
        frames = declare_frame_convention(node)
        self.convention = frames.convention
        self.frames = (frames.world_frame, frames.body_frame)  # of both topics (topics.py: the same frames)
        self.encoder = OdometryEncoder(frames.world_frame, frames.body_frame, pose_cov, twist_cov,
                                       convention=frames.convention)
        # Without a noise model the measurement is the true state: the received bytes are exactly what
        # the encoder would write (same frames, zero covariance), and forwarding them skips a lossy
        # quaternion -> angles -> quaternion round trip.
        self.forward = self.noise is None
        self.pub = self.run.output(Odometry, topic_name("odom_measured"),
                                   topic_qos("odom_measured", mode))
        self.sub: Any = None

    def start(self, executor: Any) -> None:
        rec = 1 if self.common.wait_for_recorder else 0
        who = self.reader + (" + recorder" if rec else "")
        self.run.open_gate(executor, [PublisherReaders(self.pub, 1 + rec, who, self.node if self.time_mode == "lockstep" else None)], self.common.startup_timeout,
                           self._subscribe)
        self.run.watch_upstream(executor)

    def _subscribe(self) -> None:
        from nav_msgs.msg import Odometry

        self.sub = self.run.input(Odometry, topic_name("odom_true"), self._on_true,
                                  topic_qos("odom_true", self.time_mode), upstream=True)
        self._loop = self.realtime.start(self.time_mode, node_logger(self.node))

    def _on_true(self, raw: bytes) -> None:
        self._measure(raw)
        if self._loop is not None:
            self._loop.after_step()  # realtime: the measurement is out, the next sample a period away

    def _measure(self, raw: bytes) -> None:
        try:
            sample, k = decode_step_odometry(raw, *self.frames, self.dt_ns)
        except ValueError as exc:
            self.node.get_logger().warning(f"ignoring true odometry: {exc}", throttle_duration_sec=5.0)
            return
        if self.forward:
            self.pub.publish(raw)
            self.step_clock.set(sample.stamp_ns)  # after the critical-path publish: only logs read it
            if k == self.n_steps:
                self.run.stop(EXIT_OK, f"published the last sample (k = {k}); exiting")
            return
        x_true = np.array(self.continuity.apply(sample.state_list(self.convention)), dtype=np.float64)
        x_pub = published_measurement(self.noise, k, x_true, self.noise_mode, self._last)
        if self.noise_mode == "sensor":
            self._last = x_pub
        self.pub.publish(self.encoder.encode(x_pub, sample.stamp_ns))
        self.step_clock.set(sample.stamp_ns)
        if k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the last sample (k = {k}); exiting")


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = NoiseNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``noise_node``."""
    return run_node("noise_node", __doc__ or "", NoiseNode, argv)


if __name__ == "__main__":
    sys.exit(main())
