"""Shared setup of the runner tests: import the real packages, isolate the LMI cache, short runs.

`python -m pytest` puts the repository root on sys.path, where the source folders (./auv_eval, ...)
would be imported as empty namespace packages; putting the package folders first yields exactly
the files the editable installs point at. The default profile synthesises LMI gains, cached under
AUV_MRAFC_CACHE_DIR: a per-session temporary directory keeps the tests off the user's cache.
"""
from __future__ import annotations

import os
import sys
import tempfile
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

_CACHE = tempfile.mkdtemp(prefix="auv_mrafc_lmi_cache_")
os.environ["AUV_MRAFC_CACHE_DIR"] = _CACHE


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
