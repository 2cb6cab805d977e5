"""The suite's node graph as data, for the two things that start it: scripts/launch_suite.sh (through
``auv-experiment resolve --facts``) and launch/suite.launch.py.

What a resolved scenario decides about the graph (``GraphFacts``, read once by ``auv-experiment
resolve --facts`` and passed on as a line of text), and how ``suite_container`` runs
every node but the recorder (``--compose``): the executables in start order and a parameter file
with each node's own values under its full name, the way a launch file's composable node
descriptions carry per-node parameters. The values every node shares (``scenario_file``,
``wait_for_recorder``) stay on the command line. Imports only the standard library and yaml at module
level: suite.launch.py imports it in the Python that runs ``ros2 launch``.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

#: The injector and guidance nodes (node name, executable) started before the controller; the
#: estimator joins them when the scenario turns it on.
FOLLOWERS = (("disturbance_injector", "disturbance_node"), ("noise_injector", "noise_node"))
ESTIMATOR = ("estimator", "estimator_node")
GUIDANCE = ("guidance", "reference_node")


@dataclass(frozen=True)
class GraphFacts:
    """What the graph needs of a resolved scenario file, read back as the nodes will read it."""

    samples: int  # N + 1
    every_step: bool  # the controller runs every plant step
    estimator_on: bool

    @property
    def wait_every_step(self) -> bool:
        """The simulator waits for the (held) command on every step when the controller runs less often."""
        return not self.every_step

    def line(self) -> str:
        """'SAMPLES EVERY_STEP ESTIMATOR' ('true' / 'false'), the facts line launch_suite.sh reads."""
        return f"{self.samples} {str(self.every_step).lower()} {str(self.estimator_on).lower()}"


def graph_facts(resolved: Path) -> GraphFacts:
    """The GraphFacts of resolved scenario file ``resolved``."""
    from .scenario import read_resolved

    r = read_resolved(resolved)
    s = r.simulation
    return GraphFacts(samples=s.n_steps + 1, every_step=round(s.control_period / s.dt) == 1,
                      estimator_on=bool(r.estimator.enabled))


def facts_text(facts: GraphFacts) -> str:
    """The facts file ``auv-experiment resolve --facts`` writes: the facts line, then the executables
    suite_container runs (launch_suite.sh reads both lines with ``read``)."""
    return f"{facts.line()}\n{' '.join(composed_executables(facts))}\n"


def read_facts(path: Path) -> GraphFacts:
    """GraphFacts from a facts file (what suite.launch.py reads: plain text, so the launch file needs
    neither numpy nor the scenario validation in the Python that runs ``ros2 launch``)."""
    samples, every_step, estimator_on = path.read_text().splitlines()[0].split()
    return GraphFacts(samples=int(samples), every_step=every_step == "true", estimator_on=estimator_on == "true")


def _followers(facts: GraphFacts) -> list[tuple[str, str]]:
    """(node name, executable) of the nodes that follow /clock ahead of the controller, in start order."""
    return [*FOLLOWERS, *([ESTIMATOR] if facts.estimator_on else []), GUIDANCE]


def composed_executables(facts: GraphFacts) -> list[str]:
    """The console scripts suite_container builds, in start order (the simulator, which drives
    /clock, last)."""
    return [exe for _, exe in _followers(facts)] + ["controller_node", "simulator_node"]


def full_node_name(namespace: str, node: str) -> str:
    """``/ns/node`` for namespace ``ns``, ``/ns`` or ``/ns/``; ``/node`` in the root namespace."""
    ns = namespace.strip("/")
    return f"/{ns}/{node}" if ns else f"/{node}"


def composed_parameters(namespace: str, controller: str, facts: GraphFacts, use_sim_time: bool = True
                        ) -> dict[str, Any]:
    """Each composed node's own parameters keyed by full node name (a ROS parameter file's layout):
    the simulator owns /clock (no sim time) and waits per step as ``facts`` say; the controller runs
    ``controller`` and arms itself; the others follow /clock when ``use_sim_time``."""
    own: dict[str, dict[str, Any]] = {
        "simulator": {"use_sim_time": False, "wait_every_step": facts.wait_every_step},
        "controller": {"use_sim_time": use_sim_time, "controller": controller, "autostart": True},
    }
    own.update({name: {"use_sim_time": use_sim_time} for name, _ in _followers(facts)})
    return {full_node_name(namespace, node): {"ros__parameters": params} for node, params in own.items()}


def write_composed_parameters(path: Path, namespace: str, controller: str, facts: GraphFacts,
                              use_sim_time: bool = True) -> Path:
    """Write composed_parameters as a ROS parameter file at ``path`` (folders created); returns it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(composed_parameters(namespace, controller, facts, use_sim_time), sort_keys=False))
    return path
