"""The watchdog measures input age on the node's clock: with use_sim_time (the suite's clock) a
pause of /clock is not staleness, and stale data is detected within one control period once
simulated time passes the timeout. The test drives /clock itself and stamps the inputs with it."""
from __future__ import annotations

import time

import numpy as np
import pytest
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from safety_test_helpers import CONTROLLER, Feeder, Outputs, is_zero

pytestmark = pytest.mark.ros
PERIOD = 0.05
TIMEOUT_NS = 500_000_000


def test_stale_in_sim_time_not_in_wall_time(start_node, peer) -> None:
    sim = {"t": 1_000_000_000, "running": True, "deadline": None, "crossed_wall_ns": None}
    clock = peer.node.create_publisher(Clock, "/clock", QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
    node = start_node(CONTROLLER, vehicle_file="paper_auv", controller="lqr", reference_heading="guidance",
                      use_sim_time=True, control_period=PERIOD, odometry_timeout=TIMEOUT_NS * 1e-9,
                      reference_timeout=0.0, autostart=True)
    out = Outputs(peer)
    feed = Feeder(peer, rate_hz=100.0, clock=lambda: sim["t"])

    def advance() -> None:  # runs before the feeder in each spin: /clock t, then inputs stamped t
        if sim["running"]:
            sim["t"] += 2_000_000  # ~0.2 simulated s per wall s (the loop sleeps ~2 ms + spin)
            msg = Clock()
            msg.clock.sec, msg.clock.nanosec = divmod(sim["t"], 1_000_000_000)
            clock.publish(msg)
            if sim["deadline"] is not None and sim["crossed_wall_ns"] is None and sim["t"] > sim["deadline"]:
                sim["crossed_wall_ns"] = time.time_ns()

    peer.ticks.insert(0, advance)
    peer.spin_until(lambda: out.count() > 5 and not is_zero(out.newest()), 30.0, "commands")
    assert node.proc.poll() is None
    # 1. /clock and the odometry stop together: in the node's clock nothing ages -> still commanding
    sim["running"] = False
    feed.odometry = False
    n = out.count()
    peer.spin_for(1.5)  # three times the timeout of wall time
    held = out.since(n)
    # the held command is republished when nothing went out for 1.5 periods: every 2nd tick, ~15 in 1.5 s
    assert len(held) >= 10 and all(not is_zero(f) for f in held)
    # 2. simulated time goes on without odometry: zero once t > last stamp + timeout
    last = feed.last_odometry_stamp
    k = len(out.records)
    n = out.count()
    sim["deadline"] = last + TIMEOUT_NS
    sim["running"] = True
    peer.spin_until(lambda: any(np.all(np.asarray(r.effort) == 0.0) for r in out.records[k:]), 30.0, "zero")
    first = next(r for r in out.records[k:] if np.all(np.asarray(r.effort) == 0.0))
    t_zero = first.header.stamp.sec * 1_000_000_000 + first.header.stamp.nanosec  # the node clock at that tick
    late = (t_zero - (last + TIMEOUT_NS)) * 1e-9
    before = [r for r in out.records[k:] if (r.header.stamp.sec * 1_000_000_000 + r.header.stamp.nanosec) < t_zero]
    assert all(not np.all(np.asarray(r.effort) == 0.0) for r in before)
    first_wall = next(t for t, (_, f) in zip(out.arrival_ns[n:], out.thrusts[n:]) if is_zero(f))
    wall = (first_wall - sim["crossed_wall_ns"]) * 1e-9
    print(f"\nsim time: first zero command {late * 1e3:.1f} ms of simulated time after the odometry timeout, "
          f"{wall * 1e3:.1f} ms of wall time after /clock passed it")
    assert late > 0.0  # never before the timeout in the node's (simulated) clock
    assert wall < PERIOD + 0.04  # within one control period (steady timer) + delivery
    # 3. valid data again (stamped in sim time) -> commands resume
    feed.odometry = True
    peer.spin_until(lambda: not is_zero(out.newest()), 5.0, "commands after recovery")
