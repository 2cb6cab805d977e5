"""The controller node's decisions, free of ROS: which inputs form a step, whether a step computes,
holds or publishes nothing, and how a run-time change of the law takes effect.

Rules (scenario contract, step semantics; the in-process runner's held controller):
  * a step is the set of inputs with the same stamp t_k (lockstep) or the newest trigger input
    with the newest reference (realtime); inputs are: the measured odometry, the reference and,
    in the authors' noise mode, the true odometry (feedback) next to the measured one (heading);
  * nothing is published unless the node is active and armed (lifecycle; autostart arms it);
  * the law is evaluated when k % control_every == 0, or when nothing has been computed yet; in
    between the last output is held and published again with the new stamp;
  * an unusable input (stamp off the grid, NaN, wrong frame) holds the last output; before the
    first output there is nothing to hold, so the step publishes nothing;
  * a switch of law requested at any time takes effect at the next evaluation: the new law is
    reset from that step's measured (feedback) state, then evaluated; no other state carries over
    (before the first output a request only selects the law, which starts from the initial state);
  * a computed demand that is not finite is not sent: the last output is held (the runner stops
    a run there and reports it diverged).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from enum import Enum
from typing import Any, Iterable


class Action(Enum):
    COMPUTE = "compute"
    HOLD = "hold"
    SKIP = "skip"


@dataclass
class Decision:
    """What to do with one step: the action and, for COMPUTE, the law to switch to first (or None)."""

    action: Action
    switch_to: str | None = None
    reason: str = ""


class StepAssembler:
    """Collects the inputs of each step by stamp; ``add`` returns the steps completed by an input.

    ``kinds``: the input names a step needs (e.g. ("measured", "reference")). ``trigger`` (realtime):
    the kind whose arrival makes a step from the newest value of every other kind.
    """

    def __init__(self, kinds: Iterable[str], lockstep: bool = True, trigger: str = "measured",
                 max_pending: int = 1000) -> None:
        self.kinds = tuple(kinds)
        self.lockstep = lockstep
        self.trigger = trigger
        self.max_pending = max_pending
        self._pending: dict[int, dict[str, Any]] = {}
        self._newest: dict[str, Any] = {}

    def add(self, kind: str, stamp_ns: int, value: Any) -> list[tuple[int, dict[str, Any]]]:
        if kind not in self.kinds:
            raise KeyError(f"unknown input kind {kind!r}; expected one of {self.kinds}")
        if not self.lockstep:
            self._newest[kind] = value
            if kind != self.trigger or any(k not in self._newest for k in self.kinds):
                return []
            return [(stamp_ns, dict(self._newest))]
        slot = self._pending.setdefault(stamp_ns, {})
        slot[kind] = value
        if len(slot) < len(self.kinds):
            if len(self._pending) > self.max_pending:  # a peer stopped sending one kind: drop the oldest
                del self._pending[min(self._pending)]
            return []
        done = [s for s in sorted(self._pending) if s <= stamp_ns and len(self._pending[s]) == len(self.kinds)]
        return [(s, self._pending.pop(s)) for s in done]

    @property
    def pending(self) -> int:
        return len(self._pending)

    def has(self, kind: str, stamp_ns: int) -> bool:
        """True if the input ``kind`` of step ``stamp_ns`` is already waiting (lockstep)."""
        slot = self._pending.get(stamp_ns)
        return slot is not None and kind in slot


@dataclass
class ControlDecisions:
    """Activation, hold and switch state of the controller node."""

    control_every: int
    current: str
    known: tuple[str, ...] = ("lqr", "mrac", "mrafc")
    active: bool = False
    armed: bool = False
    has_output: bool = False
    pending_switch: str | None = None
    history: list[tuple[int, str]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.control_every < 1:
            raise ValueError(f"control_every must be >= 1, got {self.control_every}")
        if self.current not in self.known:
            raise ValueError(f"unknown controller {self.current!r}; expected one of {self.known}")

    def request_switch(self, name: str) -> str | None:
        """Schedule a change of law for the next evaluation; the reason if refused, else None.

        Before the first output there is nothing to switch from: the law is simply selected (it
        starts from the reset every law got at configuration, the scenario's initial state)."""
        if name not in self.known:
            return f"must be one of {list(self.known)}, got {name!r}"
        if not self.has_output:
            self.current = name
            self.pending_switch = None
            return None
        self.pending_switch = None if name == self.current else name
        return None

    def decide(self, k: int, inputs_ok: bool) -> Decision:
        if not (self.active and self.armed):
            return Decision(Action.SKIP, reason="inactive" if not self.active else "not armed")
        if not inputs_ok:
            return Decision(Action.HOLD if self.has_output else Action.SKIP, reason="unusable input")
        if k % self.control_every == 0 or not self.has_output:
            return Decision(Action.COMPUTE, switch_to=self.pending_switch)
        return Decision(Action.HOLD, reason="between evaluations")

    def computed(self, k: int, switched_to: str | None, finite: bool) -> Action:
        """Record an evaluation; returns COMPUTE to publish it or HOLD (non-finite demand) / SKIP."""
        if switched_to is not None:
            self.current = switched_to
            self.pending_switch = None
            self.history.append((k, switched_to))
        if finite:
            self.has_output = True
            return Action.COMPUTE
        return Action.HOLD if self.has_output else Action.SKIP
