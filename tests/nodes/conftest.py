"""Fixtures of the node tests: per-test DDS isolation, resolved scenarios, node processes, a peer node.

Every test gets its own ROS_DOMAIN_ID (random) on this host only and its own rclpy Context; node
processes are started from the installed packages (``python -m <module>``) with the ROS wheels'
start-up marker removed from their environment, and are stopped (SIGINT, then SIGKILL) at the end.
"""
from __future__ import annotations

import os
import random
import tempfile
from pathlib import Path
from typing import Any, Callable, Iterator

import pytest

from node_test_helpers import NodeProcess, Peer, resolved_scenario

_CACHE = tempfile.mkdtemp(prefix="auv_mrafc_lmi_cache_nodes_")
os.environ.setdefault("AUV_MRAFC_CACHE_DIR", _CACHE)


@pytest.fixture
def scenario(tmp_path: Path) -> Callable[..., Path]:
    """Factory: scenario(name=..., duration=..., seed=..., edit=...) -> resolved file in tmp_path."""
    counter = iter(range(1000))

    def make(**kwargs: Any) -> Path:
        return resolved_scenario(tmp_path / f"scenario_{next(counter)}.yaml", **kwargs)

    return make


@pytest.fixture
def ros_env(monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    """Environment of this test's DDS world: a random domain on localhost only (also set in-process)."""
    domain = str(random.randint(110, 230))
    monkeypatch.setenv("ROS_DOMAIN_ID", domain)
    monkeypatch.setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    monkeypatch.delenv("ROS_LOCALHOST_ONLY", raising=False)
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    return env


@pytest.fixture
def start_node(ros_env: dict[str, str], tmp_path: Path) -> Iterator[Callable[..., NodeProcess]]:
    """Factory: start_node(module, **params) -> NodeProcess; every process is stopped at teardown."""
    started: list[NodeProcess] = []

    def start(module: str, **params: Any) -> NodeProcess:
        p = NodeProcess(module, params, ros_env, tmp_path / f"{module.rsplit('.', 1)[-1]}_{len(started)}.log")
        started.append(p)
        return p

    yield start
    for p in started:
        p.stop()


@pytest.fixture
def peer(ros_env: dict[str, str]) -> Iterator[Peer]:
    p = Peer("test_peer")
    yield p
    p.close()
