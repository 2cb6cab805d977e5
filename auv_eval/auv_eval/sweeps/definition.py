"""A sweep's definition (issue 5; docs/sweeps/): the scenario, profile, controllers, seeds, the grid
of disturbance amplitudes, noise levels and levels of one scenario parameter (e.g. the plant mismatch),
and whether the adaptive laws adapt (a definition file in config/sweeps/ or the CLI's arguments), its
grid points, and the resolved scenario of one run at a point. A definition file may list
``scenarios:`` instead of one ``scenario:``: the same sweep of each (load_sweep_suite)."""
from __future__ import annotations

import itertools
import math
import os
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Sequence

from auv_control.controller_factory import CONTROLLER_NAMES
from auv_msgs_py.config_loading import ConfigError, build_dataclass, load_yaml_mapping, share_file

from ..experiment.scenario import Overrides, Scenario, resolve_scenario
from .scenario_edits import with_adaptation, with_estimator, with_parameter, with_levels
from .statistics import DEFAULT_LOST_POSITION_RMS_M

SWEEP_DIR = "config/sweeps"
AXIS_NAMES: tuple[str, ...] = ("disturbance_amplitude", "noise_level", "parameter_level")
_REPORTED: set[str] = set()


def _levels(values: tuple[float, ...] | None, name: str) -> tuple[float, ...] | None:
    if values is None:
        return None
    if not values:
        raise ConfigError(name, "must list at least one level")
    for v in values:
        if not math.isfinite(v) or v < 0.0:
            raise ConfigError(name, f"levels must be finite numbers >= 0, got {v!r}")
    if len(set(values)) != len(values):
        raise ConfigError(name, f"levels must be distinct, got {list(values)}")
    return tuple(sorted(float(v) for v in values))


@dataclass(frozen=True)
class ParameterAxis:
    """A swept scenario parameter: at level s every listed field of the resolved scenario is
    ``a + b * s`` for its ``[a, b]`` (dotted paths, list items by index: ``plant.mass_scale``,
    ``disturbance.0.amplitude``). One level moves several fields together, e.g. a mismatch level
    scaling the plant's mass, damping and buoyancy errors at once (config/sweeps/robust_mismatch_limits)."""

    name: str
    levels: tuple[float, ...]
    fields: dict[str, tuple[float, float]]

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ConfigError("name", f"must be an identifier, got {self.name!r}")
        if not self.fields:
            raise ConfigError("fields", "must list at least one field: [value at level 0, change per level]")
        object.__setattr__(self, "levels", _levels(self.levels, "levels"))

    def values(self, level: float) -> dict[str, float]:
        return {path: a + b * level for path, (a, b) in self.fields.items()}


@dataclass(frozen=True)
class SweepSpec:
    """What a sweep runs (also the schema of a sweep definition file in config/sweeps/).

    ``seeds``: a count N (seeds 0 .. N-1) or an explicit list. Levels: None keeps the scenario's
    value on that axis; lists are sorted. ``parameter``: a third axis (ParameterAxis). ``adaptation``
    off: the MRAC and MRAFC with their adaptation switched off (sweeps.scenario_edits.with_adaptation),
    their reason to exist measured against themselves; ``estimator`` off: the scenario's state estimator
    switched off (sweeps.scenario_edits.with_estimator), the controllers fed the noisy measurement.
    ``lost_position_rms`` (m): see sweeps.statistics.
    """

    scenario: str
    profile: Literal["paper", "default"] = "default"
    controllers: tuple[str, ...] = CONTROLLER_NAMES
    seeds: int | tuple[int, ...] = 16
    disturbance_amplitudes: tuple[float, ...] | None = None
    noise_levels: tuple[float, ...] | None = None
    duration: float | None = None
    parameter: ParameterAxis | None = None
    adaptation: Literal["on", "off"] = "on"
    estimator: Literal["on", "off"] = "on"
    lost_position_rms: float = DEFAULT_LOST_POSITION_RMS_M
    description: str = ""

    def __post_init__(self) -> None:
        if not self.controllers or any(c not in CONTROLLER_NAMES for c in self.controllers):
            raise ConfigError("controllers", f"must be a non-empty list of {list(CONTROLLER_NAMES)}, "
                                             f"got {list(self.controllers)}")
        if len(set(self.controllers)) != len(self.controllers):
            raise ConfigError("controllers", f"must be distinct, got {list(self.controllers)}")
        seeds = self.seeds
        if isinstance(seeds, int) and not isinstance(seeds, bool):
            if seeds < 1:
                raise ConfigError("seeds", f"must be >= 1, got {seeds}")
            seeds = tuple(range(seeds))
        seeds = tuple(seeds)
        if not seeds or any(isinstance(s, bool) or not isinstance(s, int) or s < 0 for s in seeds):
            raise ConfigError("seeds", f"must be a count >= 1 or a list of integers >= 0, got {self.seeds!r}")
        if len(set(seeds)) != len(seeds):
            raise ConfigError("seeds", f"must be distinct, got {list(seeds)}")
        object.__setattr__(self, "seeds", seeds)
        object.__setattr__(self, "disturbance_amplitudes", _levels(self.disturbance_amplitudes,
                                                                   "disturbance_amplitudes"))
        object.__setattr__(self, "noise_levels", _levels(self.noise_levels, "noise_levels"))
        if self.duration is not None and not (math.isfinite(self.duration) and self.duration > 0):
            raise ConfigError("duration", f"must be > 0 s, got {self.duration!r}")
        if not (math.isfinite(self.lost_position_rms) and self.lost_position_rms > 0):
            raise ConfigError("lost_position_rms", f"must be > 0 m, got {self.lost_position_rms!r}")

    @property
    def seed_list(self) -> tuple[int, ...]:
        return self.seeds  # type: ignore[return-value]

    @property
    def axes(self) -> tuple[str, ...]:
        """The swept axes, in AXIS_NAMES order."""
        return tuple(a for a, v in zip(AXIS_NAMES, (self.disturbance_amplitudes, self.noise_levels,
                                                     self.parameter)) if v)

    def axis_title(self, axis: str) -> str:
        """The axis as the outputs name it (the parameter axis by its own name)."""
        return self.parameter.name if axis == "parameter_level" and self.parameter else axis

    def to_mapping(self) -> dict[str, Any]:
        return {"scenario": self.scenario, "description": self.description, "profile": self.profile,
                "controllers": list(self.controllers), "seeds": list(self.seed_list),
                "disturbance_amplitudes": None if self.disturbance_amplitudes is None else list(self.disturbance_amplitudes),
                "noise_levels": None if self.noise_levels is None else list(self.noise_levels),
                "duration": self.duration, "adaptation": self.adaptation, "estimator": self.estimator,
                "parameter": None if self.parameter is None else {
                    "name": self.parameter.name, "levels": list(self.parameter.levels),
                    "fields": {k: list(v) for k, v in self.parameter.fields.items()}},
                "lost_position_rms": self.lost_position_rms}


def sweep_definition_path(name_or_path: str) -> Path:
    """A shipped definition NAME (config/sweeps/NAME.yaml) or a path (contains '/' or ends in .yaml)."""
    if "/" in name_or_path or os.sep in name_or_path or name_or_path.endswith((".yaml", ".yml")):
        p = Path(name_or_path)
        if not p.is_file():
            raise ConfigError("<file>", "sweep definition file not found", p)
        return p
    beside = Path(__file__).resolve().parents[2] / SWEEP_DIR
    try:
        directory = beside if beside.is_dir() else share_file("auv_eval", SWEEP_DIR)
    except FileNotFoundError:
        raise ConfigError("definition", f"unknown sweep definition {name_or_path!r} (no {SWEEP_DIR} installed)") from None
    p = directory / f"{name_or_path}.yaml"
    if not p.is_file():
        known = ", ".join(sorted(q.stem for q in directory.glob("*.yaml")))
        raise ConfigError("definition", f"unknown sweep definition {name_or_path!r}; known: {known}")
    return p


def load_sweep_suite(name_or_path: str, **overrides: Any) -> list[SweepSpec]:
    """The SweepSpecs of a definition file, with ``overrides`` (fields not None) replacing its values:
    one per entry of its ``scenarios:`` list (a ``scenario`` override keeps that one only), else one."""
    path = sweep_definition_path(name_or_path)
    data = load_yaml_mapping(path)
    data.update({k: v for k, v in overrides.items() if v is not None})
    scenarios = data.pop("scenarios", None)
    if scenarios is not None and "scenario" not in data:
        if not isinstance(scenarios, list) or not scenarios or not all(isinstance(n, str) for n in scenarios):
            raise ConfigError("scenarios", f"must be a non-empty list of scenario names, got {scenarios!r}", path)
        if len(set(scenarios)) != len(scenarios):
            raise ConfigError("scenarios", f"must be distinct, got {scenarios}", path)
    try:
        return [build_dataclass(SweepSpec, {**data, "scenario": n}) for n in scenarios] if "scenario" not in data \
            else [build_dataclass(SweepSpec, data)]
    except ConfigError as exc:
        raise ConfigError(exc.field, exc.problem, path) from None


def load_sweep_definition(name_or_path: str, **overrides: Any) -> SweepSpec:
    """The SweepSpec of a one-scenario definition file (load_sweep_suite for ``scenarios:`` lists)."""
    specs = load_sweep_suite(name_or_path, **overrides)
    if len(specs) != 1:
        raise ConfigError("scenarios", f"{name_or_path} lists {len(specs)} scenarios: pick one with --scenario")
    return specs[0]


@dataclass(frozen=True)
class GridPoint:
    """One grid point: the wave-pulse amplitude, the noise level and the parameter level (None: the
    scenario's own)."""

    disturbance_amplitude: float | None = None
    noise_level: float | None = None
    parameter_level: float | None = None

    def value(self, axis: str) -> float | None:
        return getattr(self, axis)

    def label(self) -> str:
        parts = [f"{a}={self.value(a):g}" for a in AXIS_NAMES if self.value(a) is not None]
        return ", ".join(parts) or "scenario levels"


def grid(spec: SweepSpec) -> list[GridPoint]:
    """Every combination of the swept levels (amplitude-major, parameter-minor)."""
    amps: Sequence[float | None] = spec.disturbance_amplitudes or (None,)
    noise: Sequence[float | None] = spec.noise_levels or (None,)
    params: Sequence[float | None] = spec.parameter.levels if spec.parameter else (None,)
    return [GridPoint(a, k, s) for a, k, s in itertools.product(amps, noise, params)]


def _warn_once(message: str) -> None:
    """A profile-replacement warning once per process (a sweep resolves its scenario for every run)."""
    if message not in _REPORTED:
        _REPORTED.add(message)
        print(f"warning: {message}", file=sys.stderr)


def point_scenario(spec: SweepSpec, point: GridPoint, controller: str, seed: int) -> Scenario:
    """The resolved scenario of one run: file < profile < (seed, duration, controller) < levels < parameter,
    adaptation, estimator."""
    sc = resolve_scenario(spec.scenario, spec.profile, Overrides(seed=seed, duration=spec.duration, controller=controller),
                          warn=_warn_once)
    sc = with_levels(sc, point.disturbance_amplitude, point.noise_level)
    if spec.parameter is not None and point.parameter_level is not None:
        sc = with_parameter(sc, spec.parameter.values(point.parameter_level))
    sc = sc if spec.adaptation == "on" else with_adaptation(sc, False)
    return with_estimator(sc, spec.estimator == "on")
