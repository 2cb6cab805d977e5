"""MRAFC (eq. 31-38, Algorithm 1, MODEL.md section 5.3): fuzzy control law with adaptive K_j, L_j.

tau_c = sum_j mu_j [-K_j(t)(x - x_ref) + L_j(t) r] / sum mu (eq. 34, memberships of the reference
model's yaw); K_j' = mu_j sgn(L_j) Bm^T P e (x - x_ref)^T / sum mu and L_j' = -mu_j sgn(L_j) Bm^T P
e r^T / sum mu (eq. 37-38, memberships of the measured yaw), e = x - x_m, Bm = B L* = B,
K_j(0) = K_j*, L_j(0) = I6; sgn(L_j) = +1 while L_j is positive definite, -1 while negative
definite (definiteness of the symmetric part; when neither, the previous sign is kept).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from auv_msgs_py.config_loading import require
from auv_control.controller_interface import Controller, EulerClock
from auv_control.design_models import DesignModels, design_models
from auv_control.fuzzy_reference_model import FuzzyReferenceModel
from auv_control.gain_set import GainSet
from auv_control.memberships import yaw_memberships_deg
from auv_control.reference_state import ReferenceOptions, reference_state

_DEG = 180.0 / math.pi


@dataclass(frozen=True)
class LmiOptions:
    """Settings of our well-posed LMI synthesis (lmi_synthesis.py), used when gains = "lmi"."""

    decay_rate: float = 0.5
    gain_bound: float | None = None  # None: minimise the gain-norm bound
    cache_dir: str | None = None  # None: $AUV_MRAFC_CACHE_DIR or ~/.cache/auv_mrafc

    def __post_init__(self) -> None:
        require(self.decay_rate >= 0 and math.isfinite(self.decay_rate), "decay_rate",
                f"must be a finite number >= 0, got {self.decay_rate}")
        require(self.gain_bound is None or self.gain_bound > 0, "gain_bound",
                f"must be null or > 0, got {self.gain_bound}")


@dataclass(frozen=True)
class MrafcConfig:
    """MRAFC parameters (defaults: the authors' values) and integration settings."""

    gains: Literal["paper", "lmi"] = "paper"
    kp: float = 0.05
    kd: float = 0.05
    adaptation_gain: float = 1.0  # scales eq. 37-38; 0 gives the fixed fuzzy state feedback
    period: float | None = None
    max_step: float = 0.1
    lmi: LmiOptions = field(default_factory=LmiOptions)
    reference: ReferenceOptions = field(default_factory=ReferenceOptions)

    def __post_init__(self) -> None:
        require(self.gains in ("paper", "lmi"), "gains", f"must be 'paper' or 'lmi', got {self.gains!r}")
        for name in ("kp", "kd", "adaptation_gain"):
            v = getattr(self, name)
            require(math.isfinite(v) and v >= 0, name, f"must be a finite number >= 0, got {v}")
        require(self.max_step > 0, "max_step", f"must be > 0, got {self.max_step}")
        require(self.period is None or (math.isfinite(self.period) and self.period > 0), "period",
                f"must be null or > 0, got {self.period}")


def definiteness_signs(L: np.ndarray, previous: np.ndarray) -> np.ndarray:
    """sgn(L_j) per rule: +1 positive definite, -1 negative definite, else the previous sign.

    Fast path: Gershgorin discs of the symmetric part; eigenvalues only when that is inconclusive.
    """
    S = L + L.transpose(0, 2, 1)
    d = np.diagonal(S, axis1=1, axis2=2)
    radius = np.abs(S).sum(axis=2) - np.abs(d)
    signs = previous.copy()
    pos = np.all(d - radius > 0.0, axis=1)
    neg = np.all(d + radius < 0.0, axis=1)
    signs[pos] = 1.0
    signs[neg] = -1.0
    for j in np.flatnonzero(~(pos | neg)):
        w = np.linalg.eigvalsh(S[j])
        if w[0] > 0.0:
            signs[j] = 1.0
        elif w[-1] < 0.0:
            signs[j] = -1.0
    return signs


def _normalized(psi: float) -> np.ndarray:
    mu = yaw_memberships_deg(psi * _DEG)
    s = mu[0] + mu[1] + mu[2] + mu[3]
    return np.array((mu[0] / s, mu[1] / s, mu[2] / s, mu[3] / s))


class MrafcController(Controller):
    """Model-reference adaptive fuzzy controller over the four yaw rules."""

    name = "mrafc"

    def __init__(self, vehicle: Any, config: MrafcConfig | None = None, gains: GainSet | None = None,
                 models: DesignModels | None = None) -> None:
        super().__init__(vehicle)
        self.config = config or MrafcConfig()
        self.models = models if models is not None else design_models(vehicle)
        if gains is None:
            from auv_control.gain_sources import resolve_gains  # late import: synthesis pulls in cvxpy

            gains, self.certificate = resolve_gains(self.config, self.models)
        else:
            self.certificate = None
        self.gains = gains
        self.K_star = gains.K.copy()
        self.reference_model = FuzzyReferenceModel(self.models.A, self.models.B, self.K_star,
                                                   self.config.kp, self.config.kd)
        self.BtP = self.models.B.T @ gains.P  # Bm^T P with Bm = B L*, L* = I6
        self.rotate_error = gains.P_frame == "vehicle_parallel"
        self.clock = EulerClock(self.config.period, self.config.max_step)
        n = self.K_star.shape[0]
        self._eye_L = np.broadcast_to(np.eye(6), (n, 6, 6)).copy()
        self._reset(np.zeros(12))

    def _reset(self, x0: np.ndarray) -> None:
        self.x_m = x0.copy()
        self.K = self.K_star.copy()
        self.L = self._eye_L.copy()
        self.sgn = np.ones(self.K.shape[0])
        self.clock.reset()
        self._pending: tuple[np.ndarray, np.ndarray | None, np.ndarray | None] | None = None

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        h = self.clock.step(t)
        if self._pending is not None and h > 0.0:
            xm_dot, K_dot, L_dot = self._pending
            self.x_m = self.x_m + h * xm_dot
            if K_dot is not None:
                self.K += h * K_dot
                self.L += h * L_dot
                self.sgn = definiteness_signs(self.L, self.sgn)
        x_m = self.x_m
        x_ref = reference_state(eta_ref, nu_ref, self.config.reference, x_m[:2])
        mu_m = _normalized(float(x_m[5]))
        e_m = x_m - x_ref
        r = self.reference_model.command(e_m)
        xm_dot = self.reference_model.derivative(e_m, mu_m, r)
        ex = x_meas - x_ref
        n = self.K.shape[0]
        K_mix = (mu_m @ self.K.reshape(n, 72)).reshape(6, 12)
        L_mix = (mu_m @ self.L.reshape(n, 36)).reshape(6, 6)
        tau_c = L_mix @ r - K_mix @ ex
        mu_p = _normalized(float(x_meas[5]))
        K_dot = L_dot = None
        if self.config.adaptation_gain != 0.0:
            e = x_meas - x_m
            if self.rotate_error:
                c, s = math.cos(x_meas[5]), math.sin(x_meas[5])
                e = e.copy()
                e[0], e[1] = c * e[0] + s * e[1], -s * e[0] + c * e[1]
            v = self.BtP @ e
            w = (self.config.adaptation_gain * mu_p * self.sgn)[:, None, None]
            K_dot = w * np.outer(v, ex)
            L_dot = -w * np.outer(v, r)
        self._pending = (xm_dot, K_dot, L_dot)
        dK = self.K - self.K_star
        dL = self.L - self._eye_L
        internals = {
            "x_ref": x_ref, "x_m": x_m, "r": r, "mu_model": mu_m, "mu_plant": mu_p,
            "K_dev_norm": np.sqrt((dK * dK).sum(axis=(1, 2))), "L_dev_norm": np.sqrt((dL * dL).sum(axis=(1, 2))),
            "sgn": self.sgn.copy(),
        }
        return tau_c, internals
