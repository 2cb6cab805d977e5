"""The paper AUV's constant matrices equal MODEL.md sections 1-2 and 5, and the model's terms obey
Fossen's structure: skew-symmetric C, the general W != B restoring vector, and a fast state derivative
equal to the textbook matrix path."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_sim.kinematics import kinematics_matrix, rotation_zyx, wrap_angle
from auv_sim.plant import Plant
from auv_sim.vehicle import Vehicle

# MODEL.md section 1, written out.
MASS = 18.04
G = 9.81
W = MASS * G
XG, ZG = 0.0053, 0.0083


def test_rigid_body_and_added_mass_matrices_equal_model_md(paper_auv: Vehicle) -> None:
    m_xg, m_zg = MASS * XG, MASS * ZG  # 0.095612, 0.149732
    expected_rb = np.array(
        [
            [MASS, 0, 0, 0, m_zg, 0],
            [0, MASS, 0, -m_zg, 0, m_xg],
            [0, 0, MASS, 0, -m_xg, 0],
            [0, -m_zg, 0, 0.04933, 0, 0],
            [m_zg, 0, -m_xg, 0, 3.97806, 0],
            [0, m_xg, 0, 0, 0, 3.98686],
        ]
    )
    expected_a = np.zeros((6, 6))
    expected_a[0, 0] = -0.4 * MASS
    expected_a[1, 1], expected_a[1, 5] = -29.0, 1.0
    expected_a[2, 2], expected_a[2, 4] = -30.0, -0.5
    expected_a[3, 3] = -1.0
    expected_a[4, 2], expected_a[4, 4] = -0.5, -4.0
    expected_a[5, 1], expected_a[5, 5] = 1.0, -10.0
    np.testing.assert_allclose(paper_auv.M_RB, expected_rb, atol=1e-12)
    np.testing.assert_allclose(paper_auv.M_A, expected_a, atol=1e-12)
    expected_total = np.array(
        [
            [25.256, 0, 0, 0, 0.149732, 0],
            [0, 47.04, 0, -0.149732, 0, -0.904388],
            [0, 0, 48.04, 0, 0.404388, 0],
            [0, -0.149732, 0, 1.04933, 0, 0],
            [0.149732, 0, 0.404388, 0, 7.97806, 0],
            [0, -0.904388, 0, 0, 0, 13.98686],
        ]
    )
    np.testing.assert_allclose(paper_auv.M, expected_total, atol=1e-12)
    np.testing.assert_allclose(paper_auv.M_inv @ paper_auv.M, np.eye(6), atol=1e-12)
    assert paper_auv.weight == pytest.approx(W) and paper_auv.buoyancy == pytest.approx(W)


def test_allocation_matrix_built_from_geometry_equals_model_md(paper_auv: Vehicle) -> None:
    zp, yp, xh, xfv, xav = -0.002, 0.2, 0.04, 0.327, 0.510
    expected = np.array(
        [
            [1, 1, 0, 0, 0, 0],
            [0, 0, 1, 1, 0, 0],
            [0, 0, 0, 0, 1, 1],
            [0, 0, xh, -xh, 0, 0],
            [zp, zp, 0, 0, -xfv, xav],
            [yp, -yp, xh, -xh, 0, 0],
        ],
        dtype=float,
    )
    alloc = paper_auv.allocation
    np.testing.assert_allclose(alloc.matrix, expected, atol=1e-15)
    assert alloc.names == ("port", "stbd", "fore_h", "aft_h", "fore_v", "aft_v")
    np.testing.assert_array_equal(alloc.limits, np.full(6, 1.75))
    assert alloc.is_invertible


def test_linear_restoring_matrix_equals_model_md(paper_auv: Vehicle) -> None:
    expected = np.zeros((6, 6))
    expected[3, 3] = expected[4, 4] = ZG * W - 0.0 * W  # zG W - zB B = 1.46887092
    np.testing.assert_allclose(paper_auv.restoring_stiffness, expected, atol=1e-12)
    assert paper_auv.restoring_stiffness[3, 3] == pytest.approx(1.46887092, rel=1e-9)


def test_restoring_stiffness_is_the_jacobian_of_g_at_level_for_w_equal_b(paper_auv: Vehicle) -> None:
    """G64 and G65 signs: compare with a central-difference Jacobian of g(eta) for r_G != r_B in x, y."""
    v = Vehicle(paper_auv.params.replace(center_of_gravity=(0.03, -0.02, 0.01), center_of_buoyancy=(0.01, 0.01, -0.02)))
    h = 1e-6
    jac = np.zeros((6, 6))
    for j in range(6):
        e = np.zeros(6)
        e[j] = h
        jac[:, j] = (v.restoring_forces(e) - v.restoring_forces(-e)) / (2 * h)
    np.testing.assert_allclose(v.restoring_stiffness, jac, atol=1e-8)
    w = v.weight
    assert v.restoring_stiffness[5, 3] == pytest.approx(-(0.03 * w - 0.01 * w))
    assert v.restoring_stiffness[5, 4] == pytest.approx(-(-0.02 * w - 0.01 * w))


def test_restoring_forces_general_form_with_w_not_b(paper_auv: Vehicle) -> None:
    """g(eta) against the component formula of Fossen's eq. for W != B, written out here."""
    rg, rb = (0.02, -0.01, 0.03), (-0.01, 0.02, -0.005)
    b = W - 3.0  # 3 N heavy
    v = Vehicle(paper_auv.params.replace(buoyancy=b, center_of_gravity=rg, center_of_buoyancy=rb))
    rng = np.random.default_rng(1)
    for _ in range(20):
        phi, th, psi = rng.uniform(-1.2, 1.2, 3)
        sp, cp, st, ct = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
        f = W - b
        gx, gy, gz = (rg[i] * W - rb[i] * b for i in range(3))
        expected = [
            f * st,
            -f * ct * sp,
            -f * ct * cp,
            -gy * ct * cp + gz * ct * sp,
            gz * st + gx * ct * cp,
            -gx * ct * sp - gy * st,
        ]
        eta = np.array([1.0, 2.0, 3.0, phi, th, psi])
        np.testing.assert_allclose(v.restoring_forces(eta), expected, atol=1e-12)


def test_heavy_vehicle_sinks_and_buoyant_one_rises(paper_auv: Vehicle) -> None:
    """W > B: net weight W - B pulls down (+z in NED); at level g3 = -(W - B) and w' > 0."""
    heavy = Vehicle(paper_auv.params.replace(buoyancy=W - 2.0))
    g = heavy.restoring_forces(np.zeros(6))
    assert g[2] == pytest.approx(-2.0, abs=1e-12)
    xdot = heavy.dynamics(np.zeros(12), np.zeros(6))
    # At rest and level g = [0, 0, -(W - B), 0, xG W - xB B, 0] = [0, 0, -2, 0, 0.0053 * 2, 0]
    # (x_G = x_B = 0.0053, so the net weight also pitches the nose down), hence M nu' = -g.
    assert g[4] == pytest.approx(XG * 2.0, abs=1e-12)
    expected_w_dot = heavy.M_inv[2, 2] * 2.0 - heavy.M_inv[2, 4] * XG * 2.0
    assert xdot[8] == pytest.approx(expected_w_dot, rel=1e-12)
    assert xdot[8] > 0.0
    x = np.zeros(12)
    plant = Plant(heavy)
    for _ in range(200):
        x = plant.step(x, np.zeros(6), 0.01)
    assert x[2] > 0.0 and x[8] > 0.0
    light = Vehicle(paper_auv.params.replace(displaced_volume=(MASS + 0.5) / 1000.0))
    assert light.buoyancy == pytest.approx((MASS + 0.5) * G)
    assert light.dynamics(np.zeros(12), np.zeros(6))[8] < 0.0


def test_coriolis_matrices_are_skew_symmetric(paper_auv: Vehicle) -> None:
    rng = np.random.default_rng(2)
    for _ in range(50):
        nu = rng.normal(0.0, 1.0, 6)
        for c in (
            paper_auv.rigid_body_coriolis_matrix(nu),
            paper_auv.added_mass_coriolis_matrix(nu),
            paper_auv.coriolis_matrix(nu),
        ):
            np.testing.assert_allclose(c, -c.T, atol=1e-14)
            assert abs(nu @ c @ nu) < 1e-12


def test_rigid_body_coriolis_vector_is_newton_euler(paper_auv: Vehicle) -> None:
    """C_RB(nu) nu equals the Newton-Euler terms m(nu2 x nu1 + nu2 x (nu2 x r_G)) and
    nu2 x I nu2 + m r_G x (nu2 x nu1) (the vector the authors' non-skew form also yields)."""
    rg = np.array([XG, 0.0, ZG])
    inertia = np.diag([0.04933, 3.97806, 3.98686])
    rng = np.random.default_rng(3)
    for _ in range(20):
        nu = rng.normal(0.0, 1.0, 6)
        v1, v2 = nu[:3], nu[3:]
        force = MASS * (np.cross(v2, v1) + np.cross(v2, np.cross(v2, rg)))
        moment = np.cross(v2, inertia @ v2) + MASS * np.cross(rg, np.cross(v2, v1))
        np.testing.assert_allclose(
            paper_auv.rigid_body_coriolis_matrix(nu) @ nu, np.concatenate([force, moment]), atol=1e-12
        )


def test_damping_matrix_entries_follow_eq_7(paper_auv: Vehicle) -> None:
    nu = np.array([0.5, -0.4, 0.3, -0.2, 0.1, -0.6])
    d = paper_auv.damping_matrix(nu)
    expected = np.zeros((6, 6))
    expected[0, 0] = 40 * 0.5
    expected[1, 1] = 200 * 0.4
    expected[2, 2] = 250 * 0.3
    expected[3, 3] = 0.07 * 0.2
    expected[4, 2] = 20 * 0.3
    expected[4, 4] = 70 * 0.1
    expected[5, 1] = -14 * 0.4
    expected[5, 5] = 55 * 0.6
    np.testing.assert_allclose(d, expected, atol=1e-12)


def textbook_xdot(v: Vehicle, x: np.ndarray, tau: np.ndarray, attitude: np.ndarray | None = None) -> np.ndarray:
    """eq. 1-2 from the textbook matrices: [J(eta) nu; M^-1 (tau - C nu - D nu - g(eta))]."""
    eta, nu = x[:6], x[6:]
    eta_model = eta if attitude is None else np.concatenate([eta[:3], attitude])
    rhs = tau - v.coriolis_matrix(nu) @ nu - v.damping_matrix(nu) @ nu - v.restoring_forces(eta_model)
    return np.concatenate([v.kinematics_matrix(eta_model) @ nu, np.linalg.solve(v.M, rhs)])


def test_fast_dynamics_equals_textbook_path(paper_auv: Vehicle) -> None:
    from auv_sim.vehicle_params import InertiaParams

    heavy_offset = Vehicle(  # W != B, r_G and r_B off every axis, products of inertia
        paper_auv.params.replace(
            buoyancy=W + 4.0,
            center_of_gravity=(0.01, 0.02, 0.03),
            center_of_buoyancy=(-0.02, 0.01, -0.01),
            inertia=InertiaParams(Ixx=0.5, Iyy=3.9, Izz=4.0, Ixy=0.05, Ixz=-0.1, Iyz=0.02),
        )
    )
    assert np.count_nonzero(heavy_offset.M) > np.count_nonzero(paper_auv.M)
    rng = np.random.default_rng(4)
    for v in (paper_auv, heavy_offset):
        for _ in range(200):
            x = np.concatenate(
                [rng.uniform(-10, 10, 3), rng.uniform(-1.3, 1.3, 3), rng.uniform(-1.5, 1.5, 6)]
            )
            tau = rng.uniform(-5, 5, 6)
            expected = textbook_xdot(v, x, tau)
            np.testing.assert_allclose(v.dynamics(x, tau), expected, rtol=1e-12, atol=1e-12)
            attitude = rng.uniform(-1.3, 1.3, 3)
            np.testing.assert_allclose(
                v.dynamics(x, tau, attitude_for_model=attitude),
                textbook_xdot(v, x, tau, attitude),
                rtol=1e-12,
                atol=1e-12,
            )


def test_fast_dynamics_with_linear_damping_equals_textbook(paper_auv: Vehicle) -> None:
    from auv_sim.vehicle_params import DampingParams, LinearDampingParams

    lin = LinearDampingParams(X_u=-3.0, Y_v=-5.0, Z_w=-7.0, K_p=-0.2, M_w=1.5, M_q=-2.0, N_v=-0.7, N_r=-4.0)
    v = Vehicle(paper_auv.params.replace(damping=DampingParams(paper_auv.params.damping.quadratic, lin)))
    rng = np.random.default_rng(5)
    for _ in range(50):
        x = np.concatenate([rng.uniform(-5, 5, 3), rng.uniform(-1, 1, 9)])
        tau = rng.uniform(-5, 5, 6)
        np.testing.assert_allclose(v.dynamics(x, tau), textbook_xdot(v, x, tau), rtol=1e-12, atol=1e-12)
    assert v.damping_matrix(np.zeros(6))[4, 2] == pytest.approx(-1.5)


def test_kinematics_rotation_and_wrap() -> None:
    rng = np.random.default_rng(6)
    for _ in range(20):
        phi, th, psi = rng.uniform(-1.4, 1.4, 3)
        rot = rotation_zyx(phi, th, psi)
        np.testing.assert_allclose(rot @ rot.T, np.eye(3), atol=1e-14)
        assert np.linalg.det(rot) == pytest.approx(1.0)
    # Pure yaw of 90 deg maps body x (forward) to NED y (east).
    np.testing.assert_allclose(rotation_zyx(0, 0, math.pi / 2) @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    # Pitch up by 30 deg: forward motion climbs (z decreases in NED).
    assert (rotation_zyx(0, math.radians(30), 0) @ [1, 0, 0])[2] == pytest.approx(-0.5)
    # J(eta): yaw rate r at level gives psi' = r; at phi = 90 deg, r feeds theta' = -r.
    j = kinematics_matrix([0, 0, 0, math.pi / 2, 0, 0])
    assert j[4, 5] == pytest.approx(-1.0)
    assert wrap_angle(3 * math.pi / 2) == pytest.approx(-math.pi / 2)
    assert wrap_angle(-math.pi) == pytest.approx(-math.pi)
    np.testing.assert_allclose(wrap_angle(np.array([0.1, 2 * math.pi + 0.1, -7.0])), [0.1, 0.1, -7 + 2 * math.pi])
