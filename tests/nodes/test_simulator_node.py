"""simulator_node over DDS in lockstep: step k+1 is published only after the command and the
disturbance of step k arrived, integrates exactly as auv_sim.Plant (saturation included), holds the
command between controller evaluations without waiting, and exits 0 after the inputs of step N."""
from __future__ import annotations

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_sim.plant import Plant
from auv_sim.vehicle import Vehicle
from node_test_helpers import lockstep_qos, wait_exit, wait_readers

pytestmark = pytest.mark.ros
DT_NS = 5_000_000
X0 = np.array([2.5, -2.5, 0.0, 0.0, 0.0, np.pi, 0, 0, 0, 0, 0, 0])


class SimPeer:
    """The simulator's lockstep peers played by the test: reads state and clock, sends f and tau_ext."""

    def __init__(self, peer) -> None:
        self.peer = peer
        self.states: list[Odometry] = []
        self.clocks: list[int] = []
        n = peer.node
        n.create_subscription(Odometry, "/auv/odometry/true", self.states.append, lockstep_qos())
        n.create_subscription(Clock, "/clock", lambda m: self.clocks.append(conv.clock_to_ns(m)),
                              topic_qos("clock", "lockstep"))
        self.cmd = n.create_publisher(Float64MultiArray, "/auv/thrusters/forces", lockstep_qos())
        self.dist = n.create_publisher(WrenchStamped, "/auv/disturbance/wrench", lockstep_qos())

    def wait_started(self) -> None:
        wait_readers(self.peer, self.cmd)
        wait_readers(self.peer, self.dist)
        self.peer.spin_until(lambda: len(self.states) >= 1, 20.0, "step 0")

    def send(self, k: int, f: np.ndarray | None, tau: np.ndarray | None) -> None:
        if f is not None:
            self.cmd.publish(conv.thrusts_to_float64_multi_array(f))
        if tau is not None:
            self.dist.publish(conv.wrench_to_wrench_stamped(tau, k * DT_NS, frame_id="base_link_frd"))


def _same_state(msg: Odometry, x: np.ndarray) -> bool:
    expected = conv.state_to_odometry(x, conv.header_stamp_ns(msg))
    a, b = msg.pose.pose, expected.pose.pose
    return ([a.position.x, a.position.y, a.position.z, a.orientation.x, a.orientation.y, a.orientation.z,
             a.orientation.w] == [b.position.x, b.position.y, b.position.z, b.orientation.x, b.orientation.y,
                                  b.orientation.z, b.orientation.w]
            and conv.odometry_to_state(msg)[6:].tolist() == x[6:].tolist())


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_waits_for_inputs_and_integrates_like_plant(start_node, peer, scenario, integrator: str) -> None:
    n = 4
    sc = scenario(duration=n * DT_NS * 1e-9, edit=lambda d: d["simulation"].update(integrator=integrator))
    node = start_node("auv_sim.nodes.simulator_node", scenario_file=sc, expected_clock_readers=1)
    sim = SimPeer(peer)
    sim.wait_started()
    assert conv.header_stamp_ns(sim.states[0]) == 0 and _same_state(sim.states[0], X0)
    plant = Plant(Vehicle.paper_auv(), integrator)
    rng = np.random.default_rng(3)
    x = X0.copy()
    for k in range(n + 1):
        f = rng.normal(scale=2.5, size=6)  # beyond +-1.75 N: saturated at the actuators
        tau = rng.normal(scale=0.4, size=6)
        sim.send(k, None, tau)
        peer.spin_for(0.3)
        assert len(sim.states) == k + 1, f"step {k + 1} published before the command of step {k}"
        sim.send(k, f, None)
        if k == n:
            break
        peer.spin_until(lambda: len(sim.states) == k + 2, 10.0, f"step {k + 1}")
        x = plant.step(x, f, 0.005, tau_ext=tau)
        msg = sim.states[k + 1]
        assert conv.header_stamp_ns(msg) == (k + 1) * DT_NS
        assert _same_state(msg, x)
    assert wait_exit(node, peer) == 0
    assert sim.clocks == [k * DT_NS for k in range(n + 1)]
    # the commands were beyond the limits: what was integrated is the saturated thrust (MODEL.md 2)
    clipped = np.clip(f, -1.75, 1.75)
    assert (np.abs(f) > 1.75).any()
    assert np.array_equal(plant.step(X0, f, 0.005), plant.step(X0, clipped, 0.005))


def test_holds_the_command_between_evaluations_without_waiting(start_node, peer, scenario) -> None:
    n = 4
    sc = scenario(duration=n * DT_NS * 1e-9, edit=lambda d: d["simulation"].update(control_period=0.01))
    node = start_node("auv_sim.nodes.simulator_node", scenario_file=sc, expected_clock_readers=1)
    sim = SimPeer(peer)
    sim.wait_started()
    plant = Plant(Vehicle.paper_auv(), "euler")
    f0, f2, f4 = np.full(6, 0.5), np.full(6, -0.8), np.full(6, 0.1)
    tau = np.zeros(6)
    sim.send(0, f0, tau)
    peer.spin_until(lambda: len(sim.states) == 2, 10.0, "step 1")
    sim.send(1, None, tau)  # step 1 is not a control step: no command needed
    peer.spin_until(lambda: len(sim.states) == 3, 10.0, "step 2 without a command for step 1")
    x1 = plant.step(X0, f0, 0.005)
    x2 = plant.step(x1, f0, 0.005)  # f0 held over step 1
    assert _same_state(sim.states[2], x2)
    sim.send(1, np.full(6, 9.0), None)  # the controller's held message of step 1 (ignored)
    sim.send(2, None, tau)
    peer.spin_for(0.3)
    assert len(sim.states) == 3  # step 2 is a control step: waits for the third command message
    sim.send(2, f2, None)
    peer.spin_until(lambda: len(sim.states) == 4, 10.0, "step 3")
    assert _same_state(sim.states[3], plant.step(x2, f2, 0.005))
    sim.send(3, f2, tau)
    peer.spin_until(lambda: len(sim.states) == 5, 10.0, "step 4")
    sim.send(4, f4, tau)  # step N: its command is awaited before the simulator ends
    assert wait_exit(node, peer) == 0


def test_peers_missing_at_start_up_is_exit_3_naming_them(start_node, peer, scenario) -> None:
    node = start_node("auv_sim.nodes.simulator_node", scenario_file=scenario(), startup_timeout=1.0)
    assert wait_exit(node, peer, timeout=20.0) == 3
    out = node.output
    assert "/auv/thrusters/forces has 0 of 1 publishers (controller)" in out
    assert "/auv/odometry/true has 0 of 1 reliable readers (noise injector)" in out


def test_realtime_mode_is_paced_by_the_wall_clock(start_node, peer, scenario) -> None:
    import time

    n = 60  # 0.3 s of simulated time at dt = 5 ms
    sc = scenario(duration=n * DT_NS * 1e-9, edit=lambda d: d["simulation"].update(time_mode="realtime"))
    node = start_node("auv_sim.nodes.simulator_node", scenario_file=sc, expected_clock_readers=0)
    states: list[tuple[float, Odometry]] = []
    peer.node.create_subscription(Odometry, "/auv/odometry/true", lambda m: states.append((time.monotonic(), m)),
                                  topic_qos("odom_true", "realtime"))  # best effort in realtime (topic table)
    cmd = peer.node.create_publisher(Float64MultiArray, "/auv/thrusters/forces", topic_qos("thruster_forces", "realtime"))
    peer.node.create_publisher(WrenchStamped, "/auv/disturbance/wrench", topic_qos("disturbance_wrench", "realtime"))
    wait_readers(peer, cmd)
    cmd.publish(conv.thrusts_to_float64_multi_array(np.full(6, 1.0)))  # used from the next tick on, never awaited
    assert wait_exit(node, peer, timeout=20.0) == 0
    peer.spin_for(0.2)
    stamps = [conv.header_stamp_ns(m) for _, m in states]
    got = f"{len(stamps)} of {n + 1} samples, last stamp {stamps[-1] if stamps else None}"
    assert stamps == sorted(stamps) and len(stamps) >= 0.8 * (n + 1) and stamps[-1] == n * DT_NS, got
    wall = states[-1][0] - states[0][0]
    simulated = (stamps[-1] - stamps[0]) * 1e-9
    assert wall == pytest.approx(simulated, rel=0.5), f"{wall:.3f} s wall for {simulated:.3f} s simulated ({got})"
    assert conv.odometry_to_state(states[-1][1])[6] > 0.0  # the surge thrust accelerated the vehicle


def test_a_best_effort_monitor_does_not_open_the_gate(start_node, peer, scenario) -> None:
    """A plotter reading odometry/true best-effort is not the noise injector: the simulator keeps waiting."""
    node = start_node("auv_sim.nodes.simulator_node", scenario_file=scenario(), startup_timeout=2.0,
                      expected_clock_readers=0)
    got: list[Odometry] = []
    peer.node.create_subscription(Odometry, "/auv/odometry/true", got.append, topic_qos("odom_true", "realtime"))
    peer.node.create_publisher(Float64MultiArray, "/auv/thrusters/forces", lockstep_qos())
    peer.node.create_publisher(WrenchStamped, "/auv/disturbance/wrench", lockstep_qos())
    assert wait_exit(node, peer, timeout=20.0) == 3
    assert got == [] and "0 of 1 reliable readers" in node.output
