"""disturbance_node (auv_sim): publishes the external wrench tau_ext(t_k) of the scenario's schedule.

Run: ``ros2 run auv_sim disturbance_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node name
``disturbance_injector``, on sim time unless ``-p use_sim_time:=false``. The schedule is the
scenario's ``disturbance`` list summed by auv_sim.disturbance.SumDisturbance: ``wave_pulse`` (the
paper's 40 cm wave: amplitude cos(2 omega t) on all six axes for t_on < t < t_off), ``constant`` and
``step`` wrenches, evaluated at the integer-ns stamp (wrench_at_ns) so every process switches at
the same step; an empty list publishes zeros. The current kinds draw no random numbers (a random
kind would take its seed from simulation.seed like the noise models).

Parameters: scenario_file (required), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout (unused here), time_mode ('' = the scenario's),
lead_steps (int, 8, at most 9): lockstep only, publish the wrench of step k + lead_steps on /clock
t_k (steps 0 .. lead_steps - 1 as soon as the gate opens), so it is there before the simulator needs
it; 0 answers each /clock t_k with the wrench of step k. poll_period (double, 0.003 s): with
lead_steps >= 2, /clock is taken every poll_period instead of waking the node for each message
while the lead lasts that long (auv_msgs_py.ros_runtime.lead_pacing); 0 = wake for every /clock.

frame_convention (NED | ENU, default NED): the wrench is written in base_link_frd (FRD) or
base_link (FLU).

Topics: subscribes /clock (reliable; one message per simulator step); publishes
<ns>/disturbance/wrench (geometry_msgs/WrenchStamped, frame base_link_frd, stamp = the clock
value t_k): what the simulator applies over [t_k, t_k + dt] and what the recorder stores as the
injected disturbance.

Lockstep: subscribes to /clock only once the wrench topic has its readers (simulator [+ recorder]);
ends by itself (exit 0) after publishing step N, or when /clock has had no publisher for 1 s.
Exit codes: 0, 2 (bad file / parameter), 3 (readers not matched within startup_timeout), 1.
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

from auv_msgs_py.ros_runtime.cdr_codecs import WrenchStampedEncoder
from auv_msgs_py.ros_runtime.lead_pacing import declare_lead_parameters
from auv_msgs_py.ros_runtime.node_main import run_node
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import declare_frame_convention
from auv_msgs_py.ros_runtime.suite_node import StepSamplePublisher
from auv_msgs_py.topics import topic_name

from ..step_semantics import external_wrench
from .scenario_sections import read_sim_scenario

NODE_NAME = "disturbance_injector"


class DisturbanceNode(StepSamplePublisher):
    """Owns the rclpy node ``disturbance_injector``: one wrench per /clock step."""

    NODE_NAME = NODE_NAME
    sample_name = "wrench"

    def _setup(self, node: Any) -> None:
        from geometry_msgs.msg import WrenchStamped

        scenario = self.join_scenario(node, read_sim_scenario)
        sim, mode = scenario.simulation, self.time_mode
        self.disturbance = scenario.disturbance_model()
        self.dt_ns = sim.dt_ns
        self.n_steps = sim.n_steps
        lead = declare_lead_parameters(node, mode, "the wrench of step k + lead_steps")
        self.poll_period = lead.poll_period
        self.lead = lead.lead
        rec = 1 if self.common.wait_for_recorder else 0
        self.readers = (1 + rec, "simulator" + (" + recorder" if rec else ""))
        frames = declare_frame_convention(node)
        self.encoder = WrenchStampedEncoder(frames.body_frame, convention=frames.convention)
        self.pub = self.run.output(WrenchStamped, topic_name("disturbance_wrench"),
                                   topic_qos("disturbance_wrench", mode))

    def _sample(self, k: int) -> bytes:
        return self.encoder.encode(external_wrench(self.disturbance, k, self.dt_ns), k * self.dt_ns)


#: What suite_container builds for this executable (auv_msgs_py.ros_runtime.node_container).
COMPOSABLE_NODE = DisturbanceNode


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``disturbance_node``."""
    return run_node("disturbance_node", __doc__ or "", DisturbanceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
