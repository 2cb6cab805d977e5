"""``auv-experiment``: run scenarios in process (deterministic), resolve scenario files for the nodes, list scenarios.

  auv-experiment run --scenario NAME|FILE.yaml --controller lqr|mrac|mrafc|all --profile paper|default
                     --out DIR [--seed N] [--duration S] [--no-bag] [--odometry-round-trip]
                     [--live [PORT]] [--live-rate R]   (Foxglove live view: docs/foxglove.md)
  auv-experiment resolve --scenario NAME|FILE.yaml --profile paper|default [--controller C] [--seed N]
                     [--duration S] --out FILE [--facts FILE] [--graph-params FILE [--namespace NS]]
                     (--facts / --graph-params: what scripts/launch_suite.sh needs, experiment/node_graph.py)
  auv-experiment sweep --scenario NAME|FILE --controller lqr|mrac|mrafc|all --profile paper|default --out DIR
                     [--seeds N | --seed-list a,b] [--disturbance-amplitudes a,b] [--noise-levels k1,k2]
                     [--duration S] [--jobs N] [--definition NAME|FILE] [--scheduler processes|local|ADDRESS]
                     (auv_eval.sweeps.runner; ADDRESS: a dask scheduler, e.g. tcp://host:8786)
  auv-experiment list

Configuration errors (unknown scenario, bad field) print one line on stderr and exit with status 2.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Sequence

from auv_control.certificate import CertificateError
from auv_control.controller_factory import CONTROLLER_NAMES
from auv_msgs_py.config_loading import ConfigError

from ..live_view import LiveViewUnavailable, require_foxglove
from .scenario import PROFILES

EXIT_CONFIG_ERROR = 2
EXIT_RUN_ERROR = 1
CONTROLLER_CHOICES = (*CONTROLLER_NAMES, "all")
#: ``none``: no overlay, the file as written (a resolved file runs exactly as resolved).
PROFILE_CHOICES = (*PROFILES, "none")


class _Parser(argparse.ArgumentParser):
    """argparse whose usage errors are one line on stderr and exit status 2 (like ConfigError)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_CONFIG_ERROR)


def _scenario_arguments(p: argparse.ArgumentParser, controller_choices: Sequence[str]) -> None:
    p.add_argument("--scenario", required=True, help="scenario name (see `list`) or path to a YAML file")
    p.add_argument("--profile", choices=PROFILE_CHOICES, default="default",
                   help="overlay: paper (authors' numerics, reproduction), default (ours) or none (the file as "
                        "written); default: %(default)s")
    p.add_argument("--controller", choices=controller_choices, default=None,
                   help="controller to run (default: the scenario's controller.name)")
    p.add_argument("--seed", type=int, default=None, help="override simulation.seed (noise draws)")
    p.add_argument("--duration", type=float, default=None, help="override simulation.duration (s)")


def _profile(args: argparse.Namespace) -> str | None:
    return None if args.profile == "none" else args.profile


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="auv-experiment", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="run a scenario in process; writes DIR/scenario.yaml and DIR/<controller>/")
    _scenario_arguments(run, CONTROLLER_CHOICES)
    run.add_argument("--out", required=True, type=Path, help="output directory")
    run.add_argument("--no-bag", action="store_true", help="skip the bag (metrics.json only)")
    run.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    run.add_argument("--odometry-round-trip", action="store_true",
                     help="feed the controller the states as the nodes decode them from nav_msgs/Odometry: "
                          "the bag then equals the DDS lockstep bag bit for bit")
    run.add_argument("--live", nargs="?", type=int, const=8765, default=None, metavar="PORT",
                     help="stream the run to the Foxglove app over a WebSocket on 127.0.0.1:PORT (default 8765; "
                          "needs the optional foxglove-sdk package)")
    run.add_argument("--live-rate", type=float, default=1.0, metavar="R",
                     help="live view pacing: simulated s per wall s (default 1.0, real time; 0: as fast as possible)")
    res = sub.add_parser("resolve", help="write the resolved scenario file (what the nodes read)")
    _scenario_arguments(res, CONTROLLER_CHOICES[:-1])
    res.add_argument("--out", required=True, type=Path, help="resolved scenario file to write")
    res.add_argument("--facts", type=Path, default=None,
                     help="also write the line 'SAMPLES EVERY_STEP ESTIMATOR' of the resolved file here, and a second "
                          "line with the executables suite_container runs (scripts/launch_suite.sh: saves a "
                          "Python start-up per run)")
    res.add_argument("--graph-params", type=Path, default=None, metavar="FILE",
                     help="also write the composed graph's per-node parameter file (launch_suite.sh --compose)")
    res.add_argument("--namespace", default="/auv", help="the nodes' namespace, for --graph-params (default /auv)")
    sub.add_parser("list", help="list the shipped scenarios")
    from ..sweeps.cli_arguments import add_sweep_arguments

    add_sweep_arguments(sub.add_parser("sweep", help="statistics over seeds on a grid of disturbance / noise levels"),
                        CONTROLLER_CHOICES, PROFILE_CHOICES)
    return parser


def _overrides(args: argparse.Namespace, controller: str | None):  # -> Overrides
    from .scenario import Overrides

    return Overrides(seed=args.seed, duration=args.duration, controller=controller)


def _cmd_list() -> int:
    from .scenario import list_scenarios, load_scenario_source

    for name in list_scenarios():
        desc = load_scenario_source(name)[0].get("description", "")
        print(f"{name:24s} {desc}")
    return 0


def _cmd_resolve(args: argparse.Namespace) -> int:
    from .node_graph import facts_text, graph_facts, write_composed_parameters
    from .scenario import resolve_scenario, write_resolved

    sc = resolve_scenario(args.scenario, _profile(args), _overrides(args, args.controller))
    write_resolved(sc, args.out)
    if args.facts is not None or args.graph_params is not None:
        facts = graph_facts(args.out)  # read back as the nodes will read it
        if args.facts is not None:
            args.facts.write_text(facts_text(facts))
        if args.graph_params is not None:
            write_composed_parameters(args.graph_params, args.namespace, sc.controller.name, facts)
    print(str(args.out))
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from .runner import run_experiment, stderr_progress
    from .scenario import resolve_scenario

    single = None if args.controller in (None, "all") else args.controller
    sc = resolve_scenario(args.scenario, _profile(args), _overrides(args, single))
    controllers = list(CONTROLLER_NAMES) if args.controller == "all" else [sc.controller.name]
    live = None
    if args.live is not None:
        require_foxglove()
        if not args.live_rate >= 0.0:
            raise ConfigError("--live-rate", f"must be >= 0 (0: as fast as possible), got {args.live_rate!r}")
        live = (args.live, args.live_rate)
    runs = run_experiment(sc, controllers, args.out, write_bag=not args.no_bag,
                          progress=None if args.quiet else stderr_progress,
                          odometry_round_trip=args.odometry_round_trip, live=live)
    summary = {r.controller: {"rms": r.metrics["rms"], "diverged": r.metrics["diverged"],
                              "saturation_fraction": r.metrics["saturation_fraction"],
                              "dir": str(r.out_dir)} for r in runs}
    print(json.dumps({"scenario": sc.name, "profile": args.profile, "out": str(args.out), "runs": summary}, indent=2))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``auv-experiment``; returns the exit status (2 for configuration errors)."""
    args = build_parser().parse_args(argv)
    try:
        if args.command == "list":
            return _cmd_list()
        if args.command == "resolve":
            return _cmd_resolve(args)
        if args.command == "sweep":
            from ..sweeps.runner import command_sweep

            return command_sweep(args)
        return _cmd_run(args)
    except ConfigError as exc:
        print(f"auv-experiment: error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    except (FileExistsError, PermissionError, IsADirectoryError, NotADirectoryError) as exc:
        print(f"auv-experiment: error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    except LiveViewUnavailable as exc:
        print(f"auv-experiment: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    except CertificateError as exc:  # the LMI gains failed their numpy check: refuse to run on them
        print(f"auv-experiment: error: MRAFC gains rejected: {exc}", file=sys.stderr)
        return EXIT_RUN_ERROR


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
