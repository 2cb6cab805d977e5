"""Extended Kalman filter of the 12-state vehicle model: commanded thrusts in, noisy pose (and velocity) fused.

State x = [eta; nu] (12,), the plant's own ordering; covariance P (12x12). Predict: the mean goes
through auv_sim.Plant with the filter's integrator (so a noise-free predict-only run IS the plant),
with the commanded thrusts saturated as the plant saturates them; the covariance through
F = I + dt A (+ dt^2/2 A^2 for RK4), A = df/dx the analytic Jacobian of eq. 1-2 (``jacobian``;
tests compare it with finite differences of Vehicle.dynamics). Update: pose (x y z phi theta psi,
angles wrapped in the innovation) and optionally the body velocities (DVL u v w, gyro p q r), each
with a chi-square Mahalanobis gate and a non-finite check (rejections counted), P - K H P covariance
update (kalman_update: one 6x6 solve, the Joseph form's algebra for the optimal gain), P kept
symmetric. The Jacobian is analytic because the model's terms are simple (rotation partials, Kirchhoff Coriolis, |nu| nu damping, restoring): ~0.03 ms, where
central differences would take 24 model evaluations (the bench's baseline, ~0.08 ms more).

With the paper's noise (one draw n on all six pose components) a draw with |n| near pi or more
wraps the measured angles while the positions move by n: the sample no longer fits the common
mode and the gate rejects it (about 0.3 % of the samples at k = 1, none at k = 0.15).

Why numpy and not filterpy: filterpy 2.0.0 (PyPI; a 2025 release after 1.4.5 of 2018, pure numpy,
requires matplotlib) was timed in bench/bench_estimator.py on this same 12-state filter at 200 Hz
(our predict, its ExtendedKalmanFilter.update), quiet machine: update p50/p99 0.021/0.059 ms vs
0.022/0.059 ms here, the step (predict + update) p50 0.082 ms for both: no measurable difference,
both being the same handful of numpy products; the step's cost is the vehicle prediction (plant
RK4 step + Jacobian, ~0.06 ms), which filterpy cannot provide. What the filter needs beyond the
textbook update (prediction through the plant, analytic Jacobian, wrapped angle residual, a
counted chi-square gate, noise from the sensor model) would be ours either way, so a dependency
does not clearly win and none is added. The bench's textbook-numpy EKF (finite-difference
Jacobian, no gate) takes 0.131 ms per step p50, 1.6x ours.

Optional external-wrench states (``wrench_walk_std`` > 0, 18 states): measured on the default
profile's spiral, MRAFC, seed 0, 125 s, position RMS x/y/z (m). Paper wave pulse, k = 0.15: 12
states 0.030/0.042/0.019, with wrench states (walk 0.2) 0.027/0.008/0.011; k = 1.0: 0.033/0.073/0.031
against 0.041/0.033/0.025. Without a disturbance they cost accuracy (k = 1.0, walk 0.5:
0.048/0.041/0.031 against 0.025/0.002/0.009), so they are off by default.

Noise defaults: ``EstimatorConfig.from_sensor_noise`` derives the measurement covariances from
the sensor-noise model's own covariance() (auv_sim.sensor_noise): the paper model's pose noise is
ONE draw on all six components, R = k^2 11^T, which the filter represents as a common part plus a
small independent floor (``minimum_std``) so that S stays well conditioned.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Literal, Optional, Sequence

import numpy as np

from auv_msgs_py.config_loading import require

from .plant import Plant
from .sensor_noise import SensorNoise, std_vector
from .vehicle import Vehicle

ArrayLike = Sequence[float] | np.ndarray

_POSE = slice(0, 6)
_TWIST = slice(6, 12)
_ANGLES = slice(3, 6)


def chi2_quantile_6(probability: float) -> float:
    """Quantile of the chi-square distribution with 6 dof (closed-form tail, bisection; no scipy import)."""
    tail = 1.0 - probability

    def survival(x: float) -> float:
        h = 0.5 * x
        return math.exp(-h) * (1.0 + h + 0.5 * h * h)

    lo, hi = 0.0, 1.0
    while survival(hi) > tail:
        hi *= 2.0
    while hi - lo > 1e-13 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if survival(mid) > tail else (lo, mid)
    return hi


def wrap_to_pi(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi) (the innovation of an angle measurement)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


# The three functions below are the filter's arithmetic for a stack of B filters (leading axis); the
# scalar VehicleEkf calls them as a stack of one, auv_sim.batched_estimation with B runs, so each
# run's numbers are its scalar filter's bit for bit (numpy's stacked matmul and solve make one BLAS /
# LAPACK call per matrix, the same call for B = 1 and B = 128; sums are written out term by term).


def propagate_covariance(a: np.ndarray, p: np.ndarray, dt: float, accel_var: np.ndarray, walk_var: np.ndarray,
                         rk4: bool) -> np.ndarray:
    """P after dt (B, n, n) from the Jacobians a (B, n, n): F P F^T + G Q G^T + diag(walk) dt, symmetrised.

    F = I + dt A (+ (dt A)^2 / 2 for RK4); the acceleration noise is held over the step:
    G = [dt^2/2 J(eta); dt I] (J(eta) = A's pose-velocity block), Q = diag(accel_var / dt).
    """
    n = a.shape[-1]
    diag = np.arange(n)
    f = a * dt
    if rk4:
        f += 0.5 * (f @ f)
    f[:, diag, diag] += 1.0
    g = np.zeros(a.shape[:2] + (6,))
    g[:, :6] = (0.5 * dt * dt) * a[:, :6, 6:12]
    g[:, 6:12] = np.eye(6) * dt
    out = f @ p @ f.transpose(0, 2, 1) + (g * (accel_var / dt)) @ g.transpose(0, 2, 1)
    out[:, diag, diag] += walk_var * dt
    return 0.5 * (out + out.transpose(0, 2, 1))


def innovations(z: np.ndarray, x: np.ndarray, wrap: bool, either_triple: bool) -> np.ndarray:
    """Candidate innovations (B, 6, m) of measurements z (B, 6) against the predicted rows x (B, 6):
    z - x (angles wrapped when ``wrap``), and with ``either_triple`` also the innovation of the other
    ZYX triple of the same rotation, (phi + pi, pi - theta, psi + pi) (auv_sim.estimator_stage's doc)."""
    y = np.empty(z.shape + (2 if either_triple else 1,))
    y[:, :, 0] = z - x
    if either_triple:
        y[:, :, 1] = y[:, :, 0]
        y[:, 3:6, 1] = np.stack((z[:, 3] + math.pi, math.pi - z[:, 4], z[:, 5] + math.pi), axis=1) - x[:, 3:6]
    if wrap:
        y[:, 3:6] = wrap_to_pi(y[:, 3:6])
    return y


def kalman_update(x: np.ndarray, p: np.ndarray, ys: np.ndarray, rows: slice, r: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The update of B filters by a measurement of the state rows ``rows`` (H their selection, R = r):
    (x+ (B, n), P+ (B, n, n), d2 (B,)) for the candidate innovation of ys (B, 6, m) with the smallest
    Mahalanobis distance d2 = y^T S^-1 y (the first on a tie); the caller gates on d2.

    One solve S [S^-1 H P, S^-1 ys] = [H P, ys] (S = H P H^T + R; H P = P's rows, P symmetric) serves
    both candidates; the gain K = (S^-1 H P)^T, x+ = x + K y, P+ = P - K H P symmetrised: for this
    optimal K the Joseph form (I - K H) P (I - K H)^T + K R K^T is the same algebra at three more
    (n x n) products per filter. Not np.linalg.inv(S) then products, although that measured ~2x
    faster at B = 128 (95 against 184 us): with it the 1e-16 of the DDS graph's quaternion round trip
    grew to 1.6e-9 N in the thrusts within 1.5 s (tests/ros/test_launch_suite.py allows 1e-9; the
    Joseph form with inv: 2.1e-9), with the solve it stays within the test's bound as before.
    """
    b, n = x.shape
    hp = p[:, rows]
    sol = np.linalg.solve(p[:, rows, rows] + r, np.concatenate((hp, ys), axis=2))
    w = ys * sol[:, :, n:]
    d2 = w[:, 0] + w[:, 1] + w[:, 2] + w[:, 3] + w[:, 4] + w[:, 5]  # (B, m)
    pick = (d2[:, 1] < d2[:, 0]).astype(np.intp) if ys.shape[2] == 2 else np.zeros(b, dtype=np.intp)
    run = np.arange(b)
    k = sol[:, :, :n].transpose(0, 2, 1)
    x_new = x + (k @ ys[run, :, pick][:, :, None])[:, :, 0]
    p_new = p - k @ hp
    return x_new, 0.5 * (p_new + p_new.transpose(0, 2, 1)), d2[run, pick]


@dataclass(frozen=True)
class EstimatorConfig:
    """Noise and gating parameters of the EKF (the YAML ``estimator:`` section's form).

    Process noise: an acceleration noise on nu held over each step, of std ``acceleration_std`` /
    sqrt(dt) (m/s^2, rad/s^2: the velocity's random walk grows by std^2 per second), entering the
    pose through J(eta), plus a small pose random walk ``pose_walk_std`` (m/sqrt(s), rad/sqrt(s)).
    Pose measurement: R = diag(pose_std^2) + pose_common_std^2 11^T + minimum_std^2 I (the common
    part is the paper's one-draw-for-all-six noise). ``velocity_std``: std of u v w p q r
    measurements, fused only when ``fuse_velocity``. ``gate_probability``: a measurement whose
    Mahalanobis distance^2 exceeds the chi-square quantile of that probability is rejected.
    ``wrench_walk_std`` (N/sqrt(s), N m/sqrt(s)): when nonzero the filter also estimates an unknown
    external body wrench as a random walk (6 more states, initial std ``wrench_initial_std``),
    which absorbs unmodelled forces such as waves; zero (the default) keeps the 12-state filter.
    Each std field takes one number for all its components or one per component (stored as a tuple).
    """

    integrator: Literal["euler", "rk4"] = "rk4"
    initial_std: float | tuple[float, ...] = (0.5, 0.5, 0.5, 0.1, 0.1, 0.2, 0.2, 0.2, 0.2, 0.1, 0.1, 0.1)
    acceleration_std: float | tuple[float, ...] = (0.02, 0.02, 0.02, 0.02, 0.02, 0.02)
    pose_walk_std: float | tuple[float, ...] = (1e-4,) * 6
    pose_std: float | tuple[float, ...] = (0.1,) * 6
    pose_common_std: float = 0.0
    velocity_std: float | tuple[float, ...] = (0.01,) * 6
    fuse_velocity: bool = False
    minimum_std: float = 1e-3
    gate_probability: float = 1.0 - 1e-6
    wrench_walk_std: float | tuple[float, ...] = 0.0
    wrench_initial_std: float | tuple[float, ...] = 0.5

    def __post_init__(self) -> None:
        require(self.integrator in Plant.integrators, "integrator",
                f"must be one of {', '.join(Plant.integrators)}, got {self.integrator!r}")
        object.__setattr__(self, "initial_std", std_vector(self.initial_std, 12, "initial_std", positive=True))
        object.__setattr__(self, "acceleration_std", std_vector(self.acceleration_std, 6, "acceleration_std"))
        object.__setattr__(self, "pose_walk_std", std_vector(self.pose_walk_std, 6, "pose_walk_std"))
        object.__setattr__(self, "pose_std", std_vector(self.pose_std, 6, "pose_std"))
        object.__setattr__(self, "velocity_std", std_vector(self.velocity_std, 6, "velocity_std"))
        object.__setattr__(self, "wrench_walk_std", std_vector(self.wrench_walk_std, 6, "wrench_walk_std"))
        object.__setattr__(self, "wrench_initial_std",
                           std_vector(self.wrench_initial_std, 6, "wrench_initial_std", positive=True))
        c = self.pose_common_std
        require(math.isfinite(c) and c >= 0.0, "pose_common_std", f"must be finite and >= 0, got {c}")
        m = self.minimum_std
        require(math.isfinite(m) and m > 0.0, "minimum_std", f"must be finite and > 0, got {m}")
        p = self.gate_probability
        require(0.0 < p < 1.0, "gate_probability", f"must be in (0, 1), got {p}")

    @classmethod
    def from_sensor_noise(cls, noise: SensorNoise, **overrides: object) -> EstimatorConfig:
        """A config whose measurement noise is the model's covariance(): diagonal plus a common part.

        Velocities are fused (``fuse_velocity``) only if the model perturbs them (nonzero twist
        covariance); ``overrides`` set any other field. ConfigError if the pose covariance is not
        of the diagonal-plus-common form the filter represents.
        """
        pose_cov, twist_cov = (np.asarray(c, dtype=float) for c in noise.covariance())
        common = float(pose_cov[0, 1])
        off = pose_cov - np.diag(np.diag(pose_cov))
        expected = common * (np.ones((6, 6)) - np.eye(6))
        require(bool(np.allclose(off, expected, rtol=1e-12, atol=1e-15)) and common >= 0.0, "pose covariance",
                "the noise model's pose covariance is not diagonal plus one common variance")
        require(bool(np.allclose(twist_cov, np.diag(np.diag(twist_cov)))), "twist covariance",
                "the noise model's twist covariance is not diagonal")
        values: dict[str, object] = {
            "pose_std": tuple(math.sqrt(max(v - common, 0.0)) for v in np.diag(pose_cov)),
            "pose_common_std": math.sqrt(common),
            "velocity_std": tuple(math.sqrt(v) for v in np.diag(twist_cov)),
            "fuse_velocity": bool(np.any(np.diag(twist_cov) > 0.0)),
        }
        values.update(overrides)
        return replace(cls(), **values)  # type: ignore[arg-type]

    def pose_covariance(self) -> np.ndarray:
        """R of the pose measurement (6x6)."""
        s = np.array(self.pose_std)
        return np.diag(s**2 + self.minimum_std**2) + self.pose_common_std**2 * np.ones((6, 6))

    def velocity_covariance(self) -> np.ndarray:
        """R of the body-velocity measurement (6x6)."""
        return np.diag(np.array(self.velocity_std) ** 2 + self.minimum_std**2)


@dataclass
class GateCounts:
    """How many measurements of each kind were fused or rejected (non-finite, gated)."""

    accepted: int = 0
    non_finite: int = 0
    gated: int = 0


class VehicleJacobian:
    """A = d xdot / d x (12x12) of eq. 1-2 at (x, tau), analytic (the model's terms are simple)."""

    def __init__(self, vehicle: Vehicle):
        p = vehicle.params
        self.M = np.array(vehicle.M)
        self.M_inv = np.array(vehicle.M_inv)
        self.D_linear = np.array(vehicle.D_linear)
        qd = p.damping.quadratic
        # D(nu) nu = D_L nu + sum Q[i, j] |nu_j| nu_j: the quadratic coefficients of eq. 7
        q = np.zeros((6, 6))
        q[0, 0], q[1, 1], q[2, 2], q[3, 3] = -qd.X_uu, -qd.Y_vv, -qd.Z_ww, -qd.K_pp
        q[4, 2], q[4, 4], q[5, 1], q[5, 5] = -qd.M_ww, -qd.M_qq, -qd.N_vv, -qd.N_rr
        self.Q_damping = q
        self.wb = vehicle.weight - vehicle.buoyancy
        self.g_moment = tuple(float(g) * vehicle.weight - float(b) * vehicle.buoyancy
                              for g, b in zip(p.center_of_gravity, p.center_of_buoyancy))

    def __call__(self, x: np.ndarray) -> np.ndarray:
        """A(x) (independent of tau: the wrench enters linearly)."""
        _, _, _, phi, th, psi, u, v, w, p, q, r = (float(c) for c in x)
        sf, cf, st, ct, ss, cs = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th), math.sin(psi), math.cos(psi)
        a = np.zeros((12, 12))
        # eq. 1 kinematics: d(J nu)/d nu = J, d(J nu)/d eta from the rotation's partials
        rot = np.array([[cs * ct, cs * st * sf - ss * cf, ss * sf + cs * st * cf],
                        [ss * ct, ss * st * sf + cs * cf, ss * st * cf - cs * sf],
                        [-st, ct * sf, ct * cf]])
        a[0:3, 6:9] = rot
        xd, yd = rot[0] @ (u, v, w), rot[1] @ (u, v, w)
        a[0, 3] = (cs * st * cf + ss * sf) * v + (ss * cf - cs * st * sf) * w
        a[0, 4] = -cs * st * u + cs * ct * sf * v + cs * ct * cf * w
        a[0, 5] = -yd
        a[1, 3] = (ss * st * cf - cs * sf) * v - (ss * st * sf + cs * cf) * w
        a[1, 4] = -ss * st * u + ss * ct * sf * v + ss * ct * cf * w
        a[1, 5] = xd
        a[2, 3] = ct * cf * v - ct * sf * w
        a[2, 4] = -ct * u - st * sf * v - st * cf * w
        qr, qr_phi, tt = sf * q + cf * r, cf * q - sf * r, st / ct
        a[3, 3], a[3, 4], a[3, 9], a[3, 10], a[3, 11] = qr_phi * tt, qr / ct**2, 1.0, sf * tt, cf * tt
        a[4, 3], a[4, 10], a[4, 11] = -qr, cf, -sf
        a[5, 3], a[5, 4], a[5, 10], a[5, 11] = qr_phi / ct, qr * st / ct**2, sf / ct, cf / ct
        # eq. 2: nu' = M^-1 (tau - C(nu) nu - D(nu) nu - g(eta))
        nu = np.array((u, v, w, p, q, r))
        h = self.M @ nu
        d_cnu = np.empty((6, 6))  # C nu = [om x h1; v x h1 + om x h2], h = M nu
        s_om, s_v = _skew(p, q, r), _skew(u, v, w)
        s_h1, s_h2 = _skew(*h[:3]), _skew(*h[3:])
        d_cnu[:3] = s_om @ self.M[:3]
        d_cnu[:3, 3:] -= s_h1
        d_cnu[3:] = s_v @ self.M[:3] + s_om @ self.M[3:]
        d_cnu[3:, :3] -= s_h1
        d_cnu[3:, 3:] -= s_h2
        d_dnu = self.D_linear + 2.0 * self.Q_damping * np.abs(nu)
        a[6:, 6:] = -self.M_inv @ (d_cnu + d_dnu)
        # g(eta) = -[(W - B) k; g_moment x k], k = R^T e3 = [-st, ct sf, ct cf]
        wb, (gx, gy, gz) = self.wb, self.g_moment
        dg = np.empty((6, 2))
        for col, (k0, k1, k2) in enumerate(((0.0, ct * cf, -ct * sf), (-ct, -st * sf, -st * cf))):
            dg[:, col] = (-wb * k0, -wb * k1, -wb * k2, gz * k1 - gy * k2, gx * k2 - gz * k0, gy * k0 - gx * k1)
        a[6:, 3:5] = -self.M_inv @ dg
        return a


def _skew(a0: float, a1: float, a2: float) -> np.ndarray:
    return np.array(((0.0, -a2, a1), (a2, 0.0, -a0), (-a1, a0, 0.0)))


class VehicleEkf:
    """The EKF: ``predict(thrusts, dt)`` at the control rate, ``update_pose`` / ``update_velocity`` per sample."""

    def __init__(self, vehicle: Vehicle, config: EstimatorConfig | None = None, x0: Optional[ArrayLike] = None):
        self.config: EstimatorConfig = config if config is not None else EstimatorConfig()
        self.plant: Plant = Plant(vehicle, self.config.integrator)
        self.jacobian: VehicleJacobian = VehicleJacobian(vehicle)
        self._rk4 = self.config.integrator == "rk4"
        self._accel_var = np.array(self.config.acceleration_std) ** 2
        #: 12, or 18 with the external-wrench states (config.wrench_walk_std nonzero)
        self.n: int = 18 if any(self.config.wrench_walk_std) else 12
        n = self.n
        self._walk_var = np.concatenate((np.array(self.config.pose_walk_std) ** 2, np.zeros(6),
                                         np.array(self.config.wrench_walk_std) ** 2))[:n]
        self._m_inv = np.array(vehicle.M_inv)
        self._r_pose = self.config.pose_covariance()
        self._r_twist = self.config.velocity_covariance()
        #: chi-square(6) quantile of gate_probability: the largest accepted Mahalanobis distance^2
        self.gate: float = chi2_quantile_6(self.config.gate_probability)
        self.pose_counts: GateCounts = GateCounts()
        self.velocity_counts: GateCounts = GateCounts()
        #: squared Mahalanobis distance of the last pose / velocity innovation (nan before any)
        self.last_distance: float = math.nan
        self.x: np.ndarray = np.zeros(n)
        self.P: np.ndarray = self._initial_covariance(None)
        if x0 is not None:
            self.reset(x0)

    def reset(self, x0: ArrayLike, P0: Optional[np.ndarray] = None) -> None:
        """Start from x0 (12,) with P0 (12x12, default diag(initial_std^2)), a zero wrench; counters cleared."""
        x = np.array(x0, dtype=float)
        if x.shape != (12,) or not np.all(np.isfinite(x)):
            raise ValueError(f"x0 must be 12 finite numbers, got {x0!r}")
        self.x = np.concatenate((x, np.zeros(self.n - 12)))
        self.P = self._initial_covariance(None if P0 is None else _checked_cov(P0))
        self.pose_counts, self.velocity_counts = GateCounts(), GateCounts()

    def _initial_covariance(self, p0: Optional[np.ndarray]) -> np.ndarray:
        p = np.diag(np.concatenate((np.array(self.config.initial_std) ** 2,
                                    np.array(self.config.wrench_initial_std) ** 2))[:self.n])
        if p0 is not None:
            p[:12, :12] = p0
        return p

    def predict(self, thrusts: ArrayLike, dt: float, tau_ext: Optional[ArrayLike] = None) -> None:
        """Propagate x and P over dt under the commanded thrusts (saturated as the plant does)."""
        n = self.n
        a12 = self.jacobian(self.x[:12])
        if n == 12:
            a = a12
            self.x = self.plant.step(self.x, thrusts, dt, tau_ext=tau_ext)
        else:  # the estimated wrench acts like tau_ext; d nu'/d wrench = M^-1
            a = np.zeros((n, n))
            a[:12, :12] = a12
            a[6:12, 12:] = self._m_inv
            wrench = self.x[12:] if tau_ext is None else self.x[12:] + np.asarray(tau_ext, dtype=float)
            self.x = np.concatenate((self.plant.step(self.x[:12], thrusts, dt, tau_ext=wrench), self.x[12:]))
        self.P = propagate_covariance(a[None], self.P[None], dt, self._accel_var, self._walk_var, self._rk4)[0]

    def update_pose(self, z: ArrayLike, either_triple: bool = False) -> bool:
        """Fuse a pose measurement [x y z phi theta psi]; False if rejected (non-finite or gated). With
        ``either_triple`` the attitude is fused as whichever ZYX triple of its rotation (phi, theta, psi)
        or (phi + pi, pi - theta, psi + pi) is nearer the prediction in Mahalanobis distance."""
        return self._update(z, _POSE, self._r_pose, self.pose_counts, wrap=True, either_triple=either_triple)

    def update_velocity(self, z: ArrayLike) -> bool:
        """Fuse a body-velocity measurement [u v w p q r] (DVL + gyro); False if rejected."""
        return self._update(z, _TWIST, self._r_twist, self.velocity_counts, wrap=False)

    def update(self, z: ArrayLike, either_triple: bool = False) -> bool:
        """Fuse a full odometry sample (12,): the pose, and the velocities if ``fuse_velocity``."""
        zz = np.asarray(z, dtype=float)
        ok = self.update_pose(zz[:6], either_triple)
        if self.config.fuse_velocity:
            ok = self.update_velocity(zz[6:]) and ok
        return ok

    def _update(self, z: ArrayLike, rows: slice, r: np.ndarray, counts: GateCounts, wrap: bool,
                either_triple: bool = False) -> bool:
        zz = np.asarray(z, dtype=float)
        if zz.shape != (6,):
            raise ValueError(f"a measurement must have 6 components, got shape {zz.shape}")
        if not math.isfinite(float(zz.sum())):  # a nan or inf anywhere makes the sum non-finite
            counts.non_finite += 1
            return False
        ys = innovations(zz[None], self.x[None, rows], wrap, either_triple)
        x, p, d2 = kalman_update(self.x[None], self.P[None], ys, rows, r)
        self.last_distance = float(d2[0])
        if not self.last_distance <= self.gate:
            counts.gated += 1
            return False
        self.x, self.P = x[0], p[0]
        counts.accepted += 1
        return True

    @property
    def state(self) -> np.ndarray:
        """A copy of the estimate x (12,)."""
        return self.x[:12].copy()

    @property
    def covariance(self) -> np.ndarray:
        """A copy of P (12x12, the vehicle states' block)."""
        return self.P[:12, :12].copy()

    @property
    def wrench(self) -> np.ndarray:
        """The estimated external body wrench (6,) (zeros for the 12-state filter)."""
        return self.x[12:].copy() if self.n > 12 else np.zeros(6)

    def nees(self, x_true: ArrayLike) -> float:
        """Normalised estimation error squared e^T P^-1 e (angles wrapped), chi-square(12) if consistent."""
        e = np.asarray(x_true, dtype=float) - self.x[:12]
        e[_ANGLES] = wrap_to_pi(e[_ANGLES])
        return float(e @ np.linalg.solve(self.P[:12, :12], e))


def _checked_cov(p0: np.ndarray) -> np.ndarray:
    p = np.array(p0, dtype=float)
    if p.shape != (12, 12) or not np.all(np.isfinite(p)) or not np.allclose(p, p.T):
        raise ValueError("P0 must be a finite symmetric 12x12 matrix")
    try:
        np.linalg.cholesky(p)
    except np.linalg.LinAlgError:
        raise ValueError("P0 must be positive definite") from None
    return p


__all__ = ["EstimatorConfig", "GateCounts", "VehicleEkf", "VehicleJacobian", "chi2_quantile_6", "innovations",
           "kalman_update", "propagate_covariance", "wrap_to_pi"]
