"""Test-session setup: the store of compiled games lives in a temp dir, not
in the user's ~/.cache (subprocesses inherit the variable)."""

from __future__ import annotations

import gc
import os
import shutil
import tempfile

_STORE = tempfile.mkdtemp(prefix="gr1patch-test-store-")
os.environ["GR1PATCH_CACHE_DIR"] = _STORE
os.environ.pop("GR1PATCH_CACHE", None)


def pytest_sessionfinish(session, exitstatus):
    shutil.rmtree(_STORE, ignore_errors=True)


def pytest_unconfigure(config):
    # Reference cycles the tests leave behind (tracebacks pytest keeps, for
    # one) may hold the last references to a BDD manager.  Collected at
    # interpreter shutdown, in no particular order, the manager can go
    # before its nodes, and CUDD prints "Still N nodes referenced upon
    # shutdown"; collected here, while everything is intact, they go cleanly.
    gc.collect()
