"""T-S fuzzy reference model of the MRAFC (eq. 33, MODEL.md section 5.3) with its PD command r.

x_m' = sum_i sum_j mu_i mu_j [(A_i - B K_j*)(x_m - x_ref) + B L* r] / (sum mu)^2 with L* = I6 and
r = -[Kp Kd](x_m - x_ref). The double sum factorises exactly into (A(mu) - B K*(mu))(x_m - x_ref)
+ B r with the normalised blends A(mu) = sum mu_i A_i, K*(mu) = sum mu_j K_j*, which is what is
computed (one blend per call instead of 16 products).
"""
from __future__ import annotations

import numpy as np


class FuzzyReferenceModel:
    """Equations of the reference model; the state x_m is held by the controller."""

    def __init__(self, A: np.ndarray, B: np.ndarray, K_star: np.ndarray, kp: float, kd: float) -> None:
        self.A_flat = np.ascontiguousarray(A.reshape(A.shape[0], -1))  # (l, 144)
        self.B = B
        self.K_flat = np.ascontiguousarray(K_star.reshape(K_star.shape[0], -1))  # (l, 72)
        self.kp = kp
        self.kd = kd

    def command(self, e_m: np.ndarray) -> np.ndarray:
        """PD command r (6,) from the model's reference error e_m = x_m - x_ref."""
        return -(self.kp * e_m[:6] + self.kd * e_m[6:])

    def derivative(self, e_m: np.ndarray, mu: np.ndarray, r: np.ndarray) -> np.ndarray:
        """x_m' (12,) for normalised memberships ``mu`` of the model's yaw."""
        A_mix = (mu @ self.A_flat).reshape(12, 12)
        K_mix = (mu @ self.K_flat).reshape(6, 12)
        return A_mix @ e_m + self.B @ (r - K_mix @ e_m)
