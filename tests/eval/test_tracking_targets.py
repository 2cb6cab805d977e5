"""Issue 11's targets for the `default` profile's tracking laws, on full 125 s runs of the in-process
runner (the same core as the node graph): paper_ideal, paper_disturbance and the paper's unstable
wave amplitude 1.2, plus a model mismatch where the adaptive laws' gains must visibly move.

The bounds are the issue's targets (not fitted to our numbers); docs/controllers.md has the
measured table.
"""
from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from auv_eval.experiment.runner import build_parts, run_metrics, simulate, tracked_eta_reference
from auv_eval.experiment.scenario import Overrides, resolve_scenario
from auv_sim import Plant, Vehicle

LAWS = ("lqr", "mrac", "mrafc")
POSITION = ("x", "y", "z")
ATTITUDE = ("phi", "theta", "psi")


def _run(scenario: str, law: str, duration: float | None = None) -> tuple[dict[str, Any], Any]:
    sc = resolve_scenario(scenario, "default", Overrides(controller=law, duration=duration))
    assert sc.controller.config_of(law).design == "tracking"
    result, parts = simulate(sc, law)
    return run_metrics(sc, law, result, parts), result


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_paper_ideal_tracks_within_the_targets(law: str) -> None:
    m, _ = _run("paper_ideal", law)
    assert not m["diverged"]
    for axis in POSITION:
        assert m["rms"][axis] <= 0.025, (law, axis, m["rms"])
    for axis in ATTITUDE:
        assert m["rms"][axis] <= 0.01, (law, axis, m["rms"])
    assert m["saturation_fraction"] <= 0.10, (law, m["saturation_fraction"])


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_paper_disturbance_position_within_the_target(law: str) -> None:
    m, _ = _run("paper_disturbance", law)
    for axis in POSITION:
        assert m["rms"][axis] <= 0.03, (law, axis, m["rms"])


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_wave_amplitude_1p2_is_survived_and_recovered(law: str) -> None:
    """The pulse (11.2 < t < 20.2 s) that makes the paper's MRAFC lose the path: RMS <= 0.15 m,
    max <= 0.5 m, and the error back under 0.05 m within 30 s of the pulse's end, for good."""
    m, result = _run("paper_disturbance_1p2", law)
    for axis in POSITION:
        assert m["rms"][axis] <= 0.15, (law, axis, m["rms"])
        assert m["max_abs"][axis] <= 0.5, (law, axis, m["max_abs"])
    t = np.asarray(result.t)
    err = np.linalg.norm(np.asarray(result.x_true)[:, :3] - tracked_eta_reference(result)[:, :3], axis=1)
    assert err[(t > 11.2) & (t < 20.2)].max() > 0.05  # the pulse does push the vehicle off
    assert err[t >= 50.2].max() < 0.05, (law, err[t >= 50.2].max())


@pytest.mark.slow
@pytest.mark.parametrize("law", LAWS)
def test_the_eight_thruster_rov_tracks_its_spiral(law: str) -> None:
    """BlueROV2 Heavy (8 thrusters, pseudo-inverse allocation) on one 2.5 m turn in 60 s."""
    m, result = _run("rov_spiral", law)
    assert np.asarray(result.thrusts).shape[1] == 8
    assert not m["diverged"]
    for axis in POSITION:
        assert m["rms"][axis] <= 0.025, (law, axis, m["rms"])


def _mismatched_run(law: str, config: dict[str, Any]) -> tuple[dict[str, Any], Any]:
    """60 s of paper_ideal on a plant 25 % heavier with 1.5x the damping of the controller's model."""
    sc = resolve_scenario("paper_ideal", "default", Overrides(controller=law, duration=60.0))
    sc = dataclasses.replace(sc, controller=sc.controller.with_options(law, **config))
    parts = build_parts(sc, law)
    p = parts.vehicle.params
    quad = p.damping.quadratic
    heavier = dataclasses.replace(p, mass=1.25 * p.mass, damping=dataclasses.replace(p.damping, quadratic=dataclasses.replace(
        quad, **{k: 1.5 * v for k, v in dataclasses.asdict(quad).items()})))
    parts.plant = Plant(Vehicle(heavier), sc.simulation.integrator)
    result, parts = simulate(sc, law, parts=parts)
    return run_metrics(sc, law, result, parts), result


@pytest.mark.slow
def test_mrafc_adaptation_acts_on_a_mismatched_plant() -> None:
    on, run_on = _mismatched_run("mrafc", {})
    off, run_off = _mismatched_run("mrafc", {"adaptation_gain": 0.0})
    moved = np.asarray(run_on.internals["K_dev_norm"]).max(axis=0)
    # ||K_j - K*|| of the rules the vehicle headed through; the authors' P leaves it ~1e-8 (inert).
    # Since the MRAFC has integral action the integral takes out the constant part of this mismatch
    # and the gains move less (0.47 here, 2.2 before): > 0.1 still separates acting from inert.
    assert moved.max() > 0.1, moved
    np.testing.assert_array_equal(np.asarray(run_off.internals["K_dev_norm"]), 0.0)
    assert np.sum([on["rms"][a] for a in POSITION]) < np.sum([off["rms"][a] for a in POSITION])


@pytest.mark.slow
def test_mrac_adaptation_acts_and_stays_bounded_on_a_mismatched_plant() -> None:
    on, run_on = _mismatched_run("mrac", {})
    theta = np.asarray(run_on.internals["Theta_norm"]).ravel()
    assert theta.max() > 0.3
    sc = resolve_scenario("paper_ideal", "default", Overrides(controller="mrac"))
    law = build_parts(sc, "mrac").controller
    assert theta.max() <= np.linalg.norm(law.theta_bound) * (1 + 1e-12)  # projection: each column in its ball
    assert not on["diverged"]
