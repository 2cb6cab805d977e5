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

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.frames import body_frame_id, check_convention, world_frame_id
from auv_msgs_py.ros_runtime.scenario_params import (
    CommonParameters,
    declare_common,
    declare_typed,
    load_scenario,
    read_section,
)
from auv_msgs_py.ros_runtime.sim_clock import default_use_sim_time
from auv_msgs_py.topics import DEFAULT_MODEL_NAME, DEFAULT_THRUSTER_TOPIC_PATTERN, thruster_cmd_topic
from auv_sim.nodes.scenario_sections import build_noise, build_simulation, build_vehicle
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

    @property
    def law_ready(self) -> bool:
        """Laws reset to a known initial state at configuration may run without a reset first (suite runs)."""
        return self.autostart and self.initial_state is not None


def _seconds(node: Any, name: str, default: float, description: str, allow_zero: bool = False) -> float:
    v = declare_typed(node, name, default, description, True)
    if not math.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        raise ConfigError(name, f"must be a finite number of seconds {'>= 0' if allow_zero else '> 0'}, got {v!r}")
    return v


def read_settings(node: Any) -> ControllerSettings:
    """Declare and validate every parameter of the controller node."""
    common = declare_common(node, require_scenario=False)
    vehicle_file = declare_typed(node, "vehicle_file", "", "vehicle YAML (or shipped name); replaces the scenario's "
                                                           "vehicle section", True)
    controller_file = declare_typed(node, "controller_file", "", "controller options YAML ('' = the scenario's "
                                                                 "or the packaged defaults)", True)
    if common.scenario_file is None and not vehicle_file:
        raise ConfigError("scenario_file", "required parameter is not set (--ros-args -p "
                                           "scenario_file:=OUT/scenario.yaml), or give vehicle_file:=VEHICLE.yaml "
                                           "to run on a vehicle without a scenario")
    scenario = common.scenario_file
    default_use_sim_time(node, enabled=scenario is not None)
    sim = noise = None
    choice_name = "lqr"
    law_config: ControllerConfig | None = None
    if scenario is not None:
        data = load_scenario(scenario)
        vehicle = None if vehicle_file else read_section(data, "vehicle", scenario, build_vehicle)
        sim = read_section(data, "simulation", scenario, build_simulation)
        noise = read_section(data, "noise", scenario, lambda d: build_noise(d, sim.seed))
        choice = read_section(data, "controller", scenario, build_controller_section)
        choice_name, law_config = choice.name, choice.config
    if vehicle_file:
        vehicle = load_vehicle_file(vehicle_file)
    if controller_file or law_config is None:
        law_config = load_controller_file(controller_file or None)
    heading = declare_typed(node, "reference_heading", "", "'' | authors | guidance: heading reference of every law",
                            True)
    velocity = declare_typed(node, "reference_velocity", "", "'' | zero | feedforward: velocity reference of every "
                                                             "law", True)
    law_config = with_reference_choices(law_config, heading, velocity)

    mode = declare_typed(node, "time_mode", "", "lockstep | realtime ('' = the scenario's, realtime without one)",
                         True) or (sim.time_mode if sim is not None else "realtime")
    if mode not in ("lockstep", "realtime"):
        raise ConfigError("time_mode", f"must be 'lockstep', 'realtime' or '', got {mode!r}")
    if mode == "lockstep" and sim is None:
        raise ConfigError("time_mode", "lockstep needs scenario_file (its simulation section defines the steps)")
    autostart = declare_typed(node, "autostart", False, "configure + activate + arm at start (suite runs)", True)
    name = declare_typed(node, "controller", choice_name, "lqr | mrac | mrafc (may change at run time)")
    if name not in CONTROLLER_NAMES:
        raise ConfigError("controller", f"must be one of {list(CONTROLLER_NAMES)}, got {name!r}")

    period = _seconds(node, "control_period", 0.0, "s, realtime control timer (0 = the scenario's, or 0.05)", True)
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

    convention = declare_typed(node, "frame_convention", "NED", "NED | ENU: convention of the odometry, reference "
                                                                "and wrench (REP-103)", True)
    try:
        convention = check_convention(convention)
    except ValueError as exc:
        raise ConfigError("frame_convention", str(exc)) from None
    world = declare_typed(node, "world_frame_id", "", "header.frame_id of the inputs ('' = odom_ned / odom)", True)
    body = declare_typed(node, "body_frame_id", "", "child_frame_id of the inputs and the wrench's frame ('' = "
                                                    "base_link_frd / base_link)", True)
    frames = ExpectedFrames.for_convention(convention, world or world_frame_id(convention),
                                           body or body_frame_id(convention))
    limits = InputLimits(
        max_position=declare_typed(node, "max_position", 1.0e4, "m, largest usable |position| component", True),
        max_linear_velocity=declare_typed(node, "max_linear_velocity", 20.0, "m/s, largest usable |velocity| "
                                                                             "component", True),
        max_angular_velocity=declare_typed(node, "max_angular_velocity", 20.0, "rad/s, largest usable |rate| "
                                                                               "component", True),
        quaternion_norm_tolerance=declare_typed(node, "quaternion_norm_tolerance", 1.0e-3,
                                                "largest usable | |q| - 1 |", True),
        max_future_s=_seconds(node, "future_tolerance", 0.1, "s a stamp may be ahead of the node clock", True),
    )
    odom_timeout = _seconds(node, "odometry_timeout", 0.5, "s, older odometry -> zero thrust (node clock)")
    ref_timeout = _seconds(node, "reference_timeout", 1.0, "s, older reference -> zero thrust (0 = never stale)",
                           True)
    wrench_output = declare_typed(node, "wrench_output", "", "demand | achieved ('' = demand in lockstep, achieved "
                                                             "in realtime)", True) or \
        ("demand" if mode == "lockstep" else "achieved")
    if wrench_output not in WRENCH_OUTPUTS:
        raise ConfigError("wrench_output", f"must be one of {list(WRENCH_OUTPUTS)} or '', got {wrench_output!r}")
    diag = declare_typed(node, "diagnostics_period", -1.0, "s between /diagnostics reports (0 = none; -1 = 1 s, "
                                                           "none in lockstep autostart runs)", True)
    if diag < 0:
        diag = 0.0 if (mode == "lockstep" and autostart) else 1.0
    if not math.isfinite(diag):
        raise ConfigError("diagnostics_period", f"must be finite, got {diag!r}")
    hardware_id = declare_typed(node, "hardware_id", "", "DiagnosticStatus.hardware_id ('' = the vehicle name)", True)
    estop_topic = declare_typed(node, "estop_topic", "~/estop", "std_msgs/Bool: true latches the emergency stop "
                                                                "('' = none)", True)
    input_qos = declare_typed(node, "input_qos", "", "'' = topic table (best-effort odometry in realtime) | "
                                                     "reliable (keep-all)", True)
    if input_qos not in INPUT_QOS_CHOICES:
        raise ConfigError("input_qos", f"must be one of {list(INPUT_QOS_CHOICES)}, got {input_qos!r}")
    unwrap = declare_typed(node, "unwrap_reference", False, "take the reference's angles nearest to the measured "
                                                            "ones", True)

    names = tuple(t.name for t in vehicle.thrusters)
    topic_names = declare_typed(node, "thruster_names", list(names), "names in the per-thruster topics", True)
    pattern = declare_typed(node, "thruster_topic_pattern", DEFAULT_THRUSTER_TOPIC_PATTERN,
                            "per-thruster topic pattern ({prefix}, {model}, {thruster})", True)
    model = declare_typed(node, "model_name", DEFAULT_MODEL_NAME, "model name in the per-thruster topics", True)
    publish_cmd = declare_typed(node, "publish_cmd_thrust", True, "per-thruster Float64 topics", True)
    if len(topic_names) != len(names):
        raise ConfigError("thruster_names", f"expected {len(names)} names (thruster order {list(names)}), "
                                            f"got {len(topic_names)}")
    try:
        cmd_topics = tuple(thruster_cmd_topic(t, common.topic_prefix, pattern, model) for t in topic_names)
    except (ValueError, KeyError, IndexError) as exc:
        raise ConfigError("thruster_topic_pattern", str(exc)) from None

    return ControllerSettings(
        common=common, vehicle=vehicle, law_config=law_config, controller=name, time_mode=mode,
        autostart=autostart, authors_mode=noise is not None and noise.mode == "authors",
        control_every=sim.control_every if sim is not None else 1, control_period_ns=period_ns,
        dt_ns=sim.dt_ns if sim is not None else period_ns, n_steps=sim.n_steps if sim is not None else None,
        initial_state=np.array(sim.initial_state, dtype=np.float64) if sim is not None else None,
        frames=frames, limits=limits, odometry_timeout_ns=int(round(odom_timeout * NS_PER_S)),
        reference_timeout_ns=int(round(ref_timeout * NS_PER_S)) if ref_timeout > 0 else None,
        wrench_output=wrench_output, diagnostics_period=diag, hardware_id=hardware_id or vehicle.name,
        estop_topic=estop_topic, input_qos=input_qos, unwrap_reference=unwrap,
        thruster_topic_names=tuple(topic_names), cmd_topics=cmd_topics, publish_cmd_thrust=publish_cmd)
