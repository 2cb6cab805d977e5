"""The suite's node graph under ``ros2 launch``: one process per node, the graph scripts/launch_suite.sh starts.

  ros2 launch auv_eval suite.launch.py scenario:=paper_ideal controller:=mrafc profile:=paper \
      namespace:=auv out:=/tmp/run1 [duration:=20] [seed:=3] [use_sim_time:=true] [compose:=true]

First ``auv-experiment resolve`` writes OUT/scenario.yaml (and a copy in OUT/<controller>/, as
launch_suite.sh does); when it succeeds the six nodes start in ``namespace`` (recorder,
disturbance, noise, [estimator, when the scenario's estimator section is on,] reference,
controller, simulator) with the parameters launch_suite.sh gives
them. The simulator drives /clock in lockstep and exits after the last sample; the launch then
shuts down and the recorder closes OUT/<controller>/bag (rosbag2 MCAP). Evaluate it with
``auv-evaluate OUT --out REPORT --namespace /<namespace>``.

Namespace and topics: the nodes' topic names are relative, so ``namespace`` moves them all
(``/<namespace>/odometry/true``, ...; the recorder records that namespace); /clock and /diagnostics
stay global. ``use_sim_time`` applies to every node but the
simulator, which owns /clock.

``compose:=true`` (launch_suite.sh --compose): every node but the recorder runs in one process,
auv_msgs_py's ``suite_container`` (same nodes, topics and bag; fewer wake-ups per lockstep step);
their per-node parameters go in OUT/logs/graph_params.yaml, keyed by full node name.

launch and launch_ros come with a ROS installation (the Docker image has them); there is no
launch_ros on PyPI, so the test suite checks this file statically (tests/packaging/test_launch_files.py).
"""
from __future__ import annotations

import os
import shutil
from pathlib import Path

from launch import LaunchContext, LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, ExecuteProcess, LogInfo, OpaqueFunction, RegisterEventHandler
from launch.event_handlers import OnProcessExit
from launch.events import Shutdown
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.substitutions import ExecutableInPackage

from auv_eval.experiment.node_graph import composed_executables, read_facts, write_composed_parameters

RECORDER_CLOSE_TIMEOUT_S = "30"  # SIGINT -> SIGTERM: the recorder drains DDS and closes the bag


def _flag(text: str) -> bool:
    return text.strip().lower() in ("true", "1", "yes", "on")


def _arguments(context: LaunchContext) -> dict[str, str]:
    names = ("namespace", "scenario", "controller", "profile", "use_sim_time", "out", "duration", "seed", "compose")
    return {name: LaunchConfiguration(name).perform(context) for name in names}


def _out_dir(args: dict[str, str]) -> Path:
    """OUT, or launch_suite.sh's default ${AUV_MRAFC_OUT:-./out}/launch_<scenario>_<controller>."""
    if args["out"]:
        return Path(args["out"]).expanduser().resolve()
    stem = Path(args["scenario"]).name.removesuffix(".yaml")
    return (Path(os.environ.get("AUV_MRAFC_OUT", "out")) / f"launch_{stem}_{args['controller']}").resolve()


def _graph(args: dict[str, str], out: Path) -> list:
    """The nodes (six, seven with the estimator), started once OUT/scenario.yaml exists; shutdown when the
    simulator exits."""
    scenario_file = str(out / "scenario.yaml")
    namespace = args["namespace"].strip("/") or "/"  # "" = the root namespace
    sim_time = _flag(args["use_sim_time"])
    common = {"scenario_file": scenario_file, "wait_for_recorder": True}
    facts = read_facts(out / "logs" / "scenario_facts.txt")  # written by the resolve call
    estimator_on, wait_every_step = facts.estimator_on, facts.wait_every_step
    recorder = Node(package="auv_eval", executable="recorder_node", namespace=namespace, output="screen",
                    sigterm_timeout=RECORDER_CLOSE_TIMEOUT_S,
                    parameters=[{"bag_path": str(out / args["controller"] / "bag"),
                                 "scenario_file": scenario_file}])
    disturbance = Node(package="auv_sim", executable="disturbance_node", namespace=namespace, output="screen",
                       parameters=[common, {"use_sim_time": sim_time}])
    noise = Node(package="auv_sim", executable="noise_node", namespace=namespace, output="screen",
                 parameters=[common, {"use_sim_time": sim_time}])
    estimator = [Node(package="auv_sim", executable="estimator_node", namespace=namespace, output="screen",
                      parameters=[common, {"use_sim_time": sim_time}])] if estimator_on else []
    reference = Node(package="auv_guidance", executable="reference_node", namespace=namespace, output="screen",
                     parameters=[common, {"use_sim_time": sim_time}])
    controller = Node(package="auv_control", executable="controller_node", namespace=namespace, output="screen",
                      parameters=[common, {"use_sim_time": sim_time, "controller": args["controller"],
                                           "autostart": True}])
    simulator = Node(package="auv_sim", executable="simulator_node", namespace=namespace, output="screen",
                     parameters=[common, {"use_sim_time": False, "wait_every_step": wait_every_step}])
    if _flag(args["compose"]):
        # every node but the recorder in one suite_container; no ``name`` (it would rename every node of the
        # container), per-node parameters in a file keyed by full node name (auv_eval.experiment.node_graph)
        params_file = write_composed_parameters(out / "logs" / "graph_params.yaml", namespace, args["controller"],
                                                facts, use_sim_time=sim_time)
        graph = Node(package="auv_msgs_py", executable="suite_container", namespace=namespace, output="screen",
                     arguments=composed_executables(facts), parameters=[common, str(params_file)])
        return [recorder, _shutdown_after(graph, "the node container"), graph]
    done = _shutdown_after(simulator, "the simulator")
    return [recorder, disturbance, noise, *estimator, reference, controller, done, simulator]


def _shutdown_after(action: Node, what: str) -> RegisterEventHandler:
    """Shut the launch down when ``action`` (the process that drives /clock) exits."""
    return RegisterEventHandler(OnProcessExit(
        target_action=action,
        on_exit=[LogInfo(msg=f"suite: {what} finished; stopping the nodes (the recorder closes the bag)"),
                 EmitEvent(event=Shutdown(reason="simulation finished"))]))


def _plan(context: LaunchContext) -> list:
    """Resolve the scenario into OUT/scenario.yaml, then start the graph (or stop with one line)."""
    args = _arguments(context)
    out = _out_dir(args)
    bag = out / args["controller"] / "bag"
    if bag.exists():
        return [LogInfo(msg=f"suite: {bag} exists (the recorder never overwrites a bag): choose another out:="),
                EmitEvent(event=Shutdown(reason="bag exists"))]
    (out / args["controller"]).mkdir(parents=True, exist_ok=True)
    (out / "logs").mkdir(exist_ok=True)
    cmd = [ExecutableInPackage(executable="auv-experiment", package="auv_eval"), "resolve",
           "--scenario", args["scenario"], "--profile", args["profile"], "--controller", args["controller"],
           "--out", str(out / "scenario.yaml"), "--facts", str(out / "logs" / "scenario_facts.txt")]
    if args["duration"]:
        cmd += ["--duration", args["duration"]]
    if args["seed"]:
        cmd += ["--seed", args["seed"]]
    resolve = ExecuteProcess(cmd=cmd, name="resolve", output="screen")

    def _after_resolve(event, _context):  # noqa: ANN001 (launch's ProcessExited event)
        if event.returncode != 0:
            return [LogInfo(msg=f"suite: resolving scenario '{args['scenario']}' failed (status {event.returncode})"),
                    EmitEvent(event=Shutdown(reason="resolve failed"))]
        shutil.copyfile(out / "scenario.yaml", out / args["controller"] / "scenario.yaml")  # launch_suite.sh's layout
        return [LogInfo(msg=f"suite: {args['scenario']} / {args['controller']}, namespace '{args['namespace']}', out {out}"),
                *_graph(args, out)]

    return [resolve, RegisterEventHandler(OnProcessExit(target_action=resolve, on_exit=_after_resolve))]


def generate_launch_description() -> LaunchDescription:
    """Launch arguments and the plan (see the module doc)."""
    return LaunchDescription([
        DeclareLaunchArgument("namespace", default_value="auv",
                              description="node namespace: the topics are /<namespace>/..."),
        DeclareLaunchArgument("scenario", default_value="paper_ideal",
                              description="scenario name (auv-experiment list) or YAML file"),
        DeclareLaunchArgument("controller", default_value="mrafc", choices=["lqr", "mrac", "mrafc"],
                              description="control law"),
        DeclareLaunchArgument("profile", default_value="default", choices=["paper", "default"],
                              description="paper: the authors' numerics; default: ours"),
        DeclareLaunchArgument("use_sim_time", default_value="true", choices=["true", "false"],
                              description="nodes other than the simulator follow /clock"),
        DeclareLaunchArgument("out", default_value="",
                              description="run folder (default ${AUV_MRAFC_OUT:-./out}/launch_<scenario>_<controller>)"),
        DeclareLaunchArgument("duration", default_value="", description="override simulation.duration (s)"),
        DeclareLaunchArgument("seed", default_value="", description="override simulation.seed"),
        DeclareLaunchArgument("compose", default_value="false", choices=["true", "false"],
                              description="every node but the recorder in one process (suite_container)"),
        OpaqueFunction(function=_plan),
    ])
