"""numpy <-> standard ROS messages for the suite's topics and exact stamp arithmetic.

Two directions with different requirements:

* message -> numpy (``odometry_to_state``, ``stamp_to_ns``, ``stamp_problem``, ...) is duck
  typed: it only reads attributes, so it works on rclpy messages and on objects deserialized by
  rosbags (``Stores.ROS2_JAZZY``; sequences arrive as numpy arrays there) and needs no ROS.
* numpy -> message builders (``state_to_odometry``, ...) return rclpy message objects; the message
  packages are imported inside the functions (no ``rclpy.init`` needed), so importing this module
  needs no ROS either.

The suite's vectors are always NED/FRD (MODEL.md conventions). ``convention='ENU'`` writes or reads
a message in ENU/FLU instead, converting with frames.py; ``'auto'`` (readers only) picks the
convention from ``header.frame_id`` (frames.frame_convention). Angles read back are wrapped into
(-pi, pi] because a quaternion cannot carry a turn count (frames.unwrap_to restores continuity).

Stamps are integer nanoseconds (t_k = k * dt_ns); ``ns <-> builtin_interfaces/Time`` is exact
integer arithmetic (floor division, so negative times keep 0 <= nanosec < 1e9).

Fast-CDR note (measured with the Fast-CDR 2.2.5 of these wheels): ``serialize_message`` inserts
alignment padding after the length of an EMPTY float64 sequence when the next offset is not
8-aligned; rosbags does not, and rejects such bytes ("CDR message size mismatch", e.g. a JointState
with only ``effort`` filled, or an empty Float64MultiArray) or could misread them. Builders here
therefore never emit an empty float64 sequence: JointState arrays that carry nothing are filled with
NaN of the same length, and empty thrust or labelled vectors are refused. Padding bytes themselves
are uninitialised memory in Fast-CDR output and differ between processes (see cdr.py).
"""
from __future__ import annotations

import array
import math
import operator
from typing import TYPE_CHECKING, Any, Iterable, Mapping

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .frames import (
    BODY_FRAME_FRD,
    body_frame_id,
    check_convention,
    euler_to_quat_tuple,
    frame_convention,
    quat_ned_frd_to_enu_flu_tuple,
    quat_to_euler_tuple,
    world_frame_id,
)
from .vector_layouts import THRUSTER_NAMES, parse_thrust_layout_label, thrust_layout_label

if TYPE_CHECKING:  # pragma: no cover
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
    from geometry_msgs.msg import WrenchStamped
    from nav_msgs.msg import Odometry, Path
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import Float64, Float64MultiArray

NS_PER_S = 1_000_000_000
INT32_MIN = -(2**31)
INT32_MAX = 2**31 - 1
#: A quaternion shorter than this is treated as zero (unusable).
MIN_QUATERNION_NORM = 1e-6


# =========================================================================== stamps
def _as_ns(value: Any, what: str = "stamp_ns") -> int:
    """An exact integer number of nanoseconds (int or numpy integer; floats are refused)."""
    if isinstance(value, bool):
        raise TypeError(f"{what} must be an integer number of nanoseconds, got bool")
    try:
        return operator.index(value)
    except TypeError:
        raise TypeError(f"{what} must be an integer number of nanoseconds, got {type(value).__name__}") from None


def ns_to_sec_nanosec(ns: int) -> tuple[int, int]:
    """(sec, nanosec) with 0 <= nanosec < 1e9 and sec within int32 (builtin_interfaces/Time)."""
    sec, nanosec = divmod(_as_ns(ns), NS_PER_S)
    if not INT32_MIN <= sec <= INT32_MAX:
        raise OverflowError(f"{ns} ns does not fit builtin_interfaces/Time (int32 seconds)")
    return sec, nanosec


def sec_nanosec_to_ns(sec: int, nanosec: int) -> int:
    """Integer nanoseconds of (sec, nanosec); ValueError unless 0 <= nanosec < 1e9."""
    s, n = int(sec), int(nanosec)
    if not 0 <= n < NS_PER_S:
        raise ValueError(f"nanosec {n} outside [0, 1e9)")
    return s * NS_PER_S + n


def stamp_to_ns(stamp: Any) -> int:
    """Integer nanoseconds of a builtin_interfaces/Time (anything with .sec and .nanosec)."""
    return sec_nanosec_to_ns(stamp.sec, stamp.nanosec)


#: Alias of stamp_to_ns.
time_to_ns = stamp_to_ns


def header_stamp_ns(msg: Any) -> int:
    """stamp_to_ns(msg.header.stamp)."""
    return stamp_to_ns(msg.header.stamp)


def ns_to_seconds(ns: int) -> float:
    """Seconds as float: ns * 1e-9 (the suite's one definition)."""
    return _as_ns(ns) * 1e-9


def ns_to_time(ns: int) -> "Time":
    """builtin_interfaces/Time of integer nanoseconds (exact)."""
    from builtin_interfaces.msg import Time

    sec, nanosec = ns_to_sec_nanosec(ns)
    return Time(sec=sec, nanosec=nanosec)


def _fill_header(header: Any, stamp_ns: int, frame_id: str) -> None:
    sec, nanosec = ns_to_sec_nanosec(stamp_ns)
    header.stamp.sec = sec
    header.stamp.nanosec = nanosec
    header.frame_id = frame_id


def ns_to_clock(ns: int) -> "Clock":
    """rosgraph_msgs/Clock for integer nanoseconds."""
    from rosgraph_msgs.msg import Clock

    msg = Clock()
    sec, nanosec = ns_to_sec_nanosec(ns)
    msg.clock.sec = sec
    msg.clock.nanosec = nanosec
    return msg


def clock_to_ns(msg: Any) -> int:
    """Integer nanoseconds of a rosgraph_msgs/Clock."""
    return stamp_to_ns(msg.clock)


# =========================================================================== helpers
def _floats(a: ArrayLike, n: int, what: str) -> list[float]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.shape != (n,):
        raise ValueError(f"{what}: expected shape ({n},), got {arr.shape}")
    return arr.tolist()


def _reader_convention(convention: str, frame_id: str) -> str:
    if str(convention).lower() == "auto":
        return frame_convention(frame_id)
    return check_convention(convention)


def _double_array(values: ArrayLike) -> array.array:
    return array.array("d", np.ascontiguousarray(values, dtype=np.float64).tobytes())


def _nan_array(n: int) -> array.array:
    return array.array("d", [math.nan]) * n


# Linear maps of the convention change on covariance coordinates (signed permutations, exact).
_POSE_NED_TO_ENU = np.zeros((6, 6))
_POSE_NED_TO_ENU[0, 1] = _POSE_NED_TO_ENU[1, 0] = 1.0
_POSE_NED_TO_ENU[2, 2] = -1.0
_POSE_NED_TO_ENU[3:, 3:] = np.diag([1.0, -1.0, -1.0])  # d(phi, -theta, pi/2 - psi)
_TWIST_FRD_TO_FLU = np.diag([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


def _cov_in(cov: ArrayLike, what: str) -> NDArray[np.float64]:
    c = np.asarray(cov, dtype=np.float64)
    if c.shape == (36,):
        c = c.reshape(6, 6)
    if c.shape != (6, 6):
        raise ValueError(f"{what}: expected a (6, 6) or (36,) covariance, got {c.shape}")
    return c


# =========================================================================== odometry
def _state_to_parts(state: ArrayLike, conv: str) -> tuple[float, ...]:
    x, y, z, phi, theta, psi, u, v, w, p, q, r = _floats(state, 12, "state")
    qw, qx, qy, qz = euler_to_quat_tuple(phi, theta, psi)
    if conv == "ENU":
        qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)
        return (y, x, -z, qw, qx, qy, qz, u, -v, -w, p, -q, -r)
    return (x, y, z, qw, qx, qy, qz, u, v, w, p, q, r)


def state_to_odometry(
    state: ArrayLike,
    stamp_ns: int,
    *,
    convention: str = "NED",
    frame_id: str | None = None,
    child_frame_id: str | None = None,
    pose_covariance: ArrayLike | None = None,
    twist_covariance: ArrayLike | None = None,
) -> "Odometry":
    """nav_msgs/Odometry of a NED/FRD state x = [eta; nu] (12,).

    Pose = world position + orientation quaternion (from the ZYX angles), twist = body velocities
    (the child frame's axes, as REP-105 specifies). ``convention='ENU'`` writes ENU/FLU values.
    Frame ids default to frames.world_frame_id / body_frame_id of the convention
    ('odom_ned'/'base_link_frd' or 'odom'/'base_link'). Covariances (6x6 or 36) are given in the
    state's NED/FRD coordinates (angular pose block = roll, pitch, yaw) and transformed with the
    convention; omitted ones stay all-zero (unknown).
    """
    from nav_msgs.msg import Odometry

    conv = check_convention(convention)
    px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = _state_to_parts(state, conv)
    msg = Odometry()
    _fill_header(msg.header, stamp_ns, world_frame_id(conv) if frame_id is None else frame_id)
    msg.child_frame_id = body_frame_id(conv) if child_frame_id is None else child_frame_id
    pose = msg.pose.pose
    pose.position.x, pose.position.y, pose.position.z = px, py, pz
    o = pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    tw = msg.twist.twist
    tw.linear.x, tw.linear.y, tw.linear.z = vx, vy, vz
    tw.angular.x, tw.angular.y, tw.angular.z = wx, wy, wz
    for cov, block, field in ((pose_covariance, "pose", msg.pose), (twist_covariance, "twist", msg.twist)):
        if cov is not None:
            field.covariance = np.ascontiguousarray(covariance_in_convention(cov, block, conv).reshape(36))
    return msg


def covariance_in_convention(cov: ArrayLike, block: str, convention: str) -> NDArray[np.float64]:
    """A (6, 6) or (36,) ``pose`` or ``twist`` covariance given in NED/FRD as the (6, 6) an Odometry of
    ``convention`` carries (ENU/FLU: the signed permutation applied on both sides)."""
    c = _cov_in(cov, f"{block}_covariance")
    if check_convention(convention) == "ENU":
        t = _POSE_NED_TO_ENU if block == "pose" else _TWIST_FRD_TO_FLU
        c = t @ c @ t.T
    return c


def odometry_to_state(msg: Any, convention: str = "NED") -> NDArray[np.float64]:
    """NED/FRD state [eta; nu] (12,) of a nav_msgs/Odometry (rclpy or rosbags object).

    ``convention`` says how the message is written ('NED', 'ENU' or 'auto' from header.frame_id);
    the result is always NED/FRD. Raises ValueError for a zero or non-finite quaternion.
    """
    conv = _reader_convention(convention, msg.header.frame_id)
    pose = msg.pose.pose
    p, o = pose.position, pose.orientation
    tw = msg.twist.twist
    lin, ang = tw.linear, tw.angular
    qw, qx, qy, qz = float(o.w), float(o.x), float(o.y), float(o.z)
    if conv == "ENU":
        qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)  # the map is an involution
        phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
        return np.array([p.y, p.x, -p.z, phi, theta, psi, lin.x, -lin.y, -lin.z, ang.x, -ang.y, -ang.z],
                        dtype=np.float64)
    phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
    return np.array([p.x, p.y, p.z, phi, theta, psi, lin.x, lin.y, lin.z, ang.x, ang.y, ang.z], dtype=np.float64)


def odometry_covariances(msg: Any, convention: str = "NED") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(pose covariance, twist covariance), each (6, 6), in the state's NED/FRD coordinates."""
    conv = _reader_convention(convention, msg.header.frame_id)
    cp = np.asarray(msg.pose.covariance, dtype=np.float64).reshape(6, 6)
    ct = np.asarray(msg.twist.covariance, dtype=np.float64).reshape(6, 6)
    if conv == "ENU":  # both maps are their own inverse
        cp = _POSE_NED_TO_ENU @ cp @ _POSE_NED_TO_ENU.T
        ct = _TWIST_FRD_TO_FLU @ ct @ _TWIST_FRD_TO_FLU.T
    return cp.copy(), ct.copy()


def reference_to_odometry(
    eta_ref: ArrayLike, nu_ref: ArrayLike | None, stamp_ns: int, **kwargs: Any
) -> "Odometry":
    """Reference state as Odometry: pose = eta_ref (6,), twist = feed-forward nu_ref (6,; None = zero)."""
    eta = _floats(eta_ref, 6, "eta_ref")
    nu = [0.0] * 6 if nu_ref is None else _floats(nu_ref, 6, "nu_ref")
    return state_to_odometry(eta + nu, stamp_ns, **kwargs)


def odometry_to_reference(msg: Any, convention: str = "NED") -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """(eta_ref (6,), nu_ref (6,)) of a reference Odometry."""
    x = odometry_to_state(msg, convention)
    return x[:6].copy(), x[6:].copy()


# =========================================================================== wrench
def wrench_to_wrench_stamped(
    tau: ArrayLike, stamp_ns: int, *, convention: str = "NED", frame_id: str | None = None
) -> "WrenchStamped":
    """geometry_msgs/WrenchStamped of a body wrench [X, Y, Z, K, M, N] (FRD; FLU if convention='ENU')."""
    from geometry_msgs.msg import WrenchStamped

    conv = check_convention(convention)
    fx, fy, fz, mx, my, mz = _floats(tau, 6, "wrench")
    if conv == "ENU":
        fy, fz, my, mz = -fy, -fz, -my, -mz
    msg = WrenchStamped()
    _fill_header(msg.header, stamp_ns, body_frame_id(conv) if frame_id is None else frame_id)
    f, t = msg.wrench.force, msg.wrench.torque
    f.x, f.y, f.z = fx, fy, fz
    t.x, t.y, t.z = mx, my, mz
    return msg


def wrench_stamped_to_wrench(msg: Any, convention: str = "NED") -> NDArray[np.float64]:
    """Body wrench (6,) in FRD of a WrenchStamped written in ``convention`` ('NED', 'ENU', 'auto')."""
    conv = _reader_convention(convention, msg.header.frame_id)
    f, t = msg.wrench.force, msg.wrench.torque
    if conv == "ENU":
        return np.array([f.x, -f.y, -f.z, t.x, -t.y, -t.z], dtype=np.float64)
    return np.array([f.x, f.y, f.z, t.x, t.y, t.z], dtype=np.float64)


# =========================================================================== thrusts
def _names(names: Iterable[str]) -> tuple[str, ...]:
    out = tuple(str(n) for n in names)
    if not out:
        raise ValueError("at least one name is required (an empty float64 sequence breaks rosbags, see module doc)")
    if len(set(out)) != len(out):
        raise ValueError(f"names must be unique, got {out}")
    return out


def thrusts_to_float64_multi_array(forces: ArrayLike, names: Iterable[str] = THRUSTER_NAMES) -> "Float64MultiArray":
    """std_msgs/Float64MultiArray of thruster forces (N): one dimension labelled 'thrusters:<names>'."""
    from std_msgs.msg import Float64MultiArray, MultiArrayDimension

    nm = _names(names)
    values = _floats(forces, len(nm), "thruster forces")
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=thrust_layout_label(nm), size=len(nm), stride=len(nm))]
    msg.layout.data_offset = 0
    msg.data = array.array("d", values)
    return msg


def float64_multi_array_to_thrusts(msg: Any, names: Iterable[str] = THRUSTER_NAMES) -> NDArray[np.float64]:
    """Thruster forces (len(names),) in the order of ``names``.

    If the layout label lists thruster names (thrust_layout_label), values are matched by name
    (ValueError if a requested name is missing); without a label the size must equal len(names).
    """
    nm = tuple(names)
    data = np.asarray(msg.data, dtype=np.float64)
    offset = int(msg.layout.data_offset)
    dims = list(msg.layout.dim)
    labelled = parse_thrust_layout_label(dims[0].label) if len(dims) == 1 else None
    if labelled is not None:
        if len(data) - offset != len(labelled):
            raise ValueError(f"layout lists {len(labelled)} thrusters but data has {len(data) - offset} values")
        index = {n: i for i, n in enumerate(labelled)}
        missing = [n for n in nm if n not in index]
        if missing:
            raise ValueError(f"thrusters {missing} not in layout {labelled}")
        return data[offset + np.array([index[n] for n in nm], dtype=np.intp)].copy()
    if len(data) - offset != len(nm):
        raise ValueError(f"expected {len(nm)} thruster forces, got {len(data) - offset}")
    return data[offset:].copy()


def thrust_to_float64(force: float) -> "Float64":
    """std_msgs/Float64 of one thrust (N), for the per-thruster cmd_thrust topics."""
    from std_msgs.msg import Float64

    return Float64(data=float(force))


def float64_to_thrust(msg: Any) -> float:
    """The thrust (N) of a std_msgs/Float64."""
    return float(msg.data)


def labelled_vector_to_joint_state(
    labels: Iterable[str], values: ArrayLike, stamp_ns: int, *, frame_id: str = "", field: str = "position"
) -> "JointState":
    """sensor_msgs/JointState used as a stamped labelled vector: name = labels, ``field`` = values.

    The other two float arrays are NaN of the same length (never empty: see module doc).
    """
    from sensor_msgs.msg import JointState

    if field not in ("position", "velocity", "effort"):
        raise ValueError(f"field must be position, velocity or effort, got {field!r}")
    nm = _names(labels)
    vals = _double_array(_floats(values, len(nm), "values"))
    msg = JointState()
    _fill_header(msg.header, stamp_ns, frame_id)
    msg.name = list(nm)
    filler = _nan_array(len(nm))
    msg.position = vals if field == "position" else filler
    msg.velocity = vals if field == "velocity" else array.array("d", filler)
    msg.effort = vals if field == "effort" else array.array("d", filler)
    return msg


def joint_state_values(msg: Any, names: Iterable[str] | None = None, field: str = "position") -> NDArray[np.float64]:
    """Values of ``field`` for ``names`` (matched by name; None = all, in message order)."""
    arr = np.asarray(getattr(msg, field), dtype=np.float64)
    msg_names = [str(n) for n in msg.name]
    if len(arr) != len(msg_names):
        raise ValueError(f"JointState.{field} has {len(arr)} values for {len(msg_names)} names")
    if names is None:
        return arr.copy()
    index = {n: i for i, n in enumerate(msg_names)}
    wanted = tuple(names)
    missing = [n for n in wanted if n not in index]
    if missing:
        raise ValueError(f"names {missing} not in JointState {msg_names}")
    return arr[np.array([index[n] for n in wanted], dtype=np.intp)].copy()


def joint_state_to_labelled_vector(msg: Any, field: str = "position") -> tuple[tuple[str, ...], NDArray[np.float64]]:
    """(labels, values) of a JointState used as a labelled vector."""
    return tuple(str(n) for n in msg.name), joint_state_values(msg, None, field)


def thrusts_to_joint_state(
    forces: ArrayLike, stamp_ns: int, names: Iterable[str] = THRUSTER_NAMES, *, frame_id: str = BODY_FRAME_FRD
) -> "JointState":
    """Stamped thrust record: name = thruster names, effort = forces (N), position/velocity NaN."""
    return labelled_vector_to_joint_state(names, forces, stamp_ns, frame_id=frame_id, field="effort")


def joint_state_to_thrusts(msg: Any, names: Iterable[str] = THRUSTER_NAMES) -> NDArray[np.float64]:
    """Thruster forces (N) from a thrust-record JointState, in the order of ``names``."""
    return joint_state_values(msg, names, "effort")


# =========================================================================== path
def subsample_indices(n: int, stride: int = 1, max_poses: int | None = None) -> NDArray[np.intp]:
    """Indices 0, s, 2s, ... plus the last one; s = stride, raised so at most max_poses remain."""
    if n < 0 or stride < 1 or (max_poses is not None and max_poses < 2):
        raise ValueError("need n >= 0, stride >= 1 and max_poses >= 2")
    if n == 0:
        return np.zeros(0, dtype=np.intp)
    s = stride
    if max_poses is not None and n > max_poses:
        s = max(s, -(-(n - 1) // (max_poses - 1)))
    idx = np.arange(0, n, s, dtype=np.intp)
    if idx[-1] != n - 1:
        idx = np.append(idx, n - 1)
    return idx


def eta_samples_to_path(
    eta: ArrayLike,
    stamps_ns: ArrayLike | None = None,
    *,
    header_stamp_ns: int | None = None,
    convention: str = "NED",
    frame_id: str | None = None,
    stride: int = 1,
    max_poses: int | None = None,
) -> "Path":
    """nav_msgs/Path of pose samples eta (N, 6) (NED), optionally subsampled (first and last kept).

    ``stamps_ns`` (N,) integer ns stamp each pose (default: the header stamp); the header stamp
    defaults to the first sample's stamp, or 0.
    """
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Path

    conv = check_convention(convention)
    e = np.asarray(eta, dtype=np.float64)
    if e.ndim != 2 or e.shape[1] != 6:
        raise ValueError(f"eta: expected shape (N, 6), got {e.shape}")
    stamps: list[int] | None = None
    if stamps_ns is not None:
        st = np.asarray(stamps_ns)
        if st.shape != (e.shape[0],) or not np.issubdtype(st.dtype, np.integer):
            raise ValueError(f"stamps_ns: expected ({e.shape[0]},) integers, got {st.shape} {st.dtype}")
        stamps = [int(v) for v in st.tolist()]
    if header_stamp_ns is None:
        header_stamp_ns = stamps[0] if stamps else 0
    fid = world_frame_id(conv) if frame_id is None else frame_id
    msg = Path()
    _fill_header(msg.header, header_stamp_ns, fid)
    poses = []
    for i in subsample_indices(e.shape[0], stride, max_poses).tolist():
        x, y, z, qw, qx, qy, qz = _state_to_parts(np.concatenate([e[i], np.zeros(6)]), conv)[:7]
        ps = PoseStamped()
        _fill_header(ps.header, stamps[i] if stamps is not None else header_stamp_ns, fid)
        ps.pose.position.x, ps.pose.position.y, ps.pose.position.z = x, y, z
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = qx, qy, qz, qw
        poses.append(ps)
    msg.poses = poses
    return msg


def path_to_eta_samples(msg: Any, convention: str = "NED") -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """(stamps_ns (N,) int64, eta (N, 6) NED) of a nav_msgs/Path."""
    conv = _reader_convention(convention, msg.header.frame_id)
    poses = list(msg.poses)
    stamps = np.array([stamp_to_ns(ps.header.stamp) for ps in poses], dtype=np.int64)
    eta = np.zeros((len(poses), 6))
    for i, ps in enumerate(poses):
        p, o = ps.pose.position, ps.pose.orientation
        qw, qx, qy, qz = float(o.w), float(o.x), float(o.y), float(o.z)
        px, py, pz = float(p.x), float(p.y), float(p.z)
        if conv == "ENU":
            qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)
            px, py, pz = py, px, -pz
        eta[i, :3] = (px, py, pz)
        eta[i, 3:] = quat_to_euler_tuple(qw, qx, qy, qz)
    return stamps, eta


# =========================================================================== diagnostics
DIAGNOSTIC_OK = 0
DIAGNOSTIC_WARN = 1
DIAGNOSTIC_ERROR = 2
DIAGNOSTIC_STALE = 3


def diagnostic_status(
    name: str, level: int, message: str, values: Mapping[str, Any] | None = None, *, hardware_id: str = ""
) -> "DiagnosticStatus":
    """diagnostic_msgs/DiagnosticStatus; level 0..3 (OK, WARN, ERROR, STALE); values become KeyValue strings."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    if level not in (DIAGNOSTIC_OK, DIAGNOSTIC_WARN, DIAGNOSTIC_ERROR, DIAGNOSTIC_STALE):
        raise ValueError(f"diagnostic level must be 0..3, got {level!r}")
    st = DiagnosticStatus(level=bytes([level]), name=name, message=message, hardware_id=hardware_id)
    st.values = [KeyValue(key=str(k), value=str(v)) for k, v in (values or {}).items()]
    return st


def diagnostic_array(stamp_ns: int, statuses: Iterable[Any]) -> "DiagnosticArray":
    """diagnostic_msgs/DiagnosticArray stamped at integer nanoseconds."""
    from diagnostic_msgs.msg import DiagnosticArray

    msg = DiagnosticArray()
    _fill_header(msg.header, stamp_ns, "")
    msg.status = list(statuses)
    return msg


def diagnostic_level(status: Any) -> int:
    """Level of a DiagnosticStatus as int (rclpy gives bytes, rosbags an int)."""
    lvl = status.level
    return lvl[0] if isinstance(lvl, (bytes, bytearray)) else int(lvl)


def stamp_problem(stamp: Any) -> str | None:
    """None if a Time is well formed (0 <= nanosec < 1e9), else the reason. Whether a decoded input may
    drive the controller (frames, finite values, quaternion, age) is auv_control.safety.input_validation's job."""
    try:
        n = int(stamp.nanosec)
    except (AttributeError, TypeError, ValueError):
        return "stamp has no integer nanosec"
    if not 0 <= n < NS_PER_S:
        return f"stamp nanosec {n} outside [0, 1e9)"
    return None
