"""Plant stepping against physics: energy conservation by the Coriolis terms, rest, the roll natural
frequency of MODEL.md's G and M, integrator convergence orders, actuator saturation and tau_ext."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_sim.plant import Plant
from auv_sim.vehicle import Vehicle, paper_auv_config_path

from auv_sim.vehicle_params import DampingParams, QuadraticDampingParams, VehicleParams


def without_damping(params: VehicleParams) -> VehicleParams:
    """The same vehicle with every damping derivative zero (linear ones default to zero)."""
    zero = QuadraticDampingParams(X_uu=0, Y_vv=0, Z_ww=0, K_pp=0, M_ww=0, M_qq=0, N_vv=0, N_rr=0)
    return params.replace(damping=DampingParams(quadratic=zero))


def kinetic_energy(v: Vehicle, x: np.ndarray) -> float:
    nu = x[6:]
    return 0.5 * float(nu @ v.M @ nu)


def test_coriolis_terms_conserve_kinetic_energy(paper_auv: Vehicle) -> None:
    """With M symmetric and C(nu) skew-symmetric, d/dt (0.5 nu^T M nu) = -nu^T C nu = 0 when nothing
    else acts. Damping is removed, and r_B = r_G with W = B makes g(eta) identically zero (weight and
    buoyancy cancel at one point): restoring forces would otherwise exchange kinetic with potential
    energy. The kinetic energy must then stay constant along a tumbling trajectory (RK4, small dt)."""
    params = without_damping(paper_auv.params).replace(center_of_buoyancy=paper_auv.params.center_of_gravity)
    v = Vehicle(params)
    np.testing.assert_allclose(v.M, v.M.T, atol=0)
    assert np.allclose(v.restoring_forces([0, 0, 0, 0.7, -0.4, 2.0]), 0.0, atol=1e-12)
    plant = Plant(v, "rk4")
    x = np.array([0, 0, 0, 0.1, 0.2, 0.3, 0.4, -0.3, 0.2, 0.5, -0.2, 0.3])
    e0 = kinetic_energy(v, x)
    energies = []
    for _ in range(2000):  # 10 s
        x = plant.step(x, np.zeros(6), 0.005)
        energies.append(kinetic_energy(v, x))
    assert max(abs(e - e0) for e in energies) / e0 < 1e-8
    # Velocities did change (the Coriolis terms acted), so the conservation is not trivial.
    assert np.linalg.norm(x[6:] - np.array([0.4, -0.3, 0.2, 0.5, -0.2, 0.3])) > 0.05


def test_damping_only_removes_energy(paper_auv: Vehicle) -> None:
    v = Vehicle(paper_auv.params.replace(center_of_buoyancy=paper_auv.params.center_of_gravity))
    plant = Plant(v, "rk4")
    x = np.array([0, 0, 0, 0.1, 0.2, 0.3, 0.4, -0.3, 0.2, 0.5, -0.2, 0.3])
    previous = kinetic_energy(v, x)
    for _ in range(400):
        x = plant.step(x, np.zeros(6), 0.005)
        energy = kinetic_energy(v, x)
        assert energy < previous
        previous = energy


@pytest.mark.parametrize("integrator", Plant.integrators)
def test_neutral_vehicle_at_rest_stays_at_rest(paper_auv: Vehicle, integrator: str) -> None:
    plant = Plant(paper_auv, integrator)
    x0 = np.array([2.5, -2.5, 3.0, 0.0, 0.0, math.pi, 0, 0, 0, 0, 0, 0])
    x = x0
    for _ in range(1000):
        x = plant.step(x, np.zeros(6), 0.005)
    np.testing.assert_array_equal(x, x0)


def test_small_roll_oscillates_at_restoring_natural_frequency(paper_auv: Vehicle) -> None:
    """Linearised roll: M44 p' = -G44 phi, so omega = sqrt(G44 / M44) with MODEL.md's numbers
    G44 = zG W - zB B = 0.0083 * 18.04 * 9.81 and M44 = Ixx - Kp' = 0.04933 + 1 (period ~5.31 s).
    The sway/yaw coupling of M changes omega by ~0.02 %, quadratic damping and Coriolis terms at a
    0.02 rad amplitude by less; the measured period must agree within 1 %."""
    g44 = 0.0083 * 18.04 * 9.81
    m44 = 0.04933 + 1.0
    omega = math.sqrt(g44 / m44)
    plant = Plant(paper_auv, "rk4")
    dt = 0.005
    x = np.zeros(12)
    x[3] = 0.02
    crossings = []
    previous_phi, t = x[3], 0.0
    for _ in range(round(40.0 / dt)):
        x = plant.step(x, np.zeros(6), dt)
        t += dt
        phi = x[3]
        if previous_phi > 0.0 >= phi or previous_phi < 0.0 <= phi:
            crossings.append(t - dt * phi / (phi - previous_phi))  # linear interpolation
        previous_phi = phi
    assert len(crossings) >= 10
    period = 2.0 * float(np.mean(np.diff(crossings)))
    assert period == pytest.approx(2.0 * math.pi / omega, rel=0.01)
    # Still oscillating at the end (lightly damped), not decayed or diverged.
    assert 0.005 < max(abs(x[3]), abs(x[9]) / omega) < 0.021


def run(v: Vehicle, integrator: str, x0: np.ndarray, thrusts: np.ndarray, dt: float, duration: float) -> np.ndarray:
    plant = Plant(v, integrator)
    x = x0
    states = [x]
    for _ in range(round(duration / dt)):
        x = plant.step(x, thrusts, dt)
        states.append(x)
    return np.array(states)


def test_euler_is_first_order_and_rk4_fourth_order(paper_auv: Vehicle) -> None:
    """Global error at t = 1 s against an RK4 dt = 1e-4 reference; halving dt divides it by 2^order.
    The start state is chosen so that no velocity changes sign on the way: |nu| nu in D(nu) nu is then
    smooth and RK4 shows its full order (across a sign change it is only C^1)."""
    x0 = np.array([0, 0, 0, -0.15, -0.1, 0.2, 0.3, 0.2, 0.1, 0.2, 0.1, 0.15])
    thrusts = np.array([1.0, 0.8, 0.5, 0.3, 0.6, -0.4])
    reference_path = run(paper_auv, "rk4", x0, thrusts, 1e-4, 1.0)
    assert np.all(reference_path[:, 6:] > 0.0)
    reference = reference_path[-1]

    def orders(integrator: str, dts: list[float]) -> list[float]:
        errors = [np.linalg.norm(run(paper_auv, integrator, x0, thrusts, dt, 1.0)[-1] - reference) for dt in dts]
        return [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]

    for order in orders("euler", [0.02, 0.01, 0.005, 0.0025]):
        assert order == pytest.approx(1.0, abs=0.1)
    for order in orders("rk4", [0.1, 0.05, 0.025, 0.0125]):
        assert order == pytest.approx(4.0, abs=0.3)


def test_euler_step_is_x_plus_dt_xdot_with_saturated_thrusts_and_tau_ext(paper_auv: Vehicle) -> None:
    plant = Plant(paper_auv, "euler")
    x = np.array([1, 2, 3, 0.1, -0.2, 0.3, 0.4, -0.1, 0.2, 0.05, -0.03, 0.02])
    commanded = np.array([5.0, -9.0, 1.0, -1.0, 1.75, -2.0])
    clipped = np.array([1.75, -1.75, 1.0, -1.0, 1.75, -1.75])
    tau_ext = np.array([0.4, -0.3, 0.2, 0.01, -0.02, 0.03])
    tau = paper_auv.allocation.matrix @ clipped + tau_ext
    expected = x + 0.005 * paper_auv.dynamics(x, tau)
    np.testing.assert_allclose(plant.step(x, commanded, 0.005, tau_ext=tau_ext), expected, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(plant.applied_wrench(commanded, tau_ext), tau, atol=1e-15)
    # Over-commanding changes nothing beyond the limit.
    at_limits = np.array([1.75, -1.75, 1.75, -1.75, 1.75, -1.75])
    np.testing.assert_array_equal(plant.step(x, commanded * 10, 0.005), plant.step(x, at_limits, 0.005))


def test_attitude_for_model_replaces_the_angles_in_j_and_g(paper_auv: Vehicle) -> None:
    plant = Plant(paper_auv, "euler")
    x = np.array([1, 2, 3, 0.1, -0.2, 0.3, 0.4, -0.1, 0.2, 0.05, -0.03, 0.02])
    f = np.array([0.5, 0.4, 0.1, 0.0, -0.2, 0.3])
    own = plant.step(x, f, 0.005, attitude_for_model=x[3:6])
    np.testing.assert_array_equal(own, plant.step(x, f, 0.005))
    noisy = x[3:6] + 0.15
    stepped = plant.step(x, f, 0.005, attitude_for_model=noisy)
    j = paper_auv.kinematics_matrix(np.concatenate([x[:3], noisy]))
    np.testing.assert_allclose(stepped[:6], x[:6] + 0.005 * j @ x[6:], atol=1e-15)
    assert not np.allclose(stepped, own)


def test_unknown_integrator_is_rejected(paper_auv: Vehicle) -> None:
    assert Plant.integrators == ("euler", "rk4")
    with pytest.raises(ValueError, match="unknown integrator 'rk45'.*euler, rk4"):
        Plant(paper_auv, "rk45")
    with pytest.raises(ValueError, match="dt"):
        Plant(paper_auv).step(np.zeros(12), np.zeros(6), 0.0)
    with pytest.raises(ValueError, match="thrusts"):
        Plant(paper_auv).step(np.zeros(12), np.zeros(5), 0.01)


def test_the_integrators_step_rows_of_arrays_as_they_step_floats() -> None:
    """auv_sim.integrators serves both the scalar plant and the batched one: a list of (B,) rows
    gives, per column, the same numbers as a list of floats."""
    from auv_sim.integrators import INTEGRATORS

    def f(s, tau, att):  # a small nonlinear field with a held input
        return [s[1], -s[0] * s[0] * s[1] + tau[0]]

    rows = [np.array([0.1, -0.4, 2.0]), np.array([1.0, 0.3, -0.2])]
    for step in INTEGRATORS.values():
        batched = step(f, rows, [0.5], 0.01, None)
        for b in range(3):
            scalar = step(f, [float(rows[0][b]), float(rows[1][b])], [0.5], 0.01, None)
            assert [float(r[b]) for r in batched] == scalar


def test_fused_rk4_step_is_the_integrators_rk4_bit_for_bit() -> None:
    """Plant's generated RK4 (fast_dynamics.build_rk4_step) is integrators.rk4_step over the
    vehicle's state derivative, bit for bit, with and without a model attitude, on both vehicles."""
    from auv_sim.fast_dynamics import build_rk4_step
    from auv_sim.integrators import rk4_step

    rng = np.random.default_rng(8)
    rov = Vehicle.from_yaml(paper_auv_config_path().parent / "bluerov2_heavy.yaml")  # 8 thrusters, linear damping
    for v in (Vehicle.paper_auv(), rov):
        fused = build_rk4_step(v.wrench_model, v.M_inv)
        for i in range(300):
            s = (rng.standard_normal(12) * [3, 3, 3, 0.5, 0.5, 3, 1, 1, 1, 0.5, 0.5, 0.5]).tolist()
            tau = (rng.standard_normal(6) * 5).tolist()
            att = None if i % 2 else (rng.standard_normal(3) * 0.3).tolist()
            assert fused(s, tau, 0.005, att) == rk4_step(v._state_derivative, s, tau, 0.005, att)


def test_rk4_step_with_the_thrusts_is_thrust_wrench_then_rk4_bit_for_bit() -> None:
    """build_rk4_step with an allocation (what Plant.step runs): tau = T clip(f) (+ ext) first, then
    the same step, bit for bit, on both vehicles (unequal limits on the ROV), with thrusts beyond
    their limits and with and without an external wrench."""
    from auv_sim.fast_dynamics import build_rk4_step, build_thrust_wrench
    from auv_sim.integrators import rk4_step

    rng = np.random.default_rng(9)
    rov = Vehicle.from_yaml(paper_auv_config_path().parent / "bluerov2_heavy.yaml")
    for v in (Vehicle.paper_auv(), rov):
        a = v.allocation
        limits = np.asarray(a.limits) * np.linspace(0.5, 1.5, a.count)  # every thruster its own limit
        fused = build_rk4_step(v.wrench_model, v.M_inv, a.matrix, limits)
        wrench = build_thrust_wrench(a.matrix, limits)
        clipped = 0
        for i in range(300):
            s = (rng.standard_normal(12) * [3, 3, 3, 0.5, 0.5, 3, 1, 1, 1, 0.5, 0.5, 0.5]).tolist()
            f = (rng.standard_normal(a.count) * limits * 1.5).tolist()
            ext = None if i % 3 == 0 else (rng.standard_normal(6) * 5).tolist()
            tau = wrench(f) if ext is None else [p + q for p, q in zip(wrench(f), ext)]
            assert fused(s, f, ext, 0.005, None) == rk4_step(v._state_derivative, s, tau, 0.005, None)
            clipped += any(abs(x) > lim for x, lim in zip(f, limits))
        assert 100 < clipped < 300  # clipped and free thrusts both ran
