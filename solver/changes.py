"""Game edge changes (.edc commands) applied to a compiled game: phi -> phi'.

FORMATS.md section 2: ``restrict S1 S2`` removes an edge (``TRANS & !(S1 &
S2')``), ``relax S1 S2`` adds one (``TRANS | (S1 & S2')``), ``blocksys V``
and ``blockenv V`` forbid entering V.  The per-conjunct lists are kept in
step (a relaxed edge is added to every conjunct: ``(/\\ p) | e == /\\ (p | e)``)
so the patcher can still drop the conjuncts that do not matter on N.  They
are kept lazily (:class:`Parts`): a change costs a few BDD operations on the
whole TRANS, never one per conjunct, so patching a large world stays cheap.

:class:`StateCoder` holds what the patcher needs per manager and variable
layout (cubes of values and states, enumeration of state sets), cached and
shared between a game and its changed games.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Iterable, Iterator

from gr1patch.compiler import Game
from gr1patch.compiler.bdd import MintermEnumerator
from gr1patch.grammar.ast import EdgeChanges


class Parts(Sequence):
    """A TRANS conjunct list of a changed game: ``base`` with every conjunct
    or-ed with ``relaxed`` (None: not relaxed), then ``extra`` appended.

    Nothing is copied or computed until an item is read.
    """

    def __init__(self, base: Sequence, relaxed: Any = None, extra: tuple = ()):
        self.base, self.relaxed, self.extra = base, relaxed, tuple(extra)

    def __len__(self) -> int:
        return len(self.base) + len(self.extra)

    def __getitem__(self, k):  # type: ignore[override]
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(len(self)))]
        n = len(self.base)
        if k < 0:
            k += len(self)
        if not 0 <= k < len(self):
            raise IndexError(k)
        if k >= n:
            return self.extra[k - n]
        p = self.base[k]
        return p if self.relaxed is None else p | self.relaxed

    def __iter__(self) -> Iterator[Any]:
        for p in self.base:
            yield p if self.relaxed is None else p | self.relaxed
        yield from self.extra

    def relax(self, edge: Any) -> "Parts":
        """Every conjunct or-ed with ``edge`` (``(/\\ p) | e == /\\ (p | e)``)."""
        relaxed = edge if self.relaxed is None else self.relaxed | edge
        return Parts(self.base, relaxed, tuple(p | edge for p in self.extra))

    def append(self, p: Any) -> "Parts":
        return Parts(self.base, self.relaxed, self.extra + (p,))


def _parts(u: Sequence) -> Parts:
    return u if isinstance(u, Parts) else Parts(u)


class StateCoder:
    """Cubes of values and states, state sets and their enumeration, for one
    manager and variable layout (shared by a game and its changed games)."""

    MAX_CUBES = 1 << 17
    SMALL_SET = 64

    def __init__(self, game: Game):
        self.bdd = game.bdd
        self.true, self.false = game.bdd.true, game.bdd.false
        self.vars = game.variables
        # The game's own per-variable value cubes (Game.state_cube), which
        # the nominal synthesis has filled for every state it visited.
        self._value_cubes = game._value_cubes
        self._values: dict[tuple[int, frozenset], Any] = {}
        self._cubes: dict[tuple[tuple[int, ...], bool], Any] = {}
        self.cur_bits = game.x_bits + game.y_bits
        self._enum: MintermEnumerator | None = None
        # (offset, mask, low) per variable in a code over cur_bits
        fields, off = [], 0
        for v in self.vars:
            fields.append((off, (1 << len(v.bits)) - 1, v.low))
            off += len(v.bits)
        self.fields = fields

    def value_cube(self, k: int, value: int, primed: bool = False) -> Any:
        table = self._value_cubes[primed][k]
        u = table.get(value)
        if u is None:
            v = self.vars[k]
            code = value - v.low
            bits = v.pbits if primed else v.bits
            u = table[value] = self.bdd.cube({b: bool((code >> i) & 1) for i, b in enumerate(bits)})
        return u

    def cube(self, state: tuple[int, ...], primed: bool = False) -> Any:
        """The minterm of a full state (ENV then SYS values), cached."""
        key = (state, primed)
        u = self._cubes.get(key)
        if u is None:
            u = self.true
            tables = self._value_cubes[primed]
            for k in range(len(state) - 1, -1, -1):
                c = tables[k].get(state[k])
                u = (self.value_cube(k, state[k], primed) if c is None else c) & u
            if len(self._cubes) >= self.MAX_CUBES:
                self._cubes.clear()
            self._cubes[key] = u
        return u

    def _value_set(self, k: int, values: frozenset) -> Any:
        key = (k, values)
        u = self._values.get(key)
        if u is None:
            u = self.false
            for x in values:
                u = u | self.value_cube(k, x)
            self._values[key] = u
        return u

    def states_bdd(self, states: Iterable[tuple[int, ...]]) -> Any:
        """The set of ``states`` as a BDD.

        A neighbourhood is usually a product ("9 robot cells x every
        obstacle position"): the states are split into a product of a set of
        prefixes and a set of suffixes wherever they are one (checked from
        the value sets, cheap), and each factor that is not a product is
        built bottom-up over a trie with equal suffix sets shared
        (hash-consing), so the cost is a few BDD operations per distinct
        factor, not one cube per state.  Up to ``SMALL_SET`` states, the
        cubes of the states (cached, and mostly built already for the nodes
        they belong to) are or-ed instead: 3x cheaper for so few."""
        n = len(self.vars)
        distinct = set(states)
        if not distinct:
            return self.false
        if n == 0:
            return self.true
        if len(distinct) <= self.SMALL_SET:
            u = self.false
            for s in distinct:
                u = u | self.cube(s)
            return u
        return self._factor(distinct, 0)

    def _factor(self, states: set[tuple[int, ...]], k0: int) -> Any:
        """``states``: tuples of the values of variables k0, k0+1, ..."""
        width = len(next(iter(states)))
        if width == 1:
            return self._value_set(k0, frozenset(s[0] for s in states))
        for cut in range(1, width):
            prefixes = {s[:cut] for s in states}
            if len(states) % len(prefixes):
                continue
            suffixes = {s[cut:] for s in states}
            if len(prefixes) * len(suffixes) == len(states):
                return self._factor(prefixes, k0) & self._factor(suffixes, k0 + cut)
        return self._trie(states, k0, width)

    def _trie(self, states: set[tuple[int, ...]], k0: int, width: int) -> Any:
        # level k: prefix of length k -> {value at k: child id}
        ids: dict[Any, int] = {}
        bdds: list[Any] = [self.true]
        level: dict[tuple[int, ...], dict[int, int]] = {}
        for s in states:
            level.setdefault(s[:-1], {})[s[-1]] = 0
        for k in range(width - 1, -1, -1):
            up: dict[tuple[int, ...], dict[int, int]] = {}
            for prefix, children in level.items():
                by_child: dict[int, list[int]] = {}
                for value, child in children.items():
                    by_child.setdefault(child, []).append(value)
                key = (k, frozenset((c, frozenset(vs)) for c, vs in by_child.items()))
                j = ids.get(key)
                if j is None:
                    u = self.false
                    for c, vs in by_child.items():
                        u = u | (self._value_set(k0 + k, frozenset(vs)) & bdds[c])
                    j = ids[key] = len(bdds)
                    bdds.append(u)
                if k == 0:
                    return bdds[j]
                up.setdefault(prefix[:-1], {})[prefix[-1]] = j
            level = up
        raise AssertionError("unreachable")

    def states(self, u: Any) -> list[tuple[int, ...]]:
        """The states of ``u`` (over current bits, inside the domain), unsorted."""
        if u == self.false:
            return []
        if self._enum is None:
            self._enum = MintermEnumerator(self.bdd, self.cur_bits)
        fields = self.fields
        return [tuple(low + ((c >> off) & mask) for off, mask, low in fields) for c in self._enum.codes(u)]


def coder(game: Game) -> StateCoder:
    """The game's StateCoder (created once, shared with its changed games)."""
    c = game.__dict__.get("_state_coder")
    if c is None:
        c = game.__dict__["_state_coder"] = StateCoder(game)
    return c


def neighbourhood_bdd(game: Game, changes: EdgeChanges) -> Any:
    """The neighbourhood N of an .edc file as a set of states."""
    return coder(game).states_bdd(changes.neighbourhood)


def apply_changes(game: Game, changes: EdgeChanges) -> Game:
    """The modified game phi' (same manager, same goals, changed TRANS)."""
    c = coder(game)
    env_t, sys_t = game.env_trans, game.sys_trans
    env_parts, sys_parts = _parts(game.env_trans_parts), _parts(game.sys_trans_parts)
    for ch in changes.changes:
        if ch.command in ("restrict", "relax"):
            src = c.cube(ch.source)
            if ch.env_move:
                edge = src & game.env_cube(ch.target, primed=True)
            else:
                edge = src & c.cube(ch.target, primed=True)
            if ch.command == "restrict":
                if ch.env_move:
                    env_t &= ~edge
                    env_parts = env_parts.append(~edge)
                else:
                    sys_t &= ~edge
                    sys_parts = sys_parts.append(~edge)
            elif ch.env_move:
                env_t |= edge
                env_parts = env_parts.relax(edge)
            else:
                sys_t |= edge
                sys_parts = sys_parts.relax(edge)
        elif ch.command == "blocksys":
            forbidden = game.sys_cube(ch.target, primed=True)
            sys_t &= ~forbidden
            sys_parts = sys_parts.append(~forbidden)
        elif ch.command == "blockenv":
            forbidden = game.env_cube(ch.target, primed=True)
            env_t &= ~forbidden
            env_parts = env_parts.append(~forbidden)
        else:
            raise ValueError(f"unknown edge change {ch.command!r}")
    changed = replace(
        game,
        env_trans=env_t,
        sys_trans=sys_t,
        env_trans_parts=env_parts,
        sys_trans_parts=sys_parts,
        timings={},
    )
    changed.__dict__["_state_coder"] = c
    changed._value_cubes = game._value_cubes  # same manager and bits
    if "_eq" in game.__dict__ and changed.__dict__.get("_eq", 0) is None:
        changed._eq = game._eq  # same manager and bits: the renaming relation is shared
    return changed
