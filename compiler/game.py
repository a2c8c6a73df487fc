"""Lower a ``Spec`` to a symbolic game: bit-blasting, BDDs, encode/decode.

Variable order: env variables before sys, in declaration order; each bit is
declared right next to its primed copy (measured about twice as fast on the
gridworlds as all-current-then-all-primed).  An integer ``x [lo,hi]`` is
stored as ``x - lo`` in ``max(1, ceil(log2(hi-lo+1)))`` bits, least
significant bit first; codes above ``hi - lo`` are not states.  They are
excluded the way gr1c does it: the domain constraint is conjoined to the
initial conditions and to ENVTRANS (env variables, current and next) and
SYSTRANS (sys variables, current and next), and every state set the solver
computes lies inside ``care``.

BDDs are built from the AST with BDD operations (never through expression
strings), folding ``&``/``|`` chains iteratively.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from functools import reduce
from itertools import chain
from typing import Any, Callable, Iterable, Iterator

from gr1patch.grammar.ast import (
    Binary,
    Cmp,
    Const,
    Expr,
    Nary,
    Not,
    Spec,
    Var,
    Variable,
    fold,
    walk,
)

from .bdd import MintermEnumerator, and_exists, backend_name, default_reorder, new_manager, set_reordering


@dataclass
class VarBits:
    """A spec variable and its bits (LSB first), current and primed."""

    name: str
    low: int
    high: int
    bits: list[str]
    pbits: list[str]
    is_bool: bool = False

    def values(self) -> range:
        return range(self.low, self.high + 1)


@dataclass
class Game:
    """The symbolic game of a spec (see module docstring for the encoding)."""

    bdd: Any
    spec: Spec
    env_vars: list[VarBits]
    sys_vars: list[VarBits]
    env_init: Any
    sys_init: Any
    env_trans: Any
    sys_trans: Any
    env_trans_parts: list[Any]
    sys_trans_parts: list[Any]
    env_goals: list[Any]
    sys_goals: list[Any]
    care: Any
    care_next: Any
    x_bits: list[str]
    y_bits: list[str]
    xp_bits: list[str]
    yp_bits: list[str]
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def variables(self) -> list[VarBits]:
        return self.env_vars + self.sys_vars

    @property
    def backend(self) -> str:
        return backend_name(self.bdd)

    @property
    def true(self) -> Any:
        return self.bdd.true

    @property
    def false(self) -> Any:
        return self.bdd.false

    def restrict(self, u: Any, assignment: dict[str, bool]) -> Any:
        """Cofactor of ``u`` by a (possibly empty) bit assignment."""
        return self.bdd.let(assignment, u) if assignment else u

    def prime(self, u: Any) -> Any:
        """``u`` with every current bit renamed to its primed copy."""
        eq = self._equal_bits()
        if eq is None:
            return self.bdd.let(self._prime_map, u)
        return and_exists(self.bdd, u, eq, self._cur_bits)

    def unprime(self, u: Any) -> Any:
        """``u`` with every primed bit renamed to its current copy."""
        eq = self._equal_bits()
        if eq is None:
            return self.bdd.let(self._unprime_map, u)
        return and_exists(self.bdd, u, eq, self._next_bits)

    def _equal_bits(self) -> Any:
        """The conjunction of ``b <-> b'`` over all bits (cudd renaming), or None (use ``let``).

        Renaming by relational product with this relation,
        ``prime(u) = exists cur. u & (cur <-> next)``, goes through CUDD's
        global computed table, so renaming the slowly changing fixpoint
        iterates reuses earlier work; dd's ``let`` (CUDD's permute or vector
        compose) starts from scratch on every call: it was 75% of the
        fixpoint time on the 512x512 gridworld, and this 10 times cheaper.
        Small when each bit sits near its primed copy; if the order has
        pulled them apart (the relation is large), ``let`` is used.
        """
        if self._eq is None:
            if backend_name(self.bdd) != "cudd":
                self._eq = False
            else:
                bdd = self.bdd
                eq = bdd.true
                for a, b in zip(reversed(self._cur_bits), reversed(self._next_bits)):
                    eq &= bdd.apply("equiv", bdd.var(a), bdd.var(b))
                self._eq = eq if eq.dag_size <= 8 * max(1, len(self._cur_bits)) + 2 else False
        return None if self._eq is False else self._eq

    def __post_init__(self) -> None:
        cur = self.x_bits + self.y_bits
        nxt = self.xp_bits + self.yp_bits
        self._prime_map = dict(zip(cur, nxt))
        self._unprime_map = dict(zip(nxt, cur))
        self._cur_bits, self._next_bits = cur, nxt
        self._eq: Any = None
        # (offset, mask, low) per variable: a code over xp_bits + yp_bits
        # is every variable's bits, LSB first, in ENV-then-SYS order.
        fields, off = [], 0
        for v in self.variables:
            fields.append((off, (1 << len(v.bits)) - 1, v.low))
            off += len(v.bits)
        self._code_fields = fields
        # Per primed flag and variable, value -> the cube of that value; a
        # state's cube is then a few ANDs of cached cubes (it is built for
        # every node by synthesis and verify, and bdd.cube of a whole
        # assignment costs several times more).
        self._value_cubes: dict[bool, list[dict[int, Any]]] = {
            primed: [{} for _ in self.variables] for primed in (False, True)
        }

    def successor_chooser(self) -> Callable[[Any, Any], list[tuple[int, ...]]]:
        """A function ``choose(moves, prefer)``: one next state per env move.

        ``moves`` is a relation over primed bits (env' and sys'); the result
        has, for every env' of ``moves``, one full next state (ENV then SYS
        values) inside ``moves``: the one in ``prefer`` (a subset of
        ``moves``, or None) when there is one, else the least sys' in the
        variable order.  Unsorted.  It walks the BDDs in Python (no BDD
        operations, no dict per minterm) and reads the variable order once:
        keep reordering off while using it, and call ``choose.clear()`` when
        done (its memo holds BDD nodes).
        """
        enum = MintermEnumerator(self.bdd, self.xp_bits + self.yp_bits)
        chosen = set(self.yp_bits)
        fields = self._code_fields
        false = self.bdd.false

        decoded: dict[int, tuple[int, ...]] = {}

        def decode(c: int) -> tuple[int, ...]:
            t = decoded.get(c)
            if t is None:
                t = decoded[c] = tuple(low + ((c >> off) & mask) for off, mask, low in fields)
            return t

        def choose(moves: Any, prefer: Any = None) -> list[tuple[int, ...]]:
            m = enum.choices(moves, chosen)
            if prefer is not None and prefer != false:
                m.update(enum.choices(prefer, chosen))
            return [decode(c) for c in m.values()]

        choose.clear = enum.clear  # type: ignore[attr-defined]
        return choose

    # -- states ------------------------------------------------------------

    def _assign(self, vars_: Iterable[VarBits], values: Iterable[int], primed: bool) -> dict[str, bool]:
        out: dict[str, bool] = {}
        for v, value in zip(vars_, values):
            code = value - v.low
            for k, b in enumerate(v.pbits if primed else v.bits):
                out[b] = bool((code >> k) & 1)
        return out

    def state_assignment(self, state: tuple[int, ...], primed: bool = False) -> dict[str, bool]:
        """Bit assignment of a full state (ENV then SYS values)."""
        return self._assign(self.variables, state, primed)

    def state_cube(self, state: tuple[int, ...], primed: bool = False) -> Any:
        tables = self._value_cubes[primed]
        variables = self.variables
        u = self.bdd.true
        for k, value in enumerate(state):
            table = tables[k]
            c = table.get(value)
            if c is None:
                c = table[value] = self.bdd.cube(self._assign((variables[k],), (value,), primed))
            u &= c
        return u

    def env_cube(self, env: tuple[int, ...], primed: bool = False) -> Any:
        return self.bdd.cube(self._assign(self.env_vars, env, primed))

    def sys_cube(self, sys: tuple[int, ...], primed: bool = False) -> Any:
        return self.bdd.cube(self._assign(self.sys_vars, sys, primed))

    def _decode(self, vars_: list[VarBits], assignment: dict[str, bool], primed: bool) -> tuple[int, ...]:
        out = []
        for v in vars_:
            code = 0
            for k, b in enumerate(v.pbits if primed else v.bits):
                if assignment.get(b, False):
                    code |= 1 << k
            out.append(v.low + code)
        return tuple(out)

    def decode(self, assignment: dict[str, bool], primed: bool = False) -> tuple[int, ...]:
        """Full state (ENV then SYS values) from a bit assignment."""
        return self._decode(self.variables, assignment, primed)

    def decode_env(self, assignment: dict[str, bool], primed: bool = False) -> tuple[int, ...]:
        return self._decode(self.env_vars, assignment, primed)

    def decode_sys(self, assignment: dict[str, bool], primed: bool = False) -> tuple[int, ...]:
        return self._decode(self.sys_vars, assignment, primed)

    def states(self, u: Any) -> Iterator[tuple[int, ...]]:
        """The states of a BDD over current bits, in the manager's order."""
        for a in self.bdd.pick_iter(u & self.care, care_vars=self.x_bits + self.y_bits):
            yield self.decode(a)

    def env_moves(self, state: tuple[int, ...]) -> list[tuple[int, ...]]:
        """Env values the environment may move to from ``state``, sorted."""
        moves = self.restrict(self.env_trans, self.state_assignment(state))
        return sorted(
            self.decode_env(a, primed=True)
            for a in self.bdd.pick_iter(moves, care_vars=self.xp_bits)
        )

    def count(self, u: Any) -> int:
        """Number of states in a BDD over current bits (domain values only)."""
        n = len(self.x_bits) + len(self.y_bits)
        return int(round(self.bdd.count(u & self.care, nvars=n))) if n else int(u != self.false)

    def state_names(self) -> list[str]:
        return [v.name for v in self.variables]


def _comparator_lt(bdd: Any, bits: list[str], c: int) -> Any:
    """``code < c`` for an unsigned code stored in ``bits`` (LSB first)."""
    if c <= 0:
        return bdd.false
    if c >= 1 << len(bits):
        return bdd.true
    r = bdd.false
    for k, b in enumerate(bits):
        x = bdd.var(b)
        r = (~x | r) if (c >> k) & 1 else (~x & r)
    return r


def _compare(bdd: Any, v: VarBits, primed: bool, op: str, value: int) -> Any:
    bits = v.pbits if primed else v.bits
    c = value - v.low
    if op == "=":
        if c < 0 or c >= 1 << len(bits):
            return bdd.false
        return bdd.cube({b: bool((c >> k) & 1) for k, b in enumerate(bits)})
    if op == "!=":
        return ~_compare(bdd, v, primed, "=", value)
    if op == "<":
        return _comparator_lt(bdd, bits, c)
    if op == "<=":
        return _comparator_lt(bdd, bits, c + 1)
    if op == ">":
        return ~_comparator_lt(bdd, bits, c + 1)
    if op == ">=":
        return ~_comparator_lt(bdd, bits, c)
    raise ValueError(f"unknown comparison {op!r}")


class _OrderGaveOut(Exception):
    """(auto reordering only) a BDD passed ``AUTO_REORDER_LIMIT`` nodes in
    the declared order: the compile starts over in another."""


@dataclass
class _Watch:
    """The size watch of ``reorder=None``: called on the running result of
    every ``&``/``|`` chain, from a TRANS conjunct's subformulas to the
    conjunction of the conjuncts, so a blow-up inside one conjunct
    (``[](c1 & ... & c50)``) is caught as early as one across conjuncts.
    Past ``limit`` nodes: ``_OrderGaveOut``, or with ``dynamic_at_limit``
    dynamic reordering on (the BDDs sifted once).  ``limit=None``: off."""

    bdd: Any
    limit: int | None
    dynamic_at_limit: bool
    dynamic: bool = False

    def chain(self, op: Callable[[Any, Any], Any], first: Any, rest: Iterable[Any]) -> Any:
        u = first
        if self.limit is None or self.dynamic:
            for v in rest:
                u = op(u, v)
            return u
        next_check = 0
        for i, v in enumerate(rest):
            u = op(u, v)
            if self.dynamic or i < next_check:
                continue
            size = u.dag_size
            if size > self.limit:
                if not self.dynamic_at_limit:
                    raise _OrderGaveOut
                set_reordering(self.bdd, True)
                self.bdd.reorder()
                self.dynamic = True
            # Far below the limit, the size is not measured after every
            # operand (5% of a paper gridworld's compile): the blow-ups this
            # guards against about double it per operand, so skip the
            # doublings left.
            next_check = i + max(1, min(16, (self.limit // max(size, 1)).bit_length() - 1))
        return u


def _and(a: Any, b: Any) -> Any:
    return a & b


def _or(a: Any, b: Any) -> Any:
    return a | b


class _Lowering:
    """Expression -> BDD for one game's variables, ``&``/``|`` chains
    under ``watch``."""

    def __init__(self, bdd: Any, variables: dict[str, VarBits], watch: _Watch):
        self.bdd = bdd
        self.vars = variables
        self.watch = watch

    def leaf(self, e: Expr) -> Any:
        if isinstance(e, Const):
            return self.bdd.true if e.value else self.bdd.false
        if isinstance(e, Var):
            v = self.vars[e.name]
            if v.is_bool:
                return self.bdd.var(v.pbits[0] if e.primed else v.bits[0])
            # Checks reject bare integers; read one as "non-zero" defensively.
            return _compare(self.bdd, v, e.primed, "!=", 0)
        if isinstance(e, Cmp):
            return _compare(self.bdd, self.vars[e.name], e.primed, e.op, e.value)
        raise TypeError(f"not a leaf: {e!r}")

    def node(self, e: Expr, args: list[Any]) -> Any:
        if isinstance(e, Not):
            return ~args[0]
        if isinstance(e, Nary):
            return self.watch.chain(_and if e.op == "&" else _or, args[0], args[1:])
        if isinstance(e, Binary):
            if e.op == "->":
                return self.bdd.apply("implies", args[0], args[1])
            return self.bdd.apply("equiv", args[0], args[1])
        raise TypeError(f"not an inner node: {e!r}")

    def __call__(self, e: Expr | None) -> Any:
        if e is None:
            return self.bdd.true
        return fold(e, self.leaf, self.node)


def _declare(bdd: Any, variables: tuple[Variable, ...]) -> list[VarBits]:
    """The variables' bits, each declared next to its primed copy (a bit
    declared already keeps its place)."""
    out = []
    for v in variables:
        bits = [f"{v.name}@{k}" for k in range(v.nbits)]
        pbits = [b + "'" for b in bits]
        for b, bp in zip(bits, pbits):
            bdd.declare(b, bp)
        out.append(VarBits(v.name, v.low, v.high, bits, pbits, v.is_bool))
    return out


def _appearance_order(spec: Spec) -> list[Variable]:
    """The variables in the order they first appear in the clauses of the
    spec (the ``&`` operands of each TRANS conjunct, initial condition and
    goal), the clauses taken from the fewest variables to the most, ties in
    the spec's order (ENVTRANS, SYSTRANS, initial conditions, goals); the
    variables that appear nowhere last, as declared.  Taking the small
    clauses first keeps the pairs of ``[]((e0' -> s0') & (e1' -> s1') &
    ...)`` adjacent even when an earlier clause names every env variable
    (``ENVTRANS: [](e0' | e1' | ...)``), which in plain order of appearance
    put all of them first: the declared order again."""
    clauses: list[list[str]] = []
    for e in chain(spec.env_trans, spec.sys_trans, (f for f in (spec.env_init, spec.sys_init) if f is not None),
                   spec.env_goals, spec.sys_goals):
        stack = [e]
        while stack:
            cur = stack.pop()
            if isinstance(cur, Nary) and cur.op == "&":
                stack.extend(reversed(cur.args))
                continue
            names: dict[str, None] = {}
            for node in walk(cur):
                if isinstance(node, (Var, Cmp)):
                    names.setdefault(node.name, None)
            clauses.append(list(names))
    seen: dict[str, None] = {}
    for names in sorted(clauses, key=len):
        for n in names:
            seen.setdefault(n, None)
    by_name = {v.name: v for v in spec.variables}
    return [by_name[n] for n in seen if n in by_name] + [v for v in spec.variables if v.name not in seen]


def _domain(bdd: Any, vars_: list[VarBits], primed: bool) -> Any:
    u = bdd.true
    for v in vars_:
        if v.high - v.low + 1 < 1 << len(v.bits):
            u &= _compare(bdd, v, primed, "<=", v.high)
    return u


def conjoin(bdd: Any, parts: Iterable[Any]) -> Any:
    return reduce(lambda a, b: a & b, parts, bdd.true)


# ``reorder=None`` on cudd (see ``compile_spec``): sift once after
# compiling, and keep the new order only if it shrinks ENVTRANS + SYSTRANS
# at least this many times (the 1024x1024 corpus gridworld: 1,076 -> 538
# nodes, but its fixpoint 6 s -> 344 s in the sifted order; 1troll: 789 ->
# 198 and no faster).
AUTO_REORDER_GAIN = 4.0


# ``reorder=None``: when a BDD built while compiling in the declared order
# (a TRANS conjunct, one of its ``&``/``|`` chains, the conjunction of the
# conjuncts, a goal) passes this many nodes, the compile starts over
# with the variables in their order of first appearance (``_appearance_order``),
# and if it passes them again, dynamic reordering goes on from there (and the
# order it finds is kept).  Pairs like ``[](r_i' -> g_i')``, ENV declared
# before SYS, double the conjunction with each pair in the declared order:
# 30 such pairs did not compile in 100 s and 3 GB; in the order of
# appearance the relation is linear in the pairs.  No corpus spec comes
# near the limit (the largest, jit/2trolls's SYSTRANS: 19,624 nodes).
AUTO_REORDER_LIMIT = 100_000


def _sift_if_much_smaller(bdd: Any, env_trans: Any, sys_trans: Any, gain: float = AUTO_REORDER_GAIN) -> bool:
    """One sifting pass; back to the order before it unless ENVTRANS +
    SYSTRANS shrank ``gain`` times."""
    before = env_trans.dag_size + sys_trans.dag_size
    declared = dict(bdd.var_levels)
    bdd.reorder()
    after = env_trans.dag_size + sys_trans.dag_size
    if after * gain <= before:
        return True
    bdd.reorder(declared)
    return False


def compile_spec(spec: Spec, backend: str | None = None, reorder: bool | None = None) -> Game:
    """Lower ``spec`` to a ``Game`` on a fresh BDD manager.

    Each bit is declared next to its primed copy, and on cudd the pair is
    grouped so that reordering keeps it adjacent (cheap renaming, see
    ``Game.prime``).  ``reorder``:

    - ``None`` (default): on cudd, compile in the declared order, sift
      once, and keep the sifted order only if ENVTRANS + SYSTRANS shrank
      ``AUTO_REORDER_GAIN`` times (arbiter(9): 52,890 nodes in the declared
      order, 293 sifted, fixpoint 200 s -> 0.03 s); otherwise go back to
      the declared order, which made the gridworld fixpoints 4 times faster
      than CUDD's dynamic reordering did (1024x1024 corpus gridworld).  But
      if a BDD built while compiling (a TRANS conjunct, one of its
      ``&``/``|`` chains, their conjunction) passes ``AUTO_REORDER_LIMIT``
      nodes, the compile starts over in the order
      of first appearance of the variables, and if that passes it too,
      dynamic reordering goes on from there and its order is kept (the
      declared order can be exponentially worse: 30 pairs
      ``[](e_i' -> s_i')``, ENV before SYS).  On autoref: off (10-15x
      slower with it on).
    - ``True``: dynamic reordering while compiling (the earlier default).
    - ``False``: the declared order, never reordered.

    ``None`` defers to ``GR1PATCH_REORDER`` (``auto``, ``on``, ``off``;
    the CLI's ``--reorder``).

    Reordering is off afterwards so fixpoints and enumeration see a
    stable order.
    """
    t0 = time.perf_counter()
    if reorder is None:
        reorder = default_reorder()
    game = _compile(spec, backend, reorder, appearance=False)
    if game is None:  # (auto only) the declared order blew up
        game = _compile(spec, backend, reorder, appearance=True)
    game.timings["compile"] = time.perf_counter() - t0
    return game


def _compile(spec: Spec, backend: str | None, reorder: bool | None, appearance: bool) -> Game | None:
    """``compile_spec``'s work on a fresh manager, the bits declared in the
    order of appearance if ``appearance``; None when ``reorder`` is None
    (auto, on cudd), not ``appearance``, and a BDD passed
    ``AUTO_REORDER_LIMIT``."""
    bdd = new_manager(backend)
    name = backend_name(bdd)
    auto = reorder is None and name == "cudd"
    set_reordering(bdd, False)
    if appearance:
        _declare(bdd, tuple(_appearance_order(spec)))
    env_vars = _declare(bdd, spec.env_vars)
    sys_vars = _declare(bdd, spec.sys_vars)
    if name == "cudd":
        for v in env_vars + sys_vars:
            for b in v.bits:
                bdd.group({b: 2})
    set_reordering(bdd, bool(reorder))
    watch = _Watch(bdd, AUTO_REORDER_LIMIT if auto else None, dynamic_at_limit=appearance)
    lower = _Lowering(bdd, {v.name: v for v in env_vars + sys_vars}, watch)

    care_x = _domain(bdd, env_vars, False)
    care_y = _domain(bdd, sys_vars, False)
    care_xp = _domain(bdd, env_vars, True)
    care_yp = _domain(bdd, sys_vars, True)

    try:
        env_parts = [lower(e) for e in spec.env_trans]
        sys_parts = [lower(e) for e in spec.sys_trans]
        env_trans = watch.chain(_and, bdd.true, chain(env_parts, (care_x, care_xp)))
        sys_trans = watch.chain(_and, bdd.true, chain(sys_parts, (care_y, care_yp)))
        env_goals = [lower(e) & care_x & care_y for e in spec.env_goals]
        sys_goals = [lower(e) & care_x & care_y for e in spec.sys_goals]
        env_init = lower(spec.env_init) & care_x
        sys_init = lower(spec.sys_init) & care_y
    except _OrderGaveOut:
        return None
    if not sys_goals and not spec.reach:
        sys_goals = [care_x & care_y]
    set_reordering(bdd, False)
    if auto and not watch.dynamic:
        # (in the order of appearance, the declared one having blown up:
        # the sifted order whenever it is smaller; arbiter(10)'s and
        # lift(10)'s fixpoints were slower in the order of appearance)
        _sift_if_much_smaller(bdd, env_trans, sys_trans, 1.0 if appearance else AUTO_REORDER_GAIN)

    game = Game(
        bdd=bdd,
        spec=spec,
        env_vars=env_vars,
        sys_vars=sys_vars,
        env_init=env_init,
        sys_init=sys_init,
        env_trans=env_trans,
        sys_trans=sys_trans,
        env_trans_parts=env_parts,
        sys_trans_parts=sys_parts,
        env_goals=env_goals,
        sys_goals=sys_goals,
        care=care_x & care_y,
        care_next=care_xp & care_yp,
        x_bits=[b for v in env_vars for b in v.bits],
        y_bits=[b for v in sys_vars for b in v.bits],
        xp_bits=[b for v in env_vars for b in v.pbits],
        yp_bits=[b for v in sys_vars for b in v.pbits],
    )
    return game


def reach_game(game: Game) -> Game:
    """``game`` read as a reachability game (gr1c's ``rg``): its one goal is
    the set to reach, the ``<>`` goal or False when SYSGOAL is empty (where
    ``compile_spec`` reads an empty SYSGOAL as GR(1)'s ``[]<> True``).
    ValueError for ``[]<>`` goals: that is a GR(1) game."""
    if game.spec.sys_goals and not game.spec.reach:
        raise ValueError(f"{game.spec.file}: SYSGOAL has '[]<>' goals: a GR(1) game, not a reachability game")
    goal = game.sys_goals[0] if game.spec.sys_goals else game.bdd.false
    return replace(game, sys_goals=[goal])
