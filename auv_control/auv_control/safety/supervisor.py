"""Fault and resume policy of the controller node: publish nothing, command zero thrust, or run.

Per control evaluation (a lockstep step, or a realtime control-timer tick) ``evaluate(now_ns)``:
  * INACTIVE (lifecycle) -> SILENT: nothing is published;
  * emergency stop latched, or not armed -> ZERO: zero thrust;
  * armed but the watchdog reports a fault (missing, invalid, stale, future input) -> ZERO, and
    the law is frozen: it is not evaluated, so no reference model, compensator, adaptive gain or
    integrator moves and nothing winds up;
  * armed with usable inputs -> RUN. The law restarts from the current measured state
    (``reset_law``) when it runs for the first time after an arm, a fault, an e-stop or a
    re-activation, as on a run-time switch of law: adaptive states from before the interruption
    are not trusted. ``law_ready`` (the suite's autostart, laws reset to the scenario's initial
    state at configuration) skips that reset at the very first run, so suite runs stay unchanged.
``status`` names the state for /diagnostics; ``take_change()`` is True once after it changed.
Pure: no ROS.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .arming import ArmingStateMachine, AuthorityState
from .watchdog import Watchdog


class Verdict(Enum):
    SILENT = "silent"
    ZERO = "zero"
    RUN = "run"


@dataclass(frozen=True)
class SafetyDecision:
    """What one control evaluation does; ``reset_law``: restart the law from the measured state first."""

    verdict: Verdict
    reset_law: bool = False
    reason: str = ""


@dataclass(frozen=True)
class SafetyStatus:
    """state: inactive | disarmed | emergency_stop | fault | running; the fault's kind, code and text."""

    state: str
    fault_kind: str = ""
    fault_code: str = ""
    fault_text: str = ""

    @property
    def key(self) -> tuple[str, str, str]:
        return self.state, self.fault_kind, self.fault_code


class SafetySupervisor:
    """Arming state machine + watchdog -> SafetyDecision, with the law's restart bookkeeping."""

    def __init__(self, watchdog: Watchdog, law_ready: bool = False, arming: ArmingStateMachine | None = None) -> None:
        self.watchdog = watchdog
        self.arming = arming or ArmingStateMachine()
        self.need_reset = not law_ready
        self.status = SafetyStatus("inactive")
        self._changed = True
        self._running = False
        self.faults = 0

    # ------------------------------------------------------------------ commands
    def activate(self, auto_arm: bool = False) -> None:
        self.arming.activate(auto_arm)
        self._refresh()

    def deactivate(self) -> None:
        self.arming.deactivate()
        self.need_reset = True
        self._running = False
        self._refresh()

    def arm(self, on: bool) -> tuple[bool, str]:
        before = self.arming.arm_count
        ok, message = self.arming.arm(on)
        if self.arming.arm_count != before:
            self.need_reset = True
        if not on:
            self._running = False
        self._refresh()
        return ok, message

    def emergency_stop(self) -> str:
        message = self.arming.emergency_stop()
        self.need_reset = True
        self._running = False
        self._refresh()
        return message

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, now_ns: int | None) -> SafetyDecision:
        state = self.arming.state
        if state is AuthorityState.INACTIVE:
            self._set(SafetyStatus("inactive"))
            return SafetyDecision(Verdict.SILENT, reason="lifecycle state is not active")
        if state is AuthorityState.ESTOP:
            self._set(SafetyStatus("emergency_stop"))
            return SafetyDecision(Verdict.ZERO, reason="emergency stop latched")
        if state is AuthorityState.DISARMED:
            self._set(SafetyStatus("disarmed"))
            return SafetyDecision(Verdict.ZERO, reason="not armed")
        fault = self.watchdog.fault(now_ns)
        if fault is not None:
            kind, problem = fault
            if self._running:
                self.need_reset = True
                self._running = False
            if self.status.state != "fault":
                self.faults += 1
            self._set(SafetyStatus("fault", kind, problem.code, f"{kind}: {problem.text}"))
            return SafetyDecision(Verdict.ZERO, reason=f"{kind}: {problem.text}")
        reset = self.need_reset
        self.need_reset = False
        self._running = True
        self._set(SafetyStatus("running"))
        return SafetyDecision(Verdict.RUN, reset_law=reset)

    # ------------------------------------------------------------------ status
    def take_change(self) -> bool:
        """True once after the status (state, fault kind, fault code) changed."""
        changed, self._changed = self._changed, False
        return changed

    def _set(self, status: SafetyStatus) -> None:
        if status.key != self.status.key:
            self._changed = True
        self.status = status

    def _refresh(self) -> None:
        """Status right after a command (the next evaluation refines a 'running' one with the watchdog)."""
        state = self.arming.state
        if state is AuthorityState.ARMED:
            if self.status.state not in ("running", "fault"):
                self._set(SafetyStatus("armed"))
            return
        self._set(SafetyStatus(state.value))
