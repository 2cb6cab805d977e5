"""Fixtures of the multi-process DDS tests: a random private ROS domain per test, output directories
whose leftover processes are killed afterwards (the tests themselves assert that there are none)."""
from __future__ import annotations

import random
from pathlib import Path
from typing import Iterator

import pytest

from ros_process_helpers import kill_leftovers


@pytest.fixture
def domain_id() -> int:
    """A random private ROS domain (1..101) for this test."""
    return random.randint(1, 101)


@pytest.fixture
def launch_dir(tmp_path: Path) -> Iterator[Path]:
    """An output directory; anything still running with it on its command line is killed afterwards."""
    out = tmp_path / "launch"
    yield out
    kill_leftovers(str(out))
