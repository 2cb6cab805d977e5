"""Read a bag (runner or DDS recorder, any state opening.open_bag accepts) back: raw messages, rosbags
messages, or a run bag as a RunRecord (no ROS needed).

Samples are ordered and keyed by ``header.stamp`` (simulated time, integer ns), never by receive
time; header-less topics (thrust arrays) by their bag timestamp. Angles come back wrapped to
(-pi, pi] (a quaternion carries no turn count); ``run_record.continuous_angles`` restores continuity.
"""
from __future__ import annotations

import os
from typing import Any, Iterable

import numpy as np
from numpy.typing import NDArray

from auv_msgs_py import conversions as conv
from auv_msgs_py.cdr import jazzy_typestore
from auv_msgs_py.frames import quat_to_euler_tuple
from auv_msgs_py.topics import DEFAULT_NAMESPACE, TOPICS

from .cache import decode_topics
from .decoding import TopicArrays
from .input_errors import EvaluationInputError
from .mcap_index import RawTopic
from .opening import OpenedBag, open_bag
from .run_record import INTERNAL_TOPIC_KEYS, LabelledSeries, RunRecord


def read_raw_messages(path: str | os.PathLike[str], topics: Iterable[str] | None = None) -> dict[str, RawTopic]:
    """{topic: RawTopic (bag times, CDR payloads) in bag order} of ``topics`` (None: every connection)."""
    with open_bag(path) as bag:
        return bag.read(bag.topics if topics is None else topics)


def read_decoded(path: str | os.PathLike[str], topics: Iterable[str] | None = None) -> dict[str, list[tuple[int, Any]]]:
    """{topic: [(bag timestamp, rosbags message), ...]} of ``topics`` (None: all), in bag order."""
    ts = jazzy_typestore()
    return {topic: [(int(t), ts.deserialize_cdr(bytes(d), raw.msgtype)) for t, d in zip(raw.timestamps, raw.datas)]
            for topic, raw in read_raw_messages(path, topics).items()}


#: Topic keys read_run_record needs (the others, e.g. /clock and the per-thruster Float64s, are not read).
RUN_TOPIC_KEYS: tuple[str, ...] = (
    "odom_true", "odom_measured", "reference_state", "commanded_wrench", "disturbance_wrench",
    "thruster_forces_stamped") + INTERNAL_TOPIC_KEYS + ("reference_path",)


def _sorted_by_stamp(stamps: NDArray[np.int64], *columns: NDArray[np.float64]) -> tuple[NDArray[np.int64], ...]:
    order = np.argsort(stamps, kind="stable")
    return (stamps[order],) + tuple(c[order] for c in columns)


def _euler_rows(orientation: NDArray[np.float64]) -> NDArray[np.float64]:
    """(n, 3) ZYX angles of (n, 4) [x, y, z, w] quaternions, row by row with conversions' scalar formula.

    The scalar frames.quat_to_euler_tuple (what conversions.odometry_to_state uses) keeps the numbers
    bit-identical to decoding each message with rosbags; ~2 us a row.
    """
    if orientation.shape[0] == 0:
        return np.zeros((0, 3))
    return np.array([quat_to_euler_tuple(w, x, y, z) for x, y, z, w in orientation.tolist()], dtype=np.float64)


def _odometry(arrays: TopicArrays) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """(stamps, (n, 12) [eta; nu]) of an Odometry topic read as NED/FRD (conversions.odometry_to_state)."""
    f = arrays.fields
    if not f:
        return arrays.stamps_ns, np.zeros((0, 12))
    x = np.column_stack([f["position"], _euler_rows(f["orientation"]), f["linear"], f["angular"]])
    return _sorted_by_stamp(arrays.stamps_ns, x)  # type: ignore[return-value]


def _wrench(arrays: TopicArrays) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    f = arrays.fields
    if not f:
        return arrays.stamps_ns, np.zeros((0, 6))
    return _sorted_by_stamp(arrays.stamps_ns, np.column_stack([f["force"], f["torque"]]))  # type: ignore[return-value]


def _joint_state(arrays: TopicArrays, fld: str) -> tuple[NDArray[np.int64], tuple[str, ...], NDArray[np.float64]]:
    names = tuple(str(n) for n in arrays.strings.get("name", ()))
    if not arrays.fields:
        return arrays.stamps_ns, names, np.zeros((0, len(names)))
    t, values = _sorted_by_stamp(arrays.stamps_ns, arrays.fields[fld])
    return t, names, values


class StampMismatch(ValueError):
    """A per-sample topic's header stamps are not the true odometry's (a realtime bag: missed samples,
    keep-alive commands repeating a stamp); run_metrics.metrics_document then aligns a copy."""


def read_run_record(path: str | os.PathLike[str], prefix: str = DEFAULT_NAMESPACE) -> RunRecord:
    """The RunRecord of a run bag: states, reference, wrenches, thrusts, the controller internals and the path.

    Reads only the topics in RUN_TOPIC_KEYS, through opening (MCAP chunk/message indexes) and decoding
    (columnar CDR decoding of fixed-layout messages, checked against rosbags on the first and last
    message, per-message rosbags decoding otherwise), keeping the decoded topics next to the bag
    (cache: the job's later auv-evaluate reuses them). Same numbers as converting each message with
    auv_msgs_py.conversions (NED/FRD as written).
    """
    try:
        opened = open_bag(path)
    except EvaluationInputError as exc:
        raise ValueError(str(exc)) from None
    with opened:
        return run_record_of(opened, prefix)


def run_record_of(bag: OpenedBag, prefix: str = DEFAULT_NAMESPACE) -> RunRecord:
    """read_run_record on a bag already opened with opening.open_bag (reads it; closes it)."""
    name = {key: TOPICS[key].resolve(prefix) for key in RUN_TOPIC_KEYS}
    for key in RUN_TOPIC_KEYS[:6]:
        if name[key] not in bag.topics:
            bag.close()
            raise ValueError(f"bag has no topic {name[key]}")
    try:
        arrays = decode_topics(bag, [name[k] for k in RUN_TOPIC_KEYS if k != "reference_path"])
        raw = bag.read([name["reference_path"]])
    except EvaluationInputError as exc:
        raise ValueError(str(exc) if exc.path is not None else exc.problem) from None
    finally:
        bag.close()

    def decoded(key: str) -> TopicArrays:
        return arrays[name[key]]

    t_ns, x_true = _odometry(decoded("odom_true"))
    t_meas, x_meas = _odometry(decoded("odom_measured"))
    t_ref, ref = _odometry(decoded("reference_state"))
    t_cmd, tau_c = _wrench(decoded("commanded_wrench"))
    t_dist, tau_ext = _wrench(decoded("disturbance_wrench"))
    t_thr, names, thrusts = _joint_state(decoded("thruster_forces_stamped"), "effort")
    for other, what in ((t_meas, "odom_measured"), (t_ref, "reference_state"), (t_cmd, "commanded_wrench"),
                        (t_dist, "disturbance_wrench"), (t_thr, "thruster_forces_stamped")):
        if not np.array_equal(other, t_ns):
            raise StampMismatch(f"{what} stamps do not match odom_true stamps")
    internals: dict[str, LabelledSeries] = {}
    for key in INTERNAL_TOPIC_KEYS:
        if name[key] in arrays:
            t_l, labels, values = _joint_state(decoded(key), "position")
            if not np.array_equal(t_l, t_ns):
                raise StampMismatch(f"{key} stamps do not match odom_true stamps")
            frame_id = decoded(key).strings.get("frame_id", ("",))[0]
            internals[key] = LabelledSeries(labels, values, frame_id)
    path_t = path_eta = None
    path_raw = raw.get(name["reference_path"])
    if path_raw is not None and path_raw.datas:
        msg = jazzy_typestore().deserialize_cdr(bytes(path_raw.datas[-1]), path_raw.msgtype)
        path_t, path_eta = conv.path_to_eta_samples(msg)
    return RunRecord(
        t_ns=t_ns, x_true=x_true, x_meas=x_meas, eta_ref=ref[:, :6].copy(), nu_ref=ref[:, 6:].copy(),
        tau_c=tau_c, tau_ext=tau_ext, thrusts=thrusts, thruster_names=names if thrusts.shape[0] else (),
        internals=internals, path_t_ns=path_t, path_eta=path_eta,
    )


__all__ = ["RUN_TOPIC_KEYS", "StampMismatch", "read_decoded", "read_raw_messages",
           "read_run_record", "run_record_of"]
