"""scripts/run_main.sh's own behaviour (the runs themselves are launch_suite.sh's, tested next door):
a bad option is one line and exit 2; a SIGTERM that reaches a lane (``pkill -f run_main.sh``
matches the lanes, which are subshells of the script) stops that lane's run instead of leaving
its launcher and nodes running without a parent; Ctrl-C (SIGINT to the whole process group, both
lanes running) ends the job with 130 and nothing of it left running. Processes are found by the output directory on
their command lines (/proc)."""
from __future__ import annotations

import os
import signal
import subprocess
from pathlib import Path
from typing import Callable

import pytest

from ros_process_helpers import REPO, processes_with, ros_env, wait_until

RUN_MAIN = REPO / "scripts" / "run_main.sh"


def children(pid: int) -> list[int]:
    """The pids whose parent is ``pid`` (/proc/<pid>/task/*/children)."""
    found: list[int] = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            found += [int(p) for p in (task / "children").read_text().split()]
        except OSError:
            continue
    return found


@pytest.mark.parametrize("args, field", [(["--jobs", "0"], "--jobs"), (["--transport", "udp"], "--transport")])
def test_bad_option_is_one_line_and_exit_2(args: list[str], field: str, tmp_path: Path) -> None:
    proc = subprocess.run(["bash", str(RUN_MAIN), "--out", str(tmp_path / "out"), *args],
                          capture_output=True, text=True, timeout=30)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and field in proc.stderr
    assert not (tmp_path / "out").exists()


def _start(out: Path, scenarios: str) -> subprocess.Popen:
    env = ros_env(0)
    del env["ROS_DOMAIN_ID"]  # launch_suite.sh takes a free domain of its own in 1..101 (the tests': 102..232)
    # Full 125 s runs (~25 000 lockstep steps): still running when the test intervenes and for a while after.
    return subprocess.Popen(["bash", str(RUN_MAIN), "--scenarios", scenarios, "--controllers", "lqr", "--out", str(out)],
                            env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _interrupted(out: Path, scenarios: str, interrupt: Callable[[subprocess.Popen], None]) -> tuple[int, str]:
    """Start the job, ``interrupt`` it once every run's suite_container is up; (exit code, stderr)."""
    proc = _start(out, scenarios)
    try:
        assert wait_until(lambda: sum("suite_container" in cmd for _, cmd in processes_with(str(out)))
                          >= len(scenarios.split()), timeout=90), "the runs' suite_containers never started"
        interrupt(proc)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    # Every launcher has stopped its nodes before the job exits (a lane waits for its launcher).
    assert wait_until(lambda: not processes_with(str(out)), timeout=3), processes_with(str(out))
    return proc.returncode, err


@pytest.mark.ros
def test_ctrl_c_stops_both_lanes_and_leaves_nothing(launch_dir: Path) -> None:
    # what a terminal's Ctrl-C does: SIGINT to the whole process group
    code, err = _interrupted(launch_dir, "paper_ideal paper_noise", lambda proc: os.killpg(proc.pid, signal.SIGINT))
    assert code == 130 and "interrupted" in err, err


def _terminate_the_lane(proc: subprocess.Popen) -> None:
    lanes = children(proc.pid)
    assert len(lanes) == 1, f"expected one lane (a subshell of run_main.sh), found {lanes}"
    os.kill(lanes[0], signal.SIGTERM)


@pytest.mark.ros
def test_sigterm_to_a_lane_stops_its_run(launch_dir: Path) -> None:
    code, err = _interrupted(launch_dir, "paper_ideal", _terminate_the_lane)
    assert code == 1 and "a run failed" in err, err
