"""In-process closed loop (MODEL.md section 4): the step order the runner, the tests and the ROS
nodes' lockstep equivalence all share.

Step k (t_k = k dt, integer-ns convention): measure the true state x_k through the noise model, take
reference sample k, compute the command, apply it with tau_ext(t_k) over [t_k, t_k + dt]. Each
stage is a small function a node can call on its own. Noise modes: "sensor" (the controller sees
the noisy state; our model of odometry noise) and "authors" (the authors' variant: the controller's
feedback uses the true state, while the noisy pose enters its heading reference and the plant's
J(eta) and g(eta), so it acts as process noise).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable, Literal

import numpy as np

NoiseMode = Literal["sensor", "authors"]
NS_PER_S = 1_000_000_000


@dataclass
class ClosedLoopResult:
    """Per-step logs (first axis = step k, n_steps long) and the state after the last step."""

    t: np.ndarray  # (n,) s
    x_true: np.ndarray  # (n, 12) state at t_k
    x_meas: np.ndarray  # (n, 12) what the controller's feedback used
    eta_ref: np.ndarray  # (n, 6) reference sample as given by the guidance
    nu_ref: np.ndarray  # (n, 6)
    tau_c: np.ndarray  # (n, 6) demanded generalized force
    thrusts: np.ndarray  # (n, 6) saturated thrusts applied over [t_k, t_k + dt]
    tau: np.ndarray  # (n, 6) achieved thruster wrench
    tau_ext: np.ndarray  # (n, 6) external wrench held over the step
    internals: dict[str, np.ndarray] = field(default_factory=dict)  # (n, ...) per controller key
    x_final: np.ndarray = field(default_factory=lambda: np.zeros(12))  # state at t_n
    noise_mode: str = "sensor"
    diverged_at: int | None = None  # first step whose state or command was not finite (logs end there)


@dataclass
class Measurement:
    """What one noise sample gives the loop: controller feedback, heading position, plant attitude."""

    x_feedback: np.ndarray
    heading_xy: np.ndarray | None
    attitude_for_model: np.ndarray | None


def step_time(k: int, dt_ns: int) -> float:
    """t_k in seconds from the integer-ns step (the project's one conversion: ns * 1e-9)."""
    return (k * dt_ns) * 1e-9


def measure(noise: Any, k: int, x_true: np.ndarray, noise_mode: NoiseMode,
            last: np.ndarray | None) -> Measurement:
    """Apply the noise model for step k. A dropped sample (None) repeats the last measurement."""
    if noise is None:
        return Measurement(x_true, None, None)
    x_noisy = noise.measure(k, x_true)
    if x_noisy is None:
        x_noisy = x_true if last is None else last
    x_noisy = np.asarray(x_noisy, dtype=float)
    if noise_mode == "authors":
        return Measurement(x_true, x_noisy[:2].copy(), x_noisy[3:6].copy())
    return Measurement(x_noisy, None, None)


def reference_sample(reference: Any, k: int) -> tuple[np.ndarray, np.ndarray]:
    """(eta_ref, nu_ref) of sample k; past the end the last sample is held."""
    i = min(k, len(reference.t) - 1)
    return reference.eta[i], reference.nu[i]


def external_wrench(disturbance: Any, k: int, dt_ns: int) -> np.ndarray:
    """tau_ext(t_k) (6,), zero without a disturbance; integer-ns evaluation when available."""
    if disturbance is None:
        return np.zeros(6)
    if hasattr(disturbance, "wrench_at_ns"):
        return np.asarray(disturbance.wrench_at_ns(k * dt_ns), dtype=float)
    return np.asarray(disturbance.wrench(step_time(k, dt_ns)), dtype=float)


def control_step(controller: Any, t: float, m: Measurement, eta_ref: np.ndarray, nu_ref: np.ndarray) -> Any:
    """The controller's output for this step (ControllerOutput)."""
    return controller.update(t, m.x_feedback, eta_ref, nu_ref, heading_xy=m.heading_xy)


def plant_step(plant: Any, x_true: np.ndarray, thrusts: np.ndarray, dt: float, tau_ext: np.ndarray,
               m: Measurement) -> np.ndarray:
    """x_{k+1}: thrusts and tau_ext held over [t_k, t_k + dt]."""
    return plant.step(x_true, thrusts, dt, tau_ext=tau_ext, attitude_for_model=m.attitude_for_model)


def run_closed_loop(plant: Any, controller: Any, reference: Any, x0: np.ndarray, dt: float, n_steps: int,
                    disturbance: Any = None, noise: Any = None, noise_mode: NoiseMode = "sensor",
                    on_progress: Callable[[int, int], None] | None = None,
                    reset_controller: bool = True) -> ClosedLoopResult:
    """Run ``n_steps`` control steps from x0 (the paper profile: dt 0.005, n_steps 25 001 = all samples
    t_0 .. t_125). ``on_progress(k, n_steps)`` is called every 1000 steps and at the end. If the state
    or the controller's demand stops being finite (a diverged law), the run stops there: the logs are
    truncated to the finite steps and ``diverged_at`` names the step."""
    if noise_mode not in ("sensor", "authors"):
        raise ValueError(f"noise_mode must be 'sensor' or 'authors', got {noise_mode!r}")
    if n_steps < 1:
        raise ValueError(f"n_steps must be >= 1, got {n_steps}")
    dt_ns = int(round(dt * NS_PER_S))
    dt_step = dt_ns * 1e-9
    x = np.array(x0, dtype=float)
    if x.shape != (12,):
        raise ValueError(f"x0 must be (12,), got {x.shape}")
    if reset_controller:
        controller.reset(x)
    n = n_steps
    logs = {name: np.zeros((n, size)) for name, size in
            (("x_true", 12), ("x_meas", 12), ("eta_ref", 6), ("nu_ref", 6), ("tau_c", 6),
             ("thrusts", 6), ("tau", 6), ("tau_ext", 6))}
    t_log = np.zeros(n)
    internals: dict[str, np.ndarray] = {}
    last_meas: np.ndarray | None = None
    diverged_at: int | None = None
    for k in range(n):
        t = step_time(k, dt_ns)
        if not np.isfinite(x).all():
            diverged_at = k
            break
        m = measure(noise, k, x, noise_mode, last_meas)
        last_meas = m.x_feedback if noise_mode == "sensor" else None
        eta_ref, nu_ref = reference_sample(reference, k)
        tau_ext = external_wrench(disturbance, k, dt_ns)
        with np.errstate(over="ignore", invalid="ignore"):
            out = control_step(controller, t, m, eta_ref, nu_ref)
        if not np.isfinite(out.tau_c).all():
            diverged_at = k
            break
        t_log[k] = t
        logs["x_true"][k] = x
        logs["x_meas"][k] = m.x_feedback
        logs["eta_ref"][k] = eta_ref
        logs["nu_ref"][k] = nu_ref
        logs["tau_c"][k] = out.tau_c
        logs["thrusts"][k] = out.thrusts
        logs["tau"][k] = out.tau
        logs["tau_ext"][k] = tau_ext
        if k == 0:
            internals = {key: np.zeros((n,) + np.shape(v)) for key, v in out.internals.items()}
        for key, v in out.internals.items():
            internals[key][k] = v
        x = plant_step(plant, x, out.thrusts, dt_step, tau_ext, m)
        if on_progress is not None and (k % 1000 == 0 or k == n - 1):
            on_progress(k, n)
    if diverged_at is not None:
        t_log = t_log[:diverged_at]
        logs = {key: v[:diverged_at] for key, v in logs.items()}
        internals = {key: v[:diverged_at] for key, v in internals.items()}
    return ClosedLoopResult(t=t_log, internals=internals, x_final=x, noise_mode=noise_mode,
                            diverged_at=diverged_at, **logs)
