"""Read a run bag (runner or DDS recorder) back into plain arrays with rosbags' AnyReader (no ROS needed).

Samples are ordered and keyed by ``header.stamp`` (simulated time, integer ns), never by receive
time; header-less topics (thrust arrays) by their bag timestamp. Angles come back wrapped to
(-pi, pi] (a quaternion carries no turn count); ``continuous_angles`` restores continuity.
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator

import numpy as np
from numpy.typing import NDArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.cdr import jazzy_typestore
from auv_msgs_py.topics import DEFAULT_PREFIX, TOPICS


@dataclass(frozen=True)
class RawMessage:
    """One bag entry: bag timestamp (ns), raw CDR bytes and the connection's message type."""

    timestamp: int
    data: bytes
    msgtype: str


def read_raw_messages(path: str | os.PathLike[str]) -> dict[str, list[RawMessage]]:
    """{topic: [RawMessage, ...] in bag order} for every connection of the bag."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list[RawMessage]] = {}
    with AnyReader([Path(path)], default_typestore=jazzy_typestore()) as reader:
        for c in reader.connections:
            out.setdefault(c.topic, [])
        for connection, timestamp, data in reader.messages():
            out[connection.topic].append(RawMessage(int(timestamp), bytes(data), connection.msgtype))
    return out


def iter_decoded(path: str | os.PathLike[str], topic: str) -> Iterator[tuple[int, Any]]:
    """(bag timestamp, rosbags message object) of one topic, in bag order."""
    from rosbags.highlevel import AnyReader

    with AnyReader([Path(path)], default_typestore=jazzy_typestore()) as reader:
        conns = [c for c in reader.connections if c.topic == topic]
        for connection, timestamp, data in reader.messages(connections=conns):
            yield int(timestamp), reader.deserialize(data, connection.msgtype)


def read_decoded(path: str | os.PathLike[str], topics: list[str] | None = None) -> dict[str, list[tuple[int, Any]]]:
    """{topic: [(bag timestamp, rosbags message), ...]} of ``topics`` (None: all), in one pass over the bag."""
    from rosbags.highlevel import AnyReader

    out: dict[str, list[tuple[int, Any]]] = {}
    with AnyReader([Path(path)], default_typestore=jazzy_typestore()) as reader:
        conns = [c for c in reader.connections if topics is None or c.topic in topics]
        for c in conns:
            out.setdefault(c.topic, [])
        for connection, timestamp, data in reader.messages(connections=conns):
            out[connection.topic].append((int(timestamp), reader.deserialize(data, connection.msgtype)))
    return out


def continuous_angles(angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """np.unwrap along the samples (axis 0): undo the (-pi, pi] wrap of angles read from quaternions."""
    return np.unwrap(np.asarray(angles, dtype=np.float64), axis=0)


@dataclass
class RunArrays:
    """A run bag as arrays over its samples (ordered by stamp)."""

    t_ns: NDArray[np.int64]
    x_true: NDArray[np.float64]
    x_meas: NDArray[np.float64]
    eta_ref: NDArray[np.float64]
    nu_ref: NDArray[np.float64]
    tau_c: NDArray[np.float64]
    tau_ext: NDArray[np.float64]
    thrusts: NDArray[np.float64]
    thruster_names: tuple[str, ...]
    labelled: dict[str, tuple[tuple[str, ...], NDArray[np.float64]]] = field(default_factory=dict)
    path_t_ns: NDArray[np.int64] | None = None
    path_eta: NDArray[np.float64] | None = None

    @property
    def t(self) -> NDArray[np.float64]:
        return self.t_ns * 1e-9

    def labelled_column(self, key: str, label: str) -> NDArray[np.float64]:
        """Column ``label`` of the labelled topic ``key`` (e.g. reference_model_state, 'x_m.x')."""
        labels, values = self.labelled[key]
        return values[:, labels.index(label)]


def _stamped(decoded: dict[str, list[tuple[int, Any]]], topic: str, convert: Any) -> tuple[NDArray[np.int64], list[Any]]:
    if topic not in decoded:
        raise ValueError(f"bag has no topic {topic}")
    stamps: list[int] = []
    values: list[Any] = []
    for _, msg in decoded[topic]:
        stamps.append(conv.header_stamp_ns(msg))
        values.append(convert(msg))
    order = np.argsort(np.array(stamps, dtype=np.int64), kind="stable")
    return np.array(stamps, dtype=np.int64)[order], [values[i] for i in order]


def read_run_arrays(path: str | os.PathLike[str], prefix: str = DEFAULT_PREFIX) -> RunArrays:
    """Arrays of a run bag: states, reference, wrenches, thrusts and the labelled controller internals."""
    name = {key: TOPICS[key].resolve(prefix) for key in TOPICS if not TOPICS[key].is_pattern}
    bag = read_decoded(path, list(name.values()))
    t_ns, x_true = _stamped(bag, name["odom_true"], conv.odometry_to_state)
    t_meas, x_meas = _stamped(bag, name["odom_measured"], conv.odometry_to_state)
    t_ref, ref = _stamped(bag, name["reference_state"], conv.odometry_to_reference)
    t_cmd, tau_c = _stamped(bag, name["commanded_wrench"], conv.wrench_stamped_to_wrench)
    t_dist, tau_ext = _stamped(bag, name["disturbance_wrench"], conv.wrench_stamped_to_wrench)
    t_thr, thr = _stamped(bag, name["thruster_forces_stamped"],
                          lambda m: (tuple(str(n) for n in m.name), conv.joint_state_values(m, None, "effort")))
    for other, what in ((t_meas, "odom_measured"), (t_ref, "reference_state"), (t_cmd, "commanded_wrench"),
                        (t_dist, "disturbance_wrench"), (t_thr, "thruster_forces_stamped")):
        if not np.array_equal(other, t_ns):
            raise ValueError(f"{what} stamps do not match odom_true stamps")
    labelled: dict[str, tuple[tuple[str, ...], NDArray[np.float64]]] = {}
    for key in ("reference_model_state", "membership_degrees", "adaptive_gain_norms"):
        if name[key] in bag:
            t_l, rows = _stamped(bag, name[key], conv.joint_state_to_labelled_vector)
            if not np.array_equal(t_l, t_ns):
                raise ValueError(f"{key} stamps do not match odom_true stamps")
            labelled[key] = (rows[0][0], np.array([r[1] for r in rows]))
    path_t = path_eta = None
    for _, msg in bag.get(name["reference_path"], []):
        path_t, path_eta = conv.path_to_eta_samples(msg)
    names = thr[0][0] if thr else ()
    return RunArrays(
        t_ns=t_ns, x_true=np.array(x_true), x_meas=np.array(x_meas),
        eta_ref=np.array([r[0] for r in ref]), nu_ref=np.array([r[1] for r in ref]),
        tau_c=np.array(tau_c), tau_ext=np.array(tau_ext), thrusts=np.array([r[1] for r in thr]),
        thruster_names=names, labelled=labelled, path_t_ns=path_t, path_eta=path_eta,
    )


def read_topic_list(path: str | os.PathLike[str]) -> dict[str, str]:
    """{topic: message type} of a bag's connections."""
    from rosbags.highlevel import AnyReader

    with AnyReader([Path(path)], default_typestore=jazzy_typestore()) as reader:
        return {c.topic: c.msgtype for c in reader.connections}


__all__ = ["RawMessage", "RunArrays", "continuous_angles", "iter_decoded", "read_decoded", "read_raw_messages",
           "read_run_arrays", "read_topic_list"]
