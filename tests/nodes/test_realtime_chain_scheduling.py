"""The realtime chain's scheduling over DDS: simulator, noise injector and controller run every thread
at SCHED_FIFO (realtime_priority, default 10) in realtime mode and never in lockstep; a bad value is a
one-line configuration error; the simulator's samples keep pace with the wall clock (absolute
deadlines: no drift between simulated and wall time). A controller on a vehicle (no scenario) keeps
normal scheduling unless realtime_priority is set."""
from __future__ import annotations

import os

import numpy as np
import pytest
from geometry_msgs.msg import WrenchStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import Float64MultiArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from node_test_helpers import wait_exit, wait_readers

pytestmark = [pytest.mark.ros,
              pytest.mark.skipif(not hasattr(os, "sched_getscheduler") or not os.path.isdir("/proc/self/task"),
                                 reason="needs Linux scheduling calls and /proc")]
DT_NS = 5_000_000
SIMULATOR = "auv_sim.nodes.simulator_node"
NOISE = "auv_sim.nodes.noise_node"
CONTROLLER = "auv_control.nodes.controller_node"


def _fifo_allowed() -> bool:
    """Whether this machine lets a process take SCHED_FIFO (a child tries, so this process is unchanged)."""
    import subprocess
    import sys

    code = "import os; os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(1))"
    return subprocess.run([sys.executable, "-c", code], capture_output=True).returncode == 0


FIFO = _fifo_allowed()


def _policies(pid: int) -> list[tuple[int, int]]:
    out = []
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            out.append((os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority))
        except ProcessLookupError:
            continue
    return out


def _wait_log(node, peer, text: str, timeout: float = 20.0) -> None:
    peer.spin_until(lambda: text in node.output or node.proc.poll() is not None, timeout, repr(text))
    assert text in node.output, node.output


def _assert_realtime_scheduled(node, priority: int) -> None:
    policies = _policies(node.proc.pid)
    assert len(policies) > 1  # the DDS threads too
    if FIFO:
        assert set(policies) == {(os.SCHED_FIFO, priority)}, policies
        assert f"SCHED_FIFO priority {priority} on" in node.output
    else:
        assert all(p == os.SCHED_OTHER for p, _ in policies)
        assert "refused by the OS" in node.output and "running at normal priority" in node.output


def _start_realtime_simulator(start_node, peer, scenario, n: int, **params):
    sc = scenario(duration=n * DT_NS * 1e-9, edit=lambda d: d["simulation"].update(time_mode="realtime"))
    node = start_node(SIMULATOR, scenario_file=sc, expected_clock_readers=0, **params)
    states: list[tuple[int, Odometry]] = []  # (the simulator's publish time: DDS source timestamp, sample)

    def on_state(msg: Odometry, info: dict) -> None:
        states.append((int(info["source_timestamp"]), msg))

    peer.node.create_subscription(Odometry, "/auv/odometry/true", on_state, topic_qos("odom_true", "realtime"))
    cmd = peer.node.create_publisher(Float64MultiArray, "/auv/thrusters/forces", topic_qos("thruster_forces",
                                                                                           "realtime"))
    peer.node.create_publisher(WrenchStamped, "/auv/disturbance/wrench", topic_qos("disturbance_wrench", "realtime"))
    wait_readers(peer, cmd)
    return node, states


def test_realtime_simulator_runs_at_fifo_priority_without_drift(start_node, peer, scenario) -> None:
    n = 300  # 1.5 s of simulated time at dt = 5 ms
    node, states = _start_realtime_simulator(start_node, peer, scenario, n)
    _wait_log(node, peer, "realtime loop:")
    _assert_realtime_scheduled(node, 10)
    assert wait_exit(node, peer, timeout=30.0) == 0
    peer.spin_for(0.2)
    assert "garbage collector paced" in node.output
    stamps = np.array([conv.header_stamp_ns(m) for _, m in states])
    wall = np.array([t for t, _ in states])
    assert np.all(np.diff(stamps) > 0) and len(stamps) >= 0.5 * (n + 1)  # best effort to a normal-priority peer
    # absolute deadlines: publish time minus simulated time stays put (a relative timer would lose
    # every late or skipped period for good); single late ticks are what the medians leave out
    offset = (wall - wall[0]) - (stamps - stamps[0])
    assert abs(np.median(offset[-30:]) - np.median(offset[:30])) < 2e6, offset * 1e-6
    assert np.percentile(np.abs(offset - np.median(offset)), 90) < 2e6, offset * 1e-6
    # the log accounts for every sample: published, or integrated through after an overrun
    line = [ln for ln in node.output.splitlines() if "realtime run complete" in ln][-1]
    published, total = (int(w) for w in line.split("complete: ")[1].split(" samples")[0].split(" of "))
    assert total == n + 1 and published >= len(stamps)


def test_realtime_priority_zero_keeps_normal_scheduling(start_node, peer, scenario) -> None:
    node, _ = _start_realtime_simulator(start_node, peer, scenario, 200, realtime_priority=0, realtime_gc=False)
    _wait_log(node, peer, "realtime loop: normal scheduling (realtime_priority 0); garbage collector automatic")
    assert all(p == os.SCHED_OTHER for p, _ in _policies(node.proc.pid))
    assert wait_exit(node, peer, timeout=30.0) == 0


def test_lockstep_never_changes_the_scheduling(start_node, peer, scenario) -> None:
    node = start_node(SIMULATOR, scenario_file=scenario(), realtime_priority=20, startup_timeout=3.0,
                      expected_clock_readers=0)
    peer.spin_for(1.5)
    assert all(p == os.SCHED_OTHER for p, _ in _policies(node.proc.pid))
    assert wait_exit(node, peer, timeout=20.0) == 3  # no peers: the lockstep gate times out
    assert "realtime loop" not in node.output


@pytest.mark.parametrize("module", [SIMULATOR, NOISE, CONTROLLER])
def test_a_bad_priority_is_a_configuration_error(start_node, peer, scenario, module: str) -> None:
    node = start_node(module, scenario_file=scenario(), realtime_priority=100)
    assert wait_exit(node, peer, timeout=20.0) == 2
    assert "field 'realtime_priority'" in node.output and "1..99" in node.output
    assert "Traceback" not in node.output


def test_noise_injector_and_controller_take_the_priority_in_realtime(start_node, peer, scenario) -> None:
    sc = scenario(duration=1.0, edit=lambda d: d["simulation"].update(time_mode="realtime"))
    noise = start_node(NOISE, scenario_file=sc, realtime_priority=12)
    peer.node.create_subscription(Odometry, "/auv/odometry/measured", lambda m: None,
                                  topic_qos("odom_measured", "realtime"))  # its reader: the noise gate opens
    controller = start_node(CONTROLLER, scenario_file=sc, autostart=True, use_sim_time=False)
    _wait_log(noise, peer, "realtime loop:")
    _wait_log(controller, peer, "realtime loop:")
    _assert_realtime_scheduled(noise, 12)
    _assert_realtime_scheduled(controller, 10)


def test_a_vehicle_controller_opts_in(start_node, peer) -> None:
    plain = start_node(CONTROLLER, vehicle_file="paper_auv", autostart=True)
    chosen = start_node(CONTROLLER, vehicle_file="paper_auv", autostart=True, realtime_priority=11)
    _wait_log(plain, peer, "realtime loop: normal scheduling (realtime_priority 0)")
    assert all(p == os.SCHED_OTHER for p, _ in _policies(plain.proc.pid))
    _wait_log(chosen, peer, "realtime loop:")
    _assert_realtime_scheduled(chosen, 11)
