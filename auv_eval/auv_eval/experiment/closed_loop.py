"""In-process closed loop (MODEL.md section 4): the step order the runner, the tests and the ROS
nodes' lockstep equivalence all share.

Step k (t_k = k dt, integer-ns convention): measure the true state x_k through the noise model, take
reference sample k, compute the command, apply it with tau_ext(t_k) over [t_k, t_k + dt]. Each
stage is a function of auv_sim.step_semantics that the nodes call too. Noise modes: "sensor" (the controller sees
the noisy state; our model of odometry noise) and "authors" (the authors' variant: the controller's
feedback uses the true state, while the noisy pose enters its heading reference and the plant's
J(eta) and g(eta), so it acts as process noise). With a state estimator (auv_sim.estimator_stage,
sensor mode) the controller's feedback is the estimate of step k from the measurement of step k
and the thrusts applied over the previous step.
"""
from __future__ import annotations

import contextlib
import gc
import math
import operator
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Literal

import numpy as np

from auv_msgs_py.ros_runtime.angle_continuity import AngleContinuity
from auv_msgs_py.ros_runtime.wire_state import wire_reference, wire_state
from auv_sim.step_semantics import Measurement, external_wrench, measure, plant_step, step_time

NoiseMode = Literal["sensor", "authors"]
#: ``on_step(k, t_k ns, x_k, eta_ref, nu_ref, thrusts)`` after the command of step k (a live view).
StepObserver = Callable[[int, int, np.ndarray, np.ndarray, np.ndarray, np.ndarray], None]
NS_PER_S = 1_000_000_000


@dataclass
class ClosedLoopResult:
    """Per-step logs (first axis = step k, n_steps long) and the state after the last step."""

    t: np.ndarray  # (n,) s
    x_true: np.ndarray  # (n, 12) state at t_k
    x_meas: np.ndarray  # (n, 12) what the controller's feedback used (odometry_round_trip: as published, before decoding)
    eta_ref: np.ndarray  # (n, 6) reference sample as given by the guidance
    nu_ref: np.ndarray  # (n, 6)
    tau_c: np.ndarray  # (n, 6) demanded generalized force
    thrusts: np.ndarray  # (n, n_thrusters) saturated thrusts applied over [t_k, t_k + dt]
    tau: np.ndarray  # (n, 6) achieved thruster wrench
    tau_ext: np.ndarray  # (n, 6) external wrench held over the step
    internals: dict[str, np.ndarray] = field(default_factory=dict)  # (n, ...) per controller key
    x_final: np.ndarray = field(default_factory=lambda: np.zeros(12))  # state at t_n
    noise_mode: str = "sensor"
    diverged_at: int | None = None  # first step whose state or command was not finite (logs end there)
    x_est: np.ndarray | None = None  # (n, 12) the estimator's output (the controller's feedback), if one ran
    est_covariance: np.ndarray | None = None  # (n, 2, 6, 6) its pose and twist covariance blocks


class OdometryRoundTrip:
    """What the nodes of a lockstep DDS run read from the nav_msgs/Odometry messages between them
    (ros_runtime.wire_state): angles through the quaternion and back, continued by each reader's
    AngleContinuity started at the initial state, as the noise injector (true odometry) and the
    controller (its feedback odometry) do; the reference as the controller node reads it by
    default: angles through the quaternion, wrapped to (-pi, pi] (its ``unwrap_reference`` is off)."""

    def __init__(self, x0: np.ndarray) -> None:
        start = [float(a) for a in x0[3:6]]
        self.noise_reader = AngleContinuity(start)
        self.controller_reader = AngleContinuity(start)  # of the measured odometry (the estimator's, if one runs)
        self.filtered_reader = AngleContinuity(start)

    def true_for_noise(self, x: np.ndarray) -> np.ndarray:
        """x_true as the noise injector decodes it from the true odometry."""
        return wire_state(x, self.noise_reader)

    def feedback(self, x_published: np.ndarray) -> np.ndarray:
        """The controller's feedback decoded from the odometry that carries ``x_published``."""
        return wire_state(x_published, self.controller_reader)

    def filtered(self, x_est: np.ndarray) -> np.ndarray:
        """The controller's feedback decoded from the estimator's filtered odometry."""
        return wire_state(x_est, self.filtered_reader)

    def reference(self, eta_ref: np.ndarray) -> np.ndarray:
        """eta_ref (6,) as the controller decodes it from the reference odometry."""
        return wire_reference(eta_ref)


def check_reference(reference: Any) -> None:
    """The reference samples must be finite (n, 6) arrays eta and nu: checked once per run."""
    for name in ("eta", "nu"):
        values = np.asarray(getattr(reference, name))
        if values.ndim != 2 or values.shape[1] != 6 or values.dtype != np.float64:
            raise ValueError(f"reference.{name} must be a float (n, 6) array, got {values.dtype} {values.shape}")
        if not np.isfinite(values).all():
            raise ValueError(f"reference.{name} contains NaN or inf")


def _picker(keys: list[str]) -> Callable[[dict[str, Any]], tuple[Any, ...]]:
    """The values of ``keys`` (in that order) of a dict, as a tuple; KeyError when one is missing."""
    if len(keys) == 1:
        return lambda d: (d[keys[0]],)
    return operator.itemgetter(*keys) if keys else (lambda d: ())


def _all_finite(v: Any) -> bool:
    """True when every entry is finite (for a (12,) or (6,) array: 0 * v_i is 0 for a finite entry,
    NaN for inf and NaN, so one dot product with zeros decides)."""
    if isinstance(v, np.ndarray):
        zeros = _ZEROS.get(v.shape)
        if zeros is not None:
            return math.isfinite(v.dot(zeros))
    return bool(np.isfinite(np.asarray(v, dtype=float)).all())


_ZEROS = {(12,): np.zeros(12), (6,): np.zeros(6)}


@contextlib.contextmanager
def _paused_collector() -> Iterator[None]:
    """Pause Python's cyclic garbage collector (restored on exit, also after an exception)."""
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()


def run_closed_loop(plant: Any, controller: Any, reference: Any, x0: np.ndarray, dt: float, n_steps: int,
                    disturbance: Any = None, noise: Any = None, noise_mode: NoiseMode = "sensor",
                    on_progress: Callable[[int, int], None] | None = None,
                    reset_controller: bool = True, odometry_round_trip: bool = False,
                    on_step: StepObserver | None = None, estimator: Any = None) -> ClosedLoopResult:
    """Run ``n_steps`` control steps from x0 (the paper profile: dt 0.005, n_steps 25 001 = all samples
    t_0 .. t_125). ``on_progress(k, n_steps)`` is called every 1000 steps and at the end. If the state
    or the controller's demand stops being finite (a diverged law), the run stops there: the logs are
    truncated to the finite steps and ``diverged_at`` names the step (a plant step whose arithmetic
    fails gives NaN: step_semantics.plant_step).

    ``odometry_round_trip``: the noise model and the controller see the states and the reference as
    the nodes of a lockstep DDS run decode them from Odometry (OdometryRoundTrip), so a run whose
    bag is compared with a DDS run's computes the same numbers bit for bit; x_meas then logs the
    measured state as published (before the controller's decoding). Off (default): they see the
    float states themselves (the numbers of the batched sweep ensemble). ``on_step`` sees each step's
    true state, reference and thrusts before the plant step (it must not change them).

    ``estimator`` (auv_sim.estimator_stage.FeedbackEstimator, sensor mode): reset here, it turns each
    measurement into the controller's feedback (x_est, est_covariance log it; a non-finite estimate
    stops the run as diverged)."""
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
    # one preallocated row per step holds the logs the step computes and the controller's internals
    # (written with one concatenate); the named (n, ...) arrays are cut from it at the end. What the
    # step does not compute is filled there in bulk: the reference samples, x_meas without a noise
    # model (the state itself) and tau_ext without a disturbance (zeros)
    vehicle = getattr(plant, "vehicle", None)  # any thruster layout: the plant's thruster count
    n_thrusters = vehicle.allocation.count if vehicle is not None else 6
    log_meas, log_ext = noise is not None, disturbance is not None
    layout = [("x_true", 12), *([("x_meas", 12)] * log_meas), ("tau_c", 6), ("thrusts", n_thrusters), ("tau", 6),
              *([("tau_ext", 6)] * log_ext)]
    n_logs = len(layout)
    rows: np.ndarray | None = None
    internal_keys: list[str] = []
    internal_shapes: list[tuple[int, ...]] = []
    wire = OdometryRoundTrip(x) if odometry_round_trip else None
    last_meas: np.ndarray | None = None
    diverged_at: int | None = None
    check_reference(reference)
    if estimator is not None:
        if noise_mode != "sensor":
            raise ValueError("a state estimator needs noise_mode 'sensor'")
        estimator.reset()
        est_x, est_cov = np.empty((n, 12)), np.empty((n, 2, 6, 6))
    thrusts_applied = None
    # inputs are checked here (the reference once, every state below), so the controller's own
    # per-call checks are skipped when it offers that (auv_control.Controller.update_checked)
    update = getattr(controller, "update_checked", None) or controller.update
    samples = list(zip(reference.eta, reference.nu))  # (eta_ref, nu_ref) row views; past the end the last is held
    last_sample = len(samples) - 1
    sensor_mode = noise_mode == "sensor"
    times = [step_time(k, dt_ns) for k in range(n)]
    clean = Measurement(x, None, None)  # a noise-free step's measurement: the state itself
    finite = _all_finite(x)  # then plant_step's guard: its state is finite or all NaN, one entry decides
    # the loop allocates many short-lived objects and no reference cycles: the cyclic collector is
    # paused for it (about 3 % of a run) and restored afterwards
    with _paused_collector(), np.errstate(over="ignore", invalid="ignore"):
        for k in range(n):
            if not finite:
                diverged_at = k
                break
            if noise is None:
                clean.x_feedback = x if wire is None else wire.feedback(x)
                m, x_published = clean, x
            elif wire is None:
                m = measure(noise, k, x, noise_mode, last_meas)
                x_published = m.x_feedback
            else:  # the noise injector measures the true state it decoded
                seen = wire.true_for_noise(x)
                if noise_mode == "sensor":
                    x_published = measure(noise, k, seen, noise_mode, last_meas).x_feedback
                    m = Measurement(wire.feedback(x_published), None, None)
                else:  # the plant's model attitude comes from the simulator's own float state
                    heading_xy = measure(noise, k, seen, noise_mode, None).heading_xy
                    m = Measurement(wire.feedback(x), heading_xy, measure(noise, k, x, noise_mode, None).attitude_for_model)
                    x_published = x
            if log_meas and not _all_finite(m.x_feedback):
                raise ValueError(f"the noise model gave a non-finite measurement at step {k}")
            if estimator is not None:
                x_hat = estimator.estimate(m.x_feedback, thrusts_applied)
                if not _all_finite(x_hat):
                    diverged_at = k
                    break
                est_x[k] = x_hat
                est_cov[k] = estimator.covariance_blocks()
                m = Measurement(x_hat if wire is None else wire.filtered(x_hat), None, None)
            last_meas = x_published if sensor_mode else None
            eta_ref, nu_ref = samples[k if k < last_sample else last_sample]  # reference.held_sample(k)
            # no disturbance: no wrench to add (T f + 0 differs from T f only in the sign of a zero, which no
            # state can take from a state without -0.0: the same numbers; 18 logged runs compared byte for byte)
            tau_ext = None if disturbance is None else external_wrench(disturbance, k, dt_ns)
            out = update(times[k], m.x_feedback, eta_ref if wire is None else wire.reference(eta_ref),
                         nu_ref, m.heading_xy)
            tau_c = out.tau_c
            if not _all_finite(tau_c):
                diverged_at = k
                break
            values = out.internals
            if rows is None:
                internal_keys = list(values)
                internal_shapes = [np.shape(values[key]) for key in internal_keys]
                layout += [(key, math.prod(shape)) for key, shape in zip(internal_keys, internal_shapes)]
                rows = np.empty((n, sum(size for _, size in layout)))  # rows[:done] are all written
                pick_internals = _picker(internal_keys)
            parts = (x, *((x_published,) * log_meas), tau_c, out.thrusts, out.tau, *((tau_ext,) * log_ext),
                     *pick_internals(values))
            try:
                np.concatenate(parts, out=rows[k])
            except ValueError:  # an internal that is not a vector
                np.concatenate([np.ravel(v) for v in parts], out=rows[k])
            if on_step is not None:
                on_step(k, k * dt_ns, x, eta_ref, nu_ref, out.thrusts)
            x = plant_step(plant, x, out.thrusts, dt_step, tau_ext, m.attitude_for_model)
            finite = not math.isnan(x[0])
            thrusts_applied = out.thrusts
            if on_progress is not None and (k % 1000 == 0 or k == n - 1):
                on_progress(k, n)
    done = n if diverged_at is None else diverged_at
    t_log = (np.arange(done, dtype=np.int64) * dt_ns) * 1e-9  # step_time(k, dt_ns) for every k
    held = np.minimum(np.arange(done), last_sample)
    logs: dict[str, np.ndarray] = {"eta_ref": np.asarray(reference.eta)[held], "nu_ref": np.asarray(reference.nu)[held]}
    internals: dict[str, np.ndarray] = {}
    start = 0
    for i, (key, size) in enumerate(layout):
        block = np.zeros((done, size)) if rows is None else np.array(rows[:done, start:start + size])
        start += size
        if i < n_logs:
            logs[key] = block
        else:
            internals[key] = block.reshape((done,) + internal_shapes[i - n_logs])
    logs.setdefault("x_meas", np.array(logs["x_true"]))
    logs.setdefault("tau_ext", np.zeros((done, 6)))
    if estimator is not None:
        logs.update(x_est=est_x[:done], est_covariance=est_cov[:done])
    return ClosedLoopResult(t=t_log, internals=internals, x_final=x, noise_mode=noise_mode,
                            diverged_at=diverged_at, **logs)
