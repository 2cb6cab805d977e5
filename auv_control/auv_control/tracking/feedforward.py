"""Model feed-forward along the reference: the wrench that makes the nominal vehicle follow it exactly.

    tau_ff = M nu_dot_r + C(nu_d) nu_d + D(nu_d) nu_d + g(eta_r)        (eq. 2 along the reference)

evaluated by the vehicle's generated straight-line function (auv_sim Vehicle.model_wrench, ~3 us;
building C and D as numpy matrices cost ~25 us a step). nu_dot_r is the backward difference of nu_r
on the law's clock, bounded per axis by TrackingDesign.max_reference_acceleration so that a step in
a planner's velocity does not become a thrust spike (the Reference's analytic nu_dot never reaches a node: the reference topic carries
pose and twist only, and one code path must serve the runner and the node alike).

``ModelFeedforward.error_and_wrench`` is what a law's step calls: errors.body_frame_error, the
bounded difference and model_wrench as one generated function (their own source lines, so the same
float operations in the same order; tests/control/test_tracking.py checks it bit for bit against
the three calls). Measured (callgrind, default paper_ideal): 4 calls and 3 lists fewer a step.
"""
from __future__ import annotations

import inspect
import math
from typing import Any, Callable, Sequence

from auv_control.tracking import errors


def build_error_and_wrench(model_wrench: Callable) -> Callable:
    """(x, eta_r, nu_r, nu_prev, h, lim) -> (e, tau_ff): body_frame_error(x, eta_r, nu_r) (e), the
    reference acceleration of ModelFeedforward.reference_acceleration from nu_prev (None: zeros) and
    model_wrench(eta_r[3], eta_r[4], nu_d, nu_dot_r) (tau_ff), from the functions' source."""
    error = inspect.getsource(errors.body_frame_error).splitlines()
    body = error[error.index("    px, py, pz, phi, th, psi, u, v, w, p, q, r = x"):-2]
    assert error[-2].startswith("    ]") and error[-1].startswith("    return e, [ud"), "errors.body_frame_error changed"
    wrench = model_wrench.__source__.splitlines()
    assert wrench[1] == "    u, v, w, p, q, r = nu", "the generated model_wrench changed"
    lines = ["def error_and_wrench(x, eta_r, nu_r, prev, hstep, lim):", *body, error[-2],
             "    if prev is None or hstep <= 0.0:", "        nd0 = nd1 = nd2 = nd3 = nd4 = nd5 = 0.0",
             "    else:", "        low = -lim"]
    for i, name in enumerate(("ur", "vr", "wr", "pr", "qr", "rr")):
        lines += [f"        nd{i} = ({name} - prev[{i}]) / hstep",
                  f"        nd{i} = lim if nd{i} > lim else (low if nd{i} < low else nd{i})"]
    lines += ["    phi, theta = rphi, rth", "    u, v, w, p, q, r = ud, vd, wd, pd, qd, rd"]
    for line in wrench[2:-1]:
        for i in range(6):
            line = line.replace(f"nu_dot[{i}]", f"nd{i}")
        lines.append(line)
    lines.append(wrench[-1].replace("return [", "return e, ["))
    namespace = {"math": math, "_PI": errors._PI, "_TWO_PI": errors._TWO_PI, "sin": math.sin, "cos": math.cos,
                 "abs": abs}
    source = "\n".join(lines) + "\n"
    exec(compile(source, "<auv_control generated error_and_wrench>", "exec"), namespace)  # noqa: S102 - own source
    function = namespace["error_and_wrench"]
    function.__source__ = source
    return function


class ModelFeedforward:
    """tau_ff of the module docstring for one vehicle."""

    def __init__(self, vehicle: Any, max_acceleration: float) -> None:
        self._model_wrench = vehicle.model_wrench
        self._error_and_wrench = build_error_and_wrench(vehicle.model_wrench)
        self.max_acceleration = float(max_acceleration)
        self._nu_prev: list[float] | None = None

    def reset(self) -> None:
        self._nu_prev = None

    def reference_acceleration(self, nu_r: Sequence[float], h: float) -> list[float]:
        """Bounded backward difference (nu_r - nu_r_prev) / h (zeros on the first call or for h = 0);
        plain floats, clamped by conditionals (min(max(d, -lim), lim) for every float, NaN included):
        0.7 us against 1.3 us with min/max and 4 us in numpy."""
        now = list(nu_r)
        prev, self._nu_prev = self._nu_prev, now
        if prev is None or h <= 0.0:
            return [0.0] * 6
        lim = self.max_acceleration
        low = -lim
        return [lim if d > lim else (low if d < low else d) for d in [(a - b) / h for a, b in zip(now, prev)]]

    def __call__(self, eta_r: Sequence[float], nu_d: Sequence[float], nu_dot_r: Sequence[float]) -> list[float]:
        """tau_ff (6 floats) in the body frame."""
        return self._model_wrench(float(eta_r[3]), float(eta_r[4]), nu_d, nu_dot_r)

    def error_and_wrench(self, x: list[float], eta_r: list[float], nu_r: list[float], h: float) -> tuple[list, list]:
        """(e, tau_ff) = (body_frame_error(x, eta_r, nu_r)[0], self(eta_r, nu_d, reference_acceleration(nu_r, h))):
        one generated call (module docstring); x, eta_r, nu_r lists of floats (nu_r is kept, not copied)."""
        prev, self._nu_prev = self._nu_prev, nu_r
        return self._error_and_wrench(x, eta_r, nu_r, prev, h, self.max_acceleration)
