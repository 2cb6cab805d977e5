"""Shared fixtures for the auv_sim pure-core tests: the paper AUV built once per session."""
from __future__ import annotations

import pytest

from auv_sim.vehicle import Vehicle


@pytest.fixture(scope="session")
def paper_auv() -> Vehicle:
    return Vehicle.paper_auv()

