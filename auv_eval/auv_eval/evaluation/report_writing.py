"""Write REPORT/: tables.md, tables.csv, metrics.json and figures/<scenario>_*.png from evaluated runs."""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from .published_tables import published_tables
from .run_data import RunData
from .run_evaluation import ANGLE_NOTE
from .tables import group_by_scenario, tables_csv, tables_markdown

FIGURE_DIR = "figures"
REPORT_FORMAT = 1


def json_ready(value: Any) -> Any:
    """Non-finite floats -> None, numpy scalars -> Python numbers, tuples -> lists (strict JSON)."""
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if hasattr(value, "item") and callable(value.item) and not isinstance(value, (str, bytes)):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def prepare_output(out: Path) -> None:
    """Create REPORT (and REPORT/figures); EvaluationInputError-free: OSError propagates with its message."""
    if out.exists() and not out.is_dir():
        raise NotADirectoryError(f"{out} exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)


def write_report(
    out: Path,
    entries: Sequence[dict[str, Any]],
    runs: Sequence[RunData],
    *,
    compare: bool = False,
    figures: bool = True,
    notes: Sequence[str] = (),
    options: Mapping[str, Any] | None = None,
    on_scenario: Callable[[str, int, int], None] | None = None,
) -> dict[str, Any]:
    """Write every output file; returns {'tables_md', 'tables_csv', 'metrics_json', 'figures': {scenario: {...}}}."""
    prepare_output(out)
    published = published_tables() if compare else None
    notes = list(notes)
    figure_index: dict[str, dict[str, str]] = {}
    if figures:
        fig_dir = out / FIGURE_DIR
        by_scenario: dict[str, list[tuple[RunData, dict[str, Any]]]] = {}
        for run, entry in zip(runs, entries):
            by_scenario.setdefault(run.scenario, []).append((run, entry))
        grouped = group_by_scenario(entries)
        for i, scenario in enumerate(grouped):
            if on_scenario is not None:
                on_scenario(scenario, i + 1, len(grouped))
            order = {id(e): k for k, e in enumerate(grouped[scenario])}
            pairs = sorted(by_scenario[scenario], key=lambda p: order[id(p[1])])
            from .figures import scenario_figures

            written, fig_notes = scenario_figures(scenario, [p[0] for p in pairs], [p[1]["metrics"] for p in pairs],
                                                  fig_dir)
            figure_index[scenario] = written
            notes += fig_notes
    else:
        notes.append("figures not drawn (--no-figures)")
    md = tables_markdown(entries, published, compare, figure_index, notes)
    (out / "tables.md").write_text(md, encoding="utf-8")
    (out / "tables.csv").write_text(tables_csv(entries, published, compare), encoding="utf-8")
    doc = {
        "format": REPORT_FORMAT,
        "tool": "auv-evaluate",
        "metric": "per-axis RMS over all samples of eta - eta_ref (MODEL.md section 4, Tables I-III)",
        "angle_errors": ANGLE_NOTE,
        "alignment": "all topics on header.stamp (bag time only for header-less thrust arrays)",
        "frames": "values in the suite's conventions: NED world, FRD body, ZYX Euler angles (rad)",
        "options": dict(options or {}),
        "runs": entries,
        "scenarios": {s: [e["label"] for e in es] for s, es in group_by_scenario(entries).items()},
        "published": ({s: (published.for_scenario(s).id if published.for_scenario(s) else None)
                       for s in group_by_scenario(entries)} if published is not None else None),
        "figures": figure_index,
        "notes": notes,
    }
    (out / "metrics.json").write_text(json.dumps(json_ready(doc), indent=2, allow_nan=False) + "\n", encoding="utf-8")
    return {"tables_md": out / "tables.md", "tables_csv": out / "tables.csv", "metrics_json": out / "metrics.json",
            "figures": {s: {k: str(out / v) for k, v in f.items()} for s, f in figure_index.items()}}


__all__ = ["FIGURE_DIR", "json_ready", "prepare_output", "write_report"]
