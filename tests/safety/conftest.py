"""Fixtures of the safety tests: a random private ROS domain on localhost per test, node processes
(stopped at teardown), a test-side rclpy peer in its own Context, resolved scenario files."""
from __future__ import annotations

import os
import random
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator

import pytest

from safety_test_helpers import NodeProcess, Peer, resolved_scenario

os.environ.setdefault("AUV_MRAFC_CACHE_DIR", tempfile.mkdtemp(prefix="auv_mrafc_lmi_cache_safety_"))


def _domain_env(domain: int) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    env.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("ROS_LOCALHOST_ONLY", None)
    return env


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """This test's DDS world: a random domain, localhost discovery only (also set for the in-process peer)."""
    domain = random.randint(1, 232)
    monkeypatch.setenv("ROS_DOMAIN_ID", str(domain))
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    return _domain_env(domain)


@pytest.fixture
def start_node(ros_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., NodeProcess]]:
    """start_node(module, extra_args=[...], **params) -> NodeProcess; all are stopped at teardown."""
    started: list[NodeProcess] = []

    def start(module: str, extra_args: list[str] | None = None, **params: Any) -> NodeProcess:
        log = tmp_path / f"{module.rsplit('.', 1)[-1]}_{len(started)}.log"
        p = NodeProcess(module, params, ros_env, log, extra_args)
        started.append(p)
        return p

    yield start
    for p in started:
        p.stop()


@pytest.fixture
def peer(ros_env: dict[str, str]) -> Iterator[Peer]:
    p = Peer("safety_test_peer", poll_s=0.002)
    yield p
    p.close()


@pytest.fixture
def scenario(tmp_path: Path) -> Callable[..., Path]:
    counter = iter(range(1000))

    def make(**kwargs: Any) -> Path:
        return resolved_scenario(tmp_path / f"scenario_{next(counter)}.yaml", **kwargs)

    return make
