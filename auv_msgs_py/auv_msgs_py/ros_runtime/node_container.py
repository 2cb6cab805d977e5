"""suite_container: several of the suite's nodes in one process (ROS 2 composition for these rclpy nodes).

  suite_container EXECUTABLE [EXECUTABLE ...] --ros-args [-p name:=value ...] [--params-file FILE]
                  [-r __ns:=/NAME]

Each EXECUTABLE is the console script of a node (``simulator_node``, ``noise_node``,
``disturbance_node``, ``estimator_node``, ``reference_node``, ``controller_node``); its module names
the object that builds the node as ``COMPOSABLE_NODE``. The nodes keep their names, parameters, topics and
lockstep protocol; they share one context (one DDS participant) and one executor, so a message
between two of them is delivered by Fast DDS inside the process, and a /clock step wakes one
process instead of several. ``-p`` values apply to every node (each must declare them); a value for
one node goes in a parameter file under its full name (``/auv/simulator: {ros__parameters: ...}``).

Why: a lockstep step is a chain of small messages between Python processes, and every process the
chain crosses costs DDS wake-ups and context switches; composition is what rclcpp suites (Nav2's
bringup) do for the same reason. Measured on paper_ideal/MRAFC, paper profile, 25 s simulated, one
graph alone on 2 cores: 582 steps/s with one process per node, 618 with the simulator, injectors
and guidance composed, 1 418 with the controller composed too (the recorder apart, as launch_suite.sh
--compose runs it); the bags equal bit for bit.

The container stops when a node stops with a non-zero code (the process exits with that code) or
when every node has stopped (exit 0); SIGINT / SIGTERM stop it as they stop one node
(node_main.run_nodes).
"""
from __future__ import annotations

import sys
from importlib import import_module
from importlib.metadata import entry_points
from typing import Any, Callable, Sequence

from .node_main import EXIT_CONFIG_ERROR, EXIT_CODES_DOC, run_nodes, wants_help

PROG = "suite_container"


class NotComposable(Exception):
    """An executable name that names no composable suite node (the message says why)."""


def composable_factory(executable: str) -> Callable[[Any], Any]:
    """The ``COMPOSABLE_NODE`` of the module behind console script ``executable``."""
    found = [ep for ep in entry_points(group="console_scripts") if ep.name == executable]
    if not found:
        raise NotComposable(f"no installed console script is named {executable!r}")
    module_name = found[0].value.split(":", 1)[0].strip()
    factory = getattr(import_module(module_name), "COMPOSABLE_NODE", None)
    if factory is None:
        raise NotComposable(f"{executable!r} ({module_name}) is not a composable suite node "
                            "(its module has no COMPOSABLE_NODE)")
    return factory


def split_executables(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """(executable names before ``--ros-args``, the rest starting at ``--ros-args``)."""
    args = list(argv)
    cut = args.index("--ros-args") if "--ros-args" in args else len(args)
    return args[:cut], args[cut:]


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point ``suite_container``: build every named node, spin them on one executor."""
    args = list(sys.argv[1:] if argv is None else argv)
    if wants_help(args):
        print((__doc__ or "").strip())
        print()
        print(EXIT_CODES_DOC)
        return 0
    executables, ros_args = split_executables(args)
    if not executables:
        print(f"{PROG}: name at least one node executable before --ros-args (see --help)", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    repeated = sorted({e for e in executables if executables.count(e) > 1})
    if repeated:
        print(f"{PROG}: configuration error: node {repeated[0]!r} named twice (one node of each name "
              "per process)", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    factories = []
    for executable in executables:
        try:
            factories.append(composable_factory(executable))
        except NotComposable as exc:
            print(f"{PROG}: configuration error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
    return run_nodes(PROG, __doc__ or "", factories, ros_args)


if __name__ == "__main__":
    sys.exit(main())
