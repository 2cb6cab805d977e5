"""Shared setup of the sweep tests: an isolated LMI cache, a CLI runner in a fresh interpreter, and a
writer for scenario variants (each test's scenario files in its tmp_path)."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any, Callable

import pytest
import yaml

from cli_env import REPO, cli_env

_CACHE = tempfile.mkdtemp(prefix="auv_mrafc_sweep_lmi_cache_")
os.environ.setdefault("AUV_MRAFC_CACHE_DIR", _CACHE)


@pytest.fixture()
def run_cli() -> Callable[..., subprocess.CompletedProcess[str]]:
    """`auv-experiment ARGS` in a separate interpreter (like a user's shell), from the repository root."""

    def run(*args: str) -> subprocess.CompletedProcess[str]:
        return subprocess.run([sys.executable, "-m", "auv_eval.experiment.cli", *args], capture_output=True,
                              text=True, env=cli_env(), cwd=str(REPO), timeout=900)

    return run


@pytest.fixture()
def scenario_variant(tmp_path: Path) -> Callable[..., Path]:
    """write(base_name, edit) -> path of a copy of a shipped scenario with ``edit(mapping)`` applied."""
    from auv_eval.experiment.scenario import load_scenario_source

    def write(base: str, edit: Callable[[dict[str, Any]], None], name: str = "variant") -> Path:
        raw, _ = load_scenario_source(base)
        edit(raw)
        path = tmp_path / f"{name}.yaml"
        path.write_text(yaml.safe_dump(raw, sort_keys=False), encoding="utf-8")
        return path

    return write
