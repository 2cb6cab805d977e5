"""Read ``header.stamp`` (or ``Clock.clock``) straight from serialized CDR bytes, without deserializing.

Every stamped message of the suite (Odometry, WrenchStamped, JointState, Path) starts with
``std_msgs/Header`` whose first field is ``builtin_interfaces/Time``; ``rosgraph_msgs/Clock`` starts
with a Time as well. In CDR the payload follows a 4-byte encapsulation header (byte 1: 0x00
big-endian, 0x01 little-endian), so the stamp is ``int32 sec, uint32 nanosec`` at offset 4. This
costs about a microsecond per message, which is what lets the recorder keep up with lockstep.
"""
from __future__ import annotations

import struct

_LE = struct.Struct("<iI")
_BE = struct.Struct(">iI")
_NS = 1_000_000_000


def leading_time_ns(data: bytes | memoryview) -> int:
    """Nanoseconds of the Time at the start of a CDR payload (header.stamp or Clock.clock).

    ValueError if the buffer is too short or the encapsulation is not plain CDR.
    """
    if len(data) < 12:
        raise ValueError(f"CDR payload of {len(data)} bytes is too short to hold a stamp")
    kind = data[1]
    if data[0] != 0 or kind not in (0, 1):
        raise ValueError(f"unsupported CDR encapsulation {bytes(data[:2]).hex()}")
    sec, nanosec = (_LE if kind == 1 else _BE).unpack_from(data, 4)
    return sec * _NS + nanosec


__all__ = ["leading_time_ns"]
