"""suite_container and ``launch_suite.sh --compose``: every node but the recorder in one process, over
real DDS, gives the same bag as the in-process runner, bit for bit; the container
refuses what it cannot build with one line and exit 2, and passes a node's failure on as its exit code.
"""
from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

from bag_compare import compare_bags
from auv_msgs_py.ros_runtime.node_main import EXIT_CONFIG_ERROR, EXIT_LOCKSTEP_TIMEOUT, EXIT_OK, _combined_exit_code
from auv_msgs_py.topics import TOPICS

from ros_domains import private_domain
from ros_process_helpers import VENV_BIN, ros_env, run_launch

DURATION = 1.5
DIAGNOSTICS = TOPICS["diagnostics"].resolve()
CONTAINER = str(VENV_BIN / "suite_container")
CASES = [  # controller, scenario, profile, seed, nodes the container holds
    ("mrafc", "paper_noise", "paper", 7, 5),  # noise straight into the feedback, every topic recorded
    ("lqr", "paper_noise_1p0", "default", 3, 6),  # ... through the estimator node
]


class _Node:
    def __init__(self, code: int | None) -> None:
        self.exit_code = code


def test_the_container_stops_on_the_first_failure_or_when_every_node_has_stopped() -> None:
    assert _combined_exit_code([_Node(None), _Node(EXIT_OK)]) is None
    assert _combined_exit_code([_Node(EXIT_OK), _Node(EXIT_OK)]) == EXIT_OK
    assert _combined_exit_code([_Node(None), _Node(EXIT_LOCKSTEP_TIMEOUT), _Node(4)]) == EXIT_LOCKSTEP_TIMEOUT


@pytest.mark.ros
@pytest.mark.parametrize("controller, scenario, profile, seed, composed", CASES, ids=[c[1] for c in CASES])
def test_the_composed_graph_records_the_in_process_bag_bit_for_bit(
        controller: str, scenario: str, profile: str, seed: int, composed: int, tmp_path: Path) -> None:
    out = tmp_path / "launch"
    extra = ["--profile", profile, "--seed", str(seed), "--compose"]
    proc, leftovers = run_launch(scenario, controller, out, DURATION, extra)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert leftovers == []
    logs = {p.stem for p in (out / "logs").glob("*.log")}
    assert {"graph", "recorder"} <= logs
    assert not logs & {"simulator", "noise", "disturbance", "reference", "estimator", "controller"}
    graph_log = (out / "logs" / "graph.log").read_text()
    assert graph_log.splitlines()[0].count("_node") == composed, graph_log.splitlines()[0]
    assert "lockstep run complete" in graph_log

    ref = tmp_path / "in_process"
    run = subprocess.run([str(VENV_BIN / "auv-experiment"), "run", "--scenario", scenario, "--controller", controller,
                          "--profile", profile, "--duration", str(DURATION), "--seed", str(seed), "--out", str(ref),
                          "--quiet", "--odometry-round-trip"], env=ros_env(0), capture_output=True, text=True,
                         timeout=120)
    assert run.returncode == 0, run.stderr
    cmp = compare_bags(out / controller / "bag", ref / controller / "bag", ignore=[DIAGNOSTICS])
    assert cmp.identical, cmp.summary()


@pytest.mark.ros
@pytest.mark.parametrize("args, expected", [
    ([], "name at least one node executable"),
    (["no_such_node"], "no installed console script is named 'no_such_node'"),
    (["recorder_node"], "is not a composable suite node"),
    (["noise_node", "noise_node"], "named twice"),
    (["noise_node", "--ros-args", "-p", "scenario_file:=/nonexistent/scenario.yaml"], "configuration error"),
])
def test_the_container_refuses_what_it_cannot_build_with_one_line(args: list[str], expected: str) -> None:
    with private_domain() as domain:
        proc = subprocess.run([CONTAINER, *args], env=ros_env(domain), capture_output=True, text=True, timeout=60)
    assert proc.returncode == EXIT_CONFIG_ERROR, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and expected in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr


@pytest.mark.ros
def test_a_node_that_fails_in_the_container_gives_the_container_its_exit_code(tmp_path: Path) -> None:
    """The simulator alone waits for peers that never come: its lockstep timeout is the container's code."""
    scenario = tmp_path / "scenario.yaml"
    resolve = subprocess.run([str(VENV_BIN / "auv-experiment"), "resolve", "--scenario", "paper_ideal",
                              "--controller", "lqr", "--out", str(scenario)], env=ros_env(0),
                             capture_output=True, text=True, timeout=60)
    assert resolve.returncode == 0, resolve.stderr
    with private_domain() as domain:
        proc = subprocess.run([CONTAINER, "disturbance_node", "simulator_node", "--ros-args",
                               "-p", f"scenario_file:={scenario}", "-p", "startup_timeout:=1.0"],
                              env=ros_env(domain), capture_output=True, text=True, timeout=60)
    assert proc.returncode == EXIT_LOCKSTEP_TIMEOUT, proc.stderr
    assert "Traceback" not in proc.stderr
