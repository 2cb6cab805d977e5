"""Files of a sweep: DIR/sweep.json (everything, per run too), sweep.csv (one row per grid point and
controller, every metric's mean / std / min / max / n), sweep.md (tables) and the PNG plots."""
from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from ..metrics import AXES
from .definition import AXIS_NAMES
from .statistics import DEFAULT_LOST_POSITION_RMS_M, LOST_FRACTION_LIMIT, metric_names

if TYPE_CHECKING:
    from .outcome import SweepOutcome

STAT_KEYS = ("mean", "std", "median", "min", "max", "n")


def definitions(lost_position_rms: float = DEFAULT_LOST_POSITION_RMS_M) -> dict[str, str]:
    """The words of the outputs, as written into sweep.json and sweep.md."""
    return {
        "run": "one `auv-experiment run` of the scenario resolved with the profile, seed, duration and the grid "
               "point's levels; metrics of auv_eval.metrics on the true state vs the tracked reference over all "
               "N + 1 samples (experiment.run_metrics)",
        "disturbance_amplitude": "amplitude of every wave_pulse term of the scenario, the same on all six axes "
                                 "(N, N m; the paper's Table II value is 0.4)",
        "parameter_level": "level s of the sweep's parameter axis: each of its fields is a + b s (sweep.parameter)",
        "adaptation": "off: the MRAC's adaptation rate and the MRAFC's adaptation gain are 0 (the LQR baseline and "
                      "the fixed fuzzy state feedback K* remain)",
        "estimator": "off: the scenario's state estimator (auv_sim.estimator_stage) is switched off and the "
                     "controllers get the noisy measured odometry itself, as in the paper",
        "noise_level": "the paper noise model's gain k (n_k = k N(0, 1) on all six pose components; Table III: "
                       "0.15), or for a gaussian model a scale on every standard deviation",
        "position_rms": "sqrt(rms_x^2 + rms_y^2 + rms_z^2): RMS of the Euclidean position error",
        "diverged": "auv_eval.metrics' flag: non-finite state or command (run stopped there) or a position error "
                    "above 25 m at some sample",
        "lost": f"diverged, or position RMS above {lost_position_rms:g} m, or no finite position RMS",
        "stability_limit": f"per controller along one axis (the other held): the smallest level whose lost "
                           f"fraction exceeds {100 * LOST_FRACTION_LIMIT:g} %; the limit lies in (below, limit]",
        "statistics": "mean, sample standard deviation (ddof 1; 0 for one run), min, max and n over the runs "
                      "with a finite value",
        "seed_independent": "no active sensor noise at this point: the seed changes nothing, one run stands for "
                            "all requested seeds (n_runs = 1)",
    }


def _clean(value: Any) -> Any:
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_clean(v) for v in value]
    return value


def sweep_document(outcome: "SweepOutcome") -> dict[str, Any]:
    spec = outcome.spec
    return _clean({
        "sweep": spec.to_mapping(),
        "noise_model": outcome.plan.noise_model,
        "definitions": definitions(spec.lost_position_rms),
        "grid": [{"disturbance_amplitude": p.disturbance_amplitude, "noise_level": p.noise_level,
                  "parameter_level": p.parameter_level, "seed_independent": ind} for p, ind in zip(outcome.plan.points, outcome.plan.seed_independent)],
        "timing": outcome.timing,
        "stability_limits": outcome.limits,
        "cells": outcome.cells,
        "runs": outcome.runs,
    })


def write_json(outcome: "SweepOutcome", path: Path) -> Path:
    path.write_text(json.dumps(sweep_document(outcome), indent=1, allow_nan=False) + "\n", encoding="utf-8")
    return path


def write_csv(outcome: "SweepOutcome", path: Path) -> Path:
    names = metric_names()
    head = ["controller", "disturbance_amplitude", "noise_level", "parameter_level", "seed_independent", "seeds_requested", "n_runs",
            "n_diverged", "n_lost", "lost_fraction"]
    cols = head + [f"{m}_{k}" for m in names for k in STAT_KEYS]
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for c in outcome.cells:
            row = [c[h] for h in head]
            row += [c["metrics"][m][k] for m in names for k in STAT_KEYS]
            w.writerow(["" if v is None else v for v in row])
    return path


def _num(v: float | None) -> str:
    if v is None:
        return "-"
    if v == 0:
        return "0"
    return f"{v:.3g}" if 1e-3 <= abs(v) < 1e4 else f"{v:.2e}"


def _pm(stats: Mapping[str, Any]) -> str:
    if stats["n"] == 0:
        return "-"
    if stats["n"] == 1:
        return _num(stats["mean"])
    return f"{_num(stats['mean'])} ± {_num(stats['std'])}"


def markdown(outcome: "SweepOutcome", command: str | None = None, images: Sequence[str] = ()) -> str:
    spec, t = outcome.spec, outcome.timing
    defs = definitions(spec.lost_position_rms)
    lines = [f"# Sweep: `{spec.scenario}`, profile `{spec.profile}`"
             f"{', adaptation off (MRAC, MRAFC)' if spec.adaptation == 'off' else ''}"
             f"{', estimator off' if spec.estimator == 'off' else ''}", ""]
    if spec.description:
        lines += [spec.description, ""]
    if command:
        lines += ["```", command, "```", ""]
    n_dep = sum(1 for ind in outcome.plan.seed_independent if not ind)
    lines += [f"Controllers: {', '.join(spec.controllers)}. Seeds requested: {len(spec.seed_list)} "
              f"({spec.seed_list[0]} .. {spec.seed_list[-1]}). Grid points: {len(outcome.plan.points)} "
              f"({n_dep} seed-dependent). Runs made: {t['runs']} of {t['samples_per_run']} samples in "
              f"{t['wall_s']:.1f} s wall time on {t['jobs']} process(es).", ""]
    ind = [p for p, i in zip(outcome.plan.points, outcome.plan.seed_independent) if i]
    if ind:
        lines += [f"Seed-independent points (no active noise): {', '.join(p.label() for p in ind)}: one run each "
                  f"stands for all {len(spec.seed_list)} seeds (n = 1, std 0).", ""]
    lines += ["Definitions:", ""] + [f"- **{k}**: {v}" for k, v in defs.items() if k not in ("run", "statistics")]
    lines += [f"- **mean ± std**: {defs['statistics']}", ""]
    lines += ["## Stability limits", "", "| controller | axis | held | lost fraction > 50 % at | lost fractions |",
              "|---|---|---|---|---|"]
    for lim in outcome.limits:
        held = ", ".join(f"{spec.axis_title(a)} {lim[a]:g}" for a in AXIS_NAMES if a != lim["axis"]
                         and lim.get(a) is not None) or "-"
        fr = ", ".join(f"{lv:g}: {100 * f:.0f} %" for lv, f in zip(lim["levels"], lim["lost_fractions"]))
        note = "" if lim["monotone"] else " (not monotone)"
        lines.append(f"| {lim['controller']} | {spec.axis_title(lim['axis'])} | {held} | {lim['text']}{note} | {fr} |")
    lines += ["", "## Statistics per grid point", "",
              "RMS of eta - eta_ref (m, rad; angles wrapped), mean ± std over the runs; *max* = mean of the per-run "
              "max abs position error (x, y, z); *sat* = share of samples with a thruster at its limit.", "",
              f"| controller | amplitude | noise | {spec.axis_title('parameter_level')} | n | diverged | lost | position RMS "
              "| median | x | y | z | phi | theta | psi | max x, y, z | sat |", "|" + "---|" * 17]
    for c in outcome.cells:
        m = c["metrics"]
        mx = ", ".join(_num(m[f"max_abs.{a}"]["mean"]) for a in ("x", "y", "z"))
        lines.append(
            f"| {c['controller']} | {_num(c['disturbance_amplitude'])} | {_num(c['noise_level'])} | "
            f"{_num(c['parameter_level'])} | {c['n_runs']}{' (seed-indep.)' if c['seed_independent'] else ''} | "
            f"{c['n_diverged']} | {c['n_lost']} | {_pm(m['position_rms'])} | {_num(m['position_rms']['median'])} | "
            + " | ".join(_pm(m[f"rms.{a}"]) for a in AXES)
            + f" | {mx} | {_pm(m['saturation_fraction'])} |")
    if images:
        lines += ["", "## Plots", ""] + [f"![{Path(i).stem}]({i})" for i in images]
    lines += ["", "Every metric's mean, std, min, max and n: sweep.csv; every run's metrics: sweep.json.", ""]
    return "\n".join(lines)


def write_reports(outcome: "SweepOutcome", out: Path, plots: bool = True, command: str | None = None) -> list[Path]:
    """Write sweep.json, sweep.csv, the PNGs (``plots``) and sweep.md into ``out``; returns the paths."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [write_json(outcome, out / "sweep.json"), write_csv(outcome, out / "sweep.csv")]
    images: list[Path] = []
    if plots and outcome.spec.axes:
        from .sweep_plots import write_plots

        images = write_plots(outcome, out)
    if command is None:
        import shlex
        import sys

        command = "auv-experiment " + " ".join(shlex.quote(a) for a in sys.argv[1:]) if sys.argv[1:2] == ["sweep"] else None
    md = out / "sweep.md"
    md.write_text(markdown(outcome, command, [p.name for p in images]), encoding="utf-8")
    return paths + images + [md]


__all__ = ["definitions", "markdown", "sweep_document", "write_csv", "write_json", "write_reports"]
