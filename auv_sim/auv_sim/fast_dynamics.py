"""Straight-line scalar Python for eq. 1-2 with one vehicle's constants folded in (no 6x6 per call).

``Vehicle.dynamics`` and ``Plant.step`` call the functions built here; they compute exactly what
the textbook matrix path computes (tests compare the two to ~1e-12) but skip every zero entry of
M, M^-1, D and T, which makes one Euler step several times faster than building matrices in numpy.
The generated source is kept on the function (``__source__``) so it can be read and audited.
"""
from __future__ import annotations

import math
from typing import Any, Callable, NamedTuple, Optional, Sequence

import numpy as np

#: s (12 floats), tau (6 floats), optional model attitude (phi, theta, psi) -> xdot (12 floats)
StateDerivative = Callable[[Sequence[float], Sequence[float], Optional[Sequence[float]]], list]
#: phi, theta, nu (6 floats), nu_dot (6 floats) -> M nu_dot + C(nu) nu + D(nu) nu + g (6 floats)
ModelWrench = Callable[[float, float, Sequence[float], Sequence[float]], list]
#: thrusts (n floats) -> saturated generalised force T f_sat (6 floats)
ThrustWrench = Callable[[Sequence[float]], list]

_NU = ("u", "v", "w", "p", "q", "r")


def linear_form(coefficients: Sequence[float], names: Sequence[str]) -> str:
    """Python expression ``c0*n0 + c1*n1 + ...`` keeping only nonzero coefficients (exact reprs)."""
    source = ""
    for c, n in zip(coefficients, names):
        c = float(c)
        if c == 0.0:
            continue
        if not source:
            source = f"{c!r}*{n}"
        else:  # a - b*n is bitwise equal to a + (-b)*n
            source += f" {'-' if c < 0.0 else '+'} {abs(c)!r}*{n}"
    return source or "0.0"


def _compile(source: str, name: str) -> Callable:
    namespace: dict = {"sin": math.sin, "cos": math.cos, "abs": abs}
    exec(compile(source, f"<auv_sim generated {name}>", "exec"), namespace)  # noqa: S102 - own source
    function = namespace[name]
    function.__source__ = source
    return function


class WrenchModel(NamedTuple):
    """The constants of C(nu) nu + D(nu) nu + g(eta): total mass M, linear damping D_L, the eq. 7
    quadratic derivatives (X_uu, Y_vv, Z_ww, K_pp, M_ww, M_qq, N_vv, N_rr), W, B, r_G, r_B."""

    total_mass: np.ndarray
    linear_damping: np.ndarray
    quadratic_damping: dict[str, float]
    weight: float
    buoyancy: float
    r_g: Sequence[float]
    r_b: Sequence[float]


#: first lines of the generated state derivative: the state, the angles and eq. 1 (kinematics)
_KINEMATICS_LINES = [
    "    x, y, z, phi, theta, psi, u, v, w, p, q, r = s",
    "    if att is not None:",
    "        phi, theta, psi = att",
    "    sphi = sin(phi); cphi = cos(phi)",
    "    sth = sin(theta); cth = cos(theta)",
    "    spsi = sin(psi); cpsi = cos(psi)",
    "    # eq. 1: eta' = J(eta) nu with R_b^n = Rz Ry Rx and T_Theta",
    "    sth_sphi = sth*sphi; sth_cphi = sth*cphi",
    "    xd = cpsi*cth*u + (cpsi*sth_sphi - spsi*cphi)*v + (spsi*sphi + cpsi*sth_cphi)*w",
    "    yd = spsi*cth*u + (spsi*sth_sphi + cpsi*cphi)*v + (spsi*sth_cphi - cpsi*sphi)*w",
    "    zd = -sth*u + cth*sphi*v + cth*cphi*w",
    "    qr = sphi*q + cphi*r",
    "    phid = p + qr*sth/cth",
    "    thetad = cphi*q - sphi*r",
    "    psid = qr/cth",
]


def _coriolis_lines(mass: np.ndarray, names: Sequence[str], h: str = "h", c: str = "c") -> list[str]:
    """h_i = (mass nu)_i and c_i = (C nu)_i in the Kirchhoff form [w x h1; v x h1 + w x h2] of the
    skew-symmetric Coriolis matrix of ``mass``, with ``names`` the linear velocities (u, v, w or the
    relative ur, vr, wr) next to p, q, r."""
    u, v, w = names
    lines = [f"    {h}{i} = {linear_form(mass[i], (u, v, w, 'p', 'q', 'r'))}" for i in range(6)]
    return lines + [
        f"    {c}0 = q*{h}2 - r*{h}1",
        f"    {c}1 = r*{h}0 - p*{h}2",
        f"    {c}2 = p*{h}1 - q*{h}0",
        f"    {c}3 = {v}*{h}2 - {w}*{h}1 + q*{h}5 - r*{h}4",
        f"    {c}4 = {w}*{h}0 - {u}*{h}2 + r*{h}3 - p*{h}5",
        f"    {c}5 = {u}*{h}1 - {v}*{h}0 + p*{h}4 - q*{h}3",
    ]


def _damping_restoring_lines(model: WrenchModel, names: Sequence[str] = _NU) -> list[str]:
    """d_i = (D(nu) nu)_i over the velocities ``names`` (nu, or nu_r with a current) and g_i = g(eta)_i
    from sphi, cphi, sth, cth."""
    _, linear_damping, qd, weight, buoyancy, r_g, r_b = model
    n = dict(zip(_NU, names))
    wb = weight - buoyancy
    gx = r_g[0] * weight - r_b[0] * buoyancy
    gy = r_g[1] * weight - r_b[1] * buoyancy
    gz = r_g[2] * weight - r_b[2] * buoyancy
    # |nu_i| nu_i products the quadratic damping rows use: (derivative, variable) per row.
    quadratic_rows = [
        [(qd["X_uu"], "u")],
        [(qd["Y_vv"], "v")],
        [(qd["Z_ww"], "w")],
        [(qd["K_pp"], "p")],
        [(qd["M_ww"], "w"), (qd["M_qq"], "q")],
        [(qd["N_vv"], "v"), (qd["N_rr"], "r")],
    ]
    restoring = [
        linear_form([wb], ["sth"]),
        linear_form([-wb], ["cth*sphi"]),
        linear_form([-wb], ["cth*cphi"]),
        linear_form([-gy, gz], ["cth*cphi", "cth*sphi"]),
        linear_form([gz, gx], ["sth", "cth*cphi"]),
        linear_form([-gx, -gy], ["cth*sphi", "sth"]),
    ]
    damping = []
    for i in range(6):
        coefficients = list(linear_damping[i]) + [-c for c, _ in quadratic_rows[i]]
        terms = list(names) + [f"abs({n[v]})*{n[v]}" for _, v in quadratic_rows[i]]
        damping.append(f"    d{i} = {linear_form(coefficients, terms)}")
    for i in range(6):
        damping.append(f"    g{i} = {restoring[i]}")
    return damping


def _wrench_lines(model: WrenchModel) -> tuple[list[str], list[str]]:
    """(momentum and Coriolis lines, damping and restoring lines) computing h_i, c_i = (C nu)_i,
    d_i = (D nu)_i and g_i from the names u..r, sphi, cphi, sth, cth (shared by the generators)."""
    coriolis = ["    # momentum h = M nu"] + _coriolis_lines(model.total_mass, _NU[:3])
    coriolis.insert(7, "    # C(nu) nu = [nu2 x h1; nu1 x h1 + nu2 x h2] (skew-symmetric C_RB + C_A)")
    coriolis.append("    # D(nu) nu (eq. 7, plus linear damping) and g(eta) (general W != B form)")
    return coriolis, _damping_restoring_lines(model)


def _finish_state_derivative(lines: list[str], forces: Sequence[str], total_mass_inverse: np.ndarray) -> StateDerivative:
    """Append f_i = ``forces[i]``, nu' = M^-1 f and the return to ``lines``, and compile them."""
    lines = lines + [f"    f{i} = {force}" for i, force in enumerate(forces)]
    for i in range(6):
        lines.append(f"    a{i} = {linear_form(total_mass_inverse[i], [f'f{j}' for j in range(6)])}")
    lines.append("    return [xd, yd, zd, phid, thetad, psid, a0, a1, a2, a3, a4, a5]")
    return _compile("\n".join(lines) + "\n", "state_derivative")


_OUTPUTS = ("xd", "yd", "zd", "phid", "thetad", "psid", "a0", "a1", "a2", "a3", "a4", "a5")


def _derivative_lines(model: WrenchModel, total_mass_inverse: np.ndarray, tau: Sequence[str],
                      out: Sequence[str] = _OUTPUTS) -> list[str]:
    """Lines computing xdot (names ``out``) of eq. 1-2 from phi, theta, psi, u..r and the wrench
    names ``tau`` (shared by the state derivative and the fused RK4 step, so both run one model)."""
    coriolis, damping = _wrench_lines(model)
    lines = [
        "    sphi = sin(phi); cphi = cos(phi)",
        "    sth = sin(theta); cth = cos(theta)",
        "    spsi = sin(psi); cpsi = cos(psi)",
        "    # eq. 1: eta' = J(eta) nu with R_b^n = Rz Ry Rx and T_Theta",
        "    sth_sphi = sth*sphi; sth_cphi = sth*cphi",
        f"    {out[0]} = cpsi*cth*u + (cpsi*sth_sphi - spsi*cphi)*v + (spsi*sphi + cpsi*sth_cphi)*w",
        f"    {out[1]} = spsi*cth*u + (spsi*sth_sphi + cpsi*cphi)*v + (spsi*sth_cphi - cpsi*sphi)*w",
        f"    {out[2]} = -sth*u + cth*sphi*v + cth*cphi*w",
        "    qr = sphi*q + cphi*r",
        f"    {out[3]} = p + qr*sth/cth",
        f"    {out[4]} = cphi*q - sphi*r",
        f"    {out[5]} = qr/cth",
    ]
    # the same values in fewer operations: |x| once per variable, no "- 0.0" (x - 0.0 is x for every float)
    used = [n for n in _NU if any(f"abs({n})" in line for line in damping)]
    lines += coriolis + [f"    a{n} = abs({n})" for n in used]
    zero = set()
    for line in damping:
        name, value = line.split(" = ")
        if value == "0.0":
            zero.add(name.strip())
        else:
            for n in used:
                value = value.replace(f"abs({n})", f"a{n}")
            lines.append(f"{name} = {value}")
    lines.append("    # eq. 2: M nu' = tau - C nu - D nu - g")
    for i in range(6):
        lines.append(f"    f{i} = {' - '.join([tau[i]] + [t for t in (f'c{i}', f'd{i}', f'g{i}') if t not in zero])}")
    for i in range(6):
        lines.append(f"    {out[6 + i]} = {linear_form(total_mass_inverse[i], [f'f{j}' for j in range(6)])}")
    return lines


def build_state_derivative(
    total_mass: np.ndarray,
    total_mass_inverse: np.ndarray,
    linear_damping: np.ndarray,
    quadratic_damping: dict[str, float],
    weight: float,
    buoyancy: float,
    r_g: Sequence[float],
    r_b: Sequence[float],
) -> StateDerivative:
    """Generate xdot = [J(eta) nu; M^-1 (tau - C(nu) nu - D(nu) nu - g(eta))] (eq. 1-2, MODEL.md 1).

    C(nu) nu uses the Kirchhoff form of the skew-symmetric C_RB + C_A: with h = M nu,
    C nu = [nu2 x h1; nu1 x h1 + nu2 x h2], which equals C_RB(nu) nu + C_A(nu) nu of MODEL.md
    because both are linear in the mass matrix. ``quadratic_damping`` holds the eq. 7 derivatives
    (X_uu, Y_vv, Z_ww, K_pp, M_ww, M_qq, N_vv, N_rr).
    """
    model = WrenchModel(total_mass, linear_damping, quadratic_damping, weight, buoyancy, r_g, r_b)
    lines = [
        "def state_derivative(s, tau, att):",
        "    x, y, z, phi, theta, psi, u, v, w, p, q, r = s",
        "    if att is not None:",
        "        phi, theta, psi = att",
    ]
    lines += _derivative_lines(model, total_mass_inverse, [f"tau[{i}]" for i in range(6)])
    lines.append("    return [xd, yd, zd, phid, thetad, psid, a0, a1, a2, a3, a4, a5]")
    return _compile("\n".join(lines) + "\n", "state_derivative")


def build_relative_state_derivative(model: WrenchModel, rigid_body_mass: np.ndarray, added_mass: np.ndarray,
                                    total_mass_inverse: np.ndarray) -> StateDerivative:
    """Generate xdot of eq. 1-2 in an ocean current, with tau = [tau (6), v_c^n (3)]: the current's
    NED velocity held over the step as the ninth input (Fossen 2021, Handbook of Marine Craft
    Hydrodynamics and Motion Control, 2nd ed., Section 10.3, the relative equations of motion):

        M_RB nu' + C_RB(nu) nu + M_A nu_r' + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau,

    nu_r = nu - nu_c, nu_c = [R^T v_c^n; 0] (an irrotational current), and for v_c^n constant over the
    step nu_c' = [v_c^b x omega; 0], so (M_RB + M_A) nu' = tau - C_RB(nu) nu - C_A(nu_r) nu_r
    - D(nu_r) nu_r - g + M_A nu_c', with ``added_mass`` the positive M_A (model.total_mass = M_RB + M_A).
    The kinematics eta' = J(eta) nu stay absolute."""
    added = np.asarray(added_mass)
    lines = ["def state_derivative(s, tau, att):"] + _KINEMATICS_LINES + [
        "    # current: v_c^b = R^T v_c^n (tau[6:9]), nu_r = nu - [v_c^b; 0]",
        "    cn = tau[6]; ce = tau[7]; cd = tau[8]",
        "    uc = cpsi*cth*cn + spsi*cth*ce - sth*cd",
        "    vc = (cpsi*sth_sphi - spsi*cphi)*cn + (spsi*sth_sphi + cpsi*cphi)*ce + cth*sphi*cd",
        "    wc = (spsi*sphi + cpsi*sth_cphi)*cn + (spsi*sth_cphi - cpsi*sphi)*ce + cth*cphi*cd",
        "    ur = u - uc; vr = v - vc; wr = w - wc",
        "    # C_RB(nu) nu (momentum h = M_RB nu) and C_A(nu_r) nu_r (k = M_A nu_r), Kirchhoff form",
    ]
    lines += _coriolis_lines(rigid_body_mass, _NU[:3]) + _coriolis_lines(added, ("ur", "vr", "wr"), "k", "ca")
    lines += ["    # D(nu_r) nu_r and g(eta)"] + _damping_restoring_lines(model, ("ur", "vr", "wr", "p", "q", "r"))
    lines += ["    # M_A nu_c' with nu_c' = [v_c^b x omega; 0]",
              "    ucd = vc*r - wc*q; vcd = wc*p - uc*r; wcd = uc*q - vc*p"]
    forces = [f"tau[{i}] - c{i} - ca{i} - d{i} - g{i} + ({linear_form(added[i][:3], ('ucd', 'vcd', 'wcd'))})"
              for i in range(6)]
    return _finish_state_derivative(lines, forces, total_mass_inverse)


def build_rk4_step(model: WrenchModel, total_mass_inverse: np.ndarray, matrix: np.ndarray | None = None,
                   limits: Sequence[float] | None = None) -> Callable[..., list]:
    """Generate (s, tau, dt, att) -> auv_sim.integrators.rk4_step(state_derivative, s, tau, dt, att)
    as one straight-line function: the four stages with the derivative inlined, the same operations
    in the same order, so the result is bit for bit that of rk4_step (tests/sim checks it). Measured
    on the paper AUV: 7.4 us a step against 10.6 us for four derivative calls and the stage lists.
    With an allocation ``matrix`` and ``limits`` it is (s, f, ext, dt, att): tau = T clip(f) (+ ext
    when not None) first, as build_thrust_wrench and Plant add them (one call less a step)."""
    state = [f"s{i}" for i in range(12)]
    if matrix is None:
        lines = ["def rk4_step(s, tau, dt, att):", "    tau0, tau1, tau2, tau3, tau4, tau5 = tau"]
    else:
        clip, rows = _thrust_lines(matrix, limits)
        lines = ["def rk4_step(s, f, ext, dt, att):"] + clip + [f"    tau{i} = {row}" for i, row in enumerate(rows)]
        lines += ["    if ext is not None:"] + [f"        tau{i} = tau{i} + ext[{i}]" for i in range(6)]
    lines += [f"    {', '.join(state)} = s", "    hdt = 0.5 * dt", "    sixth = dt / 6.0"]
    inputs = state
    for stage in range(1, 5):
        lines.append(f"    # stage {stage}")
        lines.append(f"    phi, theta, psi, u, v, w, p, q, r = {', '.join(inputs[3:])}")
        lines += ["    if att is not None:", "        phi, theta, psi = att"]
        out = [f"k{stage}_{i}" for i in range(12)]
        lines += _derivative_lines(model, total_mass_inverse, [f"tau{i}" for i in range(6)], out)
        step = "dt" if stage == 3 else "hdt"
        inputs = [f"(s{i} + {step}*k{stage}_{i})" for i in range(12)]
    lines.append("    return [" + ", ".join(f"s{i} + sixth*(k1_{i} + 2.0*(k2_{i} + k3_{i}) + k4_{i})"
                                          for i in range(12)) + "]")
    return _compile("\n".join(lines) + "\n", "rk4_step")


def build_model_wrench(model: WrenchModel) -> ModelWrench:
    """Generate (phi, theta, nu, nu_dot) -> M nu_dot + C(nu) nu + D(nu) nu + g(phi, theta) (eq. 2):
    the wrench the vehicle needs to move with nu, nu_dot (the tracking laws' feed-forward)."""
    coriolis, damping = _wrench_lines(model)
    total_mass = model.total_mass
    lines = [
        "def model_wrench(phi, theta, nu, nu_dot):",
        "    u, v, w, p, q, r = nu",
        "    sphi = sin(phi); cphi = cos(phi)",
        "    sth = sin(theta); cth = cos(theta)",
    ]
    lines += coriolis + damping
    for i in range(6):
        inertia = linear_form(total_mass[i], [f"nu_dot[{j}]" for j in range(6)])
        lines.append(f"    m{i} = {inertia}")
    lines.append("    return [" + ", ".join(f"m{i} + c{i} + d{i} + g{i}" for i in range(6)) + "]")
    return _compile("\n".join(lines) + "\n", "model_wrench")


def build_thrust_wrench(matrix: np.ndarray, limits: Sequence[float]) -> ThrustWrench:
    """Generate tau = T clip(f, -limits, limits) for a 6 x n allocation matrix (MODEL.md section 2)."""
    clip, rows = _thrust_lines(matrix, limits)
    return _compile("\n".join(["def thrust_wrench(f):"] + clip + ["    return [" + ", ".join(rows) + "]"]) + "\n",
                    "thrust_wrench")


def _thrust_lines(matrix: np.ndarray, limits: Sequence[float]) -> tuple[list[str], list[str]]:
    """(lines clipping f[j] into t_j, the six expressions of T t) for a 6 x n allocation matrix."""
    lines = []
    for j in range(matrix.shape[1]):
        lim = float(limits[j])
        lines.append(f"    t{j} = f[{j}]")
        lines.append(f"    t{j} = {lim!r} if t{j} > {lim!r} else ({-lim!r} if t{j} < {-lim!r} else t{j})")
    return lines, [linear_form(matrix[i], [f"t{j}" for j in range(matrix.shape[1])]) for i in range(6)]
