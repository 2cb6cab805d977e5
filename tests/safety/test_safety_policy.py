"""Arming state machine, fault/resume policy, output guard and command statistics (auv_control.safety), no ROS."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_control.safety.arming import ArmingStateMachine, AuthorityState
from auv_control.safety.command_stats import CommandStats
from auv_control.safety.diagnostics_report import ERROR, OK, WARN, report
from auv_control.safety.input_validation import NON_FINITE, InputProblem
from auv_control.safety.output_guard import OutputGuard
from auv_control.safety.supervisor import SafetySupervisor, Verdict
from auv_control.safety.watchdog import Watchdog
from auv_sim.vehicle import Vehicle

S = 1_000_000_000
PAPER = Vehicle.paper_auv()


def test_arming_needs_activation_and_the_estop_latches_until_disarmed() -> None:
    a = ArmingStateMachine()
    assert a.state is AuthorityState.INACTIVE
    ok, msg = a.arm(True)
    assert not ok and "not active" in msg
    a.activate()
    assert a.state is AuthorityState.DISARMED and not a.may_command
    assert a.arm(True) == (True, "armed") and a.may_command and a.arm_count == 1
    assert a.arm(True) == (True, "already armed") and a.arm_count == 1
    a.emergency_stop()
    assert a.state is AuthorityState.ESTOP and not a.may_command
    ok, msg = a.arm(True)
    assert not ok and "latched" in msg and a.state is AuthorityState.ESTOP  # arming alone does not clear it
    ok, msg = a.arm(False)
    assert ok and "cleared" in msg and a.state is AuthorityState.DISARMED
    assert a.arm(True)[0] and a.may_command
    a.deactivate()
    assert a.state is AuthorityState.INACTIVE
    a.activate()
    assert a.state is AuthorityState.DISARMED  # re-activation needs a new arm


def test_an_estop_survives_deactivation_and_auto_arm() -> None:
    a = ArmingStateMachine()
    a.activate(auto_arm=True)
    assert a.may_command and a.arm_count == 0  # autostart arms without counting as a (re)arm
    a.emergency_stop()
    a.deactivate()
    a.activate(auto_arm=True)
    assert a.state is AuthorityState.ESTOP
    assert a.emergency_stop() == "emergency stop already latched"


def _supervisor(law_ready: bool = False) -> SafetySupervisor:
    wd = Watchdog(("measured", "reference"), {"measured": S // 2, "reference": S}, max_ahead_ns=S // 10)
    return SafetySupervisor(wd, law_ready=law_ready)


def _feed(sup: SafetySupervisor, t: int, problem: InputProblem | None = None) -> None:
    sup.watchdog.observe("measured", t, problem)
    sup.watchdog.observe("reference", t, None)


def test_supervisor_silent_when_inactive_zero_until_armed_then_runs_with_one_reset() -> None:
    sup = _supervisor()
    _feed(sup, 0)
    assert sup.evaluate(0).verdict is Verdict.SILENT
    sup.activate()
    assert sup.evaluate(0).verdict is Verdict.ZERO and sup.status.state == "disarmed"
    sup.arm(True)
    d = sup.evaluate(0)
    assert d.verdict is Verdict.RUN and d.reset_law  # restart from the measured state after arming
    assert sup.evaluate(0) == sup.evaluate(0) and not sup.evaluate(0).reset_law


def test_fault_freezes_and_resume_resets_the_law_once() -> None:
    sup = _supervisor(law_ready=True)
    sup.activate(auto_arm=True)
    _feed(sup, 0)
    d = sup.evaluate(0)
    assert d.verdict is Verdict.RUN and not d.reset_law  # autostart: laws already reset to the initial state
    assert sup.take_change()
    assert sup.evaluate(S // 2).verdict is Verdict.RUN and not sup.take_change()
    d = sup.evaluate(S // 2 + 1)  # the measurement is older than its 0.5 s timeout
    assert d.verdict is Verdict.ZERO and "stale" in d.reason and sup.status.state == "fault"
    assert sup.take_change() and not sup.take_change()
    _feed(sup, S, InputProblem(NON_FINITE, "non-finite position.x"))
    d = sup.evaluate(S)
    assert d.verdict is Verdict.ZERO and "non-finite" in d.reason
    assert sup.take_change()  # another fault code: reported at once
    _feed(sup, 2 * S)
    d = sup.evaluate(2 * S)
    assert d.verdict is Verdict.RUN and d.reset_law
    assert not sup.evaluate(2 * S).reset_law
    assert sup.faults == 1  # one fault episode (stale, then invalid)


def test_estop_then_rearm_resets_and_deactivation_silences() -> None:
    sup = _supervisor(law_ready=True)
    sup.activate(auto_arm=True)
    _feed(sup, 0)
    sup.evaluate(0)
    sup.emergency_stop()
    assert sup.evaluate(0).verdict is Verdict.ZERO and sup.status.state == "emergency_stop"
    assert not sup.arm(True)[0]
    assert sup.evaluate(0).verdict is Verdict.ZERO
    sup.arm(False)
    assert sup.evaluate(0).verdict is Verdict.ZERO and sup.status.state == "disarmed"
    sup.arm(True)
    d = sup.evaluate(0)
    assert d.verdict is Verdict.RUN and d.reset_law
    sup.deactivate()
    assert sup.evaluate(0).verdict is Verdict.SILENT


@settings(max_examples=300, deadline=None)
@given(st.lists(st.sampled_from(["activate", "auto", "deactivate", "arm", "disarm", "estop", "good", "bad", "tick"]),
                max_size=60))
def test_zero_unless_active_armed_no_estop_and_valid(ops) -> None:
    """Whatever the order of commands, RUN happens only in the one permitted state, with usable inputs."""
    sup = _supervisor()
    t, last_good = 0, None
    ran_since_reset = False
    for op in ops:
        t += S // 10
        if op == "activate":
            sup.activate()
        elif op == "auto":
            sup.activate(auto_arm=True)
        elif op == "deactivate":
            sup.deactivate()
        elif op in ("arm", "disarm"):
            sup.arm(op == "arm")
        elif op == "estop":
            sup.emergency_stop()
        elif op in ("good", "bad"):
            _feed(sup, t, None if op == "good" else InputProblem(NON_FINITE, "nan"))
            last_good = t if op == "good" else None
        d = sup.evaluate(t)
        a = sup.arming
        if not a.active:
            assert d.verdict is Verdict.SILENT
        elif a.estop_latched or not a.armed or last_good is None or t - last_good > S // 2:
            assert d.verdict is Verdict.ZERO
        else:
            assert d.verdict is Verdict.RUN
        if d.verdict is Verdict.RUN:
            if d.reset_law:
                ran_since_reset = True
            assert ran_since_reset  # never law_ready here: the first run of every episode resets


def test_output_guard_keeps_in_range_values_bit_for_bit_and_replaces_bad_ones() -> None:
    v = Vehicle.paper_auv()
    g = OutputGuard(v.allocation.matrix, v.allocation.limits, "demand")
    f = np.array([1.75, -1.75, 0.3, -0.0, 1e-300, 1.2])
    tau = np.array([1e4, -3.0, 0.0, 0.1, 0.2, 0.3])  # a demand far beyond reach passes unchanged ("demand")
    out = g.guard(f, tau)
    assert out.event == "" and not out.zero
    assert out.thrusts.tobytes() == f.tobytes() and out.wrench.tobytes() == tau.tobytes()
    out = g.guard([2.0, -9.0, 0, 0, 0, 0], tau)
    assert out.thrusts.tolist() == [1.75, -1.75, 0, 0, 0, 0] and "clipped" in out.event
    for bad in (math.nan, math.inf):
        out = g.guard([0, 0, bad, 0, 0, 0], tau)
        assert out.zero and out.thrusts.tolist() == [0.0] * 6 and out.wrench.tolist() == [0.0] * 6
    assert g.guard(f, [0, 0, math.nan, 0, 0, 0]).zero
    assert g.guard(f[:5], tau).zero and g.guard("abc", tau).zero
    # the paper AUV's reach: surge from the two 1.75 N main thrusters along x (MODEL.md section 2)
    assert g.wrench_bound[0] == pytest.approx(3.5)
    achieved = OutputGuard(v.allocation.matrix, v.allocation.limits, "achieved").guard(f, tau)
    assert np.allclose(achieved.wrench, v.allocation.matrix @ f) and abs(achieved.wrench[0]) <= 3.5
    assert g.saturated(f) and not g.saturated(np.zeros(6))
    with pytest.raises(ValueError):
        OutputGuard(v.allocation.matrix, v.allocation.limits, "raw")


@settings(max_examples=2_000, deadline=None)
@given(st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=6, max_size=6),
       st.lists(st.floats(allow_nan=True, allow_infinity=True), min_size=6, max_size=6),
       st.sampled_from(["demand", "achieved"]))
def test_every_guarded_value_is_finite_and_within_the_limits(f, tau, mode) -> None:
    v = PAPER
    out = OutputGuard(v.allocation.matrix, v.allocation.limits, mode).guard(f, tau)
    assert np.all(np.isfinite(out.thrusts)) and np.all(np.abs(out.thrusts) <= 1.75)
    assert np.all(np.isfinite(out.wrench))
    if mode == "achieved":
        assert np.all(np.abs(out.wrench) <= np.abs(v.allocation.matrix) @ v.allocation.limits)


def test_command_stats_and_report_levels() -> None:
    stats = CommandStats(0.0)
    for i in range(20):
        stats.record(saturated=i < 15, zero=False)
    for _ in range(5):
        stats.record(saturated=False, zero=True)
    w = stats.window(2.0)
    assert (w.commands, w.law_commands, w.zero_commands) == (25, 20, 5)
    assert w.rate_hz == 12.5 and w.saturation_fraction == 0.75
    assert stats.window(3.0).commands == 0 and stats.total_commands == 25
    sup = _supervisor()
    level, msg, values = report(sup.status, "mrafc", w)
    assert level == OK and values["state"] == "inactive" and values["controller"] == "mrafc"
    sup.activate(auto_arm=True)
    _feed(sup, 0)
    sup.evaluate(0)
    level, msg, values = report(sup.status, "mrafc", w)
    assert level == WARN and "75%" in msg and values["saturation_fraction"] == "0.7500"
    assert values["loop_rate_hz"] == "12.500"
    sup.evaluate(10 * S)
    level, msg, values = report(sup.status, "lqr", w)
    assert level == ERROR and "stale" in msg and values["fault_code"] == "stale"
    sup.emergency_stop()
    sup.evaluate(10 * S)
    assert report(sup.status, "lqr", w)[0] == ERROR
