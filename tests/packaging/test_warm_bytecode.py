"""scripts/warm_bytecode.py: every module a source tree imports (at the top, deferred into a
function, or as ``from package import submodule``) gets its bytecode cache written, also under
PYTHONDONTWRITEBYTECODE=1, which otherwise has every process compile its imports again."""
from __future__ import annotations

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
SCRIPT = REPO / "scripts" / "warm_bytecode.py"


def _library(root: Path) -> Path:
    """A package ``wb_probe_lib`` with a top-level, a deferred and a lazily loaded submodule."""
    lib = root / "lib" / "wb_probe_lib"
    lib.mkdir(parents=True)
    (lib / "__init__.py").write_text("")
    for name in ("top", "deferred", "sub", "unused"):
        (lib / f"{name}.py").write_text(f"VALUE = {name!r}\n")
    return lib


def _cached(module: Path) -> bool:
    return Path(importlib.util.cache_from_source(str(module))).is_file()


def test_every_imported_module_is_cached_under_dont_write_bytecode(tmp_path: Path) -> None:
    lib = _library(tmp_path)
    src = tmp_path / "src"
    src.mkdir()
    (src / "code.py").write_text(
        "import wb_probe_lib.top\n"
        "from wb_probe_lib import sub\n"
        "from . import sibling  # relative: not a library import\n"
        "def later():\n"
        "    import wb_probe_lib.deferred\n"
        "    import wb_probe_not_installed\n")
    env = {**os.environ, "PYTHONDONTWRITEBYTECODE": "1", "PYTHONPATH": str(lib.parent)}
    proc = subprocess.run([sys.executable, str(SCRIPT), str(src)], env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "bytecode cached" in proc.stderr
    for name in ("__init__", "top", "sub", "deferred"):
        assert _cached(lib / f"{name}.py"), name
    assert not _cached(lib / "unused.py")  # what the code never imports is left alone


def test_no_directory_is_one_line_and_exit_2() -> None:
    proc = subprocess.run([sys.executable, str(SCRIPT)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "source directory" in proc.stderr
