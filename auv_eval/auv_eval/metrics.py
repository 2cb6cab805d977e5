"""Run metrics on plain arrays (MODEL.md section 4, Tables I-III): per-axis RMS and max of eta - eta_ref,
thruster saturation fraction and divergence detection, plus the metrics.json writer.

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


def _matrix(a: ArrayLike, cols: int, name: str) -> FloatArray:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim != 2 or arr.shape[1] != cols:
        raise ValueError(f"{name} must have shape (n, {cols}), got {arr.shape}")
    return arr


def wrap_to_pi(angle: ArrayLike) -> FloatArray:
    """Wrap angles to (-pi, pi] (pi stays pi, -pi becomes pi)."""
    a = np.asarray(angle, dtype=np.float64)
    w = np.remainder(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w <= -np.pi, w + 2.0 * np.pi, w)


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
    thrusts: ArrayLike,
    limits: ArrayLike,
    position_threshold: float = DEFAULT_DIVERGENCE_THRESHOLD_M,
    guidance_eta_ref: ArrayLike | None = None,
) -> dict[str, Any]:
    """All metrics of one run as a JSON-ready dict.

    t (n,) s, x (n, 12) true state, eta_ref (n, 6) the reference the controller tracked (with the
    authors' heading this is the controller's own psi_ref), thrusts (n, m) saturated forces, limits
    (m,). ``guidance_eta_ref`` (optional, the guidance's eta_ref as published) adds ``rms_guidance``.
    Keys: rms, rms_unwrapped, max_abs (per axis), saturation_fraction, diverged, divergence_time,
    divergence_reason, samples, duration.
    """
    tt = np.asarray(t, dtype=np.float64)
    xs = np.asarray(x, dtype=np.float64)
    eta = xs[:, :6]
    err = tracking_error(eta, eta_ref)
    err_raw = tracking_error(eta, eta_ref, wrap_angles=False)
    div = detect_divergence(tt, xs, eta_ref, position_threshold)
    out: dict[str, Any] = {
        "rms": per_axis(rms(err)),
        "rms_unwrapped": per_axis(rms(err_raw)),
        "max_abs": per_axis(max_abs(err)),
        "saturation_fraction": saturation_fraction(thrusts, limits),
        "diverged": div.diverged,
        "divergence_time": div.time,
        "divergence_reason": div.reason,
        "divergence_threshold_m": float(position_threshold),
        "samples": int(tt.shape[0]),
        "duration": float(tt[-1] - tt[0]) if tt.size else 0.0,
    }
    if guidance_eta_ref is not None:
        out["rms_guidance"] = per_axis(rms(tracking_error(eta, guidance_eta_ref)))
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
    "AXES", "ANGLE_INDICES", "DEFAULT_DIVERGENCE_THRESHOLD_M", "Divergence", "compute_metrics",
    "detect_divergence", "max_abs", "per_axis", "read_metrics_json", "rms", "saturated_samples",
    "saturation_fraction", "tracking_error", "wrap_to_pi", "write_metrics_json",
]
