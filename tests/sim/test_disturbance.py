"""Disturbance wrenches: the paper's wave pulse timing and amplitude (MODEL.md section 4), constant,
step and summed wrenches, in float seconds and in exact integer nanoseconds."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_msgs_py.config_loading import ConfigError, build_dataclass
from auv_sim.disturbance import (
    ConstantWrench,
    ConstantWrenchConfig,
    DisturbanceSetConfig,
    StepWrench,
    StepWrenchConfig,
    SumDisturbance,
    WavePulse,
    WavePulseConfig,
)

TWO_OMEGA = 2 * 20.0 * math.pi / 180.0  # 0.698 rad/s


def test_wave_pulse_defaults_are_the_papers() -> None:
    pulse = WavePulse()
    assert pulse.config.angular_frequency == pytest.approx(0.6981317, rel=1e-6)
    for t in (11.3, 12.0, 15.0, 20.1):
        np.testing.assert_allclose(pulse.wrench(t), np.full(6, 0.4 * math.cos(TWO_OMEGA * t)), rtol=1e-14)
    for t in (0.0, 11.0, 11.2, 20.2, 30.0, 125.0):
        np.testing.assert_array_equal(pulse.wrench(t), np.zeros(6))
    # Inside the window the pulse really peaks at the amplitude: cos(2 w t) = -1 at t = 3 pi / (2 w).
    t_peak = 3 * math.pi / TWO_OMEGA  # 13.5 s
    np.testing.assert_allclose(pulse.wrench(t_peak), np.full(6, -0.4), rtol=1e-12)


def test_wave_pulse_in_integer_ns_switches_at_exact_steps() -> None:
    """With dt = 5 ms, 11.2 < k dt < 20.2 holds for k = 2241 .. 4039: exactly 1799 active steps."""
    pulse = WavePulse(WavePulseConfig(amplitude=0.8))
    dt_ns = 5_000_000
    active = [k for k in range(25_001) if np.any(pulse.wrench_at_ns(k * dt_ns) != 0.0)]
    assert active[0] == 2241 and active[-1] == 4039 and len(active) == 1799
    np.testing.assert_allclose(pulse.wrench_at_ns(3000 * dt_ns), 0.8 * math.cos(TWO_OMEGA * 15.0), rtol=1e-14)


def test_wave_pulse_per_axis_amplitude_and_validation() -> None:
    amps = (0.4, 0.0, 0.2, 0.01, 0.0, -0.05)
    pulse = WavePulse(build_dataclass(WavePulseConfig, {"amplitude": list(amps), "t_on": 1.0, "t_off": 2.0}))
    np.testing.assert_allclose(pulse.wrench(1.5), np.array(amps) * math.cos(TWO_OMEGA * 1.5))
    with pytest.raises(ConfigError) as info:
        build_dataclass(WavePulseConfig, {"t_on": 5.0, "t_off": 4.0}, prefix="disturbance")
    assert info.value.field == "disturbance.t_off"
    with pytest.raises(ConfigError) as info:
        build_dataclass(WavePulseConfig, {"amplitude": [1.0, 2.0]})
    assert info.value.field == "amplitude"


def test_constant_step_and_sum() -> None:
    const = ConstantWrench(ConstantWrenchConfig((0.1, 0.0, 0.0, 0.0, 0.0, 0.2)))
    step = StepWrench(StepWrenchConfig((0.0, 1.0, 0.0, 0.0, 0.0, 0.0), t0=3.0))
    np.testing.assert_array_equal(step.wrench(2.999), np.zeros(6))
    np.testing.assert_array_equal(step.wrench(3.0), [0, 1, 0, 0, 0, 0])
    np.testing.assert_array_equal(step.wrench_at_ns(2_999_999_999), np.zeros(6))
    np.testing.assert_array_equal(step.wrench_at_ns(3_000_000_000), [0, 1, 0, 0, 0, 0])
    total = SumDisturbance([const, step, WavePulse()])
    np.testing.assert_allclose(total.wrench(15.0), np.array([0.1, 1, 0, 0, 0, 0.2]) + 0.4 * math.cos(TWO_OMEGA * 15.0))
    np.testing.assert_array_equal(SumDisturbance().wrench(1.0), np.zeros(6))
    config = build_dataclass(
        DisturbanceSetConfig,
        {"wave_pulses": [{"amplitude": 0.4}], "constant": [{"wrench": [0.5] * 6}], "steps": [{"wrench": [1, 0, 0, 0, 0, 0], "t0": 1}]},
    )
    built = SumDisturbance.from_config(config)
    np.testing.assert_allclose(built.wrench(0.5), np.full(6, 0.5))
    np.testing.assert_allclose(built.wrench(12.0), np.full(6, 0.5) + np.array([1, 0, 0, 0, 0, 0]) + 0.4 * math.cos(TWO_OMEGA * 12.0))
