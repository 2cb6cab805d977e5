"""What a node sees of a state or reference that travelled as nav_msgs/Odometry, as pure functions.

Odometry carries the attitude as a quaternion: angles come back through euler -> quaternion ->
euler (a few ulps off) and wrapped to (-pi, pi]; positions and velocities travel exactly. The nodes
decode with cdr_codecs and continue the angles with angle_continuity. These functions compute the
same numbers without ROS, so an in-process run can apply the same round trip to what its
controller and noise model see and then agree with a lockstep DDS run bit for bit (without them the
two agree to ~1e-16 in the state, ~1e-12 in LQR commands, whose angle gains are ~1e4).
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from ..frames import euler_to_quat_tuple, quat_to_euler_tuple
from .angle_continuity import AngleContinuity


def wire_angles(phi: float, theta: float, psi: float) -> tuple[float, float, float]:
    """Euler angles after the Odometry quaternion round trip (wrapped, as conversions.odometry_to_state)."""
    return quat_to_euler_tuple(*euler_to_quat_tuple(phi, theta, psi))


def _floats(values: Sequence[float] | np.ndarray) -> list[float]:
    return values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]


def wire_reference(eta: Sequence[float]) -> np.ndarray:
    """eta_ref (6,) as the controller node reads it from the reference Odometry (no unwrapping)."""
    e = _floats(eta)
    e[3], e[4], e[5] = quat_to_euler_tuple(*euler_to_quat_tuple(e[3], e[4], e[5]))
    return np.array(e, dtype=np.float64)


def wire_state(x: Sequence[float], continuity: AngleContinuity) -> np.ndarray:
    """x (12,) as a state-consuming node reads it: round-tripped angles continued by ``continuity``."""
    s = _floats(x)
    s[3], s[4], s[5] = quat_to_euler_tuple(*euler_to_quat_tuple(s[3], s[4], s[5]))
    return np.array(continuity.apply(s), dtype=np.float64)
