"""The BDD manager: backend choice (dd.cudd or dd.autoref) and the few
operations whose spelling differs between them.

Client code talks to "a dd manager" chosen once here (``--bdd``,
``GR1PATCH_BDD``); everything else uses the interface both backends share.
"""

from __future__ import annotations

import os
from typing import Any

BACKENDS = ("cudd", "autoref")


def default_backend() -> str:
    """``GR1PATCH_BDD`` if set, else cudd when importable, else autoref."""
    env = os.environ.get("GR1PATCH_BDD", "").strip().lower()
    if env:
        if env not in BACKENDS:
            raise ValueError(
                f"GR1PATCH_BDD={env!r} is not a BDD backend; expected one of {', '.join(BACKENDS)}"
            )
        return env
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return "autoref"
    return "cudd"


def new_manager(backend: str | None = None) -> Any:
    """A fresh BDD manager of the given backend (see ``default_backend``)."""
    name = backend or default_backend()
    if name == "cudd":
        import dd.cudd

        return dd.cudd.BDD()
    if name == "autoref":
        import dd.autoref

        return dd.autoref.BDD()
    raise ValueError(f"unknown BDD backend {name!r}; expected one of {', '.join(BACKENDS)}")


def backend_name(bdd: Any) -> str:
    return "cudd" if _CuddBDD is not None and isinstance(bdd, _CuddBDD) else "autoref"


def set_reordering(bdd: Any, on: bool) -> None:
    bdd.configure(reordering=on)


try:
    from dd.cudd import BDD as _CuddBDD, and_exists as _cudd_and_exists
except ImportError:  # autoref only
    _CuddBDD = None
    _cudd_and_exists = None


def and_exists(bdd: Any, u: Any, v: Any, qvars: list[str]) -> Any:
    """``exists qvars . (u & v)``: CUDD's relational product when available."""
    if not qvars:
        return u & v
    if _CuddBDD is not None and isinstance(bdd, _CuddBDD):
        return _cudd_and_exists(u, v, set(qvars))
    return bdd.exist(qvars, u & v)
