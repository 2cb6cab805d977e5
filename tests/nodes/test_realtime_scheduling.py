"""auv_msgs_py.ros_runtime.realtime_scheduling: the realtime_priority choice and its validation,
SCHED_FIFO on every thread of a process (or a clean refusal at normal priority), the paced garbage
collector, and absolute periodic deadlines. Scheduling changes run in child processes, so this test
process keeps its normal priority."""
from __future__ import annotations

import gc
import json
import os
import subprocess
import sys
import textwrap
import weakref

import pytest

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.ros_runtime.realtime_scheduling import (
    DEFAULT_PRIORITY,
    GcPacer,
    PeriodicDeadlines,
    PriorityOutcome,
    RealtimeSettings,
    check_priority,
    effective_priority,
)

linux_only = pytest.mark.skipif(not hasattr(os, "sched_setscheduler") or not os.path.isdir("/proc/self/task"),
                                reason="needs Linux scheduling calls and /proc")

# A child that starts a helper thread (as DDS does), applies the priority, and reports every thread's policy.
CHILD = textwrap.dedent("""
    import json, os, sys, threading
    from auv_msgs_py.ros_runtime.realtime_scheduling import apply_fifo_priority
    ready, stop = threading.Event(), threading.Event()
    t = threading.Thread(target=lambda: (ready.set(), stop.wait()))
    t.start(); ready.wait()
    if sys.argv[2] == "drop":  # root gives up its capabilities (CAP_SYS_NICE) by becoming nobody
        os.setgid(65534); os.setuid(65534)
    outcome = apply_fifo_priority(int(sys.argv[1]))
    late = threading.Thread(target=lambda: (ready.clear(), stop.wait()))  # created afterwards: inherits
    late.start()
    threads = {}
    for tid in os.listdir("/proc/self/task"):
        threads[tid] = [os.sched_getscheduler(int(tid)), os.sched_getparam(int(tid)).sched_priority]
    stop.set(); t.join(); late.join()
    print(json.dumps({"applied": outcome.applied, "threads": outcome.threads, "refused": outcome.refused,
                      "text": outcome.describe(), "policies": threads}))
""")


def _run_child(priority: int, as_nobody: bool = False) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "_ROS_WHEELS_BOOTSTRAP_COMPLETE"}
    out = subprocess.run([sys.executable, "-c", CHILD, str(priority), "drop" if as_nobody else "keep"], env=env,
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return json.loads(out.stdout.strip().splitlines()[-1])


def test_priority_choice_by_mode() -> None:
    assert effective_priority(-1, "realtime") == DEFAULT_PRIORITY == 10
    assert effective_priority(0, "realtime") == 0
    assert effective_priority(42, "realtime") == 42
    for value in (-1, 0, 42, 99):
        assert effective_priority(value, "lockstep") == 0  # lockstep never changes the scheduling
    assert effective_priority(-1, "realtime", auto=0) == 0  # a node whose default is normal scheduling
    assert effective_priority(15, "realtime", auto=0) == 15  # ... takes an explicit priority


@pytest.mark.parametrize("bad", [-2, 100, 1000, True])
def test_out_of_range_priority_is_a_config_error_naming_the_parameter(bad: int) -> None:
    with pytest.raises(ConfigError) as err:
        check_priority(bad)
    assert err.value.field == "realtime_priority"
    assert "1..99" in err.value.problem


def test_lockstep_does_not_start_a_loop() -> None:
    logged: list[tuple[str, str]] = []
    assert RealtimeSettings(priority=20, gc=True).start("lockstep", lambda lvl, text: logged.append((lvl, text))) \
        is None
    assert logged == [] and gc.isenabled()


def test_outcome_texts() -> None:
    assert PriorityOutcome(7, 3, 0).applied
    assert "SCHED_FIFO priority 7 on 3 thread(s)" == PriorityOutcome(7, 3, 0).describe()
    refused = PriorityOutcome(7, 0, 1, "PermissionError: Operation not permitted")
    assert not refused.applied and "refused" in refused.describe() and "normal priority" in refused.describe()
    assert not PriorityOutcome(0, 0, 0).applied


@linux_only
def test_fifo_priority_reaches_every_thread_or_is_refused_cleanly() -> None:
    got = _run_child(7)
    policies = got["policies"].values()
    assert len(got["policies"]) >= 3  # main, the helper, the one created afterwards
    if got["applied"]:
        assert all(p == [os.SCHED_FIFO, 7] for p in policies), got
        assert got["threads"] >= 2 and got["refused"] == 0
    else:  # an unprivileged run: nothing changed, and the text says so
        assert all(p[0] == os.SCHED_OTHER for p in policies), got
        assert "refused" in got["text"]


@linux_only
def test_priority_zero_changes_nothing() -> None:
    got = _run_child(0)
    assert not got["applied"] and got["threads"] == 0
    assert all(p[0] == os.SCHED_OTHER for p in got["policies"].values())


@linux_only
@pytest.mark.skipif(os.geteuid() != 0, reason="dropping to an unprivileged user needs root")
def test_an_unprivileged_process_is_refused_and_stays_at_normal_priority() -> None:
    got = _run_child(7, as_nobody=True)
    assert not got["applied"] and got["refused"] == 1
    assert "PermissionError" in got["text"] and "running at normal priority" in got["text"]
    assert all(p[0] == os.SCHED_OTHER for p in got["policies"].values())


class _Node:
    """An object in a reference cycle (only the cyclic collector frees it)."""

    def __init__(self) -> None:
        self.me = self


def test_gc_pacer_collects_only_after_a_step() -> None:
    pacer = GcPacer(young_limit=50, gen1_every=3, gen2_every=2)
    try:
        pacer.start()
        assert not gc.isenabled()
        refs = []
        for _ in range(2000):  # far beyond gc's own threshold (700): it would have collected by now
            refs.append(weakref.ref(_Node()))
        assert all(r() is not None for r in refs)  # nothing collected in the middle of the "step"
        assert pacer.after_step() == 0
        assert all(r() is None for r in refs)  # the young collection after the step freed the cycles
        assert pacer.after_step() == -1  # nothing allocated since: nothing to do
        generations = []
        for _ in range(12):
            for _ in range(60):
                _Node()
            generations.append(pacer.after_step())
        # passes 2..13: every third also collects generation 1, every second of those generation 2
        assert generations == [0, 1, 0, 0, 2, 0, 0, 1, 0, 0, 2, 0]
    finally:
        pacer.stop()
        gc.unfreeze()
    assert gc.isenabled()


def test_gc_pacer_keeps_a_disabled_collector_disabled() -> None:
    gc.disable()
    try:
        pacer = GcPacer()
        pacer.start()
        pacer.stop()
        assert not gc.isenabled()
    finally:
        gc.unfreeze()
        gc.enable()


def test_deadlines_are_absolute_and_a_late_call_owes_every_missed_tick() -> None:
    d = PeriodicDeadlines(t0_ns=1_000, period_ns=10)
    assert d.due(999) == 0
    assert d.take(1_000) == 1  # tick 0 at t0
    assert d.take(1_009) == 0
    assert d.take(1_013) == 1  # tick 1 (due 1 010), 3 ns late
    assert d.deadline_ns(d.next_tick) == 1_020  # the lateness did not move the next deadline
    assert d.take(1_047) == 3  # ticks 2, 3, 4 (1 020, 1 030, 1 040) all passed
    assert d.next_tick == 5 and d.deadline_ns(5) == 1_050
    assert d.take(1_100, limit=2) == 2 and d.next_tick == 7
    with pytest.raises(ValueError):
        PeriodicDeadlines(0, 0)
