"""simulator_node (auv_sim): owns the plant, drives /clock and publishes the true vehicle state.

Run: ``ros2 run auv_sim simulator_node --ros-args -p scenario_file:=OUT/scenario.yaml`` (or
``python -m auv_sim.nodes.simulator_node ...``). Node name ``simulator``; it is the clock source, so
it does NOT use sim time. Core objects as the in-process runner builds them: auv_sim Vehicle and
Plant (integrator of the scenario), saturation at the actuators inside Plant.step, the authors'
noise variant (noise.mode authors) moves the plant's J(eta), g(eta) attitude by the noise sample;
the scenario's plant section perturbs the simulated plant only (plant_perturbation.build_plant, the
runner's constructor too).

Parameters (common ones: auv_msgs_py.ros_runtime.scenario_params):
  scenario_file (string, required), wait_for_recorder (false),
  startup_timeout (30.0 s), step_timeout (10.0 s)
  time_mode (string, ''): lockstep | realtime; '' = the scenario's simulation.time_mode
  realtime_factor (double, 1.0): realtime only, simulated seconds per wall second
  expected_odometry_readers (int, -1): lockstep start-up waits for this many readers of the true
      odometry; -1 = noise injector [+ controller when noise.mode is authors] [+ recorder]
  expected_clock_readers (int, -1): reliable /clock readers to wait for; -1 = reference node +
      disturbance injector [+ recorder]
  frame_convention (string, NED): NED | ENU, the convention of odometry/true and of the disturbance
      wrench it accepts (REP-103 frames odom_ned + base_link_frd, or odom + base_link); a wrench in
      another frame stops a lockstep run (exit 1), realtime ignores it
  wait_every_step (bool, false): lockstep, control_period > dt: also wait for the controller's
      (held) command on non-control steps (slower; keeps header-less command messages inside
      their step for a recorder that stamps them by /clock)
  publish_tf (bool, true): /tf + /tf_static of the true state (tf_publisher.py; needs tf2_msgs)
  realtime_priority (int, -1), realtime_gc (bool, true): realtime only, SCHED_FIFO priority of the
      process (-1 = 10, 0 = normal; a refusal by the OS is a warning) and the garbage collector run
      right after each tick (auv_msgs_py.ros_runtime.realtime_scheduling)

Topics: publishes /clock (rosgraph_msgs/Clock, t_k = k dt_ns) and <ns>/odometry/true
(nav_msgs/Odometry, odom_ned -> base_link_frd, pose in the world frame, twist in the body frame);
subscribes <ns>/thrusters/forces (std_msgs/Float64MultiArray, N, thruster order of the layout
label) and <ns>/disturbance/wrench (geometry_msgs/WrenchStamped, body frame).

Lockstep protocol (step semantics of docs/dev/scenario_contract.md):
  1. start-up gate: publish nothing until odometry/true and /clock have their readers (counts
     above) and both subscriptions have a publisher; the peers subscribe to their inputs only after
     their own outputs are matched, so this gate opens when the whole graph is connected;
  2. step k = 0 .. N: publish odometry/true x_k (the critical path) then /clock t_k (everything
     the controller publishes for step k follows both); wait for the disturbance wrench
     stamped t_k and, when the controller runs at k (k % (control_period / dt) == 0) or k = N, for
     the controller's command of step k (the (k + 1)-th thruster_forces message: the controller
     publishes exactly one per step, held values between its evaluations); otherwise hold the last
     command; then x_{k+1} = Plant.step(x_k, f_k, dt, tau_ext(t_k));
  3. after the sample and the inputs of step N: flush (wait until readers acknowledged), exit 0.
Realtime: tick k is due at t0 + k * dt / realtime_factor on the steady clock (absolute deadlines:
a late tick delays nothing after it); each tick publishes /clock t_k, x_k, then integrates with the
newest command and wrench received (zero before the first). A tick more than a period late (a
stall) publishes only the newest due sample: the plant integrates through the others with the
held command, so simulated time stays locked to the wall clock (rcl's timer would skip the missed
periods and let simulated time fall behind for good). Exits 0.2 s after publishing step N (so
lower-priority best-effort readers still take it); the log line counts the overruns, the samples
integrated through and the largest lateness.

Exit codes: 0 run complete (or SIGINT/SIGTERM); 2 bad scenario file or parameter (one line naming
the field); 3 peers not matched within startup_timeout or a step's inputs missing for step_timeout;
4 the state became non-finite (the runner's diverged_at; the last sample published is the last
finite one); 1 unexpected error.
"""
from __future__ import annotations

import sys
import time
from typing import Any, Sequence

import numpy as np

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.ros_runtime.cdr_codecs import (
    OdometryEncoder,
    ThrustArrayDecoder,
    decode_wrench_stamped,
    encode_clock,
)
from auv_msgs_py.ros_runtime.lockstep_gate import ClockReaders, PublisherReaders, SubscriptionWriters
from auv_msgs_py.ros_runtime.node_main import (
    EXIT_DIVERGED,
    EXIT_LOCKSTEP_TIMEOUT,
    EXIT_OK,
    EXIT_RUNTIME_ERROR,
    run_node,
)
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.realtime_scheduling import (
    PeriodicDeadlines,
    RealtimeLoop,
    declare_realtime_settings,
    node_logger,
)
from auv_msgs_py.ros_runtime.scenario_params import declare_frame_convention, declare_typed
from auv_msgs_py.ros_runtime.wire_conventions import wrench_from_numbers
from auv_msgs_py.ros_runtime.suite_node import SuiteNode
from auv_msgs_py.topics import topic_name

from ..plant_perturbation import build_plant
from ..vehicle import Vehicle
from ..step_semantics import measure, plant_step
from .scenario_sections import read_sim_scenario
from .tf_publisher import TfPublisher

NODE_NAME = "simulator"
#: s the realtime simulator keeps running after its last sample: a best-effort reader of lower
#: priority (recorder, monitor) still takes it from the shared-memory buffer, which goes away with
#: the process.
REALTIME_LINGER_S = 0.2


class SimulatorNode(SuiteNode):
    """Builds the rclpy node; the step logic lives here (composition keeps the Node API separate)."""

    NODE_NAME = NODE_NAME

    def _setup(self, node: Any) -> None:
        scenario = self.join_scenario(node, read_sim_scenario, follows_clock=False)
        sim, mode = scenario.simulation, self.time_mode
        factor = declare_typed(node, "realtime_factor", 1.0, "realtime: simulated s per wall s", True)
        if not factor > 0.0:
            raise ConfigError("realtime_factor", f"must be > 0, got {factor!r}")
        n_odom = declare_typed(node, "expected_odometry_readers", -1, "lockstep start-up readers of odometry/true", True)
        n_clock = declare_typed(node, "expected_clock_readers", -1, "lockstep start-up reliable /clock readers", True)
        self.wait_every_step = declare_typed(node, "wait_every_step", False,
                                             "lockstep: wait for the command on every step", True)
        self.realtime = declare_realtime_settings(node)
        self.realtime_factor = factor
        self.vehicle = Vehicle(scenario.vehicle)
        self.plant = build_plant(self.vehicle, sim.integrator, scenario.plant, sim.seed)
        self.noise = scenario.noise_model() if scenario.noise.mode == "authors" else None
        self.dt_ns = sim.dt_ns
        self.dt = self.dt_ns * 1e-9
        self.n_steps = sim.n_steps
        self.every = sim.control_every
        self.x = np.array(sim.initial_state, dtype=np.float64)
        rec = 1 if self.common.wait_for_recorder else 0
        authors = scenario.noise.mode == "authors"
        self.n_odom = n_odom if n_odom >= 0 else 1 + (1 if authors else 0) + rec
        self.n_clock = n_clock if n_clock >= 0 else 2 + rec
        self._who_odom = "noise injector" + (" + controller" if authors else "") + (" + recorder" if rec else "")
        self._who_clock = "reference node + disturbance injector" + (" + recorder" if rec else "")

        from geometry_msgs.msg import WrenchStamped
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from std_msgs.msg import Float64MultiArray

        frames = declare_frame_convention(node)
        self.convention = frames.convention
        self.wrench_frame = frames.body_frame.encode()
        self.odom_encoder = OdometryEncoder(frames.world_frame, frames.body_frame, convention=frames.convention)
        self.thrust_decoder = ThrustArrayDecoder(self.vehicle.allocation.names)
        publish_tf = declare_typed(node, "publish_tf", True, "publish /tf and /tf_static", True)
        self.tf = TfPublisher(node, frames.world_frame, frames.body_frame) if publish_tf else None
        self.odom_pub = self.run.output(Odometry, topic_name("odom_true"), topic_qos("odom_true", mode))
        self.clock_pub = self.run.output(Clock, topic_name("clock"), topic_qos("clock", mode))
        self.cmd_sub = self.run.input(Float64MultiArray, topic_name("thruster_forces"), self._on_command,
                                      topic_qos("thruster_forces", mode))
        self.dist_sub = self.run.input(WrenchStamped, topic_name("disturbance_wrench"), self._on_disturbance,
                                       topic_qos("disturbance_wrench", mode))
        self.k = -1  # step whose sample is published (-1: not started)
        self.held = np.zeros(self.vehicle.allocation.count)
        self.tau_ext = np.zeros(6)
        self.commands_received = 0
        self._commands: dict[int, list[float]] = {}
        self._wrenches: dict[int, tuple[float, ...]] = {}
        self._step_started = 0.0
        self._run_started = 0.0
        self._timer: Any = None
        self._summary = ""
        self._deadlines: PeriodicDeadlines | None = None
        self._loop: RealtimeLoop | None = None
        self._overruns = 0
        self._unpublished = 0
        self._max_late_ns = 0
        self._finished_at: float | None = None

    # ------------------------------------------------------------------ node_main protocol (exit_code, finish: SuiteNode)
    def start(self, executor: Any) -> None:
        self._executor = executor
        requirements = [
            PublisherReaders(self.odom_pub, self.n_odom, self._who_odom,
                             self.node if self.time_mode == "lockstep" else None),
            ClockReaders(self.node, self.clock_pub, self.n_clock, self._who_clock),
            SubscriptionWriters(self.cmd_sub, 1, "controller"),
            SubscriptionWriters(self.dist_sub, 1, "disturbance injector"),
        ]
        self.node.get_logger().info(
            f"{self.time_mode}: {self.n_steps + 1} samples, dt {self.dt_ns} ns, controller every {self.every} "
            f"step(s); waiting for peers")
        self.run.open_gate(executor, requirements, self.common.startup_timeout, self._on_gate_open)
        if self.time_mode == "lockstep":
            executor.add_idle_hook(self._watch_step)

    def _on_gate_open(self) -> None:
        self.node.get_logger().info("peers matched; publishing step 0")
        self._run_started = time.monotonic()
        if self.time_mode == "lockstep":
            self.k = 0
            self._publish_sample()
            self._advance()
        else:
            self._start_realtime()

    def _start_realtime(self) -> None:
        """Priority and GC pacing, then tick 0 now and a steady-clock timer for the deadlines after it."""
        from rclpy.clock import Clock, ClockType

        self._loop = self.realtime.start(self.time_mode, node_logger(self.node))
        period_ns = max(1, int(round(self.dt_ns / self.realtime_factor)))
        self.k = 0
        self._deadlines = PeriodicDeadlines(time.monotonic_ns(), period_ns)
        # rcl's timer keeps its own phase (next call = previous + period) but skips the periods it
        # missed; _tick asks the deadlines how many ticks are due and integrates through the missed ones.
        self._timer = self.node.create_timer(period_ns * 1e-9, self._tick,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._tick()

    # ------------------------------------------------------------------ inputs
    def _needs_command(self, k: int) -> bool:
        return k % self.every == 0 or self.wait_every_step or k == self.n_steps

    def _on_command(self, raw: bytes) -> None:
        index = self.commands_received
        self.commands_received += 1
        try:
            forces = self.thrust_decoder.decode(raw)
        except ValueError as exc:
            if self.time_mode == "lockstep":
                self.run.stop(EXIT_RUNTIME_ERROR, f"thruster command {index} is unusable: {exc}")
            return
        if self.time_mode == "realtime":
            self.held = np.array(forces, dtype=np.float64)
            return
        if self._needs_command(index):
            self._commands[index] = forces
            self._advance()

    def _on_disturbance(self, raw: bytes) -> None:
        try:
            stamp_ns, frame_id, values = decode_wrench_stamped(raw)
            if frame_id != self.wrench_frame:
                raise ValueError(f"frame_id {frame_id.decode(errors='replace')!r} is not the expected "
                                 f"{self.wrench_frame.decode()!r} ({self.convention})")
        except ValueError as exc:
            if self.time_mode == "lockstep":
                self.run.stop(EXIT_RUNTIME_ERROR, f"disturbance wrench is unusable: {exc}")
            return
        if self.convention != "NED":
            values = tuple(wrench_from_numbers(values, self.convention))
        if self.time_mode == "realtime":
            self.tau_ext = np.array(values, dtype=np.float64)
            return
        self._wrenches[stamp_ns] = values
        self._advance()

    # ------------------------------------------------------------------ stepping
    def _publish_sample(self) -> None:
        k = self.k
        t_ns = k * self.dt_ns
        if self.time_mode != "lockstep":
            # /clock first: every message of step k is then published after /clock t_k (a recorder
            # stamps header-less messages by the /clock before them), whatever the reference lead.
            self.clock_pub.publish(encode_clock(t_ns))
            self.odom_pub.publish(odom := self.odom_encoder.encode(self.x, t_ns))
            if self.tf is not None:
                self.tf.publish(odom)
            self._step_started = time.monotonic()
            return
        # lockstep: x_k first, it is on the critical path (noise -> controller -> command); /clock t_k
        # feeds the reference and disturbance nodes, which run ahead (lead_steps), so it can follow.
        # The recorder gives header-less messages their step by sequence pairing with the stamped
        # thrust record, and uses x_k as well as /clock as its time reference (recorder_node.py).
        self.odom_pub.publish(odom := self.odom_encoder.encode(self.x, t_ns))
        self.clock_pub.publish(encode_clock(t_ns))
        if self.tf is not None:
            self.tf.publish(odom)
        self._step_started = time.monotonic()
        # an input this step does not wait for (already buffered, or a command on a hold step) is
        # taken when the process wakes anyway instead of waking it (lean_executor.set_wakes)
        self._executor.set_wakes(self.dist_sub, t_ns not in self._wrenches)
        self._executor.set_wakes(self.cmd_sub, self._needs_command(k) and k not in self._commands)

    def _integrate(self, k: int, tau_ext: np.ndarray) -> bool:
        """x_{k+1} from x_k (False and exit code 4 if it is not finite)."""
        attitude = None
        if self.noise is not None:
            attitude = measure(self.noise, k, self.x, "authors", None).attitude_for_model
        x_next = plant_step(self.plant, self.x, self.held, self.dt, tau_ext, attitude)
        if not np.all(np.isfinite(x_next)):
            self.run.stop(EXIT_DIVERGED, f"the state became non-finite integrating step {k} "
                                         f"(t = {k * self.dt_ns * 1e-9:.6f} s); run stopped (diverged)")
            return False
        self.x = x_next
        return True

    def _advance(self) -> None:
        """Integrate every step whose inputs are complete (lockstep)."""
        while self.k >= 0 and self.run.exit_code is None:
            k = self.k
            t_ns = k * self.dt_ns
            need = self._needs_command(k)
            if (need and k not in self._commands) or t_ns not in self._wrenches:
                return
            tau_ext = np.array(self._wrenches.pop(t_ns), dtype=np.float64)
            if need:
                forces = self._commands.pop(k)
                if k % self.every == 0:
                    self.held = np.array(forces, dtype=np.float64)
            if k == self.n_steps:
                wall = time.monotonic() - self._run_started
                self.run.stop(EXIT_OK, f"lockstep run complete: {self.n_steps + 1} samples in {wall:.3f} s wall "
                                       f"({self.n_steps / wall if wall > 0 else float('inf'):.0f} steps/s)")
                return
            if not self._integrate(k, tau_ext):
                return
            self.k = k + 1
            self._publish_sample()

    def _tick(self) -> None:
        """Realtime: publish x_k at its deadline, then integrate with the newest command and wrench.

        A tick that comes more than a period late (the process or the machine stalled) does not publish
        the samples whose deadlines passed meanwhile: the plant integrates through them with the held
        command and the newest sample goes out, so simulated time stays locked to the wall clock and
        the chain is not handed a burst of stale samples."""
        assert self._deadlines is not None
        if self._finished_at is not None:
            if time.monotonic() - self._finished_at >= REALTIME_LINGER_S:
                self.run.stop(EXIT_OK, self._summary)
            return
        now = time.monotonic_ns()
        due = self._deadlines.take(now)
        if due == 0 or self.run.exit_code is not None:
            return
        oldest_due = self._deadlines.deadline_ns(self._deadlines.next_tick - due)
        self._max_late_ns = max(self._max_late_ns, now - oldest_due)
        skip = min(due - 1, self.n_steps - self.k)
        if skip:
            self._overruns += 1
            self._unpublished += skip
        for _ in range(skip):
            if not self._integrate(self.k, self.tau_ext):
                return
            self.k += 1
        self._publish_sample()
        k = self.k
        if k == self.n_steps:
            self._finished_at = time.monotonic()
            self._summary = (f"realtime run complete: {self.n_steps + 1 - self._unpublished} of "
                             f"{self.n_steps + 1} samples published; {self._overruns} overrun(s) (a tick more "
                             f"than a period late) integrated through {self._unpublished} sample(s); largest "
                             f"lateness {self._max_late_ns * 1e-6:.2f} ms")
            return
        if self._integrate(k, self.tau_ext):
            self.k = k + 1
        if self._loop is not None:
            self._loop.after_step()

    def _watch_step(self) -> None:
        if self.k < 0 or self.run.exit_code is not None:
            return
        waited = time.monotonic() - self._step_started
        if waited <= self.common.step_timeout:
            return
        k = self.k
        missing = []
        if self._needs_command(k) and k not in self._commands:
            missing.append(f"the controller's command (received {self.commands_received} of {k + 1} messages)")
        if k * self.dt_ns not in self._wrenches:
            missing.append(f"the disturbance wrench stamped {k * self.dt_ns} ns")
        self.run.stop(EXIT_LOCKSTEP_TIMEOUT, f"lockstep step {k} (t = {k * self.dt_ns * 1e-9:.6f} s) waited "
                                             f"{waited:.1f} s for: {'; '.join(missing) or 'inputs'}")


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = SimulatorNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``simulator_node``."""
    return run_node("simulator_node", __doc__ or "", SimulatorNode, argv)


if __name__ == "__main__":
    sys.exit(main())
