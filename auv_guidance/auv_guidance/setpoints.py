"""The paper's regulation scenario (section V-A; MODEL.md section 3): three piecewise-constant set points.

Also the initial state every controller starts from. Angles are in radians; the reference is at
rest (nu = 0). The schedule is decided in integer nanoseconds so a boundary that falls on the grid
is classified exactly.
"""
from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_msgs_py.frames import wrap_angle
from .reference import NS_PER_S, Reference, seconds_from_ns, time_grid_ns

FloatArray = NDArray[np.float64]

PAPER_ETA1: tuple[float, ...] = (2.0, -2.0, 1.0, 0.0, 0.0, math.pi)
"""Set point 1, [x, y, z, phi, theta, psi] = [2, -2, 1, 0, 0, 180 deg]: t in [0, tf/3]."""
PAPER_ETA2: tuple[float, ...] = (1.2, -1.2, 2.0, 0.0, 0.0, math.pi)
"""Set point 2, [1.2, -1.2, 2, 0, 0, 180 deg]: t in (tf/3, 2 tf/3]."""
PAPER_ETA3: tuple[float, ...] = (0.6, 0.8, 3.0, 0.0, 0.0, math.radians(110.0))
"""Set point 3, [0.6, 0.8, 3, 0, 0, 110 deg]: t > 2 tf/3."""

PAPER_INITIAL_ETA: tuple[float, ...] = (2.5, -2.5, 0.0, 0.0, 0.0, math.pi)
"""Initial pose eta0 = [2.5, -2.5, 0, 0, 0, 180 deg] of every run (the spiral's first waypoint)."""


def paper_initial_state() -> FloatArray:
    """Initial state x0 = [eta0; nu0] (12,), nu0 = 0, for every controller and scenario."""
    return np.concatenate([np.array(PAPER_INITIAL_ETA, dtype=np.float64), np.zeros(6)])


def _pose(value: ArrayLike, name: str) -> FloatArray:
    eta = np.array(value, dtype=np.float64)
    if eta.shape != (6,) or not np.all(np.isfinite(eta)):
        raise ValueError(f"{name} must be 6 finite numbers [x, y, z, phi, theta, psi], got {value!r}")
    eta[3:] = wrap_angle(eta[3:])
    return eta


def regulation_phase(t_ns: NDArray[np.int64], tf_ns: int) -> NDArray[np.int64]:
    """Set-point number (1, 2, 3) of each integer time: 1 for t <= tf/3, 2 for tf/3 < t <= 2 tf/3,
    3 after. The authors' code sets eta1 for t <= tf/4 and eta2 only from t > tf/3, so eta1 is kept
    for t in (tf/4, tf/3]. Compared as 3 t_ns against tf_ns: exact in integers."""
    t3 = 3 * np.asarray(t_ns, dtype=np.int64)
    return np.where(t3 <= tf_ns, 1, np.where(t3 <= 2 * tf_ns, 2, 3)).astype(np.int64)


def regulation_setpoints(
    dt: float = 0.005,
    tf: float = 125.0,
    eta1: ArrayLike = PAPER_ETA1,
    eta2: ArrayLike = PAPER_ETA2,
    eta3: ArrayLike = PAPER_ETA3,
) -> Reference:
    """The regulation reference on t_k = k dt: eta1, eta2, eta3 on the schedule of
    ``regulation_phase`` (tf = 125 s: switches after 41.667 s and 83.333 s); nu = nu_dot = 0."""
    t_ns = time_grid_ns(dt, tf)
    tf_ns = int(round(tf * NS_PER_S))
    poses = np.stack([_pose(eta1, "eta1"), _pose(eta2, "eta2"), _pose(eta3, "eta3")])
    eta = poses[regulation_phase(t_ns, tf_ns) - 1]
    zeros = np.zeros_like(eta)
    return Reference(t=seconds_from_ns(t_ns), eta=eta, nu=zeros, nu_dot=zeros)
