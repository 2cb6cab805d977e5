"""Step times of a resolved scenario's ``simulation`` section for nodes whose package may not import
auv_sim (the reference node: auv_guidance depends only on auv_msgs_py).

Reads only dt, duration, control_period and time_mode, with the same integer-ns rules as
auv_sim.simulation_config.SimulationConfig (the section's owner, which validates the whole section
in the simulator): dt_ns = round(dt * 1e9), N = duration_ns // dt_ns, t_k = k * dt_ns. The resolved
file has already been validated by its writer; this re-checks what the node relies on.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

from ..config_loading import ConfigError

NS_PER_S = 1_000_000_000


def _seconds(data: Mapping[str, Any], name: str, required: bool = True) -> float | None:
    field = f"simulation.{name}"
    if name not in data or data[name] is None:
        if required:
            raise ConfigError(field, "missing required field")
        return None
    v = data[name]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ConfigError(field, f"must be a finite number of seconds > 0, got {v!r}")
    return float(v)


def step_index(stamp_ns: int, dt_ns: int) -> int | None:
    """k for a stamp t_k = k dt_ns, None if the stamp is not on the step grid or negative."""
    k, rest = divmod(int(stamp_ns), dt_ns)
    return k if rest == 0 and k >= 0 else None


@dataclass(frozen=True)
class StepTiming:
    """dt_ns, number of steps N (samples k = 0 .. N), controller period in steps, time mode."""

    dt_ns: int
    n_steps: int
    control_every: int
    time_mode: str

    def time_ns(self, k: int) -> int:
        return int(k) * self.dt_ns

    def step_of(self, stamp_ns: int) -> int | None:
        """k for a stamp t_k = k dt_ns, None if the stamp is not on the step grid or negative."""
        return step_index(stamp_ns, self.dt_ns)


def step_timing(simulation: Any) -> StepTiming:
    """StepTiming of a ``simulation`` section mapping (ConfigError naming ``simulation.<field>``)."""
    if not isinstance(simulation, Mapping):
        raise ConfigError("simulation", f"expected a mapping, got {type(simulation).__name__}")
    dt = _seconds(simulation, "dt")
    duration = _seconds(simulation, "duration")
    period = _seconds(simulation, "control_period", required=False) or dt
    mode = simulation.get("time_mode", "lockstep")
    if mode not in ("lockstep", "realtime"):
        raise ConfigError("simulation.time_mode", f"must be one of ['lockstep', 'realtime'], got {mode!r}")
    dt_ns = int(round(dt * NS_PER_S))
    dur_ns = int(round(duration * NS_PER_S))
    per_ns = int(round(period * NS_PER_S))
    if dt_ns < 1:
        raise ConfigError("simulation.dt", f"must be at least 1 ns, got {dt!r} s")
    if dur_ns % dt_ns:
        raise ConfigError("simulation.duration", f"must be a whole number of dt = {dt!r} s steps, got {duration!r} s")
    if per_ns % dt_ns:
        raise ConfigError("simulation.control_period", f"must be a whole multiple of dt = {dt!r} s, got {period!r} s")
    return StepTiming(dt_ns, dur_ns // dt_ns, per_ns // dt_ns, str(mode))
