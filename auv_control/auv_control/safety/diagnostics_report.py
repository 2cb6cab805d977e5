"""Level, message and key values of the controller's DiagnosticStatus (diagnostic_msgs convention).

Levels: OK while running, disarmed (standby) or inactive; ERROR while a fault (watchdog: missing,
invalid, stale or future input) or the emergency stop forces zero thrust; WARN while running with
the guard having intervened or more than ``saturation_warning`` of the commands saturated. The
key values are strings (DiagnosticStatus.values); the node adds its own counters. Pure.
"""
from __future__ import annotations

from typing import Any, Mapping

from .command_stats import WindowStats
from .supervisor import SafetyStatus

OK, WARN, ERROR = 0, 1, 2

_MESSAGES = {
    "inactive": "inactive (lifecycle): publishing nothing",
    "disarmed": "active, not armed: zero thrust (call ~/arm)",
    "armed": "armed: waiting for the first control evaluation",
    "emergency_stop": "EMERGENCY STOP latched: zero thrust (disarm, then arm to resume)",
    "running": "running",
}


def report(status: SafetyStatus, controller: str, stats: WindowStats | None, extra: Mapping[str, Any] | None = None,
           saturation_warning: float = 0.5, guard_events: int = 0,
           guard_events_in_window: int = 0) -> tuple[int, str, dict[str, str]]:
    """(level, message, values) of one diagnostics report."""
    if status.state == "fault":
        level, message = ERROR, f"watchdog: zero thrust: {status.fault_text}"
    elif status.state == "emergency_stop":
        level, message = ERROR, _MESSAGES["emergency_stop"]
    else:
        level, message = OK, _MESSAGES.get(status.state, status.state)
    if status.state == "running" and stats is not None and stats.law_commands and \
            stats.saturation_fraction > saturation_warning:
        level, message = WARN, f"running; {stats.saturation_fraction:.0%} of the commands saturated"
    if status.state == "running" and guard_events_in_window:
        level, message = WARN, f"running; the output guard corrected {guard_events_in_window} command(s)"
    values: dict[str, str] = {
        "state": status.state,
        "controller": controller,
        "fault": status.fault_text,
        "fault_code": status.fault_code,
        "loop_rate_hz": f"{stats.rate_hz:.3f}" if stats else "",
        "law_rate_hz": f"{stats.law_rate_hz:.3f}" if stats else "",
        "saturation_fraction": f"{stats.saturation_fraction:.4f}" if stats else "",
        "commands_in_window": str(stats.commands) if stats else "",
        "zero_commands_in_window": str(stats.zero_commands) if stats else "",
        "guard_events": str(guard_events),
    }
    for k, v in (extra or {}).items():
        values[str(k)] = str(v)
    return level, message, values
