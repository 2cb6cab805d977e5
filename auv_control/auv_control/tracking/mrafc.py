"""Tracking MRAFC: eq. 33-38 of the paper on the body-frame error, with the model feed-forward and
integral action.

    reference model   z_m' = (A - B K* - B K_r) z_m,  r = -K_r z_m,  K_r = [kp I6, kd I6]   (eq. 33)
    control           tau_c = tau_ff - K_xi xi + sum_j mu_j [-K_j z + L_j r]                 (eq. 34 + integral)
    adaptive laws     K_j' =  g mu_j sgn(L_j) B^T P e z^T,  L_j' = -g mu_j sgn(L_j) B^T P e r^T   (eq. 37-38)
with z = [e_1; e_2] (12,) the body-frame error, e = z - z_m, z_m = z at the first step, K_j(0) = K*,
L_j(0) = I6, A, B the 12-state error model (design.error_model without the integral) and xi' = e_1
the base class's integral (frozen while saturated, clamped by ``limit_integral(K_xi)``).

K* and P come from our certified vehicle-parallel LMI (lmi_synthesis, gains: lmi); in body-frame
error coordinates the four vertex models coincide, so every rule starts from the same K* and the
yaw rules schedule the adaptation: rule j learns what the vehicle needs while heading near psi_j
(memberships of the wrapped measured yaw). P is scaled to trace 12 (an LMI fixes P only up to
scale; X >= I makes the synthesis' P = X^-1 small), and ``adaptation_gain`` g (1/s) sets the rate.

Integral gain (``integral_gain``): K_xi = S^-1 / T_i, S = -E_1 (A - B K*)^-1 B the static compliance
(constant wrench -> e_1) of the K* loop. Quasi-statically xi' = e_1 = S (d - K_xi xi) = (S^-1 d - xi) / T_i:
the integral learns a constant wrench offset d (current, buoyancy, a weak thruster) with time constant
T_i, and at any equilibrium e_1 = 0. T_i is the point of a 1-100 s log grid where the 18-state loop
[xi; z] decays fastest (paper AUV 7.2 s, decay 0.148 1/s; BlueROV2 Heavy 8.3 s). The Bryson LQR's own
integral block K[:, :6] with K* is unstable (eigenvalue +0.06 1/s on the paper AUV, +0.07 on the ROV):
it was designed for the LQR's 4-8x stiffer pose gains. The adaptive laws keep the 12-state e: the
integral removes what is constant, the adaptation what the 12-state model-following error still shows
(docs/controllers.md has both measured).
As in auv_control.mrafc, rule j's gains are one 6 x 18 block G_j = [L_j | K_j], so eq. 34 is
(sum_j mu_j G_j) [r; -z] and eq. 37-38 are G_j' = g sgn_j mu_j (-B^T P e) [r; -z]^T.
Speed: one product Y [z_m; z; xi] gives every Am_j z_m, r, -z, -K_xi xi and -B^T P e of a step
(tests/control/test_tracking_fast.py checks the step against the matrix form of these equations).
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from auv_control.design_models import design_models
from auv_control.gain_sources import resolve_gains
from auv_control.memberships import yaw_memberships_deg
from auv_control.mrafc import GAIN_WIDTH, RuleGains, definiteness_signs, rule_matrices
from auv_control.tracking.base import TrackingController

_DEG = 180.0 / math.pi


def rule_weights(psi: float) -> list[float]:
    """Normalised memberships of the four rules at a yaw wrapped to (-pi, pi] (floats)."""
    m = yaw_memberships_deg(math.atan2(math.sin(psi), math.cos(psi)) * _DEG)
    s = m[0] + m[1] + m[2] + m[3]
    return [m[0] / s, m[1] / s, m[2] / s, m[3] / s]


#: integral times (s) the MRAFC's integral design chooses from (log grid, 1-100 s)
INTEGRAL_TIMES = np.logspace(0.0, 2.0, 101)


def integral_gain(A: np.ndarray, B: np.ndarray, K: np.ndarray) -> tuple[np.ndarray, float, float]:
    """(K_xi, T_i, decay): K_xi = S^-1 / T_i with S = -E_1 (A - B K)^-1 B the static compliance
    (wrench -> e_1) of the 12-state loop, T_i on INTEGRAL_TIMES maximising the decay rate of the
    18-state loop [xi; z]' = [[0, E_1], [-B K_xi, A - B K]] [xi; z] (module docstring)."""
    A_cl = A - B @ K
    S_inv = np.linalg.inv(-np.linalg.solve(A_cl, B)[:6])
    n = A.shape[0]
    loop = np.zeros((n + 6, n + 6))
    loop[:6, 6:12] = np.eye(6)
    loop[6:, 6:] = A_cl
    decays = []
    for T_i in INTEGRAL_TIMES:
        loop[6:, :6] = -B @ S_inv / T_i
        decays.append(-np.linalg.eigvals(loop).real.max())
    best = int(np.argmax(decays))
    return S_inv / INTEGRAL_TIMES[best], float(INTEGRAL_TIMES[best]), float(decays[best])


class TrackingMrafc(RuleGains, TrackingController):
    """The ``design: tracking`` MRAFC (config: auv_control.mrafc.MrafcConfig)."""

    name = "mrafc"

    def __init__(self, vehicle: Any, config: Any) -> None:
        super().__init__(vehicle, config.tracking, config.reference)
        self.config = config
        self.models = design_models(vehicle)
        self.gains, self.certificate = resolve_gains(config.gains, config.lmi, self.models)
        # each rule's gain in vehicle-parallel (= body-frame for a level vehicle) error coordinates
        self.K_star = np.stack([K @ self.models.vehicle_parallel_transform(p)
                                for K, p in zip(self.gains.K, self.gains.rule_yaws)])
        self.n_rules = n = self.K_star.shape[0]
        A, B = self.A[6:, 6:], self.B[6:]
        parts = rule_matrices(np.broadcast_to(A, (n, 12, 12)), B, self.K_star, config.kp, config.kd)
        self._W, self._G_star, self._norm_selector = parts.W, parts.G_star, parts.norm_selector
        P = np.asarray(self.gains.P, dtype=float)
        self.P = P * (12.0 / np.trace(P))
        self._neg_BtP = -(B.T @ self.P)
        # K*: the rules' gains coincide here for the LMI gains (module docstring); their mean otherwise
        self.K_xi, self.integral_time, self.integral_decay = integral_gain(A, B, self.K_star.mean(axis=0))
        self.limit_integral(self.K_xi)
        # one product per step: y = Y [z_m; z; xi] = [Am_1 z_m; ..; Am_n z_m; r; -z; -K_xi xi; -B^T P (z - z_m)],
        # into a buffer whose parts are views made once (a view or reshape per step costs as much as a product)
        rows, m = self._W.shape[0], self._W.shape[0] - 6
        self._Y = np.zeros((rows + 24, 30))
        self._Y[:rows, :12] = self._W
        self._Y[rows:rows + 12, 12:24] = -np.eye(12)
        self._Y[rows + 12:rows + 18, 24:] = -self.K_xi
        self._Y[rows + 18:, :12], self._Y[rows + 18:, 12:24] = -self._neg_BtP, self._neg_BtP
        self._y = np.empty(rows + 24)
        self._Am_zm, self._zeta, self._tau_xi = self._y[:m].reshape(n, 12), self._y[m:m + 18], self._y[m + 18:m + 24]
        self._v_column, self._zeta_row = self._y[m + 24:, None], self._zeta[None, :]
        self._G_mix = np.empty((6, 18))  # sum_j mu_j G_j
        self._G_mix_flat = self._G_mix.reshape(GAIN_WIDTH)
        # rank-one products as (k, 1) x (1, m) matrix products (half the cost of np.multiply.outer,
        # the same products): G_j' = w_j G_dir, G_dir = (-B^T P e) [r; -z]^T
        self._G_dir = np.empty((1, GAIN_WIDTH))
        self._G_dir_view = self._G_dir.reshape(6, 18)
        self._G_step = np.empty((n, GAIN_WIDTH))
        self._dev = np.empty((n, GAIN_WIDTH))
        # w_j = (g sgn_j) mu_j as a column (numpy's products are the floats' own), and h w
        self._w, self._hw = np.empty((n, 1)), np.empty((n, 1))
        self._w_flat = self._w[:, 0]
        self._reset_law()

    def _reset_law(self) -> None:
        n = self.n_rules
        self._G = self._G_star.copy()
        self._set_signs([1.0] * n)
        self._K_dev_norm = np.zeros(n)
        self._L_dev_norm = np.zeros(n)
        self.z_m: np.ndarray | None = None
        self._pending: tuple[np.ndarray, list[float] | None] | None = None

    def _set_signs(self, sgn: list[float]) -> None:
        self.sgn = sgn
        g = self.config.adaptation_gain
        self._g_sgn = np.array([g * s for s in sgn])

    def _integrate_law(self, h: float) -> None:
        if self._pending is None or self.z_m is None:
            return
        zm_dot, w = self._pending
        self.z_m = self.z_m + h * zm_dot
        if w is not None:
            self._G += np.multiply(w, h, out=self._hw).dot(self._G_dir, self._G_step)
            dev = np.subtract(self._G, self._G_star, out=self._dev)
            sq = np.multiply(dev, dev, out=dev).dot(self._norm_selector)  # (n, 2): ||L_j - I||^2, ||K_j - K*||^2
            norms = np.sqrt(sq)
            self._L_dev_norm, self._K_dev_norm = norms[:, 0], norms[:, 1]
            if max(sq[:, 0].tolist()) >= 1.0:  # ||L_j - I||_F < 1 keeps L_j > 0 (Weyl)
                self._set_signs(definiteness_signs(self.L, np.array(self.sgn)).tolist())

    def _feedback(self, z: list[float], tau_ff: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        if self.z_m is None:
            self.z_m = np.array(z[6:])
        self._mu = mu = np.array(rule_weights(self.x_list[5]))
        self._Y.dot(np.array(self.z_m.tolist() + z[6:] + z[:6], dtype=float), self._y)  # __init__: every product of the step
        mu.dot(self._G, self._G_mix_flat)
        tau_c = self._G_mix.dot(self._zeta)  # eq. 34 on [r; -z]
        tau_c += self._tau_xi  # -K_xi xi
        tau_c += tau_ff
        return tau_c, {"x_m": self.z_m, "mu_plant": mu, "K_dev_norm": self._K_dev_norm,
                       "L_dev_norm": self._L_dev_norm}

    def _after_output(self, saturated: bool) -> None:
        zm_dot = self._mu.dot(self._Am_zm)  # eq. 33
        w = None
        if self.config.adaptation_gain > 0.0 and not saturated:  # eq. 37-38
            self._v_column.dot(self._zeta_row, self._G_dir_view)
            np.multiply(self._g_sgn, self._mu, out=self._w_flat)
            w = self._w
        self._pending = (zm_dot, w)
