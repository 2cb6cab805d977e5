"""The one interface every controller (LQR, MRAC, MRAFC) implements, so a node can switch at run time.

``update(t, x_meas, eta_ref, nu_ref)`` returns the demanded generalized force tau_c, the saturated
thrusts f = sat(T^-1 tau_c) and the achieved wrench T f (MODEL.md section 2), plus labelled
internals. Internal dynamics (reference models, compensators, adaptive gains) are integrated by
explicit Euler like the authors', with the integration deferred by one call: update k first
advances the internal state from t_{k-1} to t_k with the derivative computed at update k-1, then
computes its output from the state at t_k. The step is the configured ``period`` or, when that is
None, the measured time difference t_k - t_{k-1} (clamped to [0, max_step]).
"""
from __future__ import annotations

import abc
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np


@dataclass(slots=True)
class ControllerOutput:
    """One control step: tau_c (6,) demanded, thrusts (6,) saturated, tau (6,) achieved, internals."""

    tau_c: np.ndarray
    thrusts: np.ndarray
    tau: np.ndarray
    internals: dict[str, np.ndarray] = field(default_factory=dict)


class EulerClock:
    """Step length for the deferred explicit-Euler integration of a controller's internal state."""

    def __init__(self, period: float | None, max_step: float) -> None:
        self.period = period
        self.max_step = max_step
        self._t_prev: float | None = None

    def reset(self) -> None:
        self._t_prev = None

    def step(self, t: float) -> float:
        """Time to integrate over before computing the output at ``t`` (0 on the first call)."""
        t_prev, self._t_prev = self._t_prev, t
        if t_prev is None:
            return 0.0
        if self.period is not None:
            return self.period
        return min(max(t - t_prev, 0.0), self.max_step)


class SaturatedAllocation:
    """(f_sat, tau) = (clip(T^-1 tau_c), T f_sat) with ``vehicle.allocation``'s matrices (MODEL.md
    section 2); the same arithmetic as ``allocation.allocate_saturated``, minus its per-call
    conversions (the matrices are read once)."""

    def __init__(self, allocation: Any) -> None:
        self.T = np.array(allocation.matrix, dtype=float)
        self.T_inv = np.array(allocation.inverse, dtype=float)
        self.upper = np.array(allocation.limits, dtype=float) * np.ones(self.T.shape[1])
        self.lower = -self.upper

    def __call__(self, tau_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = np.dot(self.T_inv, tau_c)
        np.maximum(f, self.lower, out=f)
        np.minimum(f, self.upper, out=f)
        return f, np.dot(self.T, f)


def check_inputs(x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray) -> None:
    """Reject wrongly shaped or non-finite inputs early (cheap: shapes and one finiteness sum; a sum
    of finite entries overflows only beyond 1e307)."""
    if x_meas.shape != _SHAPE_12 or eta_ref.shape != _SHAPE_6 or nu_ref.shape != _SHAPE_6:
        raise ValueError(f"expected x_meas (12,), eta_ref (6,), nu_ref (6,); got {x_meas.shape}, "
                         f"{eta_ref.shape}, {nu_ref.shape}")
    if not math.isfinite(sum(x_meas.tolist()) + sum(eta_ref.tolist()) + sum(nu_ref.tolist())):
        raise ValueError("controller inputs contain NaN or inf")


_SHAPE_12 = (12,)
_SHAPE_6 = (6,)


class Controller(abc.ABC):
    """Common controller API. Subclasses implement ``_reset`` and ``_update``."""

    name: str = "controller"

    def __init__(self, vehicle: Any) -> None:
        self.vehicle = vehicle
        self.allocation = vehicle.allocation
        self.saturate = SaturatedAllocation(vehicle.allocation)
        self._saturated: tuple[np.ndarray, tuple[np.ndarray, np.ndarray]] | None = None

    def saturate_demand(self, tau_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``saturate(tau_c)`` for a law that needs its achieved wrench inside ``_update`` (MRAC's
        compensator): when ``_update`` returns this same array, ``update`` reuses the result
        instead of allocating twice. ``tau_c`` must not be modified afterwards."""
        result = self.saturate(tau_c)
        self._saturated = (tau_c, result)
        return result

    def reset(self, x0: np.ndarray) -> None:
        """Restart the law from state ``x0`` (12,); used at start and on a run-time switch."""
        x0 = np.asarray(x0, dtype=float)
        if x0.shape != (12,) or not np.all(np.isfinite(x0)):
            raise ValueError(f"x0 must be a finite (12,) state, got shape {x0.shape}")
        self._reset(x0.copy())

    def update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
               heading_xy: np.ndarray | None = None) -> ControllerOutput:
        """Control at time ``t`` (s) from the measured state and the reference sample.

        ``heading_xy`` (optional, (2,)) overrides the position the "authors" heading reference of a
        plant-position-based law is evaluated at (the authors' noise variant: feedback on the true
        state, heading from the noisy position); it defaults to x_meas[:2].
        """
        x_meas = np.asarray(x_meas, dtype=float)
        eta_ref = np.asarray(eta_ref, dtype=float)
        nu_ref = np.asarray(nu_ref, dtype=float)
        check_inputs(x_meas, eta_ref, nu_ref)
        return self.update_checked(float(t), x_meas, eta_ref, nu_ref, heading_xy)

    def update_checked(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                       heading_xy: np.ndarray | None = None) -> ControllerOutput:
        """``update`` without its input checks, for a caller that guarantees what they test: float
        arrays x_meas (12,), eta_ref (6,), nu_ref (6,) with finite entries and a float ``t`` (the
        in-process runner checks the reference once and every state it feeds)."""
        self._saturated = None
        tau_c, internals = self._update(t, x_meas, eta_ref, nu_ref,
                                        x_meas[:2] if heading_xy is None else heading_xy)
        done = self._saturated
        if done is not None and done[0] is tau_c:
            f, tau = done[1]
        else:
            f, tau = self.saturate(tau_c)
        self._saturated = None
        return ControllerOutput(tau_c, f, tau, internals)

    @abc.abstractmethod
    def _reset(self, x0: np.ndarray) -> None: ...

    @abc.abstractmethod
    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]: ...
