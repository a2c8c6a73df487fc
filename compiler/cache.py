"""A small in-process cache of compiled games, keyed by the spec's text.

Patching right after synthesis (the paper's online robot, the bench) would
otherwise parse and compile the same specification twice, and parsing plus
compiling costs as much as the whole local patch.  The key is a SHA-256 of
the exact text with the file name, init interpretation, backend and reordering choice,
so any edit of the file is a miss; games are never mutated by the solver
(changed games are copies sharing the manager), so sharing one is safe.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

from gr1patch.grammar import parse_spec
from gr1patch.grammar.ast import InitMode, Spec

from .game import Game, compile_spec

CAPACITY = 8
_cache: "OrderedDict[tuple, tuple[Spec, Game]]" = OrderedDict()


def compile_text(
    text: str,
    file: str = "<string>",
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    backend: str | None = None,
    reorder: bool | None = None,
) -> tuple[Spec, Game]:
    """(spec, game) of a spec text, parsed and compiled at most once per process."""
    key = _key(text, file, init, backend, reorder)
    hit = _cache.get(key)
    if hit is not None:
        _cache.move_to_end(key)
        return hit
    spec = parse_spec(text, file, init=init)
    game = compile_spec(spec, backend=backend, reorder=reorder)
    entry = _cache[key] = (spec, game)
    while len(_cache) > CAPACITY:
        _cache.popitem(last=False)
    return entry


def forget(
    text: str,
    file: str = "<string>",
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    backend: str | None = None,
    reorder: bool | None = None,
) -> None:
    """Drop the entry of this text, if any: the next ``compile_text`` compiles it anew."""
    _cache.pop(_key(text, file, init, backend, reorder), None)


def clear() -> None:
    _cache.clear()


def _key(text: str, file: str, init: InitMode, backend: str | None, reorder: bool | None) -> tuple:
    return (hashlib.sha256(text.encode("utf-8")).hexdigest(), file, init, backend, reorder)
