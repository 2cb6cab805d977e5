"""Estimator speed: auv_sim.estimation.VehicleEkf against a textbook-numpy EKF built in this run.

Both filter the same 200 Hz pose stream (paper noise k = 1.0) of the paper AUV under the same
thrusts. The baseline is the straightforward EKF: Jacobian by central finite differences of
Vehicle.dynamics, full H matrices, S inverted, Joseph update with matrix products. filterpy's
ExtendedKalmanFilter is timed as well when it is importable (not a project dependency). "suite stage"
is the update as the suite runs it (auv_sim.estimator_stage: the update with both attitude triples as
candidates, the likelier fused).
Target: update p99 <= 0.2 ms. Run: .venv/bin/python bench/bench_estimator.py [--steps N] [--repeats R]
(R > 1: every filter runs the same sequence R times and each step's time is its minimum over the R
runs, which removes the preemption of a loaded machine, rarely at the same step in every run).
"""
from __future__ import annotations

import argparse
import math
import time
from typing import Callable

import numpy as np

from auv_guidance import paper_initial_state
from auv_sim import PaperNoiseConfig, PaperSensorNoise, Plant, Vehicle
from auv_sim.estimation import EstimatorConfig, VehicleEkf, wrap_to_pi
from auv_sim.estimator_stage import FeedbackEstimator

DT = 0.005
TARGET_UPDATE_P99_MS = 0.2


class TextbookEkf:
    """Plain numpy EKF: finite-difference Jacobian, H matrices, inv(S), Joseph form."""

    def __init__(self, vehicle: Vehicle, cfg: EstimatorConfig, x0: np.ndarray):
        self.v, self.plant = vehicle, Plant(vehicle, cfg.integrator)
        self.x, self.P = x0.copy(), np.diag(np.array(cfg.initial_std) ** 2)
        self.Q = np.diag(np.concatenate((np.array(cfg.pose_walk_std) ** 2, np.array(cfg.acceleration_std) ** 2)))
        self.R, self.H = cfg.pose_covariance(), np.hstack((np.eye(6), np.zeros((6, 6))))

    def predict(self, thrusts: np.ndarray, dt: float) -> None:
        tau = self.plant.applied_wrench(thrusts)
        a = np.zeros((12, 12))
        for j in range(12):
            e = np.zeros(12)
            e[j] = 1e-6
            a[:, j] = (self.v.dynamics(self.x + e, tau) - self.v.dynamics(self.x - e, tau)) / 2e-6
        f = np.eye(12) + dt * a
        self.x = self.plant.step(self.x, thrusts, dt)
        self.P = f @ self.P @ f.T + self.Q * dt

    def update_pose(self, z: np.ndarray) -> None:
        y = z - self.H @ self.x
        y[3:6] = wrap_to_pi(y[3:6])
        s = self.H @ self.P @ self.H.T + self.R
        k = self.P @ self.H.T @ np.linalg.inv(s)
        self.x = self.x + k @ y
        ikh = np.eye(12) - k @ self.H
        self.P = ikh @ self.P @ ikh.T + k @ self.R @ k.T


def filterpy_ekf(vehicle: Vehicle, cfg: EstimatorConfig, x0: np.ndarray):
    """filterpy's ExtendedKalmanFilter with our Jacobian and plant (None if filterpy is absent)."""
    try:
        from filterpy.kalman import ExtendedKalmanFilter
    except ImportError:
        return None
    ours = VehicleEkf(vehicle, cfg, x0)
    f = ExtendedKalmanFilter(dim_x=12, dim_z=6)
    f.x, f.P, f.R = x0.copy(), ours.P.copy(), cfg.pose_covariance()
    h = np.hstack((np.eye(6), np.zeros((6, 6))))

    class Adapter:
        def predict(self, thrusts: np.ndarray, dt: float) -> None:
            ours.x, ours.P = f.x, f.P
            ours.predict(thrusts, dt)  # the same F and Q as ours
            f.x, f.P = ours.x, ours.P

        def update_pose(self, z: np.ndarray) -> None:
            def residual(a: np.ndarray, b: np.ndarray) -> np.ndarray:
                y = a - b
                y[3:6] = wrap_to_pi(y[3:6])
                return y
            f.update(z, lambda x: h, lambda x: x[:6], residual=residual)

    return Adapter()


class StageUpdate:
    """The suite's stage: VehicleEkf's predict, its pose update choosing the likelier attitude triple."""

    def __init__(self, vehicle: Vehicle, cfg: EstimatorConfig, x0: np.ndarray):
        self.stage = FeedbackEstimator(vehicle, cfg, DT, x0)
        self.x = self.stage.ekf.x

    def predict(self, thrusts: np.ndarray, dt: float) -> None:
        self.stage.ekf.predict(thrusts, dt)

    def update_pose(self, z: np.ndarray) -> None:
        self.stage.ekf.update_pose(z, either_triple=True)
        self.x = self.stage.ekf.x


def _run(ekf, thrusts: np.ndarray, meas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-step predict and update times (s)."""
    n = len(meas)
    t_pred, t_upd = np.empty(n), np.empty(n)
    clock = time.perf_counter
    for k in range(n):
        t0 = clock()
        ekf.predict(thrusts[k], DT)
        t1 = clock()
        ekf.update_pose(meas[k])
        t_upd[k] = clock() - t1
        t_pred[k] = t1 - t0
    return t_pred, t_upd


def _inputs(vehicle: Vehicle, steps: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Thrusts (a slow turning dive), true states and paper-noise pose measurements (k = 1.0)."""
    rng = np.random.default_rng(0)
    tau = np.array([3.0, 0.0, 2.0, 0.0, 0.0, 0.4])
    thrusts = np.array([vehicle.allocation.allocate(tau + rng.normal(size=6) * 0.5) for _ in range(steps)])
    plant, noise = Plant(vehicle, "rk4"), PaperSensorNoise(PaperNoiseConfig(gain=1.0, seed=0))
    x, xs, zs = paper_initial_state(), np.empty((steps, 12)), np.empty((steps, 6))
    for k in range(steps):
        x = plant.step(x, thrusts[k], DT)
        xs[k], zs[k] = x, noise.measure(k + 1, x)[:6]
    return thrusts, xs, zs


def _ms(t: np.ndarray, q: float) -> float:
    return float(np.percentile(t, q)) * 1e3


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=4000)
    ap.add_argument("--repeats", type=int, default=1)
    args = ap.parse_args()
    vehicle = Vehicle.paper_auv()
    thrusts, xs, zs = _inputs(vehicle, args.steps)
    cfg = EstimatorConfig.from_sensor_noise(PaperSensorNoise(PaperNoiseConfig(gain=1.0)))
    x0 = paper_initial_state()
    runs: list[tuple[str, Callable[[], object]]] = [
        ("VehicleEkf", lambda: VehicleEkf(vehicle, cfg, x0)),
        ("textbook numpy", lambda: TextbookEkf(vehicle, cfg, x0)),
        ("suite stage", lambda: StageUpdate(vehicle, cfg, x0)),
    ]
    if filterpy_ekf(vehicle, cfg, x0) is not None:
        runs.append(("filterpy 2 EKF", lambda: filterpy_ekf(vehicle, cfg, x0)))
    print(f"{args.steps} steps of 12-state EKF, pose update at every step (dt {DT} s)")
    print(f"{'filter':16s} {'predict p50/p99 ms':>20s} {'update p50/p99 ms':>19s} {'step p50 ms':>12s} {'pos err m':>10s}")
    results = {}
    for name, make in runs:
        runs_of = [(ekf := make(), *_run(ekf, thrusts, zs)) for _ in range(max(1, args.repeats))]
        t_pred = np.min([r[1] for r in runs_of], axis=0)
        t_upd = np.min([r[2] for r in runs_of], axis=0)
        est = ekf.x if hasattr(ekf, "x") else None
        err = math.nan if est is None else float(np.linalg.norm(np.asarray(est)[:3] - xs[-1, :3]))
        results[name] = (t_pred, t_upd)
        print(f"{name:16s} {_ms(t_pred, 50):9.3f} / {_ms(t_pred, 99):7.3f} {_ms(t_upd, 50):8.3f} / {_ms(t_upd, 99):7.3f}"
              f" {_ms(t_pred + t_upd, 50):12.3f} {err:10.4f}")
    ours, base = results["VehicleEkf"], results["textbook numpy"]
    ratio = np.median(base[0] + base[1]) / np.median(ours[0] + ours[1])
    p99 = _ms(ours[1], 99)
    print(f"step speed-up over the textbook baseline: {ratio:.1f}x (medians, same run)")
    print(f"update p99 {p99:.3f} ms (target <= {TARGET_UPDATE_P99_MS} ms): {'OK' if p99 <= TARGET_UPDATE_P99_MS else 'MISSED'};"
          f" step p99 {_ms(ours[0] + ours[1], 99):.3f} ms")
    stage_p99 = _ms(results["suite stage"][1], 99)
    print(f"suite stage update p99 {stage_p99:.3f} ms: {'OK' if stage_p99 <= TARGET_UPDATE_P99_MS else 'MISSED'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
