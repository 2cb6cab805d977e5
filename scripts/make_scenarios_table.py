#!/usr/bin/env python3
"""Print the robust-scenario table of docs/scenarios.md: each law on paper_ideal and the plant != model
scenarios, both profiles, single in-process runs (seed 0, no noise: seed-independent).

Columns: RMS and max of the position errors (m), rms3 = sqrt(rms_x^2 + rms_y^2 + rms_z^2), "x ideal" =
rms3 over the same law's paper_ideal rms3, the share of samples with a thruster at its limit, and the
largest value over the run of each adaptive gain-deviation norm (the controller internals Theta_norm, K_I_norm,
K_dev_norm, L_dev_norm; max over the MRAFC's rules).
Run: .venv/bin/python scripts/make_scenarios_table.py [--profiles default,paper]
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from auv_eval.experiment.runner import run_metrics, simulate
from auv_eval.experiment.scenario import Overrides, resolve_scenario

SCENARIOS = ("paper_ideal", "robust_mismatch", "robust_current", "robust_thruster_loss")
GAINS = {"Theta_norm": "Theta", "K_I_norm": "K_I", "K_dev_norm": "K_dev", "L_dev_norm": "L_dev"}


def gain_moves(internals: dict[str, np.ndarray]) -> str:
    return ", ".join(f"{label} {float(np.nanmax(internals[key])):.3g}" for key, label in GAINS.items() if key in internals)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--profiles", default="default,paper")
    args = parser.parse_args()
    print("| profile | scenario | law | rms x | rms y | rms z | rms3 | x ideal | max x / y / z | saturation | diverged "
          "| gain move |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for profile in args.profiles.split(","):
        ideal: dict[str, float] = {}
        for name in SCENARIOS:
            for law in ("lqr", "mrac", "mrafc"):
                scenario = resolve_scenario(name, profile, Overrides(controller=law), warn=lambda _: None)
                result, parts = simulate(scenario, law)
                m = run_metrics(scenario, law, result, parts)
                rms, mx = m["rms"], m["max_abs"]
                rms3 = math.sqrt(sum(rms[a] ** 2 for a in "xyz"))
                if name == "paper_ideal":
                    ideal[law] = rms3
                ratio = "" if name == "paper_ideal" else f"{rms3 / ideal[law]:.2f}"
                print(f"| {profile} | `{name}` | {law} | {rms['x']:.4f} | {rms['y']:.4f} | {rms['z']:.4f} | {rms3:.4f} | "
                      f"{ratio} | {mx['x']:.3f} / {mx['y']:.3f} / {mx['z']:.3f} | {m['saturation_fraction']:.3f} | "
                      f"{'yes' if m['diverged'] else 'no'} | {gain_moves(result.internals)} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
