"""The MRAFC's fixed design data: nominal rule gains K_j* (4x6x12) and the Lyapunov matrix P.

Two sources: "paper" (the authors' saved solution, converted once into config/paper_gains.yaml by
scripts/convert_reference_gains.py) and "lmi" (our verified synthesis, lmi_synthesis.py). ``P_frame``
says how the adaptive law applies P: "earth" (fixed P, as the paper) or "vehicle_parallel" (P is
the Lyapunov matrix of the VP-frame design; the law rotates the error's x-y into the vehicle frame
of the measured yaw before applying it, which is the frozen-yaw certificate P(psi)).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
import yaml

from auv_msgs_py.config_loading import ConfigError

PFrame = Literal["earth", "vehicle_parallel"]

PAPER_GAINS_FILE = "config/paper_gains.yaml"


@dataclass(frozen=True)
class GainSet:
    """Rule gains ``K[j]`` (6x12) for yaws ``rule_yaws``, Lyapunov matrix ``P`` (12x12)."""

    K: np.ndarray
    P: np.ndarray
    source: str
    P_frame: PFrame = "earth"
    rule_yaws: tuple[float, ...] = (np.pi, np.pi / 2, 0.0, -np.pi / 2)

    def __post_init__(self) -> None:
        if self.K.shape != (len(self.rule_yaws), 6, 12):
            raise ValueError(f"K must be ({len(self.rule_yaws)}, 6, 12), got {self.K.shape}")
        if self.P.shape != (12, 12):
            raise ValueError(f"P must be 12x12, got {self.P.shape}")
        if not (np.all(np.isfinite(self.K)) and np.all(np.isfinite(self.P))):
            raise ValueError("gains contain NaN or inf")


def paper_gains_path() -> Path:
    """The packaged copy of the authors' gains (source tree first, then colcon/pip share)."""
    local = Path(__file__).resolve().parent.parent / PAPER_GAINS_FILE
    if local.exists():
        return local
    from auv_msgs_py.config_loading import share_file

    return share_file("auv_control", PAPER_GAINS_FILE)


def load_gain_file(path: str | Path, source: str) -> GainSet:
    """Read a gain YAML (keys P: 12 rows, K: 4 x 6 rows, rule_yaws_deg); errors name the field."""
    try:
        data = yaml.safe_load(Path(path).read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as exc:
        raise ConfigError("<file>", f"cannot read gain file: {exc}", path) from None
    if not isinstance(data, dict):
        raise ConfigError("<root>", "expected a mapping", path)
    try:
        P = np.array(data["P"], dtype=float)
        K = np.array(data["K"], dtype=float)
        yaws = tuple(float(np.deg2rad(v)) for v in data["rule_yaws_deg"])
    except KeyError as exc:
        raise ConfigError(str(exc.args[0]), "missing required field", path) from None
    except (TypeError, ValueError) as exc:
        raise ConfigError("P/K", f"not a numeric matrix: {exc}", path) from None
    try:
        return GainSet(K=K, P=P, source=source, P_frame="earth", rule_yaws=yaws)
    except ValueError as exc:
        raise ConfigError("P/K", str(exc), path) from None


def paper_gains() -> GainSet:
    """The authors' K_j* and P (MODEL.md section 5.3), exactly as saved."""
    return load_gain_file(paper_gains_path(), source="paper")
