#!/usr/bin/env python3
"""Write the bytecode caches of every module the given source trees import, anywhere in their code
(also the imports deferred into functions), by importing each with bytecode writing on.

  .venv/bin/python scripts/warm_bytecode.py DIR [DIR ...]

Why: bootstrap_venv.sh installs with ``pip --no-compile`` (16 s less than compiling ~660 MB of
wheels), which relies on Python caching what it imports on first use; under PYTHONDONTWRITEBYTECODE=1
(set on the machines this project is developed on) nothing is ever cached and every process
compiles its imports again: measured 2.8 s against 1.1 s to import the runner, rclpy, nav_msgs and
matplotlib, paid by each node, recorder and test process. Warming only what the code imports takes
a few seconds instead of compileall's 14.5 s for all of site-packages on 2 cores.
"""
from __future__ import annotations

import ast
import importlib
import os
import sys
from pathlib import Path


def imported_modules(roots: list[Path]) -> set[str]:
    """Every absolute module name an ``import`` or ``from ... import`` statement names under ``roots``."""
    names: set[str] = set()
    for root in roots:
        for path in root.rglob("*.py"):
            try:
                tree = ast.parse(path.read_bytes(), filename=str(path))
            except (SyntaxError, ValueError):
                continue
            for node in ast.walk(tree):
                if isinstance(node, ast.Import):
                    names.update(alias.name for alias in node.names)
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    # ``from scipy import interpolate``: the name may be a submodule (scipy loads them lazily)
                    names.update([node.module] + [f"{node.module}.{alias.name}" for alias in node.names])
    return names


def main(argv: list[str]) -> int:
    if not argv:
        print("warm_bytecode: name at least one source directory", file=sys.stderr)
        return 2
    if os.environ.get("PYTHONDONTWRITEBYTECODE"):
        # the variable is read at start-up: run again without it
        env = {k: v for k, v in os.environ.items() if k != "PYTHONDONTWRITEBYTECODE"}
        os.execve(sys.executable, [sys.executable, __file__, *argv], env)
    os.environ.setdefault("MPLBACKEND", "Agg")
    before = len(sys.modules)
    for name in sorted(imported_modules([Path(a) for a in argv])):
        try:
            importlib.import_module(name)
        except Exception:  # noqa: BLE001 - not a module, or an optional extra (foxglove, dask) not installed
            pass
    print(f"[bootstrap] bytecode cached for the {len(sys.modules) - before} modules the code imports", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
