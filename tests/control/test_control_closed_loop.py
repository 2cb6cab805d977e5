"""The in-process closed loop (auv_eval.experiment.closed_loop): step order and noise modes (MODEL.md 4)."""
from __future__ import annotations

import re
from types import SimpleNamespace

import numpy as np
import pytest

from auv_sim import PaperNoiseConfig, PaperSensorNoise, Plant, WavePulse, WavePulseConfig
from auv_guidance import paper_initial_state, paper_spiral
from auv_control.controller_factory import make_controller
from auv_eval.experiment.closed_loop import OdometryRoundTrip, run_closed_loop


def test_step_order(vehicle):
    ref = paper_spiral(tf=20.0)
    plant = Plant(vehicle, "euler")
    dist = WavePulse(WavePulseConfig(t_on=0.5, t_off=1.5))
    c = make_controller("mrafc", vehicle)
    n = 400
    res = run_closed_loop(plant, c, ref, paper_initial_state(), 0.005, n, disturbance=dist)
    assert res.x_true.shape == (n, 12) and res.internals["x_m"].shape == (n, 12)
    np.testing.assert_array_equal(res.x_true[0], paper_initial_state())
    np.testing.assert_allclose(res.t, np.arange(n) * 0.005, atol=1e-12)
    for k in (0, 150, 399):
        np.testing.assert_array_equal(res.tau_ext[k], dist.wrench_at_ns(k * 5_000_000))
        np.testing.assert_array_equal(res.eta_ref[k], ref.eta[k])
        nxt = plant.step(res.x_true[k], res.thrusts[k], 0.005, tau_ext=res.tau_ext[k])
        np.testing.assert_array_equal(nxt, res.x_true[k + 1] if k + 1 < n else res.x_final)
    # the same inputs through a fresh controller, one step at a time, give the logged command
    c2 = make_controller("mrafc", vehicle)
    c2.reset(paper_initial_state())
    for k in range(5):
        out = c2.update(res.t[k], res.x_true[k], res.eta_ref[k], res.nu_ref[k])
        np.testing.assert_array_equal(out.tau_c, res.tau_c[k])
    # with the odometry round trip the controller gets the states and the reference as a lockstep
    # node decodes them from Odometry
    wired = run_closed_loop(Plant(vehicle, "euler"), make_controller("mrafc", vehicle), ref, paper_initial_state(),
                            0.005, 5, disturbance=dist, odometry_round_trip=True)
    np.testing.assert_array_equal(wired.x_meas, wired.x_true)  # logged as published
    c3 = make_controller("mrafc", vehicle)
    c3.reset(paper_initial_state())
    wire = OdometryRoundTrip(paper_initial_state())
    for k in range(5):
        out = c3.update(wired.t[k], wire.feedback(wired.x_meas[k]), wire.reference(wired.eta_ref[k]), wired.nu_ref[k])
        np.testing.assert_array_equal(out.tau_c, wired.tau_c[k])
    assert np.abs(wired.tau_c - res.tau_c[:5]).max() < 1e-9  # a few ulps in the angles


def test_round_trip_is_what_the_nodes_decode(vehicle):
    """The runner's controller sees the Odometry reading of the true state: positions and velocities
    exact, angles through the quaternion (a few ulps off, continued past +-pi, not wrapped); the
    reference's angles wrapped to (-pi, pi], as the controller node reads them."""
    x0 = paper_initial_state()
    wire = OdometryRoundTrip(x0)
    x = x0.copy()
    x[3:6] = [0.01, -0.02, np.pi + 0.3]  # yaw past pi: the quaternion carries -pi + 0.3
    got = wire.feedback(x)
    np.testing.assert_array_equal(got[[0, 1, 2, 6, 7, 8, 9, 10, 11]], x[[0, 1, 2, 6, 7, 8, 9, 10, 11]])
    np.testing.assert_allclose(got[3:6], x[3:6], rtol=0, atol=1e-14)
    eta = wire.reference(np.array([1.0, 2.0, 3.0, 0.0, 0.0, np.pi + 0.2]))
    np.testing.assert_array_equal(eta[:3], [1.0, 2.0, 3.0])
    assert abs(eta[5] - (0.2 - np.pi)) < 1e-14


def test_noise_modes(vehicle):
    ref = paper_spiral(tf=5.0)
    noise = PaperSensorNoise(PaperNoiseConfig(0.15, 4))
    x0 = paper_initial_state()
    sensor = run_closed_loop(Plant(vehicle, "euler"), make_controller("lqr", vehicle), ref, x0, 0.005, 200,
                             noise=noise, noise_mode="sensor")
    authors = run_closed_loop(Plant(vehicle, "euler"), make_controller("lqr", vehicle), ref, x0, 0.005, 200,
                              noise=noise, noise_mode="authors")
    n5 = noise.sample(5)
    np.testing.assert_allclose(sensor.x_meas[5, :6] - sensor.x_true[5, :6], n5, atol=1e-12)
    np.testing.assert_array_equal(authors.x_meas, authors.x_true)  # feedback on the true state
    # the authors' heading reference is taken at the noisy position
    x, y = authors.x_true[5, 0] + n5, authors.x_true[5, 1] + n5
    assert np.isclose(authors.internals["x_ref"][5, 5], np.arctan2(2.5 - x, y))


def test_divergence_is_flagged(vehicle):
    ref = paper_spiral(tf=5.0)
    res = run_closed_loop(Plant(vehicle, "euler"), make_controller("lqr", vehicle), ref,
                          paper_initial_state(), 0.005, 10)
    assert res.diverged_at is None
    c = make_controller("lqr", vehicle)
    c.reset(paper_initial_state())
    x0 = paper_initial_state()
    x0[6] = np.nan  # a diverged state: the loop stops there instead of feeding NaN onwards
    res = run_closed_loop(Plant(vehicle, "euler"), c, ref, x0, 0.005, 10, reset_controller=False)
    assert res.diverged_at == 0 and res.x_true.shape == (0, 12)


def test_an_update_leaves_earlier_outputs_as_they_were(vehicle):
    """The laws hand out their state arrays without copying (x_m, s, gains norms): a later update must
    replace them, not write into them, so what a node holds (or a log took) from step k stays step k's."""
    ref = paper_spiral(tf=5.0)
    x0 = paper_initial_state()
    for name in ("mrac", "mrafc"):
        c = make_controller(name, vehicle)
        c.reset(x0)
        first = c.update(0.0, x0, ref.eta[0], ref.nu[0])
        kept = {key: np.array(v, copy=True) for key, v in first.internals.items()}
        tau_c, thrusts = first.tau_c.copy(), first.thrusts.copy()
        x = x0.copy()
        for k in range(1, 50):
            x[:3] += 0.01  # a moving vehicle: every internal changes
            later = c.update(k * 0.005, x, ref.eta[k], ref.nu[k])
        assert not np.array_equal(later.internals["x_m"], kept["x_m"]), name
        for key, v in kept.items():
            np.testing.assert_array_equal(first.internals[key], v, err_msg=f"{name} {key}")
        np.testing.assert_array_equal(first.tau_c, tau_c)
        np.testing.assert_array_equal(first.thrusts, thrusts)


def test_runner_rejects_a_bad_reference_and_a_non_finite_measurement(vehicle):
    """The runner checks the reference once (it skips the controller's per-call checks) and every
    noisy measurement: a NaN or a wrong shape stops the run with an error naming it."""
    x0 = paper_initial_state()
    ref = paper_spiral(tf=1.0)  # a Reference checks itself; the runner takes any object with t, eta, nu
    bad_eta = ref.eta.copy()
    bad_eta[50, 2] = np.nan
    for bad, what in ((SimpleNamespace(t=ref.t, eta=bad_eta, nu=ref.nu), "reference.eta contains NaN"),
                      (SimpleNamespace(t=ref.t, eta=ref.eta, nu=ref.nu[:, :5]), "reference.nu must be a float (n, 6)")):
        with pytest.raises(ValueError, match=re.escape(what)):
            run_closed_loop(Plant(vehicle, "euler"), make_controller("lqr", vehicle), bad, x0, 0.005, 100)

    class NaNAtStep3:
        def measure(self, k, x):
            return x + (np.nan if k == 3 else 0.0)

    with pytest.raises(ValueError, match="non-finite measurement at step 3"):
        run_closed_loop(Plant(vehicle, "euler"), make_controller("lqr", vehicle), ref, x0, 0.005, 100,
                        noise=NaNAtStep3())


def test_update_checked_is_update_without_the_checks(vehicle):
    ref = paper_spiral(tf=1.0)
    x0 = paper_initial_state()
    for name in ("lqr", "mrac", "mrafc"):
        a, b = make_controller(name, vehicle), make_controller(name, vehicle)
        a.reset(x0)
        b.reset(x0)
        x = x0.copy()
        for k in range(40):
            x[:3] += 0.003
            oa = a.update(k * 0.005, x, ref.eta[k], ref.nu[k])
            ob = b.update_checked(k * 0.005, x, ref.eta[k], ref.nu[k])
            for field in ("tau_c", "thrusts", "tau"):
                np.testing.assert_array_equal(getattr(oa, field), getattr(ob, field), err_msg=f"{name} {field}")
        with pytest.raises(ValueError, match="NaN or inf"):
            a.update(1.0, np.full(12, np.nan), ref.eta[0], ref.nu[0])


def test_logs_filled_in_bulk_are_what_each_step_saw(vehicle):
    """Without noise and disturbance the runner fills x_meas (the state), tau_ext (zeros) and the
    reference samples (held past the end) after the loop: they must be what each step used."""
    ref = paper_spiral(tf=0.5)
    n = len(ref.t) + 20  # past the reference's end the last sample is held
    seen = []
    res = run_closed_loop(Plant(vehicle, "rk4"), make_controller("lqr", vehicle), ref, paper_initial_state(), 0.005, n,
                          on_step=lambda k, t, x, eta, nu, f: seen.append((eta.copy(), nu.copy())))
    np.testing.assert_array_equal(res.x_meas, res.x_true)
    np.testing.assert_array_equal(res.tau_ext, np.zeros((n, 6)))
    np.testing.assert_array_equal(res.eta_ref, [eta for eta, _ in seen])
    np.testing.assert_array_equal(res.nu_ref, [nu for _, nu in seen])
    np.testing.assert_array_equal(res.eta_ref[-1], ref.eta[-1])
    assert res.x_meas is not res.x_true  # its own copy
