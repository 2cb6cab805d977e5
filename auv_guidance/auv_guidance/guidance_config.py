"""Typed YAML specs of the two references (spiral, regulation) and their conversion to a Reference.

The defaults ship as ``config/spiral.yaml`` and ``config/regulation.yaml`` (installed under
share/auv_guidance/config); a node or runner loads one and calls ``build_reference``.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from auv_msgs_py.config_loading import ConfigError, load_dataclass, require, share_file

from .reference import Reference
from .setpoints import PAPER_ETA1, PAPER_ETA2, PAPER_ETA3, regulation_setpoints
from .spiral import paper_spiral


def _check_timing(dt: float, tf: float) -> None:
    require(dt > 0.0, "dt", f"must be > 0 s, got {dt}")
    require(tf > 0.0, "tf", f"must be > 0 s, got {tf}")
    steps = tf / dt
    require(abs(steps - round(steps)) < 1e-6, "tf", f"must be a whole number of dt steps, got {tf} / {dt}")


@dataclass(frozen=True)
class SpiralSpec:
    """Parameters of ``paper_spiral`` (MODEL.md section 3); defaults are the paper's."""

    dt: float = 0.005
    tf: float = 125.0
    segments: int = 8
    radius: float = 2.5
    center: tuple[float, float] = (2.5, 0.0)
    depth: float = 10.0
    speed: float | None = None
    heading: Literal["authors", "spline_tangent"] = "authors"
    grid_step: float = 0.001
    advance_first: bool = False

    def __post_init__(self) -> None:
        _check_timing(self.dt, self.tf)
        require(self.segments >= 2, "segments", f"must be >= 2, got {self.segments}")
        require(self.radius > 0.0, "radius", f"must be > 0 m, got {self.radius}")
        require(self.speed is None or self.speed > 0.0, "speed", f"must be > 0 m/s or null, got {self.speed}")
        require(self.grid_step > 0.0, "grid_step", f"must be > 0 m, got {self.grid_step}")


@dataclass(frozen=True)
class SetPoint:
    """One regulation set point: NED position (m) and ZYX Euler angles in degrees."""

    position: tuple[float, float, float]
    attitude_deg: tuple[float, float, float]

    def eta(self) -> tuple[float, ...]:
        """[x, y, z, phi, theta, psi] with the angles in radians."""
        return (*self.position, *(math.radians(a) for a in self.attitude_deg))


def _setpoint(eta: tuple[float, ...]) -> SetPoint:
    return SetPoint(position=(eta[0], eta[1], eta[2]), attitude_deg=tuple(math.degrees(a) for a in eta[3:]))  # type: ignore[arg-type]


@dataclass(frozen=True)
class RegulationSpec:
    """Parameters of ``regulation_setpoints`` (MODEL.md section 3); defaults are the paper's."""

    dt: float = 0.005
    tf: float = 125.0
    eta1: SetPoint = field(default_factory=lambda: _setpoint(PAPER_ETA1))
    eta2: SetPoint = field(default_factory=lambda: _setpoint(PAPER_ETA2))
    eta3: SetPoint = field(default_factory=lambda: _setpoint(PAPER_ETA3))

    def __post_init__(self) -> None:
        _check_timing(self.dt, self.tf)


def default_config_file(name: str) -> Path:
    """A shipped config file: the source tree's ``config/`` next to the package, else the installed
    share/auv_guidance/config (``share_file``; it consults the ament index, which raises when
    AMENT_PREFIX_PATH is unset, hence the source tree first)."""
    local = Path(__file__).resolve().parent.parent / "config" / name
    if local.is_file():
        return local
    return share_file("auv_guidance", f"config/{name}")


def load_spiral_spec(path: str | os.PathLike[str] | None = None) -> SpiralSpec:
    """Read the ``spiral`` section of a YAML file (default: the shipped config/spiral.yaml)."""
    source = path if path is not None else default_config_file("spiral.yaml")
    return load_dataclass(SpiralSpec, source, section="spiral")


def load_regulation_spec(path: str | os.PathLike[str] | None = None) -> RegulationSpec:
    """Read the ``regulation`` section of a YAML file (default: the shipped config/regulation.yaml)."""
    source = path if path is not None else default_config_file("regulation.yaml")
    return load_dataclass(RegulationSpec, source, section="regulation")


def build_reference(spec: SpiralSpec | RegulationSpec) -> Reference:
    """The Reference a spec describes."""
    if isinstance(spec, SpiralSpec):
        return paper_spiral(
            spec.dt,
            spec.tf,
            spec.segments,
            spec.radius,
            spec.center,
            spec.depth,
            speed=spec.speed,
            heading=spec.heading,
            grid_step=spec.grid_step,
            advance_first=spec.advance_first,
        )
    if isinstance(spec, RegulationSpec):
        return regulation_setpoints(spec.dt, spec.tf, spec.eta1.eta(), spec.eta2.eta(), spec.eta3.eta())
    raise ConfigError("<root>", f"not a reference spec: {type(spec).__name__}")
