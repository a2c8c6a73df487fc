"""Explicit-state reference solver: the oracle the symbolic solver is tested against.

Small and obviously correct rather than fast.  It shares no code with the
BDD path (it imports neither ``dd`` nor the compiler): it evaluates the AST
of a ``Spec`` directly over enumerated states and runs the textbook
fixpoints over Python sets of state indices.

- States are the tuples of values (ENV variables first, then SYS, in
  declaration order) with every value inside its domain; values outside a
  domain are not states at all (FORMATS.md, "Integer encoding").
- The game (FORMATS.md, "The game"; paper Section II-A): from state ``s`` the
  environment picks next env values ``a_X`` with ``(s, a_X') |= ENVTRANS``,
  then the system picks next sys values ``a_Y`` with
  ``(s, a_X', a_Y') |= SYSTRANS``.
- ``Pre(X)`` is equation (2) of the paper: the states from which for every
  env move there is a sys move into ``X``.  A state with no env move is in
  every ``Pre(X)``: it is won by the system.
- The winning set is the Piterman-Pnueli-Sa'ar (2006) fixpoint
  ``nu Z. /\\_i mu Y. \\/_j nu X. (J_i^s & Pre(Z)) | Pre(Y) | (!J_j^e & Pre(X))``
  with no env goals read as one env goal ``True`` and no sys goals as one sys
  goal ``True`` (FORMATS.md, section 1).
- ``reach_winning_set`` is the reachability game of gr1c's ``rg`` (reach the
  ``<>`` goal once): the same row for one goal, without the outer ``nu Z``.

Moves are enumerated per state by partial evaluation (substitute the current
values, then split on one primed variable at a time and prune branches that
simplify to ``False``), so the cost follows the number of moves rather than
the square of the state space; about 2^16 states with sparse moves is fine.

Formula nesting deeper than ``MAX_DEPTH`` is refused (the evaluator recurses
on nesting depth; ``&``/``|`` chains are flat and do not count).
"""

from __future__ import annotations

import itertools
from typing import Iterable, Iterator

from gr1patch.grammar.ast import (
    Binary,
    Cmp,
    Const,
    Expr,
    InitMode,
    Not,
    Nary,
    Spec,
    Var,
    fold,
)

MAX_DEPTH = 400

# Compiled formulas are nested tuples:
#   ("c", bool)                         constant
#   ("a", (name, primed), frozenset)    the variable's value is in the set
#   ("n", f)                            negation
#   ("&", (f, ...)) / ("|", (f, ...))   n-ary conjunction / disjunction
#   ("=", f, g)                         equivalence
TRUE = ("c", True)
FALSE = ("c", False)

_CMP = {
    "=": lambda a, b: a == b,
    "!=": lambda a, b: a != b,
    "<": lambda a, b: a < b,
    "<=": lambda a, b: a <= b,
    ">": lambda a, b: a > b,
    ">=": lambda a, b: a >= b,
}


def _atom(key, allowed: frozenset, domain: tuple[int, ...]):
    if not allowed:
        return FALSE
    if len(allowed) == len(domain):
        return TRUE
    return ("a", key, allowed)


def compile_formula(e: Expr, domains: dict[str, tuple[int, ...]]):
    """The tuple form of ``e``; ``domains`` maps each variable to its values."""

    def leaf(x):
        if isinstance(x, Const):
            return TRUE if x.value else FALSE
        if isinstance(x, Var):
            dom = _domain(domains, x.name)
            if dom != (0, 1):
                raise ValueError(f"variable {x.name!r} is not Boolean but is used as a formula")
            return _atom((x.name, x.primed), frozenset({1}), dom)
        if isinstance(x, Cmp):
            dom = _domain(domains, x.name)
            op = _CMP[x.op]
            return _atom((x.name, x.primed), frozenset(v for v in dom if op(v, x.value)), dom)
        raise TypeError(f"not a formula leaf: {x!r}")

    def node(x, args):
        if isinstance(x, Not):
            return ("n", args[0])
        if isinstance(x, Nary):
            return (x.op, tuple(args))
        if isinstance(x, Binary):
            if x.op == "->":
                return ("|", (("n", args[0]), args[1]))
            return ("=", args[0], args[1])
        raise TypeError(f"not a formula node: {x!r}")

    def depth_leaf(x):
        return 0

    def depth_node(x, ds):
        return 1 + max(ds)

    if fold(e, depth_leaf, depth_node) > MAX_DEPTH:
        raise ValueError(f"formula nested deeper than {MAX_DEPTH}: too deep for the explicit solver")
    return fold(e, leaf, node)


def _domain(domains, name):
    try:
        return domains[name]
    except KeyError:
        raise ValueError(f"undeclared variable {name!r}") from None


def conjoin(fs: Iterable):
    fs = tuple(fs)
    if not fs:
        return TRUE
    return fs[0] if len(fs) == 1 else ("&", fs)


def peval(f, values: dict):
    """Partially evaluate ``f`` under ``values`` ({(name, primed): value})."""
    tag = f[0]
    if tag == "c":
        return f
    if tag == "a":
        if f[1] in values:
            return TRUE if values[f[1]] in f[2] else FALSE
        return f
    if tag == "n":
        g = peval(f[1], values)
        if g[0] == "c":
            return FALSE if g[1] else TRUE
        return ("n", g)
    if tag == "=":
        a = peval(f[1], values)
        b = peval(f[2], values)
        if a[0] == "c" and b[0] == "c":
            return TRUE if a[1] == b[1] else FALSE
        if a[0] == "c":
            return b if a[1] else ("n", b)
        if b[0] == "c":
            return a if b[1] else ("n", a)
        return ("=", a, b)
    # "&" or "|"
    absorbing = tag == "|"  # True absorbs "|", False absorbs "&"
    rest = []
    for g in f[1]:
        g = peval(g, values)
        if g[0] == "c":
            if g[1] == absorbing:
                return g
            continue
        rest.append(g)
    if not rest:
        return ("c", not absorbing)
    return rest[0] if len(rest) == 1 else (tag, tuple(rest))


def evaluate(f, values: dict) -> bool:
    """Truth value of ``f`` when ``values`` assigns every variable it mentions."""
    g = peval(f, values)
    if g[0] != "c":
        raise ValueError("formula mentions a variable that has no value")
    return g[1]


def models(f, order: list[tuple[object, tuple[int, ...]]]) -> Iterator[tuple[int, ...]]:
    """Value tuples for the keys of ``order`` (key, domain) that satisfy ``f``.

    ``f`` must mention no other unassigned variable.  Yields in lexicographic
    order of the domains; branches that simplify to ``False`` are pruned.
    """
    n = len(order)
    stack = [(0, f, ())]
    while stack:
        i, g, vals = stack.pop()
        if g == FALSE:
            continue
        if g == TRUE:
            for rest in itertools.product(*(dom for _, dom in order[i:])):
                yield vals + rest
            continue
        if i == n:
            raise ValueError("formula mentions a variable that has no value")
        key, dom = order[i]
        for v in reversed(dom):
            stack.append((i + 1, peval(g, {key: v}), vals + (v,)))


class ExplicitGame:
    """The game graph of a spec, enumerated.

    ``states[k]`` is a state tuple and ``index[state] == k``.  ``moves[k]``
    lists, for every env move allowed from state ``k``, a pair
    ``(env_values, [successor state indices allowed by SYSTRANS])``.
    Sets of states are Python sets of indices.
    """

    def __init__(self, spec: Spec):
        self.spec = spec
        self.variables = spec.variables
        self.names = [v.name for v in self.variables]
        self.n_env = len(spec.env_vars)
        domains = {v.name: tuple(v.values()) for v in self.variables}
        self.domains = domains
        self.states: list[tuple[int, ...]] = list(
            itertools.product(*(domains[name] for name in self.names))
        )
        self.index = {s: k for k, s in enumerate(self.states)}
        self.all = frozenset(range(len(self.states)))

        comp = lambda e: compile_formula(e, domains)  # noqa: E731
        self.env_init = comp(spec.env_init) if spec.env_init is not None else TRUE
        self.sys_init = comp(spec.sys_init) if spec.sys_init is not None else TRUE
        self.env_trans = conjoin(comp(e) for e in spec.env_trans)
        self.sys_trans = conjoin(comp(e) for e in spec.sys_trans)
        env_goals = [comp(e) for e in spec.env_goals] or [TRUE]
        sys_goals = [comp(e) for e in spec.sys_goals] or [TRUE]
        self.env_goals = [self.sat(g) for g in env_goals]
        self.sys_goals = [self.sat(g) for g in sys_goals]

        env_order = [((v.name, True), domains[v.name]) for v in spec.env_vars]
        sys_order = [((v.name, True), domains[v.name]) for v in spec.sys_vars]
        self.moves: list[list[tuple[tuple[int, ...], list[int]]]] = []
        for s in self.states:
            cur = self.current(s)
            rho_e = peval(self.env_trans, cur)
            rho_s = peval(self.sys_trans, cur)
            out = []
            for a_x in models(rho_e, env_order):
                nxt = {key: val for (key, _), val in zip(env_order, a_x)}
                rho = peval(rho_s, nxt)
                out.append((a_x, [self.index[a_x + a_y] for a_y in models(rho, sys_order)]))
            self.moves.append(out)

    # -- valuations ---------------------------------------------------------

    def current(self, state: tuple[int, ...]) -> dict:
        return {(name, False): val for name, val in zip(self.names, state)}

    def sat(self, f) -> frozenset[int]:
        """States (indices) satisfying a compiled state formula."""
        return frozenset(k for k, s in enumerate(self.states) if evaluate(f, self.current(s)))

    def env_moves(self, state: tuple[int, ...]) -> list[tuple[int, ...]]:
        """Env values the environment may pick next from ``state``."""
        return [a_x for a_x, _ in self.moves[self.index[state]]]

    def sys_moves(self, state: tuple[int, ...], env: tuple[int, ...]) -> list[tuple[int, ...]]:
        """Full next states the system may pick after env move ``env``."""
        for a_x, succ in self.moves[self.index[state]]:
            if a_x == tuple(env):
                return [self.states[t] for t in succ]
        return []

    def legal(self, state: tuple[int, ...], nxt: tuple[int, ...]) -> bool:
        """Whether ``state -> nxt`` is an env move followed by a sys move."""
        if tuple(nxt) not in self.index:
            return False
        t = self.index[tuple(nxt)]
        return any(t in succ for _, succ in self.moves[self.index[state]])

    # -- fixpoints ----------------------------------------------------------

    def pre(self, target: set[int] | frozenset[int]) -> set[int]:
        """Controllable predecessor, equation (2) of the paper."""
        return {
            k
            for k, moves in enumerate(self.moves)
            if all(any(t in target for t in succ) for _, succ in moves)
        }

    def winning_set(self) -> frozenset[int]:
        """Piterman-Pnueli-Sa'ar: nu Z. /\\_i mu Y. \\/_j nu X. (J_i & Pre Z) | Pre Y | (!J_j^e & Pre X)."""
        z = set(self.all)
        while True:
            pre_z = self.pre(z)
            z_new = set(self.all)
            for goal in self.sys_goals:
                z_new &= self._reach(goal & pre_z)
            if z_new == z:
                return frozenset(z)
            z = z_new

    def reach_winning_set(self) -> frozenset[int]:
        """Reachability game (gr1c's ``rg``): mu Y. \\/_j nu X. f | Pre Y | (!J_j^e & Pre X).

        ``f`` is the ``<>`` goal, or no state when SYSGOAL is empty (the
        system must then leave the environment without a move, or keep it
        from an env goal forever).
        """
        return frozenset(self._reach(self.sys_goals[0] if self.spec.sys_goals else frozenset()))

    def _reach(self, target) -> set[int]:
        """mu Y. \\/_j nu X. target | Pre Y | (!J_j^e & Pre X)."""
        y: set[int] = set()
        while True:
            pre_y = self.pre(y)
            y_new: set[int] = set()
            for env_goal in self.env_goals:
                not_je = self.all - env_goal
                x = set(self.all)
                while True:
                    x_new = target | pre_y | (not_je & self.pre(x))
                    if x_new == x:
                        break
                    x = x_new
                y_new |= x
            if y_new == y:
                return y
            y = y_new

    def winning_states(self) -> set[tuple[int, ...]]:
        """The winning set as state tuples."""
        return {self.states[k] for k in self.winning_set()}

    # -- initial conditions -------------------------------------------------

    def env_valuations(self) -> list[tuple[int, ...]]:
        return list(itertools.product(*(self.domains[v.name] for v in self.spec.env_vars)))

    def sys_valuations(self) -> list[tuple[int, ...]]:
        return list(itertools.product(*(self.domains[v.name] for v in self.spec.sys_vars)))

    def initial_envs(self) -> list[tuple[int, ...]]:
        """Env valuations satisfying ENVINIT (default interpretation: env-only formula)."""
        names = [v.name for v in self.spec.env_vars]
        return [
            x
            for x in self.env_valuations()
            if evaluate(self.env_init, {(n, False): val for n, val in zip(names, x)})
        ]

    def initial_syss(self) -> list[tuple[int, ...]]:
        """Sys valuations satisfying SYSINIT (default interpretation: sys-only formula)."""
        names = [v.name for v in self.spec.sys_vars]
        return [
            y
            for y in self.sys_valuations()
            if evaluate(self.sys_init, {(n, False): val for n, val in zip(names, y)})
        ]

    def init_states(self) -> frozenset[int]:
        """States satisfying ``ENVINIT & SYSINIT``."""
        return self.sat(("&", (self.env_init, self.sys_init)))

    def realizable(self, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT, win=None) -> bool:
        """Realizability under one of gr1c's initial-condition interpretations.

        - ``ALL_ENV_EXIST_SYS_INIT``: every env valuation satisfying ENVINIT
          has a sys valuation satisfying SYSINIT whose state is winning.
        - ``ALL_INIT``: every state satisfying both is winning.
        - ``ONE_SIDE_INIT``: with a SYSINIT, some state satisfying it is
          winning; otherwise every state satisfying ENVINIT (or every state
          when both are empty) is winning.  (Both sections given, which the
          parser rejects, is read as ``ALL_INIT``.)
        """
        init = InitMode(init)
        w = self.winning_set() if win is None else win
        if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
            syss = self.initial_syss()
            return all(
                any(self.index[x + y] in w for y in syss) for x in self.initial_envs()
            )
        if init is InitMode.ALL_INIT:
            return self.init_states() <= w
        if self.spec.sys_init is not None and self.spec.env_init is None:
            return bool(self.sat(self.sys_init) & w)
        return self.init_states() <= w


def winning_states(spec: Spec) -> set[tuple[int, ...]]:
    """The winning set of ``spec`` as state tuples (ENV then SYS values)."""
    return ExplicitGame(spec).winning_states()


def realizable(spec: Spec, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT) -> bool:
    """Whether ``spec`` is realizable under ``init``, decided explicitly."""
    return ExplicitGame(spec).realizable(init)
