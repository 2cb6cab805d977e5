"""The tracking LQR, MRAC and MRAFC (``design: tracking``) for B runs of one scenario at once:
x_meas (B, 12) -> thrusts (B, n_thrusters), each run's numbers those of its scalar law bit for bit.

Built from the scalar law object (its K, xi_limit, envelope, allocator, rule matrices, Theta bounds,
feed-forward): one design, one set of gains. The shared plumbing of base.py runs on stacked arrays:
body_frame_error and the vehicle's generated model_wrench are the scalar functions' own source
evaluated with numpy's sin and cos (equal to math's on this platform; tests/sweep checks whole
runs), products are stacked matmuls (one BLAS gemv per run, as auv_control.batched), and the
allocator's saturated rows go through the scalar WrenchAllocator itself (rare, and its
redistribution has a run-dependent shape). The MRAFC uses the scalar's one product Y [z_m; z; xi]
(its rule outputs, r, -z, the integral's -K_xi xi and -B^T P e).

Why two forms (issue 13), measured in-process on 2 shared cores (CPU time, best of 3, paper_noise,
10 s runs; bench-style ratios, the load moves the absolute numbers): run through this module and
auv_sim.batched_estimation as a batch of one, a whole run costs 4.0-5.6x the scalar run with the
estimator (LQR 2.65 vs 0.67 s, MRAC 1.90 vs 0.40 s, MRAFC 1.93 vs 0.34 s) and 7.6-8.4x without it;
one law step 117-177 us against 13-61 us on Python floats (every (1, n) numpy call costs ~1 us and a
batched step makes ~60). Issue 11 wants a full run <= 1 s per law, so the scalar laws keep their
float form; a 256-seed sweep needs this form (128 runs per step at the cost of ~5 scalar steps with
the estimator). The design lives in the scalar law only: this module holds the step's arithmetic.
"""
from __future__ import annotations

import inspect
import math
import types
from typing import Any

import numpy as np

from auv_control.batched import BatchedOutput, atan2_each, matvec, normalized_memberships, vecmat
from auv_control.controller_interface import EulerClock
from auv_control.tracking import errors
from auv_control.tracking.mrac import TrackingMrac, clip_columns
from auv_control.tracking.mrafc import TrackingMrafc
from auv_control.mrafc import definiteness_signs

_NUMPY_MATH = types.SimpleNamespace(cos=np.cos, sin=np.sin, pi=math.pi)


def _on_arrays(source: str, name: str, namespace: dict[str, Any]) -> Any:
    """The function ``name`` of ``source`` compiled with ``namespace`` (numpy's sin, cos, abs)."""
    exec(compile(source, f"<auv_control batched {name}>", "exec"), namespace)  # noqa: S102 - the scalar's own source
    return namespace[name]


_body_frame_error = _on_arrays(inspect.getsource(errors.body_frame_error), "body_frame_error",
                               {"math": _NUMPY_MATH, "_TWO_PI": errors._TWO_PI, "_PI": errors._PI,
                                "Sequence": object, "annotations": None})


def _columns(values: list, b: int) -> np.ndarray:
    """(B, len(values)) from a list of (B,) arrays and floats (a float is shared by every run)."""
    out = np.empty((b, len(values)))
    for i, v in enumerate(values):
        out[:, i] = v
    return out


class BatchedTracking:
    """base.TrackingController's step for B runs; the laws implement ``_feedback`` and the hooks."""

    name = "controller"

    def __init__(self, law: Any) -> None:
        self.law = law
        d = law.design
        self.clock = EulerClock(d.period, d.max_step)
        self.options = law.reference_options
        self.xi_limit = np.array(law.xi_limit)
        self.allocator = law.allocator
        self.feedforward = law.feedforward  # its state is the reference's, shared by every run
        src = law.feedforward._model_wrench.__source__
        self._model_wrench = _on_arrays(src, "model_wrench", {"sin": np.sin, "cos": np.cos, "abs": np.abs})

    def reset(self, x0: np.ndarray) -> None:
        b = x0.shape[0]
        self.xi = np.zeros((b, 6))
        self._pending_e1: np.ndarray | None = None
        self.saturated = np.zeros(b, dtype=bool)
        self.clock.reset()
        self.feedforward.reset()
        self.z_m: np.ndarray | None = None  # the adaptive laws' error reference model
        self._pending: tuple | None = None  # (z_m', what _adapt needs) of the last step
        self._reset_law(b)

    def allocate(self, tau_c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f, saturated) per run: WrenchAllocator's f = T^+ tau; where a limit binds its clip or scale
        step (a square T has no redistribution), else its own call per run."""
        a = self.allocator
        f = matvec(a.T_pinv, tau_c)
        peak = np.max(np.abs(f) / a.limits, axis=1)
        saturated = peak > 1.0
        rows = np.flatnonzero(saturated & np.isfinite(peak))
        if a.redistribute:
            for i in rows:
                f[i] = a(tau_c[i])
        elif a.scale_unreachable:
            f[rows] = f[rows] * (1.0 / peak[rows])[:, None]
        else:
            f[rows] = np.minimum(np.maximum(f[rows], -a.limits), a.limits)
        return f, saturated

    def update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
               heading_xy: np.ndarray | None = None) -> BatchedOutput:
        b = x_meas.shape[0]
        h = self.clock.step(float(t))
        if self._pending_e1 is not None and h > 0.0:
            c = self.xi_limit
            xi = np.minimum(np.maximum(self.xi + h * self._pending_e1, -c), c)
            self.xi = np.where(self.saturated[:, None], self.xi, xi)  # frozen while saturated
            if self._pending is not None and self.z_m is not None:
                self.z_m = self.z_m + h * self._pending[0]
                self._adapt(h, *self._pending[1:])
        eta_r = np.tile(np.asarray(eta_ref, dtype=float), (b, 1))
        if self.options.heading == "authors":
            xy = x_meas[:, :2] if heading_xy is None else heading_xy
            cx, cy = self.options.heading_center
            eta_r[:, 5] = atan2_each(cx - xy[:, 0], xy[:, 1] - cy)
        nu_r = nu_ref.tolist() if self.options.velocity == "feedforward" else [0.0] * 6
        e, nu_d = _body_frame_error(list(x_meas.T), list(eta_r.T), nu_r)
        e = _columns(e, b)
        acc = self.feedforward.reference_acceleration(nu_r, h)
        tau_ff = _columns(self._model_wrench(float(eta_r[0, 3]), float(eta_r[0, 4]), nu_d, acc), b)
        self.x_meas = x_meas
        tau_c = self._feedback(np.concatenate((self.xi, e), axis=1), tau_ff)
        f, self.saturated = self.allocate(tau_c)
        self._pending_e1 = e[:, :6]
        self._after_output(self.saturated)
        return BatchedOutput(tau_c, f, np.concatenate((eta_r, np.broadcast_to(nu_r, (b, 6))), axis=1))

    def _feedback(self, z: np.ndarray, tau_ff: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def _reset_law(self, b: int) -> None:
        pass

    def _adapt(self, h: float, *step: Any) -> None:
        """Advance the adaptive gains over h with what ``_after_output`` stored."""

    def _after_output(self, saturated: np.ndarray) -> None:
        pass


class BatchedTrackingLqr(BatchedTracking):
    """tau_c = tau_ff - K z (lqr.TrackingLqr)."""

    name = "lqr"

    def _feedback(self, z: np.ndarray, tau_ff: np.ndarray) -> np.ndarray:
        return matvec(self.law._neg_K, z) + tau_ff


class BatchedTrackingMrac(BatchedTracking):
    """mrac.TrackingMrac: tau_c = tau_ff - K z - Theta^T Phi with the projected adaptive law per run."""

    name = "mrac"

    def __init__(self, law: Any) -> None:
        super().__init__(law)
        self.bound_sq = np.array(law._bound_sq)

    def _reset_law(self, b: int) -> None:
        self.Theta = np.zeros((b, 19, 6))
        self.column_sq = np.zeros((b, 6))
        self.near_rim = np.zeros(b, dtype=bool)

    def _adapt(self, h: float, *step: Any) -> None:
        if step[0] is None:
            return
        law = self.law
        phi, rate_ke, decay, on = step[0]
        theta = self.Theta + phi[:, :, None] * (h * rate_ke)[:, None, :]
        if decay is not None:
            theta -= self.Theta * (h * decay)[:, None, :]
        sq = vecmat(np.broadcast_to(law._ones, (len(theta), 19)), theta * theta)
        peak = np.max(sq / self.bound_sq, axis=1)
        for i in np.flatnonzero(peak > 1.0):
            theta[i] = clip_columns(theta[i], law.theta_bound)
            sq[i] = np.dot(law._ones, theta[i] * theta[i])
        self.Theta = np.where(on[:, None, None], theta, self.Theta)
        self.column_sq = np.where(on[:, None], sq, self.column_sq)
        rim = peak * (1.0 + law.adaptation.projection_tolerance) > 1.0 - 1e-9
        self.near_rim = np.where(on, rim, self.near_rim)

    def _feedback(self, z: np.ndarray, tau_ff: np.ndarray) -> np.ndarray:
        if self.z_m is None:
            self.z_m = z.copy()
        phi = np.concatenate((z * self.law.regressor_scale, np.ones((len(z), 1))), axis=1)
        kz = matvec(self.law.K, z)
        theta_phi = vecmat(phi, self.Theta)
        self._step_inputs = (phi, kz, theta_phi)
        return tau_ff + (-kz - theta_phi)

    def _after_output(self, saturated: np.ndarray) -> None:
        law, a = self.law, self.law.adaptation
        phi, kz, theta_phi = self._step_inputs
        products = matvec(law._K_Am, self.z_m)
        step = None
        if a.rate > 0.0 and not saturated.all():
            ke = kz - products[:, :6]
            eps, sq, b2 = a.projection_tolerance, self.column_sq, self.bound_sq
            gdy = ke * theta_phi
            f = ((1.0 + eps) * sq - b2) / (eps * b2)
            outward = self.near_rim[:, None] & (f > 0.0) & (gdy > 0.0)
            decay = np.where(outward, a.rate * f * gdy / np.maximum(sq, 1e-300), 0.0) if outward.any() else None
            if a.sigma > 0.0:
                decay = (0.0 if decay is None else decay) + np.full_like(ke, a.sigma)
            step = (phi, a.rate * ke, decay, ~saturated)
        self._pending = (products[:, 6:], step)


class BatchedTrackingMrafc(BatchedTracking):
    """mrafc.TrackingMrafc: the yaw-scheduled rules G_j = [L_j | K_j] and eq. 33-38 per run."""

    name = "mrafc"

    #: From this bound on, ||L_j - I||_F^2 is computed as the scalar law does (below it, < 1 for sure).
    EXACT_CHECK_FROM = 0.5

    def _reset_law(self, b: int) -> None:
        law = self.law
        self.G = np.broadcast_to(law._G_star, (b,) + law._G_star.shape).copy()
        self.sgn = np.ones((b, law.n_rules))
        self.L_dev_bound = np.zeros((b, law.n_rules))  # sum of the rank-1 steps' |h w_j| ||v|| ||r||

    def _adapt(self, h: float, *step: Any) -> None:
        w, G_dir, step_norm, on = step
        if w is None:
            return
        law = self.law
        hw = h * w
        self.G += hw[:, :, None] * G_dir[:, None, :]
        self.L_dev_bound += np.abs(hw) * step_norm[:, None]
        for i in np.flatnonzero(on & (self.L_dev_bound.max(axis=1) >= self.EXACT_CHECK_FROM)):
            dev = self.G[i] - law._G_star
            if np.dot(dev * dev, law._norm_selector)[:, 0].max() >= 1.0:  # ||L_j - I||_F >= 1
                L = self.G[i].reshape(law.n_rules, 6, 18)[:, :, :6].copy()
                self.sgn[i] = definiteness_signs(L, self.sgn[i])

    def _feedback(self, z: np.ndarray, tau_ff: np.ndarray) -> np.ndarray:
        law, b = self.law, len(z)
        if self.z_m is None:
            self.z_m = z[:, 6:].copy()
        psi = self.x_meas[:, 5]
        mu = normalized_memberships(atan2_each(np.sin(psi), np.cos(psi)))  # mrafc.rule_weights
        # the scalar's one product Y [z_m; z; xi] = [Am_1 z_m; ..; Am_n z_m; r; -z; -K_xi xi; -B^T P e]
        y = matvec(law._Y, np.concatenate((self.z_m, z[:, 6:], z[:, :6]), axis=1))
        m = law._W.shape[0] - 6
        tau_c = matvec(vecmat(mu, self.G).reshape(b, 6, 18), y[:, m:m + 18])  # eq. 34 on [r; -z]
        tau_c += y[:, m + 18:m + 24]  # -K_xi xi
        tau_c += tau_ff
        self._y, self._mu, self._m = y, mu, m
        return tau_c

    def _after_output(self, saturated: np.ndarray) -> None:
        law, y, mu, m, b = self.law, self._y, self._mu, self._m, len(self._y)
        zm_dot = vecmat(mu, y[:, :m].reshape(b, law.n_rules, 12))  # eq. 33
        g = law.config.adaptation_gain
        w = G_dir = step_norm = None
        if g > 0.0 and not saturated.all():  # eq. 37-38
            v, zeta = y[:, m + 24:], y[:, m:m + 18]
            G_dir = (v[:, :, None] * zeta[:, None, :]).reshape(b, -1)
            w = np.where(saturated[:, None], 0.0, (g * self.sgn) * mu)
            r = zeta[:, :6]
            step_norm = np.sqrt(np.sum(v * v, axis=1) * np.sum(r * r, axis=1)) * (1.0 + 1e-12)
        self._pending = (zm_dot, w, G_dir, step_norm, ~saturated)


def batched_tracking_law(law: Any) -> BatchedTracking:
    """The batched twin of a scalar tracking law (TrackingLqr, TrackingMrac, TrackingMrafc)."""
    if isinstance(law, TrackingMrafc):
        return BatchedTrackingMrafc(law)
    if isinstance(law, TrackingMrac):
        return BatchedTrackingMrac(law)
    return BatchedTrackingLqr(law)


__all__ = ["BatchedTracking", "BatchedTrackingLqr", "BatchedTrackingMrac", "BatchedTrackingMrafc",
           "batched_tracking_law"]
