"""experiment/node_graph: what a resolved scenario decides about the node graph, and the composed
graph's executables and per-node parameter file, as launch_suite.sh (through ``auv-experiment
resolve --facts --graph-params``) and suite.launch.py both take them."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from auv_eval.experiment.node_graph import (
    GraphFacts,
    composed_executables,
    composed_parameters,
    facts_text,
    full_node_name,
    graph_facts,
    read_facts,
)
from experiment_cli_process import run_cli
from ros_test_processes import resolved_scenario


def test_facts_are_read_back_from_the_resolved_file(tmp_path: Path) -> None:
    plain = graph_facts(resolved_scenario(tmp_path / "a.yaml", "paper_ideal", "paper", duration=1.0))
    assert plain == GraphFacts(samples=201, every_step=True, estimator_on=False)
    assert plain.line() == "201 true false" and not plain.wait_every_step
    filtered = graph_facts(resolved_scenario(tmp_path / "b.yaml", "paper_noise_1p0", "default", duration=0.5))
    assert filtered.estimator_on and filtered.samples == 101
    slower = graph_facts(resolved_scenario(tmp_path / "c.yaml", duration=1.0,
                                           edit=lambda d: d["simulation"].update(control_period=0.01)))
    assert not slower.every_step and slower.wait_every_step


def test_composed_executables_put_the_estimator_before_the_guidance_and_the_simulator_last() -> None:
    assert composed_executables(GraphFacts(10, True, False)) == [
        "disturbance_node", "noise_node", "reference_node", "controller_node", "simulator_node"]
    assert composed_executables(GraphFacts(10, True, True)) == [
        "disturbance_node", "noise_node", "estimator_node", "reference_node", "controller_node", "simulator_node"]


@pytest.mark.parametrize("namespace, expected", [("/auv", "/auv/simulator"), ("auv", "/auv/simulator"),
                                                 ("/auv/", "/auv/simulator"), ("/rov1", "/rov1/simulator"),
                                                 ("/", "/simulator"), ("", "/simulator")])
def test_full_node_names(namespace: str, expected: str) -> None:
    assert full_node_name(namespace, "simulator") == expected


def test_each_node_gets_its_own_parameters() -> None:
    params = composed_parameters("/auv", "mrac", GraphFacts(10, every_step=False, estimator_on=True))
    assert params == {
        "/auv/simulator": {"ros__parameters": {"use_sim_time": False, "wait_every_step": True}},
        "/auv/controller": {"ros__parameters": {"use_sim_time": True, "controller": "mrac", "autostart": True}},
        "/auv/disturbance_injector": {"ros__parameters": {"use_sim_time": True}},
        "/auv/noise_injector": {"ros__parameters": {"use_sim_time": True}},
        "/auv/estimator": {"ros__parameters": {"use_sim_time": True}},
        "/auv/guidance": {"ros__parameters": {"use_sim_time": True}},
    }
    wall = composed_parameters("rov1", "lqr", GraphFacts(10, True, False), use_sim_time=False)
    assert "/rov1/estimator" not in wall and wall["/rov1/guidance"]["ros__parameters"] == {"use_sim_time": False}


@pytest.mark.parametrize("facts", [GraphFacts(25001, True, False), GraphFacts(3, False, True)])
def test_the_facts_file_reads_back(facts: GraphFacts, tmp_path: Path) -> None:
    (tmp_path / "facts.txt").write_text(facts_text(facts))
    assert read_facts(tmp_path / "facts.txt") == facts


def test_importing_it_needs_neither_numpy_nor_the_packages_below() -> None:
    # suite.launch.py imports it in the Python that runs `ros2 launch` (the ROS image's system Python)
    code = ("import sys; import auv_eval.experiment.node_graph; "
            "print(sorted(m for m in ('numpy', 'auv_sim', 'auv_control', 'auv_msgs_py') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_resolve_writes_the_facts_and_the_parameter_file(tmp_path: Path) -> None:
    facts, params = tmp_path / "facts.txt", tmp_path / "logs" / "graph_params.yaml"
    proc = run_cli("resolve", "--scenario", "paper_noise_1p0", "--profile", "default", "--controller", "lqr",
                   "--duration", "0.5", "--out", str(tmp_path / "scenario.yaml"), "--facts", str(facts),
                   "--graph-params", str(params), "--namespace", "/rov2")
    assert proc.returncode == 0, proc.stderr
    resolved = graph_facts(tmp_path / "scenario.yaml")
    assert facts.read_text().splitlines() == [resolved.line(), " ".join(composed_executables(resolved))]
    assert read_facts(facts) == resolved
    assert yaml.safe_load(params.read_text()) == composed_parameters("/rov2", "lqr", resolved)
