"""Real-time scheduling of a realtime-mode node process: SCHED_FIFO priority for every thread, a paced
garbage collector, and drift-free periodic deadlines, so the control chain (simulator -> noise
injector -> controller) keeps its period on a loaded machine.

Why: in realtime mode the control-period jitter is set by how soon each process of the chain runs
after its input arrives. At normal priority another busy process (the recorder, a benchmark) delays
it by whole scheduler slices (~4-30 ms measured); SCHED_FIFO preempts them. Python's cyclic
collector runs whenever allocations pass a threshold, i.e. at an arbitrary point of a control
step; ``GcPacer`` turns the automatic collector off and collects the due generation right after
a step's outputs went out, when the next input is a period away. ``PeriodicDeadlines`` gives the
times t0 + k * period of tick k (absolute, so delays never accumulate) and how many ticks are due,
so a caller can account for every missed one (rcl's timer keeps its phase but moves its next call
past ``now``: a loop that advances one step per call loses each missed period for good).

Parameters (declared by ``declare_realtime_settings``, read only):
  realtime_priority (int, -1): SCHED_FIFO priority 1..99 of every thread of the process in realtime
      mode; 0 = normal scheduling; -1 = the node's default: DEFAULT_PRIORITY (10) for the suite's
      simulated chain (simulator, noise injector, controller with a scenario), 0 for a controller on
      a vehicle (no scenario: opt in, the process needs the privilege anyway).
      Lockstep mode never changes the scheduling. If the OS refuses (no CAP_SYS_NICE / RLIMIT_RTPRIO)
      the node logs one warning and runs at normal priority.
  realtime_gc (bool, true): realtime mode: GcPacer (automatic collector off, the due generation
      collected after each step's outputs); false = Python's default collector.

No rclpy at import time; the pure parts (priority choice, GcPacer, PeriodicDeadlines) work without ROS.
"""
from __future__ import annotations

import gc
import os
from dataclasses import dataclass
from typing import Any, Callable

from ..config_loading import ConfigError

PRIORITY_PARAMETER = "realtime_priority"
GC_PARAMETER = "realtime_gc"
#: -1: the mode's default (DEFAULT_PRIORITY in realtime, 0 in lockstep).
AUTO_PRIORITY = -1
#: SCHED_FIFO priority of the realtime chain by default: above normal processes, far below the
#: kernel's own real-time threads (which use 50 and 99); the chain's nodes block between steps.
DEFAULT_PRIORITY = 10
#: Largest SCHED_FIFO priority on Linux (sched_get_priority_max(SCHED_FIFO)).
MAX_PRIORITY = 99


def check_priority(value: int) -> int:
    """``value`` if it is -1, 0 or 1..99; else ConfigError naming realtime_priority."""
    if isinstance(value, bool) or not isinstance(value, int) or not AUTO_PRIORITY <= value <= MAX_PRIORITY:
        raise ConfigError(PRIORITY_PARAMETER, f"must be -1 (default: {DEFAULT_PRIORITY} in realtime mode), 0 (normal "
                                              f"scheduling) or a SCHED_FIFO priority 1..{MAX_PRIORITY}, got {value!r}")
    return value


def effective_priority(value: int, time_mode: str, auto: int = DEFAULT_PRIORITY) -> int:
    """The SCHED_FIFO priority to apply (0 = none): lockstep never, realtime -1 -> ``auto``."""
    value = check_priority(value)
    if time_mode != "realtime":
        return 0
    return check_priority(auto) if value == AUTO_PRIORITY else value


@dataclass(frozen=True)
class PriorityOutcome:
    """What ``apply_fifo_priority`` did: threads switched, threads refused, and the OS's reason."""

    priority: int
    threads: int
    refused: int
    reason: str = ""

    @property
    def applied(self) -> bool:
        return self.priority > 0 and self.threads > 0 and self.refused == 0

    def describe(self) -> str:
        if self.priority == 0:
            return "normal scheduling (realtime_priority 0)"
        if self.applied:
            return f"SCHED_FIFO priority {self.priority} on {self.threads} thread(s)"
        return (f"SCHED_FIFO priority {self.priority} refused by the OS for {self.refused} of "
                f"{self.threads + self.refused} thread(s) ({self.reason}); running at normal priority")


def _thread_ids() -> list[int]:
    """Every thread of this process (Linux /proc), the calling thread first; [0] if /proc is missing."""
    try:
        tids = sorted(int(t) for t in os.listdir("/proc/self/task"))
    except (OSError, ValueError):
        return [0]
    own = getattr(os, "gettid", lambda: 0)()
    return [own] + [t for t in tids if t != own] if own in tids else tids


def apply_fifo_priority(priority: int) -> PriorityOutcome:
    """SCHED_FIFO at ``priority`` for every thread of the process (0: nothing).

    All threads, not only the Python one: the DDS receive threads hand each sample to the waiting
    Python thread, and at normal priority they are delayed like it. Threads created later inherit the
    policy from their creator. If the calling thread is refused, nothing else is tried (the process is
    left at normal priority); a thread that ends meanwhile is skipped."""
    if priority == 0:
        return PriorityOutcome(0, 0, 0)
    if not hasattr(os, "sched_setscheduler"):
        return PriorityOutcome(priority, 0, 1, "os.sched_setscheduler is not available on this platform")
    param = os.sched_param(priority)
    done = 0
    for i, tid in enumerate(_thread_ids()):
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, param)
            done += 1
        except ProcessLookupError:
            continue
        except OSError as exc:
            if i == 0:
                return PriorityOutcome(priority, 0, 1, f"{type(exc).__name__}: {exc.strerror or exc}")
            restore_normal_scheduling()
            return PriorityOutcome(priority, 0, 1, f"{type(exc).__name__} for thread {tid}: {exc.strerror or exc}")
    return PriorityOutcome(priority, done, 0)


def restore_normal_scheduling() -> None:
    """SCHED_OTHER for every thread of the process (undoes apply_fifo_priority; used by tests)."""
    if not hasattr(os, "sched_setscheduler"):
        return
    for tid in _thread_ids():
        try:
            os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            continue


class GcPacer:
    """The cyclic collector at harmless moments: ``start`` freezes what exists (start-up objects live as
    long as the process) and disables automatic collection; ``after_step`` (call it right after a
    step's outputs went out) collects generation 0 once ``young_limit`` allocations accumulated,
    generation 1 on every ``gen1_every``-th of those passes and generation 2 on every
    ``gen2_every``-th generation-1 pass (Python's own thresholds are 700, 10, 10); ``stop``
    re-enables the collector. With the start-up objects frozen, even a full pass only scans what the
    run allocated since, so no garbage is left for long and no pass lands inside a step."""

    def __init__(self, young_limit: int = 700, gen1_every: int = 10, gen2_every: int = 10) -> None:
        if young_limit < 1 or gen1_every < 1 or gen2_every < 1:
            raise ValueError("young_limit, gen1_every and gen2_every must be >= 1")
        self.young_limit = young_limit
        self.gen1_every = gen1_every
        self.gen2_every = gen2_every
        self.active = False
        self.passes = 0  # collections run (of any generation)
        self.gen1_passes = 0  # of generation 1 or 2
        self._was_enabled = True

    def start(self) -> None:
        if self.active:
            return
        self._was_enabled = gc.isenabled()
        gc.collect()
        gc.freeze()
        gc.disable()
        self.active = True

    def after_step(self) -> int:
        """Collect the generation that is due, if any; returns it, or -1."""
        if not self.active or gc.get_count()[0] < self.young_limit:
            return -1
        self.passes += 1
        generation = 0
        if self.passes % self.gen1_every == 0:
            self.gen1_passes += 1
            generation = 2 if self.gen1_passes % self.gen2_every == 0 else 1
        gc.collect(generation)
        return generation

    def stop(self) -> None:
        if self.active and self._was_enabled:
            gc.enable()
        self.active = False


class PeriodicDeadlines:
    """Tick k of a periodic loop is due at ``t0_ns + k * period_ns`` (absolute: no accumulated delay)."""

    def __init__(self, t0_ns: int, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f"period_ns must be > 0, got {period_ns}")
        self.t0_ns = int(t0_ns)
        self.period_ns = int(period_ns)
        self.next_tick = 0

    def deadline_ns(self, k: int) -> int:
        return self.t0_ns + k * self.period_ns

    def due(self, now_ns: int) -> int:
        """How many ticks (from ``next_tick`` on) are due at ``now_ns`` (0 if the next one is ahead)."""
        if now_ns < self.deadline_ns(self.next_tick):
            return 0
        return (now_ns - self.t0_ns) // self.period_ns - self.next_tick + 1

    def take(self, now_ns: int, limit: int | None = None) -> int:
        """Ticks to run now (at most ``limit``); advances next_tick by that many."""
        n = self.due(now_ns)
        if limit is not None:
            n = min(n, limit)
        self.next_tick += n
        return n


@dataclass
class RealtimeLoop:
    """What a realtime-chain node set up for its loop: the priority outcome and the GC pacer."""

    priority: PriorityOutcome
    gc: GcPacer | None

    def after_step(self) -> None:
        if self.gc is not None:
            self.gc.after_step()

    def stop(self) -> None:
        if self.gc is not None:
            self.gc.stop()


@dataclass(frozen=True)
class RealtimeSettings:
    """The two parameters of the module doc, as declared."""

    priority: int
    gc: bool
    auto_priority: int = DEFAULT_PRIORITY

    def start(self, time_mode: str, log: Callable[[str, str], None]) -> RealtimeLoop | None:
        """In realtime mode: apply the priority and start the GC pacer (None in lockstep). ``log(level,
        text)`` reports the outcome ('info', or 'warning' when the OS refused the priority)."""
        if time_mode != "realtime":
            return None
        priority = effective_priority(self.priority, time_mode, self.auto_priority)
        outcome = apply_fifo_priority(priority)
        if priority and not outcome.applied:
            log("warning", outcome.describe())
        pacer = GcPacer() if self.gc else None
        if pacer is not None:
            pacer.start()
        log("info", f"realtime loop: {outcome.describe()}; garbage collector "
                    f"{'paced (after each step)' if pacer else 'automatic'}")
        return RealtimeLoop(outcome, pacer)


def declare_realtime_settings(node: Any, auto_priority: int = DEFAULT_PRIORITY) -> RealtimeSettings:
    """Declare realtime_priority and realtime_gc on ``node`` (read only) and validate them; -1 means
    ``auto_priority``."""
    from .scenario_params import declare_typed

    priority = declare_typed(node, PRIORITY_PARAMETER, AUTO_PRIORITY,
                             f"realtime mode: SCHED_FIFO priority of the process (1..{MAX_PRIORITY}; 0 = normal; "
                             f"-1 = {auto_priority})", True)
    paced = declare_typed(node, GC_PARAMETER, True, "realtime mode: collect garbage right after each step "
                                                    "(automatic collector off)", True)
    return RealtimeSettings(check_priority(priority), paced, check_priority(auto_priority))


def node_logger(node: Any) -> Callable[[str, str], None]:
    """``log(level, text)`` through ``node``'s rclpy logger."""
    logger = node.get_logger()
    return lambda level, text: getattr(logger, level)(text)
