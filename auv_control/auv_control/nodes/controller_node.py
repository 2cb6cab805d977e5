"""controller_node (auv_control): LQR / MRAC / MRAFC as a lifecycle node with arming, emergency stop,
input watchdog and /diagnostics: the suite's controller and a drop-in for a vehicle stack
(docs/drop_in.md).

Run (suite): ``ros2 run auv_control controller_node --ros-args -p scenario_file:=OUT/scenario.yaml
-p autostart:=true``. Run (vehicle): ``ros2 run auv_control controller_node --ros-args --params-file
auv_control/config/drop_in_example.yaml``. Node name ``controller`` (rclpy.lifecycle.LifecycleNode).
The laws are auv_control.make_controller(name, Vehicle, controller options); all three are built
at configuration. The decisions live in pure modules: control_logic.py (steps, holds, switches),
auv_control.safety (validation, watchdog, arming, fault/resume policy, output guard).

Parameters (read and validated by controller_params.py). Design: scenario_file (resolved
scenario) and/or vehicle_file (vehicle YAML, auv_sim/config/vehicle_template.yaml; replaces the
scenario's vehicle), controller_file
(controller options YAML; default the scenario's section or auv_control/config/controllers.yaml),
controller (lqr | mrac | mrafc; may be set at run time: the new law starts at the next evaluation
from that step's measured state), reference_heading / reference_velocity ('' | authors | guidance,
'' | zero | feedforward for every law), unwrap_reference (false).
Timing: time_mode ('' = the scenario's; realtime without a scenario), control_period (s; 0 = the
scenario's, 0.05 without one), use_sim_time (default true with a scenario, false without), plus
topic_prefix ('/auv'), wait_for_recorder, startup_timeout, step_timeout; realtime_priority (int, -1)
and realtime_gc (bool, true), declared by auv_msgs_py.ros_runtime.realtime_scheduling: in realtime,
from activation on, SCHED_FIFO priority of the process (-1 = 10 with a scenario, 0 = normal
scheduling without one: a vehicle opts in; if the OS refuses, a warning and normal priority) and
the garbage collector run right after each command instead of in the middle of a step.
Frames: frame_convention (NED | ENU, default NED), world_frame_id / body_frame_id ('' = odom_ned /
base_link_frd or odom / base_link). Inputs must carry exactly these ids; others are rejected.
Safety: autostart (false; true = configure, activate and arm at start: suite runs),
odometry_timeout (0.5 s), reference_timeout (1.0 s, 0 = never stale), max_position (1e4 m),
max_linear_velocity (20 m/s), max_angular_velocity (20 rad/s), quaternion_norm_tolerance (1e-3),
future_tolerance (0.1 s), estop_topic ('~/estop', std_msgs/Bool), input_qos ('' | reliable).
Outputs: wrench_output ('' = demand in lockstep, achieved in realtime), thruster_names,
thruster_topic_pattern, model_name ('auv'), publish_cmd_thrust (true), diagnostics_period (s; -1 =
1 s, none in lockstep autostart runs so suite bags stay as they were), hardware_id.

Services: ~/arm (std_srvs/SetBool: true arms, false disarms and clears a latched emergency stop),
~/emergency_stop (std_srvs/Trigger: zero thrust, latched until disarmed and armed again), the
lifecycle services (~/change_state, ~/get_state, ...). Topic ~/estop (std_msgs/Bool, reliable, true =
e-stop). In realtime a zero command also goes out at once on disarm, deactivation and process exit.

Authority: nothing is published until the node is configured and active; while active and not
armed, emergency-stopped, or while the watchdog reports a fault (an input missing, invalid -- wrong
frame id, NaN/Inf, beyond the limits, zero or non-unit quaternion, stamp in the future -- or older
than its timeout in the node clock) every output carries zero thrust; the law is then not
evaluated (nothing integrates or adapts) and restarts from the measured state when commands
resume. Every published value passes the output guard (finite, within the thruster limits).
/diagnostics (diagnostic_msgs/DiagnosticArray): state, fault, active controller, loop rate,
saturation fraction, input counts; every diagnostics_period and at once on a state change.

Topics (auv_msgs_py.topics): subscribes <prefix>/odometry/measured and <prefix>/guidance/reference
(and <prefix>/odometry/true in the authors' noise mode: feedback on the true state, heading from
the measured position, MODEL.md section 4); publishes the command topics of command_outputs.py
(thrust vector, WrenchStamped <prefix>/thruster_manager/input_stamped, stamped thrust record,
per-thruster cmd_thrust, controller internals). Standard remapping (--ros-args -r FROM:=TO) works.

Lockstep (suite): inputs are paired by stamp t_k; the law runs when k % (control_period / dt) == 0,
the last output is published again in between, exactly one message per topic and step (the
simulator counts the thruster messages); subscriptions are created only after thrusters/forces
has its readers; ends by itself (exit 0) after step N or when its inputs' publishers are gone for
1 s. Realtime: every feedback message (measured odometry; the true one in the authors' mode) is
evaluated at once with the newest reference: zero thrust at once if anything is wrong, else the
law runs (once per control_period of feedback stamps; stamped like its feedback); a control timer
(steady clock, control_period) re-evaluates when no message arrives, so stale data is detected
within one period; zero commands repeat every period, a held law command when nothing went out
for 1.5 periods (an input flood cannot flood the thrusters). Measured angles are continued across
the quaternion's wrap.
Exit codes: 0, 2 (bad file / parameter, or the selected law cannot be built), 3 (readers not
matched within startup_timeout), 1 (unexpected).
"""
from __future__ import annotations

import sys
import time
from typing import Any, Sequence

import numpy as np
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from auv_msgs_py import conversions as conv
from auv_msgs_py.frames import unwrap_to
from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
from auv_msgs_py.ros_runtime.cdr_codecs import OdometrySample, decode_odometry
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_CONFIG_ERROR, EXIT_OK, NodeExit, run_node
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.realtime_scheduling import (
    DEFAULT_PRIORITY,
    RealtimeLoop,
    declare_realtime_settings,
    node_logger,
)
from auv_msgs_py.ros_runtime.sim_clock import StepClock
from auv_msgs_py.ros_runtime.wire_conventions import state_from_odometry_values
from auv_msgs_py.topics import topic_name
from auv_sim.vehicle import Vehicle

from ..controller_factory import CONTROLLER_NAMES, make_controller
from ..safety.diagnostics_report import report
from ..safety.input_validation import MALFORMED, OFF_GRID, InputProblem, input_problem
from ..safety.supervisor import SafetySupervisor, Verdict
from ..safety.watchdog import Watchdog
from .command_outputs import CommandOutputs
from .control_logic import Action, ControlDecisions, Decision, StepAssembler
from .controller_params import read_settings

NODE_NAME = "controller"


class _Held:
    """The output being published: the law's ControllerOutput and the name of the law that made it."""

    __slots__ = ("output", "law")

    def __init__(self, output: Any, law: str) -> None:
        self.output = output
        self.law = law


class ControllerNode(LifecycleNode):
    """The lifecycle controller node (see the module doc)."""

    def __init__(self, context: Any) -> None:
        super().__init__(NODE_NAME, context=context)
        try:
            self._setup()
        except BaseException:
            self.destroy_node()
            raise

    # ------------------------------------------------------------------ construction: read and validate
    def _setup(self) -> None:
        self.run = Participant(self)
        self.settings = s = read_settings(self)
        # the suite's simulated chain runs at SCHED_FIFO by default; a vehicle's controller opts in
        self.realtime = declare_realtime_settings(self, DEFAULT_PRIORITY if s.common.scenario_file is not None else 0)
        self._loop: RealtimeLoop | None = None
        self.common = s.common
        self.run.patience = s.common.step_timeout
        self.time_mode = s.time_mode
        self.lockstep = s.time_mode == "lockstep"
        self.step_clock = StepClock(self) if self.lockstep else None
        self.autostart = s.autostart
        self.vehicle = Vehicle(s.vehicle)
        self.law_config = s.law_config
        self.convention = s.frames.convention
        self.decisions = ControlDecisions(control_every=s.control_every if self.lockstep else 1,
                                          current=s.controller, known=CONTROLLER_NAMES)
        self.authors_mode = s.authors_mode
        self.dt_ns = s.dt_ns
        self.n_steps = s.n_steps
        self.initial_state = s.initial_state if s.initial_state is not None else np.zeros(12)
        self.continuity = AngleContinuity(self.initial_state[3:6])
        self.laws: dict[str, Any] = {}
        self.unavailable: dict[str, str] = {}
        self.held: _Held | None = None
        self.inputs: list[Any] = []
        self.outputs: CommandOutputs | None = None
        self._executor: Any = None
        self._gate_opened = False
        self._configure_error = ""
        self.kinds = ("true", "measured", "reference") if self.authors_mode else ("measured", "reference")
        self.feedback_kind = "true" if self.authors_mode else "measured"
        self.assembler = StepAssembler(self.kinds, lockstep=self.lockstep, trigger=self.feedback_kind)
        odom_timeout = s.odometry_timeout_ns
        self.watchdog = Watchdog(self.kinds, {"true": odom_timeout, "measured": odom_timeout,
                                              "reference": s.reference_timeout_ns} if self.authors_mode else
                                 {"measured": odom_timeout, "reference": s.reference_timeout_ns},
                                 s.limits.max_future_ns)
        self.supervisor = SafetySupervisor(self.watchdog, law_ready=s.law_ready)
        # realtime: newest valid sample per kind, the continued feedback state (stamp, x)
        self._latest: dict[str, OdometrySample | None] = {k: None for k in self.kinds}
        self._feedback: tuple[int, np.ndarray] | None = None
        self._last_compute_ns = -(2**62)
        self._last_publish = 0.0
        self._last_verdict = Verdict.SILENT
        self._ticks = 0
        self._warned: dict[str, float] = {}
        self._diag_pub: Any = None
        self._create_services()
        if s.diagnostics_period > 0:
            self._create_diagnostics(s.diagnostics_period)
        if not self.lockstep:
            from rclpy.clock import Clock, ClockType

            self._timer = self.create_timer(s.control_period_ns * 1e-9, self._tick,
                                            clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.add_on_set_parameters_callback(self._on_set_parameters)

    def _create_services(self) -> None:
        from std_msgs.msg import Bool
        from std_srvs.srv import SetBool, Trigger

        self.create_service(SetBool, "~/arm", self._on_arm)
        self.create_service(Trigger, "~/emergency_stop", self._on_estop_service)
        if self.settings.estop_topic:
            from rclpy.qos import QoSProfile, ReliabilityPolicy

            self.create_subscription(Bool, self.settings.estop_topic, self._on_estop_topic,
                                     QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))

    def _create_diagnostics(self, period: float) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from rclpy.clock import Clock, ClockType

        self._diag_pub = self.create_publisher(DiagnosticArray, topic_name("diagnostics"),
                                               topic_qos("diagnostics", "realtime"))
        self.create_timer(period, lambda: self._publish_diagnostics(periodic=True),
                          clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ------------------------------------------------------------------ node_main protocol
    @property
    def exit_code(self) -> int | None:
        return self.run.exit_code

    def finish(self) -> None:
        """At exit (node_main): realtime commands zero once more, so the thrusters are not left on the
        last command; then wait until reliable readers acknowledged everything."""
        self._zero_now()
        if self._loop is not None:
            self._loop.stop()
        self.run.flush()

    def start(self, executor: Any) -> None:
        self._executor = executor
        if self.lockstep:
            self.run.watch_upstream(executor)
        if self.autostart:
            self.trigger_configure()
            if not self.laws:
                raise NodeExit(EXIT_CONFIG_ERROR, f"configuration failed: {self._configure_error}")
            self.trigger_activate()
        self._publish_diagnostics()

    # ------------------------------------------------------------------ parameters and services
    def _on_set_parameters(self, params: list[Any]) -> Any:
        from rcl_interfaces.msg import SetParametersResult

        for p in params:
            if p.name != "controller":
                continue
            value = p.value
            if not isinstance(value, str):
                return SetParametersResult(successful=False, reason="controller must be a string")
            if value in self.unavailable:
                return SetParametersResult(successful=False,
                                           reason=f"controller {value!r} is unavailable: {self.unavailable[value]}")
            reason = self.decisions.request_switch(value)
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _on_arm(self, request: Any, response: Any) -> Any:
        response.success, response.message = self.supervisor.arm(bool(request.data))
        self.get_logger().info(f"~/arm {bool(request.data)}: {response.message}")
        self._sync_decisions()
        if not request.data:
            self._zero_now()
        self._publish_diagnostics_on_change()
        return response

    def _on_estop_service(self, request: Any, response: Any) -> Any:
        response.success, response.message = True, self._estop("~/emergency_stop")
        return response

    def _on_estop_topic(self, msg: Any) -> None:
        if msg.data:
            self._estop(self.settings.estop_topic)

    def _estop(self, source: str) -> str:
        message = self.supervisor.emergency_stop()
        self.get_logger().error(f"{source}: {message}")
        self._sync_decisions()
        self._zero_now()
        self._publish_diagnostics_on_change()
        return message

    def _zero_now(self) -> None:
        """Realtime: command zero at once (lockstep publishes exactly one message per step: the next one is zero)."""
        if not self.lockstep and self.outputs is not None and self.supervisor.arming.active:
            self._published(self.outputs.publish_zero(self.get_clock().now().nanoseconds))

    def _sync_decisions(self) -> None:
        self.decisions.active = self.supervisor.arming.active
        self.decisions.armed = self.supervisor.arming.may_command

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, state: Any) -> Any:
        self._configure_error = ""
        selected = self.decisions.current
        for name in (selected, *[n for n in CONTROLLER_NAMES if n != selected]):
            try:
                law = make_controller(name, self.vehicle, self.law_config)
                law.reset(self.initial_state)
                self.laws[name] = law
            except Exception as exc:  # noqa: BLE001 - a law that cannot be built is refused, not fatal
                self.unavailable[name] = f"{type(exc).__name__}: {exc}"
                if name == selected:
                    self._configure_error = f"controller {name!r} cannot be built: {self.unavailable[name]}"
                    self.get_logger().error(self._configure_error)
                    self.laws.clear()
                    return TransitionCallbackReturn.FAILURE
        for name, why in self.unavailable.items():
            self.get_logger().warning(f"controller {name!r} unavailable for run-time switching: {why}")
        s = self.settings
        self.outputs = CommandOutputs(self.run, self.vehicle.allocation, s.common.topic_prefix, self.time_mode,
                                      s.cmd_topics if s.publish_cmd_thrust else (),
                                      s.frames.child_frame_id.decode(), self.convention, s.wrench_output)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: Any) -> Any:
        result = super().on_activate(state)  # enables the lifecycle publishers
        self.supervisor.activate(auto_arm=self.autostart)
        self._sync_decisions()
        if not self._gate_opened and self._executor is not None:
            if self.lockstep:
                self._open_gate()
            else:
                self._subscribe()  # realtime: no peers to wait for (a vehicle need not read every output)
        self._publish_diagnostics_on_change()
        return result

    def on_deactivate(self, state: Any) -> Any:
        self._zero_now()
        self.supervisor.deactivate()
        self._sync_decisions()
        self._publish_diagnostics_on_change()
        return super().on_deactivate(state)

    def on_cleanup(self, state: Any) -> Any:
        self._destroy_io()
        self.laws.clear()
        self.unavailable.clear()
        self.held = None
        self.decisions.has_output = False
        self.supervisor.need_reset = True
        self._publish_diagnostics_on_change()
        return super().on_cleanup(state)

    def on_shutdown(self, state: Any) -> Any:
        self._zero_now()
        self.supervisor.deactivate()
        self._sync_decisions()
        self._destroy_io()
        return super().on_shutdown(state)

    # ------------------------------------------------------------------ topics
    def _open_gate(self) -> None:
        assert self.outputs is not None
        pubs = self.outputs.pubs
        rec = 1 if self.common.wait_for_recorder else 0
        graph = self  # lockstep: count reliable readers only (lockstep_gate)
        reqs = [PublisherReaders(pubs["thruster_forces"], 1 + rec, "simulator" + (" + recorder" if rec else ""),
                                 graph)]
        if rec:
            reqs += [PublisherReaders(p, 1, "recorder", graph) for k, p in pubs.items() if k != "thruster_forces"]
            reqs += [PublisherReaders(p, 1, "recorder", graph) for p in self.outputs.cmd_pubs]
        self.run.open_gate(self._executor, reqs, self.common.startup_timeout, self._subscribe)

    def _input_qos(self, key: str) -> Any:
        if self.settings.input_qos == "reliable":
            from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

            return QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE)
        return topic_qos(key, self.time_mode)

    def _subscribe(self) -> None:
        from nav_msgs.msg import Odometry

        self._gate_opened = True
        prefix = self.common.topic_prefix
        self.inputs.append(self.run.input(Odometry, topic_name("odom_measured", prefix), self._on_measured,
                                          self._input_qos("odom_measured"), upstream=True))
        self._reference_sub = self.run.input(Odometry, topic_name("reference_state", prefix), self._on_reference,
                                             self._input_qos("reference_state"), upstream=True)
        self.inputs.append(self._reference_sub)
        if self.authors_mode:
            self.inputs.append(self.run.input(Odometry, topic_name("odom_true", prefix), self._on_true,
                                              self._input_qos("odom_true"), upstream=True))
        if not self.lockstep and self._loop is None:
            self._loop = self.realtime.start(self.time_mode, node_logger(self))

    def _destroy_io(self) -> None:
        for sub in self.inputs:
            if self._executor is not None and hasattr(self._executor, "set_wakes"):
                self._executor.set_wakes(sub, True)
            self.destroy_subscription(sub)
        self.inputs.clear()
        if self.outputs is not None:
            for pub in self.outputs.publishers():
                self.destroy_publisher(pub.publisher)
                if pub.publisher in self.run.outputs:
                    self.run.outputs.remove(pub.publisher)
        self.outputs = None
        self._gate_opened = False

    # ------------------------------------------------------------------ inputs
    def _warn(self, key: str, text: str) -> None:
        """A warning at most every 5 s per key (rclpy's throttle needs a running clock, sim time may not)."""
        now = time.monotonic()
        if now - self._warned.get(key, -1e9) >= 5.0:
            self._warned[key] = now
            self.get_logger().warning(text)

    def _check(self, sample: OdometrySample, now_ns: int | None) -> InputProblem | None:
        s = self.settings
        return input_problem(sample.values, sample.frame_id, sample.child_frame_id, sample.stamp_ns, now_ns,
                             s.frames, s.limits)

    def _state(self, sample: OdometrySample) -> list[float]:
        """NED/FRD [eta; nu] of a sample in the node's convention (angles wrapped)."""
        if self.convention == "NED":
            return sample.state_list()
        return state_from_odometry_values(sample.values, self.convention)

    def _input(self, kind: str, raw: bytes) -> None:
        try:
            sample = decode_odometry(raw)
        except ValueError as exc:
            self._warn(f"{kind}:malformed", f"rejected {kind} odometry: {exc}")
            if not self.lockstep:
                self.watchdog.observe(kind, None, InputProblem(MALFORMED, str(exc)))
                self._latest[kind] = None
                if kind == self.feedback_kind:
                    self._realtime_step(self.get_clock().now().nanoseconds, from_timer=False)
            return
        if not self.lockstep:
            self._input_realtime(kind, sample)
            return
        done = self.assembler.add(kind, sample.stamp_ns, sample)
        for stamp_ns, inputs in done:
            self._step(stamp_ns, inputs)
        if done and self._executor is not None and hasattr(self._executor, "set_wakes"):
            # the reference of the next step usually arrives first (reference node lead): once it is
            # here it need not wake the process again (lean_executor.set_wakes)
            nxt = done[-1][0] + self.dt_ns
            self._executor.set_wakes(self._reference_sub, not self.assembler.has("reference", nxt))

    def _on_measured(self, raw: bytes) -> None:
        self._input("measured", raw)
        if self._loop is not None:
            self._loop.after_step()  # realtime: the command is out, the next feedback a period away

    def _on_reference(self, raw: bytes) -> None:
        self._input("reference", raw)
        if self._loop is not None:
            self._loop.after_step()

    def _on_true(self, raw: bytes) -> None:
        self._input("true", raw)
        if self._loop is not None:
            self._loop.after_step()

    # ------------------------------------------------------------------ realtime
    def _input_realtime(self, kind: str, sample: OdometrySample) -> None:
        now_ns = self.get_clock().now().nanoseconds
        problem = self._check(sample, now_ns)
        self.watchdog.observe(kind, sample.stamp_ns, problem)
        if problem is not None:
            self._latest[kind] = None
            self._warn(f"{kind}:{problem.code}", f"rejected {kind} odometry: {problem.text}")
        else:
            self._latest[kind] = sample
            if kind == self.feedback_kind:
                x = np.array(self.continuity.apply(self._state(sample)), dtype=np.float64)
                self._feedback = (sample.stamp_ns, x)
        if kind == self.feedback_kind:
            self._realtime_step(now_ns, from_timer=False)

    def _tick(self) -> None:
        """Control timer (steady clock, control_period): re-evaluates without a message, so stale data
        is detected within one period; keeps the commands flowing (zero, or the held law command)."""
        if self.outputs is not None:
            self._realtime_step(self.get_clock().now().nanoseconds, from_timer=True)
            if self._loop is not None:
                self._loop.after_step()

    def _realtime_step(self, now_ns: int, from_timer: bool) -> None:
        """One realtime evaluation: a feedback message arrived (valid or not), or the control timer fired.

        The law runs on new feedback once per control_period of feedback stamps (its command stamped
        like that feedback), or at once when it must restart. Zero thrust goes out at once when the
        supervisor starts demanding it and then every period. A held law command is published again
        (stamped with the node clock) only when nothing went out for 1.5 periods (feedback slower than
        the control rate). So a flood of input messages cannot flood the thrusters."""
        if self.outputs is None:
            return
        safety = self.supervisor.evaluate(now_ns)
        self._publish_diagnostics_on_change()
        if safety.verdict is Verdict.SILENT:
            self._last_verdict = Verdict.SILENT
            return
        silent_for = (time.monotonic() - self._last_publish) / (self.settings.control_period_ns * 1e-9)
        if safety.verdict is Verdict.ZERO:
            if self._last_verdict is not Verdict.ZERO or silent_for >= 0.9:
                self._published(self.outputs.publish_zero(now_ns))
            self._last_verdict = Verdict.ZERO
            return
        self._last_verdict = Verdict.RUN
        assert self._feedback is not None
        stamp_ns, x_fb = self._feedback
        period = self.settings.control_period_ns
        restart = safety.reset_law or self.held is None or self.decisions.pending_switch is not None
        due = not from_timer and not (0 <= stamp_ns - self._last_compute_ns < period - period // 100)
        if not (restart or due):
            if silent_for >= 1.5:  # feedback slower than the control rate: keep the command flowing
                assert self.held is not None
                self._published(self.outputs.publish_law(self.held.output, self.held.law, now_ns))
            return
        self._last_compute_ns = stamp_ns
        self._ticks += 1
        decision = self.decisions.decide(self._ticks, True)
        self._evaluate(decision, safety.reset_law, stamp_ns * 1e-9, x_fb, self._latest,
                       now_ns if from_timer else stamp_ns, self._ticks)
        self._last_publish = time.monotonic()

    def _published(self, _: Any) -> None:
        self._last_publish = time.monotonic()

    # ------------------------------------------------------------------ lockstep
    def _step(self, stamp_ns: int, inputs: dict[str, Any]) -> None:
        """One lockstep step; the node clock becomes t_k after the commands are out (only /diagnostics
        reads it: then it is set first, as before), which keeps ~15 us off the critical path."""
        assert self.step_clock is not None
        if self._diag_pub is not None:
            self.step_clock.set(stamp_ns)
            self._lockstep_step(stamp_ns, inputs)
            return
        try:
            self._lockstep_step(stamp_ns, inputs)
        finally:
            self.step_clock.set(stamp_ns)

    def _lockstep_step(self, stamp_ns: int, inputs: dict[str, Any]) -> None:
        k, rest = divmod(stamp_ns, self.dt_ns)
        for kind, sample in inputs.items():
            problem = InputProblem(OFF_GRID, f"stamp {stamp_ns} ns is not on the step grid (dt {self.dt_ns} ns)") \
                if (rest or k < 0) else self._check(sample, None)
            self.watchdog.observe(kind, stamp_ns, problem)
            if problem is not None:
                self._warn(f"{kind}:{problem.code}", f"step {k}: rejected {kind}: {problem.text}")
        x_fb: np.ndarray | None = None
        feedback = inputs[self.feedback_kind]
        if self.watchdog.records[self.feedback_kind].problem is None:
            x_fb = np.array(self.continuity.apply(self._state(feedback)), dtype=np.float64)
        safety = self.supervisor.evaluate(None)  # lockstep: the stamps are the clock, only validity counts
        self._publish_diagnostics_on_change()
        if safety.verdict is Verdict.SILENT or self.outputs is None:
            return
        if safety.verdict is Verdict.RUN:
            assert x_fb is not None
            decision = self.decisions.decide(k, True)
            if decision.action is Action.SKIP:
                return
            self._evaluate(decision, safety.reset_law, (k * self.dt_ns) * 1e-9, x_fb, inputs, stamp_ns, k)
        else:
            self.outputs.publish_zero(stamp_ns)
            self._warn(f"zero:{safety.reason}", f"step {k}: zero thrust: {safety.reason}")
        if k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the commands of the last step (k = {k}); exiting")

    # ------------------------------------------------------------------ the law
    def _evaluate(self, decision: Decision, reset: bool, t: float, x_fb: np.ndarray, inputs: dict[str, Any],
                  stamp_ns: int, k: int) -> None:
        """COMPUTE (or a restart after an interruption) runs the law; HOLD publishes the held output."""
        assert self.outputs is not None
        if reset and decision.action is not Action.COMPUTE:
            decision = Decision(Action.COMPUTE, switch_to=self.decisions.pending_switch)
        if decision.action is Action.HOLD and self.held is not None:
            self.outputs.publish_law(self.held.output, self.held.law, stamp_ns)
            return
        switch_to = decision.switch_to
        name = switch_to or self.decisions.current
        law = self.laws[name]
        if switch_to is not None or reset:
            law.reset(x_fb)  # starts from the current measured state (switch, or resume after a stop)
            if reset:
                self.get_logger().info(f"{name} restarted from the measured state")
        ref = np.array(self._state(inputs["reference"]), dtype=np.float64)
        if self.settings.unwrap_reference:
            ref[3:6] = unwrap_to(ref[3:6], x_fb[3:6])
        heading_xy = np.array(self._state(inputs["measured"])[0:2], dtype=np.float64) if self.authors_mode else None
        with np.errstate(over="ignore", invalid="ignore"):
            out = law.update(t, x_fb, ref[:6], ref[6:], heading_xy=heading_xy)
        self.outputs.stats.evaluated()
        finite = bool(np.all(np.isfinite(out.tau_c)))
        action = self.decisions.computed(k, switch_to, finite)
        if switch_to is not None:
            self.get_logger().info(f"switched to {switch_to} at step {k}")
        if action is Action.COMPUTE:
            self.held = _Held(out, name)
        else:
            self._warn("nonfinite", f"step {k}: {name} gave a non-finite demand; holding the last command")
        if self.held is not None:
            self.outputs.publish_law(self.held.output, self.held.law, stamp_ns)
        else:
            self.outputs.publish_zero(stamp_ns)

    # ------------------------------------------------------------------ diagnostics
    def _publish_diagnostics_on_change(self) -> None:
        if self.supervisor.take_change():
            self.get_logger().info(f"state: {self.supervisor.status.state}"
                                   + (f" ({self.supervisor.status.fault_text})" if self.supervisor.status.fault_text
                                      else ""))
            self._publish_diagnostics()

    def _publish_diagnostics(self, periodic: bool = False) -> None:
        if self._diag_pub is None:
            return
        outputs = self.outputs
        stats = None
        window_events = 0
        if outputs is not None:
            stats = outputs.stats.window(time.monotonic()) if periodic else outputs.stats.last
            window_events = outputs.guard_events_window
            if periodic:
                outputs.guard_events_window = 0
        now_ns = self.get_clock().now().nanoseconds
        arming = self.supervisor.arming
        extra: dict[str, Any] = {
            "lifecycle_active": arming.active, "armed": arming.armed, "estop_latched": arming.estop_latched,
            "time_mode": self.time_mode, "frame_convention": self.convention,
            "commands_published": outputs.stats.total_commands if outputs else 0,
            "zero_commands_published": outputs.stats.total_zero if outputs else 0,
            "fault_episodes": self.supervisor.faults, "last_guard_event": outputs.last_guard_event if outputs else "",
        }
        for kind in self.kinds:
            rec = self.watchdog.records[kind]
            age = self.watchdog.age_ns(kind, now_ns)
            extra[f"{kind}_received"] = rec.received
            extra[f"{kind}_rejected"] = rec.rejected
            extra[f"{kind}_last_rejection"] = rec.last_rejection
            extra[f"{kind}_age_s"] = "" if age is None or self.lockstep else f"{age * 1e-9:.3f}"
        level, message, values = report(self.supervisor.status, self.decisions.current, stats, extra,
                                        guard_events=outputs.guard_events if outputs else 0,
                                        guard_events_in_window=window_events)
        status = conv.diagnostic_status(f"{self.get_name()}: safety", level, message, values,
                                        hardware_id=self.settings.hardware_id)
        self._diag_pub.publish(conv.diagnostic_array(max(now_ns, 0), [status]))


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``controller_node``."""
    return run_node("controller_node", __doc__ or "", ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
