"""The environment a test gives a CLI it starts in a fresh interpreter: the five packages from this
checkout on PYTHONPATH, without the parent's ROS-wheels bootstrap marker (it would stop rclpy from
importing). A module, not a conftest name: `from conftest import ...` resolves to whichever
conftest.py pytest imported first, so it broke when tests/eval and tests/sweep ran in one session."""
from __future__ import annotations

import os
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("auv_msgs_py", "auv_sim", "auv_guidance", "auv_control", "auv_eval")


def cli_env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    env["PYTHONPATH"] = os.pathsep.join(str(REPO / p) for p in PACKAGES)
    return env
