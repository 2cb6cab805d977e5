"""Thruster allocation tau = T f built from thruster geometry, its inverse and saturation (MODEL.md 2).

Controllers compute a generalised force tau_c, allocate f = T^-1 tau_c, clip each |f_i| to its
limit and the plant receives T f_clipped; this class does each of those steps. ``WrenchAllocator``
is the saturation strategy of the tracking laws, for any number of thrusters: it keeps the demanded
wrench when the thrusters can give it and its direction when they cannot.
"""
from __future__ import annotations

import math
from operator import truediv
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


#: What WrenchAllocator does with a wrench the thrusters cannot give.
UNREACHABLE_WRENCH = ("clip", "scale")


class WrenchAllocator:
    """f for a demanded wrench tau on n thrusters, |f_j| <= limit_j.

    1. f = T^+ tau (minimum-norm); within the limits: done (the common case: one product).
    2. Redistributed pseudo-inverse (Bodson 2002, "Evaluation of optimization methods for control
       allocation", sec. 3.2): thrusters over their limit are held there and the rest of the wrench
       is re-allocated to the free ones; with more thrusters than axes this often still gives tau
       exactly (a square T has no null space: the step is skipped; ``redistribute=False`` skips it
       too). The pseudo-inverse of each set of free thrusters is computed once and kept.
    3. Otherwise tau is not reachable, and ``unreachable`` decides: "clip" clips each thruster of
       T^+ tau (the authors' rule: the axes whose thrusters have margin keep their wrench);
       "scale" gives s T^+ tau with the largest s in (0, 1] inside every limit, the wrench s tau
       along the demanded direction (every axis then gives up the same share).
    ``last_scale`` is s (1.0 unless scaled), ``last_saturated`` whether any limit bound.
    """

    def __init__(self, allocation: ThrusterAllocation, unreachable: str = "clip", redistribute: bool = True,
                 tolerance: float = 1e-9) -> None:
        if unreachable not in UNREACHABLE_WRENCH:
            raise ValueError(f"unreachable must be one of {list(UNREACHABLE_WRENCH)}, got {unreachable!r}")
        self.scale_unreachable = unreachable == "scale"
        self.T = np.array(allocation.matrix, dtype=float)
        self.T_pinv = np.array(allocation.inverse, dtype=float)
        self.limits = np.array(allocation.limits, dtype=float)
        self._limit_list: list[float] = self.limits.tolist()
        self.tolerance = tolerance
        self.redistribute = redistribute and self.T.shape[1] > self.T.shape[0]  # square T: no null space
        self._free_pinv: dict[bytes, np.ndarray] = {}
        self.last_scale = 1.0
        self.last_saturated = False

    def __call__(self, tau: np.ndarray) -> np.ndarray:
        f = self.T_pinv.dot(tau)  # ndarray.dot: np.dot's product without its dispatch (~0.3 us)
        # the peak |f_j| / limit_j in floats: no small-array numpy calls (2 us -> 0.6 us), no Python frame
        peak = max(map(truediv, map(abs, f.tolist()), self._limit_list))
        self.last_saturated = peak > 1.0
        self.last_scale = 1.0
        if peak <= 1.0 or not math.isfinite(peak):
            return f
        if self.redistribute:
            g = self._redistributed(tau, f)
            if g is not None:
                return g
        if self.scale_unreachable:
            self.last_scale = 1.0 / peak
            return f * self.last_scale
        return np.minimum(np.maximum(f, -self.limits), self.limits)

    def _pinv_of(self, free: np.ndarray) -> np.ndarray:
        """T^+ of the free thrusters' columns (an SVD the first time a set of free thrusters occurs)."""
        key = free.tobytes()
        pinv = self._free_pinv.get(key)
        if pinv is None:
            pinv = self._free_pinv[key] = np.linalg.pinv(self.T[:, free])
        return pinv

    def _redistributed(self, tau: np.ndarray, f: np.ndarray) -> np.ndarray | None:
        free = np.ones(f.size, dtype=bool)
        f = f.copy()
        for _ in range(f.size):
            over = free & (np.abs(f) > self.limits)
            if not over.any():
                break
            f[over] = np.sign(f[over]) * self.limits[over]
            free &= ~over
            if not free.any():
                return None
            residual = tau - np.dot(self.T[:, ~free], f[~free])
            f[free] = np.dot(self._pinv_of(free), residual)
        if np.any(np.abs(f) > self.limits * (1.0 + 1e-12)):
            return None
        scale = max(1.0, float(np.abs(tau).max()))
        if float(np.abs(np.dot(self.T, f) - tau).max()) > self.tolerance * scale:
            return None
        return np.minimum(np.maximum(f, -self.limits), self.limits)
