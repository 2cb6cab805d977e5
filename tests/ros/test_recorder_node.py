"""The recorder node as a process over DDS: what it writes, SIGTERM closes the bag, SIGKILL loses at most ~1 s.

The publisher side is this test process (rclpy, own context) with the suite's lockstep settings
(reliable, keep-all writers as the nodes use them); the recorder is the installed ``recorder_node``
entry point in a private ROS domain.
"""
from __future__ import annotations

import signal
import subprocess
import time
from pathlib import Path
from typing import Any, Callable, Iterator

import numpy as np
import pytest
from rclpy.serialization import serialize_message

from auv_eval.bags.salvage import SalvageWarning, bag_is_closed, readable_bag
from auv_eval.bags.samples import sample_report
from auv_eval.bags.reading import read_raw_messages
from auv_msgs_py import conversions as conv
from auv_msgs_py.cdr import canonical_cdr
from auv_msgs_py.topics import TOPICS, concrete_topics

from ros_process_helpers import VENV_BIN, ros_env, wait_until

pytestmark = pytest.mark.ros
DT_NS = 5_000_000
CLOCK, ODOM, FORCES, FORCES_STAMPED, PATH = (
    TOPICS[k].resolve() for k in ("clock", "odom_true", "thruster_forces", "thruster_forces_stamped", "reference_path"))


class Publisher:
    """A test-side node publishing /clock, true odometry, the path and, like the controller, the
    header-less thrust array followed by its stamped JointState record."""

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.qos import HistoryPolicy

        from auv_msgs_py.qos import qos_profile

        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node("test_publisher", context=self.ctx)
        self.pubs: dict[str, Any] = {}
        for key in ("clock", "odom_true", "thruster_forces", "thruster_forces_stamped", "reference_path"):
            spec = TOPICS[key]
            q = qos_profile(spec.qos)
            if spec.qos in ("lockstep", "clock"):
                q.history = HistoryPolicy.KEEP_ALL
            self.pubs[spec.resolve()] = self.node.create_publisher(spec.msg_class(), spec.resolve(), q)
        self.sent: dict[str, list[bytes]] = {t: [] for t in self.pubs}

    def wait_for_recorder(self, timeout: float = 20.0) -> None:
        assert wait_until(lambda: all(p.get_subscription_count() >= 1 for p in self.pubs.values()), timeout), \
            "the recorder's subscriptions did not match"

    def publish(self, topic: str, msg: Any) -> None:
        from rclpy.serialization import serialize_message

        raw = serialize_message(msg)
        self.pubs[topic].publish(raw)
        self.sent[topic].append(raw)

    def step(self, k: int) -> None:
        t = k * DT_NS
        self.publish(CLOCK, conv.ns_to_clock(t))
        self.publish(ODOM, conv.state_to_odometry(np.linspace(0, 1, 12) + k * 1e-3, t))
        f = np.full(6, k * 1e-3)
        self.publish(FORCES, conv.thrusts_to_float64_multi_array(f))
        self.publish(FORCES_STAMPED, conv.thrusts_to_joint_state(f, t))

    def close(self) -> None:
        import rclpy

        self.node.destroy_node()
        rclpy.shutdown(context=self.ctx)


@pytest.fixture
def publisher(domain_id: int) -> Iterator[Publisher]:
    p = Publisher(domain_id)
    yield p
    p.close()


def start_recorder(bag: Path, domain: int, *params: str) -> subprocess.Popen:
    """The recorder process; ``params``: more 'name:=value' parameters."""
    extra = [a for p in params for a in ("-p", p)]
    return subprocess.Popen([str(VENV_BIN / "recorder_node"), "--ros-args", "-p", f"bag_path:={bag}",
                             "-p", "flush_period:=1.0", *extra], env=ros_env(domain),
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)


def record_then_sigterm(bag: Path, domain: int, publisher: Publisher, publish: Callable[[], None],
                        *params: str) -> tuple[int, str]:
    """Start the recorder, run ``publish`` once it is matched, stop it with SIGTERM: (exit code, output)."""
    rec = start_recorder(bag, domain, *params)
    try:
        publisher.wait_for_recorder()
        publish()
        time.sleep(0.5)
        rec.send_signal(signal.SIGTERM)
        out, _ = rec.communicate(timeout=20)
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    return rec.returncode, out


def test_sigterm_closes_the_bag_with_every_message_stamped_in_simulated_time(
        tmp_path: Path, domain_id: int, publisher: Publisher) -> None:
    bag = tmp_path / "bag"
    n = 400

    def publish() -> None:
        publisher.publish(PATH, conv.eta_samples_to_path(np.ones((4, 6)), np.arange(4) * DT_NS, header_stamp_ns=0))
        for k in range(n):
            publisher.step(k)
            if k % 50 == 0:
                time.sleep(0.005)

    code, out = record_then_sigterm(bag, domain_id, publisher, publish)
    assert code == 0, out
    assert "bag closed" in out
    assert bag_is_closed(bag)
    report = sample_report(bag, DT_NS)
    for topic in (CLOCK, ODOM, FORCES, FORCES_STAMPED):
        assert report[topic].count == n and report[topic].complete, (topic, report[topic])
        assert report[topic].last_ns == (n - 1) * DT_NS
    assert report[PATH].count == 1
    raw = read_raw_messages(bag)
    # header-less thrust arrays: bag time = the stamp of their JointState sibling (step k)
    assert raw[FORCES].timestamps == [k * DT_NS for k in range(n)]
    # payloads: the published values, padding zeroed (= auv_msgs_py.cdr.canonical_cdr)
    for topic, mtype in ((ODOM, "nav_msgs/msg/Odometry"), (FORCES, "std_msgs/msg/Float64MultiArray"),
                         (CLOCK, "rosgraph_msgs/msg/Clock")):
        assert [bytes(d) for d in raw[topic].datas] == [canonical_cdr(b, mtype) for b in publisher.sent[topic]]
    # the per-thruster Float64 records, written from the thrust array (no one publishes them here)
    cmd_topics = concrete_topics(keys=["thruster_cmd_thrust"])
    for topic in cmd_topics:
        assert raw[topic].timestamps == raw[FORCES].timestamps, topic
        assert [bytes(d) for d in raw[topic].datas] == [
            canonical_cdr(serialize_message(conv.thrust_to_float64(k * 1e-3)), "std_msgs/msg/Float64") for k in range(n)]
    assert len(cmd_topics) == 6
    counts = (tmp_path / "bag_counts.json").read_text()
    assert '"closed_cleanly": true' in counts and f'"{ODOM}": {n}' in counts


def test_sigkill_leaves_a_bag_salvaged_up_to_about_one_second_before_the_kill(
        tmp_path: Path, domain_id: int, publisher: Publisher) -> None:
    bag = tmp_path / "bag"
    rec = start_recorder(bag, domain_id)
    sent_at: list[float] = []
    try:
        publisher.wait_for_recorder()
        t0 = time.monotonic()
        k = 0
        while time.monotonic() - t0 < 3.5:
            publisher.step(k)
            sent_at.append(time.monotonic())
            k += 1
            time.sleep(0.002)
        t_kill = time.monotonic()
        rec.send_signal(signal.SIGKILL)
        rec.wait(timeout=10)
    finally:
        if rec.poll() is None:
            rec.kill()
            rec.wait()
    assert not bag_is_closed(bag)
    with pytest.warns(SalvageWarning):
        salvaged = readable_bag(bag)
    report = sample_report(salvaged, DT_NS)
    clock = report[CLOCK]
    assert clock.complete and clock.first_ns == 0
    kept = clock.count
    lost_s = t_kill - sent_at[kept - 1] if kept else float("inf")
    older_than_1_2s = sum(1 for t in sent_at if t < t_kill - 1.2)
    assert kept >= older_than_1_2s, f"kept {kept} steps, but {older_than_1_2s} were published > 1.2 s before the kill"
    print(f"kill: kept {kept} of {len(sent_at)} steps, lost the last {lost_s:.2f} s")
    assert lost_s <= 1.2
    for topic in (ODOM, FORCES, FORCES_STAMPED):
        assert report[topic].count == kept and report[topic].complete


def test_a_missing_bag_path_is_a_one_line_configuration_error(domain_id: int) -> None:
    proc = subprocess.run([str(VENV_BIN / "recorder_node"), "--ros-args", "-p", "flush_period:=1.0"],
                          env=ros_env(domain_id), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().splitlines()[-1] == (
        "recorder_node: configuration error: parameter bag_path is required (a directory that does not exist yet)")
    assert "Traceback" not in proc.stderr


def test_an_unreadable_message_is_counted_and_skipped_and_recording_goes_on(
        tmp_path: Path, domain_id: int, publisher: Publisher) -> None:
    """A payload that is not plain CDR (encapsulation 0x0007) or too short for its stamp is not
    written and does not stop the recorder: counted per topic in the counts file's ``rejected``."""
    bag = tmp_path / "bag"
    n = 50

    def publish() -> None:
        for k in range(n):
            publisher.step(k)
            if k == 10:
                publisher.pubs[ODOM].publish(b"\x00\x07\x00\x00" + bytes(40))  # not plain CDR
                publisher.pubs[ODOM].publish(b"\x00\x01\x00\x00\x01")  # too short for a stamp

    code, out = record_then_sigterm(bag, domain_id, publisher, publish)
    assert code == 0, out
    assert "message not recorded" in out
    import json

    counts = json.loads((tmp_path / "bag_counts.json").read_text())
    assert counts["rejected"] == {ODOM: 2}
    assert counts["written"][ODOM] == n and counts["received"][ODOM] == n + 2  # received = written + rejected
    assert sample_report(bag, DT_NS)[ODOM].complete


def test_live_port_streams_what_the_recorder_writes_to_a_websocket_client(
        tmp_path: Path, domain_id: int, publisher: Publisher) -> None:
    """recorder_node -p live_port:=P: a Foxglove WebSocket client (subprotocol foxglove.sdk.v1) gets
    the true odometry and, with the scenario's recording.tf, the /tf written from it (same bytes as
    the bag), plus the latched path and /tf_static."""
    import json
    import socket
    import struct

    from websockets.sync.client import connect

    from auv_eval.experiment.scenario import resolve_scenario, write_resolved
    from auv_msgs_py.ros_runtime.cdr_codecs import TfEncoder

    scenario = write_resolved(resolve_scenario("paper_ideal", "default"), tmp_path / "scenario.yaml")
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    bag = tmp_path / "bag"
    got: dict[str, list[tuple[int, bytes]]] = {}
    n = 100

    def publish_and_receive() -> None:
        with connect(f"ws://127.0.0.1:{port}", subprotocols=["foxglove.sdk.v1"], open_timeout=10) as ws:
            channels: dict[int, str] = {}
            while len(channels) < 6:
                doc = json.loads(ws.recv(timeout=10))
                if doc["op"] == "advertise":
                    channels.update({c["id"]: c["topic"] for c in doc["channels"]})
            ws.send(json.dumps({"op": "subscribe", "subscriptions": [{"id": c, "channelId": c} for c in channels]}))
            time.sleep(0.3)
            publisher.publish(PATH, conv.eta_samples_to_path(np.ones((4, 6)), np.arange(4) * DT_NS, header_stamp_ns=0))
            for k in range(n):
                publisher.step(k)
            deadline = time.monotonic() + 20
            while time.monotonic() < deadline and (len(got.get("/tf", [])) < n or PATH not in got):
                try:
                    frame = ws.recv(timeout=1)
                except TimeoutError:
                    continue
                if isinstance(frame, bytes) and frame[0] == 0x01:
                    sub, stamp = struct.unpack_from("<IQ", frame, 1)
                    got.setdefault(channels[sub], []).append((stamp, bytes(frame[13:])))

    code, out = record_then_sigterm(bag, domain_id, publisher, publish_and_receive, f"scenario_file:={scenario}",
                                    f"live_port:={port}")
    assert code == 0, out
    assert [t for t, _ in got[ODOM]] == [k * DT_NS for k in range(n)]
    encoder = TfEncoder(TOPICS["odom_true"].frame_id, TOPICS["odom_true"].child_frame_id)
    assert [d for _, d in got["/tf"]] == [encoder.encode(raw) for raw in publisher.sent[ODOM]]
    assert got["/tf_static"][0][1] == encoder.static(0) and got[PATH]
    recorded = read_raw_messages(bag)
    assert [bytes(d) for d in recorded["/tf"].datas] == [d for _, d in got["/tf"]]
