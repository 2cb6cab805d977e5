"""Shared fixtures for the auv_sim pure-core tests: the paper AUV and variants of its parameters."""
from __future__ import annotations

import dataclasses

import pytest

from auv_sim.vehicle import Vehicle
from auv_sim.vehicle_params import (
    DampingParams,
    LinearDampingParams,
    QuadraticDampingParams,
    VehicleParams,
)


@pytest.fixture(scope="session")
def paper_auv() -> Vehicle:
    return Vehicle.paper_auv()


def without_damping(params: VehicleParams) -> VehicleParams:
    """The same vehicle with every damping derivative set to zero."""
    zero_quadratic = QuadraticDampingParams(**{f.name: 0.0 for f in dataclasses.fields(QuadraticDampingParams)})
    return params.replace(damping=DampingParams(quadratic=zero_quadratic, linear=LinearDampingParams()))
