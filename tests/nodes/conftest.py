"""Fixtures of the node tests: per-test DDS isolation, resolved scenarios, node processes, a peer node.

Every test gets its own ROS_DOMAIN_ID (tests/support/ros_domains) on this host only and its own rclpy Context; node
processes are started from the installed packages (``python -m <module>``) with the ROS wheels'
start-up marker removed from their environment, and are stopped (SIGINT, then SIGKILL) at the end.
"""
from __future__ import annotations

from typing import Iterator

import pytest

from node_test_helpers import Peer
from ros_fixtures import ros_env, scenario, start_node  # noqa: F401 - fixtures used by the tests


@pytest.fixture
def peer(ros_env: dict[str, str]) -> Iterator[Peer]:
    p = Peer("test_peer")
    yield p
    p.close()
