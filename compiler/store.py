"""An on-disk store of compiled games, so that ``gr1patch patch`` run after
``gr1patch synth`` on the same file skips parsing and compiling it.

Parsing and compiling a spec costs as much in ``patch`` as in ``synth``
(the paper's gridworlds: 40-60 ms, against 2-4 ms for the patch itself), so
without a store the command-line patch can never be much cheaper than a
global resynthesis.  ``load_or_compile`` looks the spec up first and
stores what it compiles on a miss.

**Key.**  A SHA-256 of the exact text, the display name (it is in error
messages), the initial-condition interpretation, the backend, the
reordering choice, this format's version and a digest of the source of
``grammar/`` and ``compiler/`` (so a changed front end or compiler never
reads an entry it did not write).  Any edit of the file is a miss.

**Entry.**  The parsed ``Spec`` (its warnings are replayed on a hit), the
bits in level order, and the game's BDDs as one table of nodes (variable,
else-child, then-child; children before parents, complement edges as
negative references) with the roots of every ``Game`` field.  Rebuilding
with ``find_or_add`` is one unique-table lookup per node: about 1 ms for
a paper gridworld, against 60 ms to parse and compile it.

**Safety.**  Entries are written to a temp file and renamed.  A first
line holds the key and a SHA-256 of the pickled payload, both checked
before anything is unpickled, so a truncated, corrupt or foreign entry is
a miss (never an error), as is an unwritable directory.  Unpickling takes
only the AST's classes, ``VarBits`` and plain builtins, by plain names,
so an entry cannot run code; the node table is checked (children first,
below their parent, regular then-edges) before CUDD sees it, since CUDD
crashes on an ill-formed one rather than complaining.

Location: ``$GR1PATCH_CACHE_DIR``, else ``$XDG_CACHE_HOME/gr1patch``, else
``~/.cache/gr1patch``; it keeps the ``MAX_ENTRIES`` most recently used
entries.  ``GR1PATCH_CACHE=off`` turns the store off.
"""

from __future__ import annotations

import gc
import hashlib
import io
import os
import pickle
import stat
import tempfile
import time
from importlib.resources import files
from pathlib import Path
from typing import Any

from gr1patch.grammar import ast, parse_spec
from gr1patch.grammar.ast import InitMode, Spec

from .bdd import backend_name, default_backend, default_reorder, new_manager, set_reordering
from .game import Game, VarBits, compile_spec

FORMAT = 2
MAGIC = b"gr1patch-store 2 "
#: Entries kept; the least recently used go first.
MAX_ENTRIES = 32
#: Fields of ``Game`` that hold one BDD, and those that hold a list of BDDs.
_ONE = ("env_init", "sys_init", "env_trans", "sys_trans", "care", "care_next")
_MANY = ("env_trans_parts", "sys_trans_parts", "env_goals", "sys_goals")
_source_digests: dict[tuple[str, ...], str] = {}


def store_dir() -> Path | None:
    """Where entries live, or None when the store is turned off."""
    if os.environ.get("GR1PATCH_CACHE", "").strip().lower() in ("off", "0", "no", "false"):
        return None
    explicit = os.environ.get("GR1PATCH_CACHE_DIR")
    if explicit:
        return Path(explicit)
    xdg = os.environ.get("XDG_CACHE_HOME")
    if xdg:
        return Path(xdg) / "gr1patch"
    try:
        return Path.home() / ".cache" / "gr1patch"
    except RuntimeError:  # no home directory: no store
        return None


def key(text: str, file: str, init: InitMode, backend: str, reorder: bool | None) -> str:
    h = hashlib.sha256()
    # surrogatepass: a file name or stdin text read under a non-UTF-8 locale
    # may hold lone surrogates.
    for part in (str(FORMAT), _sources(), file, init.value, backend, repr(reorder)):
        h.update(part.encode("utf-8", "surrogatepass") + b"\0")
    h.update(text.encode("utf-8", "surrogatepass"))
    return h.hexdigest()


def load_or_compile(
    text: str,
    file: str = "<string>",
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    backend: str | None = None,
    reorder: bool | None = None,
    directory: Path | None = None,
) -> tuple[Spec, Game, bool]:
    """(spec, game, hit): from the store when it has this exact spec, else
    parsed and compiled (``parse_spec`` errors propagate) and stored.
    ``directory``: the store's location (default :func:`store_dir`)."""
    backend = backend or default_backend()
    if reorder is None:
        reorder = default_reorder()
    if directory is None:
        directory = store_dir()
    k = ""
    if directory is not None:
        try:
            k = key(text, file, init, backend, reorder)
        except Exception:  # the sources cannot be read (an unusual install): no store
            directory = None
    if directory is not None:
        hit = load(directory / f"{k}.game", k, backend)
        if hit is not None:
            return hit[0], hit[1], True
    t0 = time.perf_counter()
    spec = parse_spec(text, file, init=init)
    t1 = time.perf_counter()
    game = compile_spec(spec, backend=backend, reorder=reorder)
    game.timings["parse"] = t1 - t0
    if directory is not None:
        t2 = time.perf_counter()
        if save(directory / f"{k}.game", k, spec, game):
            game.timings["store"] = time.perf_counter() - t2
    return spec, game, False


def save(path: Path, k: str, spec: Spec, game: Game) -> bool:
    """Write the entry atomically; False (and nothing written) when it cannot
    be (an OS error, or an AST nested too deep for pickle)."""
    table: list[tuple[str, int, int]] = []
    ids: dict[int, int] = {}
    roots = {f: _ref(getattr(game, f), table, ids) for f in _ONE}
    roots.update({f: [_ref(u, table, ids) for u in getattr(game, f)] for f in _MANY})
    bdd = game.bdd
    order = sorted(bdd.vars, key=bdd.level_of_var)
    entry = {"format": FORMAT, "key": k, "spec": spec, "order": order, "nodes": table, "roots": roots,
             "env_vars": game.env_vars, "sys_vars": game.sys_vars}
    try:
        payload = pickle.dumps(entry, protocol=pickle.HIGHEST_PROTOCOL)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=".tmp-", suffix=".part")
        try:
            with os.fdopen(fd, "wb") as f:
                f.write(_header(k, payload) + payload)
            os.replace(tmp, path)
        except BaseException:
            os.unlink(tmp)
            raise
        _evict(path.parent)
    except Exception:  # an OS error, or an AST too deep to pickle: just not stored
        return False
    return True


def _header(k: str, payload: bytes) -> bytes:
    return MAGIC + k.encode("ascii") + b" " + hashlib.sha256(payload).hexdigest().encode("ascii") + b"\n"


def _evict(directory: Path) -> None:
    """Keep the ``MAX_ENTRIES`` most recently used entries (a hit touches
    its entry), and drop temp files a killed process left an hour ago."""
    now = time.time()
    dated = []
    for p in directory.iterdir():
        try:
            mtime = p.stat().st_mtime
        except OSError:  # renamed or removed by another process meanwhile
            continue
        if p.name.endswith(".game"):
            dated.append((mtime, p))
        elif p.name.startswith(".tmp-") and p.name.endswith(".part") and mtime < now - 3600:
            p.unlink(missing_ok=True)
    dated.sort(reverse=True)
    for _, old in dated[MAX_ENTRIES:]:
        old.unlink(missing_ok=True)


def load(path: Path, k: str, backend: str) -> tuple[Spec, Game] | None:
    """The entry at ``path`` as (spec, game) in a fresh manager, or None."""
    try:
        if not stat.S_ISREG(os.stat(path).st_mode):
            return None  # (a FIFO or a device there would block or never end)
        data = path.read_bytes()
        end = data.find(b"\n")
        payload = data[end + 1:]
        if end < 0 or data[:end + 1] != _header(k, payload):
            return None  # not ours, another key, truncated or altered
        # The collector is paused while the entry's tens of thousands of
        # objects (none in a cycle) are made: with it on, its passes over a
        # large heap (the bench's: 3.4 ms instead of 1.4 ms) cost more than
        # unpickling them.
        collecting = gc.isenabled()
        gc.disable()
        try:
            entry = _Unpickler(io.BytesIO(payload)).load()
            if not isinstance(entry, dict) or entry.get("format") != FORMAT or entry.get("key") != k:
                return None
            out = _rebuild(entry, backend)
        finally:
            if collecting:
                gc.enable()
    except Exception:  # any unreadable entry is a miss; the spec is compiled instead
        return None
    try:
        os.utime(path)  # most recently used (see _evict)
    except OSError:
        pass
    return out


def _rebuild(entry: dict, backend: str) -> tuple[Spec, Game]:
    """The game of an entry; ValueError if it is not one ``save`` can have
    written (CUDD would crash on an ill-formed node table, not complain)."""
    order: list[str] = entry["order"]
    env_vars: list[VarBits] = entry["env_vars"]
    sys_vars: list[VarBits] = entry["sys_vars"]
    if sorted(order) != sorted(b for v in env_vars + sys_vars for b in v.bits + v.pbits):
        raise ValueError("the variable order does not match the variables")
    bdd = new_manager(backend)
    set_reordering(bdd, False)
    bdd.declare(*order)
    if backend_name(bdd) == "cudd":
        # As compile_spec does: a bit and its primed copy move together.
        # They are adjacent, but sifting may have put the primed one first.
        level = bdd.level_of_var
        for v in env_vars + sys_vars:
            for b, bp in zip(v.bits, v.pbits):
                bdd.group({b if level(b) < level(bp) else bp: 2})
    true = bdd.true
    nodes = [true, true]  # index 0 unused; 1 is the constant
    level_of = {v: i for i, v in enumerate(order)}
    levels = [len(order), len(order)]  # the constant lies below every variable
    find_or_add = bdd.find_or_add
    for var, lo, hi in entry["nodes"]:
        # Children first, then-edges regular (CUDD's canonical form), and
        # every child below its parent: what _ref writes.
        n = len(nodes)
        level = level_of[var]
        if not (0 < abs(lo) < n and 0 < hi < n and lo != hi and level < levels[abs(lo)] and level < levels[hi]):
            raise ValueError("ill-formed node table")
        low = nodes[lo] if lo > 0 else ~nodes[-lo]
        nodes.append(find_or_add(var, low, nodes[hi]))
        levels.append(level)

    def fn(r: int) -> Any:
        if not 0 < abs(r) < len(nodes):
            raise ValueError("a root outside the node table")
        return nodes[r] if r > 0 else ~nodes[-r]

    roots = entry["roots"]
    spec: Spec = entry["spec"]
    game = Game(
        bdd=bdd,
        spec=spec,
        env_vars=env_vars,
        sys_vars=sys_vars,
        x_bits=[b for v in env_vars for b in v.bits],
        y_bits=[b for v in sys_vars for b in v.bits],
        xp_bits=[b for v in env_vars for b in v.pbits],
        yp_bits=[b for v in sys_vars for b in v.pbits],
        **{f: fn(roots[f]) for f in _ONE},
        **{f: [fn(r) for r in roots[f]] for f in _MANY},
    )
    return spec, game


def game_digest(game: Game) -> str:
    """SHA-256 of what a game means: its variables (side, name, domain, bits),
    the bit order, and the initial conditions, transition relations, care
    sets and goals as canonical node tables.  Two specs whose texts differ
    but compile to the same functions (a spec and the same spec changed by
    an ``.edc``, written out) have the same digest when their bit order is
    the same; a differing order only makes them differ."""
    h = hashlib.sha256()
    bdd = game.bdd
    h.update(repr([(side, v.name, v.low, v.high, v.is_bool, v.bits, v.pbits) for side, vs in (("env", game.env_vars), ("sys", game.sys_vars))
                   for v in vs]).encode("utf-8", "surrogatepass"))
    h.update(repr(sorted(bdd.vars, key=bdd.level_of_var)).encode("utf-8", "surrogatepass"))
    table: list[tuple[str, int, int]] = []
    ids: dict[int, int] = {}
    roots = [_ref(getattr(game, f), table, ids) for f in ("env_init", "sys_init", "env_trans", "sys_trans",
                                                            "care", "care_next")]
    for f in ("env_goals", "sys_goals"):
        roots.append([_ref(u, table, ids) for u in getattr(game, f)])
    h.update(repr((roots, table)).encode("utf-8", "surrogatepass"))
    return h.hexdigest()


def _ref(u: Any, table: list[tuple[str, int, int]], ids: dict[int, int]) -> int:
    """Reference of ``u`` in ``table`` (adding its nodes, children first):
    1 is the constant true, -r the complement of r.  Iterative, since a
    BDD is as deep as there are bits."""
    stack = [u]
    while stack:
        f = stack[-1]
        r = ~f if f.negated else f
        if r.var is None or int(r) in ids:
            stack.pop()
            continue
        pending = [c for c in (r.low, r.high) if _regular_id(c) not in ids and c.var is not None]
        if pending:
            stack.extend(pending)
            continue
        stack.pop()
        table.append((r.var, _known(r.low, ids), _known(r.high, ids)))
        ids[int(r)] = len(table) + 1
    return _known(u, ids)


def _regular_id(f: Any) -> int:
    return int(~f if f.negated else f)


def _known(f: Any, ids: dict[int, int]) -> int:
    r = ~f if f.negated else f
    i = 1 if r.var is None else ids[int(r)]
    return -i if f.negated else i


def _sources() -> str:
    """Digest of the front end's and the compiler's source and grammar files."""
    return source_digest(("gr1patch.grammar", "gr1patch.compiler"))


def source_digest(packages: tuple[str, ...]) -> str:
    """SHA-256 of the ``.py`` and ``.lark`` files of ``packages``: a key part
    that makes another version of the code miss."""
    if packages not in _source_digests:
        h = hashlib.sha256()
        for package in packages:
            h.update(package.encode("utf-8") + b"\0")
            for entry in sorted(files(package).iterdir(), key=lambda p: p.name):
                if entry.name.endswith((".py", ".lark")):
                    h.update(entry.name.encode("utf-8") + b"\0" + entry.read_bytes())
        _source_digests[packages] = h.hexdigest()
    return _source_digests[packages]


def _classes(module: Any) -> set[str]:
    return {n for n, c in vars(module).items() if isinstance(c, type) and c.__module__ == module.__name__}


class _Unpickler(pickle.Unpickler):
    """Only the AST's own classes, diagnostics, VarBits and plain
    builtins, by their plain names: an entry cannot run code (a dotted name
    would reach through a module's globals, e.g. to ``eval``)."""

    _ALLOWED = {
        "builtins": {"frozenset", "set", "tuple", "list", "dict", "int", "str", "bool"},
        "gr1patch.grammar.ast": _classes(ast),
        "gr1patch.grammar.errors": {"Diagnostic"},  # the spec's warnings
        "gr1patch.compiler.game": {"VarBits"},
    }

    def find_class(self, module: str, name: str) -> Any:
        if name in self._ALLOWED.get(module, ()):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"{module}.{name} is not allowed in a stored game")
