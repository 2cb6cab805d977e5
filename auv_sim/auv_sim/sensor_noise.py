"""Seeded sensor-noise models for odometry (MODEL.md section 4): x_true (12,) -> x_measured or None.

Each sample's random draws come from numpy.random.Generator(PCG64([seed, key])), where key is the
sample's integer step index k or stamp in ns: the measurement is a pure function of (seed, key,
x_true), so separate processes and replays agree bit for bit whatever order samples are taken in.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal, Protocol, Sequence

import numpy as np

from auv_msgs_py.config_loading import float_tuple, require

Vector3 = tuple[float, float, float]
State12 = tuple[float, float, float, float, float, float, float, float, float, float, float, float]

_ZERO_STATE: State12 = (0.0,) * 12  # type: ignore[assignment]


def std_vector(value: object, n: int, name: str, positive: bool = False) -> tuple[float, ...]:
    """n standard deviations from one number (all n alike) or n numbers, finite and >= 0 (> 0 if positive)."""
    return float_tuple(value, n, name, broadcast=True, bound="> 0" if positive else ">= 0")


def _std3(value: object, name: str) -> Vector3:
    """A standard deviation for an axis group: one number for the three axes or three numbers, >= 0."""
    return std_vector(value, 3, name)  # type: ignore[return-value]


def sample_generator(seed: int, key: int) -> np.random.Generator:
    """The generator of one sample: Generator(PCG64([seed, key])) (both non-negative integers)."""
    return np.random.Generator(np.random.PCG64([int(seed), int(key)]))


def _check_key(key: int) -> int:
    k = int(key)
    if k != key or k < 0:
        raise ValueError(f"sample key must be a non-negative integer (step index or ns), got {key!r}")
    return k


class SensorNoise(Protocol):
    """A noise model: measure(key, x_true) -> x_measured (12,) or None (dropped), and covariances."""

    def measure(self, key: int, x_true: Sequence[float] | np.ndarray) -> np.ndarray | None: ...

    def covariance(self) -> tuple[np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class GaussianNoiseConfig:
    """Independent Gaussian noise per axis group, a constant bias and random dropouts.

    Std devs: position (m), attitude (rad, on phi theta psi), linear velocity (m/s), angular
    velocity (rad/s); each one number or three. ``bias`` (12,) is added to every sample. A sample is
    dropped (measure returns None) with probability ``dropout_probability``.
    """

    seed: int = 0
    position_std: float | Vector3 = 0.0
    attitude_std: float | Vector3 = 0.0
    linear_velocity_std: float | Vector3 = 0.0
    angular_velocity_std: float | Vector3 = 0.0
    bias: State12 = _ZERO_STATE
    dropout_probability: float = 0.0

    def __post_init__(self) -> None:
        require(self.seed >= 0, "seed", f"must be >= 0, got {self.seed}")
        for name in ("position_std", "attitude_std", "linear_velocity_std", "angular_velocity_std"):
            object.__setattr__(self, name, _std3(getattr(self, name), name))
        object.__setattr__(self, "bias", float_tuple(self.bias, 12, "bias", labels=" (eta then nu)"))
        p = self.dropout_probability
        require(0.0 <= p < 1.0, "dropout_probability", f"must be in [0, 1), got {p}")

    @property
    def std(self) -> np.ndarray:
        """Std dev per state component (12,)."""
        return np.array(
            self.position_std + self.attitude_std + self.linear_velocity_std + self.angular_velocity_std
        )


@dataclass(frozen=True)
class PaperNoiseConfig:
    """The paper's noise n_k = gain * N(0, 1): ONE draw per step added to all six eta components.

    MODEL.md section 4: gain k = 0.15 (limits tried at 0.7 and 1.0); nu is not perturbed.
    """

    gain: float = 0.15
    seed: int = 0

    def __post_init__(self) -> None:
        require(self.gain >= 0.0, "gain", f"must be >= 0, got {self.gain}")
        require(self.seed >= 0, "seed", f"must be >= 0, got {self.seed}")


@dataclass(frozen=True)
class SensorNoiseConfig:
    """Which noise model a scenario uses, with its parameters (the YAML form)."""

    model: Literal["none", "gaussian", "paper"] = "none"
    gaussian: GaussianNoiseConfig = field(default_factory=GaussianNoiseConfig)
    paper: PaperNoiseConfig = field(default_factory=PaperNoiseConfig)


class GaussianSensorNoise:
    """Evaluates a GaussianNoiseConfig (all-zero config: ideal sensor, returns a copy of x_true)."""

    def __init__(self, config: GaussianNoiseConfig | None = None):
        self.config: GaussianNoiseConfig = config if config is not None else GaussianNoiseConfig()
        self._std = self.config.std
        self._bias = np.array(self.config.bias)

    def measure(self, key: int, x_true: Sequence[float] | np.ndarray) -> np.ndarray | None:
        """x_true + bias + std * N(0, I) for sample ``key``, or None if the sample is dropped."""
        rng = sample_generator(self.config.seed, _check_key(key))
        drop = rng.random() < self.config.dropout_probability
        noise = rng.standard_normal(12)
        if drop:
            return None
        return np.asarray(x_true, dtype=float) + self._bias + self._std * noise

    def covariance(self) -> tuple[np.ndarray, np.ndarray]:
        """(pose 6x6, twist 6x6) covariance of the random part (the bias is deterministic)."""
        var = self._std**2
        return np.diag(var[:6]), np.diag(var[6:])


class PaperSensorNoise:
    """Evaluates a PaperNoiseConfig: eta_measured = eta + n_k [1, 1, 1, 1, 1, 1], nu unchanged."""

    def __init__(self, config: PaperNoiseConfig | None = None):
        self.config: PaperNoiseConfig = config if config is not None else PaperNoiseConfig()

    def sample(self, key: int) -> float:
        """n_k = gain * N(0, 1) of step ``key`` (also usable as the plant's noisy attitude offset)."""
        return self.config.gain * float(sample_generator(self.config.seed, _check_key(key)).standard_normal())

    def measure(self, key: int, x_true: Sequence[float] | np.ndarray) -> np.ndarray:
        x = np.array(x_true, dtype=float)
        x[:6] += self.sample(key)
        return x

    def covariance(self) -> tuple[np.ndarray, np.ndarray]:
        """Pose covariance gain^2 * ones(6, 6) (one shared draw: fully correlated), twist zero."""
        return np.full((6, 6), self.config.gain**2), np.zeros((6, 6))


def build_sensor_noise(config: SensorNoiseConfig) -> GaussianSensorNoise | PaperSensorNoise:
    """The model a SensorNoiseConfig names ("none" is an ideal Gaussian model with zero std)."""
    if config.model == "paper":
        return PaperSensorNoise(config.paper)
    if config.model == "gaussian":
        return GaussianSensorNoise(config.gaussian)
    return GaussianSensorNoise(GaussianNoiseConfig())
