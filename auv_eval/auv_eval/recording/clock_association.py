"""Bag time of header-less messages (Float64MultiArray, Float64): the simulated time current when they were published.

The header-less thrust messages of step k are published after the simulator's step-k messages
(true odometry, /clock t_k; the controller needs the step-k state) and before its step-(k+1)
messages (the lockstep simulator waits for the step-k command before it integrates). The
recorder takes topics in any order, so "the latest /clock it has taken" would be wrong whenever it
lags; instead each message is matched by its DDS source timestamp (publisher wall clock, same
host) to the last reference message - /clock, or another stream that carries t_k such as the true
odometry - whose own source timestamp is not later. Using the odometry as well covers a simulator
preempted between publishing x_k and /clock t_k. A message is held until every reference stream
seen so far has published past it (or the recording ends), then released with its bag time.
"""
from __future__ import annotations

from bisect import bisect_right
from typing import Generic, Hashable, TypeVar

T = TypeVar("T")

#: Reference history kept for late header-less messages; the oldest half is dropped beyond this.
MAX_HISTORY = 200_000


class ClockAssociation(Generic[T]):
    """Assigns bag times to header-less items from reference streams that carry the step time."""

    def __init__(self) -> None:
        self._source: list[int] = []  # merged reference history, sorted by source timestamp
        self._value: list[int] = []
        self._latest: dict[Hashable, int] = {}  # newest source timestamp per reference stream
        self._first_value: int | None = None
        self._pending: list[tuple[int, T]] = []

    @property
    def pending_count(self) -> int:
        """Items waiting for later reference messages."""
        return len(self._pending)

    def _value_at(self, source_ns: int) -> int:
        i = bisect_right(self._source, source_ns)
        if i > 0:
            return self._value[i - 1]
        return self._first_value if self._first_value is not None else 0

    def _horizon(self) -> int | None:
        """Every reference message published before this source time has been seen."""
        return min(self._latest.values()) if self._latest else None

    def add_reference(self, stream: Hashable, source_ns: int, value_ns: int) -> list[tuple[int, T]]:
        """Reference message of ``stream`` with step time ``value_ns`` published at ``source_ns``.

        Returns the (bag time, item) pairs it releases.
        """
        if self._first_value is None:
            self._first_value = value_ns
        if not self._source or source_ns >= self._source[-1]:
            self._source.append(source_ns)
            self._value.append(value_ns)
        else:
            i = bisect_right(self._source, source_ns)
            self._source.insert(i, source_ns)
            self._value.insert(i, value_ns)
        if len(self._source) > MAX_HISTORY:
            del self._source[: MAX_HISTORY // 2]
            del self._value[: MAX_HISTORY // 2]
        self._latest[stream] = max(source_ns, self._latest.get(stream, source_ns))
        if not self._pending:
            return []
        horizon = self._horizon()
        assert horizon is not None
        ready = [(s, item) for s, item in self._pending if s < horizon]
        if not ready:
            return []
        self._pending = [(s, item) for s, item in self._pending if s >= horizon]
        return [(self._value_at(s), item) for s, item in ready]

    def add_clock(self, source_ns: int, clock_ns: int) -> list[tuple[int, T]]:
        """``add_reference`` for the /clock stream."""
        return self.add_reference("/clock", source_ns, clock_ns)

    def add_item(self, source_ns: int, item: T) -> list[tuple[int, T]]:
        """A header-less item published at ``source_ns``: released now if every stream is past it, else held."""
        horizon = self._horizon()
        if horizon is not None and source_ns < horizon:
            return [(self._value_at(source_ns), item)]
        self._pending.append((source_ns, item))
        return []

    def release_all(self) -> list[tuple[int, T]]:
        """At the end of a recording: every held item with the last reference time before it."""
        ready, self._pending = self._pending, []
        return [(self._value_at(s), item) for s, item in ready]


__all__ = ["ClockAssociation", "MAX_HISTORY"]
