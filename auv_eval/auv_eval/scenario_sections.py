"""Validation of each section of a scenario file through the owning package's dataclass (scenario contract).

Where an owner's dataclass does not (yet) have the contract's YAML shape, a small adapter here maps
the contract form onto it: ``trajectory`` (``kind`` + spec fields), ``controller`` (``name`` + each
law's config), ``disturbance`` (a list of ``{kind: ...}`` terms -> DisturbanceSetConfig) and
``noise`` (``kind`` + ``mode`` + model fields -> SensorNoiseConfig). Each ``*_to_yaml`` function is
the inverse: it writes the complete, explicit section a resolved file carries.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, Literal, Mapping

from auv_msgs_py.config_loading import ConfigError, build_dataclass, require_kind, require_mapping
from auv_control.lqr import LqrConfig
from auv_control.mrac import MracConfig
from auv_control.mrafc import MrafcConfig
from auv_guidance.guidance_config import RegulationSpec, SpiralSpec
from auv_sim.disturbance import DisturbanceSetConfig
from auv_sim.nodes.scenario_sections import DISTURBANCE_KINDS, build_disturbance, build_vehicle, vehicle_file_path
from auv_sim.sensor_noise import GaussianNoiseConfig, PaperNoiseConfig, SensorNoiseConfig
from auv_sim.vehicle_params import VehicleParams

ControllerName = Literal["lqr", "mrac", "mrafc"]
CONTROLLER_NAMES: tuple[str, ...] = ("lqr", "mrac", "mrafc")
NoiseMode = Literal["sensor", "authors"]


def plain(value: Any) -> Any:
    """Dataclasses, tuples and numpy scalars -> plain dicts, lists and Python numbers (for YAML)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: plain(getattr(value, f.name)) for f in dataclasses.fields(value) if f.init}
    if isinstance(value, Mapping):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if hasattr(value, "item") and callable(value.item):  # numpy scalar
        return value.item()
    return value


# ----------------------------------------------------------------- vehicle and disturbance
# build_vehicle, vehicle_file_path and build_disturbance are auv_sim's (auv_sim.nodes.scenario_sections,
# which the simulator and the injectors read their scenario with): one parser for every reader.


def vehicle_to_yaml(params: VehicleParams) -> dict[str, Any]:
    """The full inline vehicle mapping (a resolved file does not depend on a vehicle file)."""
    return plain(params)


# ------------------------------------------------------------------------------------ trajectory
TRAJECTORY_KINDS: tuple[str, ...] = ("spiral", "regulation")


def build_trajectory(data: Any, prefix: str = "trajectory") -> SpiralSpec | RegulationSpec:
    """SpiralSpec (``kind: spiral``) or RegulationSpec (``kind: regulation``) of a trajectory section."""
    m = require_mapping(data, prefix)
    kind = require_kind(m, prefix, TRAJECTORY_KINDS)
    fields = {k: v for k, v in m.items() if k != "kind"}
    cls = SpiralSpec if kind == "spiral" else RegulationSpec
    return build_dataclass(cls, fields, prefix=prefix)


def trajectory_kind(spec: SpiralSpec | RegulationSpec) -> str:
    return "spiral" if isinstance(spec, SpiralSpec) else "regulation"


def trajectory_to_yaml(spec: SpiralSpec | RegulationSpec) -> dict[str, Any]:
    return {"kind": trajectory_kind(spec), **plain(spec)}


# ------------------------------------------------------------------------------------ controller
@dataclass(frozen=True)
class ControllerSection:
    """The ``controller`` section: which law runs (``name``) and every law's options (auv_control configs)."""

    name: ControllerName
    lqr: LqrConfig = field(default_factory=LqrConfig)
    mrac: MracConfig = field(default_factory=MracConfig)
    mrafc: MrafcConfig = field(default_factory=MrafcConfig)

    def __post_init__(self) -> None:
        if self.name not in CONTROLLER_NAMES:
            raise ConfigError("name", f"must be one of {list(CONTROLLER_NAMES)}, got {self.name!r}")

    def config_of(self, name: str | None = None) -> LqrConfig | MracConfig | MrafcConfig:
        """The options of law ``name`` (default: the selected one)."""
        return getattr(self, name or self.name)


def build_controller(data: Any, prefix: str = "controller") -> ControllerSection:
    return build_dataclass(ControllerSection, require_mapping(data, prefix), prefix=prefix)


def controller_to_yaml(section: ControllerSection) -> dict[str, Any]:
    return plain(section)


# ----------------------------------------------------------------------------------- disturbance
def disturbance_to_yaml(config: DisturbanceSetConfig) -> list[dict[str, Any]]:
    out: list[dict[str, Any]] = []
    for kind, (_, attr) in DISTURBANCE_KINDS.items():
        for term in getattr(config, attr):
            d = plain(term)
            amp = d.get("amplitude")
            if isinstance(amp, list) and len(set(amp)) == 1:
                d["amplitude"] = amp[0]  # the same on all six axes: keep the file readable
            out.append({"kind": kind, **d})
    return out


# ----------------------------------------------------------------------------------------- noise
NOISE_KINDS: tuple[str, ...] = ("none", "paper", "gaussian")


@dataclass(frozen=True)
class NoiseSection:
    """The ``noise`` section: a sensor-noise model (auv_sim.sensor_noise) and how it enters the loop.

    mode ``sensor``: the controller (and guidance) see noise(x_k) (our injector). ``authors``: MODEL.md
    section 4 variant, the controller's feedback uses the true state while the noisy angles enter the
    plant's J(eta), g(eta) and the noisy position the authors' heading reference.
    """

    model: SensorNoiseConfig
    mode: NoiseMode = "sensor"

    @property
    def kind(self) -> str:
        return self.model.model

    @property
    def active(self) -> bool:
        if self.model.model == "paper":
            return self.model.paper.gain > 0.0
        if self.model.model == "gaussian":
            g = self.model.gaussian
            return bool(any(g.std) or any(g.bias) or g.dropout_probability > 0.0)
        return False


def build_noise(data: Any, seed: int | None = None, prefix: str = "noise") -> NoiseSection:
    """NoiseSection of ``{kind: none}`` or ``{kind: paper|gaussian, mode: sensor|authors, <model fields>}``.

    ``seed`` (the run's simulation.seed) becomes the model's seed; a ``seed`` given in the section
    must equal it (it is derived, not independent).
    """
    m = dict(require_mapping(data, prefix))
    kind = require_kind(m, prefix, NOISE_KINDS)
    mode = m.pop("mode", "sensor")
    if mode not in ("sensor", "authors"):
        raise ConfigError(f"{prefix}.mode", f"must be one of ['sensor', 'authors'], got {mode!r}")
    m.pop("kind")
    if kind == "none":
        if m:
            raise ConfigError(f"{prefix}.{sorted(m)[0]}", "unknown field for kind 'none'")
        return NoiseSection(SensorNoiseConfig(model="none"), mode)
    if seed is not None:
        if "seed" in m and m["seed"] != seed:
            raise ConfigError(f"{prefix}.seed", f"is derived from simulation.seed ({seed}); got {m['seed']!r}")
        m["seed"] = seed
    cls = PaperNoiseConfig if kind == "paper" else GaussianNoiseConfig
    cfg = build_dataclass(cls, m, prefix=prefix)
    model = SensorNoiseConfig(model=kind, paper=cfg) if kind == "paper" else SensorNoiseConfig(model=kind, gaussian=cfg)
    return NoiseSection(model, mode)


def noise_to_yaml(section: NoiseSection) -> dict[str, Any]:
    if section.kind == "none":
        return {"kind": "none", "mode": section.mode}
    params = section.model.paper if section.kind == "paper" else section.model.gaussian
    return {"kind": section.kind, "mode": section.mode, **plain(params)}


__all__ = [
    "CONTROLLER_NAMES", "ControllerSection", "NOISE_KINDS", "NoiseSection", "TRAJECTORY_KINDS",
    "build_controller", "build_disturbance", "build_noise", "build_trajectory", "build_vehicle",
    "controller_to_yaml", "disturbance_to_yaml", "noise_to_yaml", "plain", "trajectory_kind",
    "trajectory_to_yaml", "vehicle_file_path", "vehicle_to_yaml",
]
