"""Vehicle YAML loading: the shipped files load, and every kind of bad file raises a ConfigError that
names the dotted field at fault."""
from __future__ import annotations

import copy
from pathlib import Path
from typing import Any, Callable

import numpy as np
import pytest
import yaml

from auv_msgs_py.config_loading import ConfigError
from auv_sim.vehicle import Vehicle, paper_auv_config_path
from auv_sim.vehicle_params import ThrusterParams, VehicleParams

CONFIG_DIR = Path(__file__).resolve().parents[2] / "auv_sim" / "config"


@pytest.fixture()
def paper_data() -> dict[str, Any]:
    return yaml.safe_load((CONFIG_DIR / "paper_auv.yaml").read_text())


def load_modified(tmp_path: Path, data: dict[str, Any], change: Callable[[dict[str, Any]], None]) -> Vehicle:
    data = copy.deepcopy(data)
    change(data["vehicle"])
    path = tmp_path / "vehicle.yaml"
    path.write_text(yaml.safe_dump(data))
    return Vehicle.from_yaml(path)


def test_template_is_a_valid_file_with_the_paper_numbers(paper_auv: Vehicle) -> None:
    template = Vehicle.from_yaml(CONFIG_DIR / "vehicle_template.yaml")
    np.testing.assert_array_equal(template.M, paper_auv.M)
    np.testing.assert_array_equal(template.allocation.matrix, paper_auv.allocation.matrix)
    assert paper_auv_config_path().samefile(CONFIG_DIR / "paper_auv.yaml")


def _delete(path: list[str]) -> Callable[[dict[str, Any]], None]:
    def change(d: dict[str, Any]) -> None:
        for key in path[:-1]:
            d = d[key]
        del d[path[-1]]

    return change


def _set(path: list[Any], value: Any) -> Callable[[dict[str, Any]], None]:
    def change(d: Any) -> None:
        for key in path[:-1]:
            d = d[key]
        d[path[-1]] = value

    return change


@pytest.mark.parametrize(
    ("change", "field", "problem"),
    [
        (_delete(["inertia", "Ixx"]), "vehicle.inertia.Ixx", "missing"),
        (_delete(["thrusters"]), "vehicle.thrusters", "missing"),
        (_set(["mass"], "heavy"), "vehicle.mass", "number"),
        (_set(["mass"], -18.04), "vehicle.mass", "> 0"),
        (_set(["gravity"], 0.0), "vehicle.gravity", "> 0"),
        (_set(["masss"], 18.0), "vehicle.masss", "unknown"),
        (_set(["inertia", "Izz"], -1.0), "vehicle.inertia.Izz", "> 0"),
        (_set(["center_of_gravity"], [0.0, 0.0]), "vehicle.center_of_gravity", "3 items"),
        (_set(["damping", "quadratic", "X_uu"], 40.0), "vehicle.damping.quadratic.X_uu", "<= 0"),
        (_set(["added_mass", "Y_vdot"], 29.0), "vehicle.added_mass.Y_vdot", "<= 0"),
        (_set(["thrusters", 2, "direction"], [0.0, 1.1, 0.0]), "vehicle.thrusters[2].direction", "unit"),
        (_set(["thrusters", 0, "limit"], 0.0), "vehicle.thrusters[0].limit", "> 0"),
        (_set(["thrusters", 1, "name"], "port"), "vehicle.thrusters", "duplicate"),
        (lambda d: d.update(buoyancy=170.0, displaced_volume=0.02), "vehicle.displaced_volume", "not both"),
        (_set(["buoyancy"], 170.0), None, None),  # valid: W != B is expressible
    ],
)
def test_bad_field_raises_config_error_naming_it(
    tmp_path: Path, paper_data: dict[str, Any], change: Callable, field: str | None, problem: str | None
) -> None:
    if field is None:
        v = load_modified(tmp_path, paper_data, change)
        assert v.buoyancy == 170.0 and v.weight == pytest.approx(18.04 * 9.81)
        return
    with pytest.raises(ConfigError) as info:
        load_modified(tmp_path, paper_data, change)
    assert info.value.field == field
    assert problem in info.value.problem
    assert str(tmp_path / "vehicle.yaml") in str(info.value)


def test_non_yaml_text_and_missing_section(tmp_path: Path) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text("vehicle: [mass: 18.04\n  inertia: {")
    with pytest.raises(ConfigError) as info:
        Vehicle.from_yaml(bad)
    assert info.value.field == "<file>" and "not valid YAML" in info.value.problem
    other = tmp_path / "other.yaml"
    other.write_text("boat: {mass: 1.0}\n")
    with pytest.raises(ConfigError) as info:
        Vehicle.from_yaml(other)
    assert info.value.field == "vehicle"
    with pytest.raises(ConfigError) as info:
        Vehicle.from_yaml(tmp_path / "does_not_exist.yaml")
    assert info.value.field == "<file>"


def test_params_built_in_python_are_validated_and_frozen(paper_auv: Vehicle) -> None:
    with pytest.raises(ConfigError) as info:
        ThrusterParams(name="t", position=(0, 0, 0), direction=(1, 1, 0), limit=1.0)
    assert info.value.field == "direction"
    t = ThrusterParams(name="t", position=[0, 0, 1], direction=[0, 1, 0], limit=1.0)
    assert t.position == (0.0, 0.0, 1.0)
    np.testing.assert_array_equal(t.column(), [0, 1, 0, -1, 0, 0])  # r x d = (0,0,1) x (0,1,0)
    with pytest.raises(Exception):
        paper_auv.params.mass = 1.0  # type: ignore[misc]
    with pytest.raises(ValueError):
        paper_auv.M[0, 0] = 1.0
    assert isinstance(paper_auv.params, VehicleParams)
