"""Usability checks of one odometry-like input (measured or true odometry, reference) before the
controller may act on it: frame ids, finite numbers, plausible magnitudes, unit quaternion, stamp.

Why: a controller on a real vehicle must never use a message in the wrong frame or with garbage
numbers; the node rejects such a message (counted, reported on /diagnostics) and the watchdog
commands zero thrust until valid data returns (issue 6). Works on the 13 decoded numbers of a
nav_msgs/Odometry in wire order (position x y z, orientation w x y z, linear x y z, angular x y z),
as auv_msgs_py.ros_runtime.cdr_codecs.OdometrySample holds them, so the hot path builds no message.
Pure: no ROS.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

from auv_msgs_py.config_loading import ConfigError
from auv_msgs_py.frames import check_convention, frame_convention

#: Problem codes (InputProblem.code).
MALFORMED = "malformed"
FRAME = "frame"
NON_FINITE = "non_finite"
OUT_OF_RANGE = "out_of_range"
QUATERNION = "quaternion"
FUTURE = "future"
STALE = "stale"
MISSING = "missing"
OFF_GRID = "off_grid"
PROBLEM_CODES: tuple[str, ...] = (MALFORMED, FRAME, NON_FINITE, OUT_OF_RANGE, QUATERNION, FUTURE, STALE, MISSING,
                                  OFF_GRID)

#: Labels of the 13 wire values (for messages).
VALUE_LABELS: tuple[str, ...] = ("position.x", "position.y", "position.z", "orientation.w", "orientation.x",
                                 "orientation.y", "orientation.z", "linear.x", "linear.y", "linear.z",
                                 "angular.x", "angular.y", "angular.z")


@dataclass(frozen=True)
class InputProblem:
    """Why an input cannot be used: a code of PROBLEM_CODES and one line of text."""

    code: str
    text: str

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class InputLimits:
    """What a usable input may contain. Magnitudes are per component (|x| <= max_position, ...).

    Defaults are far beyond any AUV's motion (the paper's vehicle moves at < 1 m/s) and catch
    corrupted values; ``max_future_s`` tolerates clock offsets between machines and the /clock
    message arriving just after the odometry it belongs to.
    """

    max_position: float = 1.0e4
    max_linear_velocity: float = 20.0
    max_angular_velocity: float = 20.0
    quaternion_norm_tolerance: float = 1.0e-3
    max_future_s: float = 0.1

    def __post_init__(self) -> None:
        for name in ("max_position", "max_linear_velocity", "max_angular_velocity", "quaternion_norm_tolerance"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v > 0):
                raise ConfigError(name, f"must be a finite number > 0, got {v!r}")
        if self.quaternion_norm_tolerance >= 1.0:
            raise ConfigError("quaternion_norm_tolerance", f"must be < 1, got {self.quaternion_norm_tolerance!r}")
        v = self.max_future_s
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not (math.isfinite(v) and v >= 0):
            raise ConfigError("max_future_s", f"must be a finite number of seconds >= 0, got {v!r}")

    @property
    def max_future_ns(self) -> int:
        return int(round(self.max_future_s * 1e9))


def _text(frame: bytes | str) -> str:
    return frame.decode(errors="replace") if isinstance(frame, (bytes, bytearray)) else str(frame)


@dataclass(frozen=True)
class ExpectedFrames:
    """The frame ids an input must carry (exact match) and the convention they belong to.

    ``for_convention`` checks that the ids agree with the convention by the REP-103 suffix rule
    (``_ned`` / ``_frd`` = NED/FRD, anything else ENU/FLU), so a misconfigured node fails at start-up
    instead of silently accepting a frame of the other convention.
    """

    frame_id: bytes
    child_frame_id: bytes
    convention: str

    @classmethod
    def for_convention(cls, convention: str, frame_id: str, child_frame_id: str,
                       fields: tuple[str, str] = ("world_frame_id", "body_frame_id")) -> "ExpectedFrames":
        try:
            conv = check_convention(convention)
        except ValueError as exc:
            raise ConfigError("frame_convention", str(exc)) from None
        for fid, name in ((frame_id, fields[0]), (child_frame_id, fields[1])):
            if not fid or fid != fid.strip() or "\0" in fid:
                raise ConfigError(name, f"must be a non-empty frame id without spaces, got {fid!r}")
            if frame_convention(fid) != conv:
                raise ConfigError(name, f"frame id {fid!r} is {frame_convention(fid)} by its suffix (REP-103: "
                                        f"'_ned'/'_frd' = NED, else ENU) but frame_convention is {conv}")
        return cls(frame_id.encode(), child_frame_id.encode(), conv)


def frame_problem(frame_id: bytes | str, child_frame_id: bytes | str, expected: ExpectedFrames) -> InputProblem | None:
    """None if both frame ids are exactly the expected ones, else an InputProblem(FRAME)."""
    fid = frame_id if isinstance(frame_id, (bytes, bytearray)) else str(frame_id).encode(errors="replace")
    cid = child_frame_id if isinstance(child_frame_id, (bytes, bytearray)) else \
        str(child_frame_id).encode(errors="replace")
    if fid != expected.frame_id:
        return InputProblem(FRAME, f"frame_id {_text(fid)!r} is not the expected {_text(expected.frame_id)!r} "
                                   f"({expected.convention})")
    if cid != expected.child_frame_id:
        return InputProblem(FRAME, f"child_frame_id {_text(cid)!r} is not the expected "
                                   f"{_text(expected.child_frame_id)!r} ({expected.convention})")
    return None


def values_problem(values: Sequence[float], limits: InputLimits) -> InputProblem | None:
    """None if the 13 wire values are finite, within the limits, with a unit quaternion; else the reason."""
    if len(values) != 13:
        return InputProblem(MALFORMED, f"expected 13 numbers, got {len(values)}")
    if not all(map(math.isfinite, values)):
        bad = [lab for lab, v in zip(VALUE_LABELS, values) if not math.isfinite(v)]
        return InputProblem(NON_FINITE, f"non-finite {', '.join(bad)}")
    px, py, pz, qw, qx, qy, qz, vx, vy, vz, wx, wy, wz = values
    lim = limits.max_position
    if abs(px) > lim or abs(py) > lim or abs(pz) > lim:
        return InputProblem(OUT_OF_RANGE, f"position ({px:.6g}, {py:.6g}, {pz:.6g}) m exceeds max_position {lim:g} m")
    lim = limits.max_linear_velocity
    if abs(vx) > lim or abs(vy) > lim or abs(vz) > lim:
        return InputProblem(OUT_OF_RANGE, f"linear velocity ({vx:.6g}, {vy:.6g}, {vz:.6g}) m/s exceeds "
                                          f"max_linear_velocity {lim:g} m/s")
    lim = limits.max_angular_velocity
    if abs(wx) > lim or abs(wy) > lim or abs(wz) > lim:
        return InputProblem(OUT_OF_RANGE, f"angular velocity ({wx:.6g}, {wy:.6g}, {wz:.6g}) rad/s exceeds "
                                          f"max_angular_velocity {lim:g} rad/s")
    n2 = qw * qw + qx * qx + qy * qy + qz * qz
    if not math.isfinite(n2):  # finite components whose squares overflow
        return InputProblem(QUATERNION, "orientation quaternion norm overflows")
    norm = math.sqrt(n2)
    if abs(norm - 1.0) > limits.quaternion_norm_tolerance:
        what = "zero" if norm < 1e-6 else "not unit"
        return InputProblem(QUATERNION, f"orientation quaternion has norm {norm:.6g} ({what}; tolerance "
                                        f"{limits.quaternion_norm_tolerance:g})")
    return None


def stamp_problem(stamp_ns: int, now_ns: int | None, limits: InputLimits) -> InputProblem | None:
    """None unless the stamp is more than max_future_s ahead of the node clock ``now_ns`` (None: no check)."""
    if now_ns is None:
        return None
    ahead = stamp_ns - now_ns
    if ahead > limits.max_future_ns:
        return InputProblem(FUTURE, f"stamp is {ahead * 1e-9:.6g} s ahead of the node clock (tolerance "
                                    f"{limits.max_future_s:g} s)")
    return None


def input_problem(values: Sequence[float], frame_id: bytes | str, child_frame_id: bytes | str, stamp_ns: int,
                  now_ns: int | None, expected: ExpectedFrames, limits: InputLimits) -> InputProblem | None:
    """All checks of one input in order: frames, numbers, stamp. None if usable."""
    return (frame_problem(frame_id, child_frame_id, expected) or values_problem(values, limits)
            or stamp_problem(stamp_ns, now_ns, limits))
