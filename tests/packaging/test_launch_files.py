"""The ROS 2 launch files, checked statically: they cannot run here.

launch and launch_ros are only available in a ROS installation (the Docker image); PyPI has no
launch_ros, and the PyPI project named ``launch`` is unrelated. So every launch/*.launch.py is
parsed (ast) and checked against what the packages really install: each executable a Node starts is
a console script of that package's setup.py, each package file it references is installed by that
package's data_files, the launch file itself is installed to share/<pkg>/launch, and the suite's
graph is the one scripts/launch_suite.sh starts (same packages, executables and parameter names).
"""
from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

from setup_metadata import PACKAGES, REPO, console_scripts, installed_data_files

LAUNCH_FILES = sorted(p.relative_to(REPO) for pkg in PACKAGES for p in (REPO / pkg / "launch").glob("*.launch.py"))
NODE_ACTIONS = {"Node", "LifecycleNode"}


def _tree(rel: Path) -> ast.Module:
    return ast.parse((REPO / rel).read_text(), str(rel))


def _calls(tree: ast.AST, names: set[str]) -> list[ast.Call]:
    return [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "id", None) in names]


def _literal_kw(call: ast.Call, name: str, where: str) -> str:
    value = next((k.value for k in call.keywords if k.arg == name), None)
    assert isinstance(value, ast.Constant) and isinstance(value.value, str), \
        f"{where}:{call.lineno}: {name}= must be a string literal (so it can be checked without launch_ros)"
    return value.value


def _dict_names(tree: ast.AST) -> dict[str, ast.Dict]:
    """{variable: dict literal} of simple assignments (``common = {...}``)."""
    out = {}
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Dict):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    out[target.id] = node.value
    return out


def _parameter_names(call: ast.Call, dicts: dict[str, ast.Dict]) -> set[str]:
    """Keys of the dict literals (or variables holding one) in a Node's ``parameters=[...]``."""
    value = next((k.value for k in call.keywords if k.arg == "parameters"), None)
    names: set[str] = set()
    for item in value.elts if isinstance(value, ast.List) else []:
        node = dicts.get(item.id) if isinstance(item, ast.Name) else item
        if isinstance(node, ast.Dict):
            names |= {k.value for k in node.keys if isinstance(k, ast.Constant)}
    return names


def _package_of(rel: Path) -> str:
    return rel.parts[0]


def test_there_are_launch_files() -> None:
    assert {str(p) for p in LAUNCH_FILES} >= {"auv_eval/launch/suite.launch.py", "auv_control/launch/controller.launch.py"}


@pytest.mark.parametrize("rel", LAUNCH_FILES, ids=str)
def test_launch_file_is_installed_and_defines_the_entry_point(rel: Path) -> None:
    pkg = _package_of(rel)
    assert f"share/{pkg}/launch/{rel.name}" in installed_data_files(pkg), f"{pkg}/setup.py does not install {rel}"
    functions = {n.name for n in _tree(rel).body if isinstance(n, ast.FunctionDef)}
    assert "generate_launch_description" in functions


@pytest.mark.parametrize("rel", LAUNCH_FILES, ids=str)
def test_every_executable_is_a_console_script_of_its_package(rel: Path) -> None:
    tree = _tree(rel)
    calls = _calls(tree, NODE_ACTIONS | {"ExecutableInPackage"})
    assert calls, f"{rel} starts nothing"
    for call in calls:
        pkg = _literal_kw(call, "package", str(rel))
        exe = _literal_kw(call, "executable", str(rel))
        assert pkg in PACKAGES, f"{rel}:{call.lineno}: package {pkg} is not one of ours"
        assert exe in console_scripts(pkg), f"{rel}:{call.lineno}: {pkg} has no console script {exe}"


@pytest.mark.parametrize("rel", LAUNCH_FILES, ids=str)
def test_every_package_file_it_names_is_installed(rel: Path) -> None:
    tree = _tree(rel)
    for call in _calls(tree, {"PathJoinSubstitution"}):
        parts = call.args[0].elts
        share = parts[0]
        assert isinstance(share, ast.Call) and share.func.id == "FindPackageShare", f"{rel}:{call.lineno}"
        pkg = share.args[0].value
        rest = [p.value for p in parts[1:]]
        assert all(isinstance(p, str) for p in rest), f"{rel}:{call.lineno}: path parts must be literals"
        assert f"share/{pkg}/{'/'.join(rest)}" in installed_data_files(pkg), \
            f"{rel}:{call.lineno}: share/{pkg}/{'/'.join(rest)} is not installed by {pkg}/setup.py"


@pytest.mark.parametrize("rel", LAUNCH_FILES, ids=str)
def test_every_node_gets_the_namespace_and_no_topic_prefix(rel: Path) -> None:
    """Topic names are relative to the node namespace: the namespace alone moves them (the removed
    topic_prefix would stop the node)."""
    tree = _tree(rel)
    dicts = _dict_names(tree)
    assert "namespace" in {c.args[0].value for c in _calls(tree, {"DeclareLaunchArgument"})}
    for call in _calls(tree, NODE_ACTIONS):
        assert any(k.arg == "namespace" for k in call.keywords), f"{rel}:{call.lineno}: no namespace="
        names = _parameter_names(call, dicts)
        assert "topic_prefix" not in names, f"{rel}:{call.lineno}: topic_prefix was removed"


def _launch_suite_graph() -> dict[str, set[str]]:
    """{executable: parameter names} of the nodes scripts/launch_suite.sh starts (the estimator when on)."""
    text = (REPO / "scripts" / "launch_suite.sh").read_text()
    common = re.search(r"^common=\((.*)\)$", text, re.M).group(1)
    graph = {}
    for line in re.findall(r"^(?:\[ .* \] && )?start (\w+ \w+ \w+ .*)$", text, re.M):  # [ cond ] && start ...
        _node, _pkg, exe, rest = line.split(" ", 3)
        rest = rest.replace('"${common[@]}"', common)
        graph[f"{_pkg}/{exe}"] = set(re.findall(r'"(\w+):=', rest))
    return graph


def test_suite_launch_starts_the_graph_of_launch_suite_sh() -> None:
    rel = Path("auv_eval/launch/suite.launch.py")
    tree = _tree(rel)
    dicts = _dict_names(tree)
    nodes = {f"{_literal_kw(c, 'package', str(rel))}/{_literal_kw(c, 'executable', str(rel))}": _parameter_names(c, dicts)
             for c in _calls(tree, {"Node"})}
    expected = _launch_suite_graph()
    assert len(expected) == 7, expected
    # compose:=true (launch_suite.sh --compose) starts the simulator side as one suite_container
    assert nodes.pop("auv_msgs_py/suite_container") >= {"scenario_file", "wait_for_recorder"}
    assert nodes == expected
    resolve = _calls(tree, {"ExecutableInPackage"})
    assert [(_literal_kw(c, "package", str(rel)), _literal_kw(c, "executable", str(rel))) for c in resolve] == \
        [("auv_eval", "auv-experiment")]
    args = {c.args[0].value for c in _calls(tree, {"DeclareLaunchArgument"})}
    assert {"namespace", "profile", "scenario", "controller", "use_sim_time"} <= args


def test_drop_in_launch_starts_an_unconfigured_lifecycle_controller() -> None:
    rel = Path("auv_control/launch/controller.launch.py")
    tree = _tree(rel)
    (call,) = _calls(tree, {"LifecycleNode"})
    assert not _calls(tree, {"Node", "ChangeState", "EmitEvent"}), "the drop-in launch must not drive transitions"
    node_module = ast.parse((REPO / "auv_control/auv_control/nodes/controller_node.py").read_text())
    node_name = next(n.value.value for n in ast.walk(node_module) if isinstance(n, ast.Assign)
                     and getattr(n.targets[0], "id", None) == "NODE_NAME")  # a module or class constant
    launch_name = next(n.value.value for n in tree.body if isinstance(n, ast.Assign)
                       and getattr(n.targets[0], "id", None) == "NODE_NAME")
    assert launch_name == node_name
    overrides = _dict_names(tree)["overrides"]
    values = {k.value: v for k, v in zip(overrides.keys, overrides.values)}
    assert isinstance(values["autostart"], ast.Constant) and values["autostart"].value is False
    args = {c.args[0].value for c in _calls(tree, {"DeclareLaunchArgument"})}
    assert {"namespace", "params_file", "use_sim_time"} <= args
