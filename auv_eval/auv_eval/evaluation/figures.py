"""PNG figures of one scenario comparing its runs (the paper's Figs. 3-16 layout), matplotlib Agg only.

Per scenario: eta(t) with the reference (Figs. 3, 7, 12: positions left, attitude right), thrusts(t)
(Figs. 4, 8, 13), the 3-D path (Figs. 5, 9, 14), the top view (Figs. 11, 16), the tracking errors
(Figs. 6, 10, 15), the MRAFC membership degrees and the disturbance wrench. Long runs are drawn
with a min/max envelope per pixel column, so chattering stays visible at a fraction of the cost.
Angles are shown in degrees, continuous (unwrapped) for eta and wrapped for the errors (as the
metric). Diverging runs are drawn as far as a sane window around the reference, with the window
clipping stated on the panel.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from numpy.typing import NDArray

from auv_eval.metrics import tracking_error

from ..bags.run_record import RunRecord

#: Points per plotted line after decimation (min/max pairs of this many buckets).
ENVELOPE_BUCKETS = 1200
DPI = 110
CONTROLLER_COLORS = {"lqr": "tab:red", "mrac": "tab:blue", "mrafc": "tab:green"}
_EXTRA_COLORS = ("tab:orange", "tab:purple", "tab:brown", "tab:pink", "tab:olive", "tab:cyan", "tab:gray")
AXIS_LABELS = ("x (m)", "y (m)", "z (m)", "phi (deg)", "theta (deg)", "psi (deg)")
#: A line is drawn inside [ref_min - WINDOW * span, ref_max + WINDOW * span] (span >= the floor below).
WINDOW = 6.0
WINDOW_FLOOR = {"m": 1.0, "deg": 20.0, "N": 0.5}


def _plt() -> Any:
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def envelope(t: NDArray[np.float64], y: NDArray[np.float64], buckets: int = ENVELOPE_BUCKETS
             ) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(t, y) reduced to the min and max of ``buckets`` consecutive groups, in time order; a group holding a
    NaN (missing data, an angle wrap) is kept sample by sample, so gaps stay gaps."""
    n = len(t)
    if n <= 2 * buckets:
        return t, y
    size = int(math.ceil(n / buckets))
    m = n // size * size
    tb = t[:m].reshape(-1, size)
    yb = y[:m].reshape(-1, size)
    finite = np.isfinite(yb)
    lo = np.where(finite, yb, np.inf).argmin(axis=1)
    hi = np.where(finite, yb, -np.inf).argmax(axis=1)
    rows = np.arange(tb.shape[0])
    first, second = np.minimum(lo, hi), np.maximum(lo, hi)
    pt = np.column_stack([tb[rows, first], tb[rows, second]])
    py = np.column_stack([yb[rows, first], yb[rows, second]])
    gap = np.flatnonzero(~finite.all(axis=1))
    if gap.size == 0:
        return np.concatenate([pt.ravel(), t[m:]]), np.concatenate([py.ravel(), y[m:]])
    t_parts: list[NDArray[np.float64]] = []
    y_parts: list[NDArray[np.float64]] = []
    prev = 0
    for g in gap.tolist():
        t_parts += [pt[prev:g].ravel(), tb[g]]
        y_parts += [py[prev:g].ravel(), yb[g]]
        prev = g + 1
    t_parts += [pt[prev:].ravel(), t[m:]]
    y_parts += [py[prev:].ravel(), y[m:]]
    return np.concatenate(t_parts), np.concatenate(y_parts)


@dataclass(frozen=True)
class Style:
    color: str
    label: str


def run_styles(runs: Sequence[RunRecord]) -> list[Style]:
    """A colour per run: the suite's controllers fixed, others from a cycle."""
    extra = iter(_EXTRA_COLORS * 4)
    out = []
    used: set[str] = set()
    for r in runs:
        c = CONTROLLER_COLORS.get(r.controller)
        if c is None or c in used:
            c = next(extra)
        used.add(c)
        out.append(Style(c, r.provenance.label.upper() if r.provenance.label in CONTROLLER_COLORS else r.provenance.label))
    return out


def _window(ref: NDArray[np.float64] | None, unit: str, values: Sequence[NDArray[np.float64]]
            ) -> tuple[tuple[float, float] | None, bool]:
    """y-limits: the data range, shrunk to a window around the reference if a diverging run leaves it."""
    finite = [v[np.isfinite(v)] for v in values]
    finite = [v for v in finite if v.size]
    if not finite:
        return None, False
    lo = min(float(v.min()) for v in finite)
    hi = max(float(v.max()) for v in finite)
    base = ref[np.isfinite(ref)] if ref is not None else np.concatenate(finite)
    if base.size == 0:
        return None, False
    span = max(float(base.max() - base.min()), WINDOW_FLOOR.get(unit, 1.0))
    wlo, whi = float(base.min()) - WINDOW * span, float(base.max()) + WINDOW * span
    clipped = lo < wlo or hi > whi
    lo, hi = max(lo, wlo), min(hi, whi)
    pad = 0.05 * (hi - lo) if hi > lo else 1.0
    return (lo - pad, hi + pad), clipped


def _mark_divergence(ax: Any, runs: Sequence[RunRecord], styles: Sequence[Style], metrics: Sequence[dict[str, Any]]) -> None:
    for style, m in zip(styles, metrics):
        t_div = m.get("divergence_time")
        if t_div is not None:
            ax.axvline(t_div, color=style.color, linestyle=":", linewidth=1.0)


def _finish(fig: Any, path: Path, margins: dict[str, float] | None = None) -> Path:
    # fixed margins instead of tight_layout: the layout search costs as much as drawing the figure
    fig.subplots_adjust(**(margins or {"left": 0.08, "right": 0.98, "bottom": 0.07, "top": 0.92,
                                       "wspace": 0.22, "hspace": 0.12}))
    fig.savefig(path, dpi=DPI)
    _plt().close(fig)
    return path


def _display_eta(run: RunRecord) -> NDArray[np.float64]:
    eta = run.x_true[:, :6].copy()
    if run.unwrapped_angles is not None:
        eta[:, 3:] = run.unwrapped_angles
    eta[:, 3:] = np.degrees(eta[:, 3:])
    return eta


def _display_ref(run: RunRecord) -> NDArray[np.float64]:
    ref = run.eta_ref.copy()
    ang = ref[:, 3:]
    if np.all(np.isfinite(ang)):
        ang = np.unwrap(ang, axis=0)
        if run.unwrapped_angles is not None and len(ang):  # same turn as the vehicle at the start
            ang = ang + 2 * np.pi * np.round((run.unwrapped_angles[0] - ang[0]) / (2 * np.pi))
    ref[:, 3:] = np.degrees(ang)
    return ref


def eta_figure(scenario: str, runs: Sequence[RunRecord], metrics: Sequence[dict[str, Any]], path: Path) -> Path:
    """eta(t) of every run with the guidance reference: positions left, attitude right."""
    plt = _plt()
    styles = run_styles(runs)
    fig, axes = plt.subplots(3, 2, figsize=(12, 8.5), sharex=True)
    ref = _display_ref(runs[0])
    etas = [_display_eta(r) for r in runs]
    for i in range(6):
        ax = axes[i % 3, i // 3]
        for r, s, eta in zip(runs, styles, etas):
            ax.plot(*envelope(r.t, eta[:, i]), color=s.color, label=s.label, linewidth=1.0)
        ax.plot(*envelope(runs[0].t, ref[:, i]), color="black", linestyle="--", linewidth=1.0, label="reference")
        lim, clipped = _window(ref[:, i], "m" if i < 3 else "deg", [e[:, i] for e in etas])
        if lim:
            ax.set_ylim(*lim)
        ax.set_ylabel(AXIS_LABELS[i] + (" [clipped]" if clipped else ""))
        ax.grid(True, alpha=0.3)
        _mark_divergence(ax, runs, styles, metrics)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(loc="best", fontsize=8)
    axes[0, 0].set_title("position (NED)")
    axes[0, 1].set_title("attitude (ZYX Euler)")
    fig.suptitle(f"{scenario}: state eta(t) and reference (dotted lines: divergence)")
    return _finish(fig, path)


def error_figure(scenario: str, runs: Sequence[RunRecord], metrics: Sequence[dict[str, Any]], path: Path) -> Path:
    """Tracking errors eta - eta_ref (angles wrapped, degrees) with each run's RMS in the legend."""
    plt = _plt()
    styles = run_styles(runs)
    fig, axes = plt.subplots(3, 2, figsize=(12, 8.5), sharex=True)
    errs = []
    for r in runs:
        e = tracking_error(r.x_true[:, :6], r.tracked)
        e[:, 3:] = np.degrees(e[:, 3:])
        jump = np.zeros(e.shape, dtype=bool)
        jump[1:, 3:] = np.abs(np.diff(e[:, 3:], axis=0)) > 180.0  # a wrap from +180 to -180: a gap, not a line
        e[jump] = np.nan
        errs.append(e)
    for i in range(6):
        ax = axes[i % 3, i // 3]
        for r, s, e, m in zip(runs, styles, errs, metrics):
            v = m.get("rms", {}).get(("x", "y", "z", "phi", "theta", "psi")[i])
            rms_txt = "n/a" if v is None else (f"{v:.4g} m" if i < 3 else f"{math.degrees(v):.3g} deg")
            ax.plot(*envelope(r.t, e[:, i]), color=s.color, linewidth=1.0, label=f"{s.label} (RMS {rms_txt})")
        ax.axhline(0.0, color="black", linewidth=0.6)
        clipped = False
        if i < 3:  # position errors beyond the divergence threshold are cut; wrapped angles never need it
            cap = max(float(m.get("divergence_threshold_m") or 25.0) for m in metrics) if metrics else 25.0
            finite = [np.abs(e[np.isfinite(e[:, i]), i]) for e in errs]
            top = max((float(f.max()) for f in finite if f.size), default=0.0)
            clipped = top > cap
            if clipped:
                ax.set_ylim(-1.05 * cap, 1.05 * cap)
        ax.set_ylabel("e_" + AXIS_LABELS[i] + (" [clipped]" if clipped else ""))
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=7)
        _mark_divergence(ax, runs, styles, metrics)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"{scenario}: tracking error eta - eta_ref (angles wrapped to +-180 deg; dotted: divergence)")
    return _finish(fig, path)


def thrust_figure(scenario: str, runs: Sequence[RunRecord], path: Path) -> Path | None:
    """Thruster forces (N) per thruster, every run, with the saturation limits."""
    have = [(r, s) for r, s in zip(runs, run_styles(runs)) if r.thrusts is not None]
    if not have:
        return None
    plt = _plt()
    names = list(dict.fromkeys(n for r, _ in have for n in r.thruster_names))
    cols = 2
    rows = int(math.ceil(len(names) / cols))
    fig, axes = plt.subplots(rows, cols, figsize=(12, 2.6 * rows + 1), sharex=True, squeeze=False)
    for k, name in enumerate(names):
        ax = axes[k // cols, k % cols]
        lim_drawn = False
        for r, s in have:
            if name not in r.thruster_names:
                continue
            j = r.thruster_names.index(name)
            ax.plot(*envelope(r.t, r.thrusts[:, j]), color=s.color, linewidth=0.8, label=s.label)
            if r.thrust_limits is not None and not lim_drawn:
                for sign in (1, -1):
                    ax.axhline(sign * r.thrust_limits[j], color="gray", linestyle=":", linewidth=1.0)
                lim_drawn = True
        ax.set_ylabel(f"{name} (N)")
        ax.grid(True, alpha=0.3)
    for k in range(len(names), rows * cols):
        axes[k // cols, k % cols].set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    axes[0, 0].legend(loc="best", fontsize=8)
    fig.suptitle(f"{scenario}: thruster forces f(t) (dotted: saturation limits)")
    return _finish(fig, path)


def _path_window(ref: NDArray[np.float64], values: Sequence[NDArray[np.float64]]) -> tuple[float, float] | None:
    lim, _ = _window(ref, "m", values)
    return lim


def path3d_figure(scenario: str, runs: Sequence[RunRecord], path: Path) -> Path:
    """3-D path (NED: north, east, depth down) of every run with the reference."""
    plt = _plt()
    styles = run_styles(runs)
    fig = plt.figure(figsize=(9, 8))
    ax = fig.add_subplot(projection="3d")
    ref = runs[0].eta_ref
    for r, s in zip(runs, styles):
        n = len(r.t)
        stride = max(1, n // 3000)
        x = r.x_true[::stride]
        ax.plot(x[:, 1], x[:, 0], x[:, 2], color=s.color, linewidth=1.0, label=s.label)
    stride = max(1, len(ref) // 3000)
    ax.plot(ref[::stride, 1], ref[::stride, 0], ref[::stride, 2], color="black", linestyle="--", linewidth=1.0,
            label="reference")
    ax.scatter([ref[0, 1]], [ref[0, 0]], [ref[0, 2]], color="black", marker="o", s=20, label="start")
    for k, axis_set in ((1, ax.set_xlim), (0, ax.set_ylim), (2, ax.set_zlim)):
        lim = _path_window(ref[:, k], [r.x_true[:, k] for r in runs])
        if lim:
            axis_set(*lim)
    ax.invert_zaxis()
    ax.set_xlabel("y east (m)")
    ax.set_ylabel("x north (m)")
    ax.set_zlabel("z depth (m, down)")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(f"{scenario}: 3-D path (NED) and reference")
    return _finish(fig, path, {"left": 0.02, "right": 0.96, "bottom": 0.04, "top": 0.95})


def topview_figure(scenario: str, runs: Sequence[RunRecord], path: Path) -> Path:
    """Top view: north up, east right, equal scale."""
    plt = _plt()
    styles = run_styles(runs)
    fig, ax = plt.subplots(figsize=(8, 7.5))
    ref = runs[0].eta_ref
    for r, s in zip(runs, styles):
        ax.plot(r.x_true[:, 1], r.x_true[:, 0], color=s.color, linewidth=1.0, label=s.label)
    ax.plot(ref[:, 1], ref[:, 0], color="black", linestyle="--", linewidth=1.0, label="reference")
    ax.plot([ref[0, 1]], [ref[0, 0]], "ko", markersize=4, label="start")
    xl = _path_window(ref[:, 1], [r.x_true[:, 1] for r in runs])
    yl = _path_window(ref[:, 0], [r.x_true[:, 0] for r in runs])
    if xl and yl:
        ax.set_xlim(*xl)
        ax.set_ylim(*yl)
    ax.set_aspect("equal", adjustable="box")
    ax.set_xlabel("y east (m)")
    ax.set_ylabel("x north (m)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax.set_title(f"{scenario}: top view (NED, north up)")
    return _finish(fig, path, {"left": 0.1, "right": 0.97, "bottom": 0.08, "top": 0.94})


def membership_figure(scenario: str, runs: Sequence[RunRecord], path: Path) -> Path | None:
    """MRAFC membership degrees mu_i(t) (of the reference model's yaw, eq. 34), one panel per run that has them."""
    have = [r for r in runs if "membership_degrees" in r.internals and r.internals["membership_degrees"].labels]
    if not have:
        return None
    plt = _plt()
    fig, axes = plt.subplots(len(have), 1, figsize=(12, 2.8 * len(have) + 1), sharex=True, squeeze=False)
    for ax, r in zip(axes[:, 0], have):
        labels, values = r.internals["membership_degrees"].labels, r.internals["membership_degrees"].values
        model = [i for i, lab in enumerate(labels) if "." not in lab] or list(range(len(labels)))
        for i in model:
            point = MEMBERSHIP_POINTS.get(labels[i])
            ax.plot(*envelope(r.t, values[:, i]), linewidth=1.0,
                    label=labels[i] + (f" (psi = {point})" if point else ""))
        ax.set_ylim(-0.05, 1.05)
        ax.set_ylabel(f"{r.provenance.label}: mu (-)")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="center right", fontsize=8, title="operating point", title_fontsize=7)
    axes[-1, 0].set_xlabel("t (s)")
    fig.suptitle(f"{scenario}: MRAFC membership degrees of the reference model's yaw (eq. 34)")
    return _finish(fig, path)


def disturbance_figure(scenario: str, runs: Sequence[RunRecord], path: Path) -> Path | None:
    """External wrench tau_ext(t) (body FRD): forces (N) and moments (N m); None if absent or zero."""
    have = [r for r in runs if r.tau_ext is not None and np.any(np.nan_to_num(r.tau_ext) != 0.0)]
    if not have:
        return None
    plt = _plt()
    r = have[0]
    fig, axes = plt.subplots(2, 1, figsize=(12, 6), sharex=True)
    styles = ("-", "--", ":")  # equal components (the paper's wave acts alike on all axes) stay visible
    for k, name in enumerate(("X", "Y", "Z")):
        axes[0].plot(*envelope(r.t, r.tau_ext[:, k]), linewidth=1.2, linestyle=styles[k], label=name)
    for k, name in enumerate(("K", "M", "N")):
        axes[1].plot(*envelope(r.t, r.tau_ext[:, 3 + k]), linewidth=1.2, linestyle=styles[k], label=name)
    axes[0].set_ylabel("force (N)")
    axes[1].set_ylabel("moment (N m)")
    axes[1].set_xlabel("t (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize=8)
    same = all(x.tau_ext is not None and x.tau_ext.shape == r.tau_ext.shape
               and np.allclose(x.tau_ext, r.tau_ext, equal_nan=True) for x in have)
    note = "" if same else f" (run {r.provenance.label}; the runs differ)"
    fig.suptitle(f"{scenario}: external disturbance tau_ext(t), body frame{note}")
    return _finish(fig, path)


MEMBERSHIP_POINTS = {"mu_1": "180 deg", "mu_2": "90 deg", "mu_3": "0 deg", "mu_4": "-90 deg"}
FIGURES: tuple[str, ...] = ("eta", "errors", "thrusts", "path3d", "topview", "memberships", "disturbance")


def scenario_figures(scenario: str, runs: Sequence[RunRecord], metrics: Sequence[dict[str, Any]], out_dir: Path
                     ) -> tuple[dict[str, str], list[str]]:
    """Write the figure set of one scenario; ({kind: file name}, notes on figures not drawn)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = _safe(scenario)
    written: dict[str, str] = {}
    notes: list[str] = []
    jobs = {
        "eta": lambda p: eta_figure(scenario, runs, metrics, p),
        "errors": lambda p: error_figure(scenario, runs, metrics, p),
        "thrusts": lambda p: thrust_figure(scenario, runs, p),
        "path3d": lambda p: path3d_figure(scenario, runs, p),
        "topview": lambda p: topview_figure(scenario, runs, p),
        "memberships": lambda p: membership_figure(scenario, runs, p),
        "disturbance": lambda p: disturbance_figure(scenario, runs, p),
    }
    why = {"thrusts": "no run has a thrust topic", "memberships": "no run has membership degrees (MRAFC only; a standard-layout "
                                                                  "bag has them with recording.internals: true)",
           "disturbance": "no disturbance topic, or the disturbance is zero throughout"}
    for kind, job in jobs.items():
        p = out_dir / f"{stem}_{kind}.png"
        if job(p) is None:
            notes.append(f"{scenario}: {kind} figure not drawn ({why[kind]})")
        else:
            written[kind] = os.path.relpath(p, out_dir.parent)
    return written, notes


def _safe(name: str) -> str:
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name) or "scenario"


__all__ = ["FIGURES", "envelope", "run_styles", "scenario_figures"]
