"""Fixed-step integration of the AUV (MODEL.md section 4): thrusts saturated at the actuators, then RK4
or explicit Euler (the authors' scheme) with the generalised force held constant over the step.
"""
from __future__ import annotations

from typing import ClassVar, Optional, Sequence

import numpy as np

from .fast_dynamics import ThrustWrench, build_thrust_wrench
from .vehicle import Vehicle

ArrayLike = Sequence[float] | np.ndarray


def _as_list(values: ArrayLike, length: int, name: str) -> list[float]:
    items = values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]
    if len(items) != length:
        raise ValueError(f"{name} must have {length} elements, got {len(items)}")
    return items


class Plant:
    """Steps x (12,) = [eta; nu] forward by dt under thrusts f (n,) and an optional external wrench."""

    integrators: ClassVar[tuple[str, ...]] = ("euler", "rk4")

    def __init__(self, vehicle: Vehicle, integrator: str = "rk4"):
        if integrator not in self.integrators:
            raise ValueError(
                f"unknown integrator {integrator!r}: choose one of {', '.join(self.integrators)}"
            )
        self.vehicle: Vehicle = vehicle
        self.integrator: str = integrator
        alloc = vehicle.allocation
        self._thrust_wrench: ThrustWrench = build_thrust_wrench(alloc.matrix, alloc.limits)
        self._n_thrusters: int = alloc.count
        self._advance = self._euler if integrator == "euler" else self._rk4

    def __repr__(self) -> str:
        return f"Plant({self.vehicle!r}, integrator={self.integrator!r})"

    def applied_wrench(self, thrusts: ArrayLike, tau_ext: Optional[ArrayLike] = None) -> np.ndarray:
        """tau = T clip(f) + tau_ext (6,): the generalised force the plant applies over a step."""
        return np.array(self._total_wrench(thrusts, tau_ext))

    def step(
        self,
        x: ArrayLike,
        thrusts: ArrayLike,
        dt: float,
        tau_ext: Optional[ArrayLike] = None,
        attitude_for_model: Optional[ArrayLike] = None,
    ) -> np.ndarray:
        """x_next after dt seconds.

        ``thrusts`` are the commanded thruster forces (N, order of the vehicle file); each is clipped
        to its limit here, whatever the controller did. tau = T f_sat + tau_ext (body frame) is held
        constant over the step, as is ``attitude_for_model`` (angles used in J and g instead of the
        state's own, MODEL.md section 4; with RK4 every stage uses the same fixed angles).
        """
        if not dt > 0.0:
            raise ValueError(f"dt must be > 0, got {dt!r}")
        s = _as_list(x, 12, "x")
        tau = self._total_wrench(thrusts, tau_ext)
        att = None if attitude_for_model is None else _as_list(attitude_for_model, 3, "attitude_for_model")
        return np.array(self._advance(s, tau, float(dt), att))

    def _total_wrench(self, thrusts: ArrayLike, tau_ext: Optional[ArrayLike]) -> list[float]:
        tau = self._thrust_wrench(_as_list(thrusts, self._n_thrusters, "thrusts"))
        if tau_ext is not None:
            ext = _as_list(tau_ext, 6, "tau_ext")
            tau = [a + b for a, b in zip(tau, ext)]
        return tau

    def _euler(self, s: list[float], tau: list[float], dt: float, att: Optional[list[float]]) -> list[float]:
        """Explicit Euler: x + dt f(x)."""
        k1 = self.vehicle._state_derivative(s, tau, att)
        return [a + dt * b for a, b in zip(s, k1)]

    def _rk4(self, s: list[float], tau: list[float], dt: float, att: Optional[list[float]]) -> list[float]:
        """Classical fourth-order Runge-Kutta with tau and the model attitude held over the step."""
        f = self.vehicle._state_derivative
        h = 0.5 * dt
        k1 = f(s, tau, att)
        k2 = f([a + h * b for a, b in zip(s, k1)], tau, att)
        k3 = f([a + h * b for a, b in zip(s, k2)], tau, att)
        k4 = f([a + dt * b for a, b in zip(s, k3)], tau, att)
        sixth = dt / 6.0
        return [
            a + sixth * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(s, k1, k2, k3, k4)
        ]
