"""What every suite node does around its step logic: outputs it can flush, a way to stop with an exit
code and one log line, a start-up gate, and a watch that ends the node when its upstream is gone.

``Participant`` is a plain helper object a node owns (nodes derive from Node or LifecycleNode, so
this is composition, not a base class). node_main reads ``node.exit_code`` (None while running) and
calls ``node.finish()`` before destroying the node; nodes forward both to their Participant.
"""
from __future__ import annotations

import time
from typing import Any, Callable, Sequence

from .lockstep_gate import Requirement, StartupGate
from .node_main import EXIT_LOCKSTEP_TIMEOUT, EXIT_OK, NodeExit

#: s to wait at exit for reliable readers to acknowledge what was published.
FLUSH_TIMEOUT_S = 2.0
#: s an upstream publisher may be absent (after having been matched) before the node ends.
UPSTREAM_GRACE_S = 1.0


class BackpressureOutput:
    """A publisher whose ``publish`` waits while a keep-all reader's queue is full (instead of failing).

    With KEEP_ALL, Fast DDS blocks a write ~0.1 s when a reliable reader has not taken 5 000 samples
    and then fails it ("cannot publish data"); a lockstep stream must neither lose that sample nor
    crash, so the write is retried until ``patience`` seconds have passed, then the node stops with
    exit code 3 naming the topic. Other attributes are the wrapped publisher's.

    Serialized bytes (what the suite's nodes publish) go straight to the rclpy handle's
    ``publish_raw``: rclpy's ``Publisher.publish`` (and a LifecyclePublisher's enabled-check
    decorator) cost ~4 us of Python per message, on a controller that sends twelve per step. A
    lifecycle publisher still publishes nothing while it is not activated, as rclpy's would.
    """

    __slots__ = ("publisher", "patience", "_raw", "_managed")

    def __init__(self, publisher: Any, patience: float) -> None:
        global _RCLError
        from rclpy._rclpy_pybind11 import RCLError

        _RCLError = RCLError
        self.publisher = publisher
        self.patience = patience
        self._raw = publisher.handle.publish_raw
        self._managed = hasattr(publisher, "_enabled")  # a LifecyclePublisher

    def __getattr__(self, name: str) -> Any:
        return getattr(self.publisher, name)

    def publish(self, data: Any) -> None:
        try:
            if data.__class__ is bytes:
                if self._managed and not self.publisher._enabled:
                    return
                self._raw(data)
            else:
                self.publisher.publish(data)
            return
        except _RCLError:
            pass
        deadline = time.monotonic() + self.patience
        while time.monotonic() < deadline:
            try:
                self.publisher.publish(data)
                return
            except _RCLError:
                continue  # each attempt already waited ~0.1 s inside DDS
        raise NodeExit(EXIT_LOCKSTEP_TIMEOUT, f"{self.publisher.topic_name}: a reader has taken nothing for "
                                              f"{self.patience:g} s (its queue is full); stopping")


#: rclpy's RCLError (what a failed write raises), imported with the first output.
_RCLError: type = RuntimeError


class Participant:
    """Exit code, outputs to flush, start-up gate and upstream watch of one node."""

    def __init__(self, node: Any, patience: float = 10.0) -> None:
        self.node = node
        self.patience = patience
        self.exit_code: int | None = None
        self.outputs: list[Any] = []
        self.gate: StartupGate | None = None
        self._upstream: list[Any] = []
        self._upstream_seen = False
        self._upstream_lost_at: float | None = None

    # ------------------------------------------------------------------ stopping
    def stop(self, code: int, message: str | None = None) -> None:
        """End the node with ``code`` (first call wins); ``message`` is logged (error if code != 0)."""
        if self.exit_code is not None:
            return
        if message:
            logger = self.node.get_logger()
            (logger.info if code == EXIT_OK else logger.error)(message)
        self.exit_code = code

    def flush(self, timeout: float = FLUSH_TIMEOUT_S) -> None:
        """Wait (bounded) until reliable readers acknowledged every output's samples."""
        from rclpy.duration import Duration

        deadline = time.monotonic() + timeout
        for pub in self.outputs:
            left = max(0.0, deadline - time.monotonic())
            try:
                pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9)))
            except Exception:  # noqa: BLE001 - a destroyed or best-effort publisher: nothing to wait for
                pass

    # ------------------------------------------------------------------ outputs
    def output(self, msg_type: Any, topic: str, qos: Any, lifecycle: bool = False) -> BackpressureOutput:
        """A publisher without default event handlers, flushed at exit, waiting out full reader queues
        for ``patience`` s (lifecycle: a LifecyclePublisher)."""
        from .qos_profiles import quiet_publisher_events

        if lifecycle:
            pub = self.node.create_lifecycle_publisher(msg_type, topic, qos, event_callbacks=quiet_publisher_events())
        else:
            pub = self.node.create_publisher(msg_type, topic, qos, event_callbacks=quiet_publisher_events())
        self.outputs.append(pub)
        return BackpressureOutput(pub, self.patience)

    def input(self, msg_type: Any, topic: str, callback: Callable[[Any], None], qos: Any, raw: bool = True,
              upstream: bool = False) -> Any:
        """A subscription (raw bytes by default) without default event handlers; ``upstream``: watch it."""
        from .qos_profiles import quiet_subscription_events

        sub = self.node.create_subscription(msg_type, topic, callback, qos, raw=raw,
                                            event_callbacks=quiet_subscription_events())
        if upstream:
            self._upstream.append(sub)
        return sub

    # ------------------------------------------------------------------ gate and watch
    def open_gate(self, executor: Any, requirements: Sequence[Requirement], timeout: float,
                  on_open: Callable[[], None]) -> StartupGate:
        """Poll ``requirements`` from the executor; ``on_open`` once met, else stop with exit code 3."""
        gate = StartupGate(requirements, timeout, on_open, lambda text: self.stop(EXIT_LOCKSTEP_TIMEOUT, text))
        self.gate = gate
        executor.add_idle_hook(gate.check)
        gate.check()
        return gate

    def watch_upstream(self, executor: Any, grace: float = UPSTREAM_GRACE_S) -> None:
        """End the node (exit 0) when every watched input lost its publishers for ``grace`` s."""

        def check() -> None:
            if not self._upstream or self.exit_code is not None:
                return
            count = sum(s.get_publisher_count() for s in self._upstream)
            now = time.monotonic()
            if count:
                self._upstream_seen = True
                self._upstream_lost_at = None
            elif self._upstream_seen:
                if self._upstream_lost_at is None:
                    self._upstream_lost_at = now
                elif now - self._upstream_lost_at >= grace:
                    topics = ", ".join(s.topic_name for s in self._upstream)
                    self.stop(EXIT_OK, f"upstream publishers of {topics} are gone; exiting")

        executor.add_idle_hook(check)
