"""Fixtures of the evaluator tests: real runs recorded once per session with `auv-experiment run`."""
from __future__ import annotations

import shutil
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from evaluate_helpers import record  # noqa: E402

#: Simulated seconds per recorded run: 3 s = 601 samples per topic (dt 5 ms), ~1 s to record.
DURATION = 3.0


@pytest.fixture(scope="session")
def suite_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """OUT with OUT/paper_ideal/{lqr,mrac,mrafc}/{bag, metrics.json, scenario.yaml} (paper profile)."""
    out = tmp_path_factory.mktemp("runs")
    record(out / "paper_ideal", "paper_ideal", "all", DURATION)
    return out


@pytest.fixture(scope="session")
def regulation_out(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A regulation run with the set-point schedule compressed to tf = 6 s (steps at 2 s and 4 s)."""
    from auv_msgs_py.config_loading import load_yaml_mapping, share_file

    import yaml

    out = tmp_path_factory.mktemp("regulation")
    doc = load_yaml_mapping(share_file("auv_eval", "config/scenarios/paper_regulation.yaml"))
    doc["name"] = "short_regulation"
    doc["trajectory"]["tf"] = 6.0
    scenario = out / "short_regulation.yaml"
    scenario.write_text(yaml.safe_dump(doc, sort_keys=False))
    record(out / "short_regulation", str(scenario), "mrafc", 6.0)
    return out / "short_regulation"


@pytest.fixture()
def mrafc_run(suite_out: Path, tmp_path: Path) -> Path:
    """A private copy of OUT/paper_ideal/mrafc (bag, metrics.json, scenario.yaml) a test may damage."""
    dst = tmp_path / "paper_ideal" / "mrafc"
    shutil.copytree(suite_out / "paper_ideal" / "mrafc", dst)
    return dst


@pytest.fixture()
def intact_mrafc(suite_out: Path) -> Path:
    """The session's undamaged OUT/paper_ideal/mrafc (read only)."""
    return suite_out / "paper_ideal" / "mrafc"
