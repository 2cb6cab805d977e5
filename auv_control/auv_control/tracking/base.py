"""The plumbing every tracking law shares, so a law only states its feedback (cf. uuv_simulator's
DPControllerBase): reference state, body-frame error, model feed-forward, integral action with
anti-windup, saturation bookkeeping and the deferred explicit-Euler clock of controller_interface.

Saturation (TrackingDesign.saturation, auv_sim WrenchAllocator): ``redistribute`` (default) re-allocates
what saturated thrusters cannot give to the free ones (exact on an over-actuated vehicle when
reachable) and clips what stays unreachable; ``direction`` scales an unreachable wrench along its
direction instead; ``clip`` is T^-1 tau clipped per thruster (the authors' rule). On the paper AUV
(6 thrusters, 0.14 N m of roll authority) scaling let the hopeless roll demand of the 1.2 wave pulse
shrink every axis (position RMS 0.04 -> 0.16 m): docs/controllers.md.

Step k: (1) advance the internal state from t_{k-1} to t_k with what step k-1 computed (the integral
xi' = e_1, frozen while any thruster was saturated, then clamped to the share of the envelope it may
hold; the law's own states); (2) z = [xi; e_1; e_2] at t_k; (3) tau_c = tau_ff + law feedback.

Speed: the elementwise parts (reference, error, feed-forward, integral) run on Python floats and
each law does its products in few numpy calls, because a 200 Hz step of small-array numpy calls cost
more than the plant (tests/control/test_tracking_fast.py checks every law against its matrix form).
"""
from __future__ import annotations

import abc
from typing import Any

import numpy as np

from auv_control.controller_interface import Controller, EulerClock
from auv_control.reference_state import ReferenceOptions, authors_heading
from auv_control.tracking.design import TrackingDesign, axis_envelope, error_model
from auv_control.tracking.feedforward import ModelFeedforward
from auv_sim.thruster_allocation import WrenchAllocator


class TrackingController(Controller):
    """Base of the tracking laws: subclasses implement ``_feedback`` (and, if stateful, the hooks)."""

    def __init__(self, vehicle: Any, design: TrackingDesign, reference: ReferenceOptions) -> None:
        super().__init__(vehicle)
        self.design = design
        self.reference_options = reference
        self.envelope = axis_envelope(vehicle.allocation)
        self.A, self.B = error_model(vehicle)
        self.feedforward = ModelFeedforward(vehicle, design.max_reference_acceleration)
        self.clock = EulerClock(design.period, design.max_step)
        self.allocator = WrenchAllocator(vehicle.allocation, "scale" if design.saturation == "direction" else "clip",
                                         redistribute=design.saturation != "clip")
        self._allocate = self.allocator.__call__  # a bound method: no slot lookup per call
        self.xi_limit = [float("inf")] * 6
        self.xi = [0.0] * 6
        self._pending_e1: list[float] | None = None
        self.saturated = False

    def limit_integral(self, K_xi: np.ndarray) -> None:
        """Clamp |xi_i| so that the integral's own wrench |K_xi,ii xi_i| stays within its share."""
        diag = np.abs(np.diag(np.asarray(K_xi, dtype=float)))
        share = self.design.integral_share * self.envelope
        self.xi_limit = np.where(diag > 0.0, share / np.maximum(diag, 1e-300), np.inf).tolist()

    def _reset(self, x0: np.ndarray) -> None:
        self.xi = [0.0] * 6
        self._pending_e1 = None
        self.saturated = False
        self.clock.reset()
        self.feedforward.reset()
        self._reset_law()

    def _reference(self, eta_ref: np.ndarray, nu_ref: np.ndarray, heading_xy: np.ndarray) -> tuple[list, list]:
        """(eta_r, nu_r) as floats: auv_control.reference_state's x_ref under this law's options."""
        eta_r = eta_ref.tolist()
        options = self.reference_options
        if options.heading == "authors":
            eta_r[5] = authors_heading(float(heading_xy[0]), float(heading_xy[1]), options.heading_center)
        return eta_r, nu_ref.tolist() if options.velocity == "feedforward" else [0.0] * 6

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        h = self.clock.step(t)
        if self._pending_e1 is not None and h > 0.0:
            if not self.saturated:  # conditional integration: no windup against a saturated thruster
                self.xi = [c if (d := a + h * b) > c else (-c if d < -c else d)  # min(max(d, -c), c), fewer calls
                           for a, b, c in zip(self.xi, self._pending_e1, self.xi_limit)]
            self._integrate_law(h)
        eta_r, nu_r = self._reference(eta_ref, nu_ref, heading_xy)
        self.x_meas, self.x_list = x_meas, x_meas.tolist()
        e, tau_ff = self.feedforward.error_and_wrench(self.x_list, eta_r, nu_r, h)
        tau_ff = np.array(tau_ff)
        tau_c, internals = self._feedback(self.xi + e, tau_ff)
        f = self._allocate(tau_c)
        self.saturated = self.allocator.last_saturated
        self._saturated = (tau_c, (f, self.saturate.T.dot(f)))  # update() uses this allocation
        self._pending_e1 = e[:6]
        self._after_output(self.saturated)
        internals["x_ref"] = np.array(eta_r + nu_r)
        internals["tau_ff"] = tau_ff
        return tau_c, internals

    # ---------------------------------------------------------------------------- law hooks
    @abc.abstractmethod
    def _feedback(self, z: list[float], tau_ff: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        """tau_c = tau_ff + tau_fb (6,) and labelled internals from z = [xi; e_1; e_2] (18 floats)."""

    def _reset_law(self) -> None:
        """Restart the law's own state (adaptive gains, reference model)."""

    def _integrate_law(self, h: float) -> None:
        """Advance the law's own state over h with what ``_after_output`` stored."""

    def _after_output(self, saturated: bool) -> None:
        """Store what the next ``_integrate_law`` needs (called once per update, after the output)."""


__all__ = ["TrackingController"]
