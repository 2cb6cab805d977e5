"""The tracking laws' fast step (floats and few numpy calls, auv_control.tracking) against the matrix
form of their equations, written here as the laws read in docs/controllers.md: Fossen's textbook
matrices for the error and the feed-forward, np.clip for the integral, MRAC's smooth_projection and
clip_columns per column, the MRAFC's integral term -K_xi xi and per-rule sums of eq. 33-38.

Each law is driven in lockstep with its matrix form over random states and references (measured
clock), including far references that saturate the thrusters, an 8-thruster vehicle (redistributed
allocation) and an MRAC whose columns run into the projection's rim and the clip; every output and
adaptive state must agree to rounding (the fast forms reorder a few sums).
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_control.controller_factory import make_controller
from auv_control.controller_interface import EulerClock
from auv_control.lqr import LqrConfig
from auv_control.memberships import normalized_yaw_memberships
from auv_control.mrac import MracConfig
from auv_control.mrafc import MrafcConfig
from auv_control.reference_state import ReferenceOptions, reference_state
from auv_control.tracking.design import RobustAdaptation
from auv_control.tracking.mrac import clip_columns, smooth_projection
from auv_sim import Vehicle
from auv_sim.thruster_allocation import WrenchAllocator
from auv_sim.vehicle import paper_auv_config_path
from test_tracking import GUIDANCE, body_frame_error_matrices


class MatrixForm:
    """One tracking law's update in matrix form, with its own state, from the fast law's design data
    (gains, models, bounds: computed once at construction, not what is under test)."""

    def __init__(self, c) -> None:
        self.c, self.v = c, c.vehicle
        self.clock = EulerClock(c.design.period, c.design.max_step)
        self.allocator = WrenchAllocator(c.vehicle.allocation, c.allocator.scale_unreachable and "scale" or "clip",
                                         redistribute=c.design.saturation != "clip")
        self.xi, self.e1, self.saturated, self.nu_prev = np.zeros(6), None, False, None
        self.z_m = None
        self.Theta = np.zeros((19, 6))
        self.G = [np.hstack([np.eye(6), K]) for K in getattr(c, "K_star", [])]
        self.sgn = np.ones(len(self.G))
        self.pending = None

    def update(self, t: float, x: np.ndarray, eta_ref: np.ndarray, nu_ref: np.ndarray) -> dict[str, np.ndarray]:
        c, v = self.c, self.v
        h = self.clock.step(t)
        if self.e1 is not None and h > 0.0:
            if not self.saturated:
                self.xi = np.clip(self.xi + h * self.e1, -np.array(c.xi_limit), np.array(c.xi_limit))
            self.integrate(h)
        x_ref = reference_state(eta_ref, nu_ref, c.reference_options, x[:2])
        e, nu_d = body_frame_error_matrices(x, x_ref[:6], x_ref[6:])
        lim = c.design.max_reference_acceleration
        nu_dot = np.zeros(6) if self.nu_prev is None or h <= 0.0 else np.clip((x_ref[6:] - self.nu_prev) / h, -lim, lim)
        self.nu_prev = x_ref[6:]
        tau_ff = (v.M @ nu_dot + v.coriolis_matrix(nu_d) @ nu_d + v.damping_matrix(nu_d) @ nu_d
                  + v.restoring_forces(x_ref[:6]))
        z = np.concatenate((self.xi, e))
        tau_c = tau_ff + self.feedback(z, x)
        f = self.allocator(tau_c)
        alloc = v.allocation  # saturated: a thruster of T^+ tau_c beyond its own limit
        self.saturated = bool(np.max(np.abs(alloc.inverse @ tau_c) / alloc.limits) > 1.0)
        self.e1 = e[:6]
        self.after_output(z)
        return {"tau_c": tau_c, "thrusts": f, "tau": v.allocation.matrix @ f, "x_ref": x_ref, "tau_ff": tau_ff}

    def feedback(self, z: np.ndarray, x: np.ndarray) -> np.ndarray:
        c = self.c
        if c.name == "lqr":
            return -c.K @ z
        if c.name == "mrac":  # tau_fb = -K z - Theta^T Phi, Phi = [z / z_tol; 1]
            self.z_m = z.copy() if self.z_m is None else self.z_m
            self.phi = np.append(z * c.regressor_scale, 1.0)
            return -c.K @ z - self.Theta.T @ self.phi
        # MRAFC, eq. 34 plus the integral: -K_xi xi + sum_j mu_j [-K_j e + L_j r], r = -[kp I, kd I] z_m
        e = z[6:]
        self.z_m = e.copy() if self.z_m is None else self.z_m
        self.mu = normalized_yaw_memberships(math.atan2(math.sin(x[5]), math.cos(x[5])))
        self.r = -np.hstack([c.config.kp * np.eye(6), c.config.kd * np.eye(6)]) @ self.z_m
        self.e = e
        return -c.K_xi @ z[:6] + sum(m * (G[:, :6] @ self.r - G[:, 6:] @ e) for m, G in zip(self.mu, self.G))

    def after_output(self, z: np.ndarray) -> None:
        c = self.c
        if c.name == "mrac":
            a = c.adaptation
            theta_dot = None
            if not self.saturated and a.rate > 0.0:
                y = np.outer(self.phi, c.K @ (z - self.z_m))
                theta_dot = a.rate * smooth_projection(self.Theta, y, c.theta_bound, a.projection_tolerance)
                theta_dot -= a.sigma * self.Theta
            self.pending = (c.A_m @ self.z_m, theta_dot)
        elif c.name == "mrafc":
            A, B = c.A[6:, 6:], c.B[6:]
            Kr = np.hstack([c.config.kp * np.eye(6), c.config.kd * np.eye(6)])
            zm_dot = sum(m * (A - B @ K - B @ Kr) @ self.z_m for m, K in zip(self.mu, c.K_star))  # eq. 33
            G_dots = None
            if c.config.adaptation_gain > 0.0 and not self.saturated:  # eq. 37-38
                v = -B.T @ c.P @ (self.e - self.z_m)
                zeta = np.concatenate((self.r, -self.e))
                G_dots = [c.config.adaptation_gain * s * m * np.outer(v, zeta) for s, m in zip(self.sgn, self.mu)]
            self.pending = (zm_dot, G_dots)

    def integrate(self, h: float) -> None:
        if self.pending is None:
            return
        zm_dot, law = self.pending
        self.z_m = self.z_m + h * zm_dot
        if law is not None and self.c.name == "mrac":
            self.Theta = clip_columns(self.Theta + h * law, self.c.theta_bound)
        elif law is not None:
            self.G = [G + h * G_dot for G, G_dot in zip(self.G, law)]


def _drive(c, vehicle: Vehicle, steps: int, seed: int, far_every: int = 7) -> tuple[int, float]:
    """Run c and its matrix form side by side; returns (saturated steps, largest relative Theta
    column norm) after checking every step."""
    rng = np.random.default_rng(seed)
    ref = MatrixForm(c)
    x = np.zeros(12)
    c.reset(x)
    t, saturated, rim = 0.0, 0, 0.0
    eta_r, nu_r = np.zeros(6), np.zeros(6)
    for k in range(steps):
        t += rng.uniform(0.002, 0.02)
        eta_r = eta_r + rng.normal(size=6) * [0.01, 0.01, 0.01, 0.003, 0.003, 0.05]
        nu_r = nu_r + rng.normal(size=6) * [1e-4, 2e-5, 2e-5, 1e-5, 1e-5, 5e-5]
        x = np.concatenate((eta_r, nu_r)) + rng.normal(size=12) * 0.001
        if k % far_every == 0:
            x[:3] += rng.normal(size=3) * 2.0  # a far reference: the thrusters saturate
        out = c.update(t, x, eta_r, nu_r)
        want = ref.update(t, x, eta_r, nu_r)
        assert c.saturated == ref.saturated, k
        saturated += c.saturated
        for key in ("tau_c", "thrusts", "tau"):
            np.testing.assert_allclose(getattr(out, key), want[key], rtol=1e-9, atol=1e-9, err_msg=f"{key} at {k}")
        for key in ("x_ref", "tau_ff"):
            np.testing.assert_allclose(out.internals[key], want[key], rtol=1e-9, atol=1e-9, err_msg=f"{key} at {k}")
        np.testing.assert_allclose(c.xi, ref.xi, rtol=1e-9, atol=1e-12)
        if c.name == "mrac":
            np.testing.assert_allclose(c.Theta, ref.Theta, rtol=1e-9, atol=1e-12, err_msg=f"Theta at {k}")
            np.testing.assert_allclose(out.internals["x_m"], ref.z_m, rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(out.internals["Theta_norm"], [np.linalg.norm(ref.Theta)], rtol=1e-9, atol=1e-12)
            rim = max(rim, float(np.max(np.linalg.norm(c.Theta, axis=0) / c.theta_bound)))
        if c.name == "mrafc":
            np.testing.assert_allclose(c._G.reshape(-1, 6, 18), ref.G, rtol=1e-9, atol=1e-12, err_msg=f"G at {k}")
            np.testing.assert_allclose(out.internals["mu_plant"], ref.mu, rtol=1e-12)
            dev = np.array(ref.G) - np.array([np.hstack([np.eye(6), K]) for K in c.K_star])
            np.testing.assert_allclose(out.internals["K_dev_norm"], np.linalg.norm(dev[:, :, 6:], axis=(1, 2)),
                                       rtol=1e-9, atol=1e-12)
            np.testing.assert_allclose(out.internals["L_dev_norm"], np.linalg.norm(dev[:, :, :6], axis=(1, 2)),
                                       rtol=1e-9, atol=1e-12)
    return saturated, rim


ROV = paper_auv_config_path().parent / "bluerov2_heavy.yaml"


@pytest.mark.parametrize("vehicle_file", [None, ROV], ids=["paper_auv", "bluerov2_heavy"])
@pytest.mark.parametrize("name", ["lqr", "mrac", "mrafc"])
def test_fast_step_equals_the_matrix_form(name: str, vehicle_file) -> None:
    vehicle = Vehicle.paper_auv() if vehicle_file is None else Vehicle.from_yaml(vehicle_file)
    cfg = {"lqr": LqrConfig(design="tracking", reference=GUIDANCE),
           "mrac": MracConfig(design="tracking", reference=GUIDANCE),
           "mrafc": MrafcConfig(design="tracking", gains="lmi", adaptation_gain=1000.0, reference=GUIDANCE)}[name]
    saturated, _ = _drive(make_controller(name, vehicle, cfg), vehicle, 300, seed=len(name))
    assert 10 < saturated < 290  # both branches of every saturation-dependent step ran


@pytest.mark.parametrize("sigma", [0.0, 0.5])
def test_fast_mrac_equals_the_matrix_form_on_the_projection_rim(vehicle: Vehicle, sigma: float) -> None:
    """A small bound and a fast rate: the columns reach the rim (smooth projection active) and the
    Euler step overshoots it (clip), with and without sigma-modification."""
    cfg = MracConfig(design="tracking", reference=GUIDANCE,
                     adaptation=RobustAdaptation(rate=400.0, adaptive_share=0.002, sigma=sigma))
    cfg = dataclasses.replace(cfg, reference=ReferenceOptions(heading="guidance", velocity="zero"))  # nu_r unused
    _, rim = _drive(make_controller("mrac", vehicle, cfg), vehicle, 400, seed=5, far_every=50)
    assert rim == pytest.approx(1.0, abs=1e-9)  # some column sat on its bound
