"""Design models A_i, B, G (MODEL.md section 5) checked against the physics of section 1."""
from __future__ import annotations

import math

import numpy as np

from auv_control.design_models import yaw_kinematics


def test_restoring_stiffness_from_physics(models):
    W = 18.04 * 9.81
    G = models.G
    assert math.isclose(G[3, 3], 0.0083 * W, rel_tol=1e-12)  # zG W - zB B with zB = 0
    assert math.isclose(G[4, 4], 0.0083 * W, rel_tol=1e-12)
    assert abs(G[5, 3]) < 1e-12 and abs(G[5, 4]) < 1e-12  # xG = xB, yG = yB = 0
    mask = np.ones((6, 6), bool)
    mask[3, 3] = mask[4, 4] = mask[5, 3] = mask[5, 4] = False
    assert np.all(G[mask] == 0.0)


def test_vertex_structure(models):
    assert models.A.shape == (4, 12, 12)
    np.testing.assert_allclose(models.psi, [math.pi, math.pi / 2, 0.0, -math.pi / 2])
    for A, psi in zip(models.A, models.psi):
        np.testing.assert_allclose(A[:6, 6:], yaw_kinematics(psi), atol=1e-15)
        np.testing.assert_allclose(A[6:, :6], -np.linalg.solve(models.M, models.G), atol=1e-14)
        assert np.all(A[:6, :6] == 0) and np.all(A[6:, 6:] == 0)  # no damping in the design model
    np.testing.assert_allclose(models.B[6:], np.linalg.inv(models.M), atol=1e-15)
    assert np.all(models.B[:6] == 0)
    # total inertia Mb = M_RB - M_A: surge entry m - Xu' = 1.4 m
    assert math.isclose(models.M[0, 0], 1.4 * 18.04, rel_tol=1e-12)


def test_vehicle_parallel_similarity(models):
    """A(psi) = T A(0) T^-1 and T^-1 B = B: the identity behind the VP synthesis."""
    A0 = models.state_matrix(0.0)
    for psi in (0.3, math.pi / 2, -2.0, math.pi):
        T = models.vehicle_parallel_transform(psi)
        np.testing.assert_allclose(T @ A0 @ np.linalg.inv(T), models.state_matrix(psi), atol=1e-14)
        np.testing.assert_allclose(np.linalg.inv(T) @ models.B, models.B, atol=1e-15)
