"""auv_sim's plant stepped for many vehicles at once: x (B, 12), thrusts (B, n_thrusters) -> x_next (B, 12).

The state derivative is auv_sim.fast_dynamics' generated straight-line source for the vehicle (the
code auv_sim.Vehicle itself runs), compiled here with numpy's sin, cos and abs so each variable is a
(B,) array; numpy's float64 sin and cos agree with math's on this platform (tests/sweep checks the
steps against auv_sim.Plant.step bit for bit). Saturation, thrust wrench and external wrench follow
auv_sim.plant, the Euler and RK4 steps are auv_sim.integrators' (shared with auv_sim.Plant); a step
whose result is not finite gives a NaN row, as the runner's guard.
"""
from __future__ import annotations

import dataclasses
from typing import Callable, Sequence

import numpy as np

from auv_sim.fast_dynamics import build_state_derivative, linear_form
from auv_sim.integrators import integrator_step
from auv_sim.vehicle import Vehicle


def _compile(source: str, name: str) -> Callable:
    namespace: dict = {"sin": np.sin, "cos": np.cos, "abs": np.abs, "minimum": np.minimum, "maximum": np.maximum}
    exec(compile(source, f"<auv_sim batched {name}>", "exec"), namespace)  # noqa: S102 - generated here
    return namespace[name]


def state_derivative_source(vehicle: Vehicle) -> str:
    """The generated eq. 1-2 source for ``vehicle``, built as auv_sim.Vehicle builds it."""
    p = vehicle.params
    f = build_state_derivative(vehicle.M, vehicle.M_inv, vehicle.D_linear, dataclasses.asdict(p.damping.quadratic),
                               vehicle.weight, vehicle.buoyancy, p.center_of_gravity, p.center_of_buoyancy)
    return f.__source__


def thrust_wrench_source(matrix: np.ndarray, limits: Sequence[float]) -> str:
    """tau = T clip(f) with clip as minimum(maximum(f, -lim), lim) (auv_sim's conditional clip, the same
    value for every float) and the rows as fast_dynamics.linear_form writes them."""
    n = matrix.shape[1]
    lines = ["def thrust_wrench(f):"]
    for j in range(n):
        lim = float(limits[j])
        lines.append(f"    t{j} = minimum(maximum(f[{j}], {-lim!r}), {lim!r})")
    rows = [linear_form(matrix[i], [f"t{j}" for j in range(n)]) for i in range(6)]
    lines.append("    return [" + ", ".join(rows) + "]")
    return "\n".join(lines) + "\n"


class BatchedPlant:
    """Fixed-step integration of B copies of ``vehicle`` (MODEL.md section 4), integrator euler or rk4."""

    def __init__(self, vehicle: Vehicle, integrator: str = "rk4") -> None:
        self._advance = integrator_step(integrator)
        self.vehicle = vehicle
        self.integrator = integrator
        self.source = state_derivative_source(vehicle)
        self._f = _compile(self.source, "state_derivative")
        alloc = vehicle.allocation
        self._wrench = _compile(thrust_wrench_source(np.asarray(alloc.matrix), alloc.limits), "thrust_wrench")

    def step(self, x: np.ndarray, thrusts: np.ndarray, dt: float, tau_ext: np.ndarray | None = None,
             attitude_for_model: np.ndarray | None = None, ext_rows: int | None = None) -> np.ndarray:
        """x_next (B, 12) after dt: x (B, 12), thrusts (B, n_thrusters), tau_ext (6,) acting on the first
        ``ext_rows`` rows (default all; the rest get no external wrench), attitude (B, 3)."""
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt!r}")
        tau = self._wrench(list(np.asarray(thrusts, dtype=float).T))
        if tau_ext is not None:
            ext = np.asarray(tau_ext, dtype=float).tolist()
            if ext_rows is None:
                tau = [a + e for a, e in zip(tau, ext)]
            else:
                rows = [np.broadcast_to(a, (len(x),)) for a in tau]  # a row of T that is all zero is the float 0.0
                tau = [np.concatenate((a[:ext_rows] + e, a[ext_rows:])) for a, e in zip(rows, ext)]
        att = None if attitude_for_model is None else list(np.asarray(attitude_for_model, dtype=float).T)
        s = list(np.asarray(x, dtype=float).T)
        with np.errstate(all="ignore"):
            rows = self._advance(self._f, s, tau, dt, att)
            out = np.empty((len(s[0]), 12))
            for i, r in enumerate(rows):
                out[:, i] = r
            bad = ~np.all(np.isfinite(out), axis=1)
        if bad.any():
            out[bad] = np.nan
        return out


__all__ = ["BatchedPlant", "state_derivative_source", "thrust_wrench_source"]
