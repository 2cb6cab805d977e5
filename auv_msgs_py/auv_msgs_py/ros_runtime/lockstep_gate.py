"""Start-up gates: wait until publishers and subscriptions are matched with their lockstep peers.

A reliable volatile writer delivers nothing to a reader it has not matched yet, so in lockstep a
message sent too early is lost and the loop deadlocks. Each node therefore creates its outputs
first, waits until every output has its readers (writer-side matched counts: these are what makes
delivery certain), and only then subscribes to its inputs ("downstream first"). Readiness thus
propagates up the graph to the simulator, which publishes step 0 only when its own gate opens.

Only RELIABLE readers count (given the node, ``PublisherReaders(..., node)``; the lockstep nodes
always give it): every lockstep consumer is reliable, while a best-effort monitor (a plotter, a
use_sim_time TimeSource on /clock) must not open a gate in a consumer's place. The reliable
readers come from the ROS graph, and the writer must also have matched every reader the graph lists.
A gate opens after its requirements held on two consecutive checks (graph and match information
arrive separately), or fails after ``timeout`` seconds with one line naming what is missing.
"""
from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable, Protocol, Sequence


class Requirement(Protocol):
    def missing(self) -> str | None:
        """None when met, else what is missing (one short phrase)."""


@dataclass
class PublisherReaders:
    """``publisher`` has matched at least ``minimum`` RELIABLE readers (``who`` names them for the error).

    Lockstep consumers are reliable; counting only those keeps a best-effort monitor (a plotter, a
    ``ros2 topic echo --qos-reliability best_effort``) from opening the gate in a consumer's place.
    The reliable readers are taken from the ROS graph, and the writer must also have matched every
    reader the graph lists (graph and match information arrive separately).
    """

    publisher: Any
    minimum: int
    who: str
    node: Any = None

    def missing(self) -> str | None:
        matched = self.publisher.get_subscription_count()
        topic = self.publisher.topic_name
        if self.node is None:
            return None if matched >= self.minimum else f"{topic} has {matched} of {self.minimum} readers ({self.who})"
        from rclpy.qos import ReliabilityPolicy

        infos = self.node.get_subscriptions_info_by_topic(topic)
        reliable = sum(1 for i in infos if i.qos_profile.reliability == ReliabilityPolicy.RELIABLE)
        if reliable < self.minimum:
            return f"{topic} has {reliable} of {self.minimum} reliable readers ({self.who})"
        if matched < len(infos):
            return f"{topic}: {matched} of the {len(infos)} readers in the graph matched so far"
        return None


@dataclass
class SubscriptionWriters:
    """``subscription`` has matched at least ``minimum`` writers."""

    subscription: Any
    minimum: int
    who: str

    def missing(self) -> str | None:
        n = self.subscription.get_publisher_count()
        if n >= self.minimum:
            return None
        return f"{self.subscription.topic_name} has {n} of {self.minimum} publishers ({self.who})"


def ClockReaders(node: Any, publisher: Any, reliable_minimum: int, who: str) -> PublisherReaders:  # noqa: N802
    """/clock readers: at least ``reliable_minimum`` reliable ones, and every reader matched (see the module doc)."""
    return PublisherReaders(publisher, reliable_minimum, who, node)


class StartupGate:
    """Polls requirements from the executor's idle hook; calls ``on_open`` once, or ``on_timeout(text)``."""

    def __init__(self, requirements: Sequence[Requirement], timeout: float, on_open: Callable[[], None],
                 on_timeout: Callable[[str], None], stable_checks: int = 2) -> None:
        self.requirements = list(requirements)
        self.timeout = float(timeout)
        self.on_open = on_open
        self.on_timeout = on_timeout
        self.stable_checks = max(1, int(stable_checks))
        self.started = time.monotonic()
        self.open = False
        self.failed = False
        self._good = 0

    def missing(self) -> list[str]:
        return [m for m in (r.missing() for r in self.requirements) if m is not None]

    def check(self) -> None:
        """One poll: open, keep waiting, or fail after the timeout."""
        if self.open or self.failed:
            return
        missing = self.missing()
        if not missing:
            self._good += 1
            if self._good >= self.stable_checks:
                self.open = True
                self.on_open()
            return
        self._good = 0
        if time.monotonic() - self.started > self.timeout:
            self.failed = True
            self.on_timeout(f"lockstep start-up: peers not matched after {self.timeout:g} s: " + "; ".join(missing))
