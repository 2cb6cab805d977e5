"""PNG plots of a sweep (matplotlib, Agg): per swept axis, metric mean +- std vs level per controller
(RMS and max-abs panels on log scales) and the stability plot (lost fraction vs level, the 50 % line,
each controller's limit)."""
from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

import numpy as np

from ..metrics import AXES
from .outcome import held_series
from .statistics import LOST_FRACTION_LIMIT

if TYPE_CHECKING:
    from .outcome import SweepOutcome

AXIS_TITLES = {"disturbance_amplitude": "wave-pulse amplitude f (N, N m)", "noise_level": "noise level k"}
#: The noise axis of a scenario whose noise model is gaussian: the level scales every standard deviation.
GAUSSIAN_NOISE_TITLE = "noise scale s (x every gaussian std)"
COLORS = {"lqr": "tab:blue", "mrac": "tab:orange", "mrafc": "tab:green"}
UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}
RMS_PANELS: tuple[tuple[str, str], ...] = (
    ("position_rms", "position RMS (m)"),
    *((f"rms.{a}", f"RMS {a} ({UNITS[a]})") for a in AXES),
    ("saturation_fraction", "saturated samples (fraction)"),
)
MAX_PANELS: tuple[tuple[str, str], ...] = tuple((f"max_abs.{a}", f"max |error| {a} ({UNITS[a]})") for a in AXES)


def _pyplot() -> Any:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def axis_label(axis: str, noise_model: str, parameter_name: str | None = None) -> str:
    """The x-axis title of a swept axis; the noise axis says what its level scales: the paper model's
    gain k, or a scale on a gaussian model's standard deviations (the sweep plan's noise_model)."""
    if axis == "noise_level" and noise_model == "gaussian":
        return GAUSSIAN_NOISE_TITLE
    return AXIS_TITLES.get(axis) or parameter_name or axis


def _title(outcome: "SweepOutcome", axis: str) -> str:
    return axis_label(axis, outcome.plan.noise_model, outcome.spec.axis_title(axis))


def _series(outcome: "SweepOutcome", axis: str) -> list[tuple[str, str, list[dict[str, Any]]]]:
    """(controller, label, cells sorted by level) for each controller and values of the other axes."""
    out = []
    for ctl in outcome.spec.controllers:
        series = held_series(outcome.cells, axis, ctl)
        for held, cells in series:
            shown = ", ".join(f"{outcome.spec.axis_title(a)} {v:g}" for a, v in held.items() if v is not None)
            out.append((ctl, ctl.upper() if not shown or len(series) == 1 else f"{ctl.upper()}, {shown}", cells))
    return out


def _log_x(levels: Sequence[float]) -> bool:
    lv = [v for v in levels if v is not None]
    return bool(lv) and min(lv) > 0 and max(lv) / min(lv) >= 10.0


def _metric_figure(outcome: "SweepOutcome", axis: str, panels: Sequence[tuple[str, str]], title: str,
                   path: Path, cols: int) -> Path:
    plt = _pyplot()
    rows = int(np.ceil(len(panels) / cols))
    fig, axs = plt.subplots(rows, cols, figsize=(3.6 * cols, 2.9 * rows), squeeze=False)
    series = _series(outcome, axis)
    levels = [c[axis] for c in outcome.cells]
    for ax, (metric, ylabel) in zip(axs.ravel(), panels):
        for ctl, label, cells in series:
            x = np.array([c[axis] for c in cells], dtype=float)
            mean = np.array([np.nan if c["metrics"][metric]["mean"] is None else c["metrics"][metric]["mean"] for c in cells])
            std = np.array([0.0 if c["metrics"][metric]["std"] is None else c["metrics"][metric]["std"] for c in cells])
            ax.errorbar(x, mean, yerr=std, marker="o", ms=3, capsize=2, lw=1.2, color=COLORS.get(ctl), label=label)
        if metric != "saturation_fraction":
            ax.set_yscale("log")
        else:
            ax.set_ylim(-0.02, 1.02)
        if _log_x(levels):
            ax.set_xscale("log")
        ax.set_xlabel(_title(outcome, axis))
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
    for ax in axs.ravel()[len(panels):]:
        ax.axis("off")
    axs.ravel()[0].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _stability_figure(outcome: "SweepOutcome", axis: str, path: Path) -> Path:
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 3.8))
    for ctl, label, cells in _series(outcome, axis):
        x = [c[axis] for c in cells]
        y = [c["lost_fraction"] for c in cells]
        ax.plot(x, y, marker="o", ms=4, color=COLORS.get(ctl), label=label)
    for lim in outcome.limits:
        if lim["axis"] == axis and lim["limit"] is not None:
            ax.axvline(lim["limit"], color=COLORS.get(lim["controller"]), ls=":", lw=1)
    ax.axhline(LOST_FRACTION_LIMIT, color="k", ls="--", lw=0.8, label="50 % (stability limit)")
    if _log_x([c[axis] for c in outcome.cells]):
        ax.set_xscale("log")
    ax.set_ylim(-0.03, 1.03)
    ax.set_xlabel(_title(outcome, axis))
    ax.set_ylabel("fraction of runs lost or diverged")
    spec = outcome.spec
    ax.set_title(f"{spec.scenario} ({spec.profile}): lost = diverged or position RMS > {spec.lost_position_rms:g} m; "
                 f"dotted: limits", fontsize=8)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


MARKERS = {"lqr": ("s", "-", 6), "mrac": ("o", "--", 4), "mrafc": ("^", "-", 4)}


def stability_overview(documents: Sequence[tuple[str, dict[str, Any]]], path: Path) -> Path:
    """One column per (title, sweep.json document) with one swept axis: top, each controller's lost
    fraction vs level with the 50 % line and the limits; bottom, its position RMS (mean, min-max band)
    with the lost threshold. For a summary of several sweeps."""
    plt = _pyplot()
    fig, axs = plt.subplots(2, len(documents), figsize=(4.4 * len(documents), 6.2), squeeze=False, sharex="col")
    for col, (title, doc) in enumerate(documents):
        spec = doc["sweep"]
        axis = ("disturbance_amplitude" if spec["disturbance_amplitudes"] else "noise_level" if spec["noise_levels"]
                else "parameter_level")
        top, bottom = axs[0, col], axs[1, col]
        for ctl in spec["controllers"]:
            cells = sorted((c for c in doc["cells"] if c["controller"] == ctl), key=lambda c: c[axis])
            n = max(c["n_runs"] for c in cells)
            x = [c[axis] for c in cells]
            marker, ls, ms = MARKERS.get(ctl, ("o", "-", 4))
            kw = dict(marker=marker, ls=ls, ms=ms, color=COLORS.get(ctl), mfc="none" if ctl == "lqr" else None)
            top.plot(x, [c["lost_fraction"] for c in cells], label=f"{ctl.upper()} ({n} run{'s' if n > 1 else ''}/point)", **kw)
            pr = [c["metrics"]["position_rms"] for c in cells]
            bottom.plot(x, [p["mean"] for p in pr], **kw)
            bottom.fill_between(x, [p["min"] for p in pr], [p["max"] for p in pr], color=COLORS.get(ctl), alpha=0.2, lw=0)
        for lim in doc["stability_limits"]:
            if lim["limit"] is not None and lim["below"] is not None:
                for ax in (top, bottom):
                    ax.axvline(lim["limit"], color=COLORS.get(lim["controller"]), ls=":", lw=1)
        top.axhline(LOST_FRACTION_LIMIT, color="k", ls="--", lw=0.8)
        bottom.axhline(spec["lost_position_rms"], color="k", ls="--", lw=0.8)
        top.set_ylim(-0.03, 1.03)
        top.set_ylabel("fraction lost or diverged")
        top.set_title(title, fontsize=9)
        top.legend(fontsize=7, loc="center right")
        bottom.set_yscale("log")
        bottom.set_ylabel("position RMS (m): mean, min-max")
        bottom.set_xlabel(axis_label(axis, doc.get("noise_model", "paper"),  # documents before the field: paper
                                     spec["parameter"]["name"] if spec["parameter"] else None))
        for ax in (top, bottom):
            ax.grid(True, which="both", alpha=0.3)
    fig.suptitle(f"lost = diverged or position RMS > {documents[0][1]['sweep']['lost_position_rms']:g} m (dashed); "
                 "limit: first level with more than 50 % lost (dotted)", fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def write_plots(outcome: "SweepOutcome", out: Path) -> list[Path]:
    """rms_vs_<axis>.png, max_abs_vs_<axis>.png and stability_<axis>.png for each swept axis."""
    spec = outcome.spec
    paths = []
    for axis in spec.axes:
        n = max(c["n_runs"] for c in outcome.cells)
        what = f"{spec.scenario}, profile {spec.profile}: mean ± std over up to {n} runs per point"
        paths.append(_metric_figure(outcome, axis, RMS_PANELS, f"Tracking RMS vs {spec.axis_title(axis)} ({what})",
                                    out / f"rms_vs_{axis}.png", cols=4))
        paths.append(_metric_figure(outcome, axis, MAX_PANELS, f"Max abs error vs {spec.axis_title(axis)} ({what})",
                                    out / f"max_abs_vs_{axis}.png", cols=3))
        paths.append(_stability_figure(outcome, axis, out / f"stability_{axis}.png"))
    return paths


__all__ = ["stability_overview", "write_plots"]
