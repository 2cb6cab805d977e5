"""Every node executable answers --help without ROS and stops on a bad scenario file or parameter
with one line naming the field, a non-zero exit code and no traceback."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NODES = {
    "simulator_node": "auv_sim.nodes.simulator_node",
    "disturbance_node": "auv_sim.nodes.disturbance_node",
    "noise_node": "auv_sim.nodes.noise_node",
    "reference_node": "auv_guidance.nodes.reference_node",
    "controller_node": "auv_control.nodes.controller_node",
}
BIN = Path(sys.executable).parent


def _run(args: list[str], env: dict[str, str], timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run(args, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.mark.parametrize("exe", sorted(NODES))
def test_help_answers_without_starting_ros(exe: str, ros_env: dict[str, str]) -> None:
    script = BIN / exe
    assert script.is_file(), f"console script {exe} not installed (pip install -e the package)"
    proc = _run([str(script), "--help"], ros_env)
    assert proc.returncode == 0, proc.stderr
    assert "Parameters" in proc.stdout and "Exit codes" in proc.stdout and "scenario_file" in proc.stdout
    assert proc.stderr == ""  # no ROS logging: no node was created


@pytest.mark.ros
@pytest.mark.parametrize("exe", sorted(NODES))
def test_bad_scenario_file_exits_2_naming_the_field(exe: str, ros_env: dict[str, str], scenario) -> None:
    bad = scenario(edit=lambda d: d["simulation"].__setitem__("dt", "fast"))
    proc = _run([sys.executable, "-m", NODES[exe], "--ros-args", "-p", f"scenario_file:={bad}"], ros_env)
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert "simulation.dt" in lines[0] and str(bad) in lines[0] and lines[0].startswith(f"{exe}: configuration error")


@pytest.mark.ros
@pytest.mark.parametrize("exe", ["simulator_node", "controller_node"])
def test_missing_file_parameter_and_bad_types(exe: str, ros_env: dict[str, str], scenario, tmp_path: Path) -> None:
    proc = _run([sys.executable, "-m", NODES[exe]], ros_env)
    assert proc.returncode == 2 and "scenario_file" in proc.stderr and "Traceback" not in proc.stderr
    proc = _run([sys.executable, "-m", NODES[exe], "--ros-args", "-p", f"scenario_file:={tmp_path / 'nope.yaml'}"],
                ros_env)
    assert proc.returncode == 2 and "cannot read" in proc.stderr and "Traceback" not in proc.stderr
    good = scenario()
    proc = _run([sys.executable, "-m", NODES[exe], "--ros-args", "-p", f"scenario_file:={good}",
                 "-p", "step_timeout:=soon"], ros_env)
    assert proc.returncode == 2 and "step_timeout" in proc.stderr and "Traceback" not in proc.stderr
    proc = _run([sys.executable, "-m", NODES[exe], "--scenario", str(good)], ros_env)
    assert proc.returncode == 2 and "--ros-args" in proc.stderr


@pytest.mark.ros
def test_controller_rejects_an_unknown_law(ros_env: dict[str, str], scenario) -> None:
    good = scenario()
    proc = _run([sys.executable, "-m", NODES["controller_node"], "--ros-args", "-p", f"scenario_file:={good}",
                 "-p", "controller:=pid"], ros_env)
    assert proc.returncode == 2 and "controller" in proc.stderr and "Traceback" not in proc.stderr
