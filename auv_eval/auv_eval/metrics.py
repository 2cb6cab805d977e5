"""Run metrics on plain arrays (MODEL.md section 4, Tables I-III): per-axis RMS, max and IAE of
eta - eta_ref, thruster saturation and chattering, divergence detection, the step responses of
regulation runs (settling time, overshoot: section VI-A), plus the metrics.json writer.

Pure numpy on purpose: the in-process runner calls these on its arrays and the offline evaluator on
arrays read back from a bag, so both produce the same numbers. The RMS runs over all N + 1 samples
(k = 0 .. N, the authors' 25 001). Angles: the errors of phi, theta, psi are wrapped to (-pi, pi]
(``rms``); ``rms_unwrapped`` keeps the raw difference as the authors' code did (their psi_ref comes
from atan2 in (-pi, pi] while psi is integrated continuously, so a 2 pi jump counts in full).
"""
from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from auv_msgs_py.frames import wrap_angle as wrap_to_pi  # (-pi, pi]: the suite's one angle wrap

FloatArray = NDArray[np.float64]

#: Axis names of eta, in order (MODEL.md conventions).
AXES: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi")
#: Indices of the angles within eta.
ANGLE_INDICES: tuple[int, ...] = (3, 4, 5)
#: Default divergence threshold on the Euclidean position error (m): ten times the spiral radius,
#: far beyond any "lost the path" excursion of the published figures.
DEFAULT_DIVERGENCE_THRESHOLD_M: float = 25.0
#: Relative tolerance for "a thruster is at its limit" (the controllers clip exactly to the limit).
SATURATION_RTOL: float = 1e-9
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


def _matrix(a: ArrayLike, cols: int, name: str) -> FloatArray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ValueError(f"{name} must have shape (n, {cols}), got {arr.shape}")
    return arr


def tracking_error(eta: ArrayLike, eta_ref: ArrayLike, wrap_angles: bool = True) -> FloatArray:
    """eta - eta_ref (n, 6); the angle columns wrapped to (-pi, pi] unless ``wrap_angles`` is False."""
    e = _matrix(eta, 6, "eta") - _matrix(eta_ref, 6, "eta_ref")
    if wrap_angles:
        e[:, list(ANGLE_INDICES)] = wrap_to_pi(e[:, list(ANGLE_INDICES)])
    return e


def rms(error: ArrayLike) -> FloatArray:
    """Per-column root mean square over every row (all N + 1 samples), (n, m) -> (m,)."""
    e = np.asarray(error, dtype=np.float64)
    if e.ndim != 2 or e.shape[0] == 0:
        raise ValueError(f"error must be a non-empty (n, m) array, got {e.shape}")
    return np.sqrt(np.mean(e * e, axis=0))


def max_abs(error: ArrayLike) -> FloatArray:
    """Per-column maximum absolute value, (n, m) -> (m,)."""
    e = np.asarray(error, dtype=np.float64)
    if e.ndim != 2 or e.shape[0] == 0:
        raise ValueError(f"error must be a non-empty (n, m) array, got {e.shape}")
    return np.max(np.abs(e), axis=0)


def saturated_samples(thrusts: ArrayLike, limits: ArrayLike, rtol: float = SATURATION_RTOL) -> NDArray[np.bool_]:
    """(n,) True where any thruster force is at (or beyond) its limit: |f_i| >= limit_i (1 - rtol)."""
    f = np.asarray(thrusts, dtype=np.float64)
    lim = np.asarray(limits, dtype=np.float64)
    if f.ndim != 2 or lim.shape != (f.shape[1],):
        raise ValueError(f"thrusts (n, m) and limits (m,) expected, got {f.shape} and {lim.shape}")
    return np.any(np.abs(f) >= lim * (1.0 - rtol), axis=1)


def saturation_fraction(thrusts: ArrayLike, limits: ArrayLike, rtol: float = SATURATION_RTOL) -> float:
    """Fraction of samples with any thruster at its limit."""
    sat = saturated_samples(thrusts, limits, rtol)
    return float(np.mean(sat)) if sat.size else 0.0


@dataclass(frozen=True)
class Divergence:
    """Outcome of ``detect_divergence``: the first failing sample, its time and why (or none)."""

    diverged: bool
    index: int | None = None
    time: float | None = None
    reason: str | None = None


def detect_divergence(
    t: ArrayLike,
    x: ArrayLike,
    eta_ref: ArrayLike,
    position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M,
) -> Divergence:
    """First sample whose state is non-finite or whose position error |p - p_ref| exceeds the threshold."""
    tt = np.asarray(t, dtype=np.float64)
    xs = np.asarray(x, dtype=np.float64)
    ref = _matrix(eta_ref, 6, "eta_ref")
    if xs.ndim != 2 or xs.shape[0] != tt.shape[0] or ref.shape[0] != tt.shape[0]:
        raise ValueError(f"t (n,), x (n, m), eta_ref (n, 6) expected, got {tt.shape}, {xs.shape}, {ref.shape}")
    if not position_threshold > 0.0:
        raise ValueError(f"position_threshold must be > 0 m, got {position_threshold!r}")
    bad_state = ~np.all(np.isfinite(xs), axis=1)
    with np.errstate(invalid="ignore"):
        dist = np.linalg.norm(xs[:, :3] - ref[:, :3], axis=1)
        far = dist > position_threshold
    first_bad = int(np.argmax(bad_state)) if bad_state.any() else None
    first_far = int(np.argmax(far)) if far.any() else None
    candidates = [(i, r) for i, r in ((first_bad, "non-finite state"),
                                      (first_far, f"position error above {position_threshold:g} m"))
                  if i is not None]
    if not candidates:
        return Divergence(False)
    index, reason = min(candidates)
    return Divergence(True, index, float(tt[index]), reason)


def _finite_or_none(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def per_axis(values: Sequence[float], axes: Sequence[str] = AXES) -> dict[str, float | None]:
    """{axis: value} with non-finite values as None (JSON has no NaN)."""
    return {a: _finite_or_none(float(v)) for a, v in zip(axes, values)}


def compute_metrics(
    t: ArrayLike,
    x: ArrayLike,
    eta_ref: ArrayLike,
    thrusts: ArrayLike | None,
    limits: ArrayLike | None,
    position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M,
    guidance_eta_ref: ArrayLike | None = None,
    *,
    unwrapped_angles: ArrayLike | None = None,
    with_iae: bool = False,
) -> dict[str, Any]:
    """All metrics of one run as a JSON-ready dict: the runner's metrics.json and auv-evaluate's core.

    t (n,) s, x (n, 12) true state (n, 6 without a twist), eta_ref (n, 6) the reference the controller
    tracked (with the authors' heading this is the controller's own psi_ref), thrusts (n, m) saturated
    forces and limits (m,) (None: ``saturation_fraction`` None). ``guidance_eta_ref`` (optional, the
    guidance's eta_ref as published) adds ``rms_guidance``. ``rms_unwrapped`` is the raw angle
    difference of x's angles, or of ``unwrapped_angles`` (n, 3) when given (a bag's quaternions lose
    the turn count: np.unwrap of the read angles); ``with_iae`` adds ``iae`` (per axis).
    Keys: rms, rms_unwrapped, max_abs (per axis), saturation_fraction, diverged, divergence_time,
    divergence_reason, samples, duration.
    """
    tt = np.asarray(t, dtype=np.float64)
    xs = np.asarray(x, dtype=np.float64)
    eta = xs[:, :6]
    err = tracking_error(eta, eta_ref)
    eta_c = eta
    if unwrapped_angles is not None:
        eta_c = eta.copy()
        eta_c[:, 3:] = np.asarray(unwrapped_angles, dtype=np.float64)
    out = metrics_document(
        rms(err), rms(tracking_error(eta_c, eta_ref, wrap_angles=False)), max_abs(err),
        None if thrusts is None or limits is None else saturation_fraction(thrusts, limits),
        detect_divergence(tt, xs, eta_ref, position_threshold),
        position_threshold, tt, None if guidance_eta_ref is None else rms(tracking_error(eta, guidance_eta_ref)))
    if with_iae:
        out["iae"] = per_axis(iae(tt, err))
    return out


def metrics_document(rms_wrapped: ArrayLike, rms_unwrapped: ArrayLike, max_error: ArrayLike, saturation: float | None,
                     div: Divergence, position_threshold: float, t: FloatArray,
                     rms_guidance: ArrayLike | None = None) -> dict[str, Any]:
    """compute_metrics' JSON dict from its numbers (also what sweeps.streaming_metrics accumulates)."""
    out: dict[str, Any] = {
        "rms": per_axis(rms_wrapped),
        "rms_unwrapped": per_axis(rms_unwrapped),
        "max_abs": per_axis(max_error),
        "saturation_fraction": None if saturation is None else float(saturation),
        "diverged": div.diverged, "divergence_time": div.time, "divergence_reason": div.reason,
        "divergence_threshold_m": float(position_threshold),
        "samples": int(t.shape[0]),
        "duration": float(t[-1] - t[0]) if t.size else 0.0,
    }
    if rms_guidance is not None:
        out["rms_guidance"] = per_axis(rms_guidance)
    return out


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
    at_limit = np.abs(f) >= lim * (1.0 - SATURATION_RTOL)
    return {
        "names": list(names),
        "limits": per_axis(lim, names),
        "rms": {**per_axis(per_rms, names), "all": _finite_or_none(math.sqrt(float(np.mean(f * f))))},
        "peak": {**per_axis(peak, names), "all": _finite_or_none(float(np.max(peak)))},
        "saturation_fraction": saturation_fraction(f, lim),
        "saturation_fraction_per_thruster": per_axis(np.mean(at_limit, axis=0), names),
        "total_variation_per_s": {**per_axis(tv, names), "mean": _finite_or_none(float(np.mean(tv)))},
    }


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
                                         _finite_or_none(over), _finite_or_none(under), float(e[-1])))
        out.append({
            "index": index,
            "t_start": float(tt[a]),
            "t_end": float(tt[b - 1]),
            "set_point": per_axis(target),
            "band": band,
            "axes": {r.axis: {k: v for k, v in r.__dict__.items() if k != "axis"} for r in axes},
        })
    return out


def write_metrics_json(path: str | os.PathLike[str], metrics: Mapping[str, Any]) -> Path:
    """Write ``metrics`` as indented JSON (strict: no NaN); returns the path."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(metrics, indent=2, sort_keys=False, allow_nan=False) + "\n", encoding="utf-8")
    return p


def read_metrics_json(path: str | os.PathLike[str]) -> dict[str, Any]:
    """Read a metrics.json back."""
    return json.loads(Path(path).read_text(encoding="utf-8"))


__all__ = [
    "AXES", "ANGLE_INDICES", "AxisStepResponse", "DEFAULT_DIVERGENCE_THRESHOLD_M", "DEFAULT_SETTLING_BAND",
    "Divergence", "MIN_STEP_HEIGHT", "compute_metrics", "detect_divergence", "iae",
    "is_piecewise_constant", "max_abs", "metrics_document", "per_axis", "read_metrics_json", "rms", "saturated_samples",
    "saturation_fraction", "step_responses", "step_starts", "thrust_metrics", "total_variation_rate",
    "tracking_error", "wrap_to_pi", "write_metrics_json",
]
