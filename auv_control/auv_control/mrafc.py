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
_K_L_SPLIT = np.array([0, 72])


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


def _normalized(psi: float) -> tuple[float, float, float, float]:
    """Normalised membership degrees of a yaw (rad) as floats (the rule weights are plain Python)."""
    m1, m2, m3, m4 = yaw_memberships_deg(psi * _DEG)
    s = m1 + m2 + m3 + m4
    return m1 / s, m2 / s, m3 / s, m4 / s


class MrafcController(Controller):
    """Model-reference adaptive fuzzy controller over the four yaw rules.

    Implementation notes (exact rewrites, chosen for speed): with normalised memberships the
    reference model's blend sum_i mu_i A_i - B sum_j mu_j K_j* - B [Kp Kd] equals
    sum_i mu_i (A_i - B K_i* - B [Kp Kd]), precomputed per rule; K_j and L_j are stored side by side
    as row j of one (n, 108) array [K_j (72) | L_j (36)], so one blend and one outer product serve
    both (the same floating-point operations as separate matrices: the batched ensemble of
    auv_eval.sweeps reproduces them bit for bit). Rule weights and memberships are plain floats.
    """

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
        n = self.n_rules = self.K_star.shape[0]
        A, B = self.models.A, self.models.B
        self.reference_model = FuzzyReferenceModel(A, B, self.K_star, self.config.kp, self.config.kd)
        Kr = np.hstack([self.config.kp * np.eye(6), self.config.kd * np.eye(6)])
        self._Kr = Kr
        self._neg_Kr = -Kr  # r = -Kr (x_m - x_ref) = (-Kr)(x_m - x_ref), bit for bit
        self._Am_flat = np.stack([A[i] - B @ self.K_star[i] - B @ Kr for i in range(n)]).reshape(n, 144)
        # K_j and L_j side by side in one (n, 108) array: [K_j (72) | L_j (36)], row-major blocks
        self._G_star = np.hstack([self.K_star.reshape(n, 72), np.tile(np.eye(6).ravel(), (n, 1))])
        self.BtP = B.T @ gains.P  # Bm^T P with Bm = B L*, L* = I6
        self.rotate_error = gains.P_frame == "vehicle_parallel"
        self._gain = float(self.config.adaptation_gain)
        self._reference = self.config.reference
        # private work buffers with their matrix views made once (results written with out=)
        self._A_mix = np.empty(144)
        self._A_mix_view = self._A_mix.reshape(12, 12)
        self._G_mix = np.empty(108)
        self._K_mix_view = self._G_mix[:72].reshape(6, 12)
        self._L_mix_view = self._G_mix[72:].reshape(6, 6)
        self._G_dir = np.empty(108)  # [v ex^T | v (-r)^T] row-major, consumed by the next _integrate
        self._K_dir_view = self._G_dir[:72].reshape(6, 12)
        self._L_dir_view = self._G_dir[72:].reshape(6, 6)
        self.clock = EulerClock(self.config.period, self.config.max_step)
        self._reset(np.zeros(12))

    # adaptive gains as full matrices (for inspection and tests)
    @property
    def K(self) -> np.ndarray:
        return self._G[:, :72].reshape(self.n_rules, 6, 12).copy()

    @property
    def L(self) -> np.ndarray:
        return self._G[:, 72:].reshape(self.n_rules, 6, 6).copy()

    def _reset(self, x0: np.ndarray) -> None:
        n = self.n_rules
        self.x_m = x0.copy()
        self._G = self._G_star.copy()
        self._K_dev_norm = np.zeros(n)
        self._L_dev_norm = np.zeros(n)
        self._set_signs(np.ones(n))
        self.clock.reset()
        self._pending: tuple[np.ndarray, list[float] | None, np.ndarray | None] | None = None

    def _set_signs(self, sgn: np.ndarray) -> None:
        self.sgn = sgn
        signs = sgn.tolist()
        self._gain_sgn = tuple(self._gain * s for s in signs)  # gain sgn(L_j) per rule
        self._any_negative = min(signs) < 0.0

    def _integrate(self, h: float) -> None:
        # arrays are replaced, never written in place (except the private _G): what an earlier
        # update returned in its internals stays as it was
        xm_dot, w, G_dir = self._pending  # type: ignore[misc]
        self.x_m = self.x_m + h * xm_dot
        if w is not None:
            G = self._G
            G += np.array([h * wj for wj in w])[:, None] * G_dir
            dev = G - self._G_star
            dev *= dev
            sq = np.add.reduceat(dev, _K_L_SPLIT, 1).T  # (2, n): ||dK_j||^2, ||dL_j||^2
            norms = np.sqrt(sq)
            self._K_dev_norm, self._L_dev_norm = norms[0], norms[1]
            if max(sq[1].tolist()) >= 1.0:  # ||L_j - I||_F < 1 guarantees L_j > 0 (Weyl): no check needed
                self._set_signs(definiteness_signs(self.L, self.sgn))
            elif self._any_negative:
                self._set_signs(np.ones(self.n_rules))

    def _update(self, t: float, x_meas: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray,
                heading_xy: np.ndarray) -> tuple[np.ndarray, dict[str, np.ndarray]]:
        h = self.clock.step(t)
        if self._pending is not None and h > 0.0:
            self._integrate(h)
        x_m = self.x_m
        x_ref = reference_state(eta_ref, nu_ref, self._reference, x_m[:2])
        mu_m = np.array(_normalized(float(x_m[5])))
        e_m = x_m - x_ref
        r = self._neg_Kr @ e_m
        np.matmul(mu_m, self._Am_flat, out=self._A_mix)
        xm_dot = self._A_mix_view @ e_m
        ex = x_meas - x_ref
        np.matmul(mu_m, self._G, out=self._G_mix)
        tau_c = self._L_mix_view @ r - self._K_mix_view @ ex  # eq. 34
        mu_p = _normalized(float(x_meas[5]))
        w = G_dir = None
        if self._gain != 0.0:
            e = x_meas - x_m
            if self.rotate_error:
                c, s = math.cos(x_meas[5]), math.sin(x_meas[5])
                e = e.copy()
                e[0], e[1] = c * e[0] + s * e[1], -s * e[0] + c * e[1]
            # eq. 37-38: K_j' = w_j Bm^T P e (x - x_ref)^T, L_j' = -w_j Bm^T P e r^T with
            # w_j = gain sgn(L_j) mu_j (measured yaw): [K_j' | L_j'] = w_j G_dir
            v = self.BtP @ e
            v = v[:, None]
            np.multiply(v, ex, out=self._K_dir_view)
            np.multiply(v, -r, out=self._L_dir_view)
            G_dir = self._G_dir
            w = [gs * mj for gs, mj in zip(self._gain_sgn, mu_p)]
        self._pending = (xm_dot, w, G_dir)
        internals = {
            "x_ref": x_ref, "x_m": x_m, "r": r, "mu_model": mu_m, "mu_plant": np.array(mu_p),
            "K_dev_norm": self._K_dev_norm, "L_dev_norm": self._L_dev_norm, "sgn": self.sgn,
        }
        return tau_c, internals
