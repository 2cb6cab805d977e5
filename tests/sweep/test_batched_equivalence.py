"""The vectorised ensemble gives each seed the numbers of the scalar closed loop (experiment.simulate:
auv_sim Plant, auv_control controllers, closed_loop.run_closed_loop): plant steps, memberships, noise,
and whole runs for every controller in both profiles, both noise modes, gaussian noise with dropouts,
held thrusts (control_period > dt) and runs that stop at different steps."""
from __future__ import annotations

import dataclasses

import math
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest

from auv_control.memberships import normalized_yaw_memberships
from auv_sim.plant import Plant
from auv_sim.vehicle import Vehicle
from auv_eval.experiment.runner import run_metrics, simulate
from auv_eval.experiment.scenario import Overrides, resolve_scenario
from auv_control.batched import normalized_memberships
from auv_eval.sweeps.batched_loop import batched_metrics, run_batched_loop, seed_metrics, seed_run_metrics
from auv_sim.batched_plant import BatchedPlant
from auv_eval.sweeps.scenario_edits import with_seed

TOL = 1e-9  # the brief's tolerance; the ensemble is in fact bit-identical (checked separately)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_batched_plant_steps_equal_plant_step(integrator: str) -> None:
    v = Vehicle.paper_auv()
    rng = np.random.default_rng(4)
    x = rng.standard_normal((40, 12)) * [3, 3, 3, 0.5, 0.5, 3, 1, 1, 1, 0.5, 0.5, 0.5]
    f = rng.uniform(-3, 3, (40, 6))  # beyond the 1.75 N limits: the plant clips
    ext = rng.standard_normal(6)
    att = rng.standard_normal((40, 3)) * 0.3
    plant, batched = Plant(v, integrator), BatchedPlant(v, integrator)
    assert batched.source == v._state_derivative.__source__  # the model auv_sim runs
    for a in (None, att):
        got = batched.step(x, f, 0.005, ext, a)
        want = np.array([plant.step(x[i], f[i], 0.005, tau_ext=ext, attitude_for_model=None if a is None else a[i])
                         for i in range(40)])
        assert np.array_equal(got, want)


def test_batched_plant_flags_a_non_finite_step_as_a_nan_row() -> None:
    batched = BatchedPlant(Vehicle.paper_auv(), "euler")
    x = np.zeros((3, 12))
    x[1, 6] = 1e300  # u = 1e300: quadratic damping overflows
    out = batched.step(x, np.zeros((3, 6)), 0.005)
    assert np.all(np.isnan(out[1])) and np.all(np.isfinite(out[[0, 2]]))


def _around_degrees(d: float, ulps: int = 4) -> list[float]:
    """Yaws (rad) within ``ulps`` floating-point steps of d degrees: among them any whose
    psi * 180/pi lands exactly on d, where the triangles switch branch."""
    out = [d * math.pi / 180.0]
    up = down = out[0]
    for _ in range(ulps):
        up, down = np.nextafter(up, np.inf), np.nextafter(down, -np.inf)
        out += [float(up), float(down)]
    return out


def test_memberships_equal_the_scalar_ones_on_a_dense_grid_and_at_the_breakpoints() -> None:
    breaks = [-400, -360, -180, -179, -91, -90, -89, -1, 0, 1, 89, 90, 91, 179, 180, 360, 400]
    psi = [q for b in breaks for q in _around_degrees(float(b))]
    assert any(q * (180.0 / math.pi) == 90.0 for q in psi)  # a yaw exactly on a breakpoint is included
    psi += list(np.linspace(-7.0, 7.0, 20001))
    psi_a = np.array(psi)
    want = np.array([normalized_yaw_memberships(p) for p in psi_a])
    assert np.array_equal(normalized_memberships(psi_a), want)


def _compare(scenario: Any, controller: str, seeds: list[int]) -> dict[str, Any]:
    """Batched logs of ``seeds`` vs the scalar simulate of each seed's scenario; returns facts."""
    run, parts = run_batched_loop(scenario, controller, seeds, keep_logs=True)
    assert run.logs is not None
    facts: dict[str, Any] = {"exact": True, "max_diff": 0.0, "stops": [], "metrics": []}
    for i, s in enumerate(seeds):
        sc = with_seed(scenario, s)
        res, p = simulate(sc, controller)
        got = run.logs.result(i, sc.noise.mode)
        # The metrics accumulated during the batched run are run_metrics' of the scalar run, exactly.
        facts["metrics"].append(seed_metrics(sc, controller, parts, run, i))
        assert facts["metrics"][-1] == seed_run_metrics(sc, controller, res, p)
        assert len(got.t) == len(res.t), (controller, s)
        assert got.diverged_at == res.diverged_at
        facts["stops"].append(res.diverged_at)
        x_ref = res.internals.get("x_ref", np.zeros((0, 12)))  # a run stopped at step 0 logs no internals
        for a, b in ((got.x_true, res.x_true), (got.thrusts, res.thrusts), (got.internals["x_ref"], x_ref)):
            if a.size:
                # A run's last logged command may be NaN (T^-1 tau_c overflowing): the same in both.
                assert np.array_equal(np.isnan(a), np.isnan(b))
                d = float(np.nanmax(np.abs(a - b))) if np.isfinite(b).any() else 0.0
                facts["max_diff"] = max(facts["max_diff"], d)
                facts["exact"] &= bool(np.array_equal(a, b, equal_nan=True))
                assert d <= TOL * max(1.0, float(np.nanmax(np.abs(b)))), (controller, s, d)
    return facts


def _authors_laws(sc: Any) -> Any:
    """``sc`` with every law's ``design: paper`` (the laws the ensemble batches), other options kept."""
    choice = sc.controller
    for name in ("lqr", "mrac", "mrafc"):
        choice = choice.with_options(name, design="paper")
    return dataclasses.replace(sc, controller=choice)


@pytest.mark.parametrize("controller", ["lqr", "mrac", "mrafc"])
@pytest.mark.parametrize("scenario,profile", [("paper_noise", "paper"), ("paper_noise_authors", "default")])
def test_batched_runs_equal_scalar_runs_per_seed(controller: str, scenario: str, profile: str) -> None:
    # The default profile's numerics (RK4, LMI gains, guidance heading, feed-forward) with the
    # authors' laws (the profile's own tracking laws: below).
    sc = _authors_laws(resolve_scenario(scenario, profile, Overrides(duration=2.0, controller=controller)))
    facts = _compare(sc, controller, [0, 3, 11])
    assert facts["exact"], facts  # the per-run arithmetic is the scalar code's: bit for bit


@pytest.mark.parametrize("controller", ["lqr", "mrac", "mrafc"])
def test_batched_runs_equal_scalar_runs_on_an_eight_thruster_vehicle(controller: str) -> None:
    # the authors' laws on the BlueROV2 Heavy (not a design for it: it only has to batch exactly)
    sc = _authors_laws(resolve_scenario("rov_spiral", "default", Overrides(duration=1.0, controller=controller)))
    run, _ = run_batched_loop(sc, controller, [0, 2], keep_logs=True)
    assert run.logs is not None and run.logs.thrusts.shape[2] == 8
    assert _compare(sc, controller, [0, 2])["exact"]


def _unequal_limits(sc: Any, factors: tuple[float, ...]) -> Any:
    """``sc`` on its vehicle with thruster i's limit scaled by factors[i]."""
    th = tuple(dataclasses.replace(t, limit=t.limit * f) for t, f in zip(sc.vehicle.thrusters, factors))
    return dataclasses.replace(sc, vehicle=dataclasses.replace(sc.vehicle, thrusters=th))


@pytest.mark.parametrize("controller", ["lqr", "mrac", "mrafc"])
@pytest.mark.parametrize("scenario", ["paper_noise", "paper_noise_1p0"])
def test_tracking_laws_behind_the_estimator_equal_scalar_runs_per_seed(controller: str, scenario: str) -> None:
    # The default profile as it is: design tracking, the EKF between the noise and the law (at k = 1.0
    # samples are gated and the attitude triple flips); saturated at the start, free after ~4 s.
    sc = resolve_scenario(scenario, "default", Overrides(duration=6.0, controller=controller))
    assert sc.controller.config_of(controller).design == "tracking" and sc.estimator.enabled
    facts = _compare(sc, controller, [0, 3, 5])
    assert facts["exact"], facts
    gated = [m["estimator"]["pose_gated"] for m in facts["metrics"]]
    assert (max(gated) > 0) == (scenario == "paper_noise_1p0"), gated
    assert facts["metrics"][0]["rms"] != facts["metrics"][1]["rms"]  # the seeds differ: runs, not copies


@pytest.mark.parametrize("estimator_integrator", ["rk4", "euler"])
def test_the_estimator_behind_a_disturbance_in_one_or_two_plant_calls(
        estimator_integrator: str, scenario_variant: Callable[..., Path], monkeypatch: pytest.MonkeyPatch) -> None:
    # The ensemble steps the vehicles and the filters' means in one BatchedPlant call when the filter's
    # model and step are the plant's (rk4 here), the external wrench on the vehicles' rows only; a
    # filter on another integrator gets its own call.
    def edit(raw: dict[str, Any]) -> None:
        raw["disturbance"] = [{"kind": "wave_pulse", "amplitude": 0.8, "t_on": 0.3, "t_off": 1.2}]
        raw["estimator"] = {"enabled": True, "integrator": estimator_integrator}

    calls: list[int] = []
    step = BatchedPlant.step
    monkeypatch.setattr(BatchedPlant, "step", lambda self, x, *a, **k: calls.append(len(x)) or step(self, x, *a, **k))
    sc = resolve_scenario(str(scenario_variant("paper_noise", edit)), "default",
                          Overrides(duration=1.5, controller="mrafc"))
    assert sc.estimator.enabled and sc.simulation.integrator == "rk4"
    run, _ = run_batched_loop(sc, "mrafc", [0, 3], keep_logs=True)
    assert set(calls) == ({4} if estimator_integrator == "rk4" else {2})
    calls.clear()
    assert _compare(sc, "mrafc", [0, 3])["exact"]


@pytest.mark.parametrize("controller", ["lqr", "mrac", "mrafc"])
@pytest.mark.parametrize("scenario", ["paper_noise", "rov_spiral"])
def test_tracking_laws_on_unequal_saturating_thrusters_with_adaptation_acting(
        controller: str, scenario: str, monkeypatch: pytest.MonkeyPatch) -> None:
    # Unequal limits: the allocator clips (paper AUV, square T) or redistributes (8 thrusters). A small
    # adaptive share puts MRAC's Theta on its projection rim (clip_columns acts); MRAFC adapts 1e4 x
    # faster and its exact ||L_j - I|| check runs at every step instead of from the bound 0.5 on.
    import auv_control.tracking.batched as tb
    from auv_control.tracking.design import RobustAdaptation

    from auv_control.tracking.mrac import clip_columns

    clips, saturated = [], []
    monkeypatch.setattr(tb, "clip_columns", lambda *a: clips.append(1) or clip_columns(*a))
    allocate = tb.BatchedTracking.allocate
    monkeypatch.setattr(tb.BatchedTracking, "allocate",
                        lambda self, tau: (lambda out: saturated.append(out[1].copy()) or out)(allocate(self, tau)))
    monkeypatch.setattr(tb.BatchedTrackingMrafc, "EXACT_CHECK_FROM", 0.0)
    sc = resolve_scenario(scenario, "default", Overrides(duration=10.0, controller=controller))
    sc = _unequal_limits(sc, (1.0, 1.4, 1.1, 1.7, 1.2, 1.15) if scenario == "paper_noise" else
                         (0.5, 0.15, 0.3, 0.2, 0.5, 0.12, 0.3, 0.2))  # BlueROV2 Heavy: 40 N each
    if controller == "mrac":
        sc = dataclasses.replace(sc, controller=sc.controller.with_options(
            "mrac", adaptation=RobustAdaptation(rate=50.0, adaptive_share=0.01)))
    if controller == "mrafc":
        sc = dataclasses.replace(sc, controller=sc.controller.with_options("mrafc", adaptation_gain=1e4))
    facts = _compare(sc, controller, [0, 3])
    assert facts["exact"], facts
    assert 0.0 < np.mean(saturated) < 0.5  # a limit binds at some steps (thrusters at it or redistributed)
    assert (len(clips) > 0) == (controller == "mrac")


def test_gaussian_noise_with_dropouts_and_held_thrusts(scenario_variant: Callable[..., Path]) -> None:
    def edit(raw: dict[str, Any]) -> None:
        raw["noise"] = {"kind": "gaussian", "mode": "sensor", "position_std": [0.05, 0.05, 0.02],
                        "attitude_std": 0.01, "linear_velocity_std": 0.02, "angular_velocity_std": 0.01,
                        "dropout_probability": 0.2}
        # no profile below (the profiles set control_period = dt): the file gives every simulation field
        raw["simulation"].update(integrator="euler", dt=0.005, duration=125.0)
        raw["simulation"]["control_period"] = 0.02  # controller every 4th step, thrusts held between
        raw["disturbance"] = [{"kind": "wave_pulse", "amplitude": 0.8, "t_on": 0.5, "t_off": 1.5}]

    path = scenario_variant("paper_noise", edit)
    for controller in ("lqr", "mrac", "mrafc"):
        sc = resolve_scenario(str(path), None, Overrides(duration=2.0, controller=controller))
        assert sc.simulation.control_every == 4
        assert _compare(sc, controller, [1, 2, 5])["exact"]


def test_runs_stopping_at_different_steps(scenario_variant: Callable[..., Path]) -> None:
    # An MRAC whose adaptation overflows on large noise: the demand becomes infinite at a step that
    # depends on the noise draws, so the seeds stop at different steps (one of them at step 0).
    def edit(raw: dict[str, Any]) -> None:
        raw["controller"]["mrac"] = {"gamma_e": 1e306}
        raw["noise"]["gain"] = 3.0

    path = scenario_variant("paper_noise", edit)
    sc = resolve_scenario(str(path), "paper", Overrides(duration=0.5, controller="mrac"))
    facts = _compare(sc, "mrac", [0, 1, 2, 3])
    assert facts["exact"]
    stops = facts["stops"]
    assert all(s is not None for s in stops) and len(set(stops)) > 1 and 0 in stops
    metrics = batched_metrics(sc, "mrac", [0, 1, 2, 3])
    for s, m in zip([0, 1, 2, 3], metrics):
        assert m["diverged"] and m["seed"] == s
        if m["samples"] > 0:
            res, parts = simulate(with_seed(sc, s), "mrac")
            assert m == run_metrics(with_seed(sc, s), "mrac", res, parts)
        else:
            assert m["rms"]["x"] is None and m["divergence_time"] == 0.0


def test_batch_composition_does_not_change_a_seed() -> None:
    sc = resolve_scenario("paper_noise", "paper", Overrides(duration=1.0, controller="mrafc"))
    alone = batched_metrics(sc, "mrafc", [4, 9])
    among = batched_metrics(sc, "mrafc", [0, 9, 2, 4, 7])
    assert alone[0] == among[3] and alone[1] == among[1]


def test_streaming_metrics_equal_compute_metrics_on_stored_samples() -> None:
    from auv_eval.metrics import compute_metrics
    from auv_eval.sweeps.streaming_metrics import StreamingMetrics

    rng = np.random.default_rng(9)
    n, b = 3001, 4
    t = np.arange(n) * 0.005
    x = rng.standard_normal((n, b, 12)).cumsum(axis=0) * 0.05
    x[:, :, 5] += np.linspace(0, 9, n)[:, None]  # yaw errors through +-pi: wrapping matters
    x_ref = rng.standard_normal((n, b, 12)) * 0.1
    guidance = rng.standard_normal((n, 6))
    limits = np.full(6, 1.75)
    thrusts = np.clip(rng.standard_normal((n, b, 6)) * 1.5, -1.75, 1.75)
    for threshold in (0.8, 1e6):  # the position test fires at different samples per run / never
        sums = StreamingMetrics(b, limits, threshold)
        stops = [n, 1200, n, 1]
        for k in range(n):
            sums.add(k, x[k], x_ref[k], guidance[k], thrusts[k], np.array([k < s for s in stops]))
        for i, m in enumerate(stops):
            want = compute_metrics(t[:m], x[:m, i], x_ref[:m, i, :6], thrusts[:m, i], limits, threshold,
                                   guidance_eta_ref=guidance[:m])
            assert sums.result(i, m, t) == want
