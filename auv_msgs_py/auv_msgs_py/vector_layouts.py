"""Element orders and labels of the suite's vectors (state, wrench, thrusters, memberships), pure Python.

One definition so that the simulator, controllers, bag writer and evaluator agree on what index i
of a vector means (MODEL.md conventions and sections 2 and 5.3).
"""
from __future__ import annotations

from typing import Iterable

#: Thruster order of every thrust vector (MODEL.md section 2).
THRUSTER_NAMES: tuple[str, ...] = ("port", "stbd", "fore_h", "aft_h", "fore_v", "aft_v")
#: eta = world position (NED) and ZYX Euler angles.
ETA_LABELS: tuple[str, ...] = ("x", "y", "z", "phi", "theta", "psi")
#: nu = body (FRD) linear and angular velocity.
NU_LABELS: tuple[str, ...] = ("u", "v", "w", "p", "q", "r")
STATE_LABELS: tuple[str, ...] = ETA_LABELS + NU_LABELS
#: Body wrench components (SNAME notation): forces X, Y, Z and moments K, M, N.
WRENCH_LABELS: tuple[str, ...] = ("X", "Y", "Z", "K", "M", "N")
#: MRAFC membership degrees of the yaw operating points pi, pi/2, 0, -pi/2 (MODEL.md 5.3).
MEMBERSHIP_LABELS: tuple[str, ...] = ("mu_1", "mu_2", "mu_3", "mu_4")

#: Float64MultiArray layout label of a thrust vector is this prefix + comma-joined names.
THRUST_LAYOUT_PREFIX = "thrusters:"


def prefixed_labels(prefix: str, labels: Iterable[str]) -> tuple[str, ...]:
    """Labels with a common prefix, e.g. prefixed_labels('x_m.', STATE_LABELS) -> ('x_m.x', ...)."""
    return tuple(f"{prefix}{label}" for label in labels)


#: Labels of the MRAFC reference-model state x_m (same layout as the plant state, eq. 33).
REFERENCE_MODEL_LABELS: tuple[str, ...] = prefixed_labels("x_m.", STATE_LABELS)


def thrust_layout_label(names: Iterable[str] = THRUSTER_NAMES) -> str:
    """Self-describing MultiArrayDimension label: 'thrusters:port,stbd,fore_h,aft_h,fore_v,aft_v'."""
    names = tuple(names)
    for n in names:
        if not n or "," in n or ":" in n:
            raise ValueError(f"thruster name {n!r} must be non-empty without ',' or ':'")
    return THRUST_LAYOUT_PREFIX + ",".join(names)


def parse_thrust_layout_label(label: str) -> tuple[str, ...] | None:
    """Thruster names encoded in a layout label, or None if the label is not of that form."""
    if not label.startswith(THRUST_LAYOUT_PREFIX):
        return None
    body = label[len(THRUST_LAYOUT_PREFIX):]
    return tuple(body.split(",")) if body else ()
