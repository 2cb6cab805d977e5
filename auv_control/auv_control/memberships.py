"""Yaw membership functions of the four T-S rules (MODEL.md section 5.3).

Rules i = 1..4 sit at the operating yaws pi, pi/2, 0, -pi/2. The authors' triangles have 1-degree
shoulders, so the four degrees do not sum to one everywhere (e.g. 0.989 at 45 deg); every user
normalises by the sum. The yaw is used as given (not wrapped), as in the authors' code: mu_1 is 1
for |psi| >= 180 deg and the other three vanish outside (-179, 179) deg.
"""
from __future__ import annotations

import math

import numpy as np

OPERATING_YAWS: tuple[float, float, float, float] = (math.pi, math.pi / 2.0, 0.0, -math.pi / 2.0)
"""Yaw operating points psi_i of rules 1..4 (rad), MODEL.md section 5."""

_DEG = 180.0 / math.pi
_SLOPE = 1.0 / 89.0  # every ramp spans 89 degrees (1 -> 90, 90 -> 179, 91 -> 180, ...)


def yaw_memberships_deg(psi_deg: float) -> tuple[float, float, float, float]:
    """Raw (unnormalised) membership degrees (mu_1..mu_4) of a yaw given in degrees."""
    a = abs(psi_deg)
    mu1 = 1.0 if a >= 180.0 else (max(0.0, (a - 91.0) * _SLOPE))
    if 1.0 < psi_deg <= 90.0:
        mu2 = (psi_deg - 1.0) * _SLOPE
    elif 90.0 < psi_deg < 179.0:
        mu2 = (179.0 - psi_deg) * _SLOPE
    else:
        mu2 = 0.0
    if -89.0 < psi_deg <= 0.0:
        mu3 = (psi_deg + 89.0) * _SLOPE
    elif 0.0 < psi_deg < 89.0:
        mu3 = (89.0 - psi_deg) * _SLOPE
    else:
        mu3 = 0.0
    if -179.0 < psi_deg <= -90.0:
        mu4 = (psi_deg + 179.0) * _SLOPE
    elif -90.0 < psi_deg < -1.0:
        mu4 = (-1.0 - psi_deg) * _SLOPE
    else:
        mu4 = 0.0
    return mu1, mu2, mu3, mu4


def yaw_memberships(psi: float) -> np.ndarray:
    """Raw membership degrees (4,) of yaw ``psi`` in radians (not normalised)."""
    return np.array(yaw_memberships_deg(float(psi) * _DEG))


def normalized_yaw_memberships(psi: float) -> np.ndarray:
    """Membership degrees (4,) divided by their sum (which is > 0 for every yaw)."""
    mu = yaw_memberships_deg(float(psi) * _DEG)
    s = mu[0] + mu[1] + mu[2] + mu[3]
    return np.array(mu) / s
