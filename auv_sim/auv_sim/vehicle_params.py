"""Typed, range-checked vehicle parameters (MODEL.md sections 1-2) loaded from YAML.

Every field is a frozen dataclass attribute; ``__post_init__`` checks ranges with ``require`` so a
wrong vehicle file fails at load time with a ConfigError naming the dotted field at fault.
"""
from __future__ import annotations

import dataclasses
import math
import os
from dataclasses import dataclass, field

import numpy as np

from auv_msgs_py.config_loading import float_tuple, load_dataclass, require

from .kinematics import skew

Vector3 = tuple[float, float, float]

_UNIT_NORM_TOLERANCE = 1e-9


def as_vector3(value: object, name: str) -> Vector3:
    """Three finite numbers as a float tuple (so params built in Python are also frozen)."""
    return float_tuple(value, 3, name)  # type: ignore[return-value]


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class InertiaParams:
    """Rigid-body inertia tensor about the body origin CO, kg m^2 (MODEL.md section 1).

    I_o = [[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]] is the lower-right block of M_RB.
    """

    Ixx: float
    Iyy: float
    Izz: float
    Ixy: float = 0.0
    Ixz: float = 0.0
    Iyz: float = 0.0

    def __post_init__(self) -> None:
        for name in ("Ixx", "Iyy", "Izz"):
            require(getattr(self, name) > 0.0, name, f"must be > 0, got {getattr(self, name)}")
        require(
            bool(np.all(np.linalg.eigvalsh(self.tensor()) > 0.0)),
            "Ixy",
            "products of inertia make the inertia tensor not positive definite",
        )

    def tensor(self) -> np.ndarray:
        """The 3x3 inertia tensor I_o."""
        return np.array(
            [
                [self.Ixx, -self.Ixy, -self.Ixz],
                [-self.Ixy, self.Iyy, -self.Iyz],
                [-self.Ixz, -self.Iyz, self.Izz],
            ]
        )


@dataclass(frozen=True)
class AddedMassParams:
    """Added-mass derivatives (X_udot = dX/du', ...; negative for a physical hull), MODEL.md section 1.

    They fill the matrix of derivatives M_A (row 1: X_udot; row 2: Y_vdot, Y_rdot; row 3: Z_wdot,
    Z_qdot; row 4: K_pdot; row 5: M_wdot, M_qdot; row 6: N_vdot, N_rdot) and M = M_RB - M_A.
    """

    X_udot: float
    Y_vdot: float
    Y_rdot: float
    Z_wdot: float
    Z_qdot: float
    K_pdot: float
    M_wdot: float
    M_qdot: float
    N_vdot: float
    N_rdot: float

    def __post_init__(self) -> None:
        for name in ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot"):
            value = getattr(self, name)
            require(value <= 0.0, name, f"diagonal added-mass derivative must be <= 0, got {value}")

    def matrix(self) -> np.ndarray:
        """The 6x6 matrix of derivatives M_A (MODEL.md section 1 layout, zeros elsewhere)."""
        m = np.zeros((6, 6))
        m[0, 0] = self.X_udot
        m[1, 1], m[1, 5] = self.Y_vdot, self.Y_rdot
        m[2, 2], m[2, 4] = self.Z_wdot, self.Z_qdot
        m[3, 3] = self.K_pdot
        m[4, 2], m[4, 4] = self.M_wdot, self.M_qdot
        m[5, 1], m[5, 5] = self.N_vdot, self.N_rdot
        return m


@dataclass(frozen=True)
class QuadraticDampingParams:
    """Quadratic damping derivatives (X_uu = dX/d(|u|u), ...), eq. 7 / MODEL.md section 1.

    D_quadratic(nu): D11 = -X_uu|u|, D22 = -Y_vv|v|, D33 = -Z_ww|w|, D44 = -K_pp|p|, D53 = -M_ww|w|,
    D55 = -M_qq|q|, D62 = -N_vv|v|, D66 = -N_rr|r|. Diagonal ones must be <= 0 (dissipative).
    """

    X_uu: float
    Y_vv: float
    Z_ww: float
    K_pp: float
    M_ww: float
    M_qq: float
    N_vv: float
    N_rr: float

    def __post_init__(self) -> None:
        for name in ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr"):
            value = getattr(self, name)
            require(value <= 0.0, name, f"diagonal damping derivative must be <= 0, got {value}")


@dataclass(frozen=True)
class LinearDampingParams:
    """Linear damping derivatives (X_u = dX/du, ...), same layout as the quadratic ones; default 0."""

    X_u: float = 0.0
    Y_v: float = 0.0
    Z_w: float = 0.0
    K_p: float = 0.0
    M_w: float = 0.0
    M_q: float = 0.0
    N_v: float = 0.0
    N_r: float = 0.0

    def __post_init__(self) -> None:
        for name in ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r"):
            value = getattr(self, name)
            require(value <= 0.0, name, f"diagonal damping derivative must be <= 0, got {value}")

    def matrix(self) -> np.ndarray:
        """The constant 6x6 linear damping matrix D_L (positive entries for damping derivatives < 0)."""
        d = np.zeros((6, 6))
        d[0, 0] = -self.X_u
        d[1, 1] = -self.Y_v
        d[2, 2] = -self.Z_w
        d[3, 3] = -self.K_p
        d[4, 2], d[4, 4] = -self.M_w, -self.M_q
        d[5, 1], d[5, 5] = -self.N_v, -self.N_r
        return d


@dataclass(frozen=True)
class DampingParams:
    """Hydrodynamic damping: quadratic derivatives (required) plus optional linear ones."""

    quadratic: QuadraticDampingParams
    linear: LinearDampingParams = field(default_factory=LinearDampingParams)


@dataclass(frozen=True)
class ThrusterParams:
    """One fixed thruster: its body-frame position r (m), unit force direction d and force limit (N).

    Its allocation column is tau_i = [d; r x d] (MODEL.md section 2); the force saturates at |f| <= limit.
    """

    name: str
    position: Vector3
    direction: Vector3
    limit: float

    def __post_init__(self) -> None:
        require(bool(self.name.strip()), "name", "must be a non-empty string")
        _set(self, "position", as_vector3(self.position, "position"))
        direction = as_vector3(self.direction, "direction")
        norm = math.sqrt(sum(c * c for c in direction))
        require(
            abs(norm - 1.0) <= _UNIT_NORM_TOLERANCE,
            "direction",
            f"must be a unit vector, got norm {norm!r}",
        )
        _set(self, "direction", direction)
        require(self.limit > 0.0, "limit", f"must be > 0, got {self.limit}")

    def column(self) -> np.ndarray:
        """The thruster's allocation column [d; r x d] (6,)."""
        d = np.array(self.direction)
        return np.concatenate([d, np.cross(np.array(self.position), d)])


@dataclass(frozen=True)
class VehicleParams:
    """All numbers of a 6-DOF Fossen vehicle (MODEL.md sections 1-2).

    Weight W = mass * gravity. Buoyancy B is ``buoyancy`` (N) if given, else water_density * gravity *
    ``displaced_volume`` if that is given, else B = W (neutrally buoyant). Positions are in the FRD
    body frame relative to the body origin CO (the point whose motion the state describes).
    """

    name: str
    mass: float
    gravity: float
    water_density: float
    inertia: InertiaParams
    center_of_gravity: Vector3
    center_of_buoyancy: Vector3
    added_mass: AddedMassParams
    damping: DampingParams
    thrusters: tuple[ThrusterParams, ...]
    buoyancy: float | None = None
    displaced_volume: float | None = None

    def __post_init__(self) -> None:
        require(bool(self.name.strip()), "name", "must be a non-empty string")
        require(self.mass > 0.0, "mass", f"must be > 0, got {self.mass}")
        require(self.gravity > 0.0, "gravity", f"must be > 0, got {self.gravity}")
        require(self.water_density > 0.0, "water_density", f"must be > 0, got {self.water_density}")
        _set(self, "center_of_gravity", as_vector3(self.center_of_gravity, "center_of_gravity"))
        _set(self, "center_of_buoyancy", as_vector3(self.center_of_buoyancy, "center_of_buoyancy"))
        if self.buoyancy is not None:
            require(self.buoyancy >= 0.0, "buoyancy", f"must be >= 0, got {self.buoyancy}")
            require(
                self.displaced_volume is None,
                "displaced_volume",
                "give either buoyancy or displaced_volume, not both",
            )
        if self.displaced_volume is not None:
            require(
                self.displaced_volume > 0.0,
                "displaced_volume",
                f"must be > 0, got {self.displaced_volume}",
            )
        _set(self, "thrusters", tuple(self.thrusters))
        require(len(self.thrusters) > 0, "thrusters", "at least one thruster is required")
        names = [t.name for t in self.thrusters]
        duplicates = sorted({n for n in names if names.count(n) > 1})
        require(not duplicates, "thrusters", f"duplicate thruster names {duplicates}")
        total = self.rigid_body_mass_matrix() - self.added_mass.matrix()
        require(
            bool(np.all(np.linalg.eigvalsh(0.5 * (total + total.T)) > 0.0)),
            "added_mass",
            "total inertia M = M_RB - M_A is not positive definite",
        )

    @property
    def weight(self) -> float:
        """W = m g (N)."""
        return self.mass * self.gravity

    @property
    def buoyancy_force(self) -> float:
        """B (N): explicit ``buoyancy``, else rho g V, else W (neutral buoyancy)."""
        if self.buoyancy is not None:
            return self.buoyancy
        if self.displaced_volume is not None:
            return self.water_density * self.gravity * self.displaced_volume
        return self.weight

    def rigid_body_mass_matrix(self) -> np.ndarray:
        """M_RB = [[m I3, -m S(r_G)], [m S(r_G), I_o]] (Fossen, inertia about CO)."""
        m = self.mass
        s = skew(np.array(self.center_of_gravity))
        return np.block([[m * np.eye(3), -m * s], [m * s, self.inertia.tensor()]])

    @classmethod
    def from_yaml(cls, path: str | os.PathLike[str], section: str | None = "vehicle") -> VehicleParams:
        """Load and validate a vehicle file (by default its top-level ``vehicle:`` section)."""
        return load_dataclass(cls, path, section=section)

    def replace(self, **changes: object) -> VehicleParams:
        """A copy with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)  # type: ignore[arg-type]
