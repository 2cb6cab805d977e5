"""Metrics beyond metrics.py on signals whose answers follow from the definitions or from physics
(first- and second-order step responses), plus the columnar CDR decoder and the stamp alignment."""
from __future__ import annotations

import math

import numpy as np
import pytest

from auv_eval.metrics import (
    compute_metrics,
    iae,
    is_piecewise_constant,
    step_responses,
    step_starts,
    thrust_metrics,
    total_variation_rate,
)
from auv_eval.evaluation.stamp_alignment import align, take

DT = 1e-3


def test_iae_of_constant_and_ramp_errors() -> None:
    t = np.arange(0, 1001) * DT  # 0 .. 1 s
    err = np.column_stack([np.full_like(t, 0.5), t, -t])
    # integral of 0.5 over 1 s = 0.5 m s; of t and |-t| over [0, 1] = 1/2 (trapezoid is exact for lines)
    np.testing.assert_allclose(iae(t, err), [0.5, 0.5, 0.5], rtol=1e-12)


def test_chattering_of_a_bang_bang_thruster_is_2_limit_per_step() -> None:
    n = 1000
    t = np.arange(n) * DT
    f = np.where(np.arange(n) % 2 == 0, 1.75, -1.75)[:, None]
    np.testing.assert_allclose(total_variation_rate(t, f), [2 * 1.75 / DT], rtol=1e-12)


def test_chattering_of_a_sine_is_4_amplitude_per_period() -> None:
    period, amplitude, k = 0.4, 0.8, 5  # samples fall on the extrema: period / 4 is a whole number of steps
    t = np.arange(0, int(round(k * period / DT)) + 1) * DT
    f = amplitude * np.sin(2 * np.pi * t / period)[:, None]
    np.testing.assert_allclose(total_variation_rate(t, f), [4 * amplitude / period], rtol=1e-9)


def test_thrust_metrics_saturation_rms_and_peak() -> None:
    t = np.arange(100) * DT
    f = np.zeros((100, 2))
    f[:, 0] = 1.0  # at its limit the whole time
    f[50:, 1] = -0.5  # half the time at -0.5 (limit 2): never saturated
    m = thrust_metrics(t, f, np.array([1.0, 2.0]), ("a", "b"))
    assert m["saturation_fraction"] == 1.0
    assert m["saturation_fraction_per_thruster"] == {"a": 1.0, "b": 0.0}
    assert m["rms"]["a"] == pytest.approx(1.0)
    assert m["rms"]["b"] == pytest.approx(math.sqrt(0.5 * 0.25))
    assert m["rms"]["all"] == pytest.approx(math.sqrt((1.0 + 0.5 * 0.25) / 2))
    assert m["peak"] == {"a": 1.0, "b": 0.5, "all": 1.0}


def _eta_with(axis: int, values: np.ndarray) -> np.ndarray:
    eta = np.zeros((len(values), 6))
    eta[:, axis] = values
    return eta


def test_first_order_step_settles_at_tau_ln50_without_overshoot() -> None:
    tau, h = 1.0, 2.0
    t = np.arange(0, 10001) * DT
    y = h * (1.0 - np.exp(-t / tau))
    steps = step_responses(t, _eta_with(2, y), _eta_with(2, np.full_like(t, h)))
    assert len(steps) == 1
    z = steps[0]["axes"]["z"]
    assert z["height"] == pytest.approx(h)
    assert z["settling_time"] == pytest.approx(tau * math.log(50.0), abs=2 * DT)  # |e| = h e^{-t/tau} <= 0.02 h
    assert z["overshoot_percent"] == 0.0
    assert set(steps[0]["axes"]) == {"z"}  # the other axes do not move


def test_second_order_overshoot_matches_exp_of_minus_pi_zeta() -> None:
    zeta, wn = 0.5, 2.0
    wd = wn * math.sqrt(1 - zeta**2)
    t = np.arange(0, 20001) * DT
    y = 1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * t))
    r = step_responses(t, _eta_with(0, y), _eta_with(0, np.ones_like(t)))[0]["axes"]["x"]
    expected = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))  # 16.30 %
    assert r["overshoot_percent"] == pytest.approx(expected, abs=0.01)
    # the 2 % envelope e^{-zeta wn t} / sqrt(1 - zeta^2) bounds the settling time from above
    t_env = math.log(1 / (0.02 * math.sqrt(1 - zeta**2))) / (zeta * wn)
    assert t_env - math.pi / wd <= r["settling_time"] <= t_env


def test_two_set_points_heights_from_where_the_vehicle_is() -> None:
    t = np.arange(0, 20001) * DT  # 0 .. 20 s
    ref = np.where(t < 10.0, 1.0, 3.0)
    y = np.where(t < 10.0, 1 - np.exp(-t), 0.0)
    y10 = 1 - math.exp(-10.0)
    y = np.where(t >= 10.0, 3.0 - (3.0 - y10) * np.exp(-(t - 10.0)), y)
    eta, eta_ref = _eta_with(1, y), _eta_with(1, ref)
    eta[:, 0] = 0.5  # x is off its (constant) set point the whole time
    assert step_starts(eta_ref).tolist() == [0, 10000]
    steps = step_responses(t, eta, eta_ref)
    # x counts in the first segment (the vehicle starts away from it), not at the y step (its set point is unchanged)
    assert set(steps[0]["axes"]) == {"x", "y"} and set(steps[1]["axes"]) == {"y"}
    assert steps[0]["axes"]["x"]["height"] == pytest.approx(-0.5) and steps[0]["axes"]["x"]["settling_time"] is None
    assert [s["t_start"] for s in steps] == [0.0, pytest.approx(10.0)]
    assert steps[1]["axes"]["y"]["height"] == pytest.approx(3.0 - y10)
    for s in steps:
        assert s["axes"]["y"]["settling_time"] == pytest.approx(math.log(50.0), abs=2 * DT)


def test_undershoot_and_not_settled() -> None:
    t = np.arange(0, 1001) * DT
    y = np.where(t < 0.5, -0.1 * np.sin(np.pi * t / 0.5), 0.5)  # dips to -10 % of the height, ends at 50 %
    r = step_responses(t, _eta_with(0, y), _eta_with(0, np.ones_like(t)))[0]["axes"]["x"]
    assert r["undershoot_percent"] == pytest.approx(10.0, abs=1e-3)
    assert r["settling_time"] is None


def test_heading_step_across_180_deg_is_the_short_way() -> None:
    t = np.arange(0, 5001) * DT
    start, target = math.radians(170.0), math.radians(-170.0)
    psi = start + math.radians(20.0) * (1 - np.exp(-t / 0.5))  # turns +20 deg through 180
    eta = _eta_with(5, psi)
    r = step_responses(t, eta, _eta_with(5, np.full_like(t, target)))[0]["axes"]["psi"]
    assert r["height"] == pytest.approx(math.radians(20.0))
    assert r["settling_time"] == pytest.approx(0.5 * math.log(50.0), abs=2 * DT)


def test_piecewise_constant_reference_is_regulation() -> None:
    t = np.arange(0, 10001) * DT
    assert is_piecewise_constant(_eta_with(0, np.where(t < 5, 0.0, 1.0)))
    assert not is_piecewise_constant(_eta_with(0, 0.1 * t))  # a ramp (a spiral's depth) changes every sample


def test_metrics_report_divergence_time_of_a_non_finite_state() -> None:
    t = np.arange(10) * 0.1
    x = np.zeros((10, 12))
    x[7:, 0] = np.nan
    m = compute_metrics(t, x, np.zeros((10, 6)), None, None, with_iae=True)
    assert m["diverged"] is True and m["divergence_time"] == pytest.approx(0.7)
    assert m["iae"]["x"] is None  # not finite: reported as missing, never as a number


def test_alignment_exact_and_zero_order_hold() -> None:
    grid = np.arange(0, 10, dtype=np.int64) * 10
    exact = align(grid, grid[::-1].copy())
    assert exact.mode == "exact" and exact.index.tolist() == list(range(9, -1, -1))
    slow = np.arange(0, 10, 2, dtype=np.int64) * 10  # half rate
    held = align(grid, slow)
    assert held.mode == "hold"
    assert held.index.tolist() == [0, 0, 1, 1, 2, 2, 3, 3, 4, 4]
    late = align(grid, np.array([50, 60], dtype=np.int64))  # samples before the first stamp have none
    vals = take(np.array([[1.0], [2.0]]), late)
    assert np.isnan(vals[:5]).all() and vals[5:9, 0].tolist() == [1.0, 2.0, 2.0, 2.0]
    assert np.isnan(vals[9]).all()  # older than two periods of the topic: missing, not held forever


def _joint_state(ts, stamp_ns: int, names: list[str], values: list[float]) -> bytes:
    JointState = ts.types["sensor_msgs/msg/JointState"]
    Header = ts.types["std_msgs/msg/Header"]
    Time = ts.types["builtin_interfaces/msg/Time"]
    msg = JointState(header=Header(stamp=Time(sec=stamp_ns // 10**9, nanosec=stamp_ns % 10**9), frame_id="f"),
                     name=names, position=np.array(values, dtype=np.float64),
                     velocity=np.full(len(names), np.nan), effort=np.full(len(names), np.nan))
    return bytes(ts.serialize_cdr(msg, "sensor_msgs/msg/JointState"))


def test_columnar_decoding_equals_rosbags_and_falls_back_when_names_change() -> None:
    from rosbags.typesys import Stores, get_typestore

    from auv_eval.bags.opening import RawTopic
    from auv_eval.bags.decoding import decode_topic

    ts = get_typestore(Stores.ROS2_JAZZY)
    rows = [[0.1 * k, 1.0 - 0.1 * k] for k in range(20)]
    same = RawTopic("sensor_msgs/msg/JointState", list(range(20)),
                    [_joint_state(ts, k * 5_000_000, ["mu_1", "mu_2"], rows[k]) for k in range(20)])
    fast = decode_topic("/m", same)
    assert fast.decoder == "columnar"
    assert fast.stamps_ns.tolist() == [k * 5_000_000 for k in range(20)]
    np.testing.assert_array_equal(fast.fields["position"], np.array(rows))
    swapped = RawTopic(same.msgtype, same.timestamps, list(same.datas))
    swapped.datas[7] = _joint_state(ts, 7 * 5_000_000, ["mu_2", "mu_1"], rows[7][::-1])  # same values, other order
    slow = decode_topic("/m", swapped)
    assert slow.decoder == "rosbags"
    np.testing.assert_array_equal(slow.fields["position"], np.array(rows))  # matched by name


def test_plot_envelope_keeps_extremes_and_gaps() -> None:
    from auv_eval.evaluation.figures import envelope

    t = np.arange(100_000) * DT
    y = np.sin(t)
    y[50_000] = 7.0  # a one-sample spike (chattering peak) must survive the decimation
    y[70_000] = np.nan  # a gap must stay a gap
    te, ye = envelope(t, y, buckets=500)
    assert len(te) < 2000 and np.all(np.diff(te) >= 0)
    assert np.nanmax(ye) == 7.0 and np.nanmin(ye) == pytest.approx(-1.0, abs=1e-6)
    gaps = te[np.isnan(ye)]
    assert gaps.size >= 1 and np.all(np.abs(gaps - 70.0) < 0.2)


def test_published_tables_are_the_papers_numbers() -> None:
    """MODEL.md section 6 as stored in the package (a few entries of each table, read back)."""
    from auv_eval.evaluation.published_tables import published_tables

    pub = published_tables()
    assert [t.id for t in pub.tables] == ["I", "II", "III"]
    assert pub.for_scenario("paper_ideal").rms["lqr"]["y"] == 1.6412
    assert pub.for_scenario("paper_ideal").rms["mrac"]["x"] == pytest.approx(0.2494e-3)
    assert pub.for_scenario("paper_disturbance").rms["mrafc"]["theta"] == 0.0117
    assert pub.for_scenario("paper_noise").rms["mrac"]["theta"] == 1.5810
    assert pub.for_scenario("paper_regulation") is None
    assert pub.duration == 125.0
