"""The five packages import only downwards (auv_msgs_py <- auv_sim / auv_guidance <- auv_control <-
auv_eval, docs/architecture.md) and their modules form no import cycle at import time (imports at
module level, outside ``if TYPE_CHECKING:``). Read from the source with ast: nothing is imported."""
from __future__ import annotations

import ast
import graphlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
#: package -> the packages it may import
ALLOWED = {"auv_msgs_py": set(), "auv_sim": {"auv_msgs_py"}, "auv_guidance": {"auv_msgs_py"},
           "auv_control": {"auv_msgs_py", "auv_sim", "auv_guidance"},
           "auv_eval": {"auv_msgs_py", "auv_sim", "auv_guidance", "auv_control"}}


def _modules() -> dict[str, Path]:
    out = {}
    for pkg in ALLOWED:
        for f in sorted((ROOT / pkg / pkg).rglob("*.py")):
            parts = f.relative_to(ROOT / pkg).with_suffix("").parts
            out[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    return out


def _imports(name: str, path: Path, module_level: bool, modules: dict[str, Path]) -> set[str]:
    """Modules a module imports (relative imports resolved; ``from pkg import sub`` is pkg.sub, not pkg's
    __init__); module level only if asked."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    nodes: list[ast.AST] = list(tree.body) if module_level else list(ast.walk(tree))
    found: set[str] = set()
    while nodes:
        node = nodes.pop()
        if module_level and isinstance(node, (ast.If, ast.Try)):
            guard = isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)
            nodes += [] if guard else [*node.body, *node.orelse, *getattr(node, "handlers", []), *getattr(node, "finalbody", [])]
        elif isinstance(node, ast.ExceptHandler):
            nodes += node.body
        elif isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([node.module] if node.module else []))
            found |= {f"{base}.{a.name}" if f"{base}.{a.name}" in modules else base for a in node.names}
    return found


def test_packages_import_only_downwards() -> None:
    mods = _modules()
    bad = [f"{name} imports {imp}" for name, path in mods.items() for imp in _imports(name, path, False, mods)
           if imp.split(".")[0] in ALLOWED and imp.split(".")[0] != name.split(".")[0]
           and imp.split(".")[0] not in ALLOWED[name.split(".")[0]]]
    assert not bad, bad


def test_no_import_cycle_at_import_time() -> None:
    mods = _modules()
    graph = {name: {i for i in _imports(name, path, True, mods) if i in mods and i != name} for name, path in mods.items()}
    try:
        graphlib.TopologicalSorter(graph).prepare()
    except graphlib.CycleError as exc:
        pytest.fail(f"import cycle: {' -> '.join(exc.args[1])}")


def test_the_graph_sees_relative_absolute_and_guarded_imports() -> None:
    mods = _modules()
    sim = _imports("auv_sim.estimator_stage", mods["auv_sim.estimator_stage"], True, mods)
    assert {"auv_sim.estimation", "auv_msgs_py.config_loading"} <= sim  # relative, absolute
    assert "auv_sim.nodes.scenario_sections" not in sim  # under if TYPE_CHECKING: no import-time edge
    lazy = _imports("auv_eval.evaluation.run_loading", mods["auv_eval.evaluation.run_loading"], False, mods)
    assert "auv_eval.experiment.scenario" in lazy  # inside a function: counted for the layering
