"""Align topics on header.stamp (never on receive time): the state topic's stamps are the time grid.

A topic published with every state sample (the suite: one message per topic per step k, stamp t_k)
is matched exactly, stamp for stamp. A topic at its own rate (a real vehicle: reference at 10 Hz,
odometry at 50 Hz) is held: each grid stamp takes the latest sample stamped at or before it (zero-
order hold, causal), but no older than ``MAX_HOLD_PERIODS`` of that topic's median period.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

#: A topic whose stamps contain at least this fraction of the grid's is matched exactly.
EXACT_MATCH_FRACTION: float = 0.99
#: A held sample older than this many of its topic's median periods is "missing" at that grid stamp.
MAX_HOLD_PERIODS: float = 2.0


@dataclass(frozen=True)
class Alignment:
    """Row of the topic for each grid stamp (-1: none), and how it was matched ('exact' or 'hold')."""

    index: NDArray[np.intp]
    mode: str

    @property
    def valid(self) -> NDArray[np.bool_]:
        return self.index >= 0


def sort_unique(stamps: NDArray[np.int64]) -> tuple[NDArray[np.intp], int]:
    """(row order giving strictly increasing stamps, number of duplicate stamps dropped; the first one is kept)."""
    order = np.argsort(stamps, kind="stable")
    s = stamps[order]
    keep = np.ones(len(s), dtype=bool)
    keep[1:] = s[1:] != s[:-1]
    return order[keep], int(len(s) - keep.sum())


def align(grid: NDArray[np.int64], stamps: NDArray[np.int64]) -> Alignment:
    """Rows of ``stamps`` (any order, duplicates: the last one in input order wins) for each grid stamp."""
    n = len(grid)
    if len(stamps) == 0:
        return Alignment(np.full(n, -1, dtype=np.intp), "exact")
    order = np.argsort(stamps, kind="stable")
    s = stamps[order]
    pos = np.searchsorted(s, grid, side="right") - 1
    have = pos >= 0
    exact = np.zeros(n, dtype=bool)
    exact[have] = s[pos[have]] == grid[have]
    if exact.sum() >= EXACT_MATCH_FRACTION * n:
        idx = np.where(exact, order[np.clip(pos, 0, None)], -1)
        return Alignment(idx.astype(np.intp), "exact")
    periods = np.diff(np.unique(s))
    max_age = MAX_HOLD_PERIODS * float(np.median(periods)) if periods.size else 0.0
    age = np.where(have, grid - s[np.clip(pos, 0, None)], np.iinfo(np.int64).max)
    ok = have & (age <= max_age)
    idx = np.where(ok, order[np.clip(pos, 0, None)], -1)
    return Alignment(idx.astype(np.intp), "hold")


def take(values: NDArray[np.float64], alignment: Alignment) -> NDArray[np.float64]:
    """values[row] for each grid stamp, NaN rows where the topic has no sample."""
    out = np.full((len(alignment.index),) + values.shape[1:], np.nan)
    v = alignment.valid
    out[v] = values[alignment.index[v]]
    return out


__all__ = ["Alignment", "EXACT_MATCH_FRACTION", "MAX_HOLD_PERIODS", "align", "sort_unique", "take"]
