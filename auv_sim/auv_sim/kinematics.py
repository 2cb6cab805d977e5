"""Rigid-body kinematics of eq. 1: ZYX Euler rotation R_b^n, angle-rate map T_Theta and J(eta).

Textbook matrix forms (Fossen), used by the reference path and by the controllers' design models.
"""
from __future__ import annotations

import math
from typing import Sequence

import numpy as np


def skew(a: Sequence[float] | np.ndarray) -> np.ndarray:
    """S(a), the 3x3 skew-symmetric matrix with S(a) b = a x b."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def rotation_zyx(phi: float, theta: float, psi: float) -> np.ndarray:
    """R_b^n(Theta) = Rz(psi) Ry(theta) Rx(phi): body-frame vectors to the NED frame (eq. 1)."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, sth = math.cos(theta), math.sin(theta)
    cpsi, spsi = math.cos(psi), math.sin(psi)
    return np.array(
        [
            [cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth],
            [spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi],
            [-sth, cth * sphi, cth * cphi],
        ]
    )


def angular_velocity_transform(phi: float, theta: float) -> np.ndarray:
    """T_Theta(Theta): body rates [p, q, r] to Euler-angle rates (eq. 1); singular at theta = +-90 deg."""
    cphi, sphi = math.cos(phi), math.sin(phi)
    cth, tth = math.cos(theta), math.tan(theta)
    return np.array(
        [
            [1.0, sphi * tth, cphi * tth],
            [0.0, cphi, -sphi],
            [0.0, sphi / cth, cphi / cth],
        ]
    )


def kinematics_matrix(eta: Sequence[float] | np.ndarray) -> np.ndarray:
    """J(eta) = blockdiag(R_b^n, T_Theta), so that eta' = J(eta) nu (eq. 1)."""
    phi, theta, psi = float(eta[3]), float(eta[4]), float(eta[5])
    j = np.zeros((6, 6))
    j[:3, :3] = rotation_zyx(phi, theta, psi)
    j[3:, 3:] = angular_velocity_transform(phi, theta)
    return j


def wrap_angle(angle: float | np.ndarray) -> float | np.ndarray:
    """Wrap an angle (or an array of angles) in radians to [-pi, pi)."""
    wrapped = np.mod(np.asarray(angle, dtype=float) + math.pi, 2.0 * math.pi) - math.pi
    if np.ndim(wrapped) == 0:
        return float(wrapped)
    return wrapped
