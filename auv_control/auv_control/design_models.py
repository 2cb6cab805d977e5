"""Linear T-S design models A_i, B at the four yaw operating points (MODEL.md section 5, eq. 17-18).

A_i = [[0, J(psi_i)], [-Mb^-1 G, 0]], B = [[0], [Mb^-1]], J(psi) = blockdiag(Rz(psi), I3); no
damping in the design model. G is the 6x6 restoring stiffness of MODEL.md section 5.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from auv_control.memberships import OPERATING_YAWS


def yaw_rotation(psi: float) -> np.ndarray:
    """Rz(psi) (3x3), body-to-NED rotation about the down axis."""
    c, s = math.cos(psi), math.sin(psi)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def yaw_kinematics(psi: float) -> np.ndarray:
    """J(psi) = blockdiag(Rz(psi), I3) (6x6): eq. 9-10 with phi = theta = 0."""
    J = np.eye(6)
    J[:3, :3] = yaw_rotation(psi)
    return J


def restoring_stiffness(W: float, B: float, r_g: Sequence[float], r_b: Sequence[float]) -> np.ndarray:
    """G (6x6) of MODEL.md section 5: G44 = G55 = zG W - zB B, G64 = -(xG W - xB B), G65 = -(yG W - yB B)."""
    xg, yg, zg = r_g
    xb, yb, zb = r_b
    G = np.zeros((6, 6))
    G[3, 3] = G[4, 4] = zg * W - zb * B
    G[5, 3] = -(xg * W - xb * B)
    G[5, 4] = -(yg * W - yb * B)
    return G


@dataclass(frozen=True)
class DesignModels:
    """The four vertex models: ``A[i]`` (12x12) at yaw ``psi[i]``, common ``B`` (12x6)."""

    A: np.ndarray  # (4, 12, 12)
    B: np.ndarray  # (12, 6)
    G: np.ndarray  # (6, 6)
    M: np.ndarray  # (6, 6) total inertia Mb
    M_inv: np.ndarray  # (6, 6)
    psi: tuple[float, ...]

    @property
    def n_rules(self) -> int:
        return len(self.psi)

    def state_matrix(self, psi: float) -> np.ndarray:
        """A(psi) for an arbitrary yaw (the same construction as the vertices)."""
        return state_matrix(psi, self.M_inv, self.G)

    def vehicle_parallel_transform(self, psi: float) -> np.ndarray:
        """T(psi) = blockdiag(J(psi), I6): A(psi) = T A(0) T^-1 and T^-1 B = B (section III, VP coordinates)."""
        T = np.eye(12)
        T[:6, :6] = yaw_kinematics(psi)
        return T


def state_matrix(psi: float, M_inv: np.ndarray, G: np.ndarray) -> np.ndarray:
    """A(psi) = [[0, J(psi)], [-Mb^-1 G, 0]] (12x12)."""
    A = np.zeros((12, 12))
    A[:6, 6:] = yaw_kinematics(psi)
    A[6:, :6] = -M_inv @ G
    return A


def input_matrix(M_inv: np.ndarray) -> np.ndarray:
    """B = [[0], [Mb^-1]] (12x6)."""
    B = np.zeros((12, 6))
    B[6:, :] = M_inv
    return B


def design_models_from_matrices(M: np.ndarray, G: np.ndarray,
                                psi: Sequence[float] = OPERATING_YAWS) -> DesignModels:
    """Vertex models from the total inertia Mb (6x6) and restoring stiffness G (6x6)."""
    M = np.asarray(M, dtype=float)
    G = np.asarray(G, dtype=float)
    if M.shape != (6, 6) or G.shape != (6, 6):
        raise ValueError(f"M and G must be 6x6, got {M.shape} and {G.shape}")
    M_inv = np.linalg.inv(M)
    A = np.stack([state_matrix(p, M_inv, G) for p in psi])
    return DesignModels(A=A, B=input_matrix(M_inv), G=G.copy(), M=M.copy(), M_inv=M_inv, psi=tuple(psi))


def design_models(vehicle: Any, psi: Sequence[float] = OPERATING_YAWS) -> DesignModels:
    """Vertex models of an ``auv_sim`` vehicle (uses ``vehicle.M`` and ``vehicle.restoring_stiffness``)."""
    return design_models_from_matrices(np.asarray(vehicle.M), np.asarray(vehicle.restoring_stiffness), psi)
