"""Shared fixtures of the controller tests: the paper AUV and its four design models."""
from __future__ import annotations

import pytest

from auv_sim import Vehicle
from auv_control.design_models import DesignModels, design_models


@pytest.fixture(scope="session")
def vehicle() -> Vehicle:
    return Vehicle.paper_auv()


@pytest.fixture(scope="session")
def models(vehicle: Vehicle) -> DesignModels:
    return design_models(vehicle)


@pytest.fixture(scope="session")
def lmi_result(models: DesignModels, tmp_path_factory: pytest.TempPathFactory):
    from auv_control.lmi_synthesis import vehicle_parallel_lmi

    return vehicle_parallel_lmi(models, 0.5, None, cache_dir=str(tmp_path_factory.mktemp("lmi_cache")))
