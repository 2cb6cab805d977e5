"""The authors' MRAC variant (MODEL.md section 5.2): the MRAC law driving the LINEAR design model.

x_p' = A_3 x_p + B u + B tau_ext (psi = 0 model), explicit Euler, the plant update of step k uses
the saturated u of step k-1, y = eta_p (+ noise), and the reported RMS is over |e| of the previous
step (e = y_m - z, the reference-model output error), which is why Table I shows ~1e-4. This is a
check of the law, not a controller of the AUV.

Three readings of MODEL.md make this variant follow the published MRAC rows (see the defaults below);
with them and the reference generator advancing s_check by each step's time difference (see
``tests/control/test_reproduction.py``) every entry of the MRAC rows of Tables I and II rounds to the
published value, as MODEL.md 5.2 reports for its own check:
  - the compensator is driven by the SATURATED u: the authors saturate inside each controller
    (MODEL.md section 2), so the u the law outputs, and the compensator's input s' = (-s + u)/tau_f,
    is T sat(T^-1 u). With the demanded u the compensator output absorbs the wave and e stays at
    4e-4 in Table II, where the paper has 5.4 (diverged);
  - the parallel compensator is part of the augmented plant G_a = G_p + R_p (eq. 29), so it is
    advanced together with the plant, by the same u of step k-1. This extra step in the fast
    u -> s -> r_p -> e loop (loop gain ~ rho^T T rho dh dt / tau_f, growing with |u_m|^2 as the
    vehicle descends) makes the loop chatter in the last seconds of the spiral, which is the
    MRAC behaviour the paper describes for Fig. 4 ("a chattering effect ... in the final part of
    the trajectory without causing instability") and which dominates its Table I row;
  - the integral gain is advanced before the output is formed (``gain_update="before_output"``):
    K_I(k+1) = K_I(k) + dt e_k rho_k^T T, then u_k = (K_P(k) + K_I(k+1)) rho_k, the order of an
    explicit-Euler script that updates K_I and then computes u. Deferring the K_I step to the next
    call (``"deferred"``, how ``MracController`` integrates) leaves the chatter-dominated Table I
    entries several percent to 2x off.
"""
from __future__ import annotations

from typing import Any, Callable, Literal

import numpy as np

from auv_control.controller_interface import SaturatedAllocation
from auv_control.design_models import DesignModels
from auv_control.mrac import MracConfig, MracLaw
from auv_control.reference_state import reference_state

GainUpdate = Literal["before_output", "deferred"]


def authors_mrac_config() -> MracConfig:
    """The law's settings for this variant: the authors' gains, compensator on the saturated u (the default)."""
    return MracConfig()


def authors_linear_mrac(models: DesignModels, allocation: Any, eta_ref: np.ndarray, dt: float, x0: np.ndarray,
                        config: MracConfig | None = None, rule: int = 2,
                        tau_ext: Callable[[float], np.ndarray] | None = None,
                        noise: Callable[[int], np.ndarray] | None = None,
                        compensator_with_plant: bool = True,
                        gain_update: GainUpdate = "before_output") -> dict[str, np.ndarray]:
    """Run the variant over all samples of ``eta_ref`` (N, 6); returns per-axis ``rms_e`` (6,), the
    error history ``e`` (N, 6) as logged (previous step's |e|) and the plant states ``x_p`` (N, 12).

    ``config=None`` uses ``authors_mrac_config()`` (compensator on the saturated u).
    ``compensator_with_plant=True`` advances the compensator with the plant, by the u of step k-1
    (the augmented plant of eq. 29); False advances it with the law's other states (x_m, K_I) by
    the u of step k.
    """
    config = config or authors_mrac_config()
    A, B = models.A[rule], models.B
    law = MracLaw(config)
    law.reset(np.asarray(x0, dtype=float))
    sat = SaturatedAllocation(allocation)
    n = eta_ref.shape[0]
    x_p = np.array(x0, dtype=float)
    u_prev = np.zeros(6)
    comp_prev = np.zeros(6)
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
        if gain_update == "before_output":
            law.K_I = law.K_I + dt * law.derivatives(e, rho, u_m, zero)[2]
            u = law.output(y, u_m)[0]  # same e and rho (they do not depend on K_I), u with K_I(k+1)
        tau = sat(u)[1]
        u_comp = u if config.compensator_input == "demanded" else tau
        xm_dot, s_dot, k_dot = law.derivatives(e, rho, u_m, comp_prev if compensator_with_plant else u_comp)
        if gain_update == "before_output":
            k_dot = np.zeros_like(k_dot)  # already applied
        law.integrate(dt, (xm_dot, s_dot, k_dot))
        comp_prev = u_comp
        w = zero if tau_ext is None else tau_ext(t)
        X[k] = x_p
        x_p = x_p + dt * (A @ x_p + B @ (u_prev + w))
        u_prev = tau
        E[k] = np.abs(e_prev)
        e_prev = e
    return {"rms_e": np.sqrt(np.mean(E ** 2, axis=0)), "e": E, "x_p": X}
