"""Find the runs under the evaluator's arguments and what each one is (scenario, controller).

An argument is a bag (a directory with metadata.yaml, a directory holding .mcap/.db3 files, or a
bare .mcap/.db3 file) or a directory tree of them, e.g. the runner's ``OUT/<scenario>/<controller>/bag``.
Scenario and controller come, in this order, from the resolved ``scenario.yaml`` next to the bag
(the run directory, written by ``auv-experiment run`` and ``scripts/launch_suite.sh``), the folder
names (``.../<scenario>/<controller>/bag``), a ``scenario.yaml`` one level further up, and the bag's
``metadata.yaml`` custom_data (keys ``scenario``, ``controller``).
"""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import yaml

from ..bags.opening import STORAGE_SUFFIXES, storage_files_in
from ..bags.input_errors import EvaluationInputError

#: Controller names of the suite (scenario_sections.CONTROLLER_NAMES, repeated to avoid importing the
#: scenario machinery just to recognise folder names).
KNOWN_CONTROLLERS: tuple[str, ...] = ("lqr", "mrac", "mrafc")
SCENARIO_FILE = "scenario.yaml"
#: Directories never descended into while searching for bags.
_SKIP_DIRS = {".git", "__pycache__", "node_modules", ".venv"}


@dataclass
class RunSource:
    """One run to evaluate: its bag, what it is and where that was learnt from."""

    bag: Path
    scenario: str
    controller: str
    scenario_file: Path | None = None  # resolved scenario of this run (None: not found)
    origin: dict[str, str] = field(default_factory=dict)  # {"scenario": "scenario.yaml", ...}
    label: str = ""  # unique display name (set by discover_runs)


def is_bag_dir(path: Path) -> bool:
    """A rosbag2 bag directory: metadata.yaml or storage files directly inside."""
    return path.is_dir() and ((path / "metadata.yaml").exists() or bool(storage_files_in(path)))


def _bags_under(root: Path) -> list[Path]:
    found: list[Path] = []
    for dirpath, dirnames, _ in os.walk(root):
        d = Path(dirpath)
        dirnames[:] = sorted(n for n in dirnames if n not in _SKIP_DIRS)
        if is_bag_dir(d):
            found.append(d)
            dirnames[:] = []  # a bag's own folder holds no further runs
    return found


def find_bags(argument: str | os.PathLike[str]) -> list[Path]:
    """The bags an argument names (itself, or every bag below a directory); EvaluationInputError if none."""
    p = Path(argument)
    if not p.exists():
        raise EvaluationInputError(p, "does not exist")
    if p.is_file():
        return [p]
    if is_bag_dir(p):
        return [p]
    bags = _bags_under(p)
    if not bags:
        raise EvaluationInputError(p, "no rosbag2 bag found in this directory or below it "
                                      f"(looked for metadata.yaml, {'/'.join(STORAGE_SUFFIXES)} files)")
    return bags


def _read_yaml(path: Path) -> dict[str, Any] | None:
    try:
        doc = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError, UnicodeDecodeError):
        return None
    return doc if isinstance(doc, dict) else None


def _scenario_identity(path: Path) -> tuple[str | None, str | None]:
    doc = _read_yaml(path)
    if doc is None:
        return None, None
    name = doc.get("name") if isinstance(doc.get("name"), str) else None
    ctrl = doc.get("controller")
    cname = ctrl.get("name") if isinstance(ctrl, dict) and isinstance(ctrl.get("name"), str) else None
    return name, cname


def _metadata_custom(bag: Path) -> dict[str, Any]:
    meta = bag / "metadata.yaml" if bag.is_dir() else None
    if meta is None or not meta.exists():
        return {}
    doc = _read_yaml(meta)
    info = doc.get("rosbag2_bagfile_information") if doc else None
    custom = info.get("custom_data") if isinstance(info, dict) else None
    return dict(custom) if isinstance(custom, dict) else {}


def describe_run(bag: Path) -> RunSource:
    """Scenario and controller of the run whose bag is ``bag`` (see module doc for the order)."""
    bag = Path(bag)
    run_dir = bag.parent  # OUT/<scenario>/<controller>/ for OUT/<scenario>/<controller>/bag
    if bag.is_file():
        stem_dir = bag.parent
        run_dir = stem_dir.parent if (stem_dir / "metadata.yaml").exists() else stem_dir
    own = [f for f in (bag / SCENARIO_FILE if bag.is_dir() else None, run_dir / SCENARIO_FILE) if f and f.exists()]
    upper = run_dir.parent / SCENARIO_FILE
    custom = _metadata_custom(bag if bag.is_dir() else bag.parent)
    origin: dict[str, str] = {}
    scenario: str | None = None
    controller: str | None = None
    scenario_file: Path | None = None
    if own:
        scenario_file = own[0]
        scenario, controller = _scenario_identity(scenario_file)
        origin = {"scenario": str(scenario_file), "controller": str(scenario_file)}
    folder_ctrl = run_dir.name if run_dir.name in KNOWN_CONTROLLERS else None
    if controller is None and folder_ctrl:
        controller, origin["controller"] = folder_ctrl, "folder name"
    if upper.exists() and (scenario is None or scenario_file is None):
        up_name, up_ctrl = _scenario_identity(upper)
        if scenario is None and up_name:
            scenario, origin["scenario"] = up_name, str(upper)
        if scenario_file is None and up_name:
            scenario_file = upper
        if controller is None and up_ctrl:
            controller, origin["controller"] = up_ctrl, str(upper)
    if scenario is None and folder_ctrl and run_dir.parent.name:
        scenario, origin["scenario"] = run_dir.parent.name, "folder name"
    if scenario is None and isinstance(custom.get("scenario"), str):
        scenario, origin["scenario"] = custom["scenario"], "bag metadata"
    if controller is None and isinstance(custom.get("controller"), str):
        controller, origin["controller"] = custom["controller"], "bag metadata"
    if controller is None:
        name = bag.stem if bag.is_file() else bag.name
        controller = run_dir.name if name in ("bag", "rosbag", "rosbag2") and run_dir.name else name
        origin["controller"] = "bag name (unknown controller)"
    if scenario is None:
        scenario, origin["scenario"] = "unnamed", "none found"
    return RunSource(bag, scenario, controller, scenario_file, origin)


def discover_runs(arguments: Iterable[str | os.PathLike[str]]) -> list[RunSource]:
    """Every run under ``arguments`` (duplicates removed), with unique labels."""
    runs: list[RunSource] = []
    seen: set[Path] = set()
    for arg in arguments:
        for bag in find_bags(arg):
            key = bag.resolve()
            if key in seen:
                continue
            seen.add(key)
            runs.append(describe_run(bag))
    counts: dict[tuple[str, str], int] = {}
    for r in runs:
        counts[(r.scenario, r.controller)] = counts.get((r.scenario, r.controller), 0) + 1
    index: dict[tuple[str, str], int] = {}
    for r in runs:
        k = (r.scenario, r.controller)
        index[k] = index.get(k, 0) + 1
        r.label = r.controller if counts[k] == 1 else f"{r.controller} #{index[k]}"
    return runs


__all__ = ["KNOWN_CONTROLLERS", "RunSource", "describe_run", "discover_runs", "find_bags", "is_bag_dir"]
