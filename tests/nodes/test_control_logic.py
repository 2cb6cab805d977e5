"""The controller node's pure decisions (auv_control.nodes.control_logic) and angle continuity, no ROS."""
from __future__ import annotations

import math

import pytest

from auv_control.nodes.control_logic import Action, ControlDecisions, StepAssembler
from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity


def _armed(every: int = 1, current: str = "lqr") -> ControlDecisions:
    d = ControlDecisions(control_every=every, current=current)
    d.active = d.armed = True
    return d


def test_nothing_is_published_unless_active_and_armed() -> None:
    d = ControlDecisions(control_every=1, current="mrafc")
    assert d.decide(0, True).action is Action.SKIP
    d.active = True
    assert d.decide(0, True).action is Action.SKIP  # active but not armed
    d.armed = True
    assert d.decide(0, True).action is Action.COMPUTE


def test_held_between_evaluations_with_a_slower_controller() -> None:
    d = _armed(every=4)
    actions = []
    for k in range(9):
        decision = d.decide(k, True)
        actions.append(decision.action)
        if decision.action is Action.COMPUTE:
            d.computed(k, decision.switch_to, True)
    assert actions == [Action.COMPUTE, Action.HOLD, Action.HOLD, Action.HOLD, Action.COMPUTE,
                       Action.HOLD, Action.HOLD, Action.HOLD, Action.COMPUTE]


def test_first_step_computes_even_off_the_control_grid() -> None:
    d = _armed(every=4)
    assert d.decide(3, True).action is Action.COMPUTE  # nothing to hold yet


def test_unusable_input_holds_or_skips() -> None:
    d = _armed()
    assert d.decide(0, False).action is Action.SKIP  # nothing to hold
    d.computed(1, None, True)
    assert d.decide(2, False).action is Action.HOLD


def test_switch_takes_effect_at_the_next_evaluation_only() -> None:
    d = _armed(every=2, current="lqr")
    d.computed(0, None, True)
    assert d.request_switch("mrafc") is None
    assert d.decide(1, True).action is Action.HOLD  # between evaluations: no switch yet
    decision = d.decide(2, True)
    assert decision.action is Action.COMPUTE and decision.switch_to == "mrafc"
    d.computed(2, decision.switch_to, True)
    assert d.current == "mrafc" and d.pending_switch is None and d.history == [(2, "mrafc")]
    assert d.decide(4, True).switch_to is None


def test_switch_before_any_output_just_selects_the_law() -> None:
    d = _armed(current="lqr")
    assert d.request_switch("mrac") is None
    assert d.current == "mrac" and d.pending_switch is None
    assert d.decide(0, True).switch_to is None


def test_switch_requests_are_validated_and_cancellable() -> None:
    d = _armed(current="lqr")
    d.computed(0, None, True)
    assert "must be one of" in d.request_switch("pid")
    d.request_switch("mrafc")
    d.request_switch("lqr")  # back to the running law: nothing pending
    assert d.pending_switch is None


def test_non_finite_demand_is_not_sent() -> None:
    d = _armed()
    assert d.computed(0, None, False) is Action.SKIP
    assert d.computed(1, None, True) is Action.COMPUTE
    assert d.computed(2, None, False) is Action.HOLD


def test_invalid_construction() -> None:
    with pytest.raises(ValueError):
        ControlDecisions(control_every=0, current="lqr")
    with pytest.raises(ValueError):
        ControlDecisions(control_every=1, current="pid")


def test_assembler_pairs_inputs_by_stamp_in_order() -> None:
    a = StepAssembler(("measured", "reference"))
    assert a.add("reference", 10, "r10") == []
    assert a.add("reference", 20, "r20") == []  # the reference may run ahead
    assert a.add("measured", 10, "m10") == [(10, {"reference": "r10", "measured": "m10"})]
    assert a.add("measured", 20, "m20") == [(20, {"reference": "r20", "measured": "m20"})]
    assert a.pending == 0
    with pytest.raises(KeyError):
        a.add("true", 30, "x")


def test_assembler_realtime_uses_the_newest_reference() -> None:
    a = StepAssembler(("measured", "reference"), lockstep=False, trigger="measured")
    assert a.add("measured", 5, "m5") == []  # no reference yet
    assert a.add("reference", 3, "r3") == []
    assert a.add("reference", 4, "r4") == []
    assert a.add("measured", 6, "m6") == [(6, {"measured": "m6", "reference": "r4"})]


def test_angle_continuity_restores_turns_and_keeps_unwrapped_bits() -> None:
    c = AngleContinuity([0.0, 0.0, math.pi])
    wrapped_path = []
    true_psi = [math.pi + 0.01 * i for i in range(1, 700)]  # past 3 pi: more than one wrap
    for psi in true_psi:
        wrapped = math.atan2(math.sin(psi), math.cos(psi))
        wrapped_path.append(c.apply([0, 0, 0, 0.1, -0.2, wrapped])[5])
    assert max(abs(a - b) for a, b in zip(wrapped_path, true_psi)) < 1e-12
    c2 = AngleContinuity([0.0, 0.0, 0.0])
    x = [0, 0, 0, 0.123456789, -0.5, 1.0000000000000002]
    assert c2.apply(list(x)) == x  # no wrap: the decoded values are kept bit for bit
    with pytest.raises(ValueError):
        AngleContinuity([0.0, math.nan, 0.0])
