"""Paper reproduction (MODEL.md section 6): paper profile = Euler, dt 0.005, tf 125, paper gains,
zero velocity reference, authors' heading, spiral generator at the authors' 0.122 m/s
(AUTHORS_SPIRAL_SPEED; the exact chord speed 0.12246 m/s puts the MRAFC rows ~0.5 % high). RMS of
eta - eta_ref over all 25 001 samples, with eta_ref the reference the controller used (heading
included) and angle errors wrapped to (-pi, pi]. Expected numbers are the published tables.

Tolerances are what a faithful implementation reaches: the MRAFC rows to the four printed decimals
(every entry rounds to the published one; Table II theta read as 0.0177, see TABLE_II), the LQR
Table II row within 15 %, the MRAC authors' linear variant within a few percent (MODEL.md 5.2).
"""
from __future__ import annotations

import numpy as np
import pytest

from auv_sim import PaperNoiseConfig, PaperSensorNoise, Plant, WavePulse
from auv_guidance import AUTHORS_SPIRAL_SPEED, paper_initial_state, paper_spiral
from auv_control.controller_factory import make_controller
from auv_control.mrac import MracConfig
from auv_control.mrac_linear_check import authors_linear_mrac
from auv_eval.closed_loop import run_closed_loop

TABLE_I = {"lqr": [0.6112, 1.6412, 0.0115, 0.0104, 0.0025, 1.5238],
           "mrac": [0.2494e-3, 0.1624e-3, 0.2831e-3, 0.0062e-3, 0.0205e-3, 0.0745e-3],
           "mrafc": [0.0654, 0.0625, 0.0793, 0.0012, 0.0118, 0.0396]}
TABLE_II = {"lqr": [0.6822, 1.9137, 0.0115, 0.0906, 0.0024, 1.8175],
            "mrac": [5.4224, 2.6114, 0.0012, 1.2548, 0.0108, 3.7446],
            # theta: 0.0117 is printed; MODEL.md 6 shows it is a transcription error for 0.0177
            "mrafc": [0.0654, 0.0636, 0.0793, 0.0866, 0.0177, 0.0403]}
TABLE_III = {"mrafc": [0.0662, 0.0632, 0.0817, 0.0101, 0.0121, 0.0399]}
FOURTH_DECIMAL = 0.5e-4 + 1e-9  # |ours - published| <= half a unit of the last printed digit


def paper_reference():
    ref = paper_spiral(speed=AUTHORS_SPIRAL_SPEED[8])
    assert len(ref.t) == 25_001
    return ref


def tracking_rms(res, wrap: bool = True) -> np.ndarray:
    e = res.x_true[:, :6] - res.internals["x_ref"][:, :6]
    if wrap:
        e[:, 3:] = (e[:, 3:] + np.pi) % (2 * np.pi) - np.pi
    return np.sqrt(np.mean(e ** 2, axis=0))


def paper_run(vehicle, name, disturbance=None, noise=None, noise_mode="sensor"):
    ref = paper_reference()
    return run_closed_loop(Plant(vehicle, "euler"), make_controller(name, vehicle), ref, paper_initial_state(),
                           0.005, len(ref.t), disturbance=disturbance, noise=noise, noise_mode=noise_mode)


@pytest.mark.slow
def test_mrafc_table_i(vehicle):
    rms = tracking_rms(paper_run(vehicle, "mrafc"))
    np.testing.assert_allclose(rms, TABLE_I["mrafc"], rtol=0, atol=FOURTH_DECIMAL)


@pytest.mark.slow
def test_mrafc_table_ii(vehicle):
    rms = tracking_rms(paper_run(vehicle, "mrafc", disturbance=WavePulse()))
    np.testing.assert_allclose(rms, TABLE_II["mrafc"], rtol=0, atol=FOURTH_DECIMAL)


@pytest.mark.slow
def test_mrafc_table_i_needs_the_authors_speed(vehicle):
    """The exact chord speed 0.12246 m/s (paper_spiral's default) is 0.38 % faster than the authors'
    0.122: the lag-dominated x, z errors grow with it and leave the printed digits."""
    ref = paper_spiral()
    res = run_closed_loop(Plant(vehicle, "euler"), make_controller("mrafc", vehicle), ref, paper_initial_state(),
                          0.005, len(ref.t))
    rms = tracking_rms(res)
    assert np.all(rms[[0, 2]] > np.array(TABLE_I["mrafc"])[[0, 2]] + FOURTH_DECIMAL)


@pytest.mark.slow
def test_mrafc_adaptation_is_inert_with_paper_gains(vehicle):
    res = paper_run(vehicle, "mrafc")
    assert res.internals["K_dev_norm"].max() < 1e-6  # P ~ 1e-6: the gains barely move (MODEL.md 5.3)


@pytest.mark.slow
def test_lqr_table_ii(vehicle):
    res = paper_run(vehicle, "lqr", disturbance=WavePulse())
    rms = tracking_rms(res)
    rms[5] = tracking_rms(res, wrap=False)[5]  # the authors did not wrap; 1.80 unwrapped vs 1.14 wrapped
    np.testing.assert_allclose(rms, TABLE_II["lqr"], rtol=0.15)


@pytest.mark.slow
@pytest.mark.xfail(strict=True, reason="Table I LQR is one realisation of a chaotic saturated loop: after it "
                   "loses the spiral (~30 s) the outcome changes basin under sub-percent changes of K (K x 0.98: "
                   "x 0.646 y 1.547 z 0.0114 phi 0.0120 theta 0.0025 psi 1.473, i.e. about MODEL.md's "
                   "+6/-5/-1/+19/0/-2 %; K x 0.97, 0.985, 0.99, 1.00, 1.01, 1.02: x 0.89 to 3.7). Ours, K exact "
                   "(accurate to 1e-13, test_lqr_table_i_run_is_insensitive_to_riccati_rounding): x 3.65 "
                   "y 2.29. No reading of MODEL.md tried (inertia Mb variants, G, reference timing, heading "
                   "position and wrapping, ARE solver, command delay) moves it into MODEL.md's basin")
def test_lqr_table_i(vehicle):
    res = paper_run(vehicle, "lqr")
    rms = tracking_rms(res)
    rms[5] = tracking_rms(res, wrap=False)[5]
    np.testing.assert_allclose(rms, TABLE_I["lqr"], rtol=0.15)


@pytest.mark.slow
def test_lqr_table_i_run_is_insensitive_to_riccati_rounding(vehicle):
    """MODEL.md 5.1 ascribes LQR row differences to the accuracy of the Riccati solution. Ours is
    accurate to 1e-13 (tests/control/test_lqr.py), and a 1e-12 relative change of K, far above
    that, moves no Table I RMS by more than 1e-6 (it takes ~1e-8 to move them by 0.1 %). So two
    scipy-ARE implementations of the same model, reference and loop give the same Table I row: the
    gap between ours and MODEL.md 6's is not the ARE solve."""
    ref = paper_reference()
    rows = []
    for scale in (None, 1.0 + 1e-12 * np.cos(np.arange(72.0)).reshape(6, 12)):
        controller = make_controller("lqr", vehicle)
        if scale is not None:
            controller.K = controller.K * scale
        res = run_closed_loop(Plant(vehicle, "euler"), controller, ref, paper_initial_state(), 0.005, len(ref.t))
        rows.append(tracking_rms(res, wrap=False))
    np.testing.assert_allclose(rows[1], rows[0], rtol=1e-6, atol=0)


@pytest.mark.slow
def test_mrafc_noise_authors_variant(vehicle):
    """Table III with the authors' noise variant. The draws differ from MATLAB's randn, so only the
    statistics can agree; the per-axis RMS is dominated by the ideal tracking error plus a
    noise-driven part. Tolerance 10 % (phi, whose ideal RMS is 0.0012, is almost all noise)."""
    noise = PaperSensorNoise(PaperNoiseConfig(0.15, 0))
    rms = tracking_rms(paper_run(vehicle, "mrafc", noise=noise, noise_mode="authors"))
    np.testing.assert_allclose(rms, TABLE_III["mrafc"], rtol=0.10)


@pytest.mark.slow
def test_mrac_loses_spiral_on_nonlinear_plant(vehicle):
    rms = tracking_rms(paper_run(vehicle, "mrac"))
    assert rms[0] > 1.0 and rms[1] > 1.0  # MODEL.md 5.2: several metres; expected, reported


# ---------------------------------------------------------------- MRAC, the authors' linear variant
def linear_mrac_rms(vehicle, models, **kw) -> np.ndarray:
    out = authors_linear_mrac(models, vehicle.allocation, paper_reference().eta, 0.005, paper_initial_state(), **kw)
    return out["rms_e"]


@pytest.mark.slow
def test_mrac_authors_variant_table_ii(vehicle, models):
    """The wave (0.4 on all axes; roll authority 2 x 1.75 N x 0.04 m = 0.14 N m) drives the linear
    plant's undamped roll out of reach and the law diverges in x, y, phi, psi: ours 5.460 2.618
    0.00117 1.258 0.0109 3.747 vs 5.4224 2.6114 0.0012 1.2548 0.0108 3.7446."""
    rms = linear_mrac_rms(vehicle, models, tau_ext=WavePulse().wrench)
    np.testing.assert_allclose(rms, TABLE_II["mrac"], rtol=0.05)  # z moves ~1 % with rounding order


@pytest.mark.slow
def test_mrac_authors_variant_table_i(vehicle, models):
    """Ideal: e is dominated by the start transient and by the chattering of the u -> s -> e loop in
    the last seconds (Fig. 4). Ours 2.43e-4 1.51e-4 2.67e-4 5.8e-6 1.93e-5 7.20e-5, 3-7 % below the
    published row (not reproduced to four digits; the late chatter amplifies 0.1 %-level details)."""
    rms = linear_mrac_rms(vehicle, models)
    np.testing.assert_allclose(rms, TABLE_I["mrac"], rtol=0.08)


@pytest.mark.slow
def test_mrac_authors_variant_needs_the_saturated_compensator_input(vehicle, models):
    """Driving the compensator with the demanded (unsaturated) u contradicts Table II either way:
    advanced with the law's states, r_p absorbs the wave and e stays below 1e-2 (paper: x 5.4);
    advanced with the plant, the unbounded u -> s -> e loop overflows. The authors saturate inside
    the controller, so the law's u, which the compensator sees, is the saturated one."""
    demanded = MracConfig(compensator_input="demanded")
    wave = WavePulse().wrench
    assert linear_mrac_rms(vehicle, models, tau_ext=wave, config=demanded, compensator_with_plant=False).max() < 1e-2
    with np.errstate(all="ignore"):
        rms = linear_mrac_rms(vehicle, models, tau_ext=wave, config=demanded)
    assert not np.all(np.isfinite(rms)) or rms.max() > 1e3


@pytest.mark.slow
def test_mrac_authors_variant_needs_the_compensator_with_the_plant(vehicle, models):
    """Advancing the compensator with the law's states (u of step k) instead of with the plant (u of
    step k-1) removes the late chatter: phi, theta fall to 3-5 % of the published Table I values."""
    rms = linear_mrac_rms(vehicle, models, compensator_with_plant=False)
    assert np.all(rms[3:5] < 0.1 * np.array(TABLE_I["mrac"])[3:5])
