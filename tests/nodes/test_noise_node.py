"""noise_node over DDS: the measured odometry is the true one plus the paper's seeded single-sample
noise on eta (MODEL.md section 4), with the covariance filled, the same for every run of a seed."""
from __future__ import annotations

import math

import numpy as np
import pytest
from nav_msgs.msg import Odometry

from auv_msgs_py import conversions as conv
from node_test_helpers import lockstep_qos, wait_exit, wait_readers

pytestmark = pytest.mark.ros
MODULE = "auv_sim.nodes.noise_node"
DT_NS = 5_000_000
N = 10  # duration 0.05 s
GAIN = 0.15


def _true_states() -> list[np.ndarray]:
    rng = np.random.default_rng(99)
    out = []
    for k in range(N + 1):
        x = rng.normal(scale=0.3, size=12)
        x[:3] += [2.5, -2.5, 0.0]
        x[5] = math.pi + 0.02 * k  # yaw past pi: the message carries it wrapped
        out.append(x)
    return out


def _run(start_node, peer, scenario_file) -> tuple[list[Odometry], int]:
    node = start_node(MODULE, scenario_file=scenario_file)
    got: list[Odometry] = []
    pub = peer.node.create_publisher(Odometry, "/auv/odometry/true", lockstep_qos())
    sub = peer.node.create_subscription(Odometry, "/auv/odometry/measured", got.append, lockstep_qos())
    wait_readers(peer, pub)
    for k, x in enumerate(_true_states()):
        pub.publish(conv.state_to_odometry(x, k * DT_NS, frame_id="odom_ned", child_frame_id="base_link_frd"))
    peer.spin_until(lambda: len(got) == N + 1, 20.0, "every measured sample")
    code = wait_exit(node, peer)
    peer.node.destroy_publisher(pub)
    peer.node.destroy_subscription(sub)
    return got, code


def _paper_scenario(scenario, seed: int):
    return scenario(name="paper_noise", duration=N * DT_NS * 1e-9, seed=seed,
                    edit=lambda d: d["noise"].update(kind="paper", gain=GAIN, mode="sensor"))


def test_paper_noise_covariance_and_exit_after_the_last_sample(start_node, peer, scenario) -> None:
    got, code = _run(start_node, peer, _paper_scenario(scenario, seed=4))
    assert code == 0
    for k, (msg, x) in enumerate(zip(got, _true_states())):
        assert conv.header_stamp_ns(msg) == k * DT_NS
        assert (msg.header.frame_id, msg.child_frame_id) == ("odom_ned", "base_link_frd")
        # spec: n_k = gain * N(0, 1) from Generator(PCG64([seed, k])), added to all six eta components
        n_k = GAIN * float(np.random.Generator(np.random.PCG64([4, k])).standard_normal())
        expected = conv.state_to_odometry(np.concatenate([x[:6] + n_k, x[6:]]), k * DT_NS)
        got_state = conv.odometry_to_state(msg)
        assert np.allclose(got_state, conv.odometry_to_state(expected), rtol=0, atol=1e-12)
        q, qe = msg.pose.pose.orientation, expected.pose.pose.orientation
        assert np.allclose([q.w, q.x, q.y, q.z], [qe.w, qe.x, qe.y, qe.z], rtol=0, atol=1e-12)  # no sign flip
        pose_cov, twist_cov = conv.odometry_covariances(msg)
        assert np.allclose(pose_cov, GAIN**2)  # one shared draw: fully correlated pose components
        assert not twist_cov.any()


def test_same_seed_same_output_other_seed_differs(start_node, peer, scenario) -> None:
    first, _ = _run(start_node, peer, _paper_scenario(scenario, seed=7))
    again, _ = _run(start_node, peer, _paper_scenario(scenario, seed=7))
    other, _ = _run(start_node, peer, _paper_scenario(scenario, seed=8))
    a = [conv.odometry_to_state(m) for m in first]
    assert all(np.array_equal(x, y) for x, y in zip(a, (conv.odometry_to_state(m) for m in again)))
    assert not any(np.array_equal(x, y) for x, y in zip(a, (conv.odometry_to_state(m) for m in other)))


def test_without_noise_the_true_odometry_passes_unchanged(start_node, peer, scenario) -> None:
    got, code = _run(start_node, peer, scenario(duration=N * DT_NS * 1e-9))
    assert code == 0
    for msg, x in zip(got, _true_states()):
        sent = conv.state_to_odometry(x, 0)
        q, qs = msg.pose.pose.orientation, sent.pose.pose.orientation
        assert (q.w, q.x, q.y, q.z) == (qs.w, qs.x, qs.y, qs.z)  # forwarded bit for bit
        assert conv.odometry_to_state(msg)[:3].tolist() == x[:3].tolist()
        assert not np.asarray(msg.pose.covariance).any()
