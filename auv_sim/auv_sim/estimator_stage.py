"""The state estimator as a stage of the closed loop (measurement -> estimate -> controller), and the
scenario's ``estimator:`` section that switches it on and sets it up.

Stage (``FeedbackEstimator``), at the sensor rate (every plant step): the EKF
(auv_sim.estimation.VehicleEkf) starts at the prior x0 = the scenario's initial state (which the
controller is reset to as well) with P0 = diag(initial_std^2); sample 0 is an update(z_0) of that
prior, every later sample k predict(f_{k-1}, dt) then update(z_k), f_{k-1} the thrusts applied over
[t_{k-1}, t_k] (the plant's
input: the controller's saturated forces, not its unsaturated wrench demand tau_c, which differs
from what acts whenever a thruster saturates).

Attitude: an attitude that travelled as a quaternion comes back as the ZYX triple with |theta| <=
pi/2, while (phi, theta, psi) and (phi + pi, pi - theta, psi + pi) are the same rotation. The paper's
noise (one draw on all six pose components, |n| > pi/2 in 11 % of the draws at k = 1) puts theta
beyond pi/2, so the decoded triple no longer matches the common-mode draw on the positions: fused
as it is, the filter gated it, and when it was the first sample the filter started on the wrong
triple and gated every later sample (measured: 298 of 300, when the filter started at the first
measurement). Each sample therefore uses the triple the filter finds more likely (the smaller
Mahalanobis distance to its prediction), its angles on the prediction's branch (VehicleEkf.update_pose
with either_triple: both candidates share the update's one 6x6 solve). Starting from the prior
rather than from the first measurement also keeps the first estimate's pitch small: an estimate with |theta| > pi/2 would itself reach the controller node as the
other triple (the in-process loop, fed the float estimate, would then no longer match DDS). The in-process loop (auv_eval.experiment.closed_loop)
and the estimator node (auv_sim.nodes.estimator_node) both call it, so their estimates agree bit for
bit.

Section (``build_estimator``)::

    estimator:
      enabled: auto            # true | false | auto: on when the noise section perturbs the controller's
                               # feedback (an active model in mode sensor); resolved files carry the bool
      measurement_noise: sensor_model   # R from the noise model's covariance() (EstimatorConfig.from_sensor_noise);
                               # explicit: pose_std, pose_common_std, velocity_std, fuse_velocity as given
      <any other EstimatorConfig field>: integrator, initial_std, acceleration_std, pose_walk_std,
                               # minimum_std, gate_probability, wrench_walk_std, wrench_initial_std

Absent, the section is ``enabled: false``; the paper profile pins that, the default profile sets
``auto``. With the authors' noise mode the controller's feedback is the true state, so an enabled
estimator there is an error.
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Literal, Optional

import numpy as np

from auv_msgs_py.config_loading import ConfigError, build_dataclass, require_mapping

from .estimation import EstimatorConfig, VehicleEkf
from .sensor_noise import build_sensor_noise
from .vehicle import Vehicle

if TYPE_CHECKING:
    from .nodes.scenario_sections import NoiseSetting

MeasurementNoise = Literal["sensor_model", "explicit"]
MEASUREMENT_NOISE: tuple[str, ...] = ("sensor_model", "explicit")
#: EstimatorConfig fields that ``measurement_noise: sensor_model`` derives from the noise section.
MEASUREMENT_FIELDS: tuple[str, ...] = ("pose_std", "pose_common_std", "velocity_std", "fuse_velocity")


class FeedbackEstimator:
    """The EKF between the measured odometry and the controller (module doc): ``estimate`` per sample."""

    def __init__(self, vehicle: Vehicle, config: EstimatorConfig, dt: float, x0: np.ndarray) -> None:
        self.ekf = VehicleEkf(vehicle, config, x0)
        self.x0 = np.array(x0, dtype=np.float64)
        self.dt = float(dt)
        self.started = False

    def reset(self) -> None:
        """Forget the run: back to the prior x0, P0; the next sample is sample 0."""
        self.ekf.reset(self.x0)
        self.started = False

    def estimate(self, z: np.ndarray, thrusts: Optional[np.ndarray]) -> np.ndarray:
        """The estimate x_hat_k (12,) from measurement z_k (12,) and the thrusts applied since the last
        sample (ignored for sample 0). A non-finite or gated measurement is not fused (counted in
        ``ekf.pose_counts``): the estimate is then the prediction."""
        ekf = self.ekf
        if self.started:
            ekf.predict(thrusts, self.dt)
        self.started = True
        ekf.update(z, either_triple=True)
        return ekf.state

    def covariance_blocks(self) -> tuple[np.ndarray, np.ndarray]:
        """(pose 6x6, twist 6x6) blocks of P: what nav_msgs/Odometry can carry (no cross terms)."""
        p = self.ekf.P
        return p[:6, :6].copy(), p[6:12, 6:12].copy()


@dataclass(frozen=True)
class EstimatorSetting:
    """The resolved ``estimator:`` section: on or off, where R comes from, and the filter's config
    (its measurement fields already derived when ``measurement_noise`` is ``sensor_model``)."""

    enabled: bool = False
    measurement_noise: MeasurementNoise = "sensor_model"
    config: EstimatorConfig = dataclasses.field(default_factory=EstimatorConfig)

    def stage(self, vehicle: Vehicle, dt: float, x0: np.ndarray) -> FeedbackEstimator | None:
        """The loop stage on ``vehicle`` (the nominal model, as the controller's) at step dt, prior x0
        (the scenario's initial state); None when off."""
        return FeedbackEstimator(vehicle, self.config, dt, x0) if self.enabled else None


def build_estimator(data: Any, noise: "NoiseSetting", prefix: str = "estimator") -> EstimatorSetting:
    """EstimatorSetting of the section mapping (None: absent, off), ``noise`` the scenario's noise
    section (for ``enabled: auto`` and ``measurement_noise: sensor_model``); ConfigError names the field."""
    m = dict(require_mapping(data, prefix)) if data is not None else {}
    enabled = m.pop("enabled", False)
    if not isinstance(enabled, bool) and enabled != "auto":
        raise ConfigError(f"{prefix}.enabled", f"must be true, false or auto, got {enabled!r}")
    if enabled == "auto":
        enabled = noise.active and noise.mode == "sensor"
    if enabled and noise.mode == "authors":
        raise ConfigError(f"{prefix}.enabled", "the authors' noise mode feeds the controller the true state: "
                                               "nothing to estimate (use noise.mode sensor)")
    source = m.pop("measurement_noise", "sensor_model")
    if source not in MEASUREMENT_NOISE:
        raise ConfigError(f"{prefix}.measurement_noise", f"must be one of {list(MEASUREMENT_NOISE)}, got {source!r}")
    given = [f for f in MEASUREMENT_FIELDS if f in m]
    if source == "sensor_model" and given:
        raise ConfigError(f"{prefix}.{given[0]}", "is derived from the noise section (measurement_noise: "
                                                  "sensor_model); set measurement_noise: explicit to give it")
    config = build_dataclass(EstimatorConfig, m, prefix=prefix)
    if source == "sensor_model":
        try:
            derived = EstimatorConfig.from_sensor_noise(build_sensor_noise(noise.model))
        except ConfigError as exc:
            raise ConfigError(f"{prefix}.measurement_noise", f"{exc.field}: {exc.problem}") from None
        config = dataclasses.replace(config, **{f: getattr(derived, f) for f in MEASUREMENT_FIELDS})
    return EstimatorSetting(bool(enabled), source, config)


__all__ = ["EstimatorSetting", "FeedbackEstimator", "MEASUREMENT_FIELDS", "MEASUREMENT_NOISE", "build_estimator"]
