"""Bag time of header-less messages (Float64MultiArray, Float64): the /clock value current when they were published.

A header-less message of step k is published after /clock k and before /clock k+1 (the lockstep
simulator waits for the commands of step k before it publishes k+1). The recorder may take the
topics in any order, so "the latest /clock it has seen" would be wrong whenever it lags; instead
each message is matched by its DDS source timestamp (publisher wall clock, same host) to the last
/clock whose own source timestamp is not later. A message is held until a /clock published after
it has been seen (or the recording ends), then released with its bag time.
"""
from __future__ import annotations

from bisect import bisect_right
from typing import Generic, TypeVar

T = TypeVar("T")

#: Clock history kept for late header-less messages; trimmed to half when exceeded.
MAX_CLOCK_HISTORY = 200_000


class ClockAssociation(Generic[T]):
    """Assigns bag times to header-less items from the /clock history, ordered by source timestamps."""

    def __init__(self) -> None:
        self._clock_source: list[int] = []
        self._clock_value: list[int] = []
        self._first_clock: int | None = None
        self._pending: list[tuple[int, T]] = []

    @property
    def pending_count(self) -> int:
        """Items waiting for a later /clock."""
        return len(self._pending)

    @property
    def latest_clock_ns(self) -> int | None:
        """The last /clock value seen (None before the first)."""
        return self._clock_value[-1] if self._clock_value else None

    def _value_at(self, source_ns: int) -> int:
        i = bisect_right(self._clock_source, source_ns)
        if i > 0:
            return self._clock_value[i - 1]
        return self._first_clock if self._first_clock is not None else 0

    def add_clock(self, source_ns: int, clock_ns: int) -> list[tuple[int, T]]:
        """Record /clock = ``clock_ns`` published at ``source_ns``; returns the (bag time, item) pairs it releases."""
        if self._first_clock is None:
            self._first_clock = clock_ns
        if self._clock_source and source_ns < self._clock_source[-1]:
            source_ns = self._clock_source[-1]  # keep the history sorted (same-host clocks never run back here)
        self._clock_source.append(source_ns)
        self._clock_value.append(clock_ns)
        if len(self._clock_source) > MAX_CLOCK_HISTORY:
            del self._clock_source[: MAX_CLOCK_HISTORY // 2]
            del self._clock_value[: MAX_CLOCK_HISTORY // 2]
        if not self._pending:
            return []
        ready = [(s, item) for s, item in self._pending if s < source_ns]
        if not ready:
            return []
        self._pending = [(s, item) for s, item in self._pending if s >= source_ns]
        return [(self._value_at(s), item) for s, item in ready]

    def add_item(self, source_ns: int, item: T) -> list[tuple[int, T]]:
        """A header-less item published at ``source_ns``: released now if a later /clock was seen, else held."""
        if self._clock_source and source_ns < self._clock_source[-1]:
            return [(self._value_at(source_ns), item)]
        self._pending.append((source_ns, item))
        return []

    def release_all(self) -> list[tuple[int, T]]:
        """At the end of a recording: every held item with the last /clock before it."""
        ready, self._pending = self._pending, []
        return [(self._value_at(s), item) for s, item in ready]


__all__ = ["ClockAssociation", "MAX_CLOCK_HISTORY"]
