"""LQR (MODEL.md 5.1): the Riccati solution and the closed loop on its own design model."""
from __future__ import annotations

import numpy as np
import scipy.linalg

from auv_control.reference_state import ReferenceOptions
from auv_control.lqr import LqrConfig, LqrController, are_residual, lqr, lqr_gain

from control_linear_sim import simulate_linear


def test_gain_solves_are(vehicle, models):
    K, S, eigs = lqr_gain(vehicle, LqrConfig())
    Q = np.diag([1e8] * 6 + [1e4] * 6)
    res = are_residual(models.A[0], models.B, Q, np.eye(6), S)
    assert np.abs(res).max() < 1e-6 * np.abs(Q).max()
    np.testing.assert_allclose(S, S.T, rtol=0, atol=1e-9 * np.abs(S).max())
    assert np.linalg.eigvalsh(S).min() > 0
    np.testing.assert_allclose(K, models.B.T @ S, rtol=1e-12)
    assert eigs.real.max() < 0
    # position gains ~ sqrt(q_position / r) = 1e4 (MODEL.md 5.1); sign follows J(pi) = diag(-1, -1, 1)
    np.testing.assert_allclose(np.diag(K[:, :6]) * np.array([-1, -1, 1, 1, 1, 1]), 1e4, rtol=2e-3)


def test_gain_is_a_newton_kleinman_fixed_point(vehicle, models):
    """The ARE solution is accurate to rounding, not only to a small residual: one Newton-Kleinman
    step (solve (A - B K)^T S' + S' (A - B K) + Q + K^T R K = 0) leaves K unchanged to 1e-10 of
    max |K|. (scipy without balancing is off by ~2e-4 on this badly scaled problem, MODEL.md 5.1
    warns the LQR row is sensitive to that; the paper-profile run is not sensitive at 1e-10.)"""
    K, S, _ = lqr_gain(vehicle, LqrConfig())
    A, B = models.A[0], models.B
    Q = np.diag([1e8] * 6 + [1e4] * 6)
    Ac = A - B @ K
    S_next = scipy.linalg.solve_continuous_lyapunov(Ac.T, -(Q + K.T @ K))
    K_next = B.T @ (S_next + S_next.T) / 2
    assert np.abs(K_next - K).max() < 1e-10 * np.abs(K).max()


def test_lqr_function_scalar_case():
    # x' = u, cost x^2 + u^2: S = 1, K = 1 (closed form)
    K, S, eigs = lqr(np.zeros((1, 1)), np.eye(1), np.eye(1), np.eye(1))
    assert np.allclose(K, 1.0) and np.allclose(S, 1.0) and np.allclose(eigs, -1.0)


def test_stabilises_design_model(vehicle, models):
    # heading "guidance": the authors' atan2 heading flips by 2 pi as soon as x > 2.5 at y < 0
    c = LqrController(vehicle, LqrConfig(reference=ReferenceOptions(heading="guidance")))
    eta_ref = np.array([2.5, -2.5, 0.0, 0.0, 0.0, np.pi])
    x0 = np.zeros(12)
    x0[:6] = eta_ref + np.array([0.05, -0.05, 0.05, 0.02, -0.02, 0.05])
    xs = simulate_linear(models.A[0], models.B, c, x0, eta_ref, n=6000)  # saturated: ~20 s to settle
    err = xs[-1, :6] - eta_ref
    assert np.abs(err).max() < 1e-4
    assert np.abs(xs[-1, 6:]).max() < 1e-4
