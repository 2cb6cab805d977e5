"""Shared setup of the runner tests: import the real packages, short runs.

`python -m pytest` puts the repository root on sys.path, where the source folders (./auv_eval, ...)
would be imported as empty namespace packages; putting the package folders first yields exactly
the files the editable installs point at. The LMI cache directory: tests/conftest.py.
"""
from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("auv_msgs_py", "auv_sim", "auv_guidance", "auv_control", "auv_eval")

for _pkg in PACKAGES:
    _src = str(REPO / _pkg)
    if _src not in sys.path:
        sys.path.insert(0, _src)
    _mod = sys.modules.get(_pkg)
    if _mod is not None and getattr(_mod, "__file__", None) is None:  # a namespace stand-in
        del sys.modules[_pkg]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
