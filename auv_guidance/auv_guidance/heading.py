"""Heading references for a horizontal path: the path tangent and the authors' circle formula.

MODEL.md section 3: the heading reference is the path tangent; the authors' code uses
psi_ref = atan2(cx - x, y - cy), which is the tangent of the circle the spiral waypoints lie on
(travelled clockwise in the NED x-y axes). Each law also returns its first and second derivatives
with respect to the path parameter s, so the feed-forward yaw rate and acceleration follow by the
chain rule instead of by differencing an angle that wraps.
"""
from __future__ import annotations

from typing import Protocol

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_msgs_py.frames import wrap_angle

FloatArray = NDArray[np.float64]


class HeadingLaw(Protocol):
    """A heading law along a path: maps the path samples to (psi, dpsi/ds, d2psi/ds2).

    ``position``, ``d1``, ``d2``, ``d3`` are (N, 3) arrays: the path point and its first three
    derivatives with respect to the path parameter s. psi is wrapped to (-pi, pi].
    """

    def __call__(
        self, position: FloatArray, d1: FloatArray, d2: FloatArray, d3: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]: ...


def tangent_heading(dx_ds: ArrayLike, dy_ds: ArrayLike) -> FloatArray:
    """Path-tangent heading atan2(dy/ds, dx/ds), wrapped to (-pi, pi] (NED: psi from x toward y).

    Undefined where the horizontal derivative vanishes (a purely vertical path); atan2 then gives 0.
    """
    return wrap_angle(np.arctan2(np.asarray(dy_ds, dtype=np.float64), np.asarray(dx_ds, dtype=np.float64)))


def tangent_heading_derivatives(
    position: FloatArray, d1: FloatArray, d2: FloatArray, d3: FloatArray
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Tangent heading law: psi = atan2(y', x'), psi' = (x'y'' - y'x'')/(x'^2 + y'^2) (signed curvature
    per unit s) and psi'' by the quotient rule. Primes are d/ds. ``position`` is unused."""
    del position
    xp, yp = d1[:, 0], d1[:, 1]
    xpp, ypp = d2[:, 0], d2[:, 1]
    xppp, yppp = d3[:, 0], d3[:, 1]
    num = xp * ypp - yp * xpp
    den = xp * xp + yp * yp
    num_s = xp * yppp - yp * xppp
    den_s = 2.0 * (xp * xpp + yp * ypp)
    psi = tangent_heading(xp, yp)
    psi_s = num / den
    psi_ss = (num_s * den - num * den_s) / (den * den)
    return psi, psi_s, psi_ss


def authors_heading(x: ArrayLike, y: ArrayLike, center: tuple[float, float] = (2.5, 0.0)) -> FloatArray:
    """The authors' heading reference atan2(cx - x, y - cy) (MODEL.md section 3), wrapped to (-pi, pi].

    Evaluated at the vehicle's (LQR) or reference model's (MRAFC) position in the authors' code; on
    the circle about ``center`` it is the tangent of clockwise (NED x-y axes) travel, e.g. pi at the
    spiral's start (2.5, -2.5).
    """
    cx, cy = center
    a = cx - np.asarray(x, dtype=np.float64)
    b = np.asarray(y, dtype=np.float64) - cy
    return wrap_angle(np.arctan2(a, b))


def authors_heading_derivatives(
    position: FloatArray,
    d1: FloatArray,
    d2: FloatArray,
    d3: FloatArray,
    center: tuple[float, float] = (2.5, 0.0),
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Authors' heading law along a path: psi = atan2(a, b) with a = cx - x, b = y - cy, so
    psi' = (b a' - a b')/(a^2 + b^2) with a' = -x', b' = y', and psi'' by the quotient rule."""
    del d3
    cx, cy = center
    a = cx - position[:, 0]
    b = position[:, 1] - cy
    a_s, b_s = -d1[:, 0], d1[:, 1]
    a_ss, b_ss = -d2[:, 0], d2[:, 1]
    num = b * a_s - a * b_s
    den = a * a + b * b
    num_s = b * a_ss - a * b_ss  # the a' b' terms cancel
    den_s = 2.0 * (a * a_s + b * b_s)
    psi = wrap_angle(np.arctan2(a, b))
    psi_s = num / den
    psi_ss = (num_s * den - num * den_s) / (den * den)
    return psi, psi_s, psi_ss
