"""The authors' MRAC variant (MODEL.md section 5.2): the MRAC law driving the LINEAR design model.

x_p' = A_3 x_p + B u + B tau_ext (psi = 0 model), explicit Euler, the plant update of step k uses
the saturated u of step k-1, y = eta_p (+ noise), and the reported RMS is over |e| of the previous
step (e = y_m - z, the reference-model output error), which is why Table I shows ~1e-4. This is a
check of the law, not a controller of the AUV.
"""
from __future__ import annotations

from typing import Any, Callable

import numpy as np

from auv_control.controller_interface import SaturatedAllocation
from auv_control.design_models import DesignModels
from auv_control.mrac import MracConfig, MracLaw
from auv_control.reference_state import reference_state


def authors_linear_mrac(models: DesignModels, allocation: Any, eta_ref: np.ndarray, dt: float, x0: np.ndarray,
                        config: MracConfig | None = None, rule: int = 2,
                        tau_ext: Callable[[float], np.ndarray] | None = None,
                        noise: Callable[[int], np.ndarray] | None = None) -> dict[str, np.ndarray]:
    """Run the variant over all samples of ``eta_ref`` (N, 6); returns per-axis ``rms_e`` (6,), the
    error history ``e`` (N, 6) as logged (previous step's |e|) and the plant states ``x_p`` (N, 12)."""
    config = config or MracConfig()
    A, B = models.A[rule], models.B
    law = MracLaw(config)
    law.reset(np.asarray(x0, dtype=float))
    sat = SaturatedAllocation(allocation)
    n = eta_ref.shape[0]
    x_p = np.array(x0, dtype=float)
    u_prev = np.zeros(6)
    e_prev = np.zeros(6)
    E = np.zeros((n, 6))
    X = np.zeros((n, 12))
    zero = np.zeros(6)
    for k in range(n):
        t = k * dt
        y = x_p[:6] if noise is None else x_p[:6] + noise(k)
        xy = law.x_m[:2] if config.heading_position == "model" else y[:2]
        u_m = reference_state(eta_ref[k], zero, config.reference, xy)[:6]
        u, e, rho = law.output(y, u_m)
        tau = sat(u)[1]
        law.integrate(dt, law.derivatives(e, rho, u_m, u if config.compensator_input == "demanded" else tau))
        w = zero if tau_ext is None else tau_ext(t)
        X[k] = x_p
        x_p = x_p + dt * (A @ x_p + B @ (u_prev + w))
        u_prev = tau
        E[k] = np.abs(e_prev)
        e_prev = e
    return {"rms_e": np.sqrt(np.mean(E ** 2, axis=0)), "e": E, "x_p": X}
