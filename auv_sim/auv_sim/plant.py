"""Fixed-step integration of the AUV (MODEL.md section 4): thrusts saturated at the actuators, then RK4
or explicit Euler (the authors' scheme, auv_sim.integrators) with the generalised force held constant over the step.
"""
from __future__ import annotations

import functools
from typing import ClassVar, Optional, Sequence

import numpy as np

from .fast_dynamics import ThrustWrench, build_rk4_step, build_thrust_wrench
from .integrators import INTEGRATORS, integrator_step
from .vehicle import Vehicle, float_list

ArrayLike = Sequence[float] | np.ndarray


class Plant:
    """Steps x (12,) = [eta; nu] forward by dt under thrusts f (n,) and an optional external wrench."""

    integrators: ClassVar[tuple[str, ...]] = tuple(INTEGRATORS)

    def __init__(self, vehicle: Vehicle, integrator: str = "rk4"):
        advance = integrator_step(integrator)
        self.vehicle: Vehicle = vehicle
        self.integrator: str = integrator
        alloc = vehicle.allocation
        self._thrust_wrench: ThrustWrench = build_thrust_wrench(alloc.matrix, alloc.limits)
        self._n_thrusters: int = alloc.count
        # (s, tau, dt, att) -> next state; RK4 as one generated function (the same arithmetic, faster)
        # that also applies the thrusts: (s, f, ext, dt, att)
        self._advance = functools.partial(advance, vehicle._state_derivative)
        self._fused_rk4 = (build_rk4_step(vehicle.wrench_model, vehicle.M_inv, alloc.matrix, alloc.limits)
                           if integrator == "rk4" else None)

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
        s = float_list(x, 12, "x")
        att = None if attitude_for_model is None else float_list(attitude_for_model, 3, "attitude_for_model")
        if self._fused_rk4 is not None:
            ext = None if tau_ext is None else float_list(tau_ext, 6, "tau_ext")
            return np.array(self._fused_rk4(s, float_list(thrusts, self._n_thrusters, "thrusts"), ext, float(dt), att))
        return np.array(self._advance(s, self._total_wrench(thrusts, tau_ext), float(dt), att))

    def _total_wrench(self, thrusts: ArrayLike, tau_ext: Optional[ArrayLike]) -> list[float]:
        tau = self._thrust_wrench(float_list(thrusts, self._n_thrusters, "thrusts"))
        if tau_ext is not None:
            ext = float_list(tau_ext, 6, "tau_ext")
            tau = [a + b for a, b in zip(tau, ext)]
        return tau
