"""Write REPORT/: tables.md, tables.csv, metrics.json and figures/<scenario>_*.png from evaluated runs."""
from __future__ import annotations

import json
import math
import multiprocessing
import os
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

from .published_tables import published_tables
from ..bags.run_record import RunRecord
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


#: Worker processes drawing the figures of different scenarios at once (default: one per CPU, at most 4);
#: matplotlib is single-threaded and a scenario's figure set costs ~2 s of CPU.
FIGURE_JOBS_ENV = "AUV_EVAL_FIGURE_JOBS"
_WORK: list[tuple[str, list[RunRecord], list[dict[str, Any]]]] = []


def figure_jobs(n_scenarios: int) -> int:
    """How many processes draw figures: $AUV_EVAL_FIGURE_JOBS, else min(CPUs, 4), never more than scenarios."""
    raw = os.environ.get(FIGURE_JOBS_ENV, "")
    jobs = int(raw) if raw.isdigit() and int(raw) > 0 else min(os.cpu_count() or 1, 4)
    return max(1, min(jobs, n_scenarios))


def _draw_one(i: int, fig_dir: Path) -> tuple[dict[str, str], list[str]]:
    from .figures import scenario_figures

    scenario, runs, metrics = _WORK[i]
    return scenario_figures(scenario, runs, metrics, fig_dir)


def _draw_all(work: list[tuple[str, list[RunRecord], list[dict[str, Any]]]], fig_dir: Path,
              on_scenario: Callable[[str, int, int], None] | None) -> list[tuple[str, tuple[dict[str, str], list[str]]]]:
    """Figure sets of every scenario, in ``work`` order; scenarios drawn in parallel forked processes
    (they inherit the runs: nothing is pickled but the file names coming back), sequentially when one
    process is asked for or fork is unavailable."""
    global _WORK
    jobs = figure_jobs(len(work))
    _WORK = work
    try:
        if jobs > 1 and "fork" in multiprocessing.get_all_start_methods():
            from concurrent.futures import ProcessPoolExecutor

            with ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("fork")) as pool:
                futures = [pool.submit(_draw_one, i, fig_dir) for i in range(len(work))]
                results = []
                for i, fut in enumerate(futures):
                    results.append((work[i][0], fut.result()))
                    if on_scenario is not None:
                        on_scenario(work[i][0], i + 1, len(work))
                return results
        results = []
        for i in range(len(work)):
            if on_scenario is not None:
                on_scenario(work[i][0], i + 1, len(work))
            results.append((work[i][0], _draw_one(i, fig_dir)))
        return results
    finally:
        _WORK = []


def write_report(
    out: Path,
    entries: Sequence[dict[str, Any]],
    runs: Sequence[RunRecord],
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
        by_scenario: dict[str, list[tuple[RunRecord, dict[str, Any]]]] = {}
        for run, entry in zip(runs, entries):
            by_scenario.setdefault(run.provenance.scenario, []).append((run, entry))
        grouped = group_by_scenario(entries)
        work: list[tuple[str, list[RunRecord], list[dict[str, Any]]]] = []
        for scenario in grouped:
            order = {id(e): k for k, e in enumerate(grouped[scenario])}
            pairs = sorted(by_scenario[scenario], key=lambda p: order[id(p[1])])
            work.append((scenario, [p[0] for p in pairs], [p[1]["metrics"] for p in pairs]))
        for scenario, (written, fig_notes) in _draw_all(work, fig_dir, on_scenario):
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


__all__ = ["FIGURE_DIR", "FIGURE_JOBS_ENV", "figure_jobs", "json_ready", "prepare_output", "write_report"]
