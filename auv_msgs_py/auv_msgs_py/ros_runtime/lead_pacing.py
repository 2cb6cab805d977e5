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
from dataclasses import dataclass
from typing import Any

from auv_msgs_py.config_loading import ConfigError

#: Samples published ahead of /clock (lockstep); at most MAX_LEAD_STEPS, as the readers (lockstep
#: QoS: keep last 10) must hold every sample not yet taken: samples k .. k + lead.
DEFAULT_LEAD_STEPS = 8
MAX_LEAD_STEPS = 9
#: s between timed takes of /clock while the lead lasts.
DEFAULT_POLL_PERIOD_S = 0.003


@dataclass(frozen=True)
class LeadParameters:
    """``lead_steps`` (0 outside lockstep) and ``poll_period`` of a node that runs ahead."""

    lead: int
    poll_period: float


def declare_lead_parameters(node: Any, mode: str, what: str) -> LeadParameters:
    """Declare and check ``lead_steps`` and ``poll_period`` (read-only; a bad value is a ConfigError
    naming the parameter). ``what`` says what is published ahead, for the parameter description."""
    from auv_msgs_py.ros_runtime.scenario_params import declare_typed

    lead = declare_typed(node, "lead_steps", DEFAULT_LEAD_STEPS, f"lockstep: publish {what} on /clock t_k", True)
    if not 0 <= lead <= MAX_LEAD_STEPS:
        raise ConfigError("lead_steps", f"must be in [0, {MAX_LEAD_STEPS}] (the readers keep the last "
                                        f"{MAX_LEAD_STEPS + 1} samples), got {lead}")
    poll_period = declare_typed(node, "poll_period", DEFAULT_POLL_PERIOD_S,
                                "lockstep, lead_steps >= 2: take /clock every poll_period s while the "
                                "lead lasts that long (0 = wake for every /clock)", True)
    if not poll_period >= 0.0:
        raise ConfigError("poll_period", f"must be >= 0, got {poll_period!r}")
    return LeadParameters(lead if mode == "lockstep" else 0, float(poll_period))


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
