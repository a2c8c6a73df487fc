"""Game edge changes (.edc commands) applied to a compiled game: phi -> phi'.

FORMATS.md section 2: ``restrict S1 S2`` removes an edge (``TRANS & !(S1 &
S2')``), ``relax S1 S2`` adds one (``TRANS | (S1 & S2')``), ``blocksys V``
and ``blockenv V`` forbid entering V.  The per-conjunct lists are kept in
step (a relaxed edge is added to every conjunct: ``(/\\ p) | e == /\\ (p | e)``)
so the patcher can still drop the conjuncts that do not matter on N.
"""

from __future__ import annotations

from dataclasses import replace
from functools import reduce
from typing import Any

from gr1patch.compiler import Game
from gr1patch.grammar.ast import EdgeChanges


def neighbourhood_bdd(game: Game, changes: EdgeChanges) -> Any:
    """The neighbourhood N of an .edc file as a set of states."""
    return reduce(lambda a, s: a | game.state_cube(s), changes.neighbourhood, game.false)


def apply_changes(game: Game, changes: EdgeChanges) -> Game:
    """The modified game phi' (same manager, same goals, changed TRANS)."""
    env_t, sys_t = game.env_trans, game.sys_trans
    env_parts, sys_parts = list(game.env_trans_parts), list(game.sys_trans_parts)
    for c in changes.changes:
        if c.command in ("restrict", "relax"):
            src = game.state_cube(c.source)
            if c.env_move:
                edge = src & game.env_cube(c.target, primed=True)
            else:
                edge = src & game.state_cube(c.target, primed=True)
            if c.command == "restrict":
                if c.env_move:
                    env_t &= ~edge
                    env_parts.append(~edge)
                else:
                    sys_t &= ~edge
                    sys_parts.append(~edge)
            elif c.env_move:
                env_t |= edge
                env_parts = [p | edge for p in env_parts]
            else:
                sys_t |= edge
                sys_parts = [p | edge for p in sys_parts]
        elif c.command == "blocksys":
            forbidden = game.sys_cube(c.target, primed=True)
            sys_t &= ~forbidden
            sys_parts.append(~forbidden)
        elif c.command == "blockenv":
            forbidden = game.env_cube(c.target, primed=True)
            env_t &= ~forbidden
            env_parts.append(~forbidden)
        else:
            raise ValueError(f"unknown edge change {c.command!r}")
    return replace(
        game,
        env_trans=env_t,
        sys_trans=sys_t,
        env_trans_parts=env_parts,
        sys_trans_parts=sys_parts,
        timings={},
    )
