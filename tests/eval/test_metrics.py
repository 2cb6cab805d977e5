"""Metrics on plain arrays: RMS over all samples, angle wrapping, saturation fraction, divergence."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from auv_eval.metrics import (
    compute_metrics,
    detect_divergence,
    max_abs,
    rms,
    saturation_fraction,
    tracking_error,
    wrap_to_pi,
    write_metrics_json,
)


def test_rms_of_constant_and_sine() -> None:
    # constant c: RMS = |c|; A sin over whole periods sampled uniformly (endpoint excluded): A / sqrt(2)
    n = 1000
    k = np.arange(n)
    e = np.column_stack([np.full(n, -0.3), 2.0 * np.sin(2 * np.pi * 5 * k / n)])
    np.testing.assert_allclose(rms(e), [0.3, 2.0 / math.sqrt(2.0)], rtol=1e-12)
    np.testing.assert_allclose(max_abs(e), [0.3, 2.0 * np.max(np.abs(np.sin(2 * np.pi * 5 * k / n)))])


def test_rms_counts_every_sample() -> None:
    # one error of 1 among N + 1 = 25 001 samples: RMS = 1 / sqrt(25 001)
    e = np.zeros((25_001, 1))
    e[0, 0] = 1.0
    assert rms(e)[0] == pytest.approx(1.0 / math.sqrt(25_001), rel=1e-14)


def test_wrap_to_pi_half_open() -> None:
    np.testing.assert_array_equal(wrap_to_pi(np.array([math.pi, -math.pi, 3 * math.pi, 0.0])),
                                  [math.pi, math.pi, math.pi, 0.0])
    assert wrap_to_pi(np.array([2 * math.pi - 0.1]))[0] == pytest.approx(-0.1, abs=1e-15)


def test_angle_errors_wrapped_positions_not() -> None:
    eta = np.array([[10.0, 0.0, 0.0, 0.0, 0.0, math.pi - 0.05]])
    ref = np.array([[3.0, 0.0, 0.0, 0.0, 0.0, -math.pi + 0.05]])
    wrapped = tracking_error(eta, ref)
    raw = tracking_error(eta, ref, wrap_angles=False)
    assert wrapped[0, 0] == raw[0, 0] == 7.0  # positions never wrap
    assert wrapped[0, 5] == pytest.approx(-0.1, abs=1e-12)  # 2 pi - 0.1 the short way round
    assert raw[0, 5] == pytest.approx(2 * math.pi - 0.1, abs=1e-12)


def test_saturation_fraction() -> None:
    limits = np.full(6, 1.75)
    f = np.zeros((4, 6))
    f[1, 3] = 1.75  # at the limit
    f[2, 0] = -1.75  # at the negative limit
    f[3, :] = 1.7499  # close, but below
    assert saturation_fraction(f, limits) == 0.5


def test_divergence_non_finite_and_threshold() -> None:
    t = np.arange(6) * 0.5
    x = np.zeros((6, 12))
    ref = np.zeros((6, 6))
    assert not detect_divergence(t, x, ref).diverged
    x[4, 0] = 30.0  # 30 m > 25 m default threshold at t = 2.0
    x[5, 7] = np.nan  # non-finite at t = 2.5
    d = detect_divergence(t, x, ref)
    assert (d.diverged, d.index, d.time) == (True, 4, 2.0)
    assert "position error" in d.reason
    x[3, 2] = np.inf
    d = detect_divergence(t, x, ref)
    assert (d.index, d.time, d.reason) == (3, 1.5, "non-finite state")
    x = np.zeros((6, 12))
    x[2, :3] = [3.0, 4.0, 0.0]  # |e| = 5 m
    assert detect_divergence(t, x, ref, position_threshold=4.9).index == 2
    assert not detect_divergence(t, x, ref, position_threshold=5.0).diverged


def test_compute_metrics_and_json(tmp_path) -> None:
    n = 11
    t = np.arange(n) * 0.1
    x = np.zeros((n, 12))
    x[:, 1] = 0.2  # y error 0.2 everywhere
    x[:, 5] = math.pi - 0.01
    ref = np.zeros((n, 6))
    ref[:, 5] = -math.pi + 0.01  # psi error wraps to -0.02
    thrusts = np.zeros((n, 6))
    thrusts[::2, 0] = 1.75  # samples 0, 2, ..., 10: 6 of 11
    m = compute_metrics(t, x, ref, thrusts, np.full(6, 1.75), guidance_eta_ref=np.zeros((n, 6)))
    assert m["rms"]["y"] == pytest.approx(0.2, rel=1e-14)
    assert m["rms"]["psi"] == pytest.approx(0.02, rel=1e-9)
    assert m["rms_unwrapped"]["psi"] == pytest.approx(2 * math.pi - 0.02, rel=1e-12)
    assert m["rms_guidance"]["psi"] == pytest.approx(math.pi - 0.01, rel=1e-12)
    assert m["saturation_fraction"] == pytest.approx(6 / 11)
    assert (m["diverged"], m["samples"]) == (False, 11)
    assert m["duration"] == pytest.approx(1.0)
    for key in ("x", "y", "z", "phi", "theta", "psi"):
        assert key in m["rms"] and key in m["max_abs"]
    x[7, 0] = np.nan
    m = compute_metrics(t, x, ref, thrusts, np.full(6, 1.75))
    assert m["diverged"] and m["divergence_time"] == pytest.approx(0.7)
    assert m["rms"]["x"] is None  # not finite: null in JSON, never NaN
    p = write_metrics_json(tmp_path / "m" / "metrics.json", m)
    assert json.loads(p.read_text())["rms"]["x"] is None


def test_shape_errors() -> None:
    with pytest.raises(ValueError):
        tracking_error(np.zeros((3, 5)), np.zeros((3, 6)))
    with pytest.raises(ValueError):
        saturation_fraction(np.zeros((3, 6)), np.ones(5))
    with pytest.raises(ValueError):
        rms(np.zeros((0, 6)))
