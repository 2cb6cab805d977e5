"""All metrics of one RunRecord read by run_loading as a JSON-ready dict (the per-run entry of REPORT/metrics.json).

Every number comes from auv_eval.metrics (so ``rms``, ``max_abs``, ``saturation_fraction`` and the
divergence fields equal the runner's metrics.json for the same run). What could not be computed is
listed in ``skipped``.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from auv_eval.metrics import (
    DEFAULT_DIVERGENCE_THRESHOLD_M,
    DEFAULT_SETTLING_BAND,
    compute_metrics,
    step_responses,
    thrust_metrics,
)

from ..bags.run_record import RunRecord

ANGLE_NOTE = ("angle errors (phi, theta, psi) wrapped to (-pi, pi] before RMS / max / IAE; the paper did not wrap; "
              "rms_unwrapped keeps the raw difference of the continuous (np.unwrap) angles")


def evaluate_run(run: RunRecord, settling_band: float = DEFAULT_SETTLING_BAND,
                 position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M) -> dict[str, Any]:
    """Metrics of one run (with its run_loading.Provenance) plus where the numbers came from."""
    info = run.provenance
    skipped = list(info.skipped)
    t = run.t
    x = run.x_true if info.has_twist else run.x_true[:, :6]
    guidance = None if np.array_equal(run.tracked, run.eta_ref, equal_nan=True) else run.eta_ref
    m = compute_metrics(t, x, run.tracked, None, None, position_threshold, guidance,
                        unwrapped_angles=run.unwrapped_angles, with_iae=True)
    if run.unwrapped_angles is None:
        del m["rms_unwrapped"]
        skipped.append("rms_unwrapped: the angles are not finite everywhere (no continuous angle history)")
    if run.thrusts is not None:
        finite = np.all(np.isfinite(run.thrusts), axis=1)
        limits = run.thrust_limits if run.thrust_limits is not None else np.full(len(run.thruster_names), np.inf)
        th = thrust_metrics(t[finite], run.thrusts[finite], limits, run.thruster_names)
        if run.thrust_limits is None:
            th["saturation_fraction"] = None
            th["saturation_fraction_per_thruster"] = None
            th["limits"] = None
        m["saturation_fraction"] = th["saturation_fraction"]
        m["thrust"] = th
    else:
        skipped.append("thrust metrics: no thrust topic")
    if info.trajectory_kind == "regulation":
        m["settling_band"] = settling_band
        m["steps"] = step_responses(t, run.x_true[:, :6], run.tracked, band=settling_band)
    source = info.source
    head = {
        "label": info.label,
        "scenario": info.scenario,
        "controller": source.controller,
        "bag": str(source.bag),
        "storage": info.storage,
        "read_mode": info.bag_mode,
        "scenario_file": str(source.scenario_file) if source.scenario_file else None,
        "identity_from": dict(source.origin),
        "trajectory_kind": info.trajectory_kind,
        "topics": dict(info.topics),
        "conventions": dict(info.conventions),
        "alignment": {"on": "header.stamp", **info.alignment},
        "t0_stamp_ns": run.t0_ns,
        "reference_for_rms": info.reference_for_rms,
        "angle_errors": ANGLE_NOTE,
    }
    return {**head, "metrics": m, "skipped": skipped, "warnings": list(info.warnings)}


__all__ = ["ANGLE_NOTE", "evaluate_run"]
