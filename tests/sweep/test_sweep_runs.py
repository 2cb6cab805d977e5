"""Whole sweeps: determinism and independence of the job count, statistics against runs made one by
one through `auv-experiment run`, seed-independent points, the output files."""
from __future__ import annotations

import csv
import json
import statistics as pystats
from pathlib import Path
from typing import Any, Callable

import pytest

from auv_eval.sweeps.definition import SweepSpec
from auv_eval.sweeps.plan import plan_sweep
from auv_eval.sweeps.runner import run_sweep
from auv_eval.sweeps.statistics import position_rms


def _by_key(outcome: Any) -> dict[tuple, dict]:
    return {(r["point_index"], r["controller"], r["seed"]): r["metrics"] for r in outcome.runs}


def test_jobs_1_and_jobs_2_give_identical_numbers(tmp_path: Path) -> None:
    spec = SweepSpec(scenario="paper_noise", profile="paper", controllers=("lqr", "mrafc"), seeds=3,
                     noise_levels=(0.1, 0.6), duration=1.5)
    one = run_sweep(spec, None, jobs=1, progress=False)
    two = run_sweep(spec, None, jobs=2, progress=False)
    assert one.timing["batched_tasks"] > 0 and two.timing["jobs"] == 2
    assert not two.timing["rclpy_imported_in_workers"] and two.timing["workers_single_threaded"]
    assert _by_key(one) == _by_key(two)  # exact: every float of every run
    assert one.cells == two.cells
    # Another seed list: seed 2's runs do not depend on which seeds share its ensemble.
    other = run_sweep(SweepSpec(scenario="paper_noise", profile="paper", controllers=("lqr", "mrafc"),
                                seeds=(2, 7), noise_levels=(0.1, 0.6), duration=1.5), None, jobs=2, progress=False)
    a, b = _by_key(one), _by_key(other)
    for key, m in b.items():
        if key[2] == 2:
            assert a[key] == m


def test_plan_splits_seeds_for_the_cores_and_runs_seed_independent_points_once() -> None:
    spec = SweepSpec(scenario="paper_noise", profile="paper", controllers=("mrafc",), seeds=256,
                     noise_levels=(0.0, 0.3), duration=1.0)
    plan = plan_sweep(spec, jobs=2)
    assert plan.seed_independent == [True, False]
    sizes = sorted(len(t.seeds) for t in plan.tasks)
    assert sizes == [1, 128, 128] and plan.total_runs == 257


def test_statistics_equal_runs_made_one_by_one_with_auv_experiment_run(
        tmp_path: Path, run_cli: Callable[..., Any], scenario_variant: Callable[..., Path]) -> None:
    # The sweep's noise level 0.5 on paper_noise vs `auv-experiment run` on a file whose gain is 0.5.
    level_file = scenario_variant("paper_noise", lambda raw: raw["noise"].update(gain=0.5), "gain_0p5")
    seeds = (0, 1, 2, 5)
    one_by_one = []
    for s in seeds:
        out = tmp_path / f"run_{s}"
        proc = run_cli("run", "--scenario", str(level_file), "--controller", "mrafc", "--profile", "paper",
                       "--seed", str(s), "--duration", "2", "--no-bag", "--quiet", "--out", str(out))
        assert proc.returncode == 0, proc.stderr
        one_by_one.append(json.loads((out / "mrafc" / "metrics.json").read_text()))
    proc = run_cli("sweep", "--scenario", "paper_noise", "--controller", "mrafc", "--profile", "paper",
                   "--seed-list", ",".join(map(str, seeds)), "--noise-levels", "0.5", "--duration", "2",
                   "--jobs", "2", "--out", str(tmp_path / "sweep"))
    assert proc.returncode == 0, proc.stderr
    assert "runs done" in proc.stderr and "ETA" in proc.stderr
    doc = json.loads((tmp_path / "sweep" / "sweep.json").read_text())
    runs = sorted(doc["runs"], key=lambda r: r["seed"])
    for r, m in zip(runs, one_by_one):
        for group in ("rms", "max_abs", "rms_unwrapped", "rms_guidance"):
            assert r["metrics"][group] == m[group]
        assert r["metrics"]["saturation_fraction"] == m["saturation_fraction"]
    (cell,) = doc["cells"]
    for axis in ("x", "psi"):
        values = [m["rms"][axis] for m in one_by_one]
        st = cell["metrics"][f"rms.{axis}"]
        assert st["n"] == 4
        assert st["mean"] == pytest.approx(pystats.fmean(values), rel=1e-12)
        assert st["std"] == pytest.approx(pystats.stdev(values), rel=1e-9)
        assert (st["min"], st["max"]) == (min(values), max(values))
    prms = [position_rms(m) for m in one_by_one]
    assert cell["metrics"]["position_rms"]["mean"] == pytest.approx(pystats.fmean(prms), rel=1e-12)
    assert cell["n_lost"] == sum(p > 1.0 or m["diverged"] for p, m in zip(prms, one_by_one))


def test_seed_independent_sweep_runs_once_per_point_and_says_so(tmp_path: Path) -> None:
    spec = SweepSpec(scenario="paper_disturbance", profile="paper", controllers=("lqr", "mrafc"), seeds=8,
                     disturbance_amplitudes=(0.4, 1.2), duration=30.0)
    outcome = run_sweep(spec, tmp_path, jobs=2, progress=False)
    assert outcome.timing["runs"] == 4  # 2 amplitudes x 2 controllers, one run each
    for c in outcome.cells:
        assert c["seed_independent"] and c["n_runs"] == 1 and c["seeds_requested"] == 8
        assert c["metrics"]["rms.x"]["std"] == 0.0
    md = (tmp_path / "sweep.md").read_text()
    assert "Seed-independent points" in md and "stands for all 8 seeds" in md
    # The pulse (on for 11.2 < t < 20.2 s) pushes the MRAFC off the path three times as far at 1.2 as at 0.4.
    mrafc = {c["disturbance_amplitude"]: c["metrics"]["max_abs.y"]["mean"] for c in outcome.cells
             if c["controller"] == "mrafc"}
    assert mrafc[1.2] > 3 * mrafc[0.4]


def test_output_files(tmp_path: Path) -> None:
    spec = SweepSpec(scenario="paper_noise", profile="paper", controllers=("lqr", "mrac", "mrafc"), seeds=3,
                     noise_levels=(0.05, 0.5, 4.0), duration=3.0)
    outcome = run_sweep(spec, tmp_path, jobs=2, progress=False)
    doc = json.loads((tmp_path / "sweep.json").read_text())
    assert len(doc["runs"]) == 27 and len(doc["cells"]) == 9 and len(doc["stability_limits"]) == 3
    assert "lost" in doc["definitions"] and doc["sweep"]["noise_levels"] == [0.05, 0.5, 4.0]
    with (tmp_path / "sweep.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 9 and float(rows[0]["rms.x_n"]) == 3 and "saturation_fraction_std" in rows[0]
    for name in ("rms_vs_noise_level.png", "max_abs_vs_noise_level.png", "stability_noise_level.png"):
        data = (tmp_path / name).read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    md = (tmp_path / "sweep.md").read_text()
    assert "## Stability limits" in md and md.count("| mrafc |") >= 4
    for lim in outcome.limits:  # each limit row carries its controller's lost fractions per level
        cells = [c for c in outcome.cells if c["controller"] == lim["controller"]]
        assert lim["levels"] == [0.05, 0.5, 4.0]
        assert lim["lost_fractions"] == [c["lost_fraction"] for c in cells]


def test_noise_axis_label_names_what_the_level_scales() -> None:
    from auv_eval.sweeps.sweep_plots import GAUSSIAN_NOISE_TITLE, axis_label

    def model(scenario: str, profile: str) -> str:  # what the sweep plan records of the scenario
        return plan_sweep(SweepSpec(scenario=scenario, profile=profile, controllers=("lqr",), seeds=2,
                                    noise_levels=(1.0,), duration=0.1), jobs=1).noise_model

    assert axis_label("noise_level", model("paper_noise", "paper")) == "noise level k"  # the paper model's gain
    assert axis_label("noise_level", model("robust_navigation_noise", "default")) == GAUSSIAN_NOISE_TITLE
    assert axis_label("parameter_level", "none", "mismatch_level") == "mismatch_level"
