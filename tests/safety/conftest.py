"""Fixtures of the safety tests: a random private ROS domain on localhost per test, node processes
(stopped at teardown), a test-side rclpy peer in its own Context, resolved scenario files."""
from __future__ import annotations

from typing import Iterator

import pytest

from ros_fixtures import ros_env, scenario, start_node  # noqa: F401 - fixtures used by the tests
from safety_test_helpers import Peer


@pytest.fixture
def peer(ros_env: dict[str, str]) -> Iterator[Peer]:
    p = Peer("safety_test_peer", poll_s=0.002)
    yield p
    p.close()
