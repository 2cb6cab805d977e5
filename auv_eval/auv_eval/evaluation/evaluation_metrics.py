"""Run metrics beyond metrics.py: IAE, thrust RMS / peak, chattering, per-thruster saturation and the
step-response figures of regulation runs (settling time, overshoot), pure numpy.

metrics.py owns the paper's metric (per-axis RMS of eta - eta_ref over all N + 1 samples, MODEL.md
section 4, angles wrapped to (-pi, pi]), the max error, the saturation fraction and the divergence
test; this module reuses its functions so that the evaluator and the in-process runner agree bit for
bit on those, and adds what the paper discusses only in words (chattering in Figs. 2, 4, 8, 13; the
settling times and under/overshoots of section VI-A).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_eval.metrics import (
    AXES,
    DEFAULT_DIVERGENCE_THRESHOLD_M,
    detect_divergence,
    max_abs,
    per_axis,
    rms,
    saturation_fraction,
    tracking_error,
)

FloatArray = NDArray[np.float64]

#: Default settling band: |eta - eta_ref| within 2 % of the step height (section VI-A's settling times).
DEFAULT_SETTLING_BAND: float = 0.02
#: A reference jump smaller than this (m or rad) is not a set-point step of that axis.
STEP_DETECTION_TOLERANCE: float = 1e-9
#: A step whose height (|r_new - eta(t_step)|) is below this (m or rad) is "already there": no settling
#: time or overshoot is computed for that axis (the percentages would be noise).
MIN_STEP_HEIGHT: float = 1e-3
#: A reference that changes on at most this fraction of its samples is treated as piecewise constant
#: (a regulation run) when the scenario does not say.
PIECEWISE_CONSTANT_MAX_CHANGE_FRACTION: float = 0.01


def iae(t: ArrayLike, error: ArrayLike) -> FloatArray:
    """Integral of |e(t)| dt per column (trapezoidal rule on the samples' own times), (n, m) -> (m,).

    Units: m s for positions, rad s for angles. A single sample integrates to 0.
    """
    tt = np.asarray(t, dtype=np.float64)
    e = np.abs(np.asarray(error, dtype=np.float64))
    if e.ndim != 2 or tt.shape != (e.shape[0],):
        raise ValueError(f"t (n,) and error (n, m) expected, got {tt.shape} and {e.shape}")
    if e.shape[0] < 2:
        return np.zeros(e.shape[1])
    dt = np.diff(tt)[:, None]
    return np.sum(0.5 * (e[1:] + e[:-1]) * dt, axis=0)


def total_variation_rate(t: ArrayLike, signal: ArrayLike) -> FloatArray:
    """Chattering measure: sum_k |f_{k+1} - f_k| / (t_N - t_0) per column (N/s for thrusts).

    A smooth command that goes once from 0 to its limit and back scores ~2 limit / T; a thruster
    switching between +-limit every step scores 2 limit / dt. NaN for fewer than two samples or a
    zero time span.
    """
    tt = np.asarray(t, dtype=np.float64)
    f = np.asarray(signal, dtype=np.float64)
    if f.ndim != 2 or tt.shape != (f.shape[0],):
        raise ValueError(f"t (n,) and signal (n, m) expected, got {tt.shape} and {f.shape}")
    span = float(tt[-1] - tt[0]) if tt.size >= 2 else 0.0
    if span <= 0.0:
        return np.full(f.shape[1], np.nan)
    return np.sum(np.abs(np.diff(f, axis=0)), axis=0) / span


def thrust_metrics(t: ArrayLike, thrusts: ArrayLike, limits: ArrayLike, names: Sequence[str]) -> dict[str, Any]:
    """Thrust statistics of one run: RMS, peak |f|, saturated fraction and chattering, per thruster and overall.

    ``saturation_fraction`` (any thruster at its limit, metrics.py) is the headline number; the
    per-thruster fractions say which ones. ``rms.all`` is the RMS over every thruster and sample,
    ``total_variation_per_s.mean`` the mean over thrusters.
    """
    f = np.asarray(thrusts, dtype=np.float64)
    lim = np.asarray(limits, dtype=np.float64)
    names = tuple(names)
    if f.ndim != 2 or f.shape[1] != len(names) or f.shape[0] == 0:
        raise ValueError(f"thrusts must be (n, {len(names)}), got {f.shape}")
    per_rms = rms(f)
    peak = max_abs(f)
    tv = total_variation_rate(t, f)
    at_limit = np.abs(f) >= lim * (1.0 - 1e-9)
    return {
        "names": list(names),
        "limits": per_axis(lim, names),
        "rms": {**per_axis(per_rms, names), "all": _fin(math.sqrt(float(np.mean(f * f))))},
        "peak": {**per_axis(peak, names), "all": _fin(float(np.max(peak)))},
        "saturation_fraction": saturation_fraction(f, lim),
        "saturation_fraction_per_thruster": per_axis(np.mean(at_limit, axis=0), names),
        "total_variation_per_s": {**per_axis(tv, names), "mean": _fin(float(np.mean(tv)))},
    }


def _fin(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


# ------------------------------------------------------------------------------ set-point steps
def is_piecewise_constant(eta_ref: ArrayLike, max_change_fraction: float = PIECEWISE_CONSTANT_MAX_CHANGE_FRACTION,
                          tol: float = STEP_DETECTION_TOLERANCE) -> bool:
    """True if the reference changes on at most ``max_change_fraction`` of its sample transitions."""
    ref = np.asarray(eta_ref, dtype=np.float64)
    if ref.shape[0] < 2:
        return True
    changed = np.any(np.abs(_ref_increments(ref)) > tol, axis=1)
    return float(np.mean(changed)) <= max_change_fraction


def _ref_increments(ref: FloatArray) -> FloatArray:
    d = np.diff(ref, axis=0)
    d[:, 3:] = np.asarray(tracking_error(ref[1:], ref[:-1]))[:, 3:]  # angle jumps wrapped
    return d


def step_starts(eta_ref: ArrayLike, tol: float = STEP_DETECTION_TOLERANCE) -> NDArray[np.intp]:
    """Sample indices where a set-point segment begins: 0 and every k with eta_ref[k] != eta_ref[k-1]."""
    ref = np.asarray(eta_ref, dtype=np.float64)
    if ref.ndim != 2 or ref.shape[1] != 6 or ref.shape[0] == 0:
        raise ValueError(f"eta_ref must be a non-empty (n, 6) array, got {ref.shape}")
    changed = np.flatnonzero(np.any(np.abs(_ref_increments(ref)) > tol, axis=1)) + 1
    return np.concatenate([[0], changed]).astype(np.intp)


@dataclass(frozen=True)
class AxisStepResponse:
    """Step response of one axis over one set-point segment."""

    axis: str
    initial: float  # eta at the segment start
    target: float  # the set point
    height: float  # target - initial (wrapped for angles)
    settling_time: float | None  # s after the segment start; None if it never stays in the band
    overshoot_percent: float | None  # max excursion beyond the target, % of |height| (0 if none)
    undershoot_percent: float | None  # max initial excursion opposite to the step, % of |height|
    final_error: float  # eta - target at the last sample of the segment


def step_responses(
    t: ArrayLike,
    eta: ArrayLike,
    eta_ref: ArrayLike,
    band: float = DEFAULT_SETTLING_BAND,
    min_height: float = MIN_STEP_HEIGHT,
    tol: float = STEP_DETECTION_TOLERANCE,
) -> list[dict[str, Any]]:
    """Settling time and overshoot per set-point step and axis of a regulation run.

    Segments start at sample 0 and wherever the reference jumps (step_starts). An axis belongs to a
    step if its set point changed there by at least ``min_height`` (in the first segment: if the
    vehicle starts at least that far from it). Its height is h = target - eta(t_start) (what the
    vehicle has to travel, angles wrapped), and it is left out if |h| < ``min_height``. Settling time = time from t_start to the first sample
    after which |eta - target| <= band |h| holds until the segment ends (None if the last sample is
    outside the band: "not settled"). Overshoot = max over the segment of (eta - target) sign(h),
    in % of |h| (0 if the response never passes the target); undershoot = max of -(eta - eta(t_start))
    sign(h) (initial motion the wrong way), in % of |h|.
    """
    if not 0.0 < band < 1.0:
        raise ValueError(f"settling band must be in (0, 1), got {band!r}")
    tt = np.asarray(t, dtype=np.float64)
    y = np.asarray(eta, dtype=np.float64)
    ref = np.asarray(eta_ref, dtype=np.float64)
    if y.shape != ref.shape or y.ndim != 2 or y.shape[1] != 6 or tt.shape != (y.shape[0],):
        raise ValueError(f"t (n,), eta (n, 6), eta_ref (n, 6) expected, got {tt.shape}, {y.shape}, {ref.shape}")
    starts = step_starts(ref, tol)
    ends = np.concatenate([starts[1:], [y.shape[0]]])
    out: list[dict[str, Any]] = []
    for index, (a, b) in enumerate(zip(starts.tolist(), ends.tolist())):
        target = ref[a]
        err = tracking_error(y[a:b], np.broadcast_to(target, (b - a, 6)))  # eta - target, angles wrapped
        h = -err[0]  # target - eta(t_start)
        moved = np.ones(6, dtype=bool) if a == 0 else \
            np.abs(tracking_error(ref[a:a + 1], ref[a - 1:a])[0]) >= min_height  # set point changed here
        axes: list[AxisStepResponse] = []
        for i, name in enumerate(AXES):
            if not (moved[i] and abs(h[i]) >= min_height):
                continue
            e = err[:, i]
            s = math.copysign(1.0, h[i])
            outside = np.abs(e) > band * abs(h[i])
            if outside[-1] or not np.all(np.isfinite(e)):
                settle = None
            else:
                last_out = int(np.flatnonzero(outside)[-1]) if outside.any() else -1
                settle = float(tt[a + last_out + 1] - tt[a])
            over = max(0.0, float(np.max(e * s))) / abs(h[i]) * 100.0
            under = max(0.0, float(np.max(-(e - e[0]) * s))) / abs(h[i]) * 100.0
            axes.append(AxisStepResponse(name, float(y[a, i]), float(target[i]), float(h[i]), settle,
                                         _fin(over), _fin(under), float(e[-1])))
        out.append({
            "index": index,
            "t_start": float(tt[a]),
            "t_end": float(tt[b - 1]),
            "set_point": per_axis(target),
            "band": band,
            "axes": {r.axis: {k: v for k, v in r.__dict__.items() if k != "axis"} for r in axes},
        })
    return out


# ------------------------------------------------------------------------------ the whole run
def tracking_metrics(
    t: ArrayLike,
    x: ArrayLike,
    eta_ref: ArrayLike,
    position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M,
    unwrapped_angles: ArrayLike | None = None,
) -> dict[str, Any]:
    """Tracking metrics of a run with the same keys and functions as metrics.compute_metrics, plus IAE.

    rms / max_abs / iae: angles wrapped to (-pi, pi] (the paper did not wrap; we do, MODEL.md
    section 4). ``rms_unwrapped`` needs the continuous angles (a bag's quaternions lose the turn
    count): pass them as ``unwrapped_angles`` (n, 3), e.g. np.unwrap of the read angles.
    """
    tt = np.asarray(t, dtype=np.float64)
    xs = np.asarray(x, dtype=np.float64)
    err = tracking_error(xs[:, :6], eta_ref)
    div = detect_divergence(tt, xs, eta_ref, position_threshold)
    out: dict[str, Any] = {
        "rms": per_axis(rms(err)),
        "max_abs": per_axis(max_abs(err)),
        "iae": per_axis(iae(tt, err)),
    }
    if unwrapped_angles is not None:
        eta_c = xs[:, :6].copy()
        eta_c[:, 3:] = np.asarray(unwrapped_angles, dtype=np.float64)
        out["rms_unwrapped"] = per_axis(rms(tracking_error(eta_c, eta_ref, wrap_angles=False)))
    out.update({
        "diverged": div.diverged,
        "divergence_time": div.time,
        "divergence_reason": div.reason,
        "divergence_threshold_m": float(position_threshold),
    })
    return out


def divergence_only(t: ArrayLike, x: ArrayLike, position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M
                    ) -> dict[str, Any]:
    """Divergence without a reference: only non-finite states can be detected (the position test needs eta_ref)."""
    xs = np.asarray(x, dtype=np.float64)
    bad = ~np.all(np.isfinite(xs), axis=1)
    tt = np.asarray(t, dtype=np.float64)
    if bad.any():
        i = int(np.argmax(bad))
        return {"diverged": True, "divergence_time": float(tt[i]), "divergence_reason": "non-finite state"}
    return {"diverged": False, "divergence_time": None, "divergence_reason": None}


__all__ = [
    "AxisStepResponse", "DEFAULT_SETTLING_BAND", "MIN_STEP_HEIGHT", "divergence_only", "iae",
    "is_piecewise_constant", "step_responses", "step_starts", "thrust_metrics",
    "total_variation_rate", "tracking_metrics",
]
