"""controller_node over DDS: lifecycle gating (nothing before activation and arming), one command per step equal
to the law's output, held between evaluations, and a run-time switch of law through the parameter
service whose first command is exactly the new law's output from a reset at the measured state."""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from lifecycle_msgs.msg import Transition
from lifecycle_msgs.srv import ChangeState
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64, Float64MultiArray
from std_srvs.srv import SetBool

from auv_control.controller_factory import ControllerConfig, make_controller
from auv_control.nodes.scenario_sections import build_controller_section
from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.scenario_params import load_scenario
from auv_sim.nodes.scenario_sections import build_vehicle
from auv_sim.vehicle import Vehicle
from node_test_helpers import lockstep_qos, wait_exit, wait_readers

pytestmark = pytest.mark.ros
MODULE = "auv_control.nodes.controller_node"
DT_NS = 5_000_000


class ControllerPeer:
    """Plays noise injector, guidance and simulator for the controller; records its outputs."""

    def __init__(self, peer) -> None:
        self.peer = peer
        n = peer.node
        self.measured = n.create_publisher(Odometry, "/auv/odometry/measured", lockstep_qos())
        self.reference = n.create_publisher(Odometry, "/auv/guidance/reference", lockstep_qos())
        self.thrusts: list[np.ndarray] = []
        self.wrenches: list[WrenchStamped] = []
        self.records: list[JointState] = []
        self.memberships: list[JointState] = []
        self.port: list[float] = []
        n.create_subscription(Float64MultiArray, "/auv/thrusters/forces",
                              lambda m: self.thrusts.append(conv.float64_multi_array_to_thrusts(m)), lockstep_qos())
        n.create_subscription(WrenchStamped, "/auv/thruster_manager/input_stamped", self.wrenches.append, lockstep_qos())
        n.create_subscription(JointState, "/auv/thrusters/forces_stamped", self.records.append, lockstep_qos())
        n.create_subscription(JointState, "/auv/controller/memberships", self.memberships.append, lockstep_qos())
        n.create_subscription(Float64, "/auv/model/auv/joint/port_joint/cmd_thrust",
                              lambda m: self.port.append(m.data), lockstep_qos())

    def step(self, k: int, x: np.ndarray, eta_ref: np.ndarray, wait: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Send step k; returns (state, eta_ref) as the node decodes them (what its law sees)."""
        m = conv.state_to_odometry(x, k * DT_NS, frame_id="odom_ned", child_frame_id="base_link_frd")
        r = conv.reference_to_odometry(eta_ref, None, k * DT_NS, frame_id="odom_ned", child_frame_id="base_link_frd")
        self.reference.publish(r)
        self.measured.publish(m)
        if wait:
            self.peer.spin_until(lambda: len(self.thrusts) == k + 1, 10.0, f"the command of step {k}")
        return conv.odometry_to_state(m), conv.odometry_to_reference(r)[0]

    def call(self, srv_type, name: str, request):
        client = self.peer.node.create_client(srv_type, name)
        assert client.wait_for_service(timeout_sec=10.0), name
        future = client.call_async(request)
        self.peer.spin_until(future.done, 10.0, f"{name} response")
        self.peer.node.destroy_client(client)
        return future.result()


def _laws(scenario_file):
    data = load_scenario(scenario_file)
    vehicle = Vehicle(build_vehicle(data["vehicle"]))
    config: ControllerConfig = build_controller_section(data["controller"]).config
    return vehicle, config


def _state(k: int) -> tuple[np.ndarray, np.ndarray]:
    x = np.array([2.5 + 0.01 * k, -2.5 + 0.004 * k, 0.02 * k, 0.01, -0.02, 3.0 - 0.01 * k,
                  0.05, 0.0, 0.01, 0.0, 0.001, 0.002])
    eta = np.array([2.5, -2.45 + 0.001 * k, 0.001 * k, 0.0, 0.0, 3.1])
    return x, eta


def test_switch_at_run_time_starts_the_new_law_from_the_measured_state(start_node, peer, scenario) -> None:
    sc = scenario(duration=6 * DT_NS * 1e-9, edit=lambda d: d["controller"].update(name="lqr"))
    node = start_node(MODULE, scenario_file=sc, autostart=True, publish_cmd_thrust=True)
    cp = ControllerPeer(peer)
    wait_readers(peer, cp.measured)
    wait_readers(peer, cp.reference)
    vehicle, config = _laws(sc)
    lqr = make_controller("lqr", vehicle, config)
    x0 = np.array([2.5, -2.5, 0, 0, 0, np.pi, 0, 0, 0, 0, 0, 0])
    lqr.reset(x0)
    for k in range(3):
        seen, eta = cp.step(k, *_state(k))
        out = lqr.update(k * DT_NS * 1e-9, seen, eta, np.zeros(6))
        assert np.array_equal(cp.thrusts[k], out.thrusts)
    assert (np.abs(cp.thrusts[0]) == 1.75).any()  # the LQR's ~1e4 gains saturate (MODEL.md 5.1)
    value = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="mrafc")
    result = cp.call(SetParameters, "/auv/controller/set_parameters",
                     SetParameters.Request(parameters=[Parameter(name="controller", value=value)]))
    assert result.results[0].successful
    bad = ParameterValue(type=ParameterType.PARAMETER_STRING, string_value="pid")
    result = cp.call(SetParameters, "/auv/controller/set_parameters",
                     SetParameters.Request(parameters=[Parameter(name="controller", value=bad)]))
    assert not result.results[0].successful and "must be one of" in result.results[0].reason
    mrafc = make_controller("mrafc", vehicle, config)
    for k in range(3, 7):
        seen, eta = cp.step(k, *_state(k))
        if k == 3:
            mrafc.reset(seen)  # the new law starts from the measured state of the switch step
        out = mrafc.update(k * DT_NS * 1e-9, seen, eta, np.zeros(6))
        assert np.array_equal(cp.thrusts[k], out.thrusts), k
    assert wait_exit(node, peer) == 0  # after step N = 6
    peer.spin_until(lambda: len(cp.wrenches) == 7 and len(cp.records) == 7 and len(cp.port) == 7, 10.0, "outputs")
    assert [conv.header_stamp_ns(w) for w in cp.wrenches] == [k * DT_NS for k in range(7)]
    assert all(np.array_equal(conv.joint_state_to_thrusts(r), f) for r, f in zip(cp.records, cp.thrusts))
    assert cp.port == [f[0] for f in cp.thrusts]
    assert [conv.header_stamp_ns(m) for m in cp.memberships] == [k * DT_NS for k in range(3, 7)]  # MRAFC only
    # memberships of the reference model's yaw, reset to the measured 2.97 rad = 170.17 deg at the switch:
    # MODEL.md 5.3 triangles, mu_1 = (deg - 91) / 89 and mu_2 = (179 - deg) / 89 there, normalised
    mu = conv.joint_state_values(cp.memberships[0], ["mu_1", "mu_2", "mu_3", "mu_4"])
    deg = np.degrees(_state(3)[0][5])
    m1, m2 = (deg - 91.0) / 89.0, (179.0 - deg) / 89.0
    assert mu.tolist() == pytest.approx([m1 / (m1 + m2), m2 / (m1 + m2), 0.0, 0.0], abs=1e-6)


def test_lifecycle_publishes_nothing_until_activated_and_holds_between_evaluations(start_node, peer, scenario) -> None:
    sc = scenario(duration=1.0, edit=lambda d: (d["controller"].update(name="mrafc"),
                                                d["simulation"].update(control_period=0.01)))
    start_node(MODULE, scenario_file=sc)  # no autostart: unconfigured
    cp = ControllerPeer(peer)
    peer.spin_for(1.5)
    assert cp.measured.get_subscription_count() == 0  # not even subscribed before activation
    for transition in (Transition.TRANSITION_CONFIGURE, Transition.TRANSITION_ACTIVATE):
        res = cp.call(ChangeState, "/auv/controller/change_state", ChangeState.Request(transition=Transition(id=transition)))
        assert res.success
    assert cp.call(SetBool, "/auv/controller/arm", SetBool.Request(data=True)).success  # activation alone does not arm
    wait_readers(peer, cp.measured)
    wait_readers(peer, cp.reference)
    vehicle, config = _laws(sc)
    law = make_controller("mrafc", vehicle, config)
    expected = []
    for k in range(4):
        seen, eta = cp.step(k, *_state(k))
        if k == 0:
            law.reset(seen)  # armed by the service: the law starts from the measured state of its first step
        if k % 2 == 0:
            expected.append(law.update(k * DT_NS * 1e-9, seen, eta, np.zeros(6)).thrusts)
        else:
            expected.append(expected[-1])  # held between evaluations (control_period = 2 dt)
        assert np.array_equal(cp.thrusts[k], expected[k]), k
    res = cp.call(ChangeState, "/auv/controller/change_state",
                  ChangeState.Request(transition=Transition(id=Transition.TRANSITION_DEACTIVATE)))
    assert res.success
    cp.step(4, *_state(4), wait=False)
    peer.spin_for(0.5)
    assert len(cp.thrusts) == 4  # inactive: nothing published


@pytest.mark.parametrize("profile, recording, params, thrusters, internals", [
    ("default", {"layout": "standard"}, {}, 0, 0),
    # the recorder writes the per-thruster records from thrusters/forces: published only when asked for
    ("default", {"layout": "standard", "cmd_thrust": True, "internals": True}, {}, 0, 1),
    ("paper", {"layout": "paper"}, {"publish_cmd_thrust": True}, 1, 1),
    # the authors' heading at the reference model's position: the metrics need the internals
    ("paper", {"layout": "standard"}, {}, 0, 1),
])
def test_a_suite_run_publishes_what_its_recording_layout_records(start_node, peer, scenario, profile: str, recording,
                                                                 params, thrusters: int, internals: int) -> None:
    """layout standard: no internal topic is even created (the node's parameters are on by default, as
    for the drop-in), the opt-in flag brings them back; the per-thruster topics only with an explicit
    publish_cmd_thrust (a suite's recorder writes them from the thrust vector)."""
    sc = scenario(profile=profile, duration=2 * DT_NS * 1e-9,
                  edit=lambda d: (d["controller"].update(name="mrafc"), d.update(recording=recording)))
    node = start_node(MODULE, scenario_file=sc, autostart=True, **params)
    cp = ControllerPeer(peer)
    wait_readers(peer, cp.measured)
    wait_readers(peer, cp.reference)
    cp.step(0, *_state(0))
    optional = ("/auv/model/auv/joint/port_joint/cmd_thrust", "/auv/controller/memberships",
                "/auv/controller/reference_model")
    # the node's publishers are all created at configuration, before its first command
    assert [len(peer.node.get_publishers_info_by_topic(t)) for t in optional] == [thrusters, internals, internals]
    for k in (1, 2):
        cp.step(k, *_state(k))
    assert wait_exit(node, peer) == 0
    peer.spin_until(lambda: len(cp.records) == 3, 10.0, "the thrust records")
    assert (len(cp.port), len(cp.memberships)) == (3 * thrusters, 3 * internals)
