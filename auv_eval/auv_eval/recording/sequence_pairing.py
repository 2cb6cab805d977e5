"""Bag time of header-less command messages from their stamped sibling: same publisher, same publication sequence number.

The controller publishes, every step, the header-less thrust messages (Float64MultiArray and one
Float64 per thruster) together with the stamped JointState record of the same forces. Each writer
numbers its samples (DDS publication sequence number, 1, 2, ...), and all of them publish exactly
once per step, so the n-th message of a header-less writer belongs to the step whose stamp the n-th
sibling message carries. Unlike matching by time this does not depend on scheduling: the lockstep
simulator proceeds as soon as it has the thrust array, so the per-thruster messages of step k are
often published after the simulator's step k + 1 messages.

Items wait until the sibling with their number has been taken (a recorder that lags holds many).
When more than ``max_unpaired`` items wait and no sibling has ever arrived (a publisher without the
stamped record), the caller falls back to matching by time (clock_association.py).
"""
from __future__ import annotations

from typing import Generic, TypeVar

T = TypeVar("T")

#: Sibling stamps kept (by sequence number); the oldest are dropped beyond this.
MAX_STAMPS = 200_000


class SequencePairing(Generic[T]):
    """Pairs header-less items with sibling stamps by publication sequence number."""

    def __init__(self, max_unpaired: int = 1000) -> None:
        self.max_unpaired = max_unpaired
        self._stamps: dict[int, int] = {}
        self._pending: dict[int, list[T]] = {}
        self._n_pending = 0
        self.sibling_seen = False

    @property
    def pending_count(self) -> int:
        """Items waiting for their sibling."""
        return self._n_pending

    @property
    def overflowing(self) -> bool:
        """More than ``max_unpaired`` items wait and no sibling was ever seen: none is being published."""
        return self._n_pending > self.max_unpaired and not self.sibling_seen

    def add_sibling(self, sequence: int, stamp_ns: int) -> list[tuple[int, T]]:
        """The stamped sibling number ``sequence`` carries ``stamp_ns``; returns the items it releases."""
        self._stamps[sequence] = stamp_ns
        self.sibling_seen = True
        if len(self._stamps) > MAX_STAMPS:
            for key in list(self._stamps)[: MAX_STAMPS // 2]:
                del self._stamps[key]
        items = self._pending.pop(sequence, None)
        if not items:
            return []
        self._n_pending -= len(items)
        return [(stamp_ns, item) for item in items]

    def add_item(self, sequence: int, item: T) -> list[tuple[int, T]]:
        """Header-less item number ``sequence`` of its writer: released now if its sibling was seen, else held."""
        stamp = self._stamps.get(sequence)
        if stamp is not None:
            return [(stamp, item)]
        self._pending.setdefault(sequence, []).append(item)
        self._n_pending += 1
        return []

    def take_unpaired(self) -> list[T]:
        """Remove and return every held item (end of recording, or giving up on the sibling)."""
        items = [item for seq in sorted(self._pending) for item in self._pending[seq]]
        self._pending.clear()
        self._n_pending = 0
        return items


__all__ = ["MAX_STAMPS", "SequencePairing"]
