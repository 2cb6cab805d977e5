"""The one run object: a run as arrays over its samples (runner, run bags, auv-evaluate)."""
from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Mapping

import numpy as np
from numpy.typing import NDArray

from auv_control.nodes.internal_topics import INTERNAL_TOPIC_KEYS, internal_vectors
from auv_msgs_py.vector_layouts import THRUSTER_NAMES


def continuous_angles(angles: NDArray[np.float64]) -> NDArray[np.float64]:
    """np.unwrap along the samples (axis 0): undo the (-pi, pi] wrap of angles read from quaternions."""
    return np.unwrap(np.asarray(angles, dtype=np.float64), axis=0)


@dataclass(frozen=True)
class LabelledSeries:
    """A labelled vector per sample for a JointState topic: labels (m,), values (n, m), frame id."""

    labels: tuple[str, ...]
    values: NDArray[np.float64]
    frame_id: str = ""


@dataclass(frozen=True)
class RunRecord:
    """One run as plain arrays over samples k = 0 .. N (first axis), NED/FRD: what the runner writes
    (writer.write_run_bag), what reading a run bag gives back (reading.read_run_record) and what
    auv-evaluate reads from any bag (evaluation.run_loading.load_run, which fills ``provenance``).

    x_true is the vehicle state (for a bag without the true odometry: the state topic the evaluator
    chose; twist NaN when it carries none), x_meas the measured odometry (what the noise injector
    publishes), eta_ref the guidance reference, eta_tracked the reference the controller tracked
    (authors' heading rule; None: eta_ref), tau_c the demanded wrench, thrusts the saturated forces,
    tau_ext the disturbance wrench. The optional arrays are None where a bag lacks their topic (the
    runner and read_run_record always give them). ``internals`` maps a topic key (reference_model_state,
    membership_degrees, adaptive_gain_norms) to its labelled series. Times: t = (t_ns - t0_ns) s.
    """

    t_ns: NDArray[np.int64]
    x_true: NDArray[np.float64]
    eta_ref: NDArray[np.float64]
    x_meas: NDArray[np.float64] | None = None
    nu_ref: NDArray[np.float64] | None = None
    tau_c: NDArray[np.float64] | None = None
    thrusts: NDArray[np.float64] | None = None
    tau_ext: NDArray[np.float64] | None = None
    path_eta: NDArray[np.float64] | None = None  # the reference path (None: a bag without one)
    path_t_ns: NDArray[np.int64] | None = None
    controller: str = ""
    thruster_names: tuple[str, ...] = THRUSTER_NAMES
    internals: Mapping[str, LabelledSeries] = field(default_factory=dict)
    diverged_from: int | None = None  # first sample index flagged as diverged (diagnostics ERROR)
    #: (pose 6x6, twist 6x6) covariance written on every measured odometry message, NED/FRD: the noise
    #: model's covariance() as the noise node publishes it (auv_sim noise_node); None: all zero (no noise).
    measured_covariance: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None
    #: the estimator's filtered odometry (n, 12) and its (pose, twist) covariance blocks (n, 2, 6, 6),
    #: NED/FRD; None: no estimator ran (no odom_filtered topic)
    x_filtered: NDArray[np.float64] | None = None
    filtered_covariance: NDArray[np.float64] | None = None
    t0_ns: int = 0
    eta_tracked: NDArray[np.float64] | None = None
    thrust_limits: NDArray[np.float64] | None = None  # (m,) N; None: unknown
    #: where the arrays came from when auv-evaluate read them (evaluation.run_loading.Provenance)
    provenance: Any = None

    def __post_init__(self) -> None:
        n = self.t_ns.shape[0]
        for name, cols in (("x_true", 12), ("x_meas", 12), ("eta_ref", 6), ("nu_ref", 6), ("tau_c", 6),
                           ("tau_ext", 6), ("eta_tracked", 6)):
            a = getattr(self, name)
            if a is not None and a.shape != (n, cols):
                raise ValueError(f"RunRecord.{name} must be ({n}, {cols}), got {a.shape}")
        if self.thrusts is not None and self.thrusts.shape != (n, len(self.thruster_names)):
            raise ValueError(f"RunRecord.thrusts must be ({n}, {len(self.thruster_names)}), got {self.thrusts.shape}")
        if self.x_filtered is not None and (self.x_filtered.shape != (n, 12) or self.filtered_covariance is None
                                            or self.filtered_covariance.shape != (n, 2, 6, 6)):
            raise ValueError(f"RunRecord.x_filtered must be ({n}, 12) with filtered_covariance ({n}, 2, 6, 6)")
        for key, s in self.internals.items():
            if key not in INTERNAL_TOPIC_KEYS:
                raise ValueError(f"internals key {key!r} is not one of {INTERNAL_TOPIC_KEYS}")
            if s.values.shape != (n, len(s.labels)):
                raise ValueError(f"internals[{key!r}] must be ({n}, {len(s.labels)}), got {s.values.shape}")

    @property
    def samples(self) -> int:
        return int(self.t_ns.shape[0])

    @cached_property
    def t(self) -> NDArray[np.float64]:
        """Sample times (s) since t0_ns (computed once: the figures read it per line)."""
        return (self.t_ns - self.t0_ns) * 1e-9

    @property
    def tracked(self) -> NDArray[np.float64]:
        """The reference the errors are taken against: eta_tracked, else eta_ref."""
        return self.eta_ref if self.eta_tracked is None else self.eta_tracked

    @cached_property
    def unwrapped_angles(self) -> NDArray[np.float64] | None:
        """(n, 3) the angles of x_true made continuous (np.unwrap), None if they are not finite everywhere."""
        angles = self.x_true[:, 3:6]
        return continuous_angles(angles) if np.all(np.isfinite(angles)) else None

    def internal_column(self, key: str, label: str) -> NDArray[np.float64]:
        """Column ``label`` of the internal topic ``key`` (e.g. reference_model_state, 'x_m.x')."""
        series = self.internals[key]
        return series.values[:, series.labels.index(label)]


def controller_internal_series(controller: str, internals: Mapping[str, np.ndarray]) -> dict[str, LabelledSeries]:
    """A controller's logged internals (closed_loop result, (n, ...) arrays) as the internal topics' series
    (auv_control.nodes.internal_topics.internal_vectors, the labelling the controller node publishes)."""
    return {key: LabelledSeries(labels, values, frame_id)
            for key, (labels, values, frame_id) in internal_vectors(controller, internals, series=True).items()}


__all__ = ["INTERNAL_TOPIC_KEYS", "LabelledSeries", "RunRecord", "continuous_angles", "controller_internal_series"]
