"""Test-session setup: the store of compiled games lives in a temp dir, not
in the user's ~/.cache (subprocesses inherit the variable)."""

from __future__ import annotations

import os
import shutil
import tempfile

_STORE = tempfile.mkdtemp(prefix="gr1patch-test-store-")
os.environ["GR1PATCH_CACHE_DIR"] = _STORE
os.environ.pop("GR1PATCH_CACHE", None)


def pytest_sessionfinish(session, exitstatus):
    shutil.rmtree(_STORE, ignore_errors=True)
