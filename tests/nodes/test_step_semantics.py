"""The nodes' per-step functions (auv_sim.nodes.step_semantics) are the in-process runner's
(auv_eval.closed_loop, auv_eval.experiment) bit for bit: same measurement, held-last rule on
dropouts, wrench schedule and guarded plant step."""
from __future__ import annotations

import numpy as np
import pytest

from auv_eval import closed_loop
from auv_eval.experiment import _PlantGuard
from auv_sim.disturbance import ConstantWrenchConfig, DisturbanceSetConfig, StepWrenchConfig, SumDisturbance, WavePulseConfig
from auv_sim.nodes import step_semantics as ss
from auv_sim.plant import Plant
from auv_sim.sensor_noise import GaussianNoiseConfig, GaussianSensorNoise, PaperNoiseConfig, PaperSensorNoise
from auv_sim.vehicle import Vehicle

RNG = np.random.default_rng(7)
NOISES = [None, PaperSensorNoise(PaperNoiseConfig(gain=0.15, seed=3)),
          GaussianSensorNoise(GaussianNoiseConfig(seed=5, position_std=0.1, attitude_std=0.02,
                                                  linear_velocity_std=0.01, dropout_probability=0.3))]


@pytest.mark.parametrize("noise", NOISES, ids=["none", "paper", "gaussian_dropout"])
@pytest.mark.parametrize("mode", ["sensor", "authors"])
def test_measure_matches_closed_loop(noise: object, mode: str) -> None:
    last_a = last_b = None
    for k in range(200):
        x = RNG.normal(size=12)
        a = closed_loop.measure(noise, k, x, mode, last_a)
        b = ss.measure(noise, k, x, mode, last_b)
        for field in ("x_feedback", "heading_xy", "attitude_for_model"):
            va, vb = getattr(a, field), getattr(b, field)
            assert (va is None) == (vb is None)
            if va is not None:
                assert np.array_equal(va, vb)
        last_a = a.x_feedback if mode == "sensor" else None
        last_b = b.x_feedback if mode == "sensor" else None


@pytest.mark.parametrize("noise", NOISES, ids=["none", "paper", "gaussian_dropout"])
@pytest.mark.parametrize("mode", ["sensor", "authors"])
def test_published_measurement_is_the_runners_measured_odometry(noise: object, mode: str) -> None:
    """experiment.measured_odometry's rule: x_meas in sensor mode, the noisy sample (x_true if dropped)
    in the authors' mode."""
    last = None
    dropped = 0
    for k in range(200):
        x = RNG.normal(size=12)
        m = closed_loop.measure(noise, k, x, mode, last)
        got = ss.published_measurement(noise, k, x, mode, last)
        if mode == "sensor" or noise is None:
            expected = m.x_feedback
        else:
            sample = noise.measure(k, x)
            expected = x if sample is None else sample
            dropped += sample is None
        assert np.array_equal(got, expected)
        last = m.x_feedback if mode == "sensor" else None
    if isinstance(noise, GaussianSensorNoise):
        assert dropped > 0 or mode == "sensor"


def test_external_wrench_matches_closed_loop_schedule() -> None:
    cfg = DisturbanceSetConfig(wave_pulses=(WavePulseConfig(amplitude=0.4),),
                               constant=(ConstantWrenchConfig(wrench=(0.1, 0, 0, 0, 0, 0.2)),),
                               steps=(StepWrenchConfig(wrench=(0, 0, 1.0, 0, 0, 0), t0=15.0),))
    dist = SumDisturbance.from_config(cfg)
    dt_ns = 5_000_000
    for k in list(range(2230, 2250)) + list(range(3995, 4050)) + [0, 25000]:
        assert np.array_equal(ss.external_wrench(dist, k, dt_ns), closed_loop.external_wrench(dist, k, dt_ns))
    assert np.array_equal(ss.external_wrench(None, 3, dt_ns), np.zeros(6))
    # the pulse is off at exactly t_on = 11.2 s (strict inequality) and on one step later
    assert not ss.external_wrench(SumDisturbance.from_config(DisturbanceSetConfig(wave_pulses=(WavePulseConfig(),))),
                                  2240, dt_ns).any()


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_plant_step_matches_the_runners_guarded_step(integrator: str) -> None:
    plant = Plant(Vehicle.paper_auv(), integrator)
    guard = _PlantGuard(plant)
    for _ in range(30):
        x = RNG.normal(scale=0.5, size=12)
        f = RNG.normal(scale=3.0, size=6)  # beyond the 1.75 N limits: saturated inside Plant.step
        tau = RNG.normal(scale=0.4, size=6)
        att = RNG.normal(scale=0.1, size=3)
        assert np.array_equal(ss.plant_step(plant, x, f, 0.005, tau, None), guard.step(x, f, 0.005, tau_ext=tau))
        assert np.array_equal(ss.plant_step(plant, x, f, 0.005, tau, att),
                              closed_loop.plant_step(plant, x, f, 0.005, tau, closed_loop.Measurement(x, None, att)))
    blown = ss.plant_step(plant, np.full(12, 1e300), np.zeros(6), 0.005, np.zeros(6), None)
    assert np.isnan(blown).all()


def test_step_time_is_the_integer_ns_convention() -> None:
    for k in (0, 1, 2240, 25000):
        assert ss.step_time(k, 5_000_000) == closed_loop.step_time(k, 5_000_000) == (k * 5_000_000) * 1e-9
    assert ss.step_time(25000, 5_000_000) == pytest.approx(125.0, abs=1e-12)
