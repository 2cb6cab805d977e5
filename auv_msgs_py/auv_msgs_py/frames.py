"""NED/FRD <-> ENU/FLU frame conversions (REP-103) and frame-id conventions (REP-105), pure numpy.

The suite computes in NED (world) / FRD (body) with ZYX Euler angles (MODEL.md, conventions);
ROS tools expect ENU / FLU. This module is the one place where the two meet.

Conventions fixed here (every function below follows them):

* Quaternions are numpy arrays in **(w, x, y, z)** order (scalar first), Hamilton product,
  active rotation: ``q_a_b`` maps body-``b`` coordinates to ``a`` coordinates,
  ``v_a = R(q_a_b) v_b``. (geometry_msgs/Quaternion stores x, y, z, w; conversions.py reorders.)
* Euler angles are ZYX (yaw-pitch-roll): ``R = Rz(psi) Ry(theta) Rx(phi)``, given as
  ``[phi, theta, psi]``; angles returned by this module are wrapped into (-pi, pi] and theta is
  in [-pi/2, pi/2].
* World positions / world vectors: ``x_enu = y_ned, y_enu = x_ned, z_enu = -z_ned``
  (``R_ENU_NED``, a proper rotation by pi about (1, 1, 0)/sqrt(2), its own inverse).
* Body vectors: ``FLU = (x, -y, -z)`` of FRD (``R_FLU_FRD``, rotation by pi about x).
* Orientation: ``q_enu_flu = Q_ENU_NED * q_ned_frd * Q_FRD_FLU``. In Euler angles this is
  ``(phi, -theta, pi/2 - psi)``: heading north (psi_ned = 0) is ENU yaw pi/2, heading east
  (psi_ned = pi/2) is ENU yaw 0, nose-up is theta_ned > 0 and theta_enu < 0.
* Full state ``x = [eta; nu]`` (12,): eta = world position + Euler angles, nu = body linear and
  angular velocity. Body wrench ``tau = [X, Y, Z, K, M, N]`` (6,) transforms like nu.

Frame ids (REP-105 names, REP-103 suffixes): the NED world frame is ``odom_ned`` and the FRD body
frame ``base_link_frd``; their ENU/FLU counterparts are ``odom`` and ``base_link``. A frame id
whose last path segment ends in ``_ned`` or ``_frd`` belongs to the NED convention, anything else
to ENU (the ROS default). Functions accept leading-dimension batches (..., 3) / (..., 4) / (..., 6)
/ (..., 12) unless stated otherwise.
"""
from __future__ import annotations

import math
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike, NDArray

Convention = Literal["NED", "ENU"]
CONVENTIONS: tuple[Convention, ...] = ("NED", "ENU")

QUATERNION_ORDER: tuple[str, str, str, str] = ("w", "x", "y", "z")

#: Rotation matrix taking NED world coordinates to ENU (symmetric and involutive).
R_ENU_NED: NDArray[np.float64] = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
#: Rotation matrix taking FRD body coordinates to FLU (symmetric and involutive).
R_FLU_FRD: NDArray[np.float64] = np.diag([1.0, -1.0, -1.0])

_S = math.sqrt(0.5)
#: q_(ENU<-NED): rotation by pi about (1, 1, 0)/sqrt(2), (w, x, y, z).
Q_ENU_NED: NDArray[np.float64] = np.array([0.0, _S, _S, 0.0])
#: q_(FRD<-FLU) (= q_(FLU<-FRD) up to sign): rotation by pi about x, (w, x, y, z).
Q_FRD_FLU: NDArray[np.float64] = np.array([0.0, 1.0, 0.0, 0.0])

#: Below this value of cos(theta) quat_to_euler treats the attitude as gimbal-locked: the generic
#: formulas lose ~eps/cos(theta) of accuracy, the locked branch (phi := 0) costs ~cos(theta), and
#: both are ~1.5e-8 at sqrt(machine epsilon).
GIMBAL_LOCK_COS: float = math.sqrt(np.finfo(np.float64).eps)

WORLD_FRAME_BASE = "odom"
BODY_FRAME_BASE = "base_link"
NED_SUFFIXES: tuple[str, str] = ("_ned", "_frd")
#: Default frame ids of the suite.
WORLD_FRAME_NED = "odom_ned"
BODY_FRAME_FRD = "base_link_frd"
WORLD_FRAME_ENU = "odom"
BODY_FRAME_FLU = "base_link"


# --------------------------------------------------------------------------- angles
def wrap_angle(angle: ArrayLike) -> NDArray[np.float64] | float:
    """Wrap angle(s) into (-pi, pi] (float in, float out; arrays elementwise)."""
    a = np.asarray(angle, dtype=np.float64)
    w = np.remainder(a + np.pi, 2.0 * np.pi) - np.pi  # [-pi, pi)
    w = np.where(w <= -np.pi, w + 2.0 * np.pi, w)
    return float(w) if w.ndim == 0 else w


def unwrap_to(angle: ArrayLike, reference: ArrayLike) -> NDArray[np.float64] | float:
    """Return ``angle + 2 pi k`` closest to ``reference`` (undo the wrap a quaternion imposes)."""
    a = np.asarray(angle, dtype=np.float64)
    r = np.asarray(reference, dtype=np.float64)
    out = r + np.asarray(wrap_angle(a - r))
    return float(out) if out.ndim == 0 else out


def _vec(a: ArrayLike, n: int, what: str) -> NDArray[np.float64]:
    arr = np.asarray(a, dtype=np.float64)
    if arr.ndim == 0 or arr.shape[-1] != n:
        raise ValueError(f"{what}: expected shape (..., {n}), got {arr.shape}")
    return arr


# --------------------------------------------------------------------------- scalar fast paths
# Single messages are converted with these math-module versions (a numpy call on a (4,) array costs
# microseconds; the lockstep loop converts several messages per step). The batch versions below
# use the same formulas in the same order.
def euler_to_quat_tuple(phi: float, theta: float, psi: float) -> tuple[float, float, float, float]:
    """(w, x, y, z) of ZYX Euler angles, scalar version of euler_to_quat."""
    cf, sf = math.cos(0.5 * phi), math.sin(0.5 * phi)
    ct, st = math.cos(0.5 * theta), math.sin(0.5 * theta)
    cp, sp = math.cos(0.5 * psi), math.sin(0.5 * psi)
    return (
        cf * ct * cp + sf * st * sp,
        sf * ct * cp - cf * st * sp,
        cf * st * cp + sf * ct * sp,
        cf * ct * sp - sf * st * cp,
    )


def quat_to_euler_tuple(w: float, x: float, y: float, z: float) -> tuple[float, float, float]:
    """[phi, theta, psi] of a (w, x, y, z) quaternion, scalar version of quat_to_euler."""
    n2 = w * w + x * x + y * y + z * z
    if not (n2 > 0.0 and math.isfinite(n2)):
        raise ValueError("quaternion has zero or non-finite norm")
    if n2 != 1.0:
        n = math.sqrt(n2)
        w, x, y, z = w / n, x / n, y / n, z / n
    r31 = 2.0 * (x * z - w * y)
    r32 = 2.0 * (y * z + w * x)
    r33 = w * w - x * x - y * y + z * z
    cos_theta = math.hypot(r32, r33)
    theta = math.atan2(-r31, cos_theta)
    if cos_theta < GIMBAL_LOCK_COS:
        phi = 0.0
        psi = math.atan2(-2.0 * (x * y - w * z), w * w - x * x + y * y - z * z)
    else:
        phi = math.atan2(r32, r33)
        psi = math.atan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z)
    if phi <= -math.pi:
        phi = math.pi
    if psi <= -math.pi:
        psi = math.pi
    return phi, theta, psi


def quat_ned_frd_to_enu_flu_tuple(w: float, x: float, y: float, z: float) -> tuple[float, float, float, float]:
    """Closed form of Q_ENU_NED * q * Q_FRD_FLU; the same map takes ENU/FLU back to NED/FRD."""
    return (-_S * (w + z), -_S * (x + y), _S * (y - x), _S * (z - w))


# --------------------------------------------------------------------------- quaternions
def quat_multiply(a: ArrayLike, b: ArrayLike) -> NDArray[np.float64]:
    """Hamilton product a * b of (w, x, y, z) quaternions (the rotation b first, then a)."""
    qa = _vec(a, 4, "quat_multiply a")
    qb = _vec(b, 4, "quat_multiply b")
    aw, ax, ay, az = np.moveaxis(qa, -1, 0)
    bw, bx, by, bz = np.moveaxis(qb, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def quat_conjugate(q: ArrayLike) -> NDArray[np.float64]:
    """Conjugate (= inverse for unit quaternions) of a (w, x, y, z) quaternion."""
    arr = _vec(q, 4, "quaternion")
    return arr * np.array([1.0, -1.0, -1.0, -1.0])


def quat_normalize(q: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion along q; raises ValueError for a zero or non-finite norm."""
    arr = _vec(q, 4, "quaternion")
    n2 = arr[..., 0] ** 2 + arr[..., 1] ** 2 + arr[..., 2] ** 2 + arr[..., 3] ** 2
    if not np.all(np.isfinite(n2)) or np.any(n2 == 0.0):
        raise ValueError("quaternion has zero or non-finite norm")
    return arr / np.sqrt(n2)[..., None]


def quat_canonical(q: ArrayLike) -> NDArray[np.float64]:
    """The representative of +-q with w >= 0 (q and -q are the same rotation)."""
    arr = _vec(q, 4, "quaternion")
    return np.where(arr[..., :1] < 0.0, -arr, arr)


def quat_to_rotation_matrix(q: ArrayLike) -> NDArray[np.float64]:
    """Rotation matrix (..., 3, 3) of a (w, x, y, z) quaternion (normalised first)."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    r = np.stack(
        [
            w * w + x * x - y * y - z * z, 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), w * w - x * x + y * y - z * z, 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), w * w - x * x - y * y + z * z,
        ],
        axis=-1,
    )
    return r.reshape(r.shape[:-1] + (3, 3))


def euler_to_rotation_matrix(euler: ArrayLike) -> NDArray[np.float64]:
    """R = Rz(psi) Ry(theta) Rx(phi) for euler = [phi, theta, psi] (..., 3) -> (..., 3, 3)."""
    e = _vec(euler, 3, "euler")
    cf, sf = np.cos(e[..., 0]), np.sin(e[..., 0])
    ct, st = np.cos(e[..., 1]), np.sin(e[..., 1])
    cp, sp = np.cos(e[..., 2]), np.sin(e[..., 2])
    r = np.stack(
        [
            cp * ct, -sp * cf + cp * st * sf, sp * sf + cp * cf * st,
            sp * ct, cp * cf + sf * st * sp, -cp * sf + st * sp * cf,
            -st, ct * sf, ct * cf,
        ],
        axis=-1,
    )
    return r.reshape(r.shape[:-1] + (3, 3))


def euler_to_quat(euler: ArrayLike) -> NDArray[np.float64]:
    """Unit quaternion (w, x, y, z) of ZYX Euler angles [phi, theta, psi] (q = qz(psi) qy(theta) qx(phi))."""
    e = _vec(euler, 3, "euler")
    if e.ndim == 1:
        return np.array(euler_to_quat_tuple(float(e[0]), float(e[1]), float(e[2])))
    h = e * 0.5
    cf, sf = np.cos(h[..., 0]), np.sin(h[..., 0])
    ct, st = np.cos(h[..., 1]), np.sin(h[..., 1])
    cp, sp = np.cos(h[..., 2]), np.sin(h[..., 2])
    return np.stack(
        [
            cf * ct * cp + sf * st * sp,
            sf * ct * cp - cf * st * sp,
            cf * st * cp + sf * ct * sp,
            cf * ct * sp - sf * st * cp,
        ],
        axis=-1,
    )


def quat_to_euler(q: ArrayLike) -> NDArray[np.float64]:
    """ZYX Euler angles [phi, theta, psi] of a (w, x, y, z) quaternion (normalised first).

    theta = atan2(-R31, hypot(R32, R33)) is accurate everywhere (no asin). Near gimbal lock
    (cos(theta) < GIMBAL_LOCK_COS) roll and yaw are not separable: phi is set to 0 and psi taken
    from R12, R22, which reproduces the rotation to ~1e-8 instead of returning noise.
    Raises ValueError for a zero or non-finite quaternion.
    """
    arr = _vec(q, 4, "quaternion")
    if arr.ndim == 1:
        return np.array(quat_to_euler_tuple(float(arr[0]), float(arr[1]), float(arr[2]), float(arr[3])))
    w, x, y, z = np.moveaxis(quat_normalize(arr), -1, 0)
    r31 = 2.0 * (x * z - w * y)
    r32 = 2.0 * (y * z + w * x)
    r33 = w * w - x * x - y * y + z * z
    cos_theta = np.hypot(r32, r33)
    theta = np.arctan2(-r31, cos_theta)
    locked = cos_theta < GIMBAL_LOCK_COS
    phi = np.where(locked, 0.0, np.arctan2(r32, r33))
    psi = np.where(
        locked,
        np.arctan2(-2.0 * (x * y - w * z), w * w - x * x + y * y - z * z),
        np.arctan2(2.0 * (x * y + w * z), w * w + x * x - y * y - z * z),
    )
    phi = np.where(phi <= -np.pi, np.pi, phi)
    psi = np.where(psi <= -np.pi, np.pi, psi)
    return np.stack([phi, theta, psi], axis=-1)


# --------------------------------------------------------------------------- NED/FRD <-> ENU/FLU
def position_ned_to_enu(p: ArrayLike) -> NDArray[np.float64]:
    """World position or any world-frame vector: NED -> ENU, (x, y, z) -> (y, x, -z)."""
    v = _vec(p, 3, "world vector")
    return np.stack([v[..., 1], v[..., 0], -v[..., 2]], axis=-1)


def position_enu_to_ned(p: ArrayLike) -> NDArray[np.float64]:
    """World position or any world-frame vector: ENU -> NED (the same swap; R_ENU_NED is involutive)."""
    return position_ned_to_enu(p)


def body_frd_to_flu(v: ArrayLike) -> NDArray[np.float64]:
    """Body-frame 3-vector FRD -> FLU: (x, y, z) -> (x, -y, -z)."""
    a = _vec(v, 3, "body vector")
    return a * np.array([1.0, -1.0, -1.0])


def body_flu_to_frd(v: ArrayLike) -> NDArray[np.float64]:
    """Body-frame 3-vector FLU -> FRD (the same sign flip)."""
    return body_frd_to_flu(v)


def quat_ned_frd_to_enu_flu(q_ned_frd: ArrayLike) -> NDArray[np.float64]:
    """Orientation q_ned_frd -> q_enu_flu = Q_ENU_NED * q_ned_frd * Q_FRD_FLU (w, x, y, z).

    Both factors are rotations by pi, so Q^2 = -1 for each and the map is its own inverse
    (exactly +q comes back, not -q).
    """
    q = _vec(q_ned_frd, 4, "quaternion")
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([-_S * (w + z), -_S * (x + y), _S * (y - x), _S * (z - w)], axis=-1)


def quat_enu_flu_to_ned_frd(q_enu_flu: ArrayLike) -> NDArray[np.float64]:
    """Orientation q_enu_flu -> q_ned_frd = conj(Q_ENU_NED) * q_enu_flu * conj(Q_FRD_FLU) (the same map)."""
    return quat_ned_frd_to_enu_flu(q_enu_flu)


def euler_ned_frd_to_enu_flu(euler: ArrayLike) -> NDArray[np.float64]:
    """ZYX Euler angles of the FRD body in NED -> of the FLU body in ENU (via quaternions)."""
    return quat_to_euler(quat_ned_frd_to_enu_flu(euler_to_quat(euler)))


def euler_enu_flu_to_ned_frd(euler: ArrayLike) -> NDArray[np.float64]:
    """ZYX Euler angles of the FLU body in ENU -> of the FRD body in NED (via quaternions)."""
    return quat_to_euler(quat_enu_flu_to_ned_frd(euler_to_quat(euler)))


_FLIP6 = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


def twist_frd_to_flu(nu: ArrayLike) -> NDArray[np.float64]:
    """Body twist [u, v, w, p, q, r] FRD -> FLU: [u, -v, -w, p, -q, -r]."""
    return _vec(nu, 6, "twist") * _FLIP6


def twist_flu_to_frd(nu: ArrayLike) -> NDArray[np.float64]:
    """Body twist FLU -> FRD (the same sign flip)."""
    return twist_frd_to_flu(nu)


def wrench_frd_to_flu(tau: ArrayLike) -> NDArray[np.float64]:
    """Body wrench [X, Y, Z, K, M, N] FRD -> FLU: forces and torques like body vectors."""
    return _vec(tau, 6, "wrench") * _FLIP6


def wrench_flu_to_frd(tau: ArrayLike) -> NDArray[np.float64]:
    """Body wrench FLU -> FRD (the same sign flip)."""
    return wrench_frd_to_flu(tau)


def state_ned_to_enu(x: ArrayLike) -> NDArray[np.float64]:
    """Full state [eta; nu] (..., 12): NED/FRD -> ENU/FLU (position swap, orientation via quaternions, twist flip)."""
    s = _vec(x, 12, "state")
    return np.concatenate(
        [position_ned_to_enu(s[..., 0:3]), euler_ned_frd_to_enu_flu(s[..., 3:6]), twist_frd_to_flu(s[..., 6:12])],
        axis=-1,
    )


def state_enu_to_ned(x: ArrayLike) -> NDArray[np.float64]:
    """Full state [eta; nu] (..., 12): ENU/FLU -> NED/FRD."""
    s = _vec(x, 12, "state")
    return np.concatenate(
        [position_enu_to_ned(s[..., 0:3]), euler_enu_flu_to_ned_frd(s[..., 3:6]), twist_flu_to_frd(s[..., 6:12])],
        axis=-1,
    )


# --------------------------------------------------------------------------- frame ids
def check_convention(convention: str) -> Convention:
    """Return convention as 'NED' or 'ENU' (case-insensitive); ValueError otherwise."""
    c = str(convention).upper()
    if c not in CONVENTIONS:
        raise ValueError(f"convention must be 'NED' or 'ENU', got {convention!r}")
    return c  # type: ignore[return-value]


def _leaf(frame_id: str) -> str:
    return frame_id.strip().rstrip("/").rsplit("/", 1)[-1]


def frame_convention(frame_id: str) -> Convention:
    """'NED' if the frame id's last segment ends in '_ned' or '_frd' (REP-103 suffixes), else 'ENU'."""
    return "NED" if _leaf(frame_id).lower().endswith(NED_SUFFIXES) else "ENU"


def frame_base(frame_id: str) -> str:
    """The frame id without its REP-103 NED suffix: 'odom_ned' -> 'odom', 'base_link_frd' -> 'base_link'."""
    leaf = _leaf(frame_id)
    if leaf.lower().endswith(NED_SUFFIXES):
        return frame_id.strip().rstrip("/")[:-len(NED_SUFFIXES[0])]
    return frame_id


def world_frame_id(convention: str = "NED", base: str = WORLD_FRAME_BASE) -> str:
    """World frame id for a convention: 'odom_ned' (NED) or 'odom' (ENU) for the default base."""
    return f"{base}_ned" if check_convention(convention) == "NED" else base


def body_frame_id(convention: str = "NED", base: str = BODY_FRAME_BASE) -> str:
    """Body frame id for a convention: 'base_link_frd' (NED/FRD) or 'base_link' (ENU/FLU)."""
    return f"{base}_frd" if check_convention(convention) == "NED" else base
