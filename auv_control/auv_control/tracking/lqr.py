"""Tracking LQR: tau_c = tau_ff - K z, K = R^-1 B^T S from the error model with Bryson's weights.

``bandwidth_limited_lqr``: Bryson's rule knows nothing of the sample rate. On a light vehicle with
strong thrusters (BlueROV2 Heavy: 0.37 kg m^2 of yaw inertia, 30 N m of yaw authority) it places
poles at ~800 rad/s, which a 200 Hz (let alone 20 Hz) explicit loop cannot follow; the axis that
owns the fastest pole has its R raised (x4 a pass) until every pole is below max_bandwidth.

The ARE (A^T S + S A - S B R^-1 B^T S + Q = 0) is solved on design.error_model's 18-state error
system, so the gain has integral action on every pose axis; weights from TrackingDesign and the
vehicle's thrust envelope (design.bryson_weights), slowed where a pole would be faster than the
loop can follow (bandwidth_limited_lqr). Nothing depends on a design heading: the error
is in the body frame.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from auv_control.lqr import lqr
from auv_control.tracking.base import TrackingController
from auv_control.tracking.design import bryson_weights


def bandwidth_limited_lqr(A: np.ndarray, B: np.ndarray, Q: np.ndarray, R: np.ndarray,
                          max_bandwidth: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(K, S, eigs, R_used): lqr(A, B, Q, R) with the R of each axis that owns a closed-loop pole
    faster than ``max_bandwidth`` (rad/s) raised until none is (module docstring)."""
    R = np.array(R, dtype=float)
    for _ in range(200):
        K, S, eigs = lqr(A, B, Q, R)
        fastest = int(np.argmax(np.abs(eigs)))
        if abs(eigs[fastest]) <= max_bandwidth:
            return K, S, eigs, R
        _, vectors = np.linalg.eig(A - B @ K)
        # the axis whose (R-weighted) command carries the fast mode most
        axis = int(np.argmax(np.abs(K @ vectors[:, fastest]) * np.sqrt(np.diag(R))))
        R[axis, axis] *= 4.0
    raise ValueError(f"no LQR design with every pole below {max_bandwidth} rad/s (R grew 4^200)")


class TrackingLqr(TrackingController):
    """The ``design: tracking`` LQR (config: auv_control.lqr.LqrConfig.tracking)."""

    name = "lqr"

    def __init__(self, vehicle: Any, config: Any) -> None:
        super().__init__(vehicle, config.tracking, config.reference)
        self.config = config
        self.Q, R = bryson_weights(config.tracking, self.envelope)
        self.K, self.S, self.closed_loop_eigs, self.R = bandwidth_limited_lqr(
            self.A, self.B, self.Q, R, config.tracking.max_bandwidth)
        self.limit_integral(self.K[:, :6])
        self._neg_K = -self.K  # (-K) z is -(K z) bit for bit

    def _feedback(self, z: list[float], tau_ff: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        tau_c = self._neg_K.dot(np.array(z, dtype=float))  # dtype given: a cheaper conversion than dot's own
        tau_c += tau_ff
        return tau_c, {}
