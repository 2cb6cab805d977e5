"""Tracking MRAC: the tracking LQR as baseline plus a robust adaptive augmentation (Lavretsky & Wise,
"Robust and Adaptive Control", 2013, ch. 9-11).

    error reference model   z_m' = A_m z_m,  A_m = A - B K,  z_m = z at the first step
    control                 tau_c = tau_ff - K z - Theta^T Phi,   Phi = [z / z_tol; 1]   (19,)
    adaptive law            Theta' = gamma Proj(Theta, Phi (K e)^T),   e = z - z_m

K, S are the tracking LQR's: S solves the Lyapunov equation of A_m (A_m^T S + S A_m = -(Q + K^T R K)),
so Phi e^T S B R^-1 = Phi (K e)^T is the standard law Gamma Phi e^T P B weighted by R^-1 (a valid
Lyapunov choice), and K e is the force the baseline would add for the model-following error:
gamma (1/s) says how fast the augmentation takes it over. Robustness: Proj keeps each column of
Theta (one axis) inside ||theta_i|| <= adaptive_share tau_max_i (Lavretsky's smooth projection,
tolerance epsilon; the Euler step is then clipped onto the ball), sigma-modification (-sigma
Theta) is optional, and adaptation is frozen while a thruster saturates (the error is then not the
baseline's to correct).
"""
from __future__ import annotations

import math
from operator import truediv
from typing import Any

import numpy as np

from auv_control.tracking.base import TrackingController
from auv_control.tracking.design import RobustAdaptation, bryson_weights
from auv_control.tracking.lqr import bandwidth_limited_lqr


def smooth_projection(theta: np.ndarray, y: np.ndarray, bound: np.ndarray, eps: float) -> np.ndarray:
    """Proj(theta_i, y_i) per column i (Lavretsky & Wise 2013, eq. 11.24): y_i unchanged inside the
    ball (1 + eps)^-1/2 bound_i, its outward part removed progressively up to ||theta_i|| = bound_i."""
    sq = np.einsum("ij,ij->j", theta, theta)
    f = ((1.0 + eps) * sq - bound ** 2) / (eps * bound ** 2)
    grad_dot_y = np.einsum("ij,ij->j", theta, y)
    active = (f > 0.0) & (grad_dot_y > 0.0)
    if not active.any():
        return y
    out = y.copy()
    scale = np.where(active, f * grad_dot_y / np.maximum(sq, 1e-300), 0.0)
    out -= theta * scale
    return out


def clip_columns(theta: np.ndarray, bound: np.ndarray) -> np.ndarray:
    """theta with every column longer than its bound scaled back onto the ball: an explicit Euler
    step of the projected law can overshoot the continuous-time bound by O(h)."""
    norms = np.sqrt(np.einsum("ij,ij->j", theta, theta))
    over = norms > bound
    if not over.any():
        return theta
    return theta * np.where(over, bound / np.maximum(norms, 1e-300), 1.0)


class TrackingMrac(TrackingController):
    """The ``design: tracking`` MRAC (config: auv_control.mrac.MracConfig.tracking, .adaptation).

    One step in few numpy calls (the same equations; tests/control/test_tracking_fast.py checks them
    against the matrix form of ``smooth_projection`` and ``clip_columns``):
    - theta_i . y_i = (K e)_i (Theta^T Phi)_i, so the projection needs only the column norms
      ||theta_i||^2 (kept from the last step) and the output's Theta^T Phi;
    - the step Theta + h gamma Proj(Theta, Phi (K e)^T) is Theta + Phi (h gamma K e)^T -
      Theta diag(h gamma c_i) with c_i the projection's scale of column i (0 inside the ball);
    - one product [K; A_m] z_m gives K z_m and the reference model's z_m'.
    Phi, [K z_m; A_m z_m] and the outer product live in buffers written in place (a step reads what
    the last one wrote before overwriting it): the elementwise arithmetic is numpy's, the same IEEE
    operations in the same order as on floats, without building arrays from lists each step.
    """

    name = "mrac"

    def __init__(self, vehicle: Any, config: Any) -> None:
        super().__init__(vehicle, config.tracking, config.reference)
        self.config = config
        self.adaptation: RobustAdaptation = config.adaptation
        Q, R = bryson_weights(config.tracking, self.envelope)
        self.K, self.S, _, _ = bandwidth_limited_lqr(self.A, self.B, Q, R, config.tracking.max_bandwidth)
        self.A_m = self.A - self.B @ self.K
        self.limit_integral(self.K[:, :6])
        self.regressor_scale = 1.0 / config.tracking.error_tolerances()
        self.theta_bound = self.adaptation.adaptive_share * self.envelope
        self._K_Am = np.vstack((self.K, self.A_m))
        self._bound_sq = (self.theta_bound ** 2).tolist()
        self._ones = np.ones(19)
        self._phi = np.ones(19)  # Phi = [z / z_tol; 1]: the head is written each step
        self._phi_head, self._phi_column = self._phi[:18], self._phi[:, None]
        self._products = np.empty(24)  # [K z_m; A_m z_m]
        self._K_zm, self._zm_dot = self._products[:6], self._products[6:]
        self._rate_ke, self._row, self._outer = np.empty((1, 6)), np.empty((1, 6)), np.empty((19, 6))
        self._reset_law()

    def _reset_law(self) -> None:
        self.Theta = np.zeros((19, 6))
        self._column_sq = [0.0] * 6  # ||theta_i||^2 of the current Theta
        self._theta_norm = np.zeros(1)  # ||Theta||_F, the internal
        self._near_rim = False
        self.z_m: np.ndarray | None = None
        self._pending: tuple[np.ndarray, list | None] | None = None  # (z_m', decay or None if frozen)

    def _integrate_law(self, h: float) -> None:
        if self._pending is None or self.z_m is None:
            return
        zm_dot, step = self._pending
        self.z_m = self.z_m + h * zm_dot
        if step is not None:
            decay = step[0]  # Theta' = Phi (gamma K e)^T - Theta diag(decay)
            np.multiply(self._rate_ke, h, out=self._row)
            theta = self.Theta + self._phi_column.dot(self._row, self._outer)
            if decay is not None:
                theta -= self.Theta * [h * c for c in decay]
            sq = self._ones.dot(theta * theta).tolist()
            peak = max(map(truediv, sq, self._bound_sq))  # max ||theta_i||^2 / bound_i^2
            if peak > 1.0:
                theta = clip_columns(theta, self.theta_bound)
                sq = self._ones.dot(theta * theta).tolist()
            self.Theta, self._column_sq = theta, sq
            self._theta_norm = np.array([math.sqrt(sum(sq))])
            # a column may be on the projection's rim ((1 + eps) ||theta_i||^2 > bound_i^2): a gate with
            # a margin, the exact test is _after_output's
            self._near_rim = peak * (1.0 + self.adaptation.projection_tolerance) > 1.0 - 1e-9

    def _feedback(self, z: list[float], tau_ff: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        z = np.array(z, dtype=float)
        if self.z_m is None:
            self.z_m = z
        np.multiply(z, self.regressor_scale, out=self._phi_head)
        self._kz = kz = self.K.dot(z)
        self._theta_phi = theta_phi = self._phi.dot(self.Theta)
        tau_c = tau_ff - (kz + theta_phi)  # tau_ff + (-K z - Theta^T Phi): -a - b is -(a + b) in IEEE arithmetic
        return tau_c, {"x_m": self.z_m, "Theta_norm": self._theta_norm}

    def _after_output(self, saturated: bool) -> None:
        self._K_Am.dot(self.z_m, self._products)
        step = None
        a = self.adaptation
        if not saturated and a.rate > 0.0:
            ke = self._kz - self._K_zm  # K e, e = z - z_m
            decay = None
            if self._near_rim:
                eps = a.projection_tolerance
                for i, (sq, b2, k_e, t_p) in enumerate(zip(self._column_sq, self._bound_sq, ke.tolist(),
                                                           self._theta_phi.tolist())):
                    grad_dot_y = k_e * t_p
                    f = ((1.0 + eps) * sq - b2) / (eps * b2)
                    if f > 0.0 and grad_dot_y > 0.0:  # outward on the projection's rim (smooth_projection)
                        decay = decay or [0.0] * 6
                        decay[i] = a.rate * f * grad_dot_y / max(sq, 1e-300)
            if a.sigma > 0.0:
                decay = [c + a.sigma for c in decay or [0.0] * 6]
            np.multiply(ke, a.rate, out=self._rate_ke)
            step = (decay,)
        self._pending = (self._zm_dot, step)
