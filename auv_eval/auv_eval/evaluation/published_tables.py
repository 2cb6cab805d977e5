"""The paper's published RMS tables (I-III, MODEL.md section 6), loaded from the package's data file.

The numbers live in ``data/published_tables.yaml`` (converted once from the spec; the product never
reads /work/shared). ``auv-evaluate --compare`` puts them next to the measured values.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from importlib import resources
from typing import Mapping

import yaml

from auv_eval.metrics import AXES

DATA_FILE = "published_tables.yaml"


@dataclass(frozen=True)
class PublishedTable:
    """One published table: id ('I'), title, the scenarios it belongs to and {controller: {axis: RMS}}."""

    id: str
    title: str
    scenarios: tuple[str, ...]
    rms: Mapping[str, Mapping[str, float]]
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class PublishedTables:
    """Every published table, the notes that apply to all of them and the run length they cover (s)."""

    tables: tuple[PublishedTable, ...]
    notes: tuple[str, ...]
    duration: float

    def for_scenario(self, scenario: str | None) -> PublishedTable | None:
        """The table published for ``scenario`` (None if the paper has none, e.g. regulation)."""
        for table in self.tables:
            if scenario in table.scenarios:
                return table
        return None


def _parse(doc: Mapping[str, object]) -> PublishedTables:
    axes = tuple(doc["axes"])  # type: ignore[arg-type]
    if axes != AXES:
        raise ValueError(f"{DATA_FILE}: axes {axes} differ from {AXES}")
    tables = []
    for t in doc["tables"]:  # type: ignore[union-attr]
        rms = {}
        for ctrl, values in t["rms"].items():
            if len(values) != len(AXES):
                raise ValueError(f"{DATA_FILE}: table {t['id']} {ctrl} has {len(values)} values, expected 6")
            rms[str(ctrl)] = {a: float(v) for a, v in zip(AXES, values)}
        tables.append(PublishedTable(str(t["id"]), str(t["title"]), tuple(t["scenarios"]), rms,
                                     tuple(str(n) for n in t.get("notes") or ())))
    return PublishedTables(tuple(tables), tuple(str(n) for n in doc.get("notes") or ()),  # type: ignore[union-attr]
                           float(doc["duration"]))  # type: ignore[arg-type]


@lru_cache(maxsize=1)
def published_tables() -> PublishedTables:
    """The published Tables I-III (parsed once); FileNotFoundError if the installation lacks the data file
    (a non-editable install needs ``package_data={"auv_eval.evaluation": ["data/*.yaml"]}`` in setup.py)."""
    try:
        text = resources.files("auv_eval.evaluation").joinpath("data", DATA_FILE).read_text(encoding="utf-8")
    except (FileNotFoundError, OSError) as exc:
        raise FileNotFoundError(f"auv_eval/evaluation/data/{DATA_FILE} is not installed ({exc}); "
                                "the package's setup.py must list it as package data") from None
    return _parse(yaml.safe_load(text))


__all__ = ["PublishedTable", "PublishedTables", "published_tables"]
