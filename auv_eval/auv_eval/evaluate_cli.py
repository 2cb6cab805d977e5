"""``auv-evaluate``: offline evaluation of recorded runs (ours or a real vehicle's), no ROS installation needed.

  auv-evaluate BAG_OR_DIR... --out REPORT [--compare] [--topics ROLE=TOPIC ...] [--convention NED|ENU]
               [--no-figures] [--namespace /auv] [--thrust-limit N[,N...]] [--settling-band 0.02]
               [--divergence-threshold 25] [--skip-bad] [--quiet]

Reads rosbag2 bags (MCAP or sqlite3; a directory, a bare storage file, or a tree of runs such as
``OUT/<scenario>/<controller>/bag``) with rosbags, aligns every topic on header.stamp, and writes
REPORT/tables.md (the paper's Table I-III layout), tables.csv, metrics.json and figures/*.png.
Roles for --topics: state, reference, measured, thrusts, disturbance, memberships, reference_model
(``role=none`` turns an optional one off). Bad input: one line on stderr, exit status 2.
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any, Sequence

EXIT_OK = 0
EXIT_INTERNAL = 1
EXIT_BAD_INPUT = 2
PROG = "auv-evaluate"
#: Progress lines appear when the bags hold at least this many bytes (a 125 s suite bag: ~120 MB) or runs.
PROGRESS_MIN_BYTES = 40_000_000
PROGRESS_MIN_RUNS = 4


class _Parser(argparse.ArgumentParser):
    """Usage errors as one line on stderr with exit status 2."""

    def error(self, message: str) -> None:  # type: ignore[override]
        print(f"{PROG}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _convention_arg(text: str) -> str:
    return "auto" if text.lower() == "auto" else text.upper()


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog=PROG, description="Offline evaluation of recorded runs (ours or a real vehicle's), no ROS "
                                       "installation needed: RMS tables in the paper's layout, CSV, metrics.json, figures.",
                epilog="Angle errors are wrapped to (-pi, pi] before RMS (the paper did not wrap). Give the paths "
                       "before --topics (it takes several values).")
    p.add_argument("paths", nargs="+", metavar="BAG_OR_DIR", help="bag directories, .mcap/.db3 files or trees of runs")
    p.add_argument("--out", required=True, type=Path, metavar="REPORT", help="report directory (created)")
    p.add_argument("--compare", action="store_true", help="put the paper's published RMS (Tables I-III) side by side")
    p.add_argument("--topics", nargs="+", action="extend", default=[], metavar="ROLE=TOPIC",
                   help="topic of a role (state, reference, measured, thrusts, disturbance, memberships, "
                        "reference_model); ROLE=none turns an optional role off")
    p.add_argument("--convention", choices=("NED", "ENU", "auto"), default="auto", type=_convention_arg,
                   help="frame convention of the bag's poses and wrenches; default auto: from the frame ids "
                        "(suffix _ned/_frd = NED, else ENU, REP-103)")
    p.add_argument("--no-figures", action="store_true", help="tables and metrics only")
    p.add_argument("--namespace", "--prefix", dest="prefix", default="/auv",
                   help="namespace the run's nodes ran in: its bag's topic names (default: /auv)")
    p.add_argument("--thrust-limit", default=None, metavar="N[,N...]",
                   help="thruster force limit(s) in N for the saturation fraction (default: the scenario file's)")
    p.add_argument("--settling-band", type=float, default=0.02,
                   help="settling band as a fraction of the step height (default 0.02 = 2 %%)")
    p.add_argument("--divergence-threshold", type=float, default=25.0,
                   help="position error (m) above which a run counts as diverged (default 25)")
    p.add_argument("--skip-bad", action="store_true", help="skip unreadable runs (reported) instead of stopping")
    p.add_argument("--quiet", action="store_true", help="no progress lines and no warnings on stderr")
    return p


def _bag_bytes(bag: Path) -> int:
    try:
        files = [bag] if bag.is_file() else [p for p in bag.iterdir() if p.is_file()]
        return sum(p.stat().st_size for p in files)
    except OSError:
        return 0


def _err(message: str) -> None:
    print(f"{PROG}: error: {' '.join(message.split())}", file=sys.stderr, flush=True)


def _warn(message: str, quiet: bool) -> None:
    if not quiet:
        print(f"{PROG}: warning: {' '.join(message.split())}", file=sys.stderr, flush=True)


def _thrust_limits(text: str | None) -> tuple[float, ...] | None:
    from .bags.input_errors import EvaluationInputError

    if text is None:
        return None
    try:
        vals = tuple(float(v) for v in text.split(",") if v.strip())
    except ValueError:
        raise EvaluationInputError(None, f"--thrust-limit expects numbers in N, got {text!r}") from None
    if not vals or any(not v > 0 for v in vals):
        raise EvaluationInputError(None, f"--thrust-limit values must be > 0 N, got {text!r}")
    return vals


def run(argv: Sequence[str] | None = None) -> int:
    """The command; returns the exit status (EvaluationInputError and OSError become one stderr line)."""
    args = build_parser().parse_args(argv)
    convention = args.convention
    if not 0.0 < args.settling_band < 1.0:
        _err(f"--settling-band must be in (0, 1), got {args.settling_band}")
        return EXIT_BAD_INPUT
    if not args.divergence_threshold > 0.0:
        _err(f"--divergence-threshold must be > 0 m, got {args.divergence_threshold}")
        return EXIT_BAD_INPUT

    from auv_eval.experiment.progress import ProgressPrinter

    from .bags.input_errors import EvaluationInputError
    from .evaluation.run_discovery import discover_runs
    from .evaluation.run_evaluation import evaluate_run
    from .evaluation.run_loading import LoadOptions, load_run
    from .evaluation.topic_selection import parse_topic_overrides, topic_selection

    started = time.perf_counter()
    try:
        selection = topic_selection(parse_topic_overrides(args.topics), args.prefix)
        limits = _thrust_limits(args.thrust_limit)
        sources = discover_runs(args.paths)
        out = Path(args.out)
        if out.exists() and not out.is_dir():
            raise EvaluationInputError(out, "--out exists and is not a directory")
    except EvaluationInputError as exc:
        _err(str(exc))
        return EXIT_BAD_INPUT
    except ValueError as exc:  # e.g. an invalid --prefix
        _err(str(exc))
        return EXIT_BAD_INPUT

    if args.compare:
        from .evaluation.published_tables import published_tables

        try:
            published_tables()
        except (FileNotFoundError, ValueError, KeyError) as exc:
            _err(f"--compare: {exc}")
            return EXIT_INTERNAL
    options = LoadOptions(selection=selection, convention=convention, thrust_limits=limits)
    show = not args.quiet
    verbose = show and (len(sources) >= PROGRESS_MIN_RUNS or sum(_bag_bytes(s.bag) for s in sources) >= PROGRESS_MIN_BYTES)
    entries: list[dict[str, Any]] = []
    runs = []
    bad: list[str] = []
    for i, src in enumerate(sources):
        name = f"{src.scenario}/{src.label}"
        if verbose:
            print(f"{PROG}: [{i + 1}/{len(sources)}] {name}: {src.bag}", file=sys.stderr, flush=True)
        try:
            progress = ProgressPrinter(f"{PROG}: {name} reading messages", interval=2.0) if verbose else None
            data = load_run(src, options, progress)
            entry = evaluate_run(data, args.settling_band, args.divergence_threshold)
        except EvaluationInputError as exc:
            if not args.skip_bad:
                _err(str(exc))
                return EXIT_BAD_INPUT
            bad.append(str(exc))
            _warn(f"skipped: {exc}", args.quiet)
            continue
        for w in data.provenance.warnings:
            _warn(f"{name}: {w}", args.quiet)
        if data.provenance.skipped and verbose:
            for s in data.provenance.skipped:
                print(f"{PROG}: {name}: skipped {s}", file=sys.stderr, flush=True)
        runs.append(data)
        entries.append(entry)
    if not entries:
        _err("no run could be evaluated: " + "; ".join(bad))
        return EXIT_BAD_INPUT

    from .evaluation.report_writing import write_report

    def on_scenario(scenario: str, k: int, n: int) -> None:
        if verbose:
            print(f"{PROG}: figures {k}/{n}: {scenario}", file=sys.stderr, flush=True)

    notes = [f"skipped unreadable run: {b}" for b in bad]
    opts = {"convention": convention, "topics": dict(selection.candidates), "prefix": args.prefix,
            "settling_band": args.settling_band, "divergence_threshold_m": args.divergence_threshold,
            "thrust_limit": list(limits) if limits else None, "compare": args.compare, "figures": not args.no_figures}
    try:
        written = write_report(out, entries, runs, compare=args.compare, figures=not args.no_figures, notes=notes,
                               options=opts, on_scenario=on_scenario)
    except OSError as exc:
        _err(f"{exc.filename or out}: cannot write the report ({exc.strerror or exc})")
        return EXIT_BAD_INPUT
    if show:
        n_fig = sum(len(f) for f in written["figures"].values())
        print(f"{PROG}: {len(entries)} run(s), {len({e['scenario'] for e in entries})} scenario(s) -> {out} "
              f"(tables.md, tables.csv, metrics.json, {n_fig} figures) in {time.perf_counter() - started:.1f} s",
              file=sys.stderr, flush=True)
    return EXIT_OK


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point: no traceback reaches the user (set AUV_EVALUATE_DEBUG=1 to see one)."""
    try:
        code = run(argv)
    except KeyboardInterrupt:
        _err("interrupted")
        code = 130
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else EXIT_BAD_INPUT
    except Exception as exc:  # noqa: BLE001 - the promise is one line, never a traceback
        if os.environ.get("AUV_EVALUATE_DEBUG"):
            raise
        _err(f"internal error: {type(exc).__name__}: {exc} (set AUV_EVALUATE_DEBUG=1 for the traceback)")
        code = EXIT_INTERNAL
    return code


if __name__ == "__main__":
    sys.exit(main())
