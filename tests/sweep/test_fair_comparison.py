"""The fair-comparison machinery of the sweeps (issue 12 item 4): a parameter axis (any scenario field
by dotted path, e.g. the plant mismatch level), the adaptation switch of the MRAC and MRAFC, and
definitions listing several scenarios."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

import pytest

from auv_msgs_py.config_loading import ConfigError, build_dataclass


def _spec(**fields: Any):
    from auv_eval.sweeps.definition import SweepSpec

    return build_dataclass(SweepSpec, fields)


def test_a_parameter_axis_on_the_noise_gain_is_the_noise_level_axis() -> None:
    """noise.gain = 0 + 1 s on the parameter axis gives the noise-level sweep's numbers, run for run."""
    from auv_eval.sweeps.runner import run_sweep

    common = dict(scenario="paper_noise", profile="paper", controllers=["mrafc"], seeds=2, duration=1.0)
    by_noise = run_sweep(_spec(**common, noise_levels=[0.15, 0.5]), jobs=1, progress=False)
    by_param = run_sweep(_spec(**common, parameter={"name": "gain", "levels": [0.5, 0.15],
                                                    "fields": {"noise.gain": [0.0, 1.0]}}), jobs=1, progress=False)
    assert [r["metrics"] for r in by_noise.runs] == [r["metrics"] for r in by_param.runs]
    assert [c["parameter_level"] for c in by_param.cells] == [0.15, 0.5]
    assert by_noise.cells[0]["metrics"]["position_rms"]["mean"] < by_noise.cells[1]["metrics"]["position_rms"]["mean"]
    lim = by_param.limits[0]
    assert lim["axis"] == "parameter_level" and lim["levels"] == [0.15, 0.5]


def test_parameter_fields_are_validated_by_the_scenario() -> None:
    from auv_eval.sweeps.definition import GridPoint, point_scenario

    spec = _spec(scenario="paper_ideal", parameter={"name": "m", "levels": [1.0], "fields": {"no_section.x": [0, 1]}})
    with pytest.raises(ConfigError, match="no_section"):
        point_scenario(spec, GridPoint(parameter_level=1.0), "lqr", 0)
    with pytest.raises(ConfigError, match="parameter.*at least one field"):
        _spec(scenario="paper_ideal", parameter={"name": "m", "levels": [1.0], "fields": {}})


def test_adaptation_off_switches_the_adaptive_laws_only() -> None:
    from auv_eval.sweeps.runner import run_sweep

    common = dict(scenario="paper_disturbance", profile="default", controllers=["lqr", "mrac", "mrafc"], seeds=1,
                  duration=12.0)
    on = run_sweep(_spec(**common), jobs=1, progress=False)
    off = run_sweep(_spec(**common, adaptation="off"), jobs=1, progress=False)
    rms = {(o, r["controller"]): r["metrics"]["rms"] for o, res in (("on", on), ("off", off)) for r in res.runs}
    assert rms["on", "lqr"] == rms["off", "lqr"]
    assert rms["on", "mrac"] != rms["off", "mrac"] and rms["on", "mrafc"] != rms["off", "mrafc"]
    # adaptation off: the tracking MRAC is its LQR baseline (Theta stays 0)
    assert rms["off", "mrac"] == rms["on", "lqr"]


def test_adaptation_off_reaches_the_law_and_refuses_the_paper_mrac() -> None:
    from auv_eval.sweeps.definition import GridPoint, point_scenario

    sc = point_scenario(_spec(scenario="paper_ideal", adaptation="off"), GridPoint(), "mrafc", 0)
    assert sc.controller.config_of("mrafc").adaptation_gain == 0.0
    assert sc.controller.config_of("mrac").adaptation.rate == 0.0
    assert sc.provenance["overrides"]["adaptation"] == "off"
    with pytest.raises(ConfigError, match="adaptive only"):
        point_scenario(_spec(scenario="paper_ideal", profile="paper", adaptation="off"), GridPoint(), "mrac", 0)


def test_estimator_off_feeds_the_noisy_measurement_back() -> None:
    """``estimator: off`` disables the estimator of a noisy scenario only; with the independent navigation
    noise fed back raw, the thrusters sit at their limits nearly all the time, behind the estimator only
    in the start-up transient (~4 s here; same seed)."""
    from auv_eval.sweeps.definition import GridPoint, point_scenario
    from auv_eval.sweeps.runner import run_sweep

    assert point_scenario(_spec(scenario="robust_navigation_noise"), GridPoint(), "lqr", 0).estimator.enabled
    raw = point_scenario(_spec(scenario="robust_navigation_noise", estimator="off"), GridPoint(), "lqr", 0)
    assert not raw.estimator.enabled and raw.provenance["overrides"]["estimator"] == "off"
    ideal = point_scenario(_spec(scenario="paper_ideal", estimator="off"), GridPoint(), "lqr", 0)
    assert "estimator" not in ideal.provenance.get("overrides", {})
    common = dict(scenario="robust_navigation_noise", controllers=["lqr"], seeds=1, duration=15.0)
    sat = {e: run_sweep(_spec(**common, estimator=e), jobs=1, progress=False).runs[0]["metrics"]["saturation_fraction"]
           for e in ("on", "off")}
    assert sat["off"] > 0.9 and sat["on"] < 0.5, sat
    with pytest.raises(ConfigError, match="estimator"):
        _spec(scenario="paper_ideal", estimator="maybe")


def test_shipped_fair_comparison_definitions() -> None:
    from auv_eval.experiment.scenario import list_scenarios
    from auv_eval.sweeps.definition import load_sweep_definition, load_sweep_suite

    suite = load_sweep_suite("fair_comparison")
    assert len(suite) >= 6 and {s.scenario for s in suite} <= set(list_scenarios())
    for s in suite:
        assert s.controllers == ("lqr", "mrac", "mrafc") and len(s.seed_list) >= 32 and s.profile == "default"
    assert [s.scenario for s in load_sweep_suite("fair_comparison", scenario="paper_ideal")] == ["paper_ideal"]
    with pytest.raises(ConfigError, match="--scenario"):
        load_sweep_definition("fair_comparison")
    noise = load_sweep_definition("robust_noise_limits", adaptation="off")
    assert noise.adaptation == "off" and len(noise.noise_levels) >= 6 and len(noise.seed_list) >= 32
    nav = load_sweep_definition("navigation_noise_limits")
    assert nav.scenario == "robust_navigation_noise" and len(nav.noise_levels) >= 5 and len(nav.seed_list) >= 32
    mismatch = load_sweep_definition("robust_mismatch_limits")
    assert mismatch.parameter.name == "mismatch_level" and mismatch.parameter.values(1.0)["plant.mass_scale"] == 1.25


def test_cli_runs_a_suite_into_one_directory_per_scenario(tmp_path: Path, run_cli: Callable[..., Any],
                                                          scenario_variant: Callable[..., Path]) -> None:
    suite = tmp_path / "suite.yaml"
    suite.write_text("scenarios: [paper_ideal, paper_noise]\nprofile: paper\ncontrollers: [lqr]\nseeds: 2\n"
                     "duration: 0.5\n", encoding="utf-8")
    proc = run_cli("sweep", "--definition", str(suite), "--jobs", "1", "--quiet", "--out", str(tmp_path / "o"))
    assert proc.returncode == 0, proc.stderr
    summary = json.loads(proc.stdout)
    assert [s["scenario"] for s in summary] == ["paper_ideal", "paper_noise"] and [s["runs"] for s in summary] == [1, 2]
    for name in ("paper_ideal", "paper_noise"):
        assert (tmp_path / "o" / name / "sweep.csv").is_file()
    suite.write_text("scenarios: [paper_ideal, no_such_scenario]\nprofile: paper\n", encoding="utf-8")
    proc = run_cli("sweep", "--definition", str(suite), "--out", str(tmp_path / "p"))
    assert proc.returncode == 2 and "no_such_scenario" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert not (tmp_path / "p").exists()  # nothing ran: every scenario resolves first
