"""The estimator stage (estimator_stage.FeedbackEstimator: VehicleEkf, 12 states) for B runs at once:
measurements z (B, 12) and applied thrusts (B, n) -> estimates (B, 12), each run's numbers those of
its scalar stage bit for bit (tests/sweep compares whole runs).

Built from the scalar stage (its config, R, gate, Jacobian's model terms, prior). The covariance
prediction and the measurement update are the scalar filter's own functions
(estimation.propagate_covariance, innovations, kalman_update: VehicleEkf runs them as a stack of
one), so they agree by construction. The mean goes through BatchedPlant (the plant auv_sim runs,
stepped for B vehicles; batched_loop steps the vehicles and the means in one call, ``predict``'s
``stepped``); the Jacobian repeats VehicleJacobian's float expressions on (B,) arrays (numpy's sin
and cos equal math's here) with its products stacked (one BLAS call per run, as the scalar's). A
rejected measurement (non-finite or gated) leaves that run's x and P as predicted, counted per run
as the scalar's GateCounts.

Measured (CPU time, B = 128, 2 shared cores at load 7-8, so per-call numbers are ~1.5x an idle
machine's): the update went from 0.36 + 0.13 ms a step (two LAPACK solves, the attitude-triple choice
apart, Joseph products) to ~0.31 ms (one solve shared by both triples, P - K H P); one plant
call for 2B rows instead of two B-row calls saves ~0.3 ms a step. What is left a step: the Jacobian
(~0.2 ms, eight stacked small products; writing them out as (B,) expressions measured slower, 297
against 260 us, and slowed the scalar Jacobian by 10 us), the covariance products (~0.17 ms) and the
plant (~0.45 ms for 2B rows).

Why the Jacobian keeps a second form: the scalar is ~40 small numpy calls on floats (~0.05 ms); as a
batch of one it would make several times more (each (1, n) numpy call costs ~1 us), and the scalar
run is the sweep's baseline (bench/bench_sweep.py) as well as issue 11's.
"""
from __future__ import annotations

import numpy as np

from .batched_plant import BatchedPlant
from .estimation import VehicleJacobian, innovations, kalman_update, propagate_covariance
from .estimator_stage import FeedbackEstimator


def _skew(a: np.ndarray) -> np.ndarray:
    """(B, 3, 3) skew matrices of a (B, 3), as estimation._skew per run."""
    s = np.zeros(a.shape[:1] + (3, 3))
    s[:, 0, 1], s[:, 0, 2], s[:, 1, 0] = -a[:, 2], a[:, 1], a[:, 2]
    s[:, 1, 2], s[:, 2, 0], s[:, 2, 1] = -a[:, 0], -a[:, 1], a[:, 0]
    return s


def batched_jacobian(jac: VehicleJacobian, x: np.ndarray) -> np.ndarray:
    """VehicleJacobian(x_i) for each row of x (B, 12): (B, 12, 12)."""
    b = len(x)
    phi, th, psi, u, v, w, p, q, r = x[:, 3:12].T
    sf, cf, st, ct, ss, cs = np.sin(phi), np.cos(phi), np.sin(th), np.cos(th), np.sin(psi), np.cos(psi)
    a = np.zeros((b, 12, 12))
    rot = np.empty((b, 3, 3))
    rot[:, 0, 0], rot[:, 0, 1], rot[:, 0, 2] = cs * ct, cs * st * sf - ss * cf, ss * sf + cs * st * cf
    rot[:, 1, 0], rot[:, 1, 1], rot[:, 1, 2] = ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf
    rot[:, 2, 0], rot[:, 2, 1], rot[:, 2, 2] = -st, ct * sf, ct * cf
    a[:, 0:3, 6:9] = rot
    uvw = x[:, 6:9, None].copy()
    xd, yd = (rot[:, 0:1] @ uvw)[:, 0, 0], (rot[:, 1:2] @ uvw)[:, 0, 0]
    a[:, 0, 3] = (cs * st * cf + ss * sf) * v + (ss * cf - cs * st * sf) * w
    a[:, 0, 4] = -cs * st * u + cs * ct * sf * v + cs * ct * cf * w
    a[:, 0, 5] = -yd
    a[:, 1, 3] = (ss * st * cf - cs * sf) * v - (ss * st * sf + cs * cf) * w
    a[:, 1, 4] = -ss * st * u + ss * ct * sf * v + ss * ct * cf * w
    a[:, 1, 5] = xd
    a[:, 2, 3] = ct * cf * v - ct * sf * w
    a[:, 2, 4] = -ct * u - st * sf * v - st * cf * w
    qr, qr_phi, tt = sf * q + cf * r, cf * q - sf * r, st / ct
    a[:, 3, 3], a[:, 3, 4], a[:, 3, 9], a[:, 3, 10], a[:, 3, 11] = qr_phi * tt, qr / ct**2, 1.0, sf * tt, cf * tt
    a[:, 4, 3], a[:, 4, 10], a[:, 4, 11] = -qr, cf, -sf
    a[:, 5, 3], a[:, 5, 4], a[:, 5, 10], a[:, 5, 11] = qr_phi / ct, qr * st / ct**2, sf / ct, cf / ct
    nu = x[:, 6:12].copy()
    M = jac.M
    h = (M @ nu[:, :, None])[:, :, 0]
    s_om, s_v, s_h1, s_h2 = _skew(nu[:, 3:]), _skew(nu[:, :3]), _skew(h[:, :3]), _skew(h[:, 3:])
    d_cnu = np.empty((b, 6, 6))
    d_cnu[:, :3] = s_om @ M[:3]
    d_cnu[:, :3, 3:] -= s_h1
    d_cnu[:, 3:] = s_v @ M[:3] + s_om @ M[3:]
    d_cnu[:, 3:, :3] -= s_h1
    d_cnu[:, 3:, 3:] -= s_h2
    d_dnu = jac.D_linear + 2.0 * jac.Q_damping * np.abs(nu)[:, None, :]
    neg_m_inv = -jac.M_inv
    a[:, 6:, 6:] = neg_m_inv @ (d_cnu + d_dnu)
    wb, (gx, gy, gz) = jac.wb, jac.g_moment
    dg = np.empty((b, 6, 2))
    for col, (k0, k1, k2) in enumerate(((0.0, ct * cf, -ct * sf), (-ct, -st * sf, -st * cf))):
        for row, value in enumerate((-wb * k0, -wb * k1, -wb * k2, gz * k1 - gy * k2, gx * k2 - gz * k0,
                                     gy * k0 - gx * k1)):
            dg[:, row, col] = value
    a[:, 6:, 3:5] = neg_m_inv @ dg
    return a


class BatchedFeedbackEstimator:
    """FeedbackEstimator for B runs: ``estimate(z, thrusts)`` per sample; ``pose_counts`` (3, B) holds
    each run's accepted, non-finite and gated pose samples."""

    def __init__(self, stage: FeedbackEstimator, b: int) -> None:
        ekf = stage.ekf
        if ekf.n != 12:
            raise ValueError("the batched estimator has no external-wrench states (wrench_walk_std = 0 only)")
        self.ekf, self.b, self.dt = ekf, b, stage.dt
        self.plant = BatchedPlant(ekf.plant.vehicle, ekf.config.integrator)
        self.x0 = np.tile(stage.x0, (b, 1))

    def reset(self) -> None:
        self.x = self.x0.copy()
        self.P = np.tile(self.ekf._initial_covariance(None), (self.b, 1, 1))
        self.pose_counts = np.zeros((3, self.b), dtype=np.int64)
        self.velocity_counts = np.zeros((3, self.b), dtype=np.int64)

    def predict(self, thrusts: np.ndarray, stepped: np.ndarray | None = None) -> None:
        """VehicleEkf.predict over dt per run under the applied thrusts (B, n); ``stepped``: the means
        already stepped by the caller's BatchedPlant call under those thrusts (batched_loop steps the
        vehicles and the filters in one call: one plant evaluation for 2B rows costs ~0.6 of two)."""
        ekf = self.ekf
        a = batched_jacobian(ekf.jacobian, self.x)
        self.x = self.plant.step(self.x, thrusts, self.dt) if stepped is None else stepped
        self.P = propagate_covariance(a, self.P, self.dt, ekf._accel_var, ekf._walk_var, ekf._rk4)

    def _update(self, z: np.ndarray, rows: slice, r: np.ndarray, counts: np.ndarray, wrap: bool,
                counted: np.ndarray, either_triple: bool = False) -> None:
        """VehicleEkf._update per run; rows whose measurement is rejected keep x, P."""
        finite = np.isfinite(z.sum(axis=1))
        x, p, d2 = kalman_update(self.x, self.P, innovations(z, self.x[:, rows], wrap, either_triple), rows, r)
        ok = finite & (d2 <= self.ekf.gate)
        counts += np.stack((ok, ~finite, finite & ~ok)) & counted
        if ok.all():
            self.x, self.P = x, p
        elif ok.any():
            self.x = np.where(ok[:, None], x, self.x)
            self.P = np.where(ok[:, None, None], p, self.P)

    def update(self, z: np.ndarray, counted: np.ndarray) -> np.ndarray:
        """The estimates (B, 12) after the measurements z (B, 12), as FeedbackEstimator.estimate's update
        per run (``predict`` first for every sample after sample 0); the gate counts of the runs marked
        in ``counted`` (B,) (those still running) advance."""
        ekf = self.ekf
        self._update(z[:, :6], slice(0, 6), ekf._r_pose, self.pose_counts, wrap=True, counted=counted,
                     either_triple=True)
        if ekf.config.fuse_velocity:
            self._update(z[:, 6:], slice(6, 12), ekf._r_twist, self.velocity_counts, wrap=False,
                         counted=counted)
        return self.x.copy()


__all__ = ["BatchedFeedbackEstimator", "batched_jacobian"]
