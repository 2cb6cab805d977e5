"""Helpers of the multi-process DDS tests (tests/ros): private domains, the venv's entry points, process scans.

Every test that starts processes gets its own ROS_DOMAIN_ID (conftest.domain_id, 102..232) with
ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, so tests (and other runs on the machine) never see each
other. Processes are found again through /proc by a unique string on their command line (the
test's output directory), which is how the tests check that nothing is left behind.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
LAUNCH = REPO / "scripts" / "launch_suite.sh"
VENV_BIN = Path(sys.executable).parent
NODE_EXECUTABLES = ("simulator_node", "disturbance_node", "noise_node", "reference_node", "controller_node",
                    "recorder_node")


def ros_env(domain_id: int) -> dict[str, str]:
    """Environment for a child in ``domain_id`` (without an inherited ROS-wheels bootstrap marker)."""
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    env.update(ROS_DOMAIN_ID=str(domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    env.pop("FASTRTPS_DEFAULT_PROFILES_FILE", None)
    return env


def processes_with(marker: str) -> list[tuple[int, str]]:
    """(pid, command line) of every live (non-zombie) process whose command line contains ``marker``."""
    found: list[tuple[int, str]] = []
    me = os.getpid()
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == me:
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (entry / "stat").read_text().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if marker in cmd and state != "Z":
            found.append((int(entry.name), cmd.strip()))
    return found


def wait_until(condition, timeout: float, period: float = 0.05) -> bool:
    """Poll ``condition()`` until true or ``timeout`` seconds passed."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if condition():
            return True
        time.sleep(period)
    return bool(condition())


def kill_leftovers(marker: str) -> list[tuple[int, str]]:
    """SIGKILL whatever still runs with ``marker`` (test hygiene after a failure); returns what it found."""
    left = processes_with(marker)
    for pid, _ in left:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    return left


def launch_command(scenario: str, controller: str, out: Path, domain: int, duration: float | None = None,
                   extra: list[str] | None = None) -> list[str]:
    cmd = ["bash", str(LAUNCH), "--scenario", scenario, "--controller", controller, "--out", str(out),
           "--domain-id", str(domain), "--timeout", "120"]
    if duration is not None:
        cmd += ["--duration", str(duration)]
    return cmd + (extra or [])


def run_launch(scenario: str, controller: str, out: Path, duration: float | None = None,
               extra: list[str] | None = None) -> tuple[subprocess.CompletedProcess, list[tuple[int, str]]]:
    """launch_suite.sh in a private domain; (its completed process, what still ran with ``out`` on the
    command line right after it returned). Leftovers are killed either way."""
    from ros_domains import private_domain

    try:
        with private_domain() as domain:
            proc = subprocess.run(launch_command(scenario, controller, out, domain, duration, extra),
                                  env=ros_env(domain), capture_output=True, text=True, timeout=150)
            leftovers = processes_with(str(out))
    finally:
        kill_leftovers(str(out))
    return proc, leftovers
