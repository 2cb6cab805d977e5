"""The closed loop of closed_loop.run_closed_loop for B seeds of one scenario at once, with their metrics.

Same step order and semantics as the scalar loop with experiment.simulate's adapters (thrusts held
between controller evaluations, a non-finite plant step flagged on the next step, a run stopped at
its first non-finite state or demand): per step, measure x_k through each seed's noise, take
reference sample k (shared), tau_ext(t_k) (shared), update the batched controller, step the batched
plant. A seed that stops keeps its samples up to that step; the others go on. Each seed's metrics
are experiment.run_metrics' dict, their numbers accumulated step by step (streaming_metrics, equal
to compute_metrics over the stored samples); full logs are kept only on request (tests).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from auv_sim.step_semantics import external_wrench, step_time

from ..experiment.closed_loop import ClosedLoopResult
from ..experiment.runner import RunParts, build_parts, run_metrics
from ..metrics import DEFAULT_DIVERGENCE_THRESHOLD_M
from ..experiment.scenario import Scenario
from auv_control.batched_twin import batched_controller
from auv_sim.batched_estimation import BatchedFeedbackEstimator
from .batched_noise import BatchedNoise
from auv_sim.batched_plant import BatchedPlant
from .scenario_edits import with_seed
from .streaming_metrics import StreamingMetrics

NS_PER_S = 1_000_000_000
_EMPTY6 = np.zeros((0, 6))


@dataclass
class BatchedLogs:
    """Logs of B runs over n steps: t (n,), x_true (n, B, 12), x_ref (n, B, 12), thrusts (n, B, n_thrusters),
    the shared guidance reference eta_ref, nu_ref (n, 6), and each run's stop step (n if it ran through)."""

    t: np.ndarray
    x_true: np.ndarray
    x_ref: np.ndarray
    thrusts: np.ndarray
    eta_ref: np.ndarray
    nu_ref: np.ndarray
    stopped_at: np.ndarray  # (B,) int
    x_final: np.ndarray  # (B, 12)

    def result(self, i: int, noise_mode: str) -> ClosedLoopResult:
        """Run i as a ClosedLoopResult with the fields run_metrics reads (x_meas is the true state, the
        command channels other than the saturated thrusts are not kept: shape (0, 6))."""
        n = int(self.stopped_at[i])
        diverged_at = n if n < len(self.t) else None
        x = np.ascontiguousarray(self.x_true[:n, i])
        return ClosedLoopResult(
            t=self.t[:n], x_true=x, x_meas=x, eta_ref=self.eta_ref[:n], nu_ref=self.nu_ref[:n], tau_c=_EMPTY6,
            thrusts=np.ascontiguousarray(self.thrusts[:n, i]), tau=_EMPTY6, tau_ext=_EMPTY6,
            internals={"x_ref": np.ascontiguousarray(self.x_ref[:n, i])},
            x_final=self.x_final[i], noise_mode=noise_mode, diverged_at=diverged_at,
        )


def _batched_measure(noise: BatchedNoise | None, k: int, x: np.ndarray, mode: str, last: np.ndarray | None
                     ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """closed_loop.measure for B runs: (feedback, heading_xy, attitude_for_model). A dropped sample
    repeats ``last`` (the previous feedback, sensor mode) or the true state."""
    if noise is None:
        return x, None, None
    x_noisy, dropped = noise.measure(k, x)
    if dropped is not None and dropped.any():
        fill = x if last is None else last
        x_noisy[dropped] = fill[dropped]
    if mode == "authors":
        return x, x_noisy[:, :2].copy(), x_noisy[:, 3:6].copy()
    return x_noisy, None, None


@dataclass
class BatchedRun:
    """Outcome of run_batched_loop: the step times, each run's stop step (n_samples if it ran through),
    the running metric sums, the full logs if they were asked for, and with an estimator its pose
    counts (3, B: accepted, non-finite, gated) and summed squared position errors (B, 3)."""

    t: np.ndarray
    stopped_at: np.ndarray
    sums: StreamingMetrics
    logs: BatchedLogs | None
    estimator: tuple[np.ndarray, np.ndarray] | None = None


def run_batched_loop(scenario: Scenario, controller: str, seeds: Sequence[int],
                     on_progress: Callable[[int, int], None] | None = None,
                     keep_logs: bool = False) -> tuple[BatchedRun, RunParts]:
    """Simulate ``controller`` on ``scenario`` for every seed (simulation.seed and the noise seed) at once;
    samples k = 0 .. N as experiment.simulate. ``on_progress(k + 1, N + 1)`` about every 1000 steps.
    A perturbed plant (plant section) is refused: the ensemble steps the nominal vehicle only. With an
    estimator (sensor mode) the controller sees each seed's estimate (auv_sim.batched_estimation)."""
    if not scenario.plant.nominal:
        raise ValueError(f"scenario {scenario.name!r}: the batched ensemble has no perturbed plant (plant section); "
                         "run it seed by seed (batched_metrics does)")
    parts = build_parts(scenario, controller)
    sim = scenario.simulation
    b = len(seeds)
    n = sim.n_steps + 1
    dt_ns = int(round(sim.dt * NS_PER_S))
    dt_step = dt_ns * 1e-9
    every = sim.control_every
    plant = BatchedPlant(parts.vehicle, sim.integrator)
    ctl = batched_controller(parts.controller)
    noise = BatchedNoise(scenario.noise, seeds) if parts.noise is not None else None
    est = None if parts.estimator is None else BatchedFeedbackEstimator(parts.estimator, b)
    est_sq = np.zeros((b, 3))
    mode = scenario.noise.mode
    # one plant call for both when the filter's model is the plant's (a nominal plant, the same step)
    fused = est is not None and mode != "authors" and est.dt == dt_step and est.plant.vehicle is plant.vehicle \
        and est.plant.integrator == plant.integrator
    if est is not None:
        est.reset()
    x = np.tile(parts.x0, (b, 1))
    ctl.reset(x)
    t_log = np.array([step_time(k, dt_ns) for k in range(n)])
    sums = StreamingMetrics(b, parts.vehicle.allocation.limits, DEFAULT_DIVERGENCE_THRESHOLD_M)
    logs = None
    if keep_logs:
        logs = BatchedLogs(t_log, np.zeros((n, b, 12)), np.zeros((n, b, 12)), np.zeros((n, b, parts.vehicle.allocation.count)),
                           np.zeros((n, 6)), np.zeros((n, 6)), np.full(b, n, dtype=np.int64), np.zeros((b, 12)))
    stopped = np.full(b, n, dtype=np.int64)
    active = np.ones(b, dtype=bool)
    last: np.ndarray | None = None
    held: Any = None
    with np.errstate(all="ignore"):
        for k in range(n):
            t = t_log[k]
            finite = np.all(np.isfinite(x), axis=1)
            gone = active & ~finite
            if gone.any():
                stopped[gone] = k
                active &= finite
                if not active.any():
                    break
                x[gone] = parts.x0  # a finite stand-in: the row is no longer recorded
            m_fb, heading_xy, att = _batched_measure(noise, k, x, mode, last)
            last = m_fb if mode == "sensor" else None
            if est is not None:  # closed_loop.run_closed_loop: a non-finite estimate stops the run
                m_fb = est.update(m_fb, active)
                bad = active & ~np.all(np.isfinite(m_fb), axis=1)
                if bad.any():
                    stopped[bad] = k
                    active &= ~bad
                    if not active.any():
                        break
                    m_fb[bad] = parts.x0
            eta_ref, nu_ref = parts.reference.held_sample(k)
            tau_ext = external_wrench(parts.disturbance, k, dt_ns)
            if held is None or k % every == 0:
                held = ctl.update(t, m_fb, eta_ref, nu_ref, heading_xy=heading_xy)
            bad = active & ~np.all(np.isfinite(held.tau_c), axis=1)
            if bad.any():
                stopped[bad] = k
                active &= ~bad
                if not active.any():
                    break
            sums.add(k, x, held.x_ref, eta_ref, held.thrusts, active)
            if est is not None:
                err = m_fb[:, :3] - x[:, :3]
                est_sq += np.where(active[:, None], err * err, 0.0)
            if logs is not None:
                logs.x_true[k] = x
                logs.x_ref[k] = held.x_ref
                logs.thrusts[k] = held.thrusts
                logs.eta_ref[k] = eta_ref
                logs.nu_ref[k] = nu_ref
            thrusts = np.where(active[:, None], held.thrusts, 0.0)
            if fused:  # the vehicles and the filters' means (to sample k + 1) in one plant call
                both = plant.step(np.concatenate((x, est.x)), np.concatenate((thrusts, held.thrusts)), dt_step,
                                  tau_ext, ext_rows=b)
                est.predict(held.thrusts, stepped=both[b:])
                x = both[:b]
            else:
                x = plant.step(x, thrusts, dt_step, tau_ext, att)
                if est is not None:
                    est.predict(held.thrusts)
            if on_progress is not None and (k % 1000 == 0 or k == n - 1):
                on_progress(k + 1, n)
    if logs is not None:
        logs.stopped_at = stopped.copy()
        logs.x_final = x.copy()
    counts = None if est is None else (est.pose_counts, est_sq)
    return BatchedRun(t_log, stopped, sums, logs, counts), parts


def _metrics_shell(scenario: Scenario, controller: str, parts: RunParts, with_x_ref: bool,
                   with_estimate: bool = False) -> dict[str, Any]:
    """run_metrics' dict for a one-sample probe run: its run-info keys are the seed's; its metric
    (and estimator) numbers are replaced by the caller."""
    one = np.zeros((1, 6))
    probe = ClosedLoopResult(t=np.zeros(1), x_true=np.zeros((1, 12)), x_meas=np.zeros((1, 12)), eta_ref=one,
                             nu_ref=one, tau_c=one, thrusts=np.zeros((1, parts.vehicle.allocation.count)), tau=one,
                             tau_ext=one,
                             internals={"x_ref": np.zeros((1, 12))} if with_x_ref else {},
                             x_est=np.zeros((1, 12)) if with_estimate else None)
    return run_metrics(scenario, controller, probe, parts)


def _no_samples(m: dict[str, Any]) -> dict[str, Any]:
    """A run stopped at its very first step: no metric numbers (None), diverged at t = 0."""
    for group in ("rms", "rms_unwrapped", "max_abs", "rms_guidance"):
        m[group] = {axis: None for axis in m[group]}
    m.update(saturation_fraction=None, diverged=True, divergence_time=0.0, samples=0, duration=0.0,
             divergence_reason="non-finite state or command at the first step (no finite sample)")
    return m


def seed_metrics(scenario: Scenario, controller: str, parts: RunParts, run: BatchedRun, i: int) -> dict[str, Any]:
    """experiment.run_metrics' dict of run i of a batch (its scenario: ``scenario``, with its seed).

    The metric numbers come from the running sums; the stop handling is run_metrics': a run stopped
    by a non-finite state or command is diverged at its stop time. A run stopped at its very first
    step (no finite sample) has no numbers (None) and diverged at t = 0."""
    samples = int(run.stopped_at[i])
    n = len(run.t)
    m = _metrics_shell(scenario, controller, parts, with_x_ref=samples > 0,
                       with_estimate=samples > 0 and run.estimator is not None)
    if samples == 0:
        return _no_samples(m)
    m.update(run.sums.result(i, samples, run.t))
    if run.estimator is not None:  # runner.estimator_metrics
        counts, sq = run.estimator
        m["estimator"].update(pose_accepted=int(counts[0, i]), pose_non_finite=int(counts[1, i]),
                              pose_gated=int(counts[2, i]),
                              position_error_rms=dict(zip(("x", "y", "z"), map(float, np.sqrt(sq[i] / samples)))))
    if samples < n:  # stopped: as experiment.run_metrics for result.diverged_at
        t_stop = scenario.simulation.time_ns(samples) * 1e-9
        if not m["diverged"] or (m["divergence_time"] is not None and m["divergence_time"] > t_stop):
            m.update(diverged=True, divergence_time=t_stop,
                     divergence_reason="non-finite state or command (run stopped; metrics over the finite samples)")
    return m


def seed_run_metrics(scenario: Scenario, controller: str, result: ClosedLoopResult, parts: RunParts) -> dict[str, Any]:
    """experiment.run_metrics of a scalar run, or the no-sample dict of seed_metrics for a run stopped
    at its very first step (where run_metrics has nothing to average)."""
    if len(result.t) > 0:
        return run_metrics(scenario, controller, result, parts)
    return _no_samples(_metrics_shell(scenario, controller, parts, with_x_ref=False))


def batched_metrics(scenario: Scenario, controller: str, seeds: Sequence[int],
                    on_progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """experiment.run_metrics' dict of each seed's run (the seed's scenario via with_seed), in seed order.

    A perturbed plant (plant section) and an estimator with external-wrench states run seed by seed
    on the scalar loop: the same numbers, without the ensemble's speed."""
    if not scenario.plant.nominal or (scenario.estimator.enabled and any(scenario.estimator.config.wrench_walk_std)):
        from ..experiment.runner import simulate

        out = []
        for s in seeds:
            sc = with_seed(scenario, s)
            result, parts = simulate(sc, controller, on_progress=on_progress)
            out.append(seed_run_metrics(sc, controller, result, parts))
        return out
    run, parts = run_batched_loop(scenario, controller, seeds, on_progress)
    return [seed_metrics(with_seed(scenario, s), controller, parts, run, i) for i, s in enumerate(seeds)]


__all__ = ["BatchedLogs", "BatchedRun", "batched_metrics", "run_batched_loop", "seed_metrics", "seed_run_metrics"]
