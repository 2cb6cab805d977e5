"""The closed loop of closed_loop.run_closed_loop for B seeds of one scenario at once (metrics only).

Same step order and semantics as the scalar loop with experiment.simulate's adapters (thrusts held
between controller evaluations, a non-finite plant step flagged on the next step, a run stopped at
its first non-finite state or demand): per step, measure x_k through each seed's noise, take
reference sample k (shared), tau_ext(t_k) (shared), update the batched controller, step the batched
plant. A seed that stops keeps its logs up to that step; the others go on. The logs kept are what
experiment.run_metrics reads (true state, thrusts, the controller's x_ref, the guidance reference),
so each seed's metrics.json content comes from the same function as ``auv-experiment run``.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from ..closed_loop import ClosedLoopResult, external_wrench, reference_sample, step_time
from ..experiment import RunParts, build_parts, run_metrics
from ..scenario import Scenario
from .batched_controllers import batched_controller
from .batched_noise import BatchedNoise
from .batched_plant import BatchedPlant
from .scenario_edits import with_seed

NS_PER_S = 1_000_000_000
_EMPTY6 = np.zeros((0, 6))


@dataclass
class BatchedLogs:
    """Logs of B runs over n steps: t (n,), x_true (n, B, 12), x_ref (n, B, 12), thrusts (n, B, 6),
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


def run_batched_loop(scenario: Scenario, controller: str, seeds: Sequence[int],
                     on_progress: Callable[[int, int], None] | None = None) -> tuple[BatchedLogs, RunParts]:
    """Simulate ``controller`` on ``scenario`` for every seed (simulation.seed and the noise seed) at once;
    samples k = 0 .. N as experiment.simulate. ``on_progress(k + 1, N + 1)`` about every 1000 steps."""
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
    mode = scenario.noise.mode
    x = np.tile(parts.x0, (b, 1))
    ctl.reset(x)
    t_log = np.array([step_time(k, dt_ns) for k in range(n)])
    x_log = np.zeros((n, b, 12))
    xref_log = np.zeros((n, b, 12))
    f_log = np.zeros((n, b, 6))
    eta_log = np.zeros((n, 6))
    nu_log = np.zeros((n, 6))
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
                x[gone] = parts.x0  # a finite stand-in: the row is no longer logged
            m_fb, heading_xy, att = _batched_measure(noise, k, x, mode, last)
            last = m_fb if mode == "sensor" else None
            eta_ref, nu_ref = reference_sample(parts.reference, k)
            tau_ext = external_wrench(parts.disturbance, k, dt_ns)
            if held is None or k % every == 0:
                held = ctl.update(t, m_fb, eta_ref, nu_ref, heading_xy=heading_xy)
            bad = active & ~np.all(np.isfinite(held.tau_c), axis=1)
            if bad.any():
                stopped[bad] = k
                active &= ~bad
                if not active.any():
                    break
            x_log[k] = x
            xref_log[k] = held.x_ref
            f_log[k] = held.thrusts
            eta_log[k] = eta_ref
            nu_log[k] = nu_ref
            thrusts = np.where(active[:, None], held.thrusts, 0.0)
            x = plant.step(x, thrusts, dt_step, tau_ext, att)
            if on_progress is not None and (k % 1000 == 0 or k == n - 1):
                on_progress(k + 1, n)
    logs = BatchedLogs(t_log, x_log, xref_log, f_log, eta_log, nu_log, stopped, x.copy())
    return logs, parts


def seed_run_metrics(scenario: Scenario, controller: str, result: ClosedLoopResult, parts: RunParts) -> dict[str, Any]:
    """experiment.run_metrics, or for a run stopped at its very first step (no finite sample, where
    run_metrics has nothing to average) the same keys with no numbers and diverged at t = 0."""
    if len(result.t) > 0:
        return run_metrics(scenario, controller, result, parts)
    probe = ClosedLoopResult(t=np.zeros(1), x_true=np.zeros((1, 12)), x_meas=np.zeros((1, 12)),
                             eta_ref=np.zeros((1, 6)), nu_ref=np.zeros((1, 6)), tau_c=np.zeros((1, 6)),
                             thrusts=np.zeros((1, 6)), tau=np.zeros((1, 6)), tau_ext=np.zeros((1, 6)))
    m = run_metrics(scenario, controller, probe, parts)
    for group in ("rms", "rms_unwrapped", "max_abs", "rms_guidance"):
        if group in m:
            m[group] = {axis: None for axis in m[group]}
    m.update(saturation_fraction=None, diverged=True, divergence_time=0.0, samples=0, duration=0.0,
             divergence_reason="non-finite state or command at the first step (no finite sample)")
    return m


def batched_metrics(scenario: Scenario, controller: str, seeds: Sequence[int],
                    on_progress: Callable[[int, int], None] | None = None) -> list[dict[str, Any]]:
    """experiment.run_metrics of each seed's run (the seed's scenario via with_seed), in seed order."""
    logs, parts = run_batched_loop(scenario, controller, seeds, on_progress)
    out = []
    for i, s in enumerate(seeds):
        sc = with_seed(scenario, s)
        out.append(seed_run_metrics(sc, controller, logs.result(i, sc.noise.mode), parts))
    return out


__all__ = ["BatchedLogs", "batched_metrics", "run_batched_loop", "seed_run_metrics"]
