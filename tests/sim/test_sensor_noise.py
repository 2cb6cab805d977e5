"""Seeded sensor-noise models: deterministic per (seed, sample key), the configured statistics,
dropouts, and the paper's single shared draw per step (MODEL.md section 4); reported covariances."""
from __future__ import annotations

import numpy as np
import pytest

from auv_msgs_py.config_loading import ConfigError, build_dataclass
from auv_sim.sensor_noise import (
    GaussianNoiseConfig,
    GaussianSensorNoise,
    PaperNoiseConfig,
    PaperSensorNoise,
    SensorNoiseConfig,
    build_sensor_noise,
)

X_TRUE = np.array([2.5, -2.5, 1.0, 0.01, -0.02, 3.1, 0.1, 0.0, -0.05, 0.0, 0.01, 0.02])
STDS = (0.05, 0.01, 0.02, 0.003)


def gaussian(seed: int = 11, **extra: object) -> GaussianSensorNoise:
    return GaussianSensorNoise(
        GaussianNoiseConfig(
            seed=seed,
            position_std=STDS[0],
            attitude_std=STDS[1],
            linear_velocity_std=STDS[2],
            angular_velocity_std=STDS[3],
            **extra,  # type: ignore[arg-type]
        )
    )


def test_gaussian_noise_is_deterministic_per_seed_and_key() -> None:
    a, b, other = gaussian(11), gaussian(11), gaussian(12)
    keys = [0, 1, 2, 5_000_000, 125_000_000_000]
    first = [a.measure(k, X_TRUE) for k in keys]
    second = [b.measure(k, X_TRUE) for k in reversed(keys)][::-1]  # any order, same samples
    for m1, m2 in zip(first, second):
        np.testing.assert_array_equal(m1, m2)
    assert not np.array_equal(a.measure(1, X_TRUE), other.measure(1, X_TRUE))
    assert not np.array_equal(a.measure(1, X_TRUE), a.measure(2, X_TRUE))
    with pytest.raises(ValueError):
        a.measure(-1, X_TRUE)


def test_gaussian_noise_statistics_bias_and_covariance() -> None:
    bias = tuple(np.linspace(-0.1, 0.1, 12))
    noise = gaussian(3, bias=bias)
    n = 8000
    samples = np.array([noise.measure(k, X_TRUE) for k in range(n)]) - X_TRUE
    expected_std = np.repeat(STDS, 3)
    np.testing.assert_allclose(samples.std(axis=0), expected_std, rtol=0.05)
    assert np.all(np.abs(samples.mean(axis=0) - bias) < 4 * expected_std / np.sqrt(n))
    # Independent axes: off-diagonal correlations are small.
    corr = np.corrcoef(samples.T)
    assert np.max(np.abs(corr - np.eye(12))) < 0.06
    pose, twist = noise.covariance()
    np.testing.assert_allclose(pose, np.diag(np.repeat(STDS[:2], 3) ** 2))
    np.testing.assert_allclose(twist, np.diag(np.repeat(STDS[2:], 3) ** 2))


def test_dropout_returns_none_at_the_configured_rate() -> None:
    noise = gaussian(5, dropout_probability=0.2)
    results = [noise.measure(k, X_TRUE) for k in range(5000)]
    dropped = sum(r is None for r in results)
    assert dropped / 5000 == pytest.approx(0.2, abs=0.02)
    assert all(r is None or r.shape == (12,) for r in results)
    # Dropping is part of the keyed sample: the same keys are dropped again.
    assert [noise.measure(k, X_TRUE) is None for k in range(200)] == [r is None for r in results[:200]]


def test_ideal_config_returns_the_true_state() -> None:
    ideal = build_sensor_noise(SensorNoiseConfig())
    np.testing.assert_array_equal(ideal.measure(7, X_TRUE), X_TRUE)
    pose, twist = ideal.covariance()
    assert not pose.any() and not twist.any()


def test_paper_noise_is_one_draw_shared_by_the_six_pose_components() -> None:
    noise = PaperSensorNoise(PaperNoiseConfig(gain=0.15, seed=2))
    n = 8000
    offsets = []
    for k in range(n):
        m = noise.measure(k, X_TRUE)
        d = m[:6] - X_TRUE[:6]
        np.testing.assert_allclose(d, np.full(6, d[0]), atol=1e-12)
        np.testing.assert_array_equal(m[6:], X_TRUE[6:])
        assert d[0] == pytest.approx(noise.sample(k), abs=1e-12)
        offsets.append(d[0])
    offsets = np.array(offsets)
    assert offsets.std() == pytest.approx(0.15, rel=0.05)
    assert abs(offsets.mean()) < 4 * 0.15 / np.sqrt(n)
    np.testing.assert_array_equal(PaperSensorNoise(PaperNoiseConfig(seed=2)).measure(9, X_TRUE), noise.measure(9, X_TRUE))
    pose, twist = noise.covariance()
    np.testing.assert_allclose(pose, np.full((6, 6), 0.0225))
    assert not twist.any()


def test_noise_config_from_mapping_names_bad_fields() -> None:
    config = build_dataclass(SensorNoiseConfig, {"model": "paper", "paper": {"gain": 0.7, "seed": 4}})
    model = build_sensor_noise(config)
    assert isinstance(model, PaperSensorNoise) and model.config.gain == 0.7
    with pytest.raises(ConfigError) as info:
        build_dataclass(SensorNoiseConfig, {"model": "gaussian", "gaussian": {"position_std": -0.1}}, prefix="noise")
    assert info.value.field == "noise.gaussian.position_std"
    with pytest.raises(ConfigError) as info:
        build_dataclass(SensorNoiseConfig, {"model": "gaussian", "gaussian": {"dropout_probability": 1.0}})
    assert info.value.field == "gaussian.dropout_probability"
    with pytest.raises(ConfigError) as info:
        build_dataclass(SensorNoiseConfig, {"model": "pink"})
    assert info.value.field == "model"
