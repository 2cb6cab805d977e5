"""controller_node (auv_control): LQR / MRAC / MRAFC as a lifecycle node, switchable at run time.

Run: ``ros2 run auv_control controller_node --ros-args -p scenario_file:=OUT/scenario.yaml -p
autostart:=true``. Node name ``controller`` (rclpy.lifecycle.LifecycleNode), on sim time unless
``-p use_sim_time:=false``. The laws are auv_control.make_controller(name, Vehicle(vehicle
section), the scenario's controller options); all three are built and reset to
simulation.initial_state at configuration. Decisions (when to compute, hold, switch, publish) are
the pure module control_logic.py.

Lifecycle: unconfigured -> configure (build laws, create publishers) -> activate (start-up gate,
then subscribe; outputs enabled) -> deactivate (publishes nothing) -> cleanup / shutdown.
``autostart: true`` (suite runs) configures and activates at start and counts as armed; without it
the node waits for lifecycle transitions (``/controller/change_state``) and publishes nothing until
activated. (Arming service, e-stop, watchdog and /diagnostics come with a later issue.)

Parameters: scenario_file (required), topic_prefix ('/auv'), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout (unused here), time_mode ('' = the scenario's),
  autostart (bool, false)
  controller (string, the scenario's controller.name): lqr | mrac | mrafc, may be set at run time
      (ros2 param set / SetParameters); the new law takes over at the next evaluation, reset from
      that step's measured state, so its first command is exactly what its law gives from there
  thruster_names (string[], the vehicle's): names in the per-thruster topics (in thruster order)
  thruster_topic_pattern (string, topics.DEFAULT_THRUSTER_TOPIC_PATTERN), model_name ('auv')
  publish_cmd_thrust (bool, true): publish the per-thruster std_msgs/Float64 topics

Topics (auv_msgs_py.topics): subscribes <prefix>/odometry/measured and <prefix>/guidance/reference
(and <prefix>/odometry/true in the authors' noise mode: feedback on the true state, heading from the
measured position, MODEL.md section 4); publishes every step, thruster forces first:
<prefix>/thrusters/forces (Float64MultiArray, saturated f, layout label thrusters:<names>),
<prefix>/thruster_manager/input_stamped (WrenchStamped tau_c), <prefix>/thrusters/forces_stamped
(JointState effort = f), <prefix>/model/auv/joint/<name>_joint/cmd_thrust (Float64 each),
<prefix>/controller/reference_model, .../memberships, .../adaptive_gain_norms (JointState, when
the law has them: MRAFC x_m, mu, |K_j - K_j*|, |L_j - I|; MRAC x_m, |K_I|).

Steps: inputs are paired by stamp t_k (lockstep) or the newest reference is used (realtime); the
law runs when k % (control_period / dt) == 0 (auv_control's ControllerInterface.update(t_k, x, eta_ref,
nu_ref)) and the last output is published again in between, so exactly one message per topic and
step goes out (the simulator counts the thruster messages). Measured angles are continued across
the quaternion's wrap from simulation.initial_state (the plant's angles are unwrapped).

Lockstep: subscriptions are created only after thrusters/forces has its readers (simulator
[+ recorder]) and, with wait_for_recorder, every other output has the recorder; ends by itself
(exit 0) after publishing step N or when its inputs' publishers are gone for 1 s. Exit codes: 0,
2 (bad file / parameter, or the selected law cannot be built), 3 (readers not matched within
startup_timeout), 1 (unexpected).
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

import numpy as np
from rclpy.lifecycle import LifecycleNode, TransitionCallbackReturn

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
from auv_msgs_py.ros_runtime.cdr_codecs import (
    JointStateEncoder,
    ThrustArrayEncoder,
    WrenchStampedEncoder,
    decode_odometry,
    encode_float64,
    thrust_joint_state_encoder,
)
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_CONFIG_ERROR, EXIT_OK, NodeExit, run_node
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import declare_common, declare_typed, load_scenario, read_section
from auv_msgs_py.ros_runtime.sim_clock import StepClock, default_use_sim_time
from auv_msgs_py.topics import (
    DEFAULT_MODEL_NAME,
    DEFAULT_THRUSTER_TOPIC_PATTERN,
    thruster_cmd_topic,
    topic_name,
    topic_spec,
)
from auv_sim.nodes.scenario_sections import build_noise, build_simulation, build_vehicle
from auv_sim.vehicle import Vehicle

from ..controller_factory import CONTROLLER_NAMES, make_controller
from .control_logic import Action, ControlDecisions, StepAssembler
from .internal_topics import INTERNAL_TOPIC_KEYS, internal_vectors
from .scenario_sections import build_controller_section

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
        node = self
        default_use_sim_time(node)
        self.step_clock = StepClock(node)
        self.run = Participant(node)
        self.common = common = declare_common(node)
        self.run.patience = common.step_timeout
        path = common.scenario_file
        data = load_scenario(path)
        self.vehicle_params = read_section(data, "vehicle", path, build_vehicle)
        self.simulation = sim = read_section(data, "simulation", path, build_simulation)
        self.noise = read_section(data, "noise", path, lambda d: build_noise(d, sim.seed))
        choice = read_section(data, "controller", path, build_controller_section)
        self.law_config = choice.config
        mode = declare_typed(node, "time_mode", "", "lockstep | realtime ('' = the scenario's)", True) or sim.time_mode
        if mode not in ("lockstep", "realtime"):
            raise ConfigError("time_mode", f"must be 'lockstep', 'realtime' or '', got {mode!r}")
        self.time_mode = mode
        self.autostart = declare_typed(node, "autostart", False, "configure + activate at start (armed)", True)
        name = declare_typed(node, "controller", choice.name, "lqr | mrac | mrafc (may change at run time)")
        if name not in CONTROLLER_NAMES:
            raise ConfigError("controller", f"must be one of {list(CONTROLLER_NAMES)}, got {name!r}")
        self.vehicle = Vehicle(self.vehicle_params)
        names = tuple(self.vehicle.allocation.names)
        topic_names = declare_typed(node, "thruster_names", list(names), "names in the per-thruster topics", True)
        pattern = declare_typed(node, "thruster_topic_pattern", DEFAULT_THRUSTER_TOPIC_PATTERN,
                                "per-thruster topic pattern ({prefix}, {model}, {thruster})", True)
        model = declare_typed(node, "model_name", DEFAULT_MODEL_NAME, "model name in the per-thruster topics", True)
        self.publish_cmd_thrust = declare_typed(node, "publish_cmd_thrust", True, "per-thruster Float64 topics", True)
        if len(topic_names) != len(names):
            raise ConfigError("thruster_names", f"expected {len(names)} names (thruster order {list(names)}), "
                                                f"got {len(topic_names)}")
        try:
            self.cmd_topics = [thruster_cmd_topic(t, common.topic_prefix, pattern, model) for t in topic_names]
        except (ValueError, KeyError, IndexError) as exc:
            raise ConfigError("thruster_topic_pattern", str(exc)) from None
        self.decisions = ControlDecisions(control_every=sim.control_every, current=name, known=CONTROLLER_NAMES)
        self.authors_mode = self.noise.mode == "authors"
        self.dt_ns = sim.dt_ns
        self.n_steps = sim.n_steps
        self.initial_state = np.array(sim.initial_state, dtype=np.float64)
        self.continuity = AngleContinuity(sim.initial_state[3:6])
        self.laws: dict[str, Any] = {}
        self.unavailable: dict[str, str] = {}
        self.held: _Held | None = None
        self.inputs: list[Any] = []
        self._pubs: dict[str, Any] = {}
        self._executor: Any = None
        self._gate_opened = False
        spec = topic_spec("odom_measured")
        self._odom_frames = (spec.frame_id, spec.child_frame_id)
        ref = topic_spec("reference_state")
        self._ref_frames = (ref.frame_id, ref.child_frame_id)
        kinds = ("true", "measured", "reference") if self.authors_mode else ("measured", "reference")
        self.assembler = StepAssembler(kinds, lockstep=mode == "lockstep",
                                       trigger="true" if self.authors_mode else "measured")
        node.add_on_set_parameters_callback(self._on_set_parameters)

    # ------------------------------------------------------------------ node_main protocol
    @property
    def exit_code(self) -> int | None:
        return self.run.exit_code

    def finish(self) -> None:
        self.run.flush()

    def start(self, executor: Any) -> None:
        self._executor = executor
        self.run.watch_upstream(executor)
        if self.autostart:
            self.trigger_configure()
            if not self.laws:
                raise NodeExit(EXIT_CONFIG_ERROR, f"configuration failed: {self._configure_error}")
            self.trigger_activate()

    # ------------------------------------------------------------------ parameters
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
        self._create_outputs()
        return TransitionCallbackReturn.SUCCESS

    def on_activate(self, state: Any) -> Any:
        result = super().on_activate(state)  # enables the lifecycle publishers
        self.decisions.active = True
        self.decisions.armed = True  # autostart or an explicit activation arms it (arming service: later issue)
        if not self._gate_opened and self._executor is not None:
            self._open_gate()
        return result

    def on_deactivate(self, state: Any) -> Any:
        self.decisions.active = False
        return super().on_deactivate(state)

    def on_cleanup(self, state: Any) -> Any:
        self._destroy_io()
        return super().on_cleanup(state)

    def on_shutdown(self, state: Any) -> Any:
        self.decisions.active = False
        self._destroy_io()
        return super().on_shutdown(state)

    # ------------------------------------------------------------------ topics
    def _create_outputs(self) -> None:
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, Float64MultiArray

        prefix, mode = self.common.topic_prefix, self.time_mode
        out = self.run.output
        self._pubs = {
            "thruster_forces": out(Float64MultiArray, topic_name("thruster_forces", prefix),
                                   topic_qos("thruster_forces", mode), lifecycle=True),
            "commanded_wrench": out(WrenchStamped, topic_name("commanded_wrench", prefix),
                                    topic_qos("commanded_wrench", mode), lifecycle=True),
            "thruster_forces_stamped": out(JointState, topic_name("thruster_forces_stamped", prefix),
                                           topic_qos("thruster_forces_stamped", mode), lifecycle=True),
        }
        for key in INTERNAL_TOPIC_KEYS:
            self._pubs[key] = out(JointState, topic_name(key, prefix), topic_qos(key, mode), lifecycle=True)
        self._cmd_pubs = [out(Float64, t, topic_qos("thruster_cmd_thrust", mode), lifecycle=True)
                          for t in self.cmd_topics] if self.publish_cmd_thrust else []
        names = self.vehicle.allocation.names
        self._thrust_encoder = ThrustArrayEncoder(names)
        self._wrench_encoder = WrenchStampedEncoder(topic_spec("commanded_wrench").frame_id or "")
        self._thrust_record_encoder = thrust_joint_state_encoder(names, topic_spec("thruster_forces_stamped").frame_id or "")
        self._internal_encoders: dict[tuple[str, tuple[str, ...], str], JointStateEncoder] = {}

    def _open_gate(self) -> None:
        rec = 1 if self.common.wait_for_recorder else 0
        graph = self if self.time_mode == "lockstep" else None  # lockstep: count reliable readers only
        reqs = [PublisherReaders(self._pubs["thruster_forces"], 1 + rec, "simulator" + (" + recorder" if rec else ""),
                                 graph)]
        if rec:
            reqs += [PublisherReaders(p, 1, "recorder", graph) for k, p in self._pubs.items() if k != "thruster_forces"]
            reqs += [PublisherReaders(p, 1, "recorder", graph) for p in self._cmd_pubs]
        self.run.open_gate(self._executor, reqs, self.common.startup_timeout, self._subscribe)

    def _subscribe(self) -> None:
        from nav_msgs.msg import Odometry

        self._gate_opened = True
        prefix, mode = self.common.topic_prefix, self.time_mode
        self.inputs.append(self.run.input(Odometry, topic_name("odom_measured", prefix), self._on_measured,
                                          topic_qos("odom_measured", mode), upstream=True))
        self._reference_sub = self.run.input(Odometry, topic_name("reference_state", prefix), self._on_reference,
                                             topic_qos("reference_state", mode), upstream=True)
        self.inputs.append(self._reference_sub)
        if self.authors_mode:
            self.inputs.append(self.run.input(Odometry, topic_name("odom_true", prefix), self._on_true,
                                              topic_qos("odom_true", mode), upstream=True))

    def _destroy_io(self) -> None:
        node = self
        for sub in self.inputs:
            if self._executor is not None:
                self._executor.set_wakes(sub, True)
            node.destroy_subscription(sub)
        self.inputs.clear()
        for out in [*self._pubs.values(), *getattr(self, "_cmd_pubs", [])]:
            node.destroy_publisher(out.publisher)
            if out.publisher in self.run.outputs:
                self.run.outputs.remove(out.publisher)
        self._pubs = {}
        self._cmd_pubs = []
        self._gate_opened = False

    # ------------------------------------------------------------------ inputs
    def _input(self, kind: str, raw: bytes) -> None:
        try:
            sample = decode_odometry(raw)
        except ValueError as exc:
            self.get_logger().warning(f"ignoring {kind} odometry: {exc}", throttle_duration_sec=5.0)
            return
        done = self.assembler.add(kind, sample.stamp_ns, sample)
        for stamp_ns, inputs in done:
            self._step(stamp_ns, inputs)
        if done and self.time_mode == "lockstep" and self._executor is not None:
            # the reference of the next step usually arrives first (reference node lead): once it is
            # here it need not wake the process again (lean_executor.set_wakes)
            nxt = done[-1][0] + self.dt_ns
            self._executor.set_wakes(self._reference_sub, not self.assembler.has("reference", nxt))

    def _on_measured(self, raw: bytes) -> None:
        self._input("measured", raw)

    def _on_reference(self, raw: bytes) -> None:
        self._input("reference", raw)

    def _on_true(self, raw: bytes) -> None:
        self._input("true", raw)

    # ------------------------------------------------------------------ one step
    def _problem(self, stamp_ns: int, inputs: dict[str, Any]) -> str | None:
        k, rest = divmod(stamp_ns, self.dt_ns)
        if rest or k < 0:
            return f"stamp {stamp_ns} ns is not on the step grid (dt {self.dt_ns} ns)"
        for kind, sample in inputs.items():
            frames = self._ref_frames if kind == "reference" else self._odom_frames
            problem = sample.problem(*frames)
            if problem is not None:
                return f"{kind}: {problem}"
        return None

    def _step(self, stamp_ns: int, inputs: dict[str, Any]) -> None:
        self.step_clock.set(stamp_ns)
        problem = self._problem(stamp_ns, inputs)
        k = stamp_ns // self.dt_ns
        x_fb: np.ndarray | None = None
        if problem is None:
            feedback = inputs["true"] if self.authors_mode else inputs["measured"]
            x_fb = np.array(self.continuity.apply(feedback.state_list()), dtype=np.float64)
        else:
            self.get_logger().warning(f"step {k}: holding the last command: {problem}",
                                      throttle_duration_sec=5.0)
        decision = self.decisions.decide(k, problem is None)
        if decision.action is Action.SKIP:
            return
        if decision.action is Action.COMPUTE:
            assert x_fb is not None
            self._compute(k, stamp_ns, x_fb, inputs, decision.switch_to)
        elif self.held is not None:
            self._publish(self.held, stamp_ns)
        if self.time_mode == "lockstep" and k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the commands of the last step (k = {k}); exiting")

    def _compute(self, k: int, stamp_ns: int, x_fb: np.ndarray, inputs: dict[str, Any], switch_to: str | None) -> None:
        name = switch_to or self.decisions.current
        law = self.laws[name]
        if switch_to is not None:
            law.reset(x_fb)  # the new law starts from the current measured state
        ref = inputs["reference"].state()
        heading_xy = np.array(inputs["measured"].values[0:2], dtype=np.float64) if self.authors_mode else None
        t = (k * self.dt_ns) * 1e-9
        with np.errstate(over="ignore", invalid="ignore"):
            out = law.update(t, x_fb, ref[:6], ref[6:], heading_xy=heading_xy)
        finite = bool(np.all(np.isfinite(out.tau_c)))
        action = self.decisions.computed(k, switch_to, finite)
        if switch_to is not None:
            self.get_logger().info(f"switched to {switch_to} at step {k}")
        if action is Action.COMPUTE:
            self.held = _Held(out, name)
        else:
            self.get_logger().warning(f"step {k}: {name} gave a non-finite demand; holding the last command",
                                      throttle_duration_sec=5.0)
        if self.held is not None:
            self._publish(self.held, stamp_ns)

    def _publish(self, held: _Held, stamp_ns: int) -> None:
        out = held.output
        f = out.thrusts
        pubs = self._pubs
        pubs["thruster_forces"].publish(self._thrust_encoder.encode(f))
        pubs["commanded_wrench"].publish(self._wrench_encoder.encode(out.tau_c, stamp_ns))
        pubs["thruster_forces_stamped"].publish(self._thrust_record_encoder.encode(f, stamp_ns))
        if self._cmd_pubs:
            for pub, value in zip(self._cmd_pubs, f.tolist()):
                pub.publish(encode_float64(value))
        if out.internals:
            for key, (labels, values, frame_id) in internal_vectors(held.law, out.internals).items():
                cache_key = (key, labels, frame_id)
                encoder = self._internal_encoders.get(cache_key)
                if encoder is None:
                    encoder = self._internal_encoders[cache_key] = JointStateEncoder(labels, frame_id=frame_id)
                pubs[key].publish(encoder.encode(values, stamp_ns))


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``controller_node``."""
    return run_node("controller_node", __doc__ or "", ControllerNode, argv)


if __name__ == "__main__":
    sys.exit(main())
