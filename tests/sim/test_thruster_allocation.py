"""Thruster allocation: round trips through T and T^-1, per-thruster saturation, and the
pseudo-inverse for a vehicle whose T is not square."""
from __future__ import annotations

import numpy as np

from auv_sim.thruster_allocation import ThrusterAllocation
from auv_sim.vehicle import Vehicle
from auv_sim.vehicle_params import ThrusterParams


def test_allocation_round_trip(paper_auv: Vehicle) -> None:
    alloc = paper_auv.allocation
    rng = np.random.default_rng(7)
    for _ in range(50):
        f = rng.uniform(-3, 3, 6)
        np.testing.assert_allclose(alloc.allocate(alloc.wrench(f)), f, atol=1e-12)
        tau = rng.uniform(-2, 2, 6)
        np.testing.assert_allclose(alloc.wrench(alloc.allocate(tau)), tau, atol=1e-12)
    np.testing.assert_allclose(alloc.inverse @ alloc.matrix, np.eye(6), atol=1e-12)


def test_pure_surge_uses_the_two_main_thrusters_equally(paper_auv: Vehicle) -> None:
    """X = 2 N with no moments: port = stbd = 1 N; the pitch moment zp (f1 + f2) = -0.004 N m must
    be cancelled by the vertical pair, and nothing else is needed (MODEL.md section 2's T)."""
    f = paper_auv.allocation.allocate([2.0, 0, 0, 0, 0, 0])
    assert np.allclose(f[:4], [1.0, 1.0, 0.0, 0.0], atol=1e-12)
    # fore_v + aft_v = 0 and -0.327 fore_v + 0.510 aft_v = 0.004 (cancels -0.002 * 2).
    assert abs(f[4] + f[5]) < 1e-12
    assert abs(-0.327 * f[4] + 0.510 * f[5] - 0.004) < 1e-12


def test_saturation_clips_each_thruster_to_its_limit(paper_auv: Vehicle) -> None:
    alloc = paper_auv.allocation
    f = np.array([3.0, -3.0, 1.0, -1.75, 1.76, -0.2])
    np.testing.assert_array_equal(alloc.saturate(f), [1.75, -1.75, 1.0, -1.75, 1.75, -0.2])
    tau = np.array([10.0, 0.0, -6.0, 0.1, 0.0, 0.5])
    f_clipped, achieved = alloc.allocate_saturated(tau)
    assert np.all(np.abs(f_clipped) <= 1.75)
    assert np.max(np.abs(f_clipped)) == 1.75
    np.testing.assert_allclose(achieved, alloc.matrix @ f_clipped, atol=1e-15)
    # Surge demand 10 N > 2 * 1.75 N: the achieved surge force is the saturated 3.5 N.
    assert achieved[0] == 3.5
    small = np.array([0.5, 0.1, -0.2, 0.0, 0.01, 0.0])
    f_small, achieved_small = alloc.allocate_saturated(small)
    np.testing.assert_allclose(achieved_small, small, atol=1e-12)


def test_non_square_allocation_uses_pseudo_inverse() -> None:
    thrusters = [
        ThrusterParams("left", (0.0, -0.3, 0.0), (1.0, 0.0, 0.0), 2.0),
        ThrusterParams("right", (0.0, 0.3, 0.0), (1.0, 0.0, 0.0), 2.0),
        ThrusterParams("vertical", (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 1.0),
    ]
    alloc = ThrusterAllocation(thrusters)
    assert alloc.matrix.shape == (6, 3) and not alloc.is_invertible
    np.testing.assert_allclose(alloc.matrix @ alloc.inverse @ alloc.matrix, alloc.matrix, atol=1e-12)
    # A wrench the thrusters can produce is allocated back to the thrusts that produce it.
    f = np.array([0.2, 0.7, -0.4])
    np.testing.assert_allclose(alloc.allocate(alloc.wrench(f)), f, atol=1e-12)
    # Unreachable sway is ignored in the least-squares sense.
    np.testing.assert_allclose(alloc.allocate([0, 5.0, 0, 0, 0, 0]), 0.0, atol=1e-12)
    np.testing.assert_array_equal(alloc.limits, [2.0, 2.0, 1.0])
