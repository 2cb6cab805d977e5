"""Vehicle and controller options of a drop-in controller: a vehicle YAML (auv_sim's schema,
auv_sim/config/vehicle_template.yaml) instead of a scenario's vehicle section, a controller
options file (auv_control/config/controllers.yaml's schema), and the two reference choices a
real vehicle's guidance needs (heading and velocity reference of every law).

Errors are ConfigError naming the dotted field and the file, e.g.
``field 'vehicle.inertia.Ixx': must be > 0, got -1.0 (in my_auv.yaml)``. Pure: no rclpy.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from auv_msgs_py.config_loading import ConfigError
from auv_sim.nodes.scenario_sections import build_vehicle
from auv_sim.vehicle_params import VehicleParams

from .controller_factory import CONTROLLER_NAMES, ControllerConfig, default_config_path, load_controller_config
from .reference_state import ReferenceOptions

HEADING_CHOICES: tuple[str, ...] = ("", "authors", "guidance")
VELOCITY_CHOICES: tuple[str, ...] = ("", "zero", "feedforward")


def load_vehicle_file(name_or_path: str | os.PathLike[str], field: str = "vehicle_file") -> VehicleParams:
    """VehicleParams of a vehicle file: a path, or the name of a file in auv_sim/config (e.g. paper_auv).

    The file holds the template's mapping under ``vehicle:`` (or at the top level)."""
    text = str(name_or_path)
    if not text:
        raise ConfigError(field, "is empty (a vehicle YAML path or the name of a shipped vehicle, e.g. paper_auv)")
    if ("/" in text or text.endswith((".yaml", ".yml"))) and not Path(text).is_file():
        raise ConfigError(field, f"no such file: {text}")
    return build_vehicle({"file": text})


def packaged_controller_file(name: str) -> Path | None:
    """auv_control/config/<name>.yaml for a bare name (no separator, no suffix) that exists, else None."""
    if not name or "/" in name or os.sep in name or name.endswith((".yaml", ".yml")):
        return None
    candidate = default_config_path().parent / f"{name}.yaml"
    return candidate if candidate.is_file() else None


def load_controller_file(path: str | os.PathLike[str] | None) -> ControllerConfig:
    """ControllerConfig of a controller options file (section ``controllers``); None/'' = the packaged
    defaults (the paper's laws); a bare name (``tracking``) = that file of auv_control/config."""
    if path is None or str(path) == "":
        return load_controller_config(None)
    packaged = packaged_controller_file(str(path))
    if packaged is not None:
        return load_controller_config(packaged)
    if not Path(path).is_file():
        raise ConfigError("controller_file", f"no such file: {path}")
    return load_controller_config(path)


def with_reference_choices(config: ControllerConfig, heading: str = "", velocity: str = "") -> ControllerConfig:
    """``config`` with every law's reference.heading / reference.velocity replaced ('' keeps the file's)."""
    if heading not in HEADING_CHOICES:
        raise ConfigError("reference_heading", f"must be one of {list(HEADING_CHOICES)}, got {heading!r}")
    if velocity not in VELOCITY_CHOICES:
        raise ConfigError("reference_velocity", f"must be one of {list(VELOCITY_CHOICES)}, got {velocity!r}")
    if not heading and not velocity:
        return config
    sections = {}
    for name in CONTROLLER_NAMES:
        law = getattr(config, name)
        ref: ReferenceOptions = law.reference
        ref = dataclasses.replace(ref, **({"heading": heading} if heading else {}),
                                  **({"velocity": velocity} if velocity else {}))
        sections[name] = dataclasses.replace(law, reference=ref)
    return dataclasses.replace(config, **sections)
