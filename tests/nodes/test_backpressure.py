"""A keep-all lockstep output does not crash when a reader stops taking: publishing waits
(back-pressure) and gives up with exit code 3 (NodeExit naming the topic) after ``patience`` s.

Measured with these wheels: a reliable keep-all reader holds 5 000 untaken samples (Fast DDS's
default resource limit) and a writer fails a write after 10 000 unacknowledged ones; the samples a
full reader refused are not repaired later, so a reader (the recorder) must keep up or raise its
limits. The nodes turn that into a loud stop instead of a silent loss or a traceback.
"""
from __future__ import annotations

import time

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message

from auv_msgs_py.ros_runtime.node_main import EXIT_LOCKSTEP_TIMEOUT, NodeExit
from auv_msgs_py.ros_runtime.participant import BackpressureOutput
from auv_msgs_py.ros_runtime.qos_profiles import topic_qos
from node_test_helpers import Peer, wait_readers

pytestmark = pytest.mark.ros


def test_full_reader_queue_blocks_then_gives_up(peer) -> None:
    writer = Peer("writer")
    try:
        qos = topic_qos("odom_true", "lockstep")
        taken: list[bytes] = []
        peer.node.create_subscription(Odometry, "/bp", taken.append, qos, raw=True)  # not spun: takes nothing
        out = BackpressureOutput(writer.node.create_publisher(Odometry, "/bp", qos), patience=0.6)
        wait_readers(writer, out)
        data = bytes(serialize_message(Odometry()))
        published = 0
        with pytest.raises(NodeExit) as err:
            for _ in range(20_000):
                started = time.monotonic()
                out.publish(data)
                published += 1
        assert time.monotonic() - started >= 0.6  # the last write waited out its patience
        assert err.value.code == EXIT_LOCKSTEP_TIMEOUT and "/bp" in err.value.message
        assert published >= 5000  # the reader's queue really was full
        peer.spin_until(lambda: len(taken) >= 5000, 20.0, "the reader's queue")
    finally:
        writer.close()
