"""reference_node over DDS: the latched path reaches a late subscriber, and each /clock step t_k gets
reference sample k (pose eta_ref, twist nu_ref), the last sample held after the trajectory ends."""
from __future__ import annotations

import math

import numpy as np
import pytest
from nav_msgs.msg import Odometry, Path
from rosgraph_msgs.msg import Clock

from auv_guidance.guidance_config import SpiralSpec, build_reference
from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from node_test_helpers import lockstep_qos, wait_exit, wait_readers, wait_writers

pytestmark = pytest.mark.ros
MODULE = "auv_guidance.nodes.reference_node"
DT_NS = 5_000_000


def _expected_count(k: int, n: int, lead: int) -> int:
    """References received after /clock t_k: samples 0 .. k + lead (at most N)."""
    return min(k + lead, n) + 1


def _drive(start_node, peer, scenario_file, n: int, lead: int = 1) -> tuple[list[Odometry], int]:
    node = start_node(MODULE, scenario_file=scenario_file, lead_steps=lead)
    refs: list[Odometry] = []
    sub = peer.node.create_subscription(Odometry, "/auv/guidance/reference", refs.append, lockstep_qos())
    clock = peer.node.create_publisher(Clock, "/clock", topic_qos("clock", "lockstep"))
    wait_readers(peer, clock)  # the node subscribes to /clock once its reference has a reader
    # Matching is per direction: our writer knowing the node's reader (above) does not mean the node's
    # /clock reader knows our writer yet; the suspected cause of a one-off CI timeout with lead 0 (the
    # first /clock or reference never arrived). Our reader must know the node's writer, and the node's
    # reader gets a moment to match ours.
    wait_writers(peer, sub)
    peer.settle(0.3)
    peer.spin_until(lambda: len(refs) == lead, 10.0, f"the {lead} samples published ahead")
    for k in range(n + 1 - lead):
        clock.publish(conv.ns_to_clock(k * DT_NS))
        peer.spin_until(lambda: len(refs) == _expected_count(k, n, lead), 10.0, f"reference {k + lead}")
    code = wait_exit(node, peer)
    peer.node.destroy_subscription(sub)
    return refs, code


@pytest.mark.parametrize("lead", [0, 1, 8])
def test_spiral_reference_per_clock_and_latched_path(start_node, peer, scenario, lead: int) -> None:
    n = 12
    path_file = scenario(name="paper_ideal", duration=n * DT_NS * 1e-9)
    node = start_node(MODULE, scenario_file=path_file, lead_steps=lead)
    refs: list[Odometry] = []
    sub = peer.node.create_subscription(Odometry, "/auv/guidance/reference", refs.append, lockstep_qos())
    clock = peer.node.create_publisher(Clock, "/clock", topic_qos("clock", "lockstep"))
    wait_readers(peer, clock)
    paths: list[Path] = []  # subscribed after the node published it: latched (transient local)
    peer.node.create_subscription(Path, "/auv/guidance/path", paths.append, topic_qos("reference_path"))
    peer.spin_until(lambda: len(paths) == 1, 10.0, "the latched path")
    spec = SpiralSpec(dt=0.005, tf=125.0, segments=8, radius=2.5, center=(2.5, 0.0), depth=10.0, speed=0.122,
                      heading="authors")  # the paper profile's spiral (MODEL.md section 3)
    reference = build_reference(spec)
    stamps, eta = conv.path_to_eta_samples(paths[0])
    # at most 1000 poses: every ceil(25000 / 999) = 26th sample, first and last kept
    assert len(stamps) <= 1000 and stamps[0] == 0 and stamps[-1] == (len(reference.t) - 1) * DT_NS
    assert np.all(np.diff(stamps[:-1]) == 26 * DT_NS)
    assert np.allclose(eta[0], reference.eta[0], atol=1e-12) and np.allclose(eta[-1], reference.eta[-1], atol=1e-12)
    # 10 m deep at the chord speed 0.12246 m/s; at the authors' rounded 0.122 m/s it gets 0.122 / 0.12246 of it
    assert eta[-1][2] == pytest.approx(10.0 * 0.122 / 0.12246, abs=2e-3)
    peer.spin_until(lambda: len(refs) == lead, 10.0, "the samples published ahead")
    for k in range(n + 1 - lead):
        clock.publish(conv.ns_to_clock(k * DT_NS))
        peer.spin_until(lambda: len(refs) == _expected_count(k, n, lead), 10.0, f"reference {k + lead}")
        assert conv.header_stamp_ns(refs[-1]) == (k + lead) * DT_NS  # clock t_k answered with sample k + lead
    for k, msg in enumerate(refs):
        assert conv.header_stamp_ns(msg) == k * DT_NS
        eta_k, nu_k = conv.odometry_to_reference(msg)
        assert np.allclose(eta_k, reference.eta[k], rtol=0, atol=1e-12)
        assert np.array_equal(nu_k[:3], reference.nu[k][:3])  # feed-forward velocities in the twist
    assert refs[0].pose.pose.position.x == pytest.approx(2.5, abs=1e-9)  # spiral start (2.5, -2.5, 0)
    assert refs[0].pose.pose.position.y == pytest.approx(-2.5, abs=1e-9)
    assert wait_exit(node, peer) == 0  # after reference N (one clock earlier with lead 1)
    peer.node.destroy_subscription(sub)


def test_regulation_holds_the_last_sample_after_the_end(start_node, peer, scenario) -> None:
    def short_regulation(d: dict) -> None:
        d["trajectory"] = {"kind": "regulation", "dt": 0.005, "tf": 0.015,
                           "eta1": {"position": [2.0, -2.0, 1.0], "attitude_deg": [0.0, 0.0, 180.0]},
                           "eta2": {"position": [1.2, -1.2, 2.0], "attitude_deg": [0.0, 0.0, 180.0]},
                           "eta3": {"position": [0.6, 0.8, 3.0], "attitude_deg": [0.0, 0.0, 110.0]}}

    refs, code = _drive(start_node, peer, scenario(duration=0.04, edit=short_regulation), n=8, lead=0)
    assert code == 0
    last = conv.odometry_to_reference(refs[3])[0]  # tf = 0.015 s: samples k = 0 .. 3
    assert last[:3].tolist() == [0.6, 0.8, 3.0] and last[5] == pytest.approx(math.radians(110.0), abs=1e-12)
    for msg in refs[4:]:
        assert np.array_equal(conv.odometry_to_reference(msg)[0], last)
    first = conv.odometry_to_reference(refs[0])[0]
    assert first[:3].tolist() == [2.0, -2.0, 1.0]
    assert abs(abs(first[5]) - math.pi) < 1e-12
