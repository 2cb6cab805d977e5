"""One message per lockstep step from the controller to the recorder: the serialized messages of the
topics only the recorder reads in a suite run (commanded wrench, stamped thrust record, the law's
internals), each under its topic key, as one std_msgs/UInt8MultiArray on ``controller/records``.

Why: in a suite run those four to six topics have no other reader, and every DDS write costs the
controller ~40 us of CPU (py-spy: publishing was 64 % of its active time) and the recorder a take
and a listener wake-up; one bundle per step instead of 2 + internals separate writes cut the
controller's CPU per step (bench_lockstep, README). The recorder writes each part to its own topic
with the bytes it would have received (bag records unchanged). Layout: ``layout.dim[i]`` =
(label = topic key, size = stride = bytes of part i), ``data_offset`` 0, ``data`` = the parts in
order. A controller outside a suite run (no recorder, realtime, the drop-in) publishes the topics
themselves (controller parameter ``record_bundle``).
"""
from __future__ import annotations

import struct
from typing import Sequence

#: Node-relative topic name and type of the bundle (not a topic of the contract table: no bag holds it).
BUNDLE_TOPIC = "controller/records"
BUNDLE_TYPE = "std_msgs/msg/UInt8MultiArray"
#: The bundle travels with the QoS of thrusters/forces (one bundle per command, lockstep only).
BUNDLE_QOS_KEY = "thruster_forces"

_U32 = struct.Struct("<I")
_HEADER = b"\x00\x01\x00\x00"  # CDR, little endian


def _label(key: str) -> bytes:
    """The CDR string of ``key`` padded to 4 bytes (the size that follows is a uint32)."""
    text = key.encode() + b"\x00"
    return _U32.pack(len(text)) + text + b"\x00" * (-len(text) % 4)


class BundleEncoder:
    """Serialized UInt8MultiArray of (key, bytes) parts; the label bytes of each key built once."""

    def __init__(self) -> None:
        self._labels: dict[str, bytes] = {}

    def encode(self, parts: Sequence[tuple[str, bytes]]) -> bytes:
        labels = self._labels
        out = [_HEADER, _U32.pack(len(parts))]
        total = 0
        for key, data in parts:
            label = labels.get(key)
            if label is None:
                label = labels[key] = _label(key)
            size = _U32.pack(len(data))
            out += (label, size, size)
            total += len(data)
        out += (_U32.pack(0), _U32.pack(total), *(data for _key, data in parts))
        return b"".join(out)


def decode_bundle(raw: bytes) -> list[tuple[str, bytes]]:
    """The (key, bytes) parts of a bundle; ValueError if it is not one."""
    try:
        if raw[:4] != _HEADER:
            raise ValueError("not a little-endian CDR message")
        (count,) = _U32.unpack_from(raw, 4)
        p = 8
        heads: list[tuple[str, int]] = []
        for _ in range(count):
            (n,) = _U32.unpack_from(raw, p)
            key = raw[p + 4:p + 3 + n].decode()
            p += 4 + n + (-n % 4)
            size, _stride = struct.unpack_from("<II", raw, p)
            p += 8
            heads.append((key, size))
        _offset, total = struct.unpack_from("<II", raw, p)
        p += 8
    except (struct.error, UnicodeDecodeError) as exc:
        raise ValueError(f"malformed record bundle: {exc}") from None
    if total != sum(size for _key, size in heads) or p + total != len(raw):
        raise ValueError("malformed record bundle: part sizes do not add up to the data")
    parts = []
    for key, size in heads:
        parts.append((key, raw[p:p + size]))
        p += size
    return parts
