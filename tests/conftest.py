"""Settings for the whole suite: Hypothesis profiles. ``ci`` (chosen when CI=true, or with
HYPOTHESIS_PROFILE=ci) derandomizes every property test (a fixed seed per test, no example
database), so a CI run is reproducible; ``dev`` (otherwise) keeps Hypothesis' random exploration.

The default profile synthesises LMI gains, cached under AUV_MRAFC_CACHE_DIR: one temporary directory
per session (inherited by the node processes the tests start) keeps the tests off the user's cache,
and is removed when the session ends."""
from __future__ import annotations

import atexit
import os
import shutil
import tempfile

from hypothesis import settings

_CACHE = tempfile.mkdtemp(prefix="auv_mrafc_lmi_cache_")
os.environ["AUV_MRAFC_CACHE_DIR"] = _CACHE
atexit.register(shutil.rmtree, _CACHE, ignore_errors=True)

settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
settings.register_profile("dev")
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE") or ("ci" if os.environ.get("CI") == "true" else "dev"))


def pytest_collection_modifyitems(config, items) -> None:  # noqa: ANN001 - pytest hook
    """AUV_TEST_ORDER=reverse runs the collected tests last to first, ``shuffle:SEED`` in a seeded
    random order: a check that no test depends on another having run first (no pytest-randomly here)."""
    order = os.environ.get("AUV_TEST_ORDER", "")
    if order == "reverse":
        items.reverse()
    elif order.startswith("shuffle:"):
        import random

        random.Random(int(order.split(":", 1)[1])).shuffle(items)
