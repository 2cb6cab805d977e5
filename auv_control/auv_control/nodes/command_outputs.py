"""The controller node's command topics behind the output guard: one call publishes a command on
every output (thrust vector first, then the wrench, the stamped thrust record, the per-thruster
Float64 topics and, for a law's command, its internals).

Outputs (auv_msgs_py.topics): <ns>/thrusters/forces (Float64MultiArray, layout label
thrusters:<names>), <ns>/thruster_manager/input_stamped (WrenchStamped in the body frame of
the frame convention; uuv_simulator's thruster-manager input, remappable with --ros-args -r),
<ns>/thrusters/forces_stamped (JointState effort), the per-thruster cmd_thrust topics, and
the three controller-internal topics (those two groups can be switched off: parameters
publish_cmd_thrust, publish_internals). With ``bundle`` (a lockstep suite run with its recorder:
parameter record_bundle) the topics only the recorder reads there (everything but thrusters/forces)
go out as one message per step on controller/records (ros_runtime.record_bundle), which the recorder
writes back to their topics. Every value goes through safety.output_guard first; the command
statistics (loop rate, saturation) count what was published.
"""
from __future__ import annotations

import time
from typing import Any

import numpy as np

from auv_msgs_py.ros_runtime.cdr_codecs import (
    JointStateEncoder,
    ThrustArrayEncoder,
    WrenchStampedEncoder,
    encode_float64,
    thrust_joint_state_encoder,
)
from auv_msgs_py.ros_runtime.record_bundle import BUNDLE_QOS_KEY, BUNDLE_TOPIC, BundleEncoder
from auv_msgs_py.ros_runtime.lockstep_gate import PublisherReaders
from auv_msgs_py.ros_runtime.participant import Participant
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from auv_msgs_py.ros_runtime.wire_conventions import wrench_numbers
from auv_msgs_py.topics import topic_name

from ..safety.command_stats import CommandStats
from ..safety.output_guard import GuardedCommand, OutputGuard
from .internal_topics import INTERNAL_TOPIC_KEYS, InternalTopicPlan


class CommandOutputs:
    """Lifecycle publishers and pre-built encoders of the command topics (created at configuration)."""

    def __init__(self, run: Participant, allocation: Any, time_mode: str, cmd_topics: tuple[str, ...],
                 body_frame: str, convention: str, wrench_output: str, internals: bool = True,
                 bundle: bool = False) -> None:
        from geometry_msgs.msg import WrenchStamped
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64, Float64MultiArray, UInt8MultiArray

        out = run.output
        self.pubs: dict[str, Any] = {
            "thruster_forces": out(Float64MultiArray, topic_name("thruster_forces"),
                                   topic_qos("thruster_forces", time_mode), lifecycle=True)}
        self.internals = internals  # publish the law's internals (not in a standard-layout suite run)
        keys = ("commanded_wrench", "thruster_forces_stamped", *(INTERNAL_TOPIC_KEYS if internals else ()))
        #: the bundle's parts of the current command (bundle mode), else None
        self._parts: list[tuple[str, bytes]] | None = [] if bundle else None
        self._bundle = BundleEncoder()
        if bundle:
            self.pubs["record_bundle"] = out(UInt8MultiArray, BUNDLE_TOPIC, topic_qos(BUNDLE_QOS_KEY, time_mode),
                                             lifecycle=True)
        else:
            types = {"commanded_wrench": WrenchStamped}
            for key in keys:
                self.pubs[key] = out(types.get(key, JointState), topic_name(key), topic_qos(key, time_mode),
                                     lifecycle=True)
        self.cmd_pubs = [out(Float64, t, topic_qos("thruster_cmd_thrust", time_mode), lifecycle=True)
                         for t in cmd_topics]
        names = tuple(allocation.names)
        self.convention = convention
        self.guard = OutputGuard(allocation.matrix, allocation.limits, wrench_output)
        self._thrust = ThrustArrayEncoder(names)
        self._wrench = WrenchStampedEncoder(body_frame)
        self._record = thrust_joint_state_encoder(names, body_frame)
        self._internal: dict[tuple[str, tuple[str, ...], str], JointStateEncoder] = {}
        self._plan: InternalTopicPlan | None = None
        self._plan_encoders: list[tuple[Any, JointStateEncoder]] = []
        self.stats = CommandStats(time.monotonic())
        self.guard_events = 0
        self.guard_events_window = 0
        self.last_guard_event = ""

    def publishers(self) -> list[Any]:
        return [*self.pubs.values(), *self.cmd_pubs]

    def gate_requirements(self, graph: Any, recorder: bool, estimator: bool = False) -> list[PublisherReaders]:
        """Lockstep start-up: the simulator (the estimator, the recorder) read thrusters/forces; with
        ``recorder`` every other output has the recorder's reader too (reliable readers of ``graph``'s view)."""
        rec, est = (1 if recorder else 0), (1 if estimator else 0)
        who = "simulator" + (" + estimator" if est else "") + (" + recorder" if rec else "")
        reqs = [PublisherReaders(self.pubs["thruster_forces"], 1 + est + rec, who, graph)]
        if recorder:
            reqs += [PublisherReaders(p, 1, "recorder", graph) for k, p in self.pubs.items() if k != "thruster_forces"]
            reqs += [PublisherReaders(p, 1, "recorder", graph) for p in self.cmd_pubs]
        return reqs

    def destroy(self, node: Any, run: Participant) -> None:
        """Destroy every publisher (lifecycle cleanup); the Participant no longer flushes them."""
        for pub in self.publishers():
            node.destroy_publisher(pub.publisher)
            if pub.publisher in run.outputs:
                run.outputs.remove(pub.publisher)

    def publish_law(self, output: Any, law: str, stamp_ns: int) -> GuardedCommand:
        """Guard and publish a law's ControllerOutput (and its internals unless the guard zeroed it)."""
        cmd = self.guard.guard(output.thrusts, output.tau_c)
        if cmd.event:
            self.guard_events += 1
            self.guard_events_window += 1
            self.last_guard_event = cmd.event
        self._send(cmd, stamp_ns)
        internals = output.internals
        if internals and self.internals and not cmd.zero:
            plan = self._plan
            if plan is None or not plan.matches(law, internals):
                plan = self._plan = InternalTopicPlan(law, internals)
                self._plan_encoders = [(key, self._encoder(key, *plan.labels[key])) for key in plan.labels]
            for (key, encoder), (_key, values) in zip(self._plan_encoders, plan.values(internals)):
                self._emit(key, encoder.encode(values, stamp_ns))
        self._flush()
        return cmd

    def _encoder(self, key: str, labels: tuple[str, ...], frame_id: str) -> JointStateEncoder:
        cache_key = (key, labels, frame_id)
        encoder = self._internal.get(cache_key)
        if encoder is None:
            encoder = self._internal[cache_key] = JointStateEncoder(labels, frame_id=frame_id)
        return encoder

    def publish_zero(self, stamp_ns: int) -> GuardedCommand:
        cmd = self.guard.zero()
        self._send(cmd, stamp_ns)
        self._flush()
        return cmd

    def _emit(self, key: str, data: bytes) -> None:
        """Publish ``data`` on topic ``key``, or add it to this command's bundle."""
        if self._parts is None:
            self.pubs[key].publish(data)
        else:
            self._parts.append((key, data))

    def _flush(self) -> None:
        """Bundle mode: publish this command's bundle (one per command, as thrusters/forces)."""
        if self._parts:
            self.pubs["record_bundle"].publish(self._bundle.encode(self._parts))
            self._parts = []

    def _send(self, cmd: GuardedCommand, stamp_ns: int) -> None:
        f = cmd.thrusts
        pubs = self.pubs
        pubs["thruster_forces"].publish(self._thrust.encode(f))
        wrench = cmd.wrench if self.convention == "NED" else np.array(wrench_numbers(cmd.wrench.tolist(), "ENU"))
        self._emit("commanded_wrench", self._wrench.encode(wrench, stamp_ns))
        self._emit("thruster_forces_stamped", self._record.encode(f, stamp_ns))
        if self.cmd_pubs:
            for pub, value in zip(self.cmd_pubs, f.tolist()):
                pub.publish(encode_float64(value))
        self.stats.record(saturated=cmd.saturated, zero=cmd.zero)
