"""Loop rate and saturation fraction of the published commands over a reporting window.

The node calls ``record(saturated, zero)`` for every command it publishes, ``evaluated()`` for
every evaluation of the law, and ``window(t_s)`` when it reports (/diagnostics at ~1 Hz), which
returns the window's numbers and starts a new one. Loop rate = published commands / window length
(s, the caller's clock: wall time), law rate = law evaluations / window length; saturation fraction
= share of the law's commands (zero commands excluded) with at least one thruster at its limit.
Pure.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WindowStats:
    seconds: float
    commands: int
    law_commands: int
    zero_commands: int
    rate_hz: float
    saturation_fraction: float
    law_rate_hz: float = 0.0


class CommandStats:
    """Counts since the last ``window`` call, and totals."""

    def __init__(self, t0_s: float) -> None:
        self._start = t0_s
        self._n = self._law = self._zero = self._sat = self._evals = 0
        self.total_commands = 0
        self.total_zero = 0
        self.last: WindowStats | None = None

    def record(self, saturated: bool, zero: bool) -> None:
        self._n += 1
        self.total_commands += 1
        if zero:
            self._zero += 1
            self.total_zero += 1
        else:
            self._law += 1
            if saturated:
                self._sat += 1

    def evaluated(self) -> None:
        self._evals += 1

    def window(self, t_s: float) -> WindowStats:
        seconds = max(t_s - self._start, 0.0)
        stats = WindowStats(seconds, self._n, self._law, self._zero,
                            self._n / seconds if seconds > 0 else 0.0,
                            self._sat / self._law if self._law else 0.0,
                            self._evals / seconds if seconds > 0 else 0.0)
        self._start = t_s
        self._n = self._law = self._zero = self._sat = self._evals = 0
        self.last = stats
        return stats
