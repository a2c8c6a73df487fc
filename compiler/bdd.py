"""The BDD manager: backend choice (dd.cudd or dd.autoref) and the few
operations whose spelling differs between them.

Client code talks to "a dd manager" chosen once here (``--bdd``,
``GR1PATCH_BDD``); everything else uses the interface both backends share.
"""

from __future__ import annotations

import os
from typing import Any

from gr1patch.grammar.errors import InputError

BACKENDS = ("cudd", "autoref")


class SettingError(InputError, ValueError):
    """A bad value of ``GR1PATCH_BDD`` or ``GR1PATCH_REORDER``: bad input
    (exit 2 in the CLI), and a ValueError for the library's callers."""

    def __init__(self, message: str):
        # Not about a file: the diagnostic reads "gr1patch: error: ...".
        super().__init__(message, "gr1patch")


def default_backend() -> str:
    """``GR1PATCH_BDD`` if set, else cudd when importable, else autoref."""
    env = os.environ.get("GR1PATCH_BDD", "").strip().lower()
    if env:
        if env not in BACKENDS:
            raise SettingError(
                f"GR1PATCH_BDD={env!r} is not a BDD backend; expected one of {', '.join(BACKENDS)}"
            )
        return env
    try:
        import dd.cudd  # noqa: F401
    except ImportError:
        return "autoref"
    return "cudd"


REORDER_CHOICES = {"auto": None, "on": True, "off": False}


def default_reorder() -> bool | None:
    """``GR1PATCH_REORDER`` (auto, on, off) as compile_spec's ``reorder``; auto is None."""
    text = os.environ.get("GR1PATCH_REORDER", "auto").strip().lower() or "auto"
    if text not in REORDER_CHOICES:
        raise SettingError(
            f"GR1PATCH_REORDER={text!r} is not a reordering choice; expected one of "
            + ", ".join(REORDER_CHOICES)
        )
    return REORDER_CHOICES[text]


def check_settings() -> None:
    """Raise SettingError for a bad ``GR1PATCH_BDD`` or ``GR1PATCH_REORDER``
    now: a benchmark records a failed trial and goes on, so it would
    otherwise fail every trial instead of refusing to start."""
    default_backend()
    default_reorder()


#: A new dd.cudd manager with dd's defaults takes 6-7 ms, as much as
#: compiling a paper gridworld, and every command and store hit makes one.
#: Two allocations cost that: the computed table's initial 2**18 entries
#: (it grows by itself when that pays; 2**14 to start: arbiter(8), lift(9),
#: jit/2trolls and the 1024x1024 corpus gridworld synthesized no slower,
#: 2026-12-13), and CUDD's out-of-memory reserve, 1/64 of the memory
#: estimate, touched page by page.  The estimate's only other use is the
#: unique table's fast-growth limit, which is set back to what dd's default
#: estimate (1 GiB) gives.  Together: 0.5 ms.
CUDD_INITIAL_CACHE = 2**14
CUDD_MEMORY_ESTIMATE = 2**26
CUDD_LOOSE_UP_TO = (2**30 // 32) // 5  # CUDD: estimate / sizeof(DdNode) / DD_MAX_LOOSE_FRACTION


def new_manager(backend: str | None = None) -> Any:
    """A fresh BDD manager of the given backend (see ``default_backend``)."""
    name = backend or default_backend()
    if name == "cudd":
        import dd.cudd

        bdd = dd.cudd.BDD(memory_estimate=CUDD_MEMORY_ESTIMATE, initial_cache_size=CUDD_INITIAL_CACHE)
        bdd.configure(loose_up_to=CUDD_LOOSE_UP_TO)
        return bdd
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


class MintermEnumerator:
    """All satisfying assignments of a BDD over fixed ``care_vars``, as ints.

    Bit ``k`` of a returned code is the value of ``care_vars[k]``.  Much
    cheaper than ``pick_iter`` (which builds a dict per cube and per
    minterm in Python and toggles CUDD's reordering): one memoised pass over
    the BDD's nodes, expanding don't-cares with integer ors.  The variable
    order must not change while an enumerator is in use (reordering off).
    The support of every enumerated BDD must lie inside ``care_vars``.
    """

    def __init__(self, bdd: Any, care_vars: list[str]):
        self.bdd = bdd
        self.care_vars = list(care_vars)
        by_level = sorted(range(len(care_vars)), key=lambda k: bdd.level_of_var(care_vars[k]))
        # position in level order -> weight in the code
        self.weights = [1 << k for k in by_level]
        self.position = {care_vars[k]: i for i, k in enumerate(by_level)}
        self._chosen_key: frozenset[str] | None = None
        self._memo: dict = {}
        self._is_chosen: list[bool] = []

    def codes(self, u: Any) -> list[int]:
        """The codes of ``u``'s minterms (unsorted, each once)."""
        weights, position = self.weights, self.position
        n = len(weights)
        memo: dict[tuple[int, bool], tuple[int, list[int]]] = {}

        def expand(codes: list[int], lo: int, hi: int) -> list[int]:
            # positions lo..hi-1 are free
            for p in range(lo, hi):
                w = weights[p]
                codes = codes + [c | w for c in codes]
            return codes

        def rec(f: Any, neg: bool) -> tuple[int, list[int]]:
            """(position of f's variable, codes over positions >= it)."""
            key = (int(f), neg)
            hit = memo.get(key)
            if hit is not None:
                return hit
            neg ^= f.negated
            var = f.var
            if var is None:
                out = (n, [] if neg else [0])
            else:
                i = position.get(var)
                if i is None:
                    raise ValueError(f"variable {var!r} of the BDD is not a care variable")
                plo, lo = rec(f.low, neg)
                phi, hi = rec(f.high, neg)
                codes = expand(lo, i + 1, plo) if lo else []
                if hi:
                    w = weights[i]
                    codes = codes + [c | w for c in expand(hi, i + 1, phi)]
                out = (i, codes)
            memo[key] = out
            return out

        p, codes = rec(u, False)
        return expand(codes, 0, p) if codes else []

    def choices(self, u: Any, chosen: set[str]) -> dict[int, int]:
        """One minterm of ``u`` per assignment of the care variables not in ``chosen``.

        Returns a new dict {code of the other variables: full code}.  The
        chosen variables are fixed as the BDD is walked: at a node of a
        chosen variable the 0 branch wins wherever it has a minterm; a chosen
        variable outside the support is 0.  So for a relation R(x, y) with
        ``chosen`` = y this is a function x -> y inside R, the least y in
        the variable order, computed in one memoised pass with no BDD
        operation.  The memo lives as long as the enumerator (for one
        ``chosen`` set) and keeps its BDD nodes alive, so sub-BDDs shared
        between calls are walked once.
        """
        weights, position = self.weights, self.position
        n = len(weights)
        key0 = frozenset(chosen)
        if self._chosen_key != key0:
            self._chosen_key = key0
            self._memo = {}
            self._is_chosen = [self.care_vars[w.bit_length() - 1] in chosen for w in weights]
        is_chosen = self._is_chosen
        memo = self._memo

        def expand(m: dict[int, int], lo: int, hi: int) -> dict[int, int]:
            for p in range(lo, hi):
                if is_chosen[p]:
                    continue
                w = weights[p]
                m2 = dict(m)
                for k, c in m.items():
                    m2[k | w] = c | w
                m = m2
            return m

        def rec(f: Any, neg: bool) -> tuple[int, dict[int, int]]:
            key = (int(f), neg)
            hit = memo.get(key)
            if hit is not None:
                return hit[1], hit[2]
            var = f.var
            neg2 = neg ^ f.negated
            if var is None:
                i, m = n, ({} if neg2 else {0: 0})
            else:
                i = position.get(var)
                if i is None:
                    raise ValueError(f"variable {var!r} of the BDD is not a care variable")
                plo, lo = rec(f.low, neg2)
                phi, hi = rec(f.high, neg2)
                if lo and plo > i + 1:
                    lo = expand(lo, i + 1, plo)
                if hi and phi > i + 1:
                    hi = expand(hi, i + 1, phi)
                w = weights[i]
                if is_chosen[i]:
                    m = {k: c | w for k, c in hi.items()}
                    m.update(lo)
                else:
                    m = dict(lo)
                    for k, c in hi.items():
                        m[k | w] = c | w
            # f is kept so that its node (and key) stays alive
            memo[key] = (f, i, m)
            return i, m

        p, m = rec(u, False)
        return expand(m, 0, p) if m and p > 0 else dict(m)

    def clear(self) -> None:
        """Drop the memo of ``choices`` (and the BDD references it holds)."""
        self._memo.clear()
        self._chosen_key = None
