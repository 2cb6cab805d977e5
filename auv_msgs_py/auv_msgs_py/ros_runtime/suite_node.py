"""The start-up the suite's nodes share (simulator, guidance, noise and disturbance injectors, and the
controller for its construction and exit protocol), and the /clock-driven sample publisher of the
guidance and the disturbance injector.

Each owns one rclpy node (composition: the step logic stays apart from the Node API) built by its
``_setup``; a failing ``_setup`` (a bad parameter or scenario, a ConfigError naming the field)
destroys the half-built node before the error reaches node_main. ``join_run`` declares what every
such node has: the Participant (outputs, exit code, start-up gate), the common parameters with the
lockstep step patience, and for the nodes that follow /clock the sim-time default and a StepClock.

Namespace: a node starts in topics.DEFAULT_NAMESPACE (/auv) unless its command line names one
(``-r __ns:=/rexrov``, which a launch ``namespace`` passes); its topic names are relative, so they
move with it. A parameter-file section keyed by the bare node name is refused before ``_setup``
(ros_arguments.refuse_bare_name_sections): rcl would skip it silently under /auv.
"""
from __future__ import annotations

from typing import Any, Callable

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.topics import DEFAULT_NAMESPACE, topic_name

from .cdr_codecs import decode_clock_ns
from .lead_pacing import LeadPacing
from .lockstep_gate import PublisherReaders
from .node_main import EXIT_OK
from .participant import Participant
from .qos_profiles import topic_qos
from .ros_arguments import refuse_bare_name_sections
from .scenario_timing import step_index
from .scenario_params import CommonParameters, declare_common, declare_typed

TIME_MODES = ("lockstep", "realtime")


class SuiteNode:
    """Owns the rclpy node ``NODE_NAME`` (a subclass constant); subclasses implement ``_setup``."""

    NODE_NAME = ""

    def __init__(self, context: Any) -> None:
        self.node = node = self._make_node(context)
        try:
            refuse_bare_name_sections(node, getattr(context, "suite_argv", ()))
            self._setup(node)
        except BaseException:
            node.destroy_node()
            raise

    def _make_node(self, context: Any) -> Any:
        """The rclpy node: a plain Node by default. A subclass that is itself the rclpy node (the
        controller, a LifecycleNode whose transitions are its methods) initialises it and returns self."""
        from rclpy.node import Node

        return Node(self.NODE_NAME, namespace=DEFAULT_NAMESPACE, context=context)

    def _setup(self, node: Any) -> None:
        raise NotImplementedError

    # ------------------------------------------------------------------ node_main protocol
    _loop: Any = None  # the node's realtime_scheduling.RealtimeLoop while one runs, stopped at exit

    @property
    def exit_code(self) -> int | None:
        return self.run.exit_code

    def finish(self) -> None:
        if self._loop is not None:
            self._loop.stop()
        self.run.flush()

    def join_run(self, node: Any, follows_clock: bool = True) -> CommonParameters:
        """Set ``self.run`` (Participant) and ``self.common`` (the common parameters, their
        step_timeout as the run's patience); with ``follows_clock`` also turn use_sim_time on by
        default and set ``self.step_clock``. Returns the common parameters."""
        if follows_clock:
            from .sim_clock import StepClock, default_use_sim_time

            default_use_sim_time(node)
            self.step_clock = StepClock(node)
        self.run = Participant(node)
        self.common = common = declare_common(node)
        self.run.patience = common.step_timeout
        return common

    def join_scenario(self, node: Any, read: Callable[[str], Any], follows_clock: bool = True) -> Any:
        """join_run, then the scenario file read by ``read`` (a validated scenario with ``simulation``)
        and ``self.time_mode`` declared against its simulation.time_mode; returns the scenario."""
        scenario = read(self.join_run(node, follows_clock).scenario_file)
        self.time_mode = declare_time_mode(node, scenario.simulation.time_mode)
        return scenario


def declare_time_mode(node: Any, scenario_mode: str) -> str:
    """The ``time_mode`` parameter: lockstep | realtime, '' (default) for the scenario's own."""
    mode = declare_typed(node, "time_mode", "", "lockstep | realtime ('' = the scenario's)", True) or scenario_mode
    if mode not in TIME_MODES:
        raise ConfigError("time_mode", f"must be 'lockstep', 'realtime' or '', got {mode!r}")
    return mode


class StepSamplePublisher(SuiteNode):
    """A suite node that answers /clock t_k with one sample (the guidance's reference, the injected
    wrench): sample k at t_k, or with ``lead`` > 0 sample k + lead (samples 0 .. lead - 1 as soon as
    the start-up gate opens, then paced by LeadPacing); it ends (exit 0) after sample ``n_steps``.

    Subclasses set, in ``_setup``: ``pub`` (the sample output), ``dt_ns``, ``n_steps``, ``time_mode``,
    ``lead``, ``poll_period`` (from lead_pacing.declare_lead_parameters), ``readers`` (how many
    readers the gate waits for, and who they are) and ``sample_name``; and implement ``_sample``.
    """

    sample_name = "sample"
    sub: Any = None  # the /clock subscription, made when the gate opens
    pacing: LeadPacing | None = None
    _executor: Any = None
    _next = 0  # next sample to publish (lead > 0)

    def _sample(self, k: int) -> bytes:
        """The serialized message of step k, stamped t_k."""
        raise NotImplementedError

    def _before_gate(self) -> None:
        """Called by ``start`` before the gate opens (e.g. to publish a latched message)."""

    def start(self, executor: Any) -> None:
        self._executor = executor
        self._before_gate()
        count, who = self.readers
        lockstep_node = self.node if self.time_mode == "lockstep" else None
        self.run.open_gate(executor, [PublisherReaders(self.pub, count, who, lockstep_node)],
                           self.common.startup_timeout, self._subscribe)
        self.run.watch_upstream(executor)

    def _subscribe(self) -> None:
        from rosgraph_msgs.msg import Clock

        self.sub = self.run.input(Clock, topic_name("clock"), self._on_clock, topic_qos("clock", self.time_mode),
                                  upstream=True)
        if self.lead:
            self.pacing = LeadPacing(self._executor, self.sub, self.lead, self.poll_period)
            self._publish_through(self.lead - 1)

    def _publish_through(self, last: int) -> None:
        """Publish samples self._next .. min(last, n_steps) (lead mode); stop after sample n_steps."""
        for k in range(self._next, min(last, self.n_steps) + 1):
            self.pub.publish(self._sample(k))
            self._next = k + 1
        if self._next > self.n_steps:
            self.run.stop(EXIT_OK, f"published the last {self.sample_name} (k = {self.n_steps}); exiting")

    def _on_clock(self, raw: bytes) -> None:
        try:
            t_ns = decode_clock_ns(raw)
        except ValueError as exc:
            self.node.get_logger().warning(f"ignoring /clock: {exc}", throttle_duration_sec=5.0)
            return
        k = step_index(t_ns, self.dt_ns)
        if k is None:
            self.node.get_logger().warning(f"ignoring /clock {t_ns} ns: not on the step grid (dt {self.dt_ns} ns)",
                                           throttle_duration_sec=5.0)
            return
        self.step_clock.set(t_ns)
        if self.lead:
            self._publish_through(k + self.lead)
            if self.pacing is not None and self.run.exit_code is None:
                self.pacing.after_step(k)
            return
        self.pub.publish(self._sample(k))
        if k == self.n_steps:
            self.run.stop(EXIT_OK, f"published the last {self.sample_name} (k = {k}); exiting")
