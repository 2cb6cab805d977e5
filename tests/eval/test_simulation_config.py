"""SimulationConfig (the scenario's `simulation` section): integer-ns step arithmetic and field errors."""
from __future__ import annotations

import math

import pytest

from auv_msgs_py.config_loading import ConfigError, build_dataclass
from auv_sim.simulation_config import SimulationConfig, load_simulation_config

PAPER = {
    "integrator": "euler",
    "dt": 0.005,
    "control_period": 0.005,
    "duration": 125.0,
    "initial_state": [2.5, -2.5, 0.0, 0.0, 0.0, math.pi] + [0.0] * 6,
    "seed": 0,
    "time_mode": "lockstep",
}


def build(**changes: object) -> SimulationConfig:
    data = {**PAPER, **changes}
    return build_dataclass(SimulationConfig, {k: v for k, v in data.items() if v is not None}, prefix="simulation")


def test_paper_numbers_give_25001_samples() -> None:
    # MODEL.md section 4: Euler, dt = 0.005 s, tf = 125 s -> 25 001 samples (N = 25 000 steps).
    s = build()
    assert s.dt_ns == 5_000_000
    assert s.n_steps == 25_000
    assert s.control_every == 1
    assert s.time_ns(25_000) == 125_000_000_000
    assert s.initial_state[5] == math.pi


def test_control_period_multiple_and_default() -> None:
    s = build(control_period=0.02)
    assert s.control_every == 4
    assert [k for k in range(9) if s.controls_at(k)] == [0, 4, 8]
    assert build(control_period=None).control_period == 0.005  # omitted: every step


def test_file_section_loads(tmp_path) -> None:
    import yaml

    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump({"simulation": {**PAPER, "integrator": "rk4", "duration": 2.0}}))
    s = load_simulation_config(p)
    assert (s.integrator, s.n_steps) == ("rk4", 400)


@pytest.mark.parametrize(
    "changes, field",
    [
        ({"integrator": "rk45"}, "simulation.integrator"),
        ({"dt": 0.0}, "simulation.dt"),
        ({"dt": -0.005}, "simulation.dt"),
        ({"dt": 1e-10}, "simulation.dt"),  # below 1 ns
        ({"control_period": 0.0075}, "simulation.control_period"),  # 1.5 dt
        ({"duration": 125.0012}, "simulation.duration"),  # not a whole number of steps
        ({"duration": 0.0}, "simulation.duration"),
        ({"initial_state": [0.0] * 11}, "simulation.initial_state"),
        ({"initial_state": [0.0] * 11 + [float("inf")]}, "simulation.initial_state[11]"),
        ({"initial_state": [0.0] * 11 + ["x"]}, "simulation.initial_state[11]"),
        ({"seed": -1}, "simulation.seed"),
        ({"seed": 1.5}, "simulation.seed"),
        ({"time_mode": "fast"}, "simulation.time_mode"),
        ({"substeps": 2}, "simulation.substeps"),
    ],
)
def test_bad_field_is_named(changes: dict, field: str) -> None:
    with pytest.raises(ConfigError) as info:
        build(**changes)
    assert info.value.field == field


def test_missing_required_field_is_named() -> None:
    data = {k: v for k, v in PAPER.items() if k != "duration"}
    with pytest.raises(ConfigError) as info:
        build_dataclass(SimulationConfig, data, prefix="simulation")
    assert info.value.field == "simulation.duration"
