"""The controller -> recorder record bundle (ros_runtime.record_bundle) is a std_msgs/UInt8MultiArray
that rclpy reads back part by part, and its parts come back byte for byte."""
from __future__ import annotations

import numpy as np
import pytest
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import MultiArrayDimension, UInt8MultiArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.ros_runtime.record_bundle import BundleEncoder, decode_bundle

PARTS = [("commanded_wrench", serialize_message(conv.wrench_to_wrench_stamped(np.arange(6.0), 5_000_000))),
         ("thruster_forces_stamped", bytes(range(37))), ("empty", b"")]


def test_rclpy_reads_the_bundle_as_a_uint8_multi_array() -> None:
    msg = deserialize_message(BundleEncoder().encode(PARTS), UInt8MultiArray)
    assert [(d.label, d.size, d.stride) for d in msg.layout.dim] == [(k, len(p), len(p)) for k, p in PARTS]
    assert msg.layout.data_offset == 0 and bytes(msg.data) == b"".join(p for _k, p in PARTS)


def test_parts_come_back_byte_for_byte_from_ours_and_from_rclpy_serialization() -> None:
    assert decode_bundle(BundleEncoder().encode(PARTS)) == PARTS
    msg = UInt8MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=k, size=len(p), stride=len(p)) for k, p in PARTS]
    msg.data = b"".join(p for _k, p in PARTS)
    assert decode_bundle(serialize_message(msg)) == PARTS


@pytest.mark.parametrize("raw", [b"", b"\x00\x01\x00\x00", b"\x00\x00\x00\x00" + bytes(12),
                                 BundleEncoder().encode(PARTS)[:-1]])
def test_a_malformed_bundle_is_a_value_error(raw: bytes) -> None:
    with pytest.raises(ValueError):
        decode_bundle(raw)
