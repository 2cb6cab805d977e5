"""The final guard on every command value the controller node publishes, independent of the law.

Whatever a law returns (a bug, an overflow, a NaN), what goes out is finite and within the
thruster limits (issue 6): thrusts are clipped to [-limit_i, limit_i]; a non-finite thrust or a
wrong number of them replaces the whole command by zero thrust. The wrench output is either the
law's demand tau_c ("demand": the suite's record, uuv_simulator thruster managers saturate it
themselves; a non-finite demand becomes zero with zero thrust) or the wrench the guarded thrusts
achieve, T f ("achieved": within the thrusters' reach by construction). Clipping an in-range value
returns it unchanged, so a law that saturates correctly (MODEL.md section 2) is published bit for
bit. Pure: numpy only.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np

WRENCH_OUTPUTS: tuple[str, ...] = ("demand", "achieved")


@dataclass(frozen=True)
class GuardedCommand:
    """What is published: thrusts (n,), wrench (6,), why the guard intervened ('' if it did not), whether
    it is the zero command, and whether any thrust is at its limit (within 1e-9 relative)."""

    thrusts: np.ndarray
    wrench: np.ndarray
    event: str = ""
    zero: bool = False
    saturated: bool = False


class OutputGuard:
    """Clip / replace command values; ``matrix`` is the 6 x n allocation T, ``limits`` (n,) in N."""

    def __init__(self, matrix: np.ndarray, limits: Sequence[float], wrench_output: str = "demand") -> None:
        T = np.array(matrix, dtype=np.float64)
        lim = np.array(limits, dtype=np.float64).reshape(-1)
        if T.ndim != 2 or T.shape[0] != 6 or T.shape[1] != lim.size:
            raise ValueError(f"matrix must be 6 x n with n = len(limits) = {lim.size}, got {T.shape}")
        if not (np.all(np.isfinite(lim)) and np.all(lim > 0) and np.all(np.isfinite(T))):
            raise ValueError("limits must be finite and > 0, the matrix finite")
        if wrench_output not in WRENCH_OUTPUTS:
            raise ValueError(f"wrench_output must be one of {list(WRENCH_OUTPUTS)}, got {wrench_output!r}")
        self.T = T
        self.upper = lim
        self.lower = -lim
        self.count = lim.size
        self.wrench_output = wrench_output
        #: Largest |component| of an achievable wrench per axis: sum_j |T_ij| limit_j.
        self.wrench_bound = np.abs(T) @ lim
        self._bounds = list(zip((-lim).tolist(), lim.tolist()))
        self._saturation = (lim * (1.0 - 1e-9)).tolist()
        self._zero_f = np.zeros(self.count)
        self._zero_w = np.zeros(6)

    def zero(self, event: str = "") -> GuardedCommand:
        return GuardedCommand(self._zero_f.copy(), self._zero_w.copy(), event, zero=True)

    def guard(self, thrusts: Sequence[float] | np.ndarray, tau_c: Sequence[float] | np.ndarray) -> GuardedCommand:
        """The publishable version of a law's (thrusts, tau_c). Values already in range are returned as
        they are (no copy): the common case costs a few comparisons per thruster."""
        try:
            f = np.asarray(thrusts, dtype=np.float64).reshape(-1)
            tau = np.asarray(tau_c, dtype=np.float64).reshape(-1)
        except (TypeError, ValueError):
            return self.zero("command is not numeric: zero thrust")
        if f.size != self.count or tau.size != 6:
            return self.zero(f"command has {f.size} thrusts and {tau.size} wrench values "
                             f"(expected {self.count} and 6): zero thrust")
        values = f.tolist()
        event = ""
        if not all(lo <= u <= hi for u, (lo, hi) in zip(values, self._bounds)):  # NaN fails every comparison
            if not all(map(math.isfinite, values)):
                return self.zero("non-finite thrust: zero thrust")
            f = np.minimum(np.maximum(f, self.lower), self.upper)
            values = f.tolist()
            event = "thrust outside the limits: clipped"
        saturated = any(abs(u) >= s for u, s in zip(values, self._saturation))
        if self.wrench_output == "achieved":
            wrench = np.minimum(np.maximum(self.T @ f, -self.wrench_bound), self.wrench_bound)
        else:
            if not all(map(math.isfinite, tau.tolist())):
                return self.zero("non-finite wrench demand: zero thrust")
            wrench = tau
        return GuardedCommand(f, wrench, event, saturated=saturated)

    def saturated(self, thrusts: np.ndarray) -> bool:
        """True if any thrust is at its limit (within 1e-9 relative)."""
        return any(abs(u) >= s for u, s in zip(np.asarray(thrusts, dtype=np.float64).tolist(), self._saturation))
