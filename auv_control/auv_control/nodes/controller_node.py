"""controller_node (auv_control): LQR / MRAC / MRAFC as a lifecycle node with arming, emergency stop,
input watchdog and /diagnostics: the suite's controller and a vehicle's drop-in (docs/drop_in.md).

Run (suite): ``ros2 run auv_control controller_node --ros-args -p scenario_file:=OUT/scenario.yaml
-p autostart:=true``. Run (vehicle): ``ros2 run auv_control controller_node --ros-args --params-file
auv_control/config/drop_in_example.yaml``. Node ``controller`` (rclpy.lifecycle.LifecycleNode) in
namespace /auv unless ``-r __ns:=/NAME`` (or a launch ``namespace``) moves it, topics included.

This module is the ROS adapter (parameters, topics, services, lifecycle, timers); the decisions are
pure: control_policy.py (laws, arming, faults, one evaluation, diagnostics values) with
lockstep_policy.py (suite: inputs paired by stamp, one message per topic and step, exit 0 after
step N or when the inputs' publishers are gone for 1 s) or realtime_policy.py (each feedback message
evaluated at once, a steady control timer between them), control_logic.py and auv_control.safety.
Nothing is published until configured and active; zero thrust while not armed, emergency-stopped
or while an input is missing, invalid or stale; repeated fault reasons are logged once, then as a
count every second. Executor: the suite's lean one with a scenario, rclpy's SingleThreadedExecutor
without one (parameter ``executor``).

Services: ~/arm (std_srvs/SetBool: true arms, false disarms and clears a latched emergency stop),
~/emergency_stop (std_srvs/Trigger: latched until disarmed and armed again), the lifecycle services.
Topics (relative to the namespace): inputs odometry/measured (odometry/filtered when the scenario's
estimator is on), guidance/reference (+ odometry/true in the authors' noise mode), ~/estop
(std_msgs/Bool, true = e-stop); outputs: command_outputs.py and
/diagnostics. Remapping (--ros-args -r FROM:=TO) works.
Exit codes: 0, 2 (bad file / parameter, an unknown parameter, or the selected law cannot be built),
3 (readers not matched within startup_timeout), 1 (unexpected).
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.cdr_codecs import decode_odometry
from auv_msgs_py.ros_runtime.node_main import EXIT_CONFIG_ERROR, EXIT_OK, NodeExit, run_node
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import reliable_keep_all, topic_qos
from auv_msgs_py.ros_runtime.realtime_scheduling import (
    DEFAULT_PRIORITY,
    RealtimeLoop,
    declare_realtime_settings,
    node_logger,
)
from auv_msgs_py.ros_runtime.sim_clock import StepClock
from auv_msgs_py.ros_runtime.suite_node import SuiteNode
from auv_msgs_py.topics import DEFAULT_NAMESPACE, topic_name

from .command_outputs import CommandOutputs
from .controller_params import PARAMETERS_DOC, read_settings
from .lockstep_policy import LockstepPolicy
from .realtime_policy import RealtimePolicy

INPUT_TOPICS = {"measured": "odom_measured", "reference": "reference_state", "true": "odom_true"}


class ControllerNode(SuiteNode, LifecycleNode):
    """The lifecycle node; SuiteNode builds it (a failing _setup destroys it) and holds the exit protocol."""

    NODE_NAME = "controller"

    def _make_node(self, context: Any) -> Any:
        LifecycleNode.__init__(self, self.NODE_NAME, namespace=DEFAULT_NAMESPACE, context=context)
        return self

    def _setup(self, node: Any) -> None:
        from rclpy.clock import Clock, ClockType
        from std_srvs.srv import SetBool, Trigger

        self.run = Participant(self)
        self.settings = s = read_settings(self)
        # the suite's simulated chain runs at SCHED_FIFO by default; a vehicle's controller opts in
        self.realtime = declare_realtime_settings(self, DEFAULT_PRIORITY if s.common.scenario_file is not None else 0)
        self.executor_kind = s.executor
        self.run.patience = s.common.step_timeout
        self.lockstep = s.time_mode == "lockstep"
        self.step_clock = StepClock(self) if self.lockstep else None
        self.policy = policy = (LockstepPolicy if self.lockstep else RealtimePolicy)(s, self.get_logger())
        policy.on_change = self._publish_diagnostics
        self._loop: RealtimeLoop | None = None
        self.inputs: list[Any] = []
        self._reference_sub = self._executor = self._diag_pub = None
        self._configure_error = ""
        self._gate_opened = False
        self.create_service(SetBool, "~/arm", self._on_arm)
        self.create_service(Trigger, "~/emergency_stop", self._on_estop_service)
        if s.estop_topic:
            from rclpy.qos import QoSProfile, ReliabilityPolicy
            from std_msgs.msg import Bool

            self.create_subscription(Bool, s.estop_topic, lambda m: m.data and self._estop(s.estop_topic),
                                     QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if s.diagnostics_period > 0:
            from diagnostic_msgs.msg import DiagnosticArray

            self._diag_pub = self.create_publisher(DiagnosticArray, topic_name("diagnostics"),
                                                   topic_qos("diagnostics", "realtime"))
            self.create_timer(s.diagnostics_period, lambda: self._publish_diagnostics(periodic=True), clock=steady)
        if not self.lockstep:
            self.create_timer(s.control_period_ns * 1e-9, self._tick, clock=steady)
        self.add_on_set_parameters_callback(self._on_set_parameters)

    # ------------------------------------------------------------------ node_main protocol
    def finish(self) -> None:
        """At exit: realtime commands zero once more, so the thrusters are not left on the last command;
        the pending log counts; then SuiteNode's (stop the realtime loop, flush the outputs)."""
        self._zero_now()
        self.policy.flush_log(force=True)
        super().finish()

    def start(self, executor: Any) -> None:
        self._executor = executor
        s = self.settings
        self.get_logger().info(f"{s.time_mode}, controller {s.controller}, {type(executor).__name__}")
        if self.lockstep:
            self.run.watch_upstream(executor)
        if self.settings.autostart:
            self.trigger_configure()
            if not self.policy.laws:
                raise NodeExit(EXIT_CONFIG_ERROR, f"configuration failed: {self._configure_error}")
            self.trigger_activate()
        self._publish_diagnostics()

    # ------------------------------------------------------------------ parameters and services
    def _on_set_parameters(self, params: list[Any]) -> Any:
        from rcl_interfaces.msg import SetParametersResult

        for p in params:
            reason = self.policy.request_switch(p.value) if p.name == "controller" else None
            if reason is not None:
                return SetParametersResult(successful=False, reason=reason)
        return SetParametersResult(successful=True)

    def _on_arm(self, request: Any, response: Any) -> Any:
        response.success, response.message = self.policy.arm(bool(request.data))
        if not request.data:
            self._zero_now()
        self.policy.changed()
        return response

    def _on_estop_service(self, request: Any, response: Any) -> Any:
        response.success, response.message = True, self._estop("~/emergency_stop")
        return response

    def _estop(self, source: str) -> str:
        message = self.policy.emergency_stop(source)
        self._zero_now()
        self.policy.changed()
        return message

    def _zero_now(self) -> None:
        self.policy.zero_now(self.get_clock().now().nanoseconds)  # realtime; lockstep: the next step's message

    # ------------------------------------------------------------------ lifecycle
    def on_configure(self, state: Any) -> Any:
        self._configure_error = self.policy.build_laws()
        if self._configure_error:
            self.get_logger().error(self._configure_error)
            return TransitionCallbackReturn.FAILURE
        s = self.settings
        self.policy.outputs = CommandOutputs(self.run, self.policy.vehicle.allocation, s.time_mode,
                                             s.cmd_topics if s.publish_cmd_thrust else (),
                                             s.frames.child_frame_id.decode(), s.frames.convention, s.wrench_output,
                                             internals=s.publish_internals, bundle=s.record_bundle)
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: Any) -> Any:
        result = super().on_activate(state)  # enables the lifecycle publishers
        self.policy.activate(auto_arm=self.settings.autostart)
        if not self._gate_opened and self._executor is not None:
            self._gate_opened = True
            if self.lockstep:
                self._open_gate()
            else:
                self._subscribe()  # realtime: no peers to wait for (a vehicle need not read every output)
        self.policy.changed()
        return result

    def on_deactivate(self, state: Any) -> Any:
        self._zero_now()
        self.policy.deactivate()
        self.policy.changed()
        return super().on_deactivate(state)

    def on_cleanup(self, state: Any) -> Any:
        self._destroy_io()
        self.policy.release()
        self.policy.changed()
        return super().on_cleanup(state)

    def on_shutdown(self, state: Any) -> Any:
        self._zero_now()
        self.policy.deactivate()
        self._destroy_io()
        return super().on_shutdown(state)

    # ------------------------------------------------------------------ topics
    def _open_gate(self) -> None:
        common = self.settings.common
        reqs = self.policy.outputs.gate_requirements(self, common.wait_for_recorder, self.settings.estimator)
        self.run.open_gate(self._executor, reqs, common.startup_timeout, self._subscribe)

    def _subscribe(self) -> None:
        from nav_msgs.msg import Odometry

        s = self.settings
        on_input = self._on_lockstep_input if self.lockstep else self._on_realtime_input
        for kind in ("measured", "reference", "true"):
            if kind in self.policy.kinds:
                key = "odom_filtered" if kind == "measured" and s.estimator else INPUT_TOPICS[kind]
                qos = reliable_keep_all() if s.input_qos == "reliable" else topic_qos(key, s.time_mode)
                sub = self.run.input(Odometry, topic_name(key),
                                     lambda raw, kind=kind: on_input(kind, raw), qos, upstream=True)
                self.inputs.append(sub)
                if kind == "reference":
                    self._reference_sub = sub
        if not self.lockstep and self._loop is None:
            self._loop = self.realtime.start(self.settings.time_mode, node_logger(self))

    def _destroy_io(self) -> None:
        wakes = getattr(self._executor, "set_wakes", None)
        for sub in self.inputs:
            if wakes is not None:
                wakes(sub, True)
            self.destroy_subscription(sub)
        self.inputs.clear()
        if self.policy.outputs is not None:
            self.policy.outputs.destroy(self, self.run)
        self.policy.outputs = None
        self._gate_opened = False

    # ------------------------------------------------------------------ inputs and timer
    def _on_lockstep_input(self, kind: str, raw: bytes) -> None:
        policy = self.policy
        try:
            sample = decode_odometry(raw)
        except ValueError as exc:
            policy.malformed(kind, str(exc))
            return
        done = policy.add(kind, sample)
        if not done:
            return
        clock = self.step_clock
        for stamp_ns, inputs in done:
            # the node clock becomes t_k after the commands are out (only /diagnostics reads it: then it
            # is set first), which keeps ~15 us off the critical path
            if self._diag_pub is not None:
                clock.set(stamp_ns)
                last = policy.step(stamp_ns, inputs)
            else:
                try:
                    last = policy.step(stamp_ns, inputs)
                finally:
                    clock.set(stamp_ns)
            if last:
                self.run.stop(EXIT_OK, f"published the commands of the last step (k = {stamp_ns // policy.dt_ns}); "
                                       "exiting")
        wakes = getattr(self._executor, "set_wakes", None)
        if wakes is not None:
            # the reference of the next step usually arrives first (reference node lead): once it is
            # here it need not wake the process again (lean_executor.set_wakes)
            wakes(self._reference_sub, not policy.reference_waiting(done[-1][0] + policy.dt_ns))

    def _on_realtime_input(self, kind: str, raw: bytes) -> None:
        now_ns = self.get_clock().now().nanoseconds
        try:
            sample = decode_odometry(raw)
        except ValueError as exc:
            self.policy.malformed(kind, str(exc), now_ns)
        else:
            self.policy.input(kind, sample, now_ns)
        if self._loop is not None:
            self._loop.after_step()  # the command is out, the next feedback a period away

    def _tick(self) -> None:
        """Control timer (steady clock, control_period): realtime_policy.tick."""
        self.policy.tick(self.get_clock().now().nanoseconds)
        if self._loop is not None and self.policy.outputs is not None:
            self._loop.after_step()

    # ------------------------------------------------------------------ diagnostics
    def _publish_diagnostics(self, periodic: bool = False) -> None:
        if self._diag_pub is None:
            return
        now_ns = self.get_clock().now().nanoseconds
        level, message, values = self.policy.diagnostics(now_ns, periodic, self.settings.time_mode)
        status = conv.diagnostic_status(f"{self.get_name()}: safety", level, message, values,
                                        hardware_id=self.settings.hardware_id)
        self._diag_pub.publish(conv.diagnostic_array(max(now_ns, 0), [status]))


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = ControllerNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``controller_node``."""
    return run_node("controller_node", f"{__doc__}\n{PARAMETERS_DOC}", ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
