"""Make `import auv_guidance` resolve to the real package when pytest runs from the repository root.

`python -m pytest` puts the working directory on sys.path; there the package's source folder
./auv_guidance (no __init__.py) would be imported as an empty namespace package instead of the
installed (editable) package. Putting the source folders of the packages these tests use first
yields exactly the files the editable install points at.
"""
from __future__ import annotations

import sys
from pathlib import Path

_REPO = Path(__file__).resolve().parents[2]

for _pkg in ("auv_msgs_py", "auv_guidance"):
    _src = str(_REPO / _pkg)
    if _src not in sys.path:
        sys.path.insert(0, _src)
    _mod = sys.modules.get(_pkg)
    if _mod is not None and getattr(_mod, "__file__", None) is None:  # a namespace stand-in
        del sys.modules[_pkg]
