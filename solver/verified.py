"""A record of the strategy files that passed the full check (Theorem 3 and
Definition 1), so that ``gr1patch patch`` need not check its input again.

``patch`` relies on a valid input: it checks its output only where the
patch can have changed it (``verify_local``), which is sound only when the
input was winning.  So it verifies the input in full first, and on a big
world that is most of the command (1024x1024 corpus gridworld: 35 s of
46 s).  A strategy file that ``gr1patch verify``, ``gr1patch synth
--verify`` or an earlier ``gr1patch patch`` accepted is recorded here, and
``patch`` takes a recorded input as verified.  Chained patches (the output
of one is the input of the next) then never pay the full check after the
first.

**Key.**  A SHA-256 of this record's version, a digest of the source of
``grammar/``, ``compiler/``, ``solver/`` and ``cli/`` (another version of
the code misses), the initial-condition interpretation, the game's digest
(``compiler.store.game_digest``: its variables, bit order and functions,
not its text) and the exact strategy text: everything the verdict depends
on, and no file name.  Keying on the game rather than the spec text is
what lets a chain hit: ``patch`` checks its output against SPEC changed by
the ``.edc``, and the next ``patch`` reads it with the changed spec written
out as a file, another text for the same game.  Any edit of the strategy,
a spec that means another game, another ``--init`` or another gr1patch is
a miss.

**Entry.**  An empty file named by the key in ``verified/`` under the store
of compiled games (``compiler.store.store_dir``); ``GR1PATCH_CACHE=off``
turns both off.  A hit touches its entry; the ``MAX_ENTRIES`` most recently
used are kept.  Whoever can write that directory can plant an entry, as
they can plant a compiled game: the trust is the same as the store's.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

from gr1patch.compiler.store import game_digest, source_digest, store_dir
from gr1patch.grammar.ast import InitMode
from gr1patch.solver.realizability import one_side_mode

VERSION = 2
MAX_ENTRIES = 1000
_CODE = ("gr1patch.grammar", "gr1patch.compiler", "gr1patch.solver", "gr1patch.cli")


def _entry(game: Any, init: InitMode, strategy_text: str, directory: Path | None) -> Path | None:
    """The entry's path for this key (see the module docstring), or None with no store."""
    directory = store_dir() if directory is None else directory
    if directory is None:
        return None
    try:
        h = hashlib.sha256()
        # Under ONE_SIDE_INIT the initial check also reads which INIT
        # section was written (``SYSINIT:;`` and ``SYSINIT: True;`` compile
        # to one game but ask for different initial nodes).
        for part in (str(VERSION), source_digest(_CODE), "GR(1)", init.value, one_side_mode(game),
                     game_digest(game)):
            h.update(part.encode("utf-8", "surrogatepass") + b"\0")
        h.update(strategy_text.encode("utf-8", "surrogatepass"))
    except Exception:  # the sources cannot be read (an unusual install): no record
        return None
    return directory / "verified" / h.hexdigest()


def record(game: Any, init: InitMode, strategy_text: str, directory: Path | None = None) -> bool:
    """Note that ``strategy_text`` is a winning strategy with a Definition 1
    annotation for the GR(1) ``game`` under ``init``; call it only after the
    full check (or an incremental one of a patch of a verified input) said
    so.  False when it cannot be noted (no store, an OS error)."""
    path = _entry(game, init, strategy_text, directory)
    if path is None:
        return False
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
        _evict(path.parent)
    except OSError:
        return False
    return True


def recorded(game: Any, init: InitMode, strategy_text: str, directory: Path | None = None) -> bool:
    """Whether ``record`` noted this strategy text for this game (or one that
    means the same) and ``init``."""
    path = _entry(game, init, strategy_text, directory)
    if path is None:
        return False
    try:
        os.utime(path)
    except OSError:  # no entry (or an unwritable store: then it is a miss too)
        return False
    return True


def _evict(directory: Path) -> None:
    """Keep the ``MAX_ENTRIES`` most recently used entries."""
    dated = []
    for p in directory.iterdir():
        try:
            dated.append((p.stat().st_mtime, p))
        except OSError:  # removed by another process meanwhile
            continue
    if len(dated) > MAX_ENTRIES:
        dated.sort(reverse=True)
        for _, old in dated[MAX_ENTRIES:]:
            old.unlink(missing_ok=True)
