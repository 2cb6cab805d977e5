"""Input watchdog: are the newest inputs of every kind present, valid and fresh in the node clock?

Rules (issue 6): the newest message of each kind decides (an invalid newest message is a fault even
if an older one was fine: it must never be used and the data it replaces is outdated); an input
whose stamp is older than its timeout (node clock, sim time in the suite) is stale; one whose stamp
is ahead of the node clock by more than the tolerance (a clock that went backwards, or a wrong
stamp) is a fault too; a kind never received is missing. Times are integer nanoseconds. Pure.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping, Sequence

from .input_validation import FUTURE, MISSING, STALE, InputProblem


@dataclass
class InputRecord:
    """The newest observation of one input kind and the counts so far."""

    stamp_ns: int | None = None
    problem: InputProblem | None = None
    received: int = 0
    rejected: int = 0
    last_rejection: str = ""

    @property
    def seen(self) -> bool:
        return self.received > 0


class Watchdog:
    """Newest observation per kind; ``fault(now_ns)`` says whether the inputs may be used now.

    ``timeouts_ns``: {kind: maximum stamp age in ns, or None for no staleness check (a latched
    setpoint)}; ``max_ahead_ns``: how far a stamp may be ahead of the clock.
    """

    def __init__(self, kinds: Sequence[str], timeouts_ns: Mapping[str, int | None], max_ahead_ns: int) -> None:
        self.kinds = tuple(kinds)
        unknown = set(timeouts_ns) - set(self.kinds)
        if unknown:
            raise ValueError(f"timeouts for unknown kinds {sorted(unknown)}; kinds are {self.kinds}")
        for kind, t in timeouts_ns.items():
            if t is not None and t <= 0:
                raise ValueError(f"timeout of {kind!r} must be > 0 ns or None, got {t}")
        self.timeouts_ns = {k: timeouts_ns.get(k) for k in self.kinds}
        self.max_ahead_ns = int(max_ahead_ns)
        self.records = {k: InputRecord() for k in self.kinds}

    def observe(self, kind: str, stamp_ns: int | None, problem: InputProblem | None) -> None:
        """Record the newest message of ``kind`` (stamp None: undecodable) and its validation result."""
        rec = self.records[kind]
        rec.received += 1
        rec.stamp_ns = stamp_ns
        rec.problem = problem
        if problem is not None:
            rec.rejected += 1
            rec.last_rejection = problem.text

    def age_ns(self, kind: str, now_ns: int) -> int | None:
        """now - stamp of the newest message of ``kind`` (None if none or undecodable)."""
        stamp = self.records[kind].stamp_ns
        return None if stamp is None else now_ns - stamp

    def fault(self, now_ns: int | None) -> tuple[str, InputProblem] | None:
        """(kind, problem) of the first kind that cannot be used at ``now_ns``, else None.

        ``now_ns`` None skips the staleness and clock checks (only presence and validity count).
        """
        for kind in self.kinds:
            rec = self.records[kind]
            if not rec.seen:
                return kind, InputProblem(MISSING, f"no {kind} message received yet")
            if rec.problem is not None:
                return kind, rec.problem
            if now_ns is None or rec.stamp_ns is None:
                continue
            age = now_ns - rec.stamp_ns
            timeout = self.timeouts_ns[kind]
            if timeout is not None and age > timeout:
                return kind, InputProblem(STALE, f"stale: newest {kind} message is {age * 1e-9:.3f} s old "
                                                 f"(timeout {timeout * 1e-9:g} s)")
            if -age > self.max_ahead_ns:
                return kind, InputProblem(FUTURE, f"future: newest {kind} message is {-age * 1e-9:.3f} s ahead of the "
                                                  f"node clock (tolerance {self.max_ahead_ns * 1e-9:g} s)")
        return None

    def reset(self) -> None:
        """Forget every observation (lifecycle cleanup); counts restart."""
        self.records = {k: InputRecord() for k in self.kinds}
