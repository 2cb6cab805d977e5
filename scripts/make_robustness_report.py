#!/usr/bin/env python3
"""Regenerate docs/robustness.md and its figures docs/robustness/*.png (issue 12 item 4): every law
on every scenario of the fair_comparison suite over the same seeds, the MRAC and MRAFC with their
adaptation on and off, every law with the state estimator on and off where the profile turns it on,
and the stability limits over the noise level and the plant mismatch level (definitions in
auv_eval/config/sweeps/: fair_comparison, robust_noise_limits, robust_mismatch_limits).

Run: .venv/bin/python scripts/make_robustness_report.py [--seeds N] [--duration S] [--noise-levels a,b]
       [--jobs N] [--scheduler processes|local|ADDRESS] [--sweeps DIR] [--reuse] [--out docs]
Without --seeds / --duration the definitions' own values apply (32 seeds, the scenarios' 125 s).
Every sweep's outputs (sweep.json, .csv, .md) stay in --sweeps (default build/robustness_sweeps);
--reuse reads a sweep.json found there instead of running the sweep again. A definition that cannot
run on this checkout (e.g. a `plant:` field before that section exists) is reported as not run.
The readings are computed from the numbers (ranks, ratios, paired differences), never written by hand.
"""
from __future__ import annotations

import argparse
import json
import math
import shlex
import sys
import time
from pathlib import Path
from typing import Any, Callable

from auv_eval.sweeps.cli_arguments import level_list
from auv_eval.experiment.scenario import Overrides, resolve_scenario
from auv_eval.sweeps.definition import SweepSpec, load_sweep_definition, load_sweep_suite
from auv_eval.sweeps.runner import run_sweep
from auv_eval.sweeps.sweep_plots import COLORS, _pyplot, stability_overview
from auv_eval.sweeps.sweep_report import definitions, sweep_document
from auv_msgs_py.config_loading import ConfigError

SUITE = "fair_comparison"
LIMITS = {"robust_noise_limits": "noise level k", "robust_mismatch_limits": "plant mismatch level"}
ADAPTIVE = ("mrac", "mrafc")
Doc = dict[str, Any]
#: One fair_comparison scenario: (name, adaptation-on doc, adaptation-off doc, estimator-off doc or None);
#: a str in place of a doc says why that sweep did not run.
Fair = tuple[str, "Doc | str", "Doc | str", "Doc | str | None"]


# ------------------------------------------------------------------------------------ running
def run_or_read(label: str, spec: SweepSpec, where: Path, args: argparse.Namespace) -> Doc | str:
    """The sweep.json document of ``spec`` (run into ``where``, or read there with --reuse); the
    error line when it cannot run here."""
    if args.reuse and (where / "sweep.json").is_file():
        return json.loads((where / "sweep.json").read_text())
    started = time.perf_counter()
    try:
        outcome = run_sweep(spec, where, jobs=args.jobs, progress=False, plots=False, scheduler=args.scheduler)
    except ConfigError as exc:
        print(f"not run: {label}, adaptation {spec.adaptation}: {exc}", file=sys.stderr)
        return f"{label}: {exc}"
    print(f"{where}: {outcome.timing['runs']} runs in {time.perf_counter() - started:.1f} s", file=sys.stderr)
    return sweep_document(outcome)


def uses_estimator(spec: SweepSpec) -> bool:
    """True when the profile turns the state estimator on for this scenario (its noise reaches the feedback)."""
    return resolve_scenario(spec.scenario, spec.profile, Overrides(duration=spec.duration), warn=lambda _: None
                            ).estimator.enabled


def run_all(args: argparse.Namespace) -> tuple[list[Fair], dict[str, tuple[Doc | str, Doc | str]]]:
    """([(scenario, adaptation-on doc, adaptation-off doc, estimator-off doc or None)],
    {limit definition: (on doc, off doc)})."""
    over = {"seeds": args.seeds, "duration": args.duration}
    root = Path(args.sweeps)
    fair = []
    for spec in load_sweep_suite(SUITE, **over):
        label = f"{SUITE} {spec.scenario}"
        off = load_sweep_suite(SUITE, **over, scenario=spec.scenario, adaptation="off", controllers=list(ADAPTIVE))[0]
        raw = load_sweep_suite(SUITE, **over, scenario=spec.scenario, estimator="off")[0]
        fair.append((spec.scenario, run_or_read(label, spec, root / "fair" / "on" / spec.scenario, args),
                     run_or_read(label, off, root / "fair" / "off" / spec.scenario, args),
                     run_or_read(label, raw, root / "fair" / "estimator_off" / spec.scenario, args)
                     if uses_estimator(spec) else None))
    limits = {}
    for name in LIMITS:
        levels = {"noise_levels": args.noise_levels} if name == "robust_noise_limits" else {}
        on = load_sweep_definition(name, **over, **levels)
        off = load_sweep_definition(name, **over, **levels, adaptation="off", controllers=list(ADAPTIVE))
        limits[name] = (run_or_read(name, on, root / name / "on", args), run_or_read(name, off, root / name / "off", args))
    return fair, limits


# ------------------------------------------------------------------------------------ numbers
def cell(doc: Doc, law: str, **level: Any) -> dict[str, Any] | None:
    for c in doc["cells"]:
        if c["controller"] == law and all(c.get(k) == v for k, v in level.items()):
            return c
    return None


def pos(c: dict[str, Any], key: str = "median") -> float | None:
    return c["metrics"]["position_rms"][key]


def fmt(v: float | None, digits: int = 3) -> str:
    return "-" if v is None else f"{v:.{digits}g}"


def pm(c: dict[str, Any]) -> str:
    s = c["metrics"]["position_rms"]
    return fmt(s["mean"]) if s["n"] <= 1 else f"{fmt(s['mean'])} ± {fmt(s['std'], 2)}"


def sat_pct(c: dict[str, Any]) -> str:
    """The cell's mean share of samples with a thruster at its limit, in %."""
    sat = c["metrics"]["saturation_fraction"]["mean"]
    return "-" if sat is None else f"{100 * sat:.1f}"


def paired_change(on: Doc, off: Doc, law: str) -> tuple[float, float, int] | None:
    """(mean of off - on over the seeds both ran, its standard error, n) of the position RMS."""
    def by_seed(doc: Doc) -> dict[int, float]:
        from auv_eval.sweeps.statistics import position_rms

        return {r["seed"]: position_rms(r["metrics"]) for r in doc["runs"] if r["controller"] == law}
    a, b = by_seed(on), by_seed(off)
    d = [b[s] - a[s] for s in a if s in b and a[s] is not None and b[s] is not None]
    if not d:
        return None
    mean = sum(d) / len(d)
    se = math.sqrt(sum((x - mean) ** 2 for x in d) / (len(d) - 1) / len(d)) if len(d) > 1 else 0.0
    return mean, se, len(d)


def reading_row(scenario: str, law: str, doc: Doc, ideal: Doc | None) -> str:
    """Rank by median position RMS among the laws of this scenario, ratio to the best and to the law's
    own paper_ideal, lost runs."""
    meds = {c["controller"]: pos(c) for c in doc["cells"] if pos(c) is not None}
    c = cell(doc, law)
    mine = pos(c)
    if mine is None or not meds:
        return "no finite run"
    best_law = min(meds, key=meds.get)
    rank = sorted(meds.values()).index(mine)
    words = ["best" if rank == 0 else f"{('2nd', '3rd')[min(rank, 2) - 1]}, {mine / meds[best_law]:.3g}x the best "
             f"({best_law.upper()})"]
    if ideal is not None and scenario != "paper_ideal" and cell(ideal, law) and pos(cell(ideal, law)):
        words.append(f"{mine / pos(cell(ideal, law)):.2g}x its own paper_ideal")
    if c["n_lost"]:
        words.append(f"lost in {c['n_lost']} of {c['n_runs']} runs")
    return "; ".join(words)


def reading_paired(change: tuple[float, float, int] | None, on: float, what: str = "adaptation") -> str:
    """Helps / hurts / no difference of ``what``, from the paired change of the position RMS (off - on)
    over the seeds: measurable when beyond 2 standard errors and at least 1 % (one deterministic run: 1 %)."""
    if change is None or not on:
        return "no paired runs"
    mean, se, n = change
    pct = 100.0 * -mean / (on + mean)  # error with it vs without, %
    basis = "one deterministic run" if n == 1 else f"paired over {n} seeds"
    if abs(pct) < 1.0 or (n > 1 and abs(mean) <= 2.0 * se):
        return f"no measurable difference ({pct:+.2f} % with the {what}, {basis})"
    sig = "" if n == 1 else f", {abs(mean) / se if se else math.inf:.1f} standard errors"
    return f"the {what} {'helps' if pct < 0 else 'hurts'}: {pct:+.2g} % with it ({basis}{sig})"


def reading_limit(lim: dict[str, Any], doc: Doc, axis: str) -> str:
    cells = sorted((c for c in doc["cells"] if c["controller"] == lim["controller"]), key=lambda c: c[axis])
    first, last = cells[0], cells[-1]
    grow = f"median position RMS {fmt(pos(first))} m at {first[axis]:g} -> {fmt(pos(last))} m at {last[axis]:g}"
    if lim["limit"] is None:
        return f"never lost up to {last[axis]:g}; {grow}"
    return f"lost above {lim['below']:g}" + ("" if lim["monotone"] else " (not monotone)") + f"; {grow}" \
        if lim["below"] is not None else f"lost from the lowest level; {grow}"


# ------------------------------------------------------------------------------------ report
def not_run(docs: list[Doc | str]) -> list[str]:
    return sorted({d for d in docs if isinstance(d, str)})


def scenario_table(fair: list[Fair]) -> list[str]:
    ideal = next((on for s, on, *_ in fair if s == "paper_ideal" and not isinstance(on, str)), None)
    lines = ["| scenario | law | n | lost | position RMS (m), mean ± std | median | median RMS x / y / z (m) | "
             "sat % | reading |", "|---|---|---|---|---|---|---|---|---|"]
    for scenario, on, *_ in fair:
        if isinstance(on, str):
            continue
        for law in on["sweep"]["controllers"]:
            c = cell(on, law)
            m = c["metrics"]
            axes = " / ".join(fmt(m[f"rms.{a}"]["median"]) for a in "xyz")
            lines.append(f"| {scenario} | {law.upper()} | {c['n_runs']}{' (seed-indep.)' if c['seed_independent'] else ''}"
                         f" | {c['n_lost']} | {pm(c)} | {fmt(pos(c))} | {axes} | {sat_pct(c)}"
                         f" | {reading_row(scenario, law, on, ideal)} |")
    return lines


def adaptation_table(fair: list[Fair]) -> list[str]:
    lines = ["| scenario | law | adaptation on: mean ± std (m) | off: mean ± std (m) | reading |", "|---|---|---|---|---|"]
    for scenario, on, off, _ in fair:
        if isinstance(on, str) or isinstance(off, str):
            continue
        for law in ADAPTIVE:
            a, b = cell(on, law), cell(off, law)
            lines.append(f"| {scenario} | {law.upper()} | {pm(a)} | {pm(b)} | "
                         f"{reading_paired(paired_change(on, off, law), pos(a, 'mean'))} |")
    return lines


def estimator_table(fair: list[Fair]) -> list[str]:
    """Each law with the estimator on (the profile's choice) and off (the noisy measurement fed back), paired."""
    lines = ["| scenario | law | estimator on: mean ± std (m) | sat % | off: mean ± std (m) | sat % | reading |",
             "|---|---|---|---|---|---|---|"]
    for scenario, on, _, raw in fair:
        if raw is None or isinstance(on, str) or isinstance(raw, str):
            continue
        for law in raw["sweep"]["controllers"]:
            a, b = cell(on, law), cell(raw, law)
            lines.append(f"| {scenario} | {law.upper()} | {pm(a)} | {sat_pct(a)} | {pm(b)} | {sat_pct(b)} | "
                         f"{reading_paired(paired_change(on, raw, law), pos(a, 'mean'), 'estimator')} |")
    return lines


def limits_table(limits: dict[str, tuple[Doc | str, Doc | str]]) -> list[str]:
    lines = ["| sweep | law | adaptation | stability limit | lost fraction per level | reading |",
             "|---|---|---|---|---|---|"]
    for name, pair in limits.items():
        for label, doc in zip(("on", "off"), pair):
            if isinstance(doc, str):
                continue
            for lim in doc["stability_limits"]:
                fr = ", ".join(f"{lv:g}: {100 * f:.0f} %" for lv, f in zip(lim["levels"], lim["lost_fractions"]))
                lines.append(f"| {name} | {lim['controller'].upper()} | {label} | {lim['text']} | {fr} | "
                             f"{reading_limit(lim, doc, lim['axis'])} |")
    return lines


def bar_figure(path: Path, groups: list[str], series: list[tuple[str, str, Callable[[str], dict[str, Any] | None]]],
               title: str) -> Path:
    """Median position RMS per group (bars) with the min-max range (whiskers), one bar per series."""
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(max(6.0, 1.3 * len(groups) + 2) + 1.6, 3.8))
    width = 0.8 / max(1, len(series))
    for j, (label, color, get) in enumerate(series):
        xs, med, lo, hi = [], [], [], []
        for i, g in enumerate(groups):
            c = get(g)
            if c is None or pos(c) is None:
                continue
            s = c["metrics"]["position_rms"]
            xs.append(i + (j - (len(series) - 1) / 2) * width)
            med.append(s["median"])
            lo.append(s["median"] - s["min"])
            hi.append(s["max"] - s["median"])
        ax.bar(xs, med, width * 0.95, color=color, label=label, yerr=[lo, hi], capsize=2,
               alpha=0.55 if "off" in label else 0.9)
    ax.set_yscale("log")
    ax.set_xticks(range(len(groups)), groups, rotation=20, fontsize=8, ha="right")
    ax.set_ylabel("position RMS (m): median, min-max")
    ax.set_title(title, fontsize=9)
    ax.grid(True, axis="y", which="both", alpha=0.3)
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))  # beside the axes: no bar hidden
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def figures(fair: list[Fair], limits: dict[str, tuple[Doc | str, Doc | str]], folder: Path) -> list[Path]:
    """scenarios.png, adaptation.png, estimator.png, then one stability overview per limit definition."""
    folder.mkdir(parents=True, exist_ok=True)
    ran = [(s, on, off) for s, on, off, _ in fair if not isinstance(on, str) and not isinstance(off, str)]
    names = [s for s, _, _ in ran]
    on_of = {s: on for s, on, _ in ran}
    off_of = {s: off for s, _, off in ran}
    raw_of = {s: raw for s, on, _, raw in fair if isinstance(raw, dict) and isinstance(on, dict)}
    laws = ran[0][1]["sweep"]["controllers"] if ran else []
    out = [bar_figure(folder / "scenarios.png", names,
                      [(law.upper(), COLORS[law], lambda s, law=law: cell(on_of[s], law)) for law in laws],
                      "Every law on every scenario (default profile), same seeds")]
    series = []
    for law in ADAPTIVE:
        series += [(f"{law.upper()} on", COLORS[law], lambda s, law=law: cell(on_of[s], law)),
                   (f"{law.upper()} off", "tab:gray" if law == "mrac" else "tab:olive",
                    lambda s, law=law: cell(off_of[s], law))]
    out.append(bar_figure(folder / "adaptation.png", names, series, "Adaptation on vs off (the same seeds)"))
    series = []
    for law in laws:
        series += [(f"{law.upper()} estimator", COLORS[law], lambda s, law=law: cell(on_of[s], law)),
                   (f"{law.upper()} raw (off)", COLORS[law], lambda s, law=law: cell(raw_of[s], law))]
    out.append(bar_figure(folder / "estimator.png", [s for s in names if s in raw_of], series,
                          "State estimator on vs off (the same seeds): what the controllers are fed"))
    for name, (on, off) in limits.items():
        docs = [(f"{name}: adaptation on", on), (f"{name}: MRAC, MRAFC adaptation off", off)]
        docs = [(t, d) for t, d in docs if not isinstance(d, str)]
        if docs:
            out.append(stability_overview(docs, folder / f"{name}.png"))
    return out


def markdown(args: argparse.Namespace, fair: list[Fair], limits: dict[str, tuple[Doc | str, Doc | str]],
             images: list[Path], out: Path) -> str:
    docs = [d for _, *three in fair for d in three if d is not None] + [d for pair in limits.values() for d in pair]
    ran = [d for d in docs if not isinstance(d, str)]
    wall = sum(d["timing"]["wall_s"] for d in ran)  # the sweeps' own, also when --reuse read them
    spec = ran[0]["sweep"] if ran else {}
    defs = definitions(spec.get("lost_position_rms", 1.0))
    duration = f"{spec['duration']:g} s" if spec.get("duration") else "the scenarios' own (125 s)"
    lines = ["# Robustness: the three laws compared over seeds (issue 12, item 4)", "",
             "Generated by `scripts/make_robustness_report.py` (do not edit by hand; the readings are computed from",
             "the numbers):", "", "```", "python scripts/make_robustness_report.py "
             + " ".join(shlex.quote(a) for a in sys.argv[1:] if a != "--reuse"),
             "```", "",
             *(["(This page was redrawn from that run's saved sweep.json files with `--reuse`.)", ""] if args.reuse
               else []),
             f"Profile `{spec.get('profile')}` (the tracking laws). Seeds per scenario: {len(spec.get('seeds', []))}; "
             f"duration: {duration}. "
             f"{sum(len(d['runs']) for d in ran)} "
             f"runs in {wall:.0f} s of sweep wall time ({ran[0]['timing']['scheduler'] if ran else args.scheduler}, "
             f"jobs {ran[0]['timing']['jobs'] if ran else args.jobs}). Definitions: "
             f"`auv_eval/config/sweeps/{SUITE}.yaml` and {', '.join(f'`{n}.yaml`' for n in LIMITS)}; every sweep's "
             f"outputs: `{args.sweeps}/`. The scenarios are the `scenarios:` list of `{SUITE}.yaml`: a scenario "
             "joins the comparison with one line there.", "",
             f"- **position RMS**: {defs['position_rms']}; median and mean ± std over the seeds.",
             f"- **lost**: {defs['lost']}. **Stability limit**: {defs['stability_limit']}.",
             f"- **adaptation off**: {defs['adaptation']}.",
             f"- **estimator off**: {defs['estimator']}.",
             f"- **seed-independent**: {defs['seed_independent']}.", ""]
    if args.seeds or args.duration or args.noise_levels:
        lines += ["**A reduced run** (the definitions ask for 32 seeds, the scenarios' 125 s and 9 noise levels): "
                  "the start-up transient weighs more in a short run, so the numbers are indicative only; run the "
                  "script without --seeds / --duration / --noise-levels for the report.", ""]
    skipped = not_run(docs)
    if skipped:
        lines += ["Not run on this checkout:", ""] + [f"- {s}" for s in skipped] + [""]
    rel = lambda p: p.relative_to(out).as_posix()  # noqa: E731
    lines += ["## Every law on every scenario", "", *scenario_table(fair), "", f"![scenarios]({rel(images[0])})", "",
              "## Adaptation on vs off (MRAC, MRAFC)", "",
              "The same seeds with the adaptation switched off; the change is paired seed by seed.", "",
              *adaptation_table(fair), "", f"![adaptation]({rel(images[1])})", "",
              "## State estimator on vs off", "",
              "Where the profile turns the estimator on (the scenario's noise reaches the feedback), the same seeds "
              "with it off: the controllers then get the noisy measured odometry itself, as in the paper. The change "
              "is paired seed by seed; *sat %* is the share of samples with a thruster at its limit.", "",
              *estimator_table(fair), "", f"![estimator]({rel(images[2])})", "",
              "## Stability limits: noise level and plant mismatch level", "",
              *limits_table(limits), ""]
    lines += [f"![{p.stem}]({rel(p)})" for p in images[3:]] + [""]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=Path("docs"), help="folder of robustness.md (figures in robustness/)")
    parser.add_argument("--sweeps", type=Path, default=Path("build/robustness_sweeps"), help="the sweeps' outputs")
    parser.add_argument("--seeds", type=int, default=None, help="seeds per scenario (default: the definitions', 32)")
    parser.add_argument("--duration", type=float, default=None, help="simulated s per run (default: the scenarios')")
    parser.add_argument("--noise-levels", type=level_list, default=None,
                        help="levels of robust_noise_limits (default: the definition's), e.g. 0.15,1,3 for a quick look")
    parser.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    parser.add_argument("--scheduler", default="processes", help="processes, local (dask) or a dask address")
    parser.add_argument("--reuse", action="store_true", help="read a sweep.json already in --sweeps instead of running")
    args = parser.parse_args()
    fair, limits = run_all(args)
    images = figures(fair, limits, args.out / "robustness")
    text = markdown(args, fair, limits, images, args.out)
    (args.out / "robustness.md").write_text(text, encoding="utf-8")
    print(args.out / "robustness.md")
    return 0


if __name__ == "__main__":
    sys.exit(main())
