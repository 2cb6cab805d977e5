"""NED/FRD state <-> the numbers of an Odometry or WrenchStamped written in NED/FRD or ENU/FLU.

The suite computes in NED/FRD (MODEL.md); on the wire a node may use either convention
(``frame_convention`` parameter, REP-103/105: ENU/FLU is the ROS default, NED/FRD frames carry the
``_ned`` / ``_frd`` suffixes). These are the formulas of auv_msgs_py.conversions (state_to_odometry,
odometry_to_state, wrench_to_wrench_stamped, wrench_stamped_to_wrench) in the same operation order,
on plain floats for the raw CDR fast paths (cdr_codecs), so a raw message equals the one the
conversion function builds value for value. Positions and twists change convention exactly (a
swap and sign flips); the quaternion map q -> Q_ENU_NED q Q_FRD_FLU costs a few ulps. Pure.
"""
from __future__ import annotations

from typing import Sequence

from ..frames import euler_to_quat_tuple, quat_ned_frd_to_enu_flu_tuple, quat_to_euler_tuple

CONVENTIONS: tuple[str, str] = ("NED", "ENU")


def odometry_numbers(state: Sequence[float], convention: str) -> tuple[float, ...]:
    """(px, py, pz, qx, qy, qz, qw, vx, vy, vz, wx, wy, wz) on the wire for a NED/FRD state [eta; nu]."""
    x, y, z, phi, theta, psi, u, v, w, p, q, r = state
    qw, qx, qy, qz = euler_to_quat_tuple(phi, theta, psi)
    if convention == "ENU":
        qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)
        return (y, x, -z, qx, qy, qz, qw, u, -v, -w, p, -q, -r)
    return (x, y, z, qx, qy, qz, qw, u, v, w, p, q, r)


def state_from_odometry_values(values: Sequence[float], convention: str) -> list[float]:
    """NED/FRD [eta; nu] (12, angles wrapped) of the 13 decoded values (position, quaternion w x y z, twist)."""
    px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = values
    if convention == "ENU":
        qw, qx, qy, qz = quat_ned_frd_to_enu_flu_tuple(qw, qx, qy, qz)  # the map is its own inverse
        phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
        return [py, px, -pz, phi, theta, psi, vx, -vy, -vz, wx, -wy, -wz]
    phi, theta, psi = quat_to_euler_tuple(qw, qx, qy, qz)
    return [px, py, pz, phi, theta, psi, vx, vy, vz, wx, wy, wz]


def wrench_numbers(tau: Sequence[float], convention: str) -> list[float]:
    """[Fx, Fy, Fz, Mx, My, Mz] on the wire of a body wrench in FRD (FLU: y and z components negated)."""
    fx, fy, fz, mx, my, mz = tau
    if convention == "ENU":
        return [fx, -fy, -fz, mx, -my, -mz]
    return [fx, fy, fz, mx, my, mz]


def wrench_from_numbers(values: Sequence[float], convention: str) -> list[float]:
    """FRD body wrench of the wire numbers (the same sign flips: the map is its own inverse)."""
    return wrench_numbers(values, convention)
