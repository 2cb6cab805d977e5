"""`auv-evaluate` on a bag recorded over DDS by scripts/launch_suite.sh (one process per node, lockstep):
the numbers equal the in-process run of the same scenario (the scenario contract's step semantics)."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from evaluate_helpers import REPO, child_env, evaluate_subprocess, record, report_runs

LAUNCH = REPO / "scripts" / "launch_suite.sh"
DURATION = 2.0
TOL = 1e-12

pytestmark = pytest.mark.ros


@pytest.mark.skipif(not LAUNCH.exists(), reason="scripts/launch_suite.sh not in the tree")
def test_dds_recorded_bag_gives_the_in_process_numbers(tmp_path: Path) -> None:
    env = child_env()
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    out = tmp_path / "dds"
    log = tmp_path / "launch.log"
    with log.open("w") as f:  # a file, not a pipe: a node outliving the script must not block the test
        code = subprocess.run(["bash", str(LAUNCH), "--scenario", "paper_ideal", "--controller", "mrafc", "--profile",
                               "paper", "--duration", str(DURATION), "--out", str(out), "--timeout", "240"],
                              stdout=f, stderr=subprocess.STDOUT, env=env, timeout=300).returncode
    text = log.read_text()
    if code != 0 and "entry point" in text:
        pytest.skip(f"the node suite is not installed: {text.strip().splitlines()[-1]}")
    assert code == 0, text
    report = tmp_path / "report"
    ev = evaluate_subprocess(str(out), "--out", str(report), "--no-figures")
    assert ev.returncode == 0, ev.stderr
    entry = report_runs(report)["paper_ideal/mrafc"]
    assert entry["reference_for_rms"].startswith("controller x_ref")
    ref = record(tmp_path / "inproc", "paper_ideal", "mrafc", DURATION)
    runner = json.loads((ref / "mrafc" / "metrics.json").read_text())
    for key in ("rms", "max_abs"):
        for axis, v in runner[key].items():
            assert entry["metrics"][key][axis] == pytest.approx(v, abs=TOL), (key, axis)
    assert entry["metrics"]["samples"] == runner["samples"]
    assert entry["metrics"]["saturation_fraction"] == pytest.approx(runner["saturation_fraction"], abs=TOL)
