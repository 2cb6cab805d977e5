"""Helper of the controller tests: drive a linear design model with a controller (explicit Euler)."""
from __future__ import annotations

import numpy as np


def simulate_linear(A: np.ndarray, B: np.ndarray, controller, x0: np.ndarray, eta_ref: np.ndarray,
                    dt: float = 0.005, n: int = 4000) -> np.ndarray:
    """Drive x' = A x + B tau (tau = the controller's achieved, saturated wrench) by explicit Euler."""
    x = x0.copy()
    controller.reset(x)
    xs = np.zeros((n, 12))
    zero = np.zeros(6)
    for k in range(n):
        xs[k] = x
        out = controller.update(k * dt, x, eta_ref, zero)
        x = x + dt * (A @ x + B @ out.tau)
    return xs
