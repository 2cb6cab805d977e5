"""The controller's command authority: lifecycle-active, armed, emergency stop (issue 6).

States (``state``): INACTIVE (lifecycle not active: nothing is published), DISARMED (active, zero
thrust), ARMED (active, the law may command), ESTOP (emergency stop latched: zero thrust). Rules:
  * arming needs the lifecycle state active and no latched emergency stop;
  * the emergency stop is accepted in any state and stays latched until the node is disarmed
    (which clears it) and armed again;
  * deactivation disarms (a re-activated node must be armed again) but keeps a latched e-stop;
  * ``auto_arm`` (suite runs, ``autostart: true``) arms at activation.
Each successful arm increments ``arm_count`` so the supervisor restarts the law from the measured
state. Pure.
"""
from __future__ import annotations

from enum import Enum


class AuthorityState(Enum):
    INACTIVE = "inactive"
    DISARMED = "disarmed"
    ARMED = "armed"
    ESTOP = "emergency_stop"


class ArmingStateMachine:
    """Lifecycle activity, arming and the latched emergency stop."""

    def __init__(self) -> None:
        self.active = False
        self.armed = False
        self.estop_latched = False
        self.arm_count = 0
        self.estop_count = 0

    @property
    def state(self) -> AuthorityState:
        if not self.active:
            return AuthorityState.INACTIVE
        if self.estop_latched:
            return AuthorityState.ESTOP
        return AuthorityState.ARMED if self.armed else AuthorityState.DISARMED

    @property
    def may_command(self) -> bool:
        """True only when active, armed and not emergency-stopped."""
        return self.state is AuthorityState.ARMED

    def activate(self, auto_arm: bool = False) -> None:
        self.active = True
        if auto_arm and not self.estop_latched:
            self.armed = True

    def deactivate(self) -> None:
        self.active = False
        self.armed = False

    def arm(self, on: bool) -> tuple[bool, str]:
        """std_srvs/SetBool semantics: (success, message)."""
        if not on:
            cleared = self.estop_latched
            was = self.armed
            self.armed = False
            self.estop_latched = False
            if cleared:
                return True, "disarmed; emergency stop cleared (arm again to command)"
            return True, "disarmed" if was else "already disarmed"
        if not self.active:
            return False, "refused: the lifecycle state is not active (configure and activate first)"
        if self.estop_latched:
            return False, "refused: emergency stop latched; disarm (data: false) first, then arm"
        if self.armed:
            return True, "already armed"
        self.armed = True
        self.arm_count += 1
        return True, "armed"

    def emergency_stop(self) -> str:
        """Latch the emergency stop (std_srvs/Trigger); always succeeds."""
        first = not self.estop_latched
        self.estop_latched = True
        self.armed = False
        self.estop_count += 1
        return "emergency stop latched: zero thrust until disarmed and armed again" if first else \
            "emergency stop already latched"
