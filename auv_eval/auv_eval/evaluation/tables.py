"""tables.md (the paper's Table I-III layout: axes as rows, controllers as columns, one table per scenario)
and tables.csv (one row per number) from the per-run evaluation entries.

With ``compare`` the published RMS of the scenario's table (published_tables.yaml) stands next to
each controller's value, with the relative deviation. Further tables per scenario: max |e|, IAE,
thrust statistics and, for regulation runs, settling time and overshoot per set-point step.
"""
from __future__ import annotations

import csv
import io
import math
from typing import Any, Iterable, Mapping, Sequence

from auv_eval.metrics import AXES

from .published_tables import PublishedTables

UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "theta": "rad", "psi": "rad"}
AXIS_SYMBOLS = {"x": "x", "y": "y", "z": "z", "phi": "φ (phi)", "theta": "θ (theta)", "psi": "ψ (psi)"}
CONTROLLER_ORDER = ("lqr", "mrac", "mrafc")


def fmt(v: Any, digits: int = 4) -> str:
    """The paper's style: 4 decimals, scientific below 1e-3; '-' for missing."""
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    v = float(v)
    if not math.isfinite(v):
        return "-"
    if v != 0.0 and abs(v) < 1e-3:
        return f"{v:.{digits - 1}e}"
    return f"{v:.{digits}f}"


def deviation_percent(ours: float | None, paper: float | None) -> float | None:
    if ours is None or paper is None or paper == 0.0:
        return None
    return (ours - paper) / abs(paper) * 100.0


def order_runs(entries: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The suite's controllers first (lqr, mrac, mrafc), then the others by label."""
    def key(e: Mapping[str, Any]) -> tuple[int, str]:
        c = e["controller"]
        return (CONTROLLER_ORDER.index(c) if c in CONTROLLER_ORDER else len(CONTROLLER_ORDER), e["label"])
    return sorted(entries, key=key)


def group_by_scenario(entries: Iterable[Mapping[str, Any]]) -> dict[str, list[Mapping[str, Any]]]:
    out: dict[str, list[Mapping[str, Any]]] = {}
    for e in entries:
        out.setdefault(e["scenario"], []).append(e)
    return {k: order_runs(v) for k, v in out.items()}


def _md_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def _col(e: Mapping[str, Any]) -> str:
    return e["label"].upper() if e["label"] in CONTROLLER_ORDER else e["label"]


def rms_table(entries: Sequence[Mapping[str, Any]], published: Mapping[str, Mapping[str, float]] | None) -> str:
    """Axes as rows, controllers as columns; with ``published`` a paper column and deviation per controller."""
    header = ["axis"]
    for e in entries:
        header.append(_col(e))
        if published is not None:
            header += [f"{_col(e)} paper", "Δ %"]
    rows = []
    for a in AXES:
        row = [f"{AXIS_SYMBOLS[a]} ({UNITS[a]})"]
        for e in entries:
            ours = e["metrics"]["rms"].get(a)
            row.append(fmt(ours))
            if published is not None:
                paper = published.get(e["controller"], {}).get(a)
                d = deviation_percent(ours, paper)
                row += [fmt(paper), "-" if d is None else f"{d:+.1f}"]
        rows.append(row)
    return _md_table(header, rows)


def axis_table(entries: Sequence[Mapping[str, Any]], key: str, unit_suffix: str = "") -> str:
    header = ["axis"] + [_col(e) for e in entries]
    rows = [[f"{AXIS_SYMBOLS[a]} ({UNITS[a]}{unit_suffix})"] + [fmt(e["metrics"].get(key, {}).get(a)) for e in entries]
            for a in AXES]
    return _md_table(header, rows)


def _thrust(e: Mapping[str, Any], *path: str) -> Any:
    v: Any = e["metrics"].get("thrust")
    for p in path:
        if not isinstance(v, Mapping):
            return None
        v = v.get(p)
    return v


def _percent(v: Any) -> str:
    return "-" if v is None else f"{100.0 * float(v):.1f}"


def run_summary_table(entries: Sequence[Mapping[str, Any]]) -> str:
    """Thrust RMS / peak, saturation, chattering, divergence, samples per controller."""
    header = ["metric"] + [_col(e) for e in entries]
    spec = [
        ("thrust RMS, all thrusters (N)", lambda e: fmt(_thrust(e, "rms", "all"))),
        ("thrust peak, max abs f (N)", lambda e: fmt(_thrust(e, "peak", "all"))),
        ("time saturated, any thruster (%)", lambda e: _percent(e["metrics"].get("saturation_fraction"))),
        ("chattering: thrust total variation, mean over thrusters (N/s)",
         lambda e: fmt(_thrust(e, "total_variation_per_s", "mean"))),
        ("diverged at t (s)", lambda e: fmt(e["metrics"].get("divergence_time")) if e["metrics"].get("diverged") else "no"),
        ("samples", lambda e: str(e["metrics"].get("samples"))),
        ("duration (s)", lambda e: fmt(e["metrics"].get("duration"), 3)),
    ]
    rows = [[name] + [f(e) for e in entries] for name, f in spec]
    return _md_table(header, rows)


def steps_table(entries: Sequence[Mapping[str, Any]]) -> str | None:
    """Settling time (s) / overshoot (%) per set-point step and axis, controllers as columns."""
    with_steps = [e for e in entries if e["metrics"].get("steps")]
    if not with_steps:
        return None
    keys: list[tuple[int, str]] = []
    for e in with_steps:
        for st in e["metrics"]["steps"]:
            for a in st["axes"]:
                if (st["index"], a) not in keys:
                    keys.append((st["index"], a))
    keys.sort(key=lambda k: (k[0], AXES.index(k[1])))
    header = ["step", "axis"] + [f"{_col(e)} settling (s) / over (%) / under (%)" for e in with_steps]
    rows = []
    for idx, a in keys:
        t_start = next(st["t_start"] for e in with_steps for st in e["metrics"]["steps"] if st["index"] == idx)
        row = [f"{idx + 1} (t = {t_start:.1f} s)", a]
        for e in with_steps:
            st = next((s for s in e["metrics"]["steps"] if s["index"] == idx), None)
            r = st["axes"].get(a) if st else None
            if r is None:
                row.append("-")
                continue
            settle = "not settled" if r["settling_time"] is None else f"{r['settling_time']:.2f}"
            over = "-" if r["overshoot_percent"] is None else f"{r['overshoot_percent']:.1f}"
            under = "-" if r["undershoot_percent"] is None else f"{r['undershoot_percent']:.1f}"
            row.append(f"{settle} / {over} / {under}")
        rows.append(row)
    band = with_steps[0]["metrics"].get("settling_band", 0.02)
    return f"Axes whose set point changes at the step. Settling time: last entry into a ±{100 * band:g} % band of " \
           "the step height (height = set point - eta at the step); overshoot: largest excursion past the set point; " \
           "undershoot: largest initial motion the wrong way; both in % of the height.\n\n" + _md_table(header, rows)


def tables_markdown(entries: Sequence[Mapping[str, Any]], published: PublishedTables | None, compare: bool,
                    figures: Mapping[str, Mapping[str, str]] | None = None, notes: Sequence[str] = ()) -> str:
    """The whole tables.md."""
    from .run_evaluation import ANGLE_NOTE

    out = ["# auv-mrafc evaluation", "",
           "RMS over all samples of the tracking error eta - eta_ref (the paper's metric, Tables I-III); "
           f"{ANGLE_NOTE}. Alignment of all topics on header.stamp.", ""]
    for scenario, runs in group_by_scenario(entries).items():
        out += [f"## Scenario `{scenario}`", ""]
        table = published.for_scenario(scenario) if (published is not None and compare) else None
        title = "RMS tracking error"
        if compare and table is not None:
            title += f" vs. the paper's {table.title}"
        elif compare:
            title += " (no published table for this scenario)"
        out += [f"**{title}**", "", rms_table(runs, table.rms if table is not None else None), ""]
        refs = sorted({e["reference_for_rms"] for e in runs})
        out += [f"Reference for the errors: {'; '.join(refs)}.", ""]
        if table is not None and published is not None:
            short = [e["label"] for e in runs if abs(float(e["metrics"].get("duration") or 0.0) - published.duration) > 1.0]
            pub_notes = list(table.notes) + list(published.notes)
            if short:
                pub_notes.insert(0, f"runs {', '.join(short)} do not cover the published {published.duration:g} s: "
                                    "their RMS is over a different window and not comparable")
            out += ["Notes on the published numbers:", ""] + [f"- {n}" for n in pub_notes] + [""]
        out += ["**Max abs error**", "", axis_table(runs, "max_abs"), "",
                "**IAE, integral of |error| dt**", "", axis_table(runs, "iae", " s"), "",
                "**Thrust, saturation, chattering, divergence**", "", run_summary_table(runs), ""]
        st = steps_table(runs)
        if st:
            out += ["**Set-point steps**", "", st, ""]
        run_notes = [f"- {e['label']}: {w}" for e in runs for w in e["warnings"]] + \
                    [f"- {e['label']}: skipped {s}" for e in runs for s in e["skipped"]]
        if run_notes:
            out += ["Warnings and skipped metrics:", ""] + run_notes + [""]
        figs = (figures or {}).get(scenario)
        if figs:
            out += ["Figures: " + ", ".join(f"[{k}]({v})" for k, v in figs.items()), ""]
    if notes:
        out += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    return "\n".join(out)


CSV_COLUMNS = ("scenario", "run", "controller", "metric", "axis", "value", "unit", "paper_value", "deviation_percent")


def _csv_rows(entries: Sequence[Mapping[str, Any]], published: PublishedTables | None, compare: bool
              ) -> Iterable[tuple[Any, ...]]:
    for scenario, runs in group_by_scenario(entries).items():
        table = published.for_scenario(scenario) if (published is not None and compare) else None
        for e in runs:
            m = e["metrics"]
            base = (scenario, e["label"], e["controller"])
            for key, suffix in (("rms", ""), ("rms_unwrapped", ""), ("rms_guidance", ""), ("max_abs", ""), ("iae", " s")):
                for a in AXES:
                    if key not in m:
                        continue
                    v = m[key].get(a)
                    paper = table.rms.get(e["controller"], {}).get(a) if (table is not None and key == "rms") else None
                    d = deviation_percent(v, paper)
                    yield base + (key, a, v, UNITS[a] + suffix, paper, d)
            yield base + ("saturation_fraction", "", m.get("saturation_fraction"), "1", None, None)
            yield base + ("diverged", "", int(bool(m.get("diverged"))), "bool", None, None)
            yield base + ("divergence_time", "", m.get("divergence_time"), "s", None, None)
            yield base + ("samples", "", m.get("samples"), "1", None, None)
            th = m.get("thrust")
            if th:
                for key, unit in (("rms", "N"), ("peak", "N"), ("total_variation_per_s", "N/s"),
                                  ("saturation_fraction_per_thruster", "1")):
                    for name, v in (th.get(key) or {}).items():
                        yield base + (f"thrust_{key}", name, v, unit, None, None)
            for st in m.get("steps", []) or []:
                for a, r in st["axes"].items():
                    yield base + (f"step{st['index'] + 1}_settling_time", a, r["settling_time"], "s", None, None)
                    yield base + (f"step{st['index'] + 1}_overshoot_percent", a, r["overshoot_percent"], "%", None, None)


def tables_csv(entries: Sequence[Mapping[str, Any]], published: PublishedTables | None, compare: bool) -> str:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(CSV_COLUMNS)
    for row in _csv_rows(entries, published, compare):
        w.writerow(["" if v is None else (repr(v) if isinstance(v, float) else v) for v in row])
    return buf.getvalue()


__all__ = ["CSV_COLUMNS", "fmt", "group_by_scenario", "order_runs", "rms_table", "tables_csv", "tables_markdown"]
