"""MRAC (MODEL.md 5.2) on the linear model it was designed for (the authors' variant)."""
from __future__ import annotations

import numpy as np

from auv_control.mrac import MracConfig, MracController, MracLaw
from auv_control.mrac_linear_check import authors_linear_mrac


def test_output_matches_equations():
    """u = (K_P + K_I) rho with K_P = e rho^T T, evaluated by hand for a random state."""
    rng = np.random.default_rng(3)
    law = MracLaw(MracConfig())
    law.reset(rng.normal(size=12))
    law.s = rng.normal(size=6)
    law.K_I = rng.normal(size=(6, 24))
    y, u_m = rng.normal(size=6), rng.normal(size=6)
    u, e, rho = law.output(y, u_m)
    e_hand = law.x_m[:6] - (y + 0.27 * law.s)
    T = np.diag([400.0] * 6 + [0.75] * 12 + [17.0] * 6)
    rho_hand = np.concatenate([e_hand, law.x_m, u_m])
    np.testing.assert_allclose(u, (np.outer(e_hand, rho_hand) @ T + law.K_I) @ rho_hand, rtol=1e-12)
    xm_dot, s_dot, K_dot = law.derivatives(e, rho, u_m, u)
    np.testing.assert_allclose(s_dot, (u - law.s) / 2.7, rtol=1e-12)
    np.testing.assert_allclose(xm_dot[6:], 25.0 * (u_m - law.x_m[:6]) - 10.0 * law.x_m[6:], rtol=1e-12)


def test_tracks_spiral_on_linear_design_model(vehicle, models):
    """On x' = A_3 x + B u the MRAC's model-output error stays at the 1e-4 level (Table I magnitude)."""
    from auv_guidance import paper_initial_state, paper_spiral

    ref = paper_spiral()
    eta_ref = np.array(ref.eta[:8001])  # the first 40 s of the paper spiral
    out = authors_linear_mrac(models, vehicle.allocation, eta_ref, 0.005, paper_initial_state())
    assert np.all(np.isfinite(out["rms_e"]))
    assert out["rms_e"][:3].max() < 1e-3
    # the plant follows the spiral with the reference model's lag: 2 zeta / wn * speed = 0.4 s *
    # 0.122 m/s ~ 5 cm, plus the compensator offset r_p; so within 10 cm, not centimetres
    assert np.abs(out["x_p"][-1, :3] - eta_ref[-1, :3]).max() < 0.1


def test_reset_starts_model_at_state(vehicle):
    c = MracController(vehicle)
    x0 = np.arange(12, dtype=float) * 0.1
    c.reset(x0)
    np.testing.assert_array_equal(c.law.x_m, x0)
    assert np.all(c.law.K_I == 0) and np.all(c.law.s == 0)
    out = c.update(0.0, x0, x0[:6], np.zeros(6))
    # e = y_m - (y + r_p) = 0 at reset: u = K_I rho + e (rho^T T rho) = 0
    np.testing.assert_allclose(out.tau_c, 0.0, atol=1e-12)
