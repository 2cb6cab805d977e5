"""Zero the alignment padding of rclpy CDR bytes in place of a full canonical re-encoding.

Fast-CDR (these wheels) leaves padding bytes uninitialised, so equal messages serialize to different
bytes in different processes (auv_msgs_py.cdr). ``auv_msgs_py.cdr.canonical_cdr`` fixes that by a
rosbags decode + encode (~40-90 us per message); walking the CDR layout of the message type from the
rosbags ``ROS2_JAZZY`` definitions and zeroing just the padding gives the same bytes. The layout
(where the padding is) depends only on the string and sequence lengths, so ``CanonicalBytes`` caches
it per type keyed by those length fields: a message whose length fields equal a cached layout's (read
in order, each at the position the previous ones imply) has exactly that layout, and costs a few
struct reads plus the zeroing. The walk is checked against canonical_cdr on the first message of each
type; any type where they differ (or the walk fails) falls back to canonical_cdr.
"""
from __future__ import annotations

import struct
from typing import Any

from auv_msgs_py.cdr import canonical_cdr, jazzy_typestore

_BASE_SIZES: dict[str, int] = {
    "bool": 1, "byte": 1, "char": 1, "int8": 1, "uint8": 1, "octet": 1,
    "int16": 2, "uint16": 2, "int32": 4, "uint32": 4, "float32": 4,
    "int64": 8, "uint64": 8, "float64": 8,
}
_NODE_BASE, _NODE_NAME, _NODE_ARRAY, _NODE_SEQUENCE = 1, 2, 3, 4
_HEADER = 4  # encapsulation header; CDR alignment is relative to the byte after it


class LayoutError(ValueError):
    """The bytes do not follow the type's CDR layout (unsupported type or malformed data)."""


class _Walker:
    """Walks CDR bytes of one message, collecting [start, end) ranges of alignment padding."""

    def __init__(self, data: bytes | bytearray | memoryview, fielddefs: dict[str, Any]):
        if len(data) < _HEADER or data[0] != 0 or data[1] not in (0, 1):
            raise LayoutError("not a plain CDR payload")
        self.data = data
        self.fielddefs = fielddefs
        self.u32 = struct.Struct("<I" if data[1] == 1 else ">I")
        self.pos = _HEADER
        self.padding: list[tuple[int, int]] = []
        self.counts: list[tuple[int, int]] = []  # (position, value) of every length field

    def align(self, size: int) -> None:
        rel = self.pos - _HEADER
        pad = (-rel) % size
        if pad:
            self.padding.append((self.pos, self.pos + pad))
            self.pos += pad

    def count(self) -> int:
        self.align(4)
        if self.pos + 4 > len(self.data):
            raise LayoutError("truncated length field")
        (n,) = self.u32.unpack_from(self.data, self.pos)
        self.counts.append((self.pos, int(n)))
        self.pos += 4
        return int(n)

    def base(self, name: str, n: int = 1) -> None:
        if name == "string":
            for _ in range(n):
                length = self.count()
                self.pos += length
            return
        size = _BASE_SIZES.get(name)
        if size is None:
            raise LayoutError(f"unsupported base type {name!r}")
        if n:
            self.align(size)
        self.pos += size * n

    def node(self, node: tuple[Any, Any], n: int = 1) -> None:
        kind, detail = node
        kind = int(kind)
        if kind == _NODE_BASE:
            self.base(detail[0], n)
        elif kind == _NODE_NAME:
            for _ in range(n):
                self.message(detail)
        elif kind == _NODE_ARRAY:
            inner, length = detail
            self.node(inner, n * int(length)) if int(inner[0]) == _NODE_BASE else \
                [self.node(inner, int(length)) for _ in range(n)]
        elif kind == _NODE_SEQUENCE:
            inner = detail[0]
            for _ in range(n):
                self.node(inner, self.count())
        else:
            raise LayoutError(f"unsupported node type {kind}")

    def message(self, msgtype: str) -> None:
        try:
            _, fields = self.fielddefs[msgtype]
        except KeyError:
            raise LayoutError(f"unknown message type {msgtype!r}") from None
        if not fields:
            self.base("uint8")  # an empty struct carries one placeholder byte
        for _, node in fields:
            self.node(node)
        if self.pos > len(self.data):
            raise LayoutError("payload shorter than its layout")


def _walk(data: bytes | bytearray | memoryview, msgtype: str) -> _Walker:
    w = _Walker(data, jazzy_typestore().fielddefs)
    w.message(msgtype)
    if w.pos < len(data):
        w.padding.append((w.pos, len(data)))
    return w


def padding_ranges(data: bytes | bytearray | memoryview, msgtype: str) -> list[tuple[int, int]]:
    """[start, end) byte ranges of alignment padding in a CDR payload of ``msgtype`` (trailing bytes included)."""
    return _walk(data, msgtype).padding


def zero_padding(data: bytes | bytearray | memoryview, msgtype: str) -> bytes:
    """``data`` with every padding byte set to zero."""
    buf = bytearray(data)
    for start, end in padding_ranges(buf, msgtype):
        buf[start:end] = bytes(end - start)
    return bytes(buf)


class _Layout:
    """Padding ranges of one layout of a type, valid for payloads with the same length fields."""

    def __init__(self, walker: _Walker, size: int):
        self.size = size
        self.u32 = walker.u32
        self.counts = tuple(walker.counts)
        self.padding = tuple(walker.padding)

    def matches(self, data: bytes | memoryview) -> bool:
        if len(data) != self.size or data[1] != (1 if self.u32.format == "<I" else 0):
            return False
        unpack = self.u32.unpack_from
        return all(unpack(data, pos)[0] == value for pos, value in self.counts)

    def apply(self, data: bytes | memoryview) -> bytes:
        buf = bytearray(data)
        for start, end in self.padding:
            buf[start:end] = bytes(end - start)
        return bytes(buf)


class CanonicalBytes:
    """Deterministic CDR bytes of rclpy output: cached padding layouts, verified once per type against canonical_cdr."""

    #: Layouts kept per type (a topic's layout is fixed; diagnostics texts vary in length).
    MAX_LAYOUTS = 8

    def __init__(self) -> None:
        self._verified: dict[str, bool] = {}
        self._layouts: dict[str, list[_Layout]] = {}

    def __call__(self, raw: bytes | memoryview, msgtype: str, key: str | None = None) -> bytes:
        """Canonical bytes of ``raw``; ``key`` (e.g. the topic) groups payloads that share a layout."""
        ok = self._verified.get(msgtype)
        if ok is False:
            return canonical_cdr(raw, msgtype)
        layouts = self._layouts.setdefault(key or msgtype, [])
        for layout in layouts:
            if layout.matches(raw):
                return layout.apply(raw)
        try:
            layout = _Layout(_walk(raw, msgtype), len(raw))
        except LayoutError:
            self._verified[msgtype] = False
            return canonical_cdr(raw, msgtype)
        out = layout.apply(raw)
        if ok is None:
            reference = canonical_cdr(raw, msgtype)
            self._verified[msgtype] = out == reference
            if out != reference:
                return reference
        if len(layouts) >= self.MAX_LAYOUTS:
            layouts.pop(0)
        layouts.append(layout)
        return out

    @property
    def fallback_types(self) -> list[str]:
        """Types for which the walk did not reproduce canonical_cdr (re-encoded every time)."""
        return sorted(t for t, ok in self._verified.items() if not ok)


__all__ = ["CanonicalBytes", "LayoutError", "padding_ranges", "zero_padding"]
