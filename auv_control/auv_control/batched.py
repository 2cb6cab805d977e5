"""The authors' LQR, MRAC and MRAFC (``design: paper``) for B independent runs at once: x_meas (B, 12) ->
thrusts (B, n_thrusters), and the stacked products every batched law uses (the tracking laws':
auv_control.tracking.batched; why a second form of each law: its docstring).

Each class is built from the scalar controller of the same configuration (its gains, design models,
options) and repeats the scalar ``_update`` step by step on stacked arrays: the 2-D products of the
scalar code become stacked matmuls (B, m, n) @ (B, n, 1), which numpy evaluates as one BLAS gemv per
run, and the authors' heading uses math.atan2 per run, so each run's numbers are those of its scalar
controller (tests/sweep compares them). Internal states are integrated by the same deferred explicit
Euler (auv_control.controller_interface.EulerClock); only x_ref is reported as an internal.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from auv_control.controller_interface import EulerClock, SaturatedAllocation
from auv_control.lqr import LqrController
from auv_control.mrac import MracController
from auv_control.mrafc import GAIN_WIDTH, MrafcController, definiteness_signs, rule_matrices
from auv_control.reference_state import ReferenceOptions

_DEG = 180.0 / math.pi  # as auv_control.mrafc / memberships
_SLOPE = 1.0 / 89.0  # the 89-degree ramps of auv_control.memberships


@dataclass
class BatchedOutput:
    """One control step of B runs: tau_c (B, 6) demanded, thrusts (B, n_thrusters) saturated, x_ref (B, 12)."""

    tau_c: np.ndarray
    thrusts: np.ndarray
    x_ref: np.ndarray


class BatchedController(Protocol):
    name: str

    def reset(self, x0: np.ndarray) -> None: ...

    def update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
               heading_xy: np.ndarray | None = None) -> BatchedOutput: ...


class _Broadcasts:
    """Stacked read-only views (B, m, n) of shared matrices, made once per (matrix, B)."""

    def __init__(self) -> None:
        self._views: dict[tuple[int, int], tuple[np.ndarray, np.ndarray]] = {}

    def __call__(self, A: np.ndarray, n: int) -> np.ndarray:
        key = (id(A), n)
        hit = self._views.get(key)
        if hit is None or hit[0] is not A:
            hit = (A, np.broadcast_to(A, (n,) + A.shape))
            self._views[key] = hit  # keeps A alive, so its id is not reused
        return hit[1]


_BROADCASTS = _Broadcasts()


def matvec(A: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Per-run A @ v: A (m, n) shared or (B, m, n), v (B, n) -> (B, m), one gemv per run."""
    if A.ndim == 2:
        A = _BROADCASTS(A, v.shape[0])
    return (A @ v[:, :, None])[:, :, 0]


def vecmat(u: np.ndarray, A: np.ndarray) -> np.ndarray:
    """Per-run u @ A: u (B, m), A (m, n) shared or (B, m, n) -> (B, n)."""
    if A.ndim == 2:
        A = _BROADCASTS(A, u.shape[0])
    return (u[:, None, :] @ A)[:, 0, :]


def atan2_each(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """math.atan2 per element (numpy's arctan2 can differ from libm's in the last bit)."""
    return np.fromiter(map(math.atan2, a.tolist(), b.tolist()), dtype=float, count=a.size)


def reference_states(eta_ref: np.ndarray, nu_ref: np.ndarray, options: ReferenceOptions,
                     heading_xy: np.ndarray) -> np.ndarray:
    """(B, 12) auv_control.reference_state for each run's heading position heading_xy (B, 2)."""
    n = heading_xy.shape[0]
    x_ref = np.zeros((n, 12))
    x_ref[:, :6] = eta_ref
    if options.heading == "authors":
        cx, cy = options.heading_center
        x_ref[:, 5] = atan2_each(cx - heading_xy[:, 0], heading_xy[:, 1] - cy)
    if options.velocity == "feedforward":
        x_ref[:, 6:] = nu_ref
    return x_ref


def normalized_memberships(psi: np.ndarray) -> np.ndarray:
    """(B, 4) auv_control.memberships.normalized_yaw_memberships of each yaw (rad).

    Each triangle's two branches as max(0, min(rising, falling)): on the scalar's rising branch the
    rising value is the smaller one (subtraction and the positive slope are monotone in rounding),
    outside the support both clip to 0, so the values are the scalar's; tests/sweep checks a dense grid.
    """
    d = psi * _DEG
    a = np.abs(d)
    mu1 = np.where(a >= 180.0, 1.0, np.maximum(0.0, (a - 91.0) * _SLOPE))
    mu2 = np.maximum(0.0, np.minimum((d - 1.0) * _SLOPE, (179.0 - d) * _SLOPE))
    mu3 = np.maximum(0.0, np.minimum((d + 89.0) * _SLOPE, (89.0 - d) * _SLOPE))
    mu4 = np.maximum(0.0, np.minimum((d + 179.0) * _SLOPE, (-1.0 - d) * _SLOPE))
    out = np.stack([mu1, mu2, mu3, mu4], axis=1)
    s = mu1 + mu2 + mu3 + mu4
    return out / s[:, None]


class _Saturation:
    """(f_sat, tau) = (clip(T^-1 tau_c), T f_sat) per run (auv_control's SaturatedAllocation)."""

    def __init__(self, sat: SaturatedAllocation) -> None:
        self.T, self.T_inv, self.lower, self.upper = sat.T, sat.T_inv, sat.lower, sat.upper

    def __call__(self, tau_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f = np.minimum(np.maximum(matvec(self.T_inv, tau_c), self.lower), self.upper)
        return f, matvec(self.T, f)


class _Batched:
    name = "controller"

    def __init__(self, scalar: Any) -> None:
        self.saturate = _Saturation(scalar.saturate)

    def reset(self, x0: np.ndarray) -> None:
        x0 = np.asarray(x0, dtype=float)
        if x0.ndim != 2 or x0.shape[1] != 12 or not np.all(np.isfinite(x0)):
            raise ValueError(f"x0 must be a finite (B, 12) array, got shape {x0.shape}")
        self._reset(x0.copy())

    def update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
               heading_xy: np.ndarray | None = None) -> BatchedOutput:
        tau_c, x_ref = self._update(float(t), x_meas, np.asarray(eta_ref, dtype=float),
                                    np.asarray(nu_ref, dtype=float), x_meas[:, :2] if heading_xy is None else heading_xy)
        f, _ = self.saturate(tau_c)
        return BatchedOutput(tau_c, f, x_ref)

    def _reset(self, x0: np.ndarray) -> None:
        raise NotImplementedError

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        raise NotImplementedError


class BatchedLqr(_Batched):
    """tau_c = -K (x - x_ref) (eq. 25-26) per run, K of the scalar LqrController."""

    name = "lqr"

    def __init__(self, scalar: LqrController) -> None:
        super().__init__(scalar)
        self.K = np.array(scalar.K)
        self.options = scalar.config.reference

    def _reset(self, x0: np.ndarray) -> None:
        pass

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        x_ref = reference_states(eta_ref, nu_ref, self.options, heading_xy)
        return -matvec(self.K, x_meas - x_ref), x_ref


class BatchedMrac(_Batched):
    """The MRAC law (eq. 27-30, auv_control.mrac.MracLaw) per run: reference model, compensator, K_I."""

    name = "mrac"

    def __init__(self, scalar: MracController) -> None:
        super().__init__(scalar)
        self.config = scalar.config
        law = scalar.law
        self.t_diag, self.wn2, self.two_zeta_wn = law.t_diag, law.wn2, law.two_zeta_wn
        self.clock = EulerClock(self.config.period, self.config.max_step)

    def _reset(self, x0: np.ndarray) -> None:
        n = x0.shape[0]
        self.x_m = np.zeros((n, 12))
        self.x_m[:, :6] = x0[:, :6]
        self.x_m[:, 6:] = x0[:, 6:]
        self.s = np.zeros((n, 6))
        self.K_I = np.zeros((n, 6, 24))
        self.clock.reset()
        self._pending: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = self.clock.step(t)
        if self._pending is not None and h > 0.0:
            d = self._pending
            self.x_m = self.x_m + h * d[0]
            self.s = self.s + h * d[1]
            self.K_I = self.K_I + h * d[2]
        cfg = self.config
        xy = self.x_m[:, :2] if cfg.heading_position == "model" else heading_xy
        x_ref = reference_states(eta_ref, nu_ref, cfg.reference, xy)
        u_m = x_ref[:, :6]
        # MracLaw.output
        e = self.x_m[:, :6] - (x_meas[:, :6] + cfg.dh * self.s)
        rho = np.concatenate((e, self.x_m, u_m), axis=1)
        w = rho * self.t_diag
        wr = (w[:, None, :] @ rho[:, :, None])[:, 0, 0]
        u = matvec(self.K_I, rho) + e * wr[:, None]
        u_comp = self.saturate(u)[1] if cfg.compensator_input == "achieved" else u
        # MracLaw.derivatives
        eta_m, nu_m = self.x_m[:, :6], self.x_m[:, 6:]
        xm_dot = np.concatenate((nu_m, self.wn2 * (u_m - eta_m) - self.two_zeta_wn * nu_m), axis=1)
        s_dot = (u_comp - self.s) / cfg.tau_f
        K_dot = e[:, :, None] * (rho * self.t_diag)[:, None, :]
        self._pending = (xm_dot, s_dot, K_dot)
        return u, x_ref


class BatchedMrafc(_Batched):
    """The MRAFC (eq. 31-38) per run: fuzzy reference model x_m, adaptive [L_j | K_j], rule signs."""

    name = "mrafc"

    def __init__(self, scalar: MrafcController) -> None:
        super().__init__(scalar)
        self.config = scalar.config
        self.n_rules = scalar.n_rules
        # The scalar controller's precomputed rule matrices, built the same way from its public data.
        parts = rule_matrices(scalar.models.A, scalar.models.B, scalar.K_star, self.config.kp, self.config.kd)
        self.W, self.G_star, self.norm_selector = parts.W, parts.G_star, parts.norm_selector
        self.neg_BtP = -np.array(scalar.BtP)
        self.rotate_error = scalar.gains.P_frame == "vehicle_parallel"
        self.clock = EulerClock(self.config.period, self.config.max_step)

    def _reset(self, x0: np.ndarray) -> None:
        b, n = x0.shape[0], self.n_rules
        self.x_m = x0.copy()
        self.G = np.broadcast_to(self.G_star, (b, n, GAIN_WIDTH)).copy()
        self.sgn = np.ones((b, n))
        # Upper bound of ||L_j - I||_F per run and rule: the sum of the rank-1 steps' norms |h w_j| |v| |r|.
        self.L_dev_bound = np.zeros((b, n))
        self._exact = np.zeros(b, dtype=bool)  # runs whose bound reached EXACT_CHECK_FROM
        self.clock.reset()
        self._pending: tuple[np.ndarray, ...] | None = None

    #: From this bound on, ||L_j - I||_F^2 is computed as the scalar law does (below it, < 1 for sure).
    EXACT_CHECK_FROM = 0.5

    def _integrate(self, h: float) -> None:
        xm_dot, w, G_dir, step_norm = self._pending  # type: ignore[misc]
        self.x_m = self.x_m + h * xm_dot
        if w is None or G_dir is None:
            return
        hw = h * w
        self.G += hw[:, :, None] * G_dir[:, None, :]
        # The scalar law computes ||dK_j||, ||dL_j|| every step; only ||dL_j||^2 >= 1 acts (sgn checks).
        self.L_dev_bound += np.abs(hw) * step_norm[:, None]
        self._exact |= self.L_dev_bound.max(axis=1) >= self.EXACT_CHECK_FROM
        for i in np.flatnonzero(self._exact):
            dev = self.G[i] - self.G_star
            sq = np.dot(dev * dev, self.norm_selector)  # (n, 2): ||dL_j||^2, ||dK_j||^2
            if sq[:, 0].max() >= 1.0:  # ||L_j - I||_F >= 1: definiteness decides the sign
                L = self.G[i].reshape(self.n_rules, 6, 18)[:, :, :6].copy()
                self.sgn[i] = definiteness_signs(L, self.sgn[i])
            elif self.sgn[i].min() < 0.0:
                self.sgn[i] = 1.0

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        h = self.clock.step(t)
        if self._pending is not None and h > 0.0:
            self._integrate(h)
        b = x_meas.shape[0]
        x_m = self.x_m
        x_ref = reference_states(eta_ref, nu_ref, self.config.reference, x_m[:, :2])
        # Memberships of the model's and the measured yaw in one call (elementwise: the same numbers).
        mu = normalized_memberships(np.concatenate((x_m[:, 5], x_meas[:, 5])))
        mu_m, mu_p = mu[:b], mu[b:]
        y = matvec(self.W, x_m - x_ref)  # [Am_1 e_m; ..; Am_4 e_m; r]
        xm_dot = vecmat(mu_m, y[:, :48].reshape(b, 4, 12))  # eq. 33
        r = y[:, 48:]
        z = np.concatenate((r, x_ref - x_meas), axis=1)
        tau_c = matvec(vecmat(mu_m, self.G).reshape(b, 6, 18), z)  # eq. 34
        w = G_dir = step_norm = None
        if self.config.adaptation_gain != 0.0:
            e = x_meas - x_m
            if self.rotate_error:
                c, s = np.cos(x_meas[:, 5]), np.sin(x_meas[:, 5])
                e = e.copy()
                e0, e1 = e[:, 0].copy(), e[:, 1].copy()
                e[:, 0], e[:, 1] = c * e0 + s * e1, -s * e0 + c * e1
            v = matvec(self.neg_BtP, e)
            w = (self.config.adaptation_gain * self.sgn) * mu_p
            # eq. 37-38: G_j' = w_j (-Bm^T P e) z^T
            G_dir = (v[:, :, None] * z[:, None, :]).reshape(b, GAIN_WIDTH)
            step_norm = np.sqrt(np.sum(v * v, axis=1) * np.sum(r * r, axis=1)) * (1.0 + 1e-12)
        self._pending = (xm_dot, w, G_dir, step_norm)
        return tau_c, x_ref


__all__ = ["BatchedController", "BatchedLqr", "BatchedMrac", "BatchedMrafc", "BatchedOutput", "atan2_each",
           "matvec", "normalized_memberships", "reference_states", "vecmat"]
