"""Process entry of every suite node: ``--help`` without ROS, one-line configuration errors, signals
that let the current step finish, the shutdown order these ROS wheels need, documented exit codes.

``run_node(prog, doc, factory)`` is what each node module's ``main()`` returns; ``run_nodes`` runs
several such factories in one process (the composed suite, node_container.py). The factory builds
the node in a fresh rclpy Context and returns it or an object owning it as ``.node`` (that object
may define ``start(executor)``, ``finish()`` and ``exit_code``); it may raise ``ConfigError`` (bad scenario file or parameter:
one line ``<prog>: configuration error: <file>: field '<dotted.field>': <problem>`` on stderr, exit
2, no traceback) or ``NodeExit``. The same line and exit 2 for a ``--params-file`` that cannot be read
or parsed, for ROS arguments rcl refuses, and for a parameter the node does not declare
(ros_arguments.py). A node stops itself by setting ``exit_code`` (and logging why);
SIGINT / SIGTERM stop the loop after the callback in progress, the node's ``finish()`` then flushes
(waits until reliable readers acknowledged what it published) and the process exits 0.

Executor (executors.py): the node object's ``executor_kind`` ('lean' by default: lean_executor's
wait-set loop; 'standard': rclpy's SingleThreadedExecutor with the same hooks).

Shutdown order (notes/ros_from_pip.md): executor shutdown, node destroyed, then rclpy.shutdown.
Before spinning, the objects built at start are frozen out of the cyclic garbage collector
(gc.freeze), so its full passes stay short during a run.

Profiling: with ``AUV_NODE_PROFILE=DIR`` in the environment the spin loop runs under cProfile and
its statistics go to ``DIR/<prog>.prof`` at exit (pstats format; for finding per-step overhead);
``AUV_NODE_PROFILE_CPU=1`` as well: CPU time of the thread instead of wall time.
"""
from __future__ import annotations

import gc
import os
import signal
import sys
import traceback
from typing import Any, Callable, Sequence

from auv_msgs_py.config_loading import ConfigError

EXIT_OK = 0
EXIT_RUNTIME_ERROR = 1
EXIT_CONFIG_ERROR = 2
#: A lockstep peer did not match at start-up, or a step's inputs did not arrive in time.
EXIT_LOCKSTEP_TIMEOUT = 3
#: The simulated state stopped being finite (the in-process runner's ``diverged_at``).
EXIT_DIVERGED = 4

EXIT_CODES_DOC = """Exit codes: 0 finished or stopped by SIGINT/SIGTERM; 1 unexpected error (traceback on stderr);
2 configuration error (one line naming the file and field); 3 lockstep peer not matched at start-up or
step inputs missing for step_timeout seconds; 4 (simulator) the state became non-finite."""


class NodeExit(Exception):
    """Stop the process with ``code`` after printing ``message`` (one line, no traceback)."""

    def __init__(self, code: int, message: str):
        super().__init__(message)
        self.code = code
        self.message = message


def wants_help(argv: Sequence[str]) -> bool:
    """True if -h / --help comes before any ``--ros-args``."""
    for a in argv:
        if a == "--ros-args":
            return False
        if a in ("-h", "--help"):
            return True
    return False


def _user_args(argv: Sequence[str]) -> list[str]:
    out: list[str] = []
    for a in argv:
        if a == "--ros-args":
            break
        out.append(a)
    return out


def _spin(executor: Any, prog: str) -> None:
    """executor.spin(), under cProfile when AUV_NODE_PROFILE names a directory (see the module doc)."""
    directory = os.environ.get("AUV_NODE_PROFILE", "")
    if not directory:
        executor.spin()
        return
    import cProfile
    import time

    profiler = cProfile.Profile(time.thread_time) if os.environ.get("AUV_NODE_PROFILE_CPU") else cProfile.Profile()
    try:
        profiler.runcall(executor.spin)
    finally:
        os.makedirs(directory, exist_ok=True)
        profiler.dump_stats(os.path.join(directory, f"{prog}.prof"))


def run_node(prog: str, doc: str, factory: Callable[[Any], Any], argv: Sequence[str] | None = None) -> int:
    """Run one node process; returns the exit code (see EXIT_* and the module doc)."""
    return run_nodes(prog, doc, [factory], argv)


def _combined_exit_code(nodes: Sequence[Any]) -> int | None:
    """The process's exit code once it should stop: the first node (in order) that stopped with a
    non-zero code, else 0 once every node has stopped; None while it should keep spinning."""
    codes = [getattr(n, "exit_code", None) for n in nodes]
    failed = [c for c in codes if c]
    if failed:
        return failed[0]
    return EXIT_OK if all(c is not None for c in codes) else None


def run_nodes(prog: str, doc: str, factories: Sequence[Callable[[Any], Any]], argv: Sequence[str] | None = None) -> int:
    """Run the nodes the ``factories`` build in one process, one context and one executor (one
    factory: a node process; several: a container, node_container.py). The process stops when a node
    stops with a non-zero code (that code) or when every node has stopped (0)."""
    args = list(sys.argv[1:] if argv is None else argv)
    if wants_help(args):
        print(doc.strip())
        if "Exit codes" not in doc:
            print()
            print(EXIT_CODES_DOC)
        return EXIT_OK
    extra = _user_args(args)
    if extra:
        print(f"{prog}: unexpected argument {extra[0]!r}: parameters go after --ros-args "
              f"(e.g. --ros-args -p scenario_file:=OUT/scenario.yaml); see --help", file=sys.stderr)
        return EXIT_CONFIG_ERROR

    from .ros_arguments import check_params_files, init_context, refuse_undeclared

    try:
        check_params_files(args)
    except ConfigError as exc:
        print(f"{prog}: configuration error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR

    import rclpy
    from rclpy.context import Context
    from rclpy.signals import SignalHandlerOptions

    from .executors import make_executor
    from .sim_clock import attach_sim_clock_fast_path

    context = Context()
    context.suite_argv = args  # for ros_arguments.refuse_bare_name_sections (suite_node.py)
    try:
        init_context(rclpy, context, [prog, *args], signal_handler_options=SignalHandlerOptions.NO)
    except ConfigError as exc:
        print(f"{prog}: configuration error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    executor: Any = None
    nodes: list[Any] = []  # the objects the factories returned, in order
    code = EXIT_OK
    stop_signal = {"received": False}

    def on_signal(signum: int, frame: Any) -> None:
        stop_signal["received"] = True
        if executor is not None:
            executor.request_stop()

    previous = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        for factory in factories:
            node = factory(context)
            nodes.append(node)
            refuse_undeclared(getattr(node, "node", node))
        kinds = {getattr(n, "executor_kind", "lean") for n in nodes}
        executor = make_executor("standard" if "standard" in kinds else "lean", context)
        for node in nodes:
            ros_node = getattr(node, "node", node)
            executor.add_node(ros_node)
            attach_sim_clock_fast_path(executor, ros_node)
        executor.add_stop_condition(lambda: _combined_exit_code(nodes) is not None)
        for node in nodes:
            start = getattr(node, "start", None)
            if start is not None:
                start(executor)
        # Everything built so far (rclpy, numpy, scipy, the models) lives as long as the process:
        # keep it out of the cyclic collector, whose full passes over it would otherwise stall
        # lockstep steps for tens of milliseconds now and then.
        gc.collect()
        gc.freeze()
        if not stop_signal["received"]:
            _spin(executor, prog)
        code = _combined_exit_code(nodes) or EXIT_OK
    except ConfigError as exc:
        print(f"{prog}: configuration error: {exc}", file=sys.stderr)
        code = EXIT_CONFIG_ERROR
    except NodeExit as exc:
        print(f"{prog}: {exc.message}", file=sys.stderr)
        code = exc.code
    except KeyboardInterrupt:
        code = EXIT_OK
    except Exception:  # noqa: BLE001 - report, then shut down cleanly
        traceback.print_exc()
        code = EXIT_RUNTIME_ERROR
    finally:
        for node in nodes:
            finish = getattr(node, "finish", None)
            if finish is not None:
                try:
                    finish()
                except Exception:  # noqa: BLE001
                    traceback.print_exc()
        if executor is not None:
            executor.shutdown(timeout_sec=1.0)
        for node in nodes:
            try:
                getattr(node, "node", node).destroy_node()
            except Exception:  # noqa: BLE001
                pass
        try:
            rclpy.shutdown(context=context)
        except Exception:  # noqa: BLE001
            pass
        for s, h in previous.items():
            signal.signal(s, h)
    return code
