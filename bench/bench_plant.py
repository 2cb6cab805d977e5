"""Plant stepping speed: auv_sim.Plant (Euler, RK4) against a plain-numpy baseline built in this run.

The baseline is the straightforward implementation that builds J, C_RB, C_A, D and g as numpy
arrays every step (eq. 1-2, MODEL.md section 1). Target: >= 50 000 Euler steps/s for one vehicle.
Run: .venv/bin/python bench/bench_plant.py [--steps N]
"""
from __future__ import annotations

import argparse
import math
import time
from typing import Callable

import numpy as np

from auv_sim.plant import Plant
from auv_sim.vehicle import Vehicle

DT = 0.005
TARGET_EULER_STEPS_PER_S = 50_000


def _skew(a: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


class NumpyBaseline:
    """Plain numpy: every step builds the 6x6 J, C and D matrices and the g vector."""

    def __init__(self, v: Vehicle):
        p = v.params
        self.m_rb, self.m_a, self.m_inv = np.array(v.M_RB), np.array(v.M_A), np.array(v.M_inv)
        self.t, self.limits = np.array(v.allocation.matrix), np.array(v.allocation.limits)
        self.qd = p.damping.quadratic
        self.w, self.b = v.weight, v.buoyancy
        self.r_g, self.r_b = np.array(p.center_of_gravity), np.array(p.center_of_buoyancy)

    def xdot(self, x: np.ndarray, tau: np.ndarray) -> np.ndarray:
        eta, nu = x[:6], x[6:]
        phi, th, psi = eta[3], eta[4], eta[5]
        cf, sf, ct, st, cp, sp = np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), np.cos(psi), np.sin(psi)
        rot = np.array(
            [
                [cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st],
                [sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf],
                [-st, ct * sf, ct * cf],
            ]
        )
        tt = np.array([[1.0, sf * st / ct, cf * st / ct], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
        j = np.zeros((6, 6))
        j[:3, :3], j[3:, 3:] = rot, tt
        h = self.m_rb @ nu
        c_rb = np.zeros((6, 6))
        c_rb[:3, 3:] = c_rb[3:, :3] = -_skew(h[:3])
        c_rb[3:, 3:] = -_skew(h[3:])
        a = self.m_a @ nu
        c_a = np.zeros((6, 6))
        c_a[:3, 3:] = c_a[3:, :3] = _skew(a[:3])
        c_a[3:, 3:] = _skew(a[3:])
        q, an = self.qd, np.abs(nu)
        d = np.zeros((6, 6))
        d[0, 0], d[1, 1], d[2, 2], d[3, 3] = -q.X_uu * an[0], -q.Y_vv * an[1], -q.Z_ww * an[2], -q.K_pp * an[3]
        d[4, 2], d[4, 4] = -q.M_ww * an[2], -q.M_qq * an[4]
        d[5, 1], d[5, 5] = -q.N_vv * an[1], -q.N_rr * an[5]
        f_g = rot.T @ np.array([0.0, 0.0, self.w])
        f_b = -rot.T @ np.array([0.0, 0.0, self.b])
        g = -np.concatenate([f_g + f_b, np.cross(self.r_g, f_g) + np.cross(self.r_b, f_b)])
        nu_dot = self.m_inv @ (tau - (c_rb + c_a) @ nu - d @ nu - g)
        return np.concatenate([j @ nu, nu_dot])

    def step(self, x: np.ndarray, thrusts: np.ndarray, dt: float) -> np.ndarray:
        tau = self.t @ np.clip(thrusts, -self.limits, self.limits)
        return x + dt * self.xdot(x, tau)


def steps_per_second(step: Callable[[np.ndarray, np.ndarray, float], np.ndarray], thrusts: np.ndarray) -> float:
    x = np.zeros(12)
    x[3] = 0.05
    start = time.perf_counter()
    for f in thrusts:
        x = step(x, f, DT)
    elapsed = time.perf_counter() - start
    if not np.all(np.isfinite(x)):
        raise RuntimeError("state diverged during the benchmark")
    return len(thrusts) / elapsed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=100_000, help="steps per measurement")
    args = parser.parse_args()
    vehicle = Vehicle.paper_auv()
    thrusts = np.random.default_rng(0).uniform(-2.0, 2.0, (args.steps, 6))  # some beyond +-1.75 N
    euler, rk4 = Plant(vehicle, "euler"), Plant(vehicle, "rk4")
    baseline = NumpyBaseline(vehicle)

    # Same physics: one step from a generic state agrees with the baseline.
    x = np.array([1.0, -2.0, 3.0, 0.2, -0.1, 2.0, 0.3, -0.2, 0.1, 0.05, -0.04, 0.03])
    tau = vehicle.allocation.wrench(vehicle.allocation.saturate(thrusts[0]))
    diff = np.max(np.abs(vehicle.dynamics(x, tau) - baseline.xdot(x, tau)))
    print(f"max |xdot(auv_sim) - xdot(baseline)| at a generic state: {diff:.2e}")

    steps_per_second(euler.step, thrusts[: args.steps // 10])  # warm-up
    base = steps_per_second(baseline.step, thrusts)
    fast_euler = steps_per_second(euler.step, thrusts)
    fast_rk4 = steps_per_second(rk4.step, thrusts)
    print(f"{'implementation':<38}{'steps/s':>12}{'vs baseline':>14}")
    print(f"{'numpy baseline (Euler, 6x6 per step)':<38}{base:>12,.0f}{1.0:>13.2f}x")
    print(f"{'auv_sim Plant euler':<38}{fast_euler:>12,.0f}{fast_euler / base:>13.2f}x")
    print(f"{'auv_sim Plant rk4':<38}{fast_rk4:>12,.0f}{fast_rk4 / base:>13.2f}x")
    verdict = "met" if fast_euler >= TARGET_EULER_STEPS_PER_S else "NOT met"
    print(f"target >= {TARGET_EULER_STEPS_PER_S:,} Euler steps/s: {verdict}")
    paper_run = math.ceil(125.0 / DT) + 1
    print(f"one 125 s paper run ({paper_run} steps): euler {paper_run / fast_euler:.3f} s, rk4 {paper_run / fast_rk4:.3f} s")


if __name__ == "__main__":
    main()
