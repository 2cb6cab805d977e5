"""controller_node's parameters, read once and validated into ControllerSettings.

Two ways to give the design (issue 6): a resolved scenario (``scenario_file``: vehicle, simulation,
noise and controller sections; the suite's way) and/or a vehicle file (``vehicle_file``: replaces
the scenario's vehicle section, or stands alone for a vehicle without a scenario) with a
controller options file (``controller_file``). Without a scenario the node runs in realtime on its
own clock (use_sim_time false by default) and every law starts from the first measured state.
Every problem is a ConfigError naming the parameter or the file's dotted field (node_main: one
line, exit 2). rclpy is only used through the node passed in.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.frames import body_frame_id, check_convention, world_frame_id
from auv_msgs_py.recording_layout import build_recording
from auv_msgs_py.ros_runtime.scenario_params import (
    CommonParameters,
    declare_common,
    declare_typed,
    load_scenario,
    read_section,
)
from auv_msgs_py.ros_runtime.sim_clock import default_use_sim_time
from auv_msgs_py.topics import DEFAULT_MODEL_NAME, DEFAULT_THRUSTER_TOPIC_PATTERN, INTERNAL_TOPIC_KEYS, thruster_cmd_topic
from auv_sim.nodes.scenario_sections import build_noise, build_simulation, build_vehicle, read_estimator
from auv_sim.vehicle_params import VehicleParams

from ..controller_factory import CONTROLLER_NAMES, ControllerConfig
from ..drop_in_config import load_controller_file, load_vehicle_file, with_reference_choices
from ..safety.input_validation import ExpectedFrames, InputLimits
from ..safety.output_guard import WRENCH_OUTPUTS
from .scenario_sections import build_controller_section

NS_PER_S = 1_000_000_000
#: Control period without a scenario (s).
DEFAULT_CONTROL_PERIOD_S = 0.05
INPUT_QOS_CHOICES: tuple[str, ...] = ("", "reliable")
EXECUTOR_CHOICES: tuple[str, ...] = ("", "lean", "standard")


def _one_of(choices: Sequence[Any]) -> Callable[[Any], str | None]:
    return lambda v: None if v in choices else f"must be one of {list(choices)}, got {v!r}"


def _seconds(allow_zero: bool) -> Callable[[Any], str | None]:
    def check(v: float) -> str | None:
        if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
            return f"must be a finite number of seconds {'>= 0' if allow_zero else '> 0'}, got {v!r}"
        return None
    return check


def _finite(v: float) -> str | None:
    return None if math.isfinite(v) else f"must be finite, got {v!r}"


@dataclass(frozen=True)
class Param:
    """One parameter of the node: name, default (its type is the parameter's), description (declared with
    it: ``ros2 param describe``, and the node's --help), a check (None, or the problem with a value) and
    whether it may change at run time."""

    name: str
    default: Any
    description: str
    check: Callable[[Any], str | None] | None = None
    read_only: bool = True


#: The controller node's own parameters, in --help order (plus declare_common's, the realtime
#: scheduling ones and use_sim_time; see PARAMETERS_DOC). Cross-parameter rules are in read_settings.
PARAMETERS: tuple[Param, ...] = (
    # design
    Param("vehicle_file", "", "vehicle YAML (or a shipped name such as paper_auv); replaces the scenario's "
                              "vehicle section; required without scenario_file"),
    Param("controller_file", "", "controller options YAML ('' = the scenario's section, else "
                                 "auv_control/config/controllers.yaml)"),
    Param("controller", "", "lqr | mrac | mrafc ('' = the scenario's, lqr without one); may be set at run time: "
                            "the new law starts at the next evaluation from that step's measured state",
          _one_of(("", *CONTROLLER_NAMES)), read_only=False),
    Param("reference_heading", "", "'' | authors | guidance: heading reference of every law"),
    Param("reference_velocity", "", "'' | zero | feedforward: velocity reference of every law"),
    Param("unwrap_reference", False, "take the reference's angles nearest to the measured ones"),
    # timing
    Param("time_mode", "", "lockstep | realtime ('' = the scenario's, realtime without one)",
          _one_of(("", "lockstep", "realtime"))),
    Param("control_period", 0.0, "s, realtime control timer (0 = the scenario's, 0.05 without one)",
          _seconds(allow_zero=True)),
    Param("executor", "", "'' | lean | standard: lean = the suite's wait-set executor (ros_runtime.lean_executor), "
                          "standard = rclpy's SingleThreadedExecutor; '' = lean with a scenario, standard without",
          _one_of(EXECUTOR_CHOICES)),
    # frames
    Param("frame_convention", "NED", "NED | ENU: convention of the odometry, reference and wrench (REP-103)"),
    Param("world_frame_id", "", "header.frame_id the inputs must carry ('' = odom_ned / odom)"),
    Param("body_frame_id", "", "child_frame_id of the inputs and the wrench's frame ('' = base_link_frd / "
                               "base_link)"),
    # safety
    Param("autostart", False, "configure, activate and arm at start (suite runs)"),
    Param("odometry_timeout", 0.5, "s, older odometry -> zero thrust (node clock)", _seconds(allow_zero=False)),
    Param("reference_timeout", 1.0, "s, older reference -> zero thrust (0 = never stale)", _seconds(allow_zero=True)),
    Param("max_position", 1.0e4, "m, largest usable |position| component"),
    Param("max_linear_velocity", 20.0, "m/s, largest usable |velocity| component"),
    Param("max_angular_velocity", 20.0, "rad/s, largest usable |rate| component"),
    Param("quaternion_norm_tolerance", 1.0e-3, "largest usable | |q| - 1 |"),
    Param("future_tolerance", 0.1, "s a stamp may be ahead of the node clock", _seconds(allow_zero=True)),
    Param("estop_topic", "~/estop", "std_msgs/Bool: true latches the emergency stop ('' = none)"),
    Param("input_qos", "", "'' = topic table (best-effort odometry in realtime) | reliable (keep-all)",
          _one_of(INPUT_QOS_CHOICES)),
    # outputs
    Param("wrench_output", "", "demand | achieved ('' = demand in lockstep, achieved in realtime)",
          _one_of(("", *WRENCH_OUTPUTS))),
    Param("thruster_names", [""], "names in the per-thruster topics ([''] = the vehicle's thruster names)"),
    Param("thruster_topic_pattern", DEFAULT_THRUSTER_TOPIC_PATTERN,
          "per-thruster topic pattern ({model}, {thruster}; relative to the namespace)"),
    Param("model_name", DEFAULT_MODEL_NAME, "model name in the per-thruster topics"),
    Param("publish_cmd_thrust", True, "per-thruster Float64 topics (with a scenario: only if set explicitly; the "
                                      "recorder writes them from thrusters/forces)"),
    Param("publish_internals", True, "the law's internal topics: reference model, memberships, adaptive-gain norms "
                                     "(with a scenario: only if its recording layout has them)"),
    Param("record_bundle", True, "lockstep suite run with its recorder (wait_for_recorder): the topics only the "
                                 "recorder reads (commanded wrench, stamped thrusts, internals) as one message per "
                                 "step on controller/records, which the recorder writes back to their topics"),
    Param("diagnostics_period", -1.0, "s between /diagnostics reports (0 = none; -1 = 1 s, none in lockstep "
                                      "autostart runs)", _finite),
    Param("hardware_id", "", "DiagnosticStatus.hardware_id ('' = the vehicle name)"),
)

PARAMETERS_DOC = "Parameters (auv_control/nodes/controller_params.py PARAMETERS):\n" + "\n".join(
    f"  {p.name} ({type(p.default).__name__}, {p.default!r}{'' if p.read_only else ', settable'}): {p.description}"
    for p in PARAMETERS) + """
  scenario_file, wait_for_recorder, startup_timeout, step_timeout: the suite's common
    parameters (auv_msgs_py/ros_runtime/scenario_params.py); scenario_file is optional here
  realtime_priority (int, -1), realtime_gc (bool, true): auv_msgs_py/ros_runtime/realtime_scheduling.py
    (-1 = 10 with a scenario, 0 = normal scheduling without one)
  use_sim_time (rclpy): default true with a scenario, false without
Inputs must carry exactly world_frame_id / body_frame_id; others are rejected. A parameter the node
does not declare is refused (exit 2)."""


def declare_parameters(node: Any) -> dict[str, Any]:
    """Declare every parameter of PARAMETERS on ``node``; their values, each checked (ConfigError)."""
    values: dict[str, Any] = {}
    for p in PARAMETERS:
        value = declare_typed(node, p.name, p.default, p.description, p.read_only)
        problem = p.check(value) if p.check is not None else None
        if problem is not None:
            raise ConfigError(p.name, problem)
        values[p.name] = value
    return values


@dataclass(frozen=True)
class ControllerSettings:
    """Everything controller_node needs to know before it builds anything (see the node's doc)."""

    common: CommonParameters
    vehicle: VehicleParams
    law_config: ControllerConfig
    controller: str
    time_mode: str
    autostart: bool
    authors_mode: bool
    control_every: int
    control_period_ns: int
    dt_ns: int
    n_steps: int | None
    initial_state: np.ndarray | None
    frames: ExpectedFrames
    limits: InputLimits
    odometry_timeout_ns: int
    reference_timeout_ns: int | None
    wrench_output: str
    diagnostics_period: float
    hardware_id: str
    estop_topic: str
    input_qos: str
    unwrap_reference: bool
    thruster_topic_names: tuple[str, ...]
    cmd_topics: tuple[str, ...]
    publish_cmd_thrust: bool
    publish_internals: bool
    executor: str
    record_bundle: bool = False  # the recorder-only outputs as one message per step (record_bundle.py)
    estimator: bool = False  # the scenario's estimator is on: feedback from odometry/filtered

    @property
    def law_ready(self) -> bool:
        """Laws reset to a known initial state at configuration may run without a reset first (suite runs)."""
        return self.autostart and self.initial_state is not None


def read_settings(node: Any) -> ControllerSettings:
    """Declare and validate every parameter of the controller node (PARAMETERS, the common ones)."""
    common = declare_common(node, require_scenario=False)
    v = declare_parameters(node)
    vehicle_file = v["vehicle_file"]
    if common.scenario_file is None and not vehicle_file:
        raise ConfigError("scenario_file", "required parameter is not set (--ros-args -p "
                                           "scenario_file:=OUT/scenario.yaml), or give vehicle_file:=VEHICLE.yaml "
                                           "to run on a vehicle without a scenario")
    scenario = common.scenario_file
    default_use_sim_time(node, enabled=scenario is not None)
    sim = noise = None
    estimator = False
    choice_name = "lqr"
    law_config: ControllerConfig | None = None
    if scenario is not None:
        data = load_scenario(scenario)
        vehicle = None if vehicle_file else read_section(data, "vehicle", scenario, build_vehicle)
        sim = read_section(data, "simulation", scenario, build_simulation)
        noise = read_section(data, "noise", scenario, lambda d: build_noise(d, sim.seed))
        choice = read_section(data, "controller", scenario, build_controller_section)
        estimator = read_estimator(data, scenario, noise).enabled
        choice_name, law_config = choice.name, choice.config
        recording = read_section({"recording": data.get("recording")}, "recording", scenario, build_recording)
    if vehicle_file:
        vehicle = load_vehicle_file(vehicle_file)
    if v["controller_file"] or law_config is None:
        law_config = load_controller_file(v["controller_file"] or None)
    law_config = with_reference_choices(law_config, v["reference_heading"], v["reference_velocity"])

    mode = v["time_mode"] or (sim.time_mode if sim is not None else "realtime")
    if mode == "lockstep" and sim is None:
        raise ConfigError("time_mode", "lockstep needs scenario_file (its simulation section defines the steps)")
    name = v["controller"]
    if not name:  # the scenario's law: shown by `ros2 param get controller` too
        from rclpy.parameter import Parameter

        name = choice_name
        node.set_parameters([Parameter("controller", Parameter.Type.STRING, name)])

    period = v["control_period"]
    if sim is not None:
        scenario_period_ns = sim.control_every * sim.dt_ns
        if mode == "lockstep" and period and int(round(period * NS_PER_S)) != scenario_period_ns:
            raise ConfigError("control_period", f"lockstep runs at the scenario's control period "
                                                f"({scenario_period_ns * 1e-9:g} s); got {period!r}")
        period_ns = int(round(period * NS_PER_S)) if period else scenario_period_ns
    else:
        period_ns = int(round((period or DEFAULT_CONTROL_PERIOD_S) * NS_PER_S))
    if period_ns < 1_000_000:
        raise ConfigError("control_period", f"must be at least 1 ms, got {period_ns * 1e-9:g} s")

    try:
        convention = check_convention(v["frame_convention"])
    except ValueError as exc:
        raise ConfigError("frame_convention", str(exc)) from None
    frames = ExpectedFrames.for_convention(convention, v["world_frame_id"] or world_frame_id(convention),
                                           v["body_frame_id"] or body_frame_id(convention))
    limits = InputLimits(max_position=v["max_position"], max_linear_velocity=v["max_linear_velocity"],
                         max_angular_velocity=v["max_angular_velocity"],
                         quaternion_norm_tolerance=v["quaternion_norm_tolerance"],
                         max_future_s=v["future_tolerance"])
    autostart = v["autostart"]
    wrench_output = v["wrench_output"] or ("demand" if mode == "lockstep" else "achieved")
    diag = v["diagnostics_period"]
    if diag < 0:
        diag = 0.0 if (mode == "lockstep" and autostart) else 1.0
    ref_timeout = v["reference_timeout"]

    names = tuple(t.name for t in vehicle.thrusters)
    topic_names = v["thruster_names"]
    if topic_names == [""]:
        topic_names = list(names)
    if len(topic_names) != len(names):
        raise ConfigError("thruster_names", f"expected {len(names)} names (thruster order {list(names)}), "
                                            f"got {len(topic_names)}")
    try:
        cmd_topics = tuple(thruster_cmd_topic(t, v["thruster_topic_pattern"], v["model_name"])
                           for t in topic_names)
    except (ValueError, KeyError, IndexError) as exc:
        raise ConfigError("thruster_topic_pattern", str(exc)) from None

    cmd_thrust, internals = v["publish_cmd_thrust"], v["publish_internals"]
    if scenario is not None:  # a suite run publishes what its recording layout records, at most
        keys = recording.topic_keys(internals_needed=dataclasses.replace(choice, name=name).heading_from_model)
        internals = internals and INTERNAL_TOPIC_KEYS[0] in keys
        # the recorder writes the per-thruster records from thrusters/forces (the same values): on DDS
        # they would be six deliveries per step that no suite node reads; -p publish_cmd_thrust:=true opts in
        cmd_thrust = cmd_thrust and "publish_cmd_thrust" in getattr(node, "_parameter_overrides", {})
    return ControllerSettings(
        common=common, vehicle=vehicle, law_config=law_config, controller=name, time_mode=mode,
        autostart=autostart, authors_mode=noise is not None and noise.mode == "authors",
        control_every=sim.control_every if sim is not None else 1, control_period_ns=period_ns,
        dt_ns=sim.dt_ns if sim is not None else period_ns, n_steps=sim.n_steps if sim is not None else None,
        initial_state=np.array(sim.initial_state, dtype=np.float64) if sim is not None else None,
        frames=frames, limits=limits, odometry_timeout_ns=int(round(v["odometry_timeout"] * NS_PER_S)),
        reference_timeout_ns=int(round(ref_timeout * NS_PER_S)) if ref_timeout > 0 else None,
        wrench_output=wrench_output, diagnostics_period=diag, hardware_id=v["hardware_id"] or vehicle.name,
        estop_topic=v["estop_topic"], input_qos=v["input_qos"], unwrap_reference=v["unwrap_reference"],
        thruster_topic_names=tuple(topic_names), cmd_topics=cmd_topics, publish_cmd_thrust=cmd_thrust,
        publish_internals=internals,
        record_bundle=bool(v["record_bundle"]) and scenario is not None and mode == "lockstep"
        and common.wait_for_recorder,
        executor=v["executor"] or ("lean" if scenario is not None else "standard"), estimator=estimator)
