"""The 6-DOF Fossen AUV model of eq. 1-2 (MODEL.md sections 1, 2 and 5): matrices and state derivative.

Textbook methods (``coriolis_matrix``, ``damping_matrix``, ``restoring_forces``, ``kinematics_matrix``)
build the matrices as written in Fossen / MODEL.md; ``dynamics`` computes the same xdot with
generated straight-line scalar code (``fast_dynamics``) for simulation speed.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from auv_msgs_py.config_loading import share_file

from . import kinematics
from .fast_dynamics import ModelWrench, StateDerivative, WrenchModel, build_model_wrench, build_state_derivative
from .kinematics import skew
from .thruster_allocation import ThrusterAllocation
from .vehicle_params import VehicleParams

ArrayLike = Sequence[float] | np.ndarray

PAPER_AUV_CONFIG = "config/paper_auv.yaml"


def paper_auv_config_path() -> Path:
    """Path of config/paper_auv.yaml: the source tree next to this package, else the installed share/."""
    beside = Path(__file__).resolve().parent.parent / PAPER_AUV_CONFIG
    return beside if beside.exists() else share_file("auv_sim", PAPER_AUV_CONFIG)


def _read_only(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float)
    a.flags.writeable = False
    return a


def float_list(values: ArrayLike, length: int, name: str) -> list[float]:
    """``length`` numbers as a Python float list (the fast path of the scalar dynamics), else ValueError."""
    items = values.tolist() if isinstance(values, np.ndarray) else [float(v) for v in values]
    if len(items) != length:
        raise ValueError(f"{name} must have {length} elements, got {len(items)}")
    return items


def kirchhoff_coriolis(mass: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Skew-symmetric Coriolis matrix of a 6x6 mass matrix: [[0, -S(h1)], [-S(h1), -S(h2)]], h = mass nu."""
    h = mass @ nu
    c = np.zeros((6, 6))
    c[:3, 3:] = -skew(h[:3])
    c[3:, :3] = -skew(h[:3])
    c[3:, 3:] = -skew(h[3:])
    return c


class Vehicle:
    """A vehicle model: constant matrices of MODEL.md 1-2 and the state derivative of eq. 1-2."""

    def __init__(self, params: VehicleParams):
        self.params: VehicleParams = params
        #: W = m g and B (N)
        self.weight: float = params.weight
        self.buoyancy: float = params.buoyancy_force
        self.r_G: np.ndarray = _read_only(params.center_of_gravity)
        self.r_B: np.ndarray = _read_only(params.center_of_buoyancy)
        #: rigid-body mass matrix [[m I, -m S(r_G)], [m S(r_G), I_o]]
        self.M_RB: np.ndarray = _read_only(params.rigid_body_mass_matrix())
        #: matrix of added-mass derivatives (Xu' ...; MODEL.md sign convention, M = M_RB - M_A)
        self.M_A: np.ndarray = _read_only(params.added_mass.matrix())
        #: total inertia Mb = M_RB - M_A and its inverse
        self.M: np.ndarray = _read_only(self.M_RB - self.M_A)
        self.M_inv: np.ndarray = _read_only(np.linalg.inv(self.M))
        #: constant linear damping matrix D_L (zeros unless the vehicle file gives linear derivatives)
        self.D_linear: np.ndarray = _read_only(params.damping.linear.matrix())
        self.restoring_stiffness: np.ndarray = _read_only(self._restoring_stiffness())
        self.allocation: ThrusterAllocation = ThrusterAllocation(params.thrusters)
        #: the constants of eq. 2's wrench, as the generated functions fold them in
        self.wrench_model = model = WrenchModel(self.M, self.D_linear, dataclasses.asdict(params.damping.quadratic),
                                                self.weight, self.buoyancy, params.center_of_gravity,
                                                params.center_of_buoyancy)
        self._state_derivative: StateDerivative = build_state_derivative(
            model.total_mass, self.M_inv, *model[1:])
        #: generated (phi, theta, nu, nu_dot) -> M nu_dot + C(nu) nu + D(nu) nu + g(eta) (eq. 2), lists in and out
        self.model_wrench: ModelWrench = build_model_wrench(model)

    # ----------------------------------------------------------------------------- construction
    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str], section: str | None = "vehicle") -> Vehicle:
        """Load a vehicle file (schema: config/vehicle_template.yaml); ConfigError on a bad file."""
        return cls(VehicleParams.from_yaml(path, section=section))

    @classmethod
    def paper_auv(cls) -> Vehicle:
        """The paper's AUV (MODEL.md sections 1-2) from the package's config/paper_auv.yaml."""
        return cls.from_yaml(paper_auv_config_path())

    def __repr__(self) -> str:
        return f"Vehicle({self.params.name!r}, m={self.params.mass}, W={self.weight:.4g}, B={self.buoyancy:.4g})"

    # ----------------------------------------------------------------------------- textbook matrices
    def _restoring_stiffness(self) -> np.ndarray:
        """G of MODEL.md section 5 (design models): g(eta) ~ G eta for a level vehicle.

        Zeros except G44 = G55 = zG W - zB B, G64 = -(xG W - xB B), G65 = -(yG W - yB B) (1-based).
        As in MODEL.md it leaves out the (W - B) terms a non-neutral vehicle would add (G15, G24).
        """
        w, b = self.weight, self.buoyancy
        (xg, yg, zg), (xb, yb, zb) = self.r_G, self.r_B
        g = np.zeros((6, 6))
        g[3, 3] = g[4, 4] = zg * w - zb * b
        g[5, 3] = -(xg * w - xb * b)
        g[5, 4] = -(yg * w - yb * b)
        return g

    def rigid_body_coriolis_matrix(self, nu: ArrayLike) -> np.ndarray:
        """C_RB(nu), Fossen's skew-symmetric form for r_G: [[0, -S(h1)], [-S(h1), -S(h2)]], h = M_RB nu.

        Written out: h1 = m (nu1 + nu2 x r_G), h2 = I_o nu2 + m r_G x nu1.
        """
        return kirchhoff_coriolis(self.M_RB, np.asarray(nu, dtype=float))

    def added_mass_coriolis_matrix(self, nu: ArrayLike) -> np.ndarray:
        """C_A(nu) exactly as MODEL.md section 1 writes it, from a1..a3, b1..b3."""
        u, v, w, p, q, r = (float(c) for c in nu)
        am = self.params.added_mass
        a1 = am.X_udot * u
        a2 = am.Y_vdot * v + am.Y_rdot * r
        a3 = am.Z_wdot * w + am.Z_qdot * q
        b1 = am.K_pdot * p
        b2 = am.M_wdot * w + am.M_qdot * q
        b3 = am.N_vdot * v + am.N_rdot * r
        return np.array(
            [
                [0.0, 0.0, 0.0, 0.0, -a3, a2],
                [0.0, 0.0, 0.0, a3, 0.0, -a1],
                [0.0, 0.0, 0.0, -a2, a1, 0.0],
                [0.0, -a3, a2, 0.0, -b3, b2],
                [a3, 0.0, -a1, b3, 0.0, -b1],
                [-a2, a1, 0.0, -b2, b1, 0.0],
            ]
        )

    def coriolis_matrix(self, nu: ArrayLike) -> np.ndarray:
        """C(nu) = C_RB(nu) + C_A(nu) (MODEL.md section 1); skew-symmetric, so nu^T C nu = 0."""
        return self.rigid_body_coriolis_matrix(nu) + self.added_mass_coriolis_matrix(nu)

    def damping_matrix(self, nu: ArrayLike) -> np.ndarray:
        """D(nu) of eq. 7 (MODEL.md section 1) plus the constant linear part D_L."""
        u, v, w, p, q, r = (abs(float(c)) for c in nu)
        qd = self.params.damping.quadratic
        d = np.array(self.D_linear)
        d[0, 0] += -qd.X_uu * u
        d[1, 1] += -qd.Y_vv * v
        d[2, 2] += -qd.Z_ww * w
        d[3, 3] += -qd.K_pp * p
        d[4, 2] += -qd.M_ww * w
        d[4, 4] += -qd.M_qq * q
        d[5, 1] += -qd.N_vv * v
        d[5, 5] += -qd.N_rr * r
        return d

    def restoring_forces(self, eta: ArrayLike) -> np.ndarray:
        """g(eta) = -[f_G + f_B; r_G x f_G + r_B x f_B] with f_G = R^T [0,0,W], f_B = -R^T [0,0,B].

        The general (W != B) form of eq. 5 as in Fossen; for W = B it reduces to MODEL.md section 1's
        [0, 0, 0, (zG W - zB B) c(theta) s(phi), (zG W - zB B) s(theta), 0] when xG = xB, yG = yB.
        """
        rot = kinematics.rotation_zyx(float(eta[3]), float(eta[4]), float(eta[5]))
        f_g = rot.T @ np.array([0.0, 0.0, self.weight])
        f_b = -rot.T @ np.array([0.0, 0.0, self.buoyancy])
        return -np.concatenate([f_g + f_b, np.cross(self.r_G, f_g) + np.cross(self.r_B, f_b)])

    def kinematics_matrix(self, eta: ArrayLike) -> np.ndarray:
        """J(eta) of eq. 1."""
        return kinematics.kinematics_matrix(eta)

    # ----------------------------------------------------------------------------- state derivative
    def dynamics(
        self,
        x: ArrayLike,
        tau: ArrayLike,
        attitude_for_model: Optional[ArrayLike] = None,
    ) -> np.ndarray:
        """xdot (12,) of eq. 1-2: [J(eta) nu; M^-1 (tau - C(nu) nu - D(nu) nu - g(eta))].

        ``tau`` is the total generalised force on the body (thrusters plus external, body frame).
        ``attitude_for_model``: optional (phi, theta, psi) used in J(eta) and g(eta) instead of the
        state's own angles (the authors' noise variant, MODEL.md section 4).
        """
        s = float_list(x, 12, "x")
        t = float_list(tau, 6, "tau")
        att = None if attitude_for_model is None else float_list(attitude_for_model, 3, "attitude_for_model")
        return np.array(self._state_derivative(s, t, att))
