"""Raw CDR fast paths for the per-step topics: each message is built once by auv_msgs_py.conversions
and serialized by rclpy; per step only its numbers are written in (encoders) or read out (decoders).

Why: building an rclpy Odometry costs ~25 us and deserializing one ~80-90 us (nested Python
message constructors), a raw take + struct unpack ~3 us; a raw two-process ping-pong of Odometry
runs as fast as one of Float64 (~3 900 round trips/s here) while the typed one reaches ~2 500.
Encoders take their strings, layout labels, covariances and NaN fillers from the conversion
function's own message and compute the changing numbers with the same helpers
(frames.euler_to_quat_tuple, conversions.ns_to_sec_nanosec), so what goes on the wire is what
the conversion function would have produced (tests/nodes/test_cdr_codecs.py checks this value by
value). Decoders mirror conversions.odometry_to_state / wrench_stamped_to_wrench /
float64_multi_array_to_thrusts; the odometry and wrench codecs also write the ENU/FLU convention
(``convention='ENU'``, formulas of wire_conventions.py), decoders return the wire numbers and
wire_conventions.state_from_odometry_values turns ENU ones into the NED/FRD state.

CDR rules: auv_msgs_py.cdr_layout (the layout walker; its typestore costs a node too much start-up,
so the per-step offsets here are written out for XCDR1 little endian, as rclpy writes it).
"""
from __future__ import annotations

import math
import struct
from typing import Any, Iterable, Sequence

import numpy as np

from .. import conversions as conv
from ..cdr_layout import align as _align
from ..frames import (Q_ENU_NED, Q_FRD_FLU, body_frame_id, euler_to_quat_tuple, frame_base, frame_convention,
                      quat_ned_frd_to_enu_flu_tuple, quat_to_euler_tuple, world_frame_id)
from ..vector_layouts import parse_thrust_layout_label, thrust_layout_label
from .wire_conventions import odometry_numbers, state_from_odometry_values, wrench_numbers

_U32 = struct.Struct("<I")
_STAMP = struct.Struct("<iI")
_D = struct.Struct("<d")
_D6 = struct.Struct("<6d")
_D7 = struct.Struct("<7d")
_D36 = struct.Struct("<36d")
_NS_PER_S = 1_000_000_000
#: Doubles of PoseWithCovariance: position 3, orientation 4, covariance 36.
_POSE_DOUBLES = 3 + 4 + 36


def _string_end(buf: bytes | bytearray, p: int) -> int:
    p = _align(p, 4)
    (n,) = _U32.unpack_from(buf, p)
    return p + 4 + n


def _string_at(buf: bytes | bytearray, p: int) -> tuple[bytes, int]:
    """(text without NUL, offset after it) of the CDR string at p."""
    p = _align(p, 4)
    (n,) = _U32.unpack_from(buf, p)
    end = p + 4 + n
    if n == 0 or end > len(buf):
        raise ValueError("malformed CDR string")
    return bytes(buf[p + 4:end - 1]), end


def _serialize(msg: Any) -> bytearray:
    from rclpy.serialization import serialize_message

    return bytearray(serialize_message(msg))


def _stamp(stamp_ns: int) -> tuple[int, int]:
    return conv.ns_to_sec_nanosec(stamp_ns)


def _stamp_ns(raw: bytes) -> int:
    sec, nanosec = _STAMP.unpack_from(raw, 4)
    if nanosec >= _NS_PER_S:
        raise ValueError(f"stamp nanosec {nanosec} outside [0, 1e9)")
    return sec * _NS_PER_S + nanosec


# ============================================================================ clock / Float64
_CLOCK_TEMPLATE: bytearray | None = None


def encode_clock(stamp_ns: int) -> bytes:
    """rosgraph_msgs/Clock of integer ns (conversions.ns_to_clock)."""
    global _CLOCK_TEMPLATE
    if _CLOCK_TEMPLATE is None:
        _CLOCK_TEMPLATE = _serialize(conv.ns_to_clock(0))
    _STAMP.pack_into(_CLOCK_TEMPLATE, 4, *_stamp(stamp_ns))
    return bytes(_CLOCK_TEMPLATE)


def decode_clock_ns(raw: bytes) -> int:
    """Integer ns of a raw rosgraph_msgs/Clock (conversions.clock_to_ns); ValueError if malformed."""
    try:
        return _stamp_ns(raw)
    except struct.error as exc:
        raise ValueError(f"malformed Clock: {exc}") from None


_FLOAT64_TEMPLATE: bytearray | None = None


def encode_float64(value: float) -> bytes:
    """std_msgs/Float64 (conversions.thrust_to_float64)."""
    global _FLOAT64_TEMPLATE
    if _FLOAT64_TEMPLATE is None:
        _FLOAT64_TEMPLATE = _serialize(conv.thrust_to_float64(0.0))
    _D.pack_into(_FLOAT64_TEMPLATE, _align(4, 8), float(value))
    return bytes(_FLOAT64_TEMPLATE)


def decode_float64(raw: bytes) -> float:
    return _D.unpack_from(raw, _align(4, 8))[0]


# ============================================================================ odometry
class OdometryEncoder:
    """nav_msgs/Odometry of a NED/FRD state (conversions.state_to_odometry) with fixed frames and covariances,
    written in ``convention`` (NED: as is; ENU: position, orientation, twist and covariances in ENU/FLU)."""

    def __init__(self, frame_id: str, child_frame_id: str, pose_covariance: Any = None,
                 twist_covariance: Any = None, convention: str = "NED") -> None:
        self.convention = conv.check_convention(convention)
        msg = conv.state_to_odometry(np.zeros(12), 0, convention=self.convention, frame_id=frame_id,
                                     child_frame_id=child_frame_id, pose_covariance=pose_covariance,
                                     twist_covariance=twist_covariance)
        self._buf = _serialize(msg)
        p = _string_end(self._buf, 12)  # header.frame_id
        p = _string_end(self._buf, p)  # child_frame_id
        self._pose_at = _align(p, 8)
        self._twist_at = self._pose_at + 8 * _POSE_DOUBLES

    def encode(self, state: Sequence[float], stamp_ns: int) -> bytes:
        """Bytes of state_to_odometry(state, stamp_ns, ...) for a (12,) state [eta; nu]."""
        values = state.tolist() if isinstance(state, np.ndarray) else [float(s) for s in state]
        if self.convention != "NED":
            numbers = odometry_numbers(values, self.convention)
            buf = self._buf
            _STAMP.pack_into(buf, 4, *_stamp(stamp_ns))
            _D7.pack_into(buf, self._pose_at, *numbers[:7])
            _D6.pack_into(buf, self._twist_at, *numbers[7:])
            return bytes(buf)
        x, y, z, phi, theta, psi, u, v, w, p, q, r = values
        qw, qx, qy, qz = euler_to_quat_tuple(phi, theta, psi)
        buf = self._buf
        _STAMP.pack_into(buf, 4, *_stamp(stamp_ns))
        _D7.pack_into(buf, self._pose_at, x, y, z, qx, qy, qz, qw)
        _D6.pack_into(buf, self._twist_at, u, v, w, p, q, r)
        return bytes(buf)

    def encode_with_covariance(self, state: Sequence[float], stamp_ns: int, pose_covariance: Any,
                               twist_covariance: Any) -> bytes:
        """``encode`` with this message's own covariances (6x6 each, NED/FRD; transformed with the convention)."""
        buf = bytearray(self.encode(state, stamp_ns))
        for at, cov, block in ((self._pose_at + 8 * 7, pose_covariance, "pose"),
                               (self._twist_at + 8 * 6, twist_covariance, "twist")):
            c = conv.covariance_in_convention(cov, block, self.convention)
            _D36.pack_into(buf, at, *c.reshape(36).tolist())
        return bytes(buf)


class OdometrySample:
    """A decoded Odometry: stamp, frame ids and the 13 numbers (position, quaternion w x y z, twist)."""

    __slots__ = ("stamp_ns", "frame_id", "child_frame_id", "values")

    def __init__(self, stamp_ns: int, frame_id: bytes, child_frame_id: bytes, values: tuple[float, ...]):
        self.stamp_ns = stamp_ns
        self.frame_id = frame_id
        self.child_frame_id = child_frame_id
        self.values = values

    def problem(self, frame_id: str | None = None, child_frame_id: str | None = None) -> str | None:
        """None if usable (the expected frames, finite values, a non-zero quaternion), else the reason."""
        if frame_id is not None and self.frame_id != frame_id.encode():
            return f"frame_id {self.frame_id.decode(errors='replace')!r} is not the expected {frame_id!r}"
        if child_frame_id is not None and self.child_frame_id != child_frame_id.encode():
            return (f"child_frame_id {self.child_frame_id.decode(errors='replace')!r} is not the expected "
                    f"{child_frame_id!r}")
        v = self.values
        if not all(map(math.isfinite, v)):
            bad = [name for name, x in zip(_ODOM_LABELS, v) if not math.isfinite(x)]
            return f"non-finite {', '.join(bad) or 'values'}"
        norm = math.sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6])
        if norm < conv.MIN_QUATERNION_NORM:
            return f"orientation quaternion has norm {norm:.3g} (zero)"
        return None

    def state(self) -> np.ndarray:
        """[eta; nu] (12,) exactly as conversions.odometry_to_state(msg) (NED): angles wrapped to (-pi, pi]."""
        px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = self.values
        phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
        return np.array([px, py, pz, phi, theta, psi, vx, vy, vz, wx, wy, wz], dtype=np.float64)

    def state_list(self, convention: str = "NED") -> list[float]:
        """The same numbers as state(), as a list; ``convention='ENU'``: the sample is ENU/FLU on the wire
        (the result is still the NED/FRD state, as conversions.odometry_to_state(msg, 'ENU'))."""
        if convention != "NED":
            return state_from_odometry_values(self.values, convention)
        px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = self.values
        phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
        return [px, py, pz, phi, theta, psi, vx, vy, vz, wx, wy, wz]


_ODOM_LABELS = ("position.x", "position.y", "position.z", "orientation.w", "orientation.x", "orientation.y",
                "orientation.z", "linear.x", "linear.y", "linear.z", "angular.x", "angular.y", "angular.z")


def decode_odometry(raw: bytes) -> OdometrySample:
    """Stamp, frames and numbers of a raw nav_msgs/Odometry; ValueError if the bytes are malformed."""
    try:
        stamp_ns = _stamp_ns(raw)
        frame_id, p = _string_at(raw, 12)
        child, p = _string_at(raw, p)
        p = _align(p, 8)
        end = p + 8 * (_POSE_DOUBLES + 6 + 36)  # pose, twist and its covariance: the message's last field
        if len(raw) < end:
            raise ValueError(f"malformed Odometry: {len(raw)} bytes, expected {end} (truncated)")
        px, py, pz, qx, qy, qz, qw = _D7.unpack_from(raw, p)
        twist = _D6.unpack_from(raw, p + 8 * _POSE_DOUBLES)
    except struct.error as exc:
        raise ValueError(f"malformed Odometry: {exc}") from None
    return OdometrySample(stamp_ns, frame_id, child, (px, py, pz, qw, qx, qy, qz) + twist)


def decode_step_odometry(raw: bytes, frame_id: str, child_frame_id: str, dt_ns: int) -> tuple[OdometrySample, int]:
    """A lockstep odometry sample and its step k: decoded, its frames and numbers usable
    (OdometrySample.problem), its stamp on the step grid; ValueError naming what is wrong."""
    from .scenario_timing import step_index

    sample = decode_odometry(raw)
    problem = sample.problem(frame_id, child_frame_id)
    k = step_index(sample.stamp_ns, dt_ns)
    if problem is None and k is None:
        problem = f"stamp {sample.stamp_ns} ns is not on the step grid (dt {dt_ns} ns)"
    if problem is not None:
        raise ValueError(problem)
    return sample, k


def decode_odometry_covariances(raw: bytes) -> tuple[np.ndarray, np.ndarray]:
    """(pose covariance, twist covariance) (6, 6) of a raw Odometry (conversions.odometry_covariances, NED)."""
    _, p = _string_at(raw, 12)
    _, p = _string_at(raw, p)
    p = _align(p, 8)
    pose = np.frombuffer(raw, dtype="<f8", count=36, offset=p + 8 * 7).reshape(6, 6).copy()
    twist = np.frombuffer(raw, dtype="<f8", count=36, offset=p + 8 * (_POSE_DOUBLES + 6)).reshape(6, 6).copy()
    return pose, twist


# ============================================================================ wrench
class WrenchStampedEncoder:
    """geometry_msgs/WrenchStamped of a body wrench in FRD (conversions.wrench_to_wrench_stamped), written
    in ``convention`` (ENU: FLU components)."""

    def __init__(self, frame_id: str, convention: str = "NED") -> None:
        self.convention = conv.check_convention(convention)
        self._buf = _serialize(conv.wrench_to_wrench_stamped(np.zeros(6), 0, frame_id=frame_id))
        self._at = _align(_string_end(self._buf, 12), 8)

    def encode(self, tau: Sequence[float], stamp_ns: int) -> bytes:
        values = tau.tolist() if isinstance(tau, np.ndarray) else [float(v) for v in tau]
        if len(values) != 6:
            raise ValueError(f"wrench: expected 6 values, got {len(values)}")
        if self.convention != "NED":
            values = wrench_numbers(values, self.convention)
        buf = self._buf
        _STAMP.pack_into(buf, 4, *_stamp(stamp_ns))
        _D6.pack_into(buf, self._at, *values)
        return bytes(buf)


def decode_wrench_stamped(raw: bytes) -> tuple[int, bytes, tuple[float, ...]]:
    """(stamp_ns, frame_id, [X, Y, Z, K, M, N]) of a raw WrenchStamped (FRD as written)."""
    try:
        stamp_ns = _stamp_ns(raw)
        frame_id, p = _string_at(raw, 12)
        values = _D6.unpack_from(raw, _align(p, 8))
    except struct.error as exc:
        raise ValueError(f"malformed WrenchStamped: {exc}") from None
    return stamp_ns, frame_id, values


# ============================================================================ thrusts
class ThrustArrayEncoder:
    """std_msgs/Float64MultiArray of thruster forces (conversions.thrusts_to_float64_multi_array)."""

    def __init__(self, names: Iterable[str]) -> None:
        self.names = tuple(names)
        self._buf = _serialize(conv.thrusts_to_float64_multi_array(np.zeros(len(self.names)), self.names))
        self._at, n = _thrust_data_offset(self._buf)
        self._pack = struct.Struct(f"<{n}d")

    def encode(self, forces: Sequence[float]) -> bytes:
        values = forces.tolist() if isinstance(forces, np.ndarray) else [float(v) for v in forces]
        self._pack.pack_into(self._buf, self._at, *values)
        return bytes(self._buf)


def _thrust_data_offset(buf: bytes | bytearray) -> tuple[int, int]:
    (n_dims,) = _U32.unpack_from(buf, 4)
    p = 8
    for _ in range(n_dims):
        p = _string_end(buf, p)
        p = _align(p, 4) + 8  # size, stride
    p = _align(p, 4) + 4  # data_offset
    p = _align(p, 4)
    (n,) = _U32.unpack_from(buf, p)
    return _align(p + 4, 8), n


class ThrustArrayDecoder:
    """Forces in the order of ``names`` from a raw thrust Float64MultiArray (float64_multi_array_to_thrusts)."""

    def __init__(self, names: Iterable[str]) -> None:
        self.names = tuple(names)
        self._label = thrust_layout_label(self.names).encode()

    def decode(self, raw: bytes) -> list[float]:
        """ValueError if the layout does not give one value per name."""
        try:
            (n_dims,) = _U32.unpack_from(raw, 4)
            p = 8
            labels = []
            for _ in range(n_dims):
                label, p = _string_at(raw, p)
                labels.append(label)
                p = _align(p, 4) + 8
            p = _align(p, 4)
            (offset,) = _U32.unpack_from(raw, p)
            p = _align(p + 4, 4)
            (n,) = _U32.unpack_from(raw, p)
            values = struct.unpack_from(f"<{n}d", raw, _align(p + 4, 8))
        except struct.error as exc:
            raise ValueError(f"malformed Float64MultiArray: {exc}") from None
        data = values[offset:]
        if n_dims == 1 and labels[0] == self._label and len(data) == len(self.names):
            return list(data)
        named = parse_thrust_layout_label(labels[0].decode(errors="replace")) if n_dims == 1 else None
        if named is not None:
            if len(data) != len(named):
                raise ValueError(f"layout lists {len(named)} thrusters but data has {len(data)} values")
            index = {name: i for i, name in enumerate(named)}
            missing = [name for name in self.names if name not in index]
            if missing:
                raise ValueError(f"thrusters {missing} not in layout {named}")
            return [data[index[name]] for name in self.names]
        if len(data) != len(self.names):
            raise ValueError(f"expected {len(self.names)} thruster forces, got {len(data)}")
        return list(data)


# ============================================================================ tf
def _tf_template(edges: Sequence[tuple[str, str]]) -> tuple[bytearray, list[tuple[int, int]]]:
    """Zero-padded tf2_msgs/TFMessage bytes of transforms parent -> child (stamps and values 0) and, per
    transform, the offsets of its stamp and of its 7 doubles (translation xyz, rotation xyzw). Built by
    hand: tf2_msgs is not among the ROS wheels on PyPI, so rclpy cannot serialize it here (the bytes
    equal rosbags' serialize_cdr: tests/msgs/test_tf_frames.py)."""
    buf = bytearray(b"\x00\x01\x00\x00") + _U32.pack(len(edges))
    offsets = []
    for parent, child in edges:
        buf += bytes(_align(len(buf), 4) - len(buf))
        stamp_at = len(buf)
        buf += bytes(8)
        for name in (parent, child):
            buf += bytes(_align(len(buf), 4) - len(buf))
            text = name.encode() + b"\x00"
            buf += _U32.pack(len(text)) + text
        buf += bytes(_align(len(buf), 8) - len(buf))
        offsets.append((stamp_at, len(buf)))
        buf += bytes(8 * 7)
    return buf, offsets


class TfEncoder:
    """/tf and /tf_static (tf2_msgs/TFMessage) of the vehicle's frames, REP 105 in ENU/FLU as ROS tools expect.

    Per sample one transform world -> body (``odom`` -> ``base_link``): the pose an Odometry message
    carries, turned into ENU/FLU when it is written in NED/FRD (position (y, x, -z),
    q_enu_flu = Q_ENU_NED q_ned_frd Q_FRD_FLU: frames.py). Once, latched, the static transforms that
    relate the suite's NED/FRD frames to them: ``odom`` -> ``odom_ned`` (rotation Q_ENU_NED) and
    ``base_link`` -> ``base_link_frd`` (Q_FLU_FRD, pi about x). The tree is odom -> {odom_ned,
    base_link -> base_link_frd}, so a viewer fixed in either world frame shows either body frame.
    Computed from the odometry bytes, the simulator (published), the recorder and the runner's bag
    writer (both recorded) give the same bytes for the same sample.
    """

    def __init__(self, world_frame: str, body_frame: str) -> None:
        world, body = frame_base(world_frame), frame_base(body_frame)
        self.world_frame, self.body_frame = world, body
        self._buf, ((self._stamp_at, self._at),) = _tf_template([(world, body)])
        static, places = _tf_template([(world, world_frame_id("NED", world)), (body, body_frame_id("NED", body))])
        (w, x, y, z), (fw, fx, fy, fz) = Q_ENU_NED.tolist(), Q_FRD_FLU.tolist()
        _D7.pack_into(static, places[0][1], 0.0, 0.0, 0.0, x, y, z, w)
        _D7.pack_into(static, places[1][1], 0.0, 0.0, 0.0, fx, fy, fz, fw)  # Q_FLU_FRD = Q_FRD_FLU (a half turn)
        self._static, self._static_stamps = static, [at for at, _ in places]

    def static(self, stamp_ns: int = 0) -> bytes:
        """The /tf_static message (both static transforms stamped ``stamp_ns``)."""
        for at in self._static_stamps:
            _STAMP.pack_into(self._static, at, *_stamp(stamp_ns))
        return bytes(self._static)

    def encode(self, odometry: bytes) -> bytes:
        """The /tf message of one raw nav_msgs/Odometry (stamped as it is); ValueError if malformed."""
        sample = decode_odometry(odometry)
        px, py, pz, qw, qx, qy, qz = sample.values[:7]
        if frame_convention(sample.frame_id.decode()) == "NED":
            px, py, pz = py, px, -pz
            qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)
        buf = self._buf
        _STAMP.pack_into(buf, self._stamp_at, *_stamp(sample.stamp_ns))
        _D7.pack_into(buf, self._at, px, py, pz, qx, qy, qz, qw)
        return bytes(buf)


# ============================================================================ labelled vectors
class JointStateEncoder:
    """sensor_msgs/JointState used as a stamped labelled vector (conversions.labelled_vector_to_joint_state)."""

    def __init__(self, labels: Iterable[str], frame_id: str = "", field: str = "position") -> None:
        self.labels = tuple(labels)
        self._buf = _serialize(conv.labelled_vector_to_joint_state(self.labels, np.zeros(len(self.labels)), 0,
                                                                   frame_id=frame_id, field=field))
        p = _string_end(self._buf, 12)
        p = _align(p, 4)
        (n_names,) = _U32.unpack_from(self._buf, p)
        p += 4
        for _ in range(n_names):
            p = _string_end(self._buf, p)
        offsets = {}
        for name in ("position", "velocity", "effort"):
            p = _align(p, 4)
            (n,) = _U32.unpack_from(self._buf, p)
            offsets[name] = _align(p + 4, 8)
            p = offsets[name] + 8 * n
        self._at = offsets[field]
        self._pack = struct.Struct(f"<{len(self.labels)}d")

    def encode(self, values: Sequence[float], stamp_ns: int) -> bytes:
        vals = values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]
        buf = self._buf
        _STAMP.pack_into(buf, 4, *_stamp(stamp_ns))
        self._pack.pack_into(buf, self._at, *vals)
        return bytes(buf)


def thrust_joint_state_encoder(names: Iterable[str], frame_id: str) -> JointStateEncoder:
    """Encoder of the stamped thrust record (conversions.thrusts_to_joint_state: effort = forces)."""
    return JointStateEncoder(names, frame_id=frame_id, field="effort")


__all__ = [
    "JointStateEncoder", "OdometryEncoder", "OdometrySample", "TfEncoder", "ThrustArrayDecoder", "ThrustArrayEncoder",
    "WrenchStampedEncoder", "decode_clock_ns", "decode_float64", "decode_odometry", "decode_odometry_covariances",
    "decode_step_odometry",
    "decode_wrench_stamped", "encode_clock", "encode_float64", "thrust_joint_state_encoder",
]
