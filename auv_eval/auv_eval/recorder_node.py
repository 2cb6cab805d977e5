"""Bag recorder node: every suite topic, raw, into a rosbag2 MCAP bag stamped with simulated time.

Why its own recorder: ``ros2 bag`` / rosbag2_py are not available from PyPI, and the suite's bags
must be ordered by simulated time so that a lockstep run over DDS gives the same bag as the
in-process runner. Each message is taken serialized (``raw=True``), its padding zeroed
(auv_msgs_py.cdr_layout.CanonicalBytes: the canonical bytes of auv_msgs_py.cdr, as the runner's bag
writer writes them) and stored with bag time = ``header.stamp``; ``Clock.clock`` for /clock; for the
header-less Float64MultiArray / Float64 commands the stamp of the JointState thrust record their
publisher sends with them, paired by DDS publication sequence number (recording/sequence_pairing.py),
or without such a sibling the /clock value current when they were published, matched by DDS
source timestamps to /clock and the true odometry (recording/clock_association.py). The
per-thruster Float64 records (gz-style ``cmd_thrust`` topics, when the layout has them) are written
from each thrusters/forces message, one per thruster with its value (the controller publishes the
same values on both; a suite controller no longer sends them over DDS: six deliveries per step that
no suite node reads), paired like the array. With the
scenario's ``recording.tf`` on, /tf_static (once) and /tf (per sample) are written from each true
odometry message (ros_runtime.cdr_codecs.TfEncoder: the bytes the simulator publishes where tf2_msgs
exists; it is not among the ROS wheels on PyPI, so the recorder does not subscribe to them). A
suite controller sends the topics only the recorder reads as one message per step on
controller/records (ros_runtime.record_bundle); each part is handled as if it had arrived on its own
topic, with the bundle's DDS source timestamp and publication sequence number (one bundle per
thrusters/forces message, so the sequence pairing is unchanged).

Namespace: the node starts in /auv unless ``-r __ns:=/NAME`` (a launch ``namespace``) moves it, and
records the suite's topics of its namespace (relative names, topics.node_topics); the bag's topic
names are the resolved ones (``/auv/odometry/true``; remapping applies), /clock and /diagnostics global.

Parameters: ``bag_path`` (required, must not exist), ``scenario_file`` (a resolved scenario: its
``simulation.time_mode``: realtime odometry is best-effort; the topics of its ``recording`` layout,
Scenario.topic_keys, with its vehicle's thruster names for the per-thruster topics; its
``recording.compression`` and ``recording.tf``; without one, every topic of the table, zstd),
``time_mode`` (overrides the file),
``flush_period`` (1.0 s: MCAP chunk close period = what a SIGKILL can lose), ``counts_file``
(default ``<bag>_counts.json``, rewritten at every flush; it also keeps the publisher's wall time
of the first and last /clock, ``clock_source_first_ns`` / ``clock_source_last_ns``, for speed
measurements, and ``bundles_received`` / ``bundle_parts_received``: the controller's record bundles
and the records they carried, counted under their topics in ``received``), ``record_diagnostics`` (true; /diagnostics carries the nodes' health messages,
whose number depends on the nodes, not on the simulation), ``batch_period`` (0.005 s; with the
process niceness DEFAULT_NICENESS it keeps the recorder off the lockstep critical path),
``live_port`` (0 = off: a Foxglove WebSocket server on 127.0.0.1:PORT streaming what it records of
the live view's topics, auv_eval.live_view; needs foxglove-sdk; run the graph in realtime mode to
watch it at the pace of the wall clock).
SIGINT / SIGTERM: take what DDS still holds, close the bag (summary + metadata.yaml), write the
counts, exit 0. A message it cannot read (not plain CDR, truncated) is not written and does not stop
the recording: it is counted under ``rejected`` in the counts file, with one warning per topic.
"""
from __future__ import annotations

import os
import signal
import struct
import sys
import time
from pathlib import Path
from typing import Any, Callable

import rclpy
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rosbags.serde.errors import SerdeError

from auv_msgs_py.cdr_layout import CanonicalBytes, leading_time_ns
from auv_msgs_py.qos import qos_settings
from auv_msgs_py.recording_layout import RecordingConfig
from auv_msgs_py.ros_runtime.cdr_codecs import ThrustArrayDecoder, TfEncoder, encode_float64
from auv_msgs_py.ros_runtime.record_bundle import BUNDLE_QOS_KEY, BUNDLE_TOPIC, decode_bundle
from auv_msgs_py.ros_runtime.ros_arguments import refuse_undeclared
from auv_msgs_py.topics import DEFAULT_NAMESPACE, TF_KEYS, THRUSTER_NAMES, TOPICS, TopicSpec, node_topics

from .bags.writer import DEFAULT_FLUSH_PERIOD_S, BagWriter, counts_path_for
from .experiment.scenario import read_resolved
from .recording.clock_association import ClockAssociation
from .recording.sequence_pairing import SequencePairing


#: Message types whose payload starts with a Time (header.stamp or Clock.clock).
HEADERLESS_TYPES = frozenset({"std_msgs/msg/Float64MultiArray", "std_msgs/msg/Float64"})
#: The per-thruster command records' type (written from the thrust vector).
FLOAT64 = "std_msgs/msg/Float64"
#: Stamped topics that, like /clock, the simulator publishes at the start of each step: references
#: for the bag time of header-less messages (recording/clock_association.py).
STEP_REFERENCE_KEYS = frozenset({"odom_true"})
#: Header-less topic key -> the stamped topic its publisher sends with it every step (same forces):
#: bag time by publication sequence number (recording/sequence_pairing.py).
HEADERLESS_SIBLINGS = {"thruster_forces": "thruster_forces_stamped", "thruster_cmd_thrust": "thruster_forces_stamped"}
#: Sleep after a wake-up that took messages (s): batches several lockstep steps per wake-up.
DEFAULT_BATCH_PERIOD_S = 0.005
#: Scheduling niceness the process adds before ROS starts (so the DDS threads inherit it; environment
#: AUV_RECORDER_NICENESS overrides, 0 = none): on a small machine the lockstep critical path goes
#: first and the recorder uses the idle time (its keep-all readers hold what it has not taken yet).
DEFAULT_NICENESS = 10
#: After a stop request, keep taking until DDS has been quiet this long (s) ...
DRAIN_QUIET_S = 0.3
#: ... but no longer than this (s; a niced recorder on a busy machine may be seconds behind).
DRAIN_MAX_S = 15.0


def subscription_qos(spec: TopicSpec, realtime: bool) -> QoSProfile:
    """Reader QoS compatible with the publisher's profile and never dropping: keep-all history."""
    s = qos_settings(spec.qos_key(realtime))
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL,
        depth=s.depth,
        reliability=ReliabilityPolicy.RELIABLE if s.reliability == "reliable" else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if s.durability == "transient_local" else DurabilityPolicy.VOLATILE,
    )


def recording_of(scenario_file: str) -> RecordingConfig:
    """The ``recording`` section of a resolved scenario file (its defaults when no file)."""
    return read_resolved(scenario_file).recording if scenario_file else RecordingConfig()


class RecorderNode(Node):
    """Subscribes to the suite's topics and writes them to one bag; ``take_available`` in a loop, ``close()`` once.

    Messages are taken with a wait set of the node's own (no executor): per wake-up every ready
    subscription is drained, /clock first. rclpy's SingleThreadedExecutor needed about twice the
    CPU per message here (4.3 s against 2.5 s for ~40 000-50 000 messages at ~17 per lockstep
    step), CPU the lockstep critical path needs on a small machine. The node has no parameter
    services (nothing to set at run time).
    """

    def __init__(self, **kwargs: Any) -> None:
        kwargs.setdefault("start_parameter_services", False)
        kwargs.setdefault("namespace", DEFAULT_NAMESPACE)
        super().__init__("recorder", **kwargs)
        bag_path = self.declare_parameter("bag_path", "").value
        scenario_file = self.declare_parameter("scenario_file", "").value
        time_mode = self.declare_parameter("time_mode", "").value
        flush_period = float(self.declare_parameter("flush_period", DEFAULT_FLUSH_PERIOD_S).value)
        counts_file = self.declare_parameter("counts_file", "").value
        record_diagnostics = bool(self.declare_parameter("record_diagnostics", True).value)
        self.batch_period = float(self.declare_parameter("batch_period", DEFAULT_BATCH_PERIOD_S).value)
        live_port = int(self.declare_parameter("live_port", 0).value)
        refuse_undeclared(self)
        if not bag_path:
            raise ValueError("parameter bag_path is required (a directory that does not exist yet)")
        scenario = read_resolved(scenario_file) if scenario_file else None
        recording = scenario.recording if scenario is not None else RecordingConfig()
        if not time_mode:
            time_mode = scenario.simulation.time_mode if scenario is not None else "lockstep"
        if time_mode not in ("lockstep", "realtime"):
            raise ValueError(f"parameter time_mode must be lockstep or realtime, got {time_mode!r}")
        realtime = time_mode == "realtime"

        self.live: Any = None
        if live_port:
            from .live_view import LiveView, LiveViewUnavailable

            try:
                self.live = LiveView(live_port, prefix=self.get_namespace())
            except LiveViewUnavailable as exc:
                raise ValueError(str(exc)) from None
        Path(bag_path).parent.mkdir(parents=True, exist_ok=True)
        self.writer = BagWriter(bag_path, flush_period, counts_file or counts_path_for(bag_path),
                                recording.compression)
        if self.live is not None:
            self.writer.observer = self.live.forward
        self._clock: ClockAssociation[tuple[str, bytes]] = ClockAssociation()
        # one pairing per stamped sibling; items are (source timestamp, topic, payload)
        self._pairing: dict[str, SequencePairing[tuple[int, str, bytes]]] = {}
        self._unpaired_topics: set[str] = set()
        self._canonical = CanonicalBytes()
        self.messages_taken = 0
        self._closed = False

        # a scenario's layout and vehicle (recording section: what its nodes publish); else every topic
        topics = node_topics(tuple(t.name for t in scenario.vehicle.thrusters), keys=scenario.topic_keys) \
            if scenario is not None else node_topics()
        topics = {n: s for n, s in topics.items() if s.key not in TF_KEYS and (record_diagnostics or s.key != "diagnostics")}
        self._tf: TfEncoder | None = None
        if recording.tf:
            self._tf = TfEncoder(TOPICS["odom_true"].frame_id, TOPICS["odom_true"].child_frame_id)
            for key in TF_KEYS:
                self.writer.add_topic(TOPICS[key].resolve(self.get_namespace()), TOPICS[key].msg_type, TOPICS[key].qos_key(realtime))
        recorded_keys = {s.key for s in topics.values()}
        for sibling in set(HEADERLESS_SIBLINGS.values()) & recorded_keys:
            self._pairing[sibling] = SequencePairing()
        # /clock and the stamped siblings first: held header-less messages are released by them.
        first = {"clock", *HEADERLESS_SIBLINGS.values()}
        order = sorted(topics, key=lambda n: topics[n].key not in first)
        self._entries: list[tuple[Any, Any, Callable[[bytes, Any], None]]] = []
        # the per-thruster Float64 records are written from the thrust vector (thruster order), not taken
        self._derived_cmd: list[str] = []
        self._thrusts: ThrustArrayDecoder | None = None
        if "thruster_forces" in recorded_keys:
            for relative in [n for n in order if topics[n].key == "thruster_cmd_thrust"]:
                spec = topics.pop(relative)
                name = self.resolve_topic_name(relative)
                self.writer.add_topic(name, spec.msg_type, spec.qos_key(realtime))
                self._derived_cmd.append(name)
            order = [n for n in order if n in topics]
            self._thrusts = ThrustArrayDecoder(t.name for t in scenario.vehicle.thrusters) \
                if scenario is not None else ThrustArrayDecoder(THRUSTER_NAMES)
        by_key: dict[str, Callable[[bytes, Any], None]] = {}
        for relative in order:
            spec = topics[relative]
            sub = self.create_subscription(spec.msg_class(), relative, _unused_callback,
                                           subscription_qos(spec, realtime), raw=True)
            name = sub.topic_name  # resolved in the namespace, remaps applied: the bag's topic name
            self.writer.add_topic(name, spec.msg_type, spec.qos_key(realtime))
            self._entries.append((sub, sub.handle, self._handler_for(name, spec)))
            by_key[spec.key] = self._entries[-1][2]
        from std_msgs.msg import UInt8MultiArray

        # the controller sends bundles in lockstep only: the lockstep reader QoS of their topic
        bundle_sub = self.create_subscription(UInt8MultiArray, BUNDLE_TOPIC, _unused_callback,
                                              subscription_qos(TOPICS[BUNDLE_QOS_KEY], False), raw=True)

        extra = self.writer.extra

        def bundle(data: bytes, info: Any) -> None:
            parts = decode_bundle(data)
            extra["bundles_received"] = extra.get("bundles_received", 0) + 1
            extra["bundle_parts_received"] = extra.get("bundle_parts_received", 0) + len(parts)
            for key, part in parts:
                handler = by_key.get(key)
                if handler is not None:  # a part the layout does not record
                    handler(part, info)

        self._entries.insert(0, (bundle_sub, bundle_sub.handle, bundle))
        self._wait_set = _rclpy.WaitSet(len(self._entries), 0, 0, 0, 0, 0, self.context.handle)
        self.get_logger().info(
            f"recording {len(topics)} topics of {self.get_namespace()} ({time_mode}) to {bag_path}, "
            f"chunk flush every {flush_period:g} s")

    def _handler_for(self, name: str, spec: TopicSpec) -> Callable[[bytes, Any], None]:
        msg_type = spec.msg_type
        writer = self.writer
        clock = self._clock
        canonical = self._canonical

        def stamped(data: bytes, _info: Any) -> None:
            writer.count_received(name)
            writer.write(name, leading_time_ns(data), canonical(data, msg_type, name))

        extra = writer.extra

        def clock_msg(data: bytes, info: Any) -> None:
            writer.count_received(name)
            t = leading_time_ns(data)
            source = info["source_timestamp"]
            writer.write(name, t, canonical(data, msg_type, name))
            if "clock_source_first_ns" not in extra:
                extra["clock_source_first_ns"] = source
            extra["clock_source_last_ns"] = source
            for stamp, (topic, payload) in clock.add_clock(source, t):
                writer.write(topic, stamp, payload)

        derived = self._derived_cmd if spec.key == "thruster_forces" else []
        thrusts = self._thrusts

        def records(data: bytes) -> list[tuple[str, bytes]]:
            """This message's (topic, canonical bytes), and with the thrust vector the per-thruster records."""
            out = [(name, canonical(data, msg_type, name))]
            if derived:
                out += [(topic, canonical(encode_float64(value), FLOAT64, topic))
                        for topic, value in zip(derived, thrusts.decode(data))]
            return out

        def headerless(data: bytes, info: Any) -> None:
            writer.count_received(name)
            source = info["source_timestamp"]
            for record in records(data):
                for stamp, (topic, payload) in clock.add_item(source, record):
                    writer.write(topic, stamp, payload)

        pairing = self._pairing.get(HEADERLESS_SIBLINGS.get(spec.key, ""))
        unpaired = self._unpaired_topics

        def headerless_paired(data: bytes, info: Any) -> None:
            if name in unpaired:
                headerless(data, info)
                return
            writer.count_received(name)
            source, sequence = info["source_timestamp"], info["publication_sequence_number"]
            for topic, payload in records(data):  # derived records: the same step, so the same number
                for stamp, (_source, t, p) in pairing.add_item(sequence, (source, topic, payload)):
                    writer.write(t, stamp, p)
            if pairing.overflowing:
                self._give_up_pairing(pairing)

        own_pairing = self._pairing.get(spec.key)

        def sibling(data: bytes, info: Any) -> None:
            writer.count_received(name)
            t = leading_time_ns(data)
            writer.write(name, t, canonical(data, msg_type, name))
            for stamp, (_source, topic, payload) in own_pairing.add_sibling(info["publication_sequence_number"], t):
                writer.write(topic, stamp, payload)

        tf, (tf_topic, tf_static_topic) = self._tf, (TOPICS[key].resolve() for key in TF_KEYS)

        def step_reference(data: bytes, info: Any) -> None:
            writer.count_received(name)
            t = leading_time_ns(data)
            writer.write(name, t, canonical(data, msg_type, name))
            if tf is not None:
                if not writer.counter.written[tf_static_topic]:
                    writer.write(tf_static_topic, t, tf.static(t))
                writer.write(tf_topic, t, tf.encode(data))
            for stamp, (topic, payload) in clock.add_reference(name, info["source_timestamp"], t):
                writer.write(topic, stamp, payload)

        if spec.key == "clock":
            return clock_msg
        if spec.key in STEP_REFERENCE_KEYS:
            return step_reference
        if own_pairing is not None:
            return sibling
        if msg_type in HEADERLESS_TYPES:
            return headerless_paired if pairing is not None else headerless
        return stamped

    def _give_up_pairing(self, pairing: SequencePairing[tuple[int, str, bytes]]) -> None:
        """No sibling for many items: match those topics by time from now on (clock_association)."""
        for source, topic, payload in pairing.take_unpaired():
            self._unpaired_topics.add(topic)
            for stamp, (t, p) in self._clock.add_item(source, (topic, payload)):
                self.writer.write(t, stamp, p)
        self.get_logger().warning(
            f"no stamped sibling for {sorted(self._unpaired_topics)}: their bag times now come from /clock")

    def take_available(self, timeout_s: float) -> int:
        """Wait up to ``timeout_s`` for data, then take everything ready; returns the number taken."""
        ws = self._wait_set
        ws.clear_entities()
        for _sub, handle, _h in self._entries:
            ws.add_subscription(handle)
        ws.wait(int(timeout_s * 1e9))
        ready = ws.get_ready_entities("subscription")
        if not ready:
            return 0
        n = 0
        for sub, handle, handler in self._entries:
            if handle.pointer in ready:
                msg_type = sub.msg_type
                while (taken := handle.take_message(msg_type, True)) is not None:
                    try:
                        handler(taken[0], taken[1])
                    except UNREADABLE_PAYLOAD as exc:  # count it, keep recording the rest
                        self._reject(sub.topic_name, exc)
                    n += 1
        self.messages_taken += n
        return n

    def _reject(self, topic: str, exc: Exception) -> None:
        """A message that cannot be recorded (not plain CDR, too short for its stamp): counted in the
        counts file's ``rejected``, warned about once per topic, never written."""
        rejected = self.writer.counter.rejected
        rejected[topic] = rejected.get(topic, 0) + 1
        if rejected[topic] == 1:
            self.get_logger().warning(f"{topic}: message not recorded ({exc}); further ones are only counted")

    def close(self) -> dict[str, int]:
        """Write held header-less messages, close the bag, log and return the per-topic counts."""
        if self._closed:
            return dict(self.writer.counter.written)
        self._closed = True
        for pairing in self._pairing.values():
            for source, topic, payload in pairing.take_unpaired():
                for stamp, (t, p) in self._clock.add_item(source, (topic, payload)):
                    self.writer.write(t, stamp, p)
        for stamp, (topic, payload) in self._clock.release_all():
            self.writer.write(topic, stamp, payload)
        written = self.writer.close()
        if self.live is not None:
            self.live.close()
        received = self.writer.counter.received
        lines = [f"  {n}: {received[n]}" for n in sorted(received)]
        self.get_logger().info(
            f"bag closed: {self.writer.path} ({sum(written.values())} messages, "
            f"{self.writer.chunks_closed} periodic chunk flushes, {time.process_time():.2f} s CPU)\n"
            + "\n".join(lines))
        return written


#: What reading a malformed payload raises (stamp: ValueError; canonical CDR: rosbags' SerdeError,
#: struct.error or IndexError on a truncated buffer): such a message is counted and skipped.
UNREADABLE_PAYLOAD: tuple[type[Exception], ...] = (ValueError, IndexError, struct.error, SerdeError)


def _unused_callback(_msg: Any) -> None:
    """Subscriptions need a callback; the recorder takes messages itself (RecorderNode.take_available)."""


def record_until(node: RecorderNode, stop: Callable[[], bool], batch_period: float = 0.0) -> None:
    """Take messages until ``stop()`` is true, flushing chunks on the wall-clock period.

    ``batch_period`` > 0: after a wake-up that took messages, sleep that long before waiting again,
    so that the messages of several steps are taken in one go (the keep-all readers hold them)
    instead of one wake-up per message competing with the lockstep critical path for the CPU.
    """
    while not stop():
        if node.take_available(0.05) and batch_period > 0:
            time.sleep(batch_period)
        node.writer.maybe_flush()


def drain(node: RecorderNode) -> None:
    """Take what DDS still holds: until no message arrived for DRAIN_QUIET_S (at most DRAIN_MAX_S)."""
    start = last_change = time.monotonic()
    while time.monotonic() - start < DRAIN_MAX_S:
        if node.take_available(0.02):
            last_change = time.monotonic()
        elif time.monotonic() - last_change >= DRAIN_QUIET_S:
            break


EXIT_OK, EXIT_RUNTIME_ERROR, EXIT_CONFIG_ERROR = 0, 1, 2


def _profiled(run: Callable[[], Any]) -> None:
    """``run()``, under cProfile when AUV_NODE_PROFILE names a directory (as the suite's other nodes:
    auv_msgs_py.ros_runtime.node_main): statistics to ``DIR/recorder_node.prof``."""
    directory = os.environ.get("AUV_NODE_PROFILE", "")
    if not directory:
        run()
        return
    import cProfile

    profiler = cProfile.Profile(time.thread_time) if os.environ.get("AUV_NODE_PROFILE_CPU") else cProfile.Profile()
    try:
        profiler.runcall(run)
    finally:
        os.makedirs(directory, exist_ok=True)
        profiler.dump_stats(os.path.join(directory, "recorder_node.prof"))


def main(args: list[str] | None = None) -> int:
    """Entry point ``recorder_node``: record until SIGINT/SIGTERM, then close the bag cleanly.

    ``--help``: this module's description, exit 0. Exit codes: 0 bag closed; 2 bad parameter (one
    line on stderr); 1 unexpected error (the bag is still closed if it was opened).
    """
    argv = sys.argv[1:] if args is None else list(args)
    if "--ros-args" in argv:
        own = argv[: argv.index("--ros-args")]
    else:
        own = argv
    if "-h" in own or "--help" in own:
        print(f"usage: recorder_node --ros-args -p bag_path:=DIR [-p name:=value ...]\n\n{__doc__}")
        return EXIT_OK
    stop: list[int] = []

    def on_signal(signum: int, _frame: Any) -> None:
        stop.append(signum)

    niceness = int(os.environ.get("AUV_RECORDER_NICENESS", DEFAULT_NICENESS))
    if niceness > 0:
        os.nice(niceness)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except Exception as exc:  # noqa: BLE001 - rcl's error for malformed --ros-args
        print(f"recorder_node: configuration error: {exc}", file=sys.stderr)
        return EXIT_CONFIG_ERROR
    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    node: RecorderNode | None = None
    status = 0
    try:
        try:
            node = RecorderNode()
        except ValueError as exc:  # ConfigError included
            print(f"recorder_node: configuration error: {exc}", file=sys.stderr)
            return EXIT_CONFIG_ERROR
        _profiled(lambda: (record_until(node, lambda: bool(stop), node.batch_period), drain(node)))
    except Exception as exc:  # noqa: BLE001 - report, still close the bag below
        print(f"recorder_node: {type(exc).__name__}: {exc}", file=sys.stderr)
        status = EXIT_RUNTIME_ERROR
    finally:
        if node is not None:
            node.close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return status


if __name__ == "__main__":
    sys.exit(main())
