"""Thruster allocation tau = T f built from thruster geometry, its inverse and saturation (MODEL.md 2).

Controllers compute a generalised force tau_c, allocate f = T^-1 tau_c, clip each |f_i| to its
limit and the plant receives T f_clipped; this class does each of those steps.
"""
from __future__ import annotations

from typing import Sequence

import numpy as np

from .vehicle_params import ThrusterParams

_RANK_TOLERANCE = 1e-10


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


class ThrusterAllocation:
    """The 6 x n allocation matrix T (column i = [d_i; r_i x d_i]) of n fixed thrusters."""

    def __init__(self, thrusters: Sequence[ThrusterParams]):
        thrusters = tuple(thrusters)
        if not thrusters:
            raise ValueError("ThrusterAllocation needs at least one thruster")
        self.thrusters: tuple[ThrusterParams, ...] = thrusters
        self.names: tuple[str, ...] = tuple(t.name for t in thrusters)
        self.limits: np.ndarray = _read_only([t.limit for t in thrusters])
        self.matrix: np.ndarray = _read_only(np.column_stack([t.column() for t in thrusters]))
        square = self.matrix.shape[0] == self.matrix.shape[1]
        full_rank = np.linalg.matrix_rank(self.matrix, tol=_RANK_TOLERANCE) == min(self.matrix.shape)
        #: True when T is square and invertible; otherwise ``inverse`` is the Moore-Penrose pseudo-inverse.
        self.is_invertible: bool = bool(square and full_rank)
        inverse = np.linalg.inv(self.matrix) if self.is_invertible else np.linalg.pinv(self.matrix)
        self.inverse: np.ndarray = _read_only(inverse)

    @property
    def count(self) -> int:
        """Number of thrusters n."""
        return len(self.names)

    def allocate(self, tau: Sequence[float] | np.ndarray) -> np.ndarray:
        """Unsaturated thrusts f = T^-1 tau (least-squares/minimum-norm via pinv if T is not invertible)."""
        return self.inverse @ np.asarray(tau, dtype=float)

    def saturate(self, f: Sequence[float] | np.ndarray) -> np.ndarray:
        """Clip each thrust to |f_i| <= limit_i."""
        return np.minimum(np.maximum(np.asarray(f, dtype=float), -self.limits), self.limits)

    def wrench(self, f: Sequence[float] | np.ndarray) -> np.ndarray:
        """Generalised force tau = T f (6,) produced by thrusts f."""
        return self.matrix @ np.asarray(f, dtype=float)

    def allocate_saturated(self, tau: Sequence[float] | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(f_clipped, tau_achieved): allocate, saturate, and the wrench the clipped thrusts produce."""
        f = self.saturate(self.allocate(tau))
        return f, self.wrench(f)
