"""disturbance_node over DDS: one WrenchStamped per /clock step with the paper's 40 cm wave pulse
tau_ext = 0.4 cos(2 w t) on all six axes, w = 20 deg/s, on only for 11.2 < t < 20.2 s (MODEL.md 4)."""
from __future__ import annotations

import math

import pytest
from geometry_msgs.msg import WrenchStamped
from rosgraph_msgs.msg import Clock

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from node_test_helpers import lockstep_qos, wait_exit, wait_readers

pytestmark = pytest.mark.ros
DT_NS = 5_000_000


def test_wave_pulse_schedule_and_exit_after_step_n(start_node, peer, scenario) -> None:
    n = 4100  # duration 20.5 s
    node = start_node("auv_sim.nodes.disturbance_node",
                      scenario_file=scenario(name="paper_disturbance", duration=n * DT_NS * 1e-9), lead_steps=0)
    got: list[WrenchStamped] = []
    peer.node.create_subscription(WrenchStamped, "/auv/disturbance/wrench", got.append, lockstep_qos())
    clock = peer.node.create_publisher(Clock, "/clock", topic_qos("clock", "lockstep"))
    wait_readers(peer, clock)
    steps = [0, 2239, 2240, 2241, 3000, 4039, 4040, 4041, n]
    for k in steps:
        clock.publish(conv.ns_to_clock(k * DT_NS))
    peer.spin_until(lambda: len(got) == len(steps), 10.0, "one wrench per clock step")
    assert wait_exit(node, peer) == 0
    omega2 = 2.0 * math.radians(20.0)
    for k, msg in zip(steps, got):
        t = k * DT_NS * 1e-9
        assert conv.header_stamp_ns(msg) == k * DT_NS and msg.header.frame_id == "base_link_frd"
        on = 11_200_000_000 < k * DT_NS < 20_200_000_000  # t_k = 11.2 s exactly is not inside (integer ns)
        expected = 0.4 * math.cos(omega2 * t) if on else 0.0
        assert conv.wrench_stamped_to_wrench(msg).tolist() == pytest.approx([expected] * 6, abs=1e-12)
    assert not conv.wrench_stamped_to_wrench(got[2]).any()  # exactly t_on: still off (strict)
    assert conv.wrench_stamped_to_wrench(got[3])[0] == pytest.approx(0.4 * math.cos(omega2 * 11.205), abs=1e-12)


def test_lead_publishes_the_next_step_ahead(start_node, peer, scenario) -> None:
    n = 5
    node = start_node("auv_sim.nodes.disturbance_node",
                      scenario_file=scenario(name="paper_disturbance", duration=n * DT_NS * 1e-9), lead_steps=1)
    got: list[WrenchStamped] = []
    peer.node.create_subscription(WrenchStamped, "/auv/disturbance/wrench", got.append, lockstep_qos())
    clock = peer.node.create_publisher(Clock, "/clock", topic_qos("clock", "lockstep"))
    wait_readers(peer, clock)
    peer.spin_until(lambda: len(got) == 1, 10.0, "the wrench of step 0 before any /clock")
    for k in range(n):
        clock.publish(conv.ns_to_clock(k * DT_NS))
        peer.spin_until(lambda: len(got) == k + 2, 10.0, f"the wrench of step {k + 1}")
    assert [conv.header_stamp_ns(m) for m in got] == [k * DT_NS for k in range(n + 1)]
    assert wait_exit(node, peer) == 0  # step N published at /clock t_(N-1)


@pytest.mark.parametrize("poll_period", [0.0, 0.003])
def test_a_long_lead_paced_by_a_lockstep_simulator_delivers_every_step_in_order(start_node, peer, scenario,
                                                                               poll_period: float) -> None:
    """lead_steps 8 (the default) with and without timed /clock polls (lead_pacing): a peer that, like the
    simulator, publishes /clock t_k as soon as it holds the wrench of step k gets every wrench once, in order."""
    n = 400
    node = start_node("auv_sim.nodes.disturbance_node",
                      scenario_file=scenario(name="paper_disturbance", duration=n * DT_NS * 1e-9),
                      poll_period=poll_period)
    got: list[WrenchStamped] = []
    peer.node.create_subscription(WrenchStamped, "/auv/disturbance/wrench", got.append, lockstep_qos())
    clock = peer.node.create_publisher(Clock, "/clock", topic_qos("clock", "lockstep"))
    wait_readers(peer, clock)
    peer.spin_until(lambda: len(got) == 8, 10.0, "the wrenches of steps 0 .. 7 before any /clock")
    for k in range(n - 7):
        peer.spin_until(lambda: len(got) >= k + 1, 10.0, f"the wrench of step {k}")
        clock.publish(conv.ns_to_clock(k * DT_NS))
    peer.spin_until(lambda: len(got) == n + 1, 10.0, "the wrench of step N")
    assert [conv.header_stamp_ns(m) for m in got] == [k * DT_NS for k in range(n + 1)]
    assert wait_exit(node, peer) == 0
