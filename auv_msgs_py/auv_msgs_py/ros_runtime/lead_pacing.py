"""Wake-ups of a node that runs ahead of the lockstep simulator (reference, disturbance): a /clock
message need not wake it while its lead will last until its next timed poll.

Why: such a node publishes sample k + lead on /clock t_k, so its consumers already hold the samples
of the next ``lead`` steps; waking for every /clock costs an rcl wait (~40 us of CPU here) and, worse,
competes for one of the two cores with the critical path (noise -> controller) at the moment the
simulator has just published x_k. While the simulator's step rate times ``poll_period`` stays within
half the lead, /clock is taken (and answered) every ``poll_period`` seconds instead (lean_executor
set_wakes + set_max_wait); at a faster rate, at start-up and when no rate is known yet, every
/clock wakes the node as before. The samples published and their order do not change, only when.
"""
from __future__ import annotations

import time
from typing import Any


class LeadPacing:
    """Decides after each /clock step ``k`` whether the next /clock must wake the node."""

    def __init__(self, executor: Any, subscription: Any, lead: int, poll_period: float) -> None:
        self.executor = executor
        self.subscription = subscription
        self.lead = int(lead)
        self.poll_period = float(poll_period)
        self.enabled = self.lead >= 2 and self.poll_period > 0 and hasattr(executor, "set_max_wait")
        self._mark: tuple[float, int] | None = None  # (monotonic s, step) of the rate window start
        self.rate = 0.0  # simulator steps per second, last window; 0 = unknown
        self.quiet = False

    def after_step(self, k: int) -> None:
        """Call once the samples through k + lead are published."""
        if not self.enabled:
            return
        now = time.monotonic()
        if self._mark is None:
            self._mark = (now, k)
        elif now - self._mark[0] >= self.poll_period:
            self.rate = (k - self._mark[1]) / (now - self._mark[0])
            self._mark = (now, k)
        quiet = 0.0 < self.rate * self.poll_period <= self.lead / 2
        if quiet != self.quiet:
            self.quiet = quiet
            self.executor.set_wakes(self.subscription, not quiet)
            self.executor.set_max_wait(self.poll_period if quiet else None)

    def stop(self) -> None:
        """Back to one wake-up per /clock (and no timed poll)."""
        if self.enabled and self.quiet:
            self.quiet = False
            self.executor.set_wakes(self.subscription, True)
            self.executor.set_max_wait(None)
