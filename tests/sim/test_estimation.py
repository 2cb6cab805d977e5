"""The vehicle EKF (auv_sim.estimation): Jacobian, predict = plant, gating, consistency, closed loop.

The closed loop is written here (not through auv_eval): the default profile's spiral and MRAFC
(tracking design, LMI gains, adaptation gain 1000, guidance heading and velocity feed-forward),
the RK4 plant, the paper's sensor noise on the pose, and the estimator between the noisy
measurement and the controller. Runs are shortened to keep the test quick. Full 125 s runs, 32
seeds (0-31), median position RMS x/y/z (m): k = 0.15 raw 0.0465/0.0414/0.0202, with the EKF
0.0229/0.0035/0.0087; k = 1.0 raw 0.399/0.341/0.715, with the EKF 0.0231/0.0017/0.0086 (worst seed
0.0295/0.0038/0.0099); noise-free 0.0226/0.0011/0.0085 (the controller's own start-up transient).
"""
from __future__ import annotations

import math
from typing import Optional

import numpy as np
import pytest

from auv_control.controller_factory import make_controller
from auv_control.mrafc import MrafcConfig
from auv_control.reference_state import ReferenceOptions
from auv_guidance import paper_initial_state
from auv_guidance.guidance_config import SpiralSpec, build_reference
from auv_msgs_py.config_loading import ConfigError
from auv_sim import GaussianNoiseConfig, GaussianSensorNoise, PaperNoiseConfig, PaperSensorNoise, Plant, Vehicle
from auv_sim.estimation import EstimatorConfig, VehicleEkf, VehicleJacobian, chi2_quantile_6, wrap_to_pi

DT = 0.005


def _state(rng: np.random.Generator) -> np.ndarray:
    x = rng.normal(size=12)
    x[3:5] *= 0.4  # away from the pitch singularity
    return x


def test_jacobian_equals_finite_differences_of_the_model(paper_auv: Vehicle) -> None:
    jac = VehicleJacobian(paper_auv)
    rng = np.random.default_rng(1)
    for _ in range(30):
        x, tau = _state(rng), rng.normal(size=6) * 3.0
        num = np.zeros((12, 12))
        for j in range(12):
            e = np.zeros(12)
            e[j] = 1e-6
            num[:, j] = (paper_auv.dynamics(x + e, tau) - paper_auv.dynamics(x - e, tau)) / 2e-6
        np.testing.assert_allclose(jac(x), num, rtol=1e-6, atol=1e-6)


def test_predict_only_is_the_plant_and_the_covariance_grows(paper_auv: Vehicle) -> None:
    for integrator in ("rk4", "euler"):
        plant = Plant(paper_auv, integrator)
        ekf = VehicleEkf(paper_auv, EstimatorConfig(integrator=integrator), paper_initial_state())
        x = paper_initial_state()
        rng = np.random.default_rng(2)
        trace0 = np.trace(ekf.covariance[:3, :3])
        for _ in range(400):
            thrusts = rng.normal(size=6) * 20.0  # beyond the limits at times: both saturate alike
            x = plant.step(x, thrusts, DT)
            ekf.predict(thrusts, DT)
        np.testing.assert_array_equal(ekf.state, x)
        p = ekf.covariance
        np.testing.assert_array_equal(p, p.T)
        assert np.trace(p[:3, :3]) > trace0
        assert np.linalg.eigvalsh(p).min() > 0.0


def test_config_is_validated_and_derived_from_the_noise_model() -> None:
    with pytest.raises(ConfigError, match="pose_std"):
        EstimatorConfig(pose_std=(0.1,) * 5)
    with pytest.raises(ConfigError, match="integrator"):
        EstimatorConfig(integrator="rk45")
    with pytest.raises(ConfigError, match="gate_probability"):
        EstimatorConfig(gate_probability=1.0)
    paper = EstimatorConfig.from_sensor_noise(PaperSensorNoise(PaperNoiseConfig(gain=0.7)))
    assert paper.pose_common_std == pytest.approx(0.7) and paper.pose_std == (0.0,) * 6
    assert not paper.fuse_velocity  # the paper's noise leaves nu alone: nothing is measured there
    cov = paper.pose_covariance()
    np.testing.assert_allclose(cov - paper.minimum_std**2 * np.eye(6), 0.49 * np.ones((6, 6)), rtol=1e-12)
    gauss = EstimatorConfig.from_sensor_noise(
        GaussianSensorNoise(GaussianNoiseConfig(position_std=0.2, attitude_std=0.01, linear_velocity_std=0.05,
                                                angular_velocity_std=0.002)), acceleration_std=0.1)
    assert gauss.pose_std == pytest.approx((0.2, 0.2, 0.2, 0.01, 0.01, 0.01))
    assert gauss.fuse_velocity and gauss.velocity_std == pytest.approx((0.05,) * 3 + (0.002,) * 3)
    assert gauss.acceleration_std == (0.1,) * 6


def test_config_loads_from_a_yaml_section(tmp_path) -> None:
    from auv_msgs_py.config_loading import load_dataclass

    path = tmp_path / "scenario.yaml"
    path.write_text("estimator:\n  acceleration_std: 0.05\n  pose_std: [0.1, 0.1, 0.2, 0.01, 0.01, 0.02]\n"
                    "  fuse_velocity: true\n")
    cfg = load_dataclass(EstimatorConfig, path, section="estimator")
    assert cfg.acceleration_std == (0.05,) * 6 and cfg.pose_std[2] == 0.2 and cfg.fuse_velocity
    path.write_text("estimator:\n  pose_std: [0.1, 0.1]\n")
    with pytest.raises(ConfigError, match="estimator.pose_std.*expected 6 numbers"):
        load_dataclass(EstimatorConfig, path, section="estimator")


def test_rejects_non_finite_and_outlier_measurements(paper_auv: Vehicle) -> None:
    cfg = EstimatorConfig(pose_std=(0.05,) * 6)
    ekf = VehicleEkf(paper_auv, cfg, paper_initial_state())
    x0, p0 = ekf.state, ekf.covariance
    z = ekf.state[:6]
    bad = z.copy()
    bad[2] = math.nan
    assert not ekf.update_pose(bad)
    far = z.copy()
    far[0] += 50.0  # 50 m: ~100 sigma of the innovation
    assert not ekf.update_pose(far)
    assert not ekf.update_velocity([math.inf] + [0.0] * 5)
    np.testing.assert_array_equal(ekf.state, x0)
    np.testing.assert_array_equal(ekf.covariance, p0)
    assert (ekf.pose_counts.non_finite, ekf.pose_counts.gated, ekf.pose_counts.accepted) == (1, 1, 0)
    assert ekf.velocity_counts.non_finite == 1
    with pytest.raises(ValueError, match="6 components"):
        ekf.update_pose(z[:5])
    near = z.copy()
    near[0] += 0.1
    assert ekf.update_pose(near) and ekf.pose_counts.accepted == 1
    assert 0.0 < ekf.state[0] - x0[0] < 0.1
    assert np.trace(ekf.covariance) < np.trace(p0)


def test_gate_is_the_chi_square_quantile() -> None:
    from scipy.stats import chi2

    for p in (0.5, 0.99, 1.0 - 1e-6, 1.0 - 1e-9):
        assert chi2_quantile_6(p) == pytest.approx(chi2.ppf(p, 6), rel=1e-9)


def test_angle_innovation_is_wrapped(paper_auv: Vehicle) -> None:
    x0 = paper_initial_state()
    x0[5] = math.pi - 0.01
    ekf = VehicleEkf(paper_auv, EstimatorConfig(pose_std=(0.05,) * 6), x0)
    z = x0[:6].copy()
    z[5] = -math.pi + 0.01  # 0.02 rad past +pi, measured wrapped
    assert ekf.update_pose(z)
    assert math.pi - 0.01 < ekf.state[5] < math.pi + 0.01
    np.testing.assert_allclose(wrap_to_pi(np.array([3 * math.pi, -0.5])), [-math.pi, -0.5])


def test_estimate_is_consistent_with_its_covariance(paper_auv: Vehicle) -> None:
    """Monte Carlo: process noise drawn as the filter models it (acceleration held over each step),
    Gaussian pose and velocity noise, the initial error drawn from P0. The NEES at the end of 30
    independent 2 s runs averages inside the two-sided 99 % chi-square band chi2(12 N) / N."""
    from scipy.stats import chi2

    plant = Plant(paper_auv, "rk4")
    thrusts = paper_auv.allocation.allocate(np.array([2.0, 0.0, 1.0, 0.0, 0.0, 0.3]))
    runs, values = 30, []
    for run in range(runs):
        noise = GaussianSensorNoise(GaussianNoiseConfig(seed=run, position_std=0.1, attitude_std=0.02,
                                                        linear_velocity_std=0.02, angular_velocity_std=0.01))
        cfg = EstimatorConfig.from_sensor_noise(noise, acceleration_std=(0.05,) * 6)
        rng = np.random.default_rng(100 + run)
        x = paper_initial_state()
        ekf = VehicleEkf(paper_auv, cfg, x)
        ekf.reset(x + np.linalg.cholesky(ekf.covariance) @ rng.normal(size=12))
        for k in range(400):
            a = rng.normal(size=6) * np.array(cfg.acceleration_std) / math.sqrt(DT)
            x = plant.step(x, thrusts, DT, tau_ext=paper_auv.M @ a)  # nu' gets a
            ekf.predict(thrusts, DT)
            assert ekf.update(noise.measure(k, x))
        values.append(ekf.nees(x))
    lo, hi = chi2.ppf([0.005, 0.995], 12 * runs) / runs
    assert lo < float(np.mean(values)) < hi, (lo, np.mean(values), hi)
    # the same runs with the velocity noise understated 10x: the filter is overconfident, NEES far out
    ekf_bad_nees = _nees_with_understated_noise(paper_auv, plant, thrusts)
    assert ekf_bad_nees > hi, (ekf_bad_nees, hi)


def _nees_with_understated_noise(vehicle: Vehicle, plant: Plant, thrusts: np.ndarray) -> float:
    values = []
    for run in range(10):
        noise = GaussianSensorNoise(GaussianNoiseConfig(seed=run, position_std=0.1, attitude_std=0.02,
                                                        linear_velocity_std=0.02, angular_velocity_std=0.01))
        cfg = EstimatorConfig.from_sensor_noise(noise, acceleration_std=(0.05,) * 6,
                                                velocity_std=(0.002,) * 3 + (0.001,) * 3, gate_probability=0.999999999)
        x = paper_initial_state()
        ekf = VehicleEkf(vehicle, cfg, x)
        for k in range(400):
            x = plant.step(x, thrusts, DT)
            ekf.predict(thrusts, DT)
            ekf.update(noise.measure(k, x))
        values.append(ekf.nees(x))
    return float(np.mean(values))


def test_wrench_states_estimate_an_unmodelled_constant_wrench(paper_auv: Vehicle) -> None:
    """A constant external wrench the model does not know, pose and DVL/gyro measurements: the
    18-state filter (wrench random walk) converges to it within its own covariance, and its velocity
    estimate has less than half the 12-state filter's bias."""
    noise = GaussianSensorNoise(GaussianNoiseConfig(seed=5, position_std=0.05, attitude_std=0.01,
                                                    linear_velocity_std=0.01, angular_velocity_std=0.005))
    tau_ext = np.array([1.5, -1.0, 0.8, 0.0, 0.3, 0.2])
    plant = Plant(paper_auv, "rk4")
    thrusts = paper_auv.allocation.allocate(np.array([2.0, 0.0, 0.0, 0.0, 0.0, 0.0]))
    filters = {ww: VehicleEkf(paper_auv, EstimatorConfig.from_sensor_noise(noise, wrench_walk_std=ww),
                              paper_initial_state()) for ww in (0.0, 0.1)}
    assert (filters[0.0].n, filters[0.1].n) == (12, 18)
    x = paper_initial_state()
    errors: dict[float, list[np.ndarray]] = {0.0: [], 0.1: []}
    for k in range(4000):
        x = plant.step(x, thrusts, DT, tau_ext=tau_ext)
        z = noise.measure(k, x)
        for ww, ekf in filters.items():
            ekf.predict(thrusts, DT)
            ekf.update(z)
            if k >= 3000:
                errors[ww].append(ekf.state[6:9] - x[6:9])
    sigma = np.sqrt(np.diag(filters[0.1].P)[12:])  # the wrench block of the 18x18 covariance
    assert np.all(np.abs(filters[0.1].wrench - tau_ext) < 4.0 * sigma), (filters[0.1].wrench, sigma)
    assert np.all(sigma < 0.5)  # below the prior 0.5: the measurements pin it down
    np.testing.assert_array_equal(filters[0.0].wrench, np.zeros(6))
    bias = {ww: np.abs(np.mean(e, axis=0)).max() for ww, e in errors.items()}
    assert bias[0.1] < 0.5 * bias[0.0], bias  # measured 0.00058 vs 0.00135 m/s
    assert filters[0.1].covariance.shape == (12, 12)


# --------------------------------------------------------------------------- closed loop


def default_spiral():
    """The default profile's spiral reference (auv_eval profile default: spline-tangent heading)."""
    return build_reference(SpiralSpec(dt=DT, tf=125.0, heading="spline_tangent"))


def mrafc(vehicle: Vehicle):
    """The default profile's MRAFC: tracking design, LMI gains, guidance heading and feed-forward."""
    return make_controller("mrafc", vehicle, MrafcConfig(
        design="tracking", gains="lmi", adaptation_gain=1000.0,
        reference=ReferenceOptions(heading="guidance", velocity="feedforward")))


def closed_loop_position_rms(vehicle: Vehicle, reference, gain: float, seed: int, n_steps: int,
                             estimator: Optional[EstimatorConfig], start: int = 0) -> tuple[np.ndarray, VehicleEkf | None, np.ndarray]:
    """Per-axis position RMS (x, y, z) over steps start..n_steps-1 of MRAFC on ``reference`` with the
    paper's sensor noise of ``gain``, the controller fed the noisy measurement or (``estimator``)
    the EKF's estimate; also the EKF and the run's position-error log (n_steps, 3)."""
    noise = PaperSensorNoise(PaperNoiseConfig(gain=gain, seed=seed))
    plant = Plant(vehicle, "rk4")
    controller = mrafc(vehicle)
    x = paper_initial_state()
    controller.reset(x)
    ekf = None
    err = np.empty((n_steps, 3))
    for k in range(n_steps):
        z = noise.measure(k, x)
        if estimator is not None:
            if ekf is None:  # started from the first measurement, its pose uncertainty that of the sensor
                p0 = np.diag(np.array(estimator.initial_std) ** 2)
                p0[:6, :6] = estimator.pose_covariance()
                ekf = VehicleEkf(vehicle, estimator)
                ekf.reset(np.concatenate((z[:6], np.zeros(6))), p0)
            else:
                ekf.update(z)
            feedback = ekf.state
        else:
            feedback = z
        eta_ref, nu_ref = reference.sample(min(k, len(reference) - 1))
        out = controller.update(k * DT, feedback, eta_ref, nu_ref)
        err[k] = x[:3] - eta_ref[:3]
        x = plant.step(x, out.thrusts, DT)
        if ekf is not None:
            ekf.predict(out.thrusts, DT)
    return np.sqrt(np.mean(err[start:] ** 2, axis=0)), ekf, err


@pytest.fixture(scope="module")
def spiral():
    return default_spiral()


@pytest.mark.parametrize("gain, target", [(0.15, 0.03), (1.0, 0.15)])
def test_estimator_brings_the_closed_loop_within_the_target(paper_auv: Vehicle, spiral, gain: float,
                                                            target: float) -> None:
    """30 s of the spiral, two seeds, RMS over 10-30 s (past the start-up transient, which alone
    is ~0.05 m on x over a 30 s run and is diluted over the full 125 s): with the estimator every
    axis is within the issue's target, and the error the noise adds to the noise-free run (the
    RMS of the difference of the two position-error logs) is less than half the raw
    measurement's. The difference, not the RMS itself: the MRAFC's integral action leaves a
    deterministic error of ~0.015 m on x in this window that no estimator can remove. Rejected
    samples are only those whose noise draw wraps the measured angles past +-pi (|n| > ~3 rad,
    about 0.3 % of the draws at k = 1): their angles disagree with the positions by 2 pi."""
    n, start = 6000, 2000
    _, _, noise_free = closed_loop_position_rms(paper_auv, spiral, 0.0, 0, n, None, start)
    for seed in (0, 1):
        cfg = EstimatorConfig.from_sensor_noise(PaperSensorNoise(PaperNoiseConfig(gain=gain, seed=seed)))
        raw, _, raw_err = closed_loop_position_rms(paper_auv, spiral, gain, seed, n, None, start)
        est, ekf, est_err = closed_loop_position_rms(paper_auv, spiral, gain, seed, n, cfg, start)
        assert ekf is not None and ekf.pose_counts.accepted + ekf.pose_counts.gated == n - 1
        assert ekf.pose_counts.non_finite == 0 and ekf.pose_counts.gated <= (0 if gain < 0.5 else n // 200)
        assert np.all(est <= target), (gain, seed, est)
        added = {name: np.sqrt(np.mean((log[start:] - noise_free[start:]) ** 2, axis=0))
                 for name, log in (("raw", raw_err), ("estimator", est_err))}
        assert np.all(added["estimator"] < 0.5 * added["raw"]), (gain, seed, added)
        if gain >= 1.0:
            assert np.all(raw > target), (gain, seed, raw)  # the raw measurement misses the target
