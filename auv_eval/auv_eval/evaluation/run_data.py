"""One run as the evaluator sees it after reading its bag: aligned NED/FRD arrays plus what is known about it."""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from .run_discovery import RunSource


@dataclass
class RunData:
    """Arrays over the aligned samples (first axis), all in the suite's conventions (NED world, FRD body).

    t is seconds since the first state stamp (``t0_ns``); x the state [eta; nu] (nu NaN when the
    state topic carries no twist); eta_ref the reference the errors are taken against (the
    controller's own when it could be rebuilt, see ``reference_for_rms``); optional series are None
    when the bag lacks their topic.
    """

    source: RunSource
    t: NDArray[np.float64]
    stamps_ns: NDArray[np.int64]
    t0_ns: int
    x: NDArray[np.float64]
    has_twist: bool
    eta_ref: NDArray[np.float64]
    guidance_eta_ref: NDArray[np.float64]
    reference_for_rms: str
    unwrapped_angles: NDArray[np.float64] | None = None
    thrusts: NDArray[np.float64] | None = None
    thruster_names: tuple[str, ...] = ()
    thrust_limits: NDArray[np.float64] | None = None
    tau_ext: NDArray[np.float64] | None = None
    memberships: NDArray[np.float64] | None = None
    membership_labels: tuple[str, ...] = ()
    trajectory_kind: str = "unknown"  # spiral | regulation | unknown (from the scenario or the reference's shape)
    topics: dict[str, str] = field(default_factory=dict)  # {role: topic used}
    conventions: dict[str, str] = field(default_factory=dict)  # {role: NED | ENU}
    alignment: dict[str, str] = field(default_factory=dict)  # {role: exact | hold}
    warnings: list[str] = field(default_factory=list)
    skipped: list[str] = field(default_factory=list)
    bag_mode: str = "rosbags"
    storage: str = "mcap"
    scenario_info: dict[str, Any] = field(default_factory=dict)

    @property
    def samples(self) -> int:
        return int(self.t.shape[0])

    @property
    def label(self) -> str:
        return self.source.label or self.source.controller

    @property
    def scenario(self) -> str:
        return self.source.scenario

    @property
    def controller(self) -> str:
        return self.source.controller


__all__ = ["RunData"]
