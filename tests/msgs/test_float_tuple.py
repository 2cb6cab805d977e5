"""config_loading.float_tuple, the one check behind every vector field of the config dataclasses
(vehicle vectors, disturbance wrenches, noise and estimator standard deviations, the sensor bias):
each bad value is a ConfigError naming the field with what was expected."""
from __future__ import annotations

import math

import pytest

from auv_msgs_py.config_loading import ConfigError, float_tuple
from auv_sim.disturbance import ConstantWrenchConfig
from auv_sim.sensor_noise import GaussianNoiseConfig


def test_numbers_become_a_float_tuple_and_a_scalar_is_broadcast_only_when_asked() -> None:
    assert float_tuple([1, 2, 3], 3, "v") == (1.0, 2.0, 3.0)
    assert float_tuple(0.5, 4, "v", broadcast=True) == (0.5,) * 4
    with pytest.raises(ConfigError, match="field 'v': expected 3 numbers, got 0.5"):
        float_tuple(0.5, 3, "v")
    with pytest.raises(ConfigError, match="expected a number or 3 numbers, got 'abc'"):
        float_tuple("abc", 3, "v", broadcast=True)
    with pytest.raises(ConfigError, match="expected a number or 3 numbers, got True"):
        float_tuple(True, 3, "v", broadcast=True)  # a bool is not a number here


@pytest.mark.parametrize("value, bound, problem", [
    ([1.0, 2.0], "", r"expected 3 numbers \(x, y, z\), got 2"),
    ([1.0, math.nan, 0.0], "", r"must be finite, got \(1.0, nan, 0.0\)"),
    ([1.0, math.inf, 0.0], ">= 0", r"must be finite and >= 0"),
    ([1.0, -0.1, 0.0], ">= 0", r"must be finite and >= 0, got \(1.0, -0.1, 0.0\)"),
    ([1.0, 0.0, 2.0], "> 0", r"must be finite and > 0"),
])
def test_bad_values_name_the_field_and_the_rule(value: list[float], bound: str, problem: str) -> None:
    with pytest.raises(ConfigError, match=r"field 'vec': " + problem):
        float_tuple(value, 3, "vec", bound=bound, labels=" (x, y, z)")


def test_the_config_dataclasses_use_it() -> None:
    assert ConstantWrenchConfig(wrench=2.0).wrench == (2.0,) * 6
    with pytest.raises(ConfigError, match=r"field 'wrench': expected 6 numbers \(X, Y, Z, K, M, N\), got 5"):
        ConstantWrenchConfig(wrench=[0.0] * 5)
    with pytest.raises(ConfigError, match=r"field 'bias': expected 12 numbers \(eta then nu\), got 6"):
        GaussianNoiseConfig(bias=[0.0] * 6)
    with pytest.raises(ConfigError, match=r"field 'bias': expected 12 numbers, got 0.1"):
        GaussianNoiseConfig(bias=0.1)  # was a TypeError traceback before float_tuple
