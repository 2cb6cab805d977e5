"""The reference state x_ref = [eta_ref; nu_ref] a controller acts on (MODEL.md sections 3 and 5).

Two switches reproduce or replace the authors' choices: the heading reference ("authors": psi_ref =
atan2(cx - x, y - cy) at a controller-specific position, which equals the path tangent of the
paper's clockwise spiral; "guidance": eta_ref[5] as given) and the velocity reference ("zero" as in
the paper; "feedforward": the guidance's body velocities nu_ref).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from auv_msgs_py.config_loading import require

HeadingMode = Literal["authors", "guidance"]
VelocityMode = Literal["zero", "feedforward"]


def authors_heading(x: float, y: float, center: tuple[float, float] = (2.5, 0.0)) -> float:
    """psi_ref = atan2(cx - x, y - cy) (MODEL.md section 3): the tangent heading of a clockwise circle."""
    return math.atan2(center[0] - x, y - center[1])


@dataclass(frozen=True)
class ReferenceOptions:
    """How a controller turns (eta_ref, nu_ref) from the guidance into its reference state."""

    heading: HeadingMode = "authors"
    heading_center: tuple[float, float] = (2.5, 0.0)
    velocity: VelocityMode = "zero"

    def __post_init__(self) -> None:
        require(self.heading in ("authors", "guidance"), "heading", f"must be 'authors' or 'guidance', got {self.heading!r}")
        require(self.velocity in ("zero", "feedforward"), "velocity",
                f"must be 'zero' or 'feedforward', got {self.velocity!r}")
        require(len(self.heading_center) == 2 and all(math.isfinite(c) for c in self.heading_center),
                "heading_center", "must be two finite numbers (x, y) in m")


def reference_state(eta_ref: np.ndarray, nu_ref: np.ndarray, options: ReferenceOptions,
                    heading_xy: tuple[float, float] | np.ndarray) -> np.ndarray:
    """x_ref (12,): eta_ref with the heading of ``options`` evaluated at ``heading_xy``; nu_ref or zero."""
    x_ref = np.zeros(12)
    x_ref[:6] = eta_ref
    if options.heading == "authors":
        x_ref[5] = authors_heading(float(heading_xy[0]), float(heading_xy[1]), options.heading_center)
    if options.velocity == "feedforward":
        x_ref[6:] = nu_ref
    return x_ref
