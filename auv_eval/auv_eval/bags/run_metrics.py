"""Metrics of a run recomputed from its bag and its resolved scenario: launch_suite's per-run metrics.json.

The reference a controller tracks is not always the guidance's eta_ref: with the authors' heading
rule (MODEL.md section 3) psi_ref = atan2(cx - x, y - cy) is evaluated at a controller-specific
position, the measured one (LQR; MRAC with heading_position "plant") or the reference model's
(MRAFC; MRAC with "model"). That position is in the bag (odom_measured, reference_model_state), so
the tracked reference is reconstructed here and the numbers equal the runner's metrics.json.
"""
from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from auv_msgs_py.topics import DEFAULT_NAMESPACE, TOPICS

from ..metrics import DEFAULT_DIVERGENCE_THRESHOLD_M, compute_metrics
from ..experiment.scenario import Scenario
from .opening import open_bag
from .reading import StampMismatch, read_raw_messages, read_run_record, run_record_of
from .run_record import INTERNAL_TOPIC_KEYS, LabelledSeries, RunRecord, continuous_angles
from .salvage import readable_bag
from .samples import sample_topic
from .writer import write_bag


def heading_positions(scenario: Scenario, x_meas: NDArray[np.float64],
                      internals: Mapping[str, LabelledSeries]) -> NDArray[np.float64] | None:
    """(n, 2) where the controller evaluated the authors' heading rule, or None if it tracks the guidance's."""
    name = scenario.controller.name
    if scenario.controller.config_of(name).reference.heading != "authors":
        return None
    if scenario.controller.heading_from_model:
        series = internals["reference_model_state"]
        labels = ("x_m.x", "x_m.y") if name == "mrafc" else ("y_m.x", "y_m.y")
        return np.column_stack([series.values[:, series.labels.index(lab)] for lab in labels])
    return x_meas[:, :2].copy()


def tracked_eta_reference(scenario: Scenario, eta_ref: NDArray[np.float64], x_meas: NDArray[np.float64],
                          internals: Mapping[str, LabelledSeries]) -> NDArray[np.float64]:
    """(n, 6) the guidance eta_ref with psi replaced by the controller's own heading reference, if any."""
    out = np.array(eta_ref, dtype=np.float64)
    xy = heading_positions(scenario, x_meas, internals)
    if xy is not None:
        cx, cy = scenario.controller.config_of(scenario.controller.name).reference.heading_center
        out[:, 5] = np.arctan2(cx - xy[:, 0], xy[:, 1] - cy)
    return out


def metrics_from_run(run: RunRecord, scenario: Scenario,
                     position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M) -> dict[str, Any]:
    """compute_metrics on a run's arrays: true state (angles made continuous again) vs the tracked reference."""
    x = run.x_true.copy()
    x[:, 3:6] = continuous_angles(x[:, 3:6])
    limits = np.array([t.limit for t in scenario.vehicle.thrusters])
    names = tuple(t.name for t in scenario.vehicle.thrusters)
    if run.thruster_names != names:
        raise ValueError(f"bag thrusters {run.thruster_names} differ from the scenario's {names}")
    tracked = tracked_eta_reference(scenario, run.eta_ref, run.x_meas, run.internals)
    return compute_metrics(run.t, x, tracked, run.thrusts, limits, position_threshold, guidance_eta_ref=run.eta_ref)


def metrics_from_bag(bag_path: str | os.PathLike[str], scenario: Scenario,
                     position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M) -> dict[str, Any]:
    """metrics_from_run on reading.read_run_record of a bag."""
    return metrics_from_run(read_run_record(bag_path), scenario, position_threshold)


def aligned_copy(bag: Path, dst: Path, prefix: str = DEFAULT_NAMESPACE) -> tuple[int, list[str]]:
    """Copy of ``bag`` at ``dst`` with every per-sample topic cut to the samples present on all of them.

    Controller-internal topics are cut the same way when they cover those samples, else left out
    (a run-time switch of law). A stamp seen twice on a topic (a realtime controller's keep-alive
    repeating the newest stamp) keeps its first message, the law's answer to that sample. Returns
    (samples kept, notes).
    """
    raw = read_raw_messages(bag)
    internals = {TOPICS[k].resolve(prefix) for k in INTERNAL_TOPIC_KEYS}
    core = [t for t in raw if sample_topic(t, prefix) and t not in internals and raw[t].datas]
    common = set.intersection(*(set(raw[t].timestamps) for t in core)) if core else set()
    notes = []
    if any(len(raw[t].datas) != len(common) for t in core):
        notes.append(f"samples missing on some topics: metrics over the {len(common)} samples present on all")
    keep: dict[str, tuple[str, list[tuple[int, bytes]]]] = {}
    for topic, msgs in raw.items():
        if not msgs.datas:
            continue
        if topic in internals and not common <= set(msgs.timestamps):
            notes.append(f"{topic} misses some of those samples (run-time switch of law, or realtime): left out")
            continue
        cut = sample_topic(topic, prefix)
        kept: list[tuple[int, bytes]] = []
        seen: set[int] = set()
        for t, data in zip(msgs.timestamps, msgs.datas):
            if cut and (t not in common or t in seen):
                continue
            seen.add(t)
            kept.append((t, bytes(data)))
        repeats = sum(1 for t in msgs.timestamps if t in common) - len(kept) if cut else 0
        if repeats:
            notes.append(f"{topic}: {repeats} repeated stamp(s) (keep-alive), first message kept")
        keep[topic] = (msgs.msgtype, kept)
    write_bag(dst, keep, prefix)
    return len(common), notes


def metrics_document(bag: str | Path, scenario_file: str | Path, extra: Mapping[str, Any] | None = None,
                     prefix: str = DEFAULT_NAMESPACE, opened: Any = None) -> dict[str, Any]:
    """metrics.json content of a bag: metrics_from_run plus the runner's run information.

    The bag is opened once (``opened``: already opened with opening.open_bag on the readable bag,
    i.e. after ``readable_bag``; it is closed here) and only the topics the metrics need are read
    (reading.run_record_of).

    reading.read_run_record needs every per-sample topic on the same stamps. When they are not
    (realtime mode missed samples; controller internals over part of the run after a run-time
    switch of law) the metrics are computed on ``aligned_copy`` and ``metrics_note`` says what was
    left out. Without the internals the metrics use the guidance reference unless the scenario's
    law needs its own (authors' heading rule), which then fails loudly.
    """
    from ..experiment.scenario import read_resolved

    sc = read_resolved(scenario_file)
    sim = sc.simulation
    readable = readable_bag(bag, prefix) if opened is None else Path(opened.path)
    notes: list[str] = []
    with (open_bag(readable) if opened is None else opened) as opened:
        counts = opened.counts
        n_true = counts.get(TOPICS["odom_true"].resolve(prefix), 0)
        aligned = all(n == n_true for t, n in counts.items() if sample_topic(t, prefix))
        if aligned:  # the usual case: one read of the needed topics
            try:
                run = run_record_of(opened, prefix)
            except StampMismatch:  # equal counts, other stamps (a realtime bag): align a copy below
                aligned = False
    if not aligned:
        with tempfile.TemporaryDirectory(prefix="bag_metrics_") as tmp:
            source = Path(tmp) / "bag"
            _, notes = aligned_copy(readable, source, prefix)
            run = read_run_record(source, prefix)
    m = metrics_from_run(run, sc)
    info: dict[str, Any] = {
        "scenario": sc.name,
        "controller": sc.controller.name,
        "profile": sc.provenance.get("profile"),
        "integrator": sim.integrator,
        "dt": sim.dt,
        "seed": sim.seed,
        "noise": {"kind": sc.noise.kind, "mode": sc.noise.mode},
        "time_mode": sim.time_mode,
        "source": "bag recorded over DDS (scripts/launch_suite.sh)",
        "bag_salvaged": Path(readable) != Path(bag),
        "samples_expected": sim.n_steps + 1,
        "samples_recorded": int(run.t_ns.shape[0]),
    }
    if notes:
        info["metrics_note"] = "; ".join(notes)
    return {**info, **m, **(dict(extra) if extra else {})}


__all__ = ["aligned_copy", "heading_positions", "metrics_document", "metrics_from_bag", "metrics_from_run",
           "tracked_eta_reference"]
