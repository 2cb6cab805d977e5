"""Shipped YAML specs reproduce the paper defaults; bad files name the offending field."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from auv_guidance import paper_spiral, regulation_setpoints
from auv_guidance.guidance_config import (
    RegulationSpec,
    SpiralSpec,
    build_reference,
    load_regulation_spec,
    load_spiral_spec,
)
from auv_msgs_py.config_loading import ConfigError


def test_shipped_spiral_yaml_is_the_paper_spiral() -> None:
    spec = load_spiral_spec()
    assert spec == SpiralSpec()
    ref = build_reference(spec)
    expected = paper_spiral()
    np.testing.assert_array_equal(ref.eta, expected.eta)
    np.testing.assert_array_equal(ref.nu, expected.nu)


def test_shipped_regulation_yaml_is_the_paper_schedule() -> None:
    spec = load_regulation_spec()
    ref = build_reference(spec)
    np.testing.assert_allclose(ref.eta, regulation_setpoints().eta, atol=1e-15)
    assert build_reference(RegulationSpec()).eta[-1, 5] == pytest.approx(np.radians(110.0), abs=1e-15)


@pytest.mark.parametrize(
    "body, field",
    [
        ("spiral:\n  radius: -1.0\n", "spiral.radius"),
        ("spiral:\n  heading: sideways\n", "spiral.heading"),
        ("spiral:\n  segmnts: 8\n", "spiral.segmnts"),
        ("spiral:\n  tf: 1.0\n  dt: 0.3\n", "spiral.tf"),
    ],
)
def test_bad_spiral_files_name_the_field(tmp_path: Path, body: str, field: str) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text(body)
    with pytest.raises(ConfigError) as info:
        load_spiral_spec(path)
    assert info.value.field == field


def test_sixteen_segments_from_yaml(tmp_path: Path) -> None:
    path = tmp_path / "s16.yaml"
    path.write_text("spiral:\n  segments: 16\n")
    ref = build_reference(load_spiral_spec(path))
    np.testing.assert_array_equal(ref.eta, paper_spiral(segments=16).eta)
