"""External disturbance wrenches tau_ext(t) in the body frame (MODEL.md section 4) as pure functions.

Typed config dataclasses (loadable with auv_msgs_py.config_loading) plus evaluators with
``wrench(t)`` (t in seconds) and ``wrench_at_ns(t_ns)`` (integer nanoseconds: on/off instants are
compared exactly, so separate processes switch a pulse on at the same step).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np

from auv_msgs_py.config_loading import float_tuple, require

Wrench6 = tuple[float, float, float, float, float, float]

def _as_wrench(value: object, name: str) -> Wrench6:
    """A scalar (same on all six axes) or six numbers, as a tuple of six finite floats."""
    return float_tuple(value, 6, name, broadcast=True, labels=" (X, Y, Z, K, M, N)")  # type: ignore[return-value]


def seconds_to_ns(t: float) -> int:
    """Seconds to the canonical integer nanoseconds (rounded to the nearest ns)."""
    return int(round(t * 1e9))


class Disturbance(Protocol):
    """Anything that gives a body-frame wrench (6,) [X, Y, Z, K, M, N] at a time."""

    def wrench(self, t: float) -> np.ndarray: ...

    def wrench_at_ns(self, t_ns: int) -> np.ndarray: ...


@dataclass(frozen=True)
class WavePulseConfig:
    """The paper's "40 cm wave": tau_ext = f cos(multiplier * omega * t) for t_on < t < t_off, else 0.

    Defaults are the authors' code (MODEL.md section 4): omega = 20 deg/s (in rad/s), multiplier 2
    (so 2 omega = 0.698 rad/s), on for 11.2 < t < 20.2 s, amplitude 0.4 on every axis (the value
    that reproduces Table II). ``amplitude``: one number for all six axes or six numbers (N, N m).
    """

    amplitude: float | Wrench6 = 0.4
    omega_deg_per_s: float = 20.0
    frequency_multiplier: float = 2.0
    t_on: float = 11.2
    t_off: float = 20.2

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", _as_wrench(self.amplitude, "amplitude"))
        require(self.t_on >= 0.0, "t_on", f"must be >= 0, got {self.t_on}")
        require(self.t_off > self.t_on, "t_off", f"must be > t_on ({self.t_on}), got {self.t_off}")

    @property
    def angular_frequency(self) -> float:
        """multiplier * omega in rad/s (0.698 rad/s for the defaults)."""
        return self.frequency_multiplier * math.radians(self.omega_deg_per_s)


@dataclass(frozen=True)
class ConstantWrenchConfig:
    """A wrench that is always on (e.g. a steady current force), N and N m, body frame."""

    wrench: Wrench6

    def __post_init__(self) -> None:
        object.__setattr__(self, "wrench", _as_wrench(self.wrench, "wrench"))


@dataclass(frozen=True)
class StepWrenchConfig:
    """A wrench that switches on at t0 (for t >= t0) and stays on."""

    wrench: Wrench6
    t0: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "wrench", _as_wrench(self.wrench, "wrench"))
        require(self.t0 >= 0.0, "t0", f"must be >= 0, got {self.t0}")


@dataclass(frozen=True)
class DisturbanceSetConfig:
    """Any number of each disturbance kind, summed (the YAML form of a scenario's disturbance)."""

    wave_pulses: tuple[WavePulseConfig, ...] = ()
    constant: tuple[ConstantWrenchConfig, ...] = ()
    steps: tuple[StepWrenchConfig, ...] = ()


class WavePulse:
    """Evaluates a WavePulseConfig."""

    def __init__(self, config: WavePulseConfig | None = None):
        self.config: WavePulseConfig = config if config is not None else WavePulseConfig()
        self._amplitude = np.array(self.config.amplitude)
        self._w = self.config.angular_frequency
        self._on_ns = seconds_to_ns(self.config.t_on)
        self._off_ns = seconds_to_ns(self.config.t_off)

    def is_active(self, t: float) -> bool:
        """t_on < t < t_off (strict, as in the authors' code)."""
        return self.config.t_on < t < self.config.t_off

    def wrench(self, t: float) -> np.ndarray:
        if not self.is_active(t):
            return np.zeros(6)
        return self._amplitude * math.cos(self._w * t)

    def wrench_at_ns(self, t_ns: int) -> np.ndarray:
        if not self._on_ns < t_ns < self._off_ns:
            return np.zeros(6)
        return self._amplitude * math.cos(self._w * (t_ns * 1e-9))


class ConstantWrench:
    """Evaluates a ConstantWrenchConfig."""

    def __init__(self, config: ConstantWrenchConfig):
        self.config: ConstantWrenchConfig = config
        self._wrench = np.array(config.wrench)

    def wrench(self, t: float) -> np.ndarray:
        return self._wrench.copy()

    def wrench_at_ns(self, t_ns: int) -> np.ndarray:
        return self._wrench.copy()


class StepWrench:
    """Evaluates a StepWrenchConfig: zero before t0, the wrench from t0 on."""

    def __init__(self, config: StepWrenchConfig):
        self.config: StepWrenchConfig = config
        self._wrench = np.array(config.wrench)
        self._t0_ns = seconds_to_ns(config.t0)

    def wrench(self, t: float) -> np.ndarray:
        return self._wrench.copy() if t >= self.config.t0 else np.zeros(6)

    def wrench_at_ns(self, t_ns: int) -> np.ndarray:
        return self._wrench.copy() if t_ns >= self._t0_ns else np.zeros(6)


class SumDisturbance:
    """The sum of several disturbances (no parts: always zero)."""

    def __init__(self, parts: Sequence[Disturbance] = ()):
        self.parts: tuple[Disturbance, ...] = tuple(parts)

    @classmethod
    def from_config(cls, config: DisturbanceSetConfig) -> SumDisturbance:
        parts: list[Disturbance] = [WavePulse(c) for c in config.wave_pulses]
        parts += [ConstantWrench(c) for c in config.constant]
        parts += [StepWrench(c) for c in config.steps]
        return cls(parts)

    def wrench(self, t: float) -> np.ndarray:
        total = np.zeros(6)
        for part in self.parts:
            total += part.wrench(t)
        return total

    def wrench_at_ns(self, t_ns: int) -> np.ndarray:
        total = np.zeros(6)
        for part in self.parts:
            total += part.wrench_at_ns(t_ns)
        return total
