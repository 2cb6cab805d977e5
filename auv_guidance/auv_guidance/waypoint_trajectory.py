"""The authors' waypoint trajectory generator (MODEL.md section 3), reproduced step for step.

Waypoints are joined by cubic not-a-knot splines of the cumulative horizontal chord length s
(MATLAB ``spline`` == ``scipy.interpolate.CubicSpline(bc_type='not-a-knot')``), the splines are
sampled on a fine grid of s, and a progress variable s_check walks along that grid at the speed
v(s) so that each time step gets the grid point nearest to s_check.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike, NDArray

if TYPE_CHECKING:  # scipy.interpolate costs ~1-3 s to import: only arc_length_splines needs it
    from scipy.interpolate import CubicSpline

from .heading import HeadingLaw, tangent_heading_derivatives
from .reference import Reference, seconds_from_ns, time_grid_ns

FloatArray = NDArray[np.float64]

DEFAULT_GRID_STEP = 0.001
"""Spacing of the fine grid of s the authors sample the splines on (m)."""


@dataclass(frozen=True, eq=False)
class ArcLengthSplines:
    """x, y, z and speed as cubic not-a-knot splines of the cumulative horizontal chord length s.

    s_knots: (M,) s at the waypoints (s_0 = 0, s_{k+1} = s_k + |(x, y)_{k+1} - (x, y)_k|);
    position: vector-valued spline s -> (x, y, z); speed: spline s -> v (m/s of s per second).
    """

    s_knots: FloatArray
    position: CubicSpline
    speed: CubicSpline
    constant_speed: float | None
    """The speed when every waypoint has the same speed (the spline is then exactly constant)."""

    @property
    def length(self) -> float:
        """Total horizontal chord length of the waypoint polygon (m): the last knot of s."""
        return float(self.s_knots[-1])


def horizontal_chord_lengths(waypoints: ArrayLike) -> FloatArray:
    """Cumulative horizontal chord length s over the waypoints (M, 3) -> (M,), starting at 0."""
    p = np.asarray(waypoints, dtype=np.float64)
    steps = np.hypot(np.diff(p[:, 0]), np.diff(p[:, 1]))
    return np.concatenate([[0.0], np.cumsum(steps)])


def arc_length_splines(waypoints: ArrayLike, speeds: float | ArrayLike) -> ArcLengthSplines:
    """Fit the authors' splines: (x, y, z)(s) and v(s), cubic not-a-knot, through M >= 2 waypoints.

    ``speeds`` is one speed for every waypoint or an (M,) array (one per waypoint), all > 0.
    Consecutive waypoints must differ horizontally (s must strictly increase): a purely vertical
    leg has no horizontal chord and cannot be parametrised by s.
    """
    p = np.asarray(waypoints, dtype=np.float64)
    if p.ndim != 2 or p.shape[1] != 3 or p.shape[0] < 2:
        raise ValueError(f"waypoints must be an (M, 3) array with M >= 2, got shape {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ValueError("waypoints contain non-finite values")
    m = p.shape[0]
    v = np.asarray(speeds, dtype=np.float64)
    if v.ndim == 0:
        v = np.full(m, float(v))
    if v.shape != (m,):
        raise ValueError(f"speeds must be a scalar or shape ({m},), got shape {v.shape}")
    if not np.all(np.isfinite(v) & (v > 0.0)):
        raise ValueError("speeds must be positive and finite")
    s = horizontal_chord_lengths(p)
    if not np.all(np.diff(s) > 0.0):
        bad = int(np.argmin(np.diff(s)))
        raise ValueError(f"waypoints {bad} and {bad + 1} coincide horizontally; s must strictly increase")
    constant = float(v[0]) if np.all(v == v[0]) else None
    from scipy.interpolate import CubicSpline  # lazy, see the TYPE_CHECKING import

    return ArcLengthSplines(
        s_knots=s,
        position=CubicSpline(s, p, axis=0, bc_type="not-a-knot"),
        speed=CubicSpline(s, v, bc_type="not-a-knot"),
        constant_speed=constant,
    )


def grid_size(length: float, grid_step: float) -> int:
    """Number of points of the grid 0 : grid_step : length (MATLAB colon: the last point <= length)."""
    return int(math.floor(length / grid_step + 1e-9)) + 1


def nearest_grid_index(s: ArrayLike, grid_step: float, n_grid: int) -> NDArray[np.int64]:
    """Index of the grid point k * grid_step (k = 0..n_grid-1) nearest to each s.

    Same result as MATLAB's ``[~, i] = min(abs(grid - s))``: distances are compared on the grid
    values themselves and an exact tie goes to the lower index (the first minimum). s beyond the
    grid maps to its end point.
    """
    s_arr = np.asarray(s, dtype=np.float64)
    i0 = np.clip(np.rint(s_arr / grid_step), 0, n_grid - 1).astype(np.int64)
    cand = np.clip(i0[..., None] + np.array([-1, 0, 1], dtype=np.int64), 0, n_grid - 1)
    dist = np.abs(cand * grid_step - s_arr[..., None])
    pick = np.argmin(dist, axis=-1)  # first minimum -> lower index on a tie
    return np.take_along_axis(cand, pick[..., None], axis=-1)[..., 0]


def _nearest_grid_index_scalar(s: float, grid_step: float, n_grid: int) -> int:
    """Scalar twin of ``nearest_grid_index`` for the step-by-step loop (same comparisons)."""
    i0 = min(max(int(round(s / grid_step)), 0), n_grid - 1)
    best, best_dist = -1, math.inf
    for j in (i0 - 1, i0, i0 + 1):
        j = min(max(j, 0), n_grid - 1)
        dist = abs(j * grid_step - s)
        if dist < best_dist:
            best, best_dist = j, dist
    return best


@dataclass(frozen=True, eq=False)
class ArcLengthSchedule:
    """Which grid point of s each time step uses, and the s_check value that selected it.

    grid_index: (N,) int; s_check: (N,) the progress variable of each sample (sample 0 copies 1).
    """

    grid_index: NDArray[np.int64]
    s_check: FloatArray


def arc_length_schedule(
    splines: ArcLengthSplines,
    n_samples: int,
    dt: float | ArrayLike,
    grid_step: float = DEFAULT_GRID_STEP,
    advance_first: bool = False,
) -> ArcLengthSchedule:
    """Walk s_check along the grid: the authors' loop over time steps (see ``waypoint_trajectory``).

    ``dt``: one step length, or the (n_samples - 1,) step lengths t_{i+1} - t_i of the sample times
    (``waypoint_trajectory`` passes those: s_check advances by v * (t_{i+1} - t_i), whose last bits
    decide the exact half-grid ties, e.g. 0.61 mm per step on the 1 mm grid).
    Constant speed is vectorised: s_check is a running sum of the increments v * dt_i, and
    ``np.cumsum`` adds sequentially exactly like the loop ``s_check = s_check + v*dt_i`` does, so the
    values agree to the last bit. Otherwise the loop runs step by step (each increment depends on the
    grid point the previous lookup chose).
    """
    if n_samples < 1:
        raise ValueError(f"n_samples must be >= 1, got {n_samples}")
    steps = np.asarray(dt, dtype=np.float64)
    steps = np.full(n_samples - 1, float(steps)) if steps.ndim == 0 else steps
    if steps.shape != (n_samples - 1,):
        raise ValueError(f"dt must be a scalar or shape ({n_samples - 1},), got shape {steps.shape}")
    n_grid = grid_size(splines.length, grid_step)
    n_loop = n_samples - 1  # the loop fills samples 1 .. N-1; sample 0 repeats sample 1
    if n_loop == 0:
        return ArcLengthSchedule(np.zeros(1, dtype=np.int64), np.zeros(1))
    if splines.constant_speed is not None:
        increments = splines.constant_speed * steps
        if advance_first:
            checks = np.cumsum(increments)
        else:
            checks = np.concatenate([[0.0], np.cumsum(increments[:-1])])
        index = nearest_grid_index(checks, grid_step, n_grid)
    else:
        grid_speed = splines.speed(np.arange(n_grid) * grid_step).tolist()
        checks = np.empty(n_loop)
        index = np.empty(n_loop, dtype=np.int64)
        s_check = 0.0
        current = 0  # grid point of s = 0
        for i in range(n_loop):
            if advance_first:
                s_check = s_check + grid_speed[current] * steps[i]
            current = _nearest_grid_index_scalar(s_check, grid_step, n_grid)
            checks[i] = s_check
            index[i] = current
            if not advance_first:
                s_check = s_check + grid_speed[current] * steps[i]
    return ArcLengthSchedule(
        grid_index=np.concatenate([index[:1], index]),
        s_check=np.concatenate([checks[:1], checks]),
    )


def _rotate_world_to_body(psi: FloatArray, vec: FloatArray) -> FloatArray:
    """Rz(psi)^T vec for each row (the inverse of J's linear block when phi = theta = 0)."""
    c, s = np.cos(psi), np.sin(psi)
    out = np.empty_like(vec)
    out[:, 0] = c * vec[:, 0] + s * vec[:, 1]
    out[:, 1] = -s * vec[:, 0] + c * vec[:, 1]
    out[:, 2] = vec[:, 2]
    return out


def waypoint_trajectory(
    waypoints: ArrayLike,
    speeds: float | ArrayLike,
    dt: float = 0.005,
    tf: float = 125.0,
    *,
    grid_step: float = DEFAULT_GRID_STEP,
    heading: HeadingLaw = tangent_heading_derivatives,
    advance_first: bool = False,
) -> Reference:
    """Sample the authors' waypoint trajectory on t_k = k dt, k = 0..round(tf/dt) (MODEL.md 3-4).

    Path: s = cumulative horizontal chord length over the (M, 3) NED waypoints; x, y, z and the
    speed are cubic not-a-knot splines of s, evaluated on the grid s_j = j * grid_step,
    j = 0..floor(L/grid_step) (L = total chord length; like MATLAB's ``0:0.001:L`` the grid stops at
    or just before L).

    Stepping (the authors' loop, written with 0-based sample indices):
        s_check = 0
        for i in 0 .. N-2:                     # sample i+1 is the reference at t_{i+1}
            j = nearest grid point to s_check  # first minimum of |s_grid - s_check|
            sample[i+1] = path(s_grid[j])
            s_check = s_check + v(s_grid[j]) * (t_{i+1} - t_i)   # t in s from the integer-ns grid
        sample[0] = sample[1]
    So the lookup happens before the advance, and the speed used for the advance is the speed
    spline at the grid point just selected (not at s_check). Sample k >= 1 sits at the grid point
    nearest to s = sum of (k - 1) increments: with constant speed v, s ~= v (t_k - dt), one step
    behind t_k, and samples 0 and 1 are both the first waypoint. With v = L / tf the grid end is
    reached only at t ~= tf + dt, i.e. the last sample stops within v dt of the end. If s_check runs
    past the grid (a slower path or a longer tf), the nearest grid point is the last one: the
    reference holds the path end. ``advance_first=True`` swaps the two lines of the loop body
    (advance, then look up; sample k then sits at s ~= v t_k) for sensitivity studies.

    Pose: eta = [x, y, z, 0, 0, psi] with psi from ``heading`` (default: the spline's tangent
    direction atan2(y'(s), x'(s))), wrapped to (-pi, pi].
    Feed-forward: the reference moves along s at ds/dt = v(s_grid[j]) while s_check is short of the
    grid end (0 once it holds); eta_dot = [p'(s) ds/dt, psi'(s) ds/dt] from the spline derivatives,
    nu = J(eta)^-1 eta_dot = [Rz(psi)^T p_dot, 0, 0, r], and nu_dot by the chain rule with
    d2s/dt2 = v'(s) ds/dt (spline derivatives up to third order; no differencing of angles).
    """
    splines = arc_length_splines(waypoints, speeds)
    if not (np.isfinite(grid_step) and grid_step > 0.0):
        raise ValueError(f"grid_step must be positive, got {grid_step!r}")
    t_ns = time_grid_ns(dt, tf)
    n = t_ns.size
    steps = np.diff(seconds_from_ns(t_ns))  # s_check advances by v (t_{i+1} - t_i), MODEL.md 3
    schedule = arc_length_schedule(splines, n, steps, grid_step, advance_first)
    s = schedule.grid_index * grid_step

    pos = splines.position(s)
    d1 = splines.position(s, 1)
    d2 = splines.position(s, 2)
    d3 = splines.position(s, 3)
    psi, psi_s, psi_ss = heading(pos, d1, d2, d3)

    grid_end = (grid_size(splines.length, grid_step) - 1) * grid_step
    moving = schedule.s_check < grid_end
    s_dot = np.where(moving, splines.speed(s), 0.0)
    s_ddot = np.where(moving, splines.speed(s, 1) * s_dot, 0.0)

    p_dot = d1 * s_dot[:, None]
    p_ddot = d2 * (s_dot**2)[:, None] + d1 * s_ddot[:, None]
    r = psi_s * s_dot
    r_dot = psi_ss * s_dot**2 + psi_s * s_ddot

    nu_lin = _rotate_world_to_body(psi, p_dot)
    nu_lin_dot = _rotate_world_to_body(psi, p_ddot)
    # d/dt (Rz^T p_dot) = Rz^T p_ddot - omega x nu_lin, omega = (0, 0, r)
    nu_lin_dot[:, 0] += r * nu_lin[:, 1]
    nu_lin_dot[:, 1] -= r * nu_lin[:, 0]

    eta = np.zeros((n, 6))
    eta[:, 0:3] = pos
    eta[:, 5] = psi
    nu = np.zeros((n, 6))
    nu[:, 0:3] = nu_lin
    nu[:, 5] = r
    nu_dot = np.zeros((n, 6))
    nu_dot[:, 0:3] = nu_lin_dot
    nu_dot[:, 5] = r_dot
    return Reference(t=seconds_from_ns(t_ns), eta=eta, nu=nu, nu_dot=nu_dot)
