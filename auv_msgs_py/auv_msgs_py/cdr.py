"""CDR bytes of the suite's messages: rclpy serialization, rosbags decoding and a canonical re-encoding.

Measured with these wheels (Fast-CDR 2.2.5): ``rclpy.serialization.serialize_message`` leaves
alignment padding bytes uninitialised, so the same message gives different bytes in different
processes (e.g. after a 3-character string). Values decode identically, but a byte-for-byte
comparison of bags written by two processes fails. ``canonical_cdr`` re-encodes through the rosbags
``Stores.ROS2_JAZZY`` typestore, which writes zero padding: the result depends only on the values.
rclpy deserializes canonical bytes as well. rosbags is imported lazily (the evaluator's dependency);
rclpy only by ``serialize``.
"""
from __future__ import annotations

from functools import lru_cache
from typing import Any


@lru_cache(maxsize=1)
def jazzy_typestore() -> Any:
    """The rosbags typestore for ROS 2 Jazzy (built once per process)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def ros_type_name(msg: Any) -> str:
    """'nav_msgs/msg/Odometry' for an rclpy message object (or class), or a rosbags object's __msgtype__."""
    msgtype = getattr(msg, "__msgtype__", None)
    if isinstance(msgtype, str):
        return msgtype
    cls = msg if isinstance(msg, type) else type(msg)
    parts = cls.__module__.split(".")
    if len(parts) < 2 or parts[1] != "msg":
        raise ValueError(f"{cls!r} is not a ROS message class")
    return f"{parts[0]}/msg/{cls.__name__}"


def serialize(msg: Any) -> bytes:
    """rclpy CDR bytes of an rclpy message (what a publisher puts on the wire)."""
    from rclpy.serialization import serialize_message

    return serialize_message(msg)


def deserialize(raw: bytes | memoryview, msg_type: str) -> Any:
    """rosbags object of CDR bytes (the offline evaluator's view)."""
    return jazzy_typestore().deserialize_cdr(raw, msg_type)


def canonical_cdr(raw: bytes | memoryview, msg_type: str) -> bytes:
    """Deterministic CDR bytes (zeroed padding) carrying the same values as ``raw``."""
    ts = jazzy_typestore()
    return bytes(ts.serialize_cdr(ts.deserialize_cdr(raw, msg_type), msg_type))


def serialize_canonical(msg: Any, msg_type: str | None = None) -> bytes:
    """canonical_cdr(serialize(msg)): bytes that depend only on the message's values."""
    return canonical_cdr(serialize(msg), msg_type or ros_type_name(msg))


def rosbags_problem(raw: bytes | memoryview, msg_type: str) -> str | None:
    """None if rosbags can decode ``raw`` as ``msg_type``, else its error message."""
    from rosbags.serde import SerdeError

    try:
        deserialize(raw, msg_type)
    except (SerdeError, KeyError, ValueError) as exc:
        return f"{type(exc).__name__}: {exc}"
    return None
