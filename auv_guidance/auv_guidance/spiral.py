"""The paper's descending spiral (section V-B; MODEL.md section 3): waypoints and sampled reference.

Nine waypoints (8 segments) on a circle of radius 2.5 m about (2.5, 0), descending linearly to
10 m over tf = 125 s, travelled once clockwise in the NED x-y axes (psi decreasing, r < 0), fed
through the authors' waypoint generator.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import partial
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from .heading import HeadingLaw, authors_heading_derivatives, tangent_heading_derivatives
from .reference import Reference
from .waypoint_trajectory import DEFAULT_GRID_STEP, horizontal_chord_lengths, waypoint_trajectory

FloatArray = NDArray[np.float64]

HeadingChoice = Literal["authors", "spline_tangent"]

AUTHORS_SPIRAL_SPEED: dict[int, float] = {8: 0.122, 16: 0.1248}
"""The generator speeds the authors' code uses (MODEL.md section 3), by number of segments: the chord
speeds of ``spiral_chord_speed`` truncated. The published MRAFC rows of Tables I-II follow to four
digits with 0.122 m/s for 8 segments; the exact chord speed 0.12246 m/s (``speed=None``) puts them
about 0.5 % high. Pass ``speed=AUTHORS_SPIRAL_SPEED[segments]`` to reproduce the paper."""


@dataclass(frozen=True, eq=False)
class SpiralWaypoints:
    """The spiral's waypoints: times t (M,), NED positions (M, 3), and the generator speed (m/s).

    ``speed`` is the rate of the horizontal chord-length parameter s (not the speed along the
    curved spline, which is ~2.7 % higher for 8 segments).
    """

    t: FloatArray
    position: FloatArray
    speed: float

    @property
    def segments(self) -> int:
        return int(self.t.size - 1)


def spiral_chord_speed(segments: int = 8, radius: float = 2.5, tf: float = 125.0) -> float:
    """Horizontal chord length over segment time: 2 r sin(pi / n) / (tf / n).

    This is where the authors' speeds come from: 0.12246 m/s for 8 segments (published as 0.122)
    and 0.12486 m/s for 16 (published as 0.1248); both are the truncated values. With it the
    generator passes waypoint k at t_k = k tf / n and reaches the last waypoint at tf.
    """
    return 2.0 * radius * math.sin(math.pi / segments) * segments / tf


def spiral_waypoints(
    segments: int = 8,
    radius: float = 2.5,
    center: tuple[float, float] = (2.5, 0.0),
    depth: float = 10.0,
    tf: float = 125.0,
    speed: float | None = None,
) -> SpiralWaypoints:
    """Waypoints t_k = k tf / n, k = 0..n (MODEL.md section 3):
    x_k = r cos(2 pi t_k / tf + pi/2) + cx, y_k = r sin(2 pi t_k / tf - pi/2) + cy, z_k = depth t_k / tf.

    ``speed=None`` takes the total horizontal chord length of these waypoints over tf (equal to
    ``spiral_chord_speed``: every chord is the same); pass a number to override it (e.g. the
    authors' rounded 0.122 = ``AUTHORS_SPIRAL_SPEED[8]``, with which the reference ends ~0.06 m of s
    short of the last waypoint; the published tables were produced with it).
    """
    if not (isinstance(segments, int) and segments >= 2):
        raise ValueError(f"segments must be an integer >= 2, got {segments!r}")
    if not (radius > 0.0 and tf > 0.0):
        raise ValueError("radius and tf must be positive")
    cx, cy = center
    t = np.arange(segments + 1) * (tf / segments)
    phase = 2.0 * np.pi * t / tf
    position = np.column_stack(
        [
            radius * np.cos(phase + np.pi / 2.0) + cx,
            radius * np.sin(phase - np.pi / 2.0) + cy,
            depth * t / tf,
        ]
    )
    if speed is None:
        speed = float(horizontal_chord_lengths(position)[-1] / tf)
    elif not (math.isfinite(speed) and speed > 0.0):
        raise ValueError(f"speed must be positive, got {speed!r}")
    return SpiralWaypoints(t=t, position=position, speed=float(speed))


def spiral_heading_law(heading: HeadingChoice, center: tuple[float, float]) -> HeadingLaw:
    """The heading law for ``paper_spiral``: the authors' circle formula or the spline tangent."""
    if heading == "authors":
        return partial(authors_heading_derivatives, center=center)
    if heading == "spline_tangent":
        return tangent_heading_derivatives
    raise ValueError(f"heading must be 'authors' or 'spline_tangent', got {heading!r}")


def paper_spiral(
    dt: float = 0.005,
    tf: float = 125.0,
    segments: int = 8,
    radius: float = 2.5,
    center: tuple[float, float] = (2.5, 0.0),
    depth: float = 10.0,
    *,
    speed: float | None = None,
    heading: HeadingChoice = "authors",
    grid_step: float = DEFAULT_GRID_STEP,
    advance_first: bool = False,
) -> Reference:
    """The paper's spiral reference on t_k = k dt (25 001 samples by default); nu is feed-forward.

    Speed: ``None`` (default) = the exact chord speed; the authors' code, and so the published
    tables, use the truncated ``AUTHORS_SPIRAL_SPEED[segments]`` (0.122 m/s for 8 segments).

    Heading (eta[:, 5]), both wrapped to (-pi, pi] and with phi = theta = 0:
      - "authors" (default): psi = atan2(cx - x, y - cy) at the reference point, the tangent of the
        circle the waypoints lie on; exactly pi at t = 0. This is the formula behind the published
        tables (MODEL.md section 3, there evaluated at the vehicle's position).
      - "spline_tangent": atan2(y'(s), x'(s)) of the sampled spline itself. The not-a-knot end
        conditions tilt the spline's end tangents, so for 8 segments this starts at
        pi + 0.058 rad (wrapped: -3.084) and differs from "authors" by 0.015 rad RMS over the run.
    The feed-forward nu (and nu_dot) are consistent with the chosen heading: J(eta) nu = d eta/dt.
    See ``waypoint_trajectory`` for the stepping semantics.
    """
    plan = spiral_waypoints(segments, radius, center, depth, tf, speed)
    return waypoint_trajectory(
        plan.position,
        plan.speed,
        dt,
        tf,
        grid_step=grid_step,
        heading=spiral_heading_law(heading, center),
        advance_first=advance_first,
    )
