"""Continuous Euler angles from odometry: undo the (-pi, pi] wrap a quaternion imposes.

The plant integrates unwrapped angles (the paper's spiral turns psi from pi to 3 pi) and the
in-process runner's controller sees them as they are, while nav_msgs/Odometry carries a quaternion
and conversions.odometry_to_state returns wrapped angles. A node that consumes the vehicle state
restores the turn count from the previous sample (starting at the scenario's initial state):
angle + 2 pi n with n = round((previous - angle) / 2 pi). When n = 0 the decoded value is kept
bit for bit; otherwise the result is within an ulp of 2 pi of the plant's value.
"""
from __future__ import annotations

import math
from typing import Sequence

TWO_PI = 2.0 * math.pi


class AngleContinuity:
    """Keeps the three Euler angles (state indices 3, 4, 5) continuous across samples."""

    def __init__(self, start: Sequence[float]) -> None:
        if len(start) != 3 or not all(math.isfinite(a) for a in start):
            raise ValueError(f"start must be three finite angles, got {start!r}")
        self._previous = [float(a) for a in start]

    @property
    def previous(self) -> tuple[float, float, float]:
        return tuple(self._previous)  # type: ignore[return-value]

    def reset(self, start: Sequence[float]) -> None:
        self._previous = [float(a) for a in start]

    def apply(self, state: list[float]) -> list[float]:
        """Unwrap state[3:6] in place (a list [eta; nu]) relative to the previous sample; returns state."""
        prev = self._previous
        for i in range(3):
            a = state[3 + i]
            n = round((prev[i] - a) / TWO_PI)
            if n:
                a = a + n * TWO_PI
                state[3 + i] = a
            prev[i] = a
        return state
