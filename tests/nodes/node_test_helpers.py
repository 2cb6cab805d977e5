"""Helpers of the node tests (fixtures in conftest.py): resolved scenario files, node processes and a
test-side rclpy peer in its own Context.
"""
from __future__ import annotations

from typing import Any

from ros_test_processes import NodeProcess, Peer, resolved_scenario  # noqa: F401 - re-exported


def lockstep_qos() -> Any:
    """What the nodes use for the per-step streams (reliable, keep-all)."""
    from auv_msgs_py.ros_runtime.qos_profiles import topic_qos

    return topic_qos("odom_true", "lockstep")


def wait_readers(peer: Peer, publisher: Any, count: int = 1, timeout: float = 20.0) -> None:
    """Spin ``peer`` until ``publisher`` has matched ``count`` readers (the node passed its gate)."""
    peer.spin_until(lambda: publisher.get_subscription_count() >= count, timeout,
                    f"{count} reader(s) on {publisher.topic_name}")


def wait_writers(peer: Peer, subscription: Any, count: int = 1, timeout: float = 20.0) -> None:
    peer.spin_until(lambda: subscription.get_publisher_count() >= count, timeout,
                    f"{count} writer(s) on {subscription.topic_name}")


def wait_exit(proc: NodeProcess, peer: Peer, timeout: float = 20.0) -> int:
    """Spin ``peer`` (so DDS keeps flowing) until the node process exits; its exit code."""
    peer.spin_until(lambda: proc.proc.poll() is not None, timeout, "the node to exit")
    return proc.proc.returncode
