"""disturbance_node (auv_sim): publishes the external wrench tau_ext(t_k) of the scenario's schedule.

Run: ``ros2 run auv_sim disturbance_node --ros-args -p scenario_file:=OUT/scenario.yaml``. Node name
``disturbance_injector``, on sim time unless ``-p use_sim_time:=false``. The schedule is the
scenario's ``disturbance`` list summed by auv_sim.disturbance.SumDisturbance: ``wave_pulse`` (the
paper's 40 cm wave: amplitude cos(2 omega t) on all six axes for t_on < t < t_off), ``constant`` and
``step`` wrenches, evaluated at the integer-ns stamp (wrench_at_ns) so every process switches at
the same step; an empty list publishes zeros. The current kinds draw no random numbers (a random
kind would take its seed from simulation.seed like the noise models).

Parameters: scenario_file (required), topic_prefix ('/auv'), wait_for_recorder (false),
startup_timeout (30.0 s), step_timeout (unused here), time_mode ('' = the scenario's),
lead_steps (int, 8, at most 9): lockstep only, publish the wrench of step k + lead_steps on /clock
t_k (steps 0 .. lead_steps - 1 as soon as the gate opens), so it is there before the simulator needs
it; 0 answers each /clock t_k with the wrench of step k. poll_period (double, 0.003 s): with
lead_steps >= 2, /clock is taken every poll_period instead of waking the node for each message
while the lead lasts that long (auv_msgs_py.ros_runtime.lead_pacing); 0 = wake for every /clock.

frame_convention (NED | ENU, default NED): the wrench is written in base_link_frd (FRD) or
base_link (FLU).

Topics: subscribes /clock (reliable; one message per simulator step); publishes
<prefix>/disturbance/wrench (geometry_msgs/WrenchStamped, frame base_link_frd, stamp = the clock
value t_k): what the simulator applies over [t_k, t_k + dt] and what the recorder stores as the
injected disturbance.

Lockstep: subscribes to /clock only once the wrench topic has its readers (simulator [+ recorder]);
ends by itself (exit 0) after publishing step N, or when /clock has had no publisher for 1 s.
Exit codes: 0, 2 (bad file / parameter), 3 (readers not matched within startup_timeout), 1.
"""
from __future__ import annotations

import sys
from typing import Any, Sequence

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.ros_runtime.cdr_codecs import WrenchStampedEncoder, decode_clock_ns
from auv_msgs_py.ros_runtime.lead_pacing import LeadPacing, declare_lead_parameters
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.node_main import EXIT_OK, run_node
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.scenario_params import declare_common, declare_frame_convention, declare_typed
from auv_msgs_py.ros_runtime.sim_clock import StepClock, default_use_sim_time
from auv_msgs_py.topics import topic_name

from .scenario_sections import read_sim_scenario
from .step_semantics import external_wrench

NODE_NAME = "disturbance_injector"


class DisturbanceNode:
    """Owns the rclpy node ``disturbance_injector``: one wrench per /clock step."""

    def __init__(self, context: Any) -> None:
        from rclpy.node import Node

        self.node = node = Node(NODE_NAME, context=context)
        try:
            self._setup(node)
        except BaseException:
            node.destroy_node()
            raise

    def _setup(self, node: Any) -> None:
        from geometry_msgs.msg import WrenchStamped

        default_use_sim_time(node)
        self.step_clock = StepClock(node)
        self.run = Participant(node)
        self.common = common = declare_common(node)
        self.run.patience = common.step_timeout
        scenario = read_sim_scenario(common.scenario_file)
        sim = scenario.simulation
        mode = declare_typed(node, "time_mode", "", "lockstep | realtime ('' = the scenario's)", True) or sim.time_mode
        if mode not in ("lockstep", "realtime"):
            raise ConfigError("time_mode", f"must be 'lockstep', 'realtime' or '', got {mode!r}")
        self.time_mode = mode
        self.disturbance = scenario.disturbance_model()
        self.dt_ns = sim.dt_ns
        self.n_steps = sim.n_steps
        lead = declare_lead_parameters(node, mode, "the wrench of step k + lead_steps")
        self.poll_period = lead.poll_period
        self.pacing: LeadPacing | None = None
        self.lead = lead.lead
        self._next = 0
        frames = declare_frame_convention(node)
        self.encoder = WrenchStampedEncoder(frames.body_frame, convention=frames.convention)
        self.pub = self.run.output(WrenchStamped, topic_name("disturbance_wrench", common.topic_prefix),
                                   topic_qos("disturbance_wrench", mode))
        self.sub: Any = None
        self._executor: Any = None

    @property
    def exit_code(self) -> int | None:
        return self.run.exit_code

    def finish(self) -> None:
        self.run.flush()

    def start(self, executor: Any) -> None:
        self._executor = executor
        rec = 1 if self.common.wait_for_recorder else 0
        who = "simulator" + (" + recorder" if rec else "")
        self.run.open_gate(executor, [PublisherReaders(self.pub, 1 + rec, who, self.node if self.time_mode == "lockstep" else None)], self.common.startup_timeout,
                           self._subscribe)
        self.run.watch_upstream(executor)

    def _subscribe(self) -> None:
        from rosgraph_msgs.msg import Clock

        self.sub = self.run.input(Clock, topic_name("clock"), self._on_clock, topic_qos("clock", self.time_mode),
                                  upstream=True)
        if self.lead:
            self.pacing = LeadPacing(self._executor, self.sub, self.lead, self.poll_period)
            self._publish_through(self.lead - 1)

    def _publish_through(self, last: int) -> None:
        """Publish the wrenches of steps self._next .. min(last, N) (lead mode); stop after step N."""
        for k in range(self._next, min(last, self.n_steps) + 1):
            self.pub.publish(self.encoder.encode(external_wrench(self.disturbance, k, self.dt_ns), k * self.dt_ns))
            self._next = k + 1
        if self._next > self.n_steps:
            self.run.stop(EXIT_OK, f"published the last wrench (k = {self.n_steps}); exiting")

    def _on_clock(self, raw: bytes) -> None:
        try:
            t_ns = decode_clock_ns(raw)
        except ValueError as exc:
            self.node.get_logger().warning(f"ignoring /clock: {exc}", throttle_duration_sec=5.0)
            return
        k, rest = divmod(t_ns, self.dt_ns)
        if rest or k < 0:
            self.node.get_logger().warning(f"ignoring /clock {t_ns} ns: not on the step grid (dt {self.dt_ns} ns)",
                                           throttle_duration_sec=5.0)
            return
        self.step_clock.set(t_ns)
        if self.lead:
            self._publish_through(k + self.lead)
            if self.pacing is not None and self.run.exit_code is None:
                self.pacing.after_step(k)
            return
        self.pub.publish(self.encoder.encode(external_wrench(self.disturbance, k, self.dt_ns), t_ns))
        if k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the last wrench (k = {k}); exiting")


def main(argv: Sequence[str] | None = None) -> int:
    """Console entry point ``disturbance_node``."""
    return run_node("disturbance_node", __doc__ or "", DisturbanceNode, argv)


if __name__ == "__main__":
    sys.exit(main())
