"""Independent certificate check of a strategy automaton against a game.

``verify(game, strategy)`` checks, without using the solver's fixpoints:

1. ``variables``: the automaton's ENV/SYS lists equal the spec's (names,
   order, domains); ``domain``: every node's state has one value per
   variable, inside its domain; ``edge``: every successor id is a node.
2. ``initial``: initial coverage under the init interpretation (FORMATS.md,
   "Initial conditions").  Default: every env valuation satisfying ENVINIT
   has an initial node with that env part whose state satisfies SYSINIT;
   ``ALL_INIT``: every state satisfying both is an initial node's state;
   ``ONE_SIDE_INIT``: with a SYSINIT some initial node satisfies it,
   otherwise every state satisfying ENVINIT (all states if empty) is an
   initial node's state.  An initial node whose state violates the initial
   condition is reported too.
3. It is a strategy (paper, Section II-A), per node and symbolically: with
   ``A`` the env moves ENVTRANS allows from ``L(v)`` and ``S`` the BDD of the
   successors' ``(env', sys')`` pairs, ``missing-move``: ``A & ~exists sys'. S``
   is empty; ``illegal-env``/``illegal-sys``: ``S <= A & SYSTRANS(L(v))``.
   A node with no allowed env move needs no successor (the system wins).
4. The reach annotation (Definition 1) on every edge, unless
   ``annotation=False``: ``annotation-range`` (mode in ``[n]``, rgrad >= 0),
   ``annotation-goal`` (rule 1: rgrad == 0 iff ``L(v)`` satisfies goal
   ``mode``), ``annotation-mode`` and ``annotation-progress`` (rule 2: out of
   rgrad > 0 the mode is kept and either both endpoints violate a common env
   goal or rgrad strictly decreases), ``annotation-advance`` (rule 3: out of
   rgrad == 0, ``L(v)`` satisfies every goal strictly between the mode and
   the successor's mode, cyclically; the same mode again means "every other
   goal").  Theorem 3 would make this a certificate of a winning
   strategy, but rule 2a admits a cycle inside one mode that meets every
   env goal along edges each violating some goal in common (case 1 of the
   paper's proof overlooks it), hence check 5.
5. ``objective``, independently of the annotation: for each sys goal i, the
   part of the automaton reachable from the initial nodes, minus the nodes
   satisfying goal i, has no strongly connected component with a cycle that
   meets every env goal (no env goals: no cycle at all).  This is exactly
   "every infinite execution from an initial node visits goal i infinitely
   often or eventually avoids some env goal".

``reach=True`` checks a strategy of a reachability game (gr1c's ``rg``,
``solver.reachability``) instead: the one goal is the set to reach (False
when SYSGOAL is empty), and a node whose state satisfies it ends the play,
so it needs no successor, its edges (if any) only have to be legal, and
nothing after it is examined: ``reachable`` stops there, and the objective
then says every infinite execution from an initial node reaches the goal
or eventually avoids some env goal.  The annotation rules are unchanged
(rule 3, out of rgrad 0, says nothing with one goal).

Loops run over automaton nodes and edges only, never over the state space.

``verify_local`` is the incremental variant used after a patch: the same
checks (shared code, ``_Checker``) on the nodes and edges the patch can
have changed; its docstring states the precondition and why it suffices.
A ``Baseline`` carries what one such check established to the next one
(a ``PatchSession``'s steps), so that the next costs what its patch changed.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, field
from collections import Counter
from itertools import chain, compress
from typing import Any, Callable, Iterable

from gr1patch.compiler import reach_game
from gr1patch.compiler.bdd import MintermEnumerator, and_exists
from gr1patch.grammar.ast import InitMode

from .automaton import Strategy
from .changes import coder
from .formats import GAME_REACHABILITY

MAX_PER_KIND = 20

KINDS = (
    "variables",
    "domain",
    "edge",
    "initial",
    "missing-move",
    "illegal-env",
    "illegal-sys",
    "annotation-range",
    "annotation-goal",
    "annotation-mode",
    "annotation-progress",
    "annotation-advance",
    "objective",
)

# Kinds whose violations name an edge (source, target).
EDGE_KINDS = {"illegal-env", "illegal-sys", "annotation-mode", "annotation-progress", "annotation-advance"}

DESCRIPTIONS = {
    "variables": "strategy variables differ from the specification's",
    "domain": "node state outside the variable domains",
    "edge": "successor id that is not a node",
    "initial": "initial condition not covered by the initial nodes",
    "missing-move": "env move allowed by ENVTRANS without a successor",
    "illegal-env": "successor whose env part ENVTRANS does not allow",
    "illegal-sys": "successor that SYSTRANS does not allow",
    "annotation-range": "mode or rgrad out of range (Definition 1)",
    "annotation-goal": "rgrad is 0 exactly at goal states fails (Definition 1, rule 1)",
    "annotation-mode": "mode changes on an edge out of rgrad > 0 (Definition 1, rule 2)",
    "annotation-progress": "rgrad does not decrease and no common violated env goal (Definition 1, rule 2)",
    "annotation-advance": "mode advances past an unsatisfied goal (Definition 1, rule 3)",
    "objective": "reachable cycle avoiding a sys goal while meeting every env goal",
}


@dataclass
class Violation:
    """One failed check: ``nodes`` are node indices, ``states`` by variable name."""

    kind: str
    message: str
    nodes: list[int] = field(default_factory=list)
    states: list[dict[str, int]] = field(default_factory=list)

    def to_json(self, strategy: Strategy | None = None) -> dict:
        ids = [strategy.node_name(i) for i in self.nodes] if strategy is not None else [str(i) for i in self.nodes]
        return {"kind": self.kind, "message": self.message, "nodes": ids, "states": self.states}


@dataclass
class VerifyResult:
    """Outcome of ``verify``: ``ok`` and, per kind, the count and the first 20."""

    ok: bool = True
    counts: dict[str, int] = field(default_factory=dict)
    violations: dict[str, list[Violation]] = field(default_factory=dict)
    nodes: int = 0
    edges: int = 0
    initial: int = 0
    annotation: bool = True
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT
    checks: list[str] = field(default_factory=list)
    reach: bool = False  # checked as a reachability game's strategy

    def add(self, kind: str, message: str, nodes=(), states=()) -> None:
        self.ok = False
        self.counts[kind] = self.counts.get(kind, 0) + 1
        lst = self.violations.setdefault(kind, [])
        if len(lst) < MAX_PER_KIND:
            lst.append(Violation(kind, message, list(nodes), list(states)))

    def kinds(self) -> set[str]:
        return set(self.counts)

    def summary(self) -> str:
        what = f"{self.nodes} nodes, {self.edges} edges, {self.initial} initial"
        checked = ", ".join(self.checks)
        if self.ok:
            return f"OK: {what}; checked {checked}."
        total = sum(self.counts.values())
        per = ", ".join(f"{k} {self.counts[k]}" for k in KINDS if k in self.counts)
        return f"FAILED: {total} violation(s) ({per}); {what}."

    def report(self, strategy: Strategy | None = None) -> str:
        lines = [self.summary()]
        for kind in KINDS:
            if kind not in self.counts:
                continue
            n = self.counts[kind]
            shown = self.violations[kind]
            more = f", first {len(shown)} shown" if n > len(shown) else ""
            lines.append(f"{kind}: {n} ({DESCRIPTIONS[kind]}{more})")
            for v in shown:
                ids = [strategy.node_name(i) if strategy is not None else str(i) for i in v.nodes]
                if kind in EDGE_KINDS and len(ids) == 2:
                    where = f"edge {ids[0]} -> {ids[1]}: "
                elif ids:
                    where = ("node " if len(ids) == 1 else "nodes ") + ", ".join(ids) + ": "
                else:
                    where = ""
                lines.append(f"  {where}{v.message}")
        return "\n".join(lines)

    def to_json(self, strategy: Strategy | None = None) -> dict:
        return {
            "ok": self.ok,
            "nodes": self.nodes,
            "edges": self.edges,
            "initial": self.initial,
            "init": InitMode(self.init).value,
            "game": GAME_REACHABILITY if self.reach else "GR(1)",
            "annotation": self.annotation,
            "checks": self.checks,
            "counts": {k: self.counts[k] for k in KINDS if k in self.counts},
            "violations": {
                k: [v.to_json(strategy) for v in self.violations[k]]
                for k in KINDS
                if k in self.violations
            },
        }


def _in_range(node: Any, n_goals: int) -> bool:
    return (isinstance(node.mode, int) and 0 <= node.mode < n_goals
            and isinstance(node.rgrad, int) and node.rgrad >= 0)


def _fmt_state(d: dict[str, int]) -> str:
    return "(" + ", ".join(f"{k}={v}" for k, v in d.items()) + ")" if d else "()"


def _spec_variables(game) -> tuple[list, list]:
    def decl(v):
        return (v.name, None if v.is_bool else (v.low, v.high))

    return [decl(v) for v in game.env_vars], [decl(v) for v in game.sys_vars]


def _between(p: int, q: int, n: int) -> list[int]:
    """The numbers strictly between p and q, cyclically mod n (Definition 1)."""
    if p < q:
        return list(range(p + 1, q))
    return list(range(p + 1, n)) + list(range(0, q))


def _read_in_domain(game: Any, u: Any) -> tuple[Any, list[int]]:
    """``(w, index)``: ``w`` equals ``u`` on every state inside the domains
    and reads only the variables ``index`` (positions in ``game.variables``).

    A goal or a neighbourhood compiled with the domain constraint reads the
    variables whose domain does not fill their bits (a gridworld goal cell
    "& obstacle column <= 16") although its value does not depend on them
    there; enumerating it over them would list one valuation per value of
    each such variable (17 instead of 1 for that goal cell).  A variable is
    dropped when quantifying it out leaves ``u & care`` unchanged (only a
    variable whose domain leaves some codes of its bits unused can be)."""
    bdd = game.bdd
    support = bdd.support(u)
    variables = game.variables
    index = [k for k, v in enumerate(variables) if not support.isdisjoint(v.bits)]
    partial = [k for k in index if variables[k].high - variables[k].low + 1 < 1 << len(variables[k].bits)]
    if not partial:
        return u, index
    care = game.care
    inside = u & care
    for k in partial:
        w = bdd.exist(variables[k].bits, u)
        if w & care == inside:
            u = w
            index.remove(k)
    return u, index


class _GoalTable:
    """``state |= u`` for a BDD ``u`` over current-state bits, fast per node.

    Exact on the states inside the variables' domains; a state outside them
    may get either answer (every caller checks the domains, and a node
    outside them fails verification whatever its labels).  Only the
    variables ``u`` reads inside the domains matter (``_read_in_domain``).
    When ``u`` has at most ``limit`` satisfying valuations of them (a goal
    cell, a neighbourhood), they are enumerated once into a set and a test
    is a tuple lookup; otherwise each distinct valuation is evaluated once
    with ``let``.
    """

    def __init__(self, game: Any, u: Any, limit: int = 4096):
        bdd = game.bdd
        u, self.index = _read_in_domain(game, u)
        self.game = game
        self.u = u
        variables = [game.variables[k] for k in self.index]
        self.bits = [b for v in variables for b in v.bits]
        self.cache: dict[tuple[int, ...], bool] = {}
        self.sat: set[tuple[int, ...]] | None = None
        if u == bdd.false:
            self.sat = set()
        elif u == bdd.true:
            self.index, self.sat = [], {()}
        elif (1 << len(self.bits)) <= limit or bdd.count(u, nvars=len(self.bits)) <= limit:
            fields, off = [], 0
            for v in variables:
                fields.append((off, (1 << len(v.bits)) - 1, v.low))
                off += len(v.bits)
            self.sat = {tuple([low + ((code >> o) & mask) for o, mask, low in fields])
                        for code in MintermEnumerator(bdd, self.bits).codes(u)}
        # The key of a state, at C speed (itemgetter of one index gives a value, not a 1-tuple).
        if len(self.index) > 1:
            self.key = operator.itemgetter(*self.index)
        else:
            index = self.index
            self.key = lambda state: tuple([state[k] for k in index])

    def holding(self, states: list) -> list[int] | None:
        """Indices of the ``states`` (each of one value per variable) in the
        set, at C speed; None when the set is not enumerated."""
        if self.sat is None:
            return None
        if not self.index:
            return list(range(len(states))) if self.sat else []
        if len(self.index) == 1:
            key, members = operator.itemgetter(self.index[0]), {t[0] for t in self.sat}
        else:
            key, members = self.key, self.sat
        return list(compress(range(len(states)), map(members.__contains__, map(key, states))))

    def __call__(self, state: tuple[int, ...]) -> bool:
        key = self.key(state)
        if self.sat is not None:
            return key in self.sat
        r = self.cache.get(key)
        if r is None:
            game = self.game
            part = game._assign([game.variables[k] for k in self.index], key, False)
            r = self.cache[key] = game.bdd.let(part, self.u) == game.bdd.true
        return r


class _Checker:
    """The per-node and per-edge checks of ``verify``, callable on any subset.

    ``verify`` runs every check on every node; ``verify_local`` runs them on
    the nodes and edges a patch touched.  Both report into one VerifyResult.
    """

    def __init__(self, game: Any, strategy: Strategy, init: InitMode, annotation: bool,
                 reach: bool = False, progress: Callable[[Callable[[], str]], None] | None = None,
                 base: "Baseline | None" = None, lists: tuple[list, list, int, int] | None = None):
        """``base`` and ``lists``: from a Baseline, its goal tables and the
        automaton's successor lists, initial flags, edge and initial
        counts, which then need no pass over the Node objects."""
        self.game = game
        self.reach = reach
        self.progress = progress
        self.strategy = strategy
        self.nodes = strategy.nodes
        self.init = init
        self.annotation = annotation
        nodes = strategy.nodes
        # Each pass over the Node objects costs some 0.05-0.1 us a node on
        # a large automaton (measured on a 128x128 gridworld's): read their
        # successor lists and initial flags once, for the counts here and
        # the checks later.
        if lists is None:
            self.transes: list = list(map(_TRANS, nodes))
            self.initial_flags: list = list(map(_INITIAL, nodes))
            n_edges, n_initial = sum(map(len, self.transes)), sum(map(bool, self.initial_flags))
        else:
            self.transes, self.initial_flags, n_edges, n_initial = lists
        self.res = VerifyResult(
            nodes=len(nodes),
            edges=n_edges,
            initial=n_initial,
            annotation=annotation,
            init=init,
            reach=reach,
        )
        self.names = [v.name for v in game.variables]
        self.good = [True] * len(nodes)  # state well-formed (set by ``domains``)
        self.succs: list[list[int]] = []
        self._assignment: dict[int, dict] = {}
        if base is not None:
            self._sys_tables, self._env_tables = base.sys_tables, base.env_tables
        else:
            self._sys_tables = [_GoalTable(game, g) for g in game.sys_goals]
            self._env_tables = [_GoalTable(game, g) for g in game.env_goals]
        self._cube = coder(game).cube
        self._sat_sys: dict[int, list[bool]] = {}
        self._sat_env: dict[int, list[bool]] = {}
        self.n_goals = len(game.sys_goals)
        # Per node: well-formed state and annotation in range (see
        # annotation_edge); a list over all nodes, or verify_local's lazy table.
        self._rankable: Any = None

    # -- helpers ------------------------------------------------------------
    def named(self, state) -> dict[str, int]:
        return dict(zip(self.names, state))

    def assignment(self, i: int) -> dict:
        a = self._assignment.get(i)
        if a is None:
            a = self._assignment[i] = self.game.state_assignment(self.nodes[i].state)
        return a

    def primed_cube(self, i: int):
        """Node ``i``'s state over primed bits (each node is a successor of
        many: built once per manager)."""
        return self._cube(tuple(self.nodes[i].state), True)

    def holds(self, i: int, u) -> bool:
        return self.game.bdd.let(self.assignment(i), u) == self.game.bdd.true

    def sat_sys(self, i: int) -> list[bool]:
        s = self._sat_sys.get(i)
        if s is None:
            st = self.nodes[i].state
            s = self._sat_sys[i] = [t(st) for t in self._sys_tables]
        return s

    def sat_env(self, i: int) -> list[bool]:
        s = self._sat_env.get(i)
        if s is None:
            st = self.nodes[i].state
            s = self._sat_env[i] = [t(st) for t in self._env_tables]
        return s

    def in_range(self, i: int) -> bool:
        return _in_range(self.nodes[i], self.n_goals)

    # -- 1. variables, domains, edges --------------------------------------
    def variables(self) -> bool:
        """False when the variables differ (states cannot be interpreted)."""
        res, strategy = self.res, self.strategy
        res.checks.append("variables")
        env_decl, sys_decl = _spec_variables(self.game)
        have_env = [(n, None if d is None else tuple(d)) for n, d in strategy.env]
        have_sys = [(n, None if d is None else tuple(d)) for n, d in strategy.sys]
        if have_env != env_decl or have_sys != sys_decl:
            def show(decls):
                return ", ".join(n if d is None else f"{n} [{d[0]},{d[1]}]" for n, d in decls) or "none"

            res.add(
                "variables",
                f"strategy ENV: {show(have_env)}; SYS: {show(have_sys)}; "
                f"specification ENV: {show(env_decl)}; SYS: {show(sys_decl)}",
            )
            return False
        return True

    def domains(self, which: Iterable[int]) -> None:
        res, nodes, names = self.res, self.nodes, self.names
        res.checks.append("domains")
        n = len(names)
        ranges = [range(v.low, v.high + 1) for v in self.game.variables]
        for i in which:
            st = nodes[i].state
            # The common case at C speed: exactly ints (``range`` would take
            # 1.0 and True), each in its domain.
            if len(st) == n and _exact(st) and all(map(range.__contains__, ranges, st)):
                continue
            if len(st) != n:
                self.good[i] = False
                res.add("domain", f"state has {len(st)} values, expected {len(names)}", [i])
                continue
            bad = [
                f"{v.name}={x} not in [{v.low},{v.high}]"
                for v, x in zip(self.game.variables, st)
                if isinstance(x, bool) or not isinstance(x, int) or not v.low <= x <= v.high
            ]
            if bad:
                self.good[i] = False
                res.add("domain", "; ".join(bad), [i], [self.named(st)])

    def edges(self, which: Iterable[int] | None = None) -> None:
        """Successor ids that are nodes (no BDD work): of every node, or of
        the nodes ``which`` when the others' are known to be."""
        n = len(self.nodes)
        transes = list(self.transes)
        self.succs = transes
        if which is None:
            if _all_node_ids(transes, n):
                return
            which = range(n)
        for i in which:
            trans = transes[i]
            if _node_ids(trans, n):
                continue
            for j in trans:
                if not (isinstance(j, int) and 0 <= j < n):
                    self.res.add("edge", f"successor {j!r} is not a node (0..{n - 1})", [i])
            transes[i] = [j for j in trans if isinstance(j, int) and 0 <= j < n]

    def initial_nodes(self) -> list[int]:
        good = self.good
        return [i for i in compress(range(len(good)), self.initial_flags) if good[i]]

    # -- 2. initial coverage ------------------------------------------------
    def initial(self) -> None:
        res, game, nodes, init = self.res, self.game, self.nodes, self.init
        bdd, named, holds = game.bdd, self.named, self.holds
        res.checks.append(f"initial ({init.value})")
        initial_nodes = self.initial_nodes()
        spec = game.spec
        def covered_by_initial_nodes(cond):
            """States of the initial nodes satisfying ``cond``; the others are reported."""
            covered = bdd.false
            for i in initial_nodes:
                if holds(i, cond):
                    covered |= game.state_cube(nodes[i].state)
                else:
                    res.add("initial", "initial node's state violates ENVINIT & SYSINIT",
                            [i], [named(nodes[i].state)])
            return covered

        if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
            covered = covered_by_initial_nodes(game.env_init & game.sys_init)
            missing = game.env_init & ~bdd.exist(game.y_bits, covered)
            _report_missing_init(
                res, game, missing, game.x_bits, game.decode_env,
                [v.name for v in game.env_vars],
                "no initial node with this env valuation (satisfying ENVINIT) and a state satisfying SYSINIT",
            )
        elif init is InitMode.ALL_INIT or spec.sys_init is None or spec.env_init is not None:
            cond = game.env_init & game.sys_init & game.care
            missing = cond & ~covered_by_initial_nodes(cond)
            _report_missing_init(
                res, game, missing, game.x_bits + game.y_bits, game.decode, self.names,
                "state satisfying ENVINIT & SYSINIT that is no initial node's state",
            )
        else:  # ONE_SIDE_INIT with a SYSINIT: the system picks one state
            cond = game.env_init & game.sys_init & game.care
            ok = [i for i in initial_nodes if holds(i, cond)]
            for i in initial_nodes:
                if i not in ok:
                    res.add("initial", "initial node's state violates SYSINIT",
                            [i], [named(nodes[i].state)])
            if not ok and cond != bdd.false:
                res.add("initial", "no initial node satisfies SYSINIT (ONE_SIDE_INIT)")

    # -- 3. strategy: successors cover env moves, and are legal --------------
    def moves(self, which: Iterable[int]) -> None:
        res, game, nodes, named = self.res, self.game, self.nodes, self.named
        bdd = game.bdd
        res.checks.append("strategy")
        progress, n = self.progress, len(nodes)
        cur = set(game.x_bits + game.y_bits)
        # The env moves from a state depend only on the variables ENVTRANS
        # reads (on gridworlds, the obstacle's): one cofactor per their values.
        support = bdd.support(game.env_trans)
        env_index = [k for k, v in enumerate(game.variables) if not support.isdisjoint(v.bits)]
        env_moves: dict[tuple, Any] = {}
        # Cofactors by the state's minterm, a relational product: the cubes
        # are cached per manager, where building a bit assignment per node
        # for ``let`` cost a third of this check.
        cube = coder(game).cube
        # With at most 2**12 env valuations, each key's allowed env moves are
        # listed once, and coverage and the env side of legality are set
        # comparisons with the successors' env values (no BDD operation).
        n_env = len(game.env_vars)
        listing = MintermEnumerator(bdd, game.xp_bits) if len(game.xp_bits) <= 12 else None
        fields, off = [], 0
        for v in game.env_vars:
            fields.append((off, (1 << len(v.pbits)) - 1, v.low))
            off += len(v.pbits)
        env_names = [v.name for v in game.env_vars]
        xp = set(game.xp_bits)
        false, sys_trans = bdd.false, game.sys_trans
        for i in which:
            if progress is not None and i % 256 == 0:
                progress(lambda: f"verify: moves of node {i} of {n}")
            if not self.good[i]:
                continue
            node = nodes[i]
            state = tuple(node.state)  # (a cache key; a reader's states are tuples already)
            here = cube(state)
            ended = self.reach and self.sat_sys(i)[0]
            key = tuple([state[k] for k in env_index])
            allowed = env_moves.get(key)
            if allowed is None:
                a = and_exists(bdd, game.env_trans, here, cur)  # over env' bits
                listed = None if listing is None or not bdd.support(a) <= xp else frozenset(
                    tuple([low + ((code >> o) & mask) for o, mask, low in fields]) for code in listing.codes(a))
                allowed = env_moves[key] = (a, listed)
            allowed_env, listed = allowed
            targets = [j for j in self.succs[i] if self.good[j]]
            s = false
            for j in targets:
                s |= self.primed_cube(j)
            if listed is not None:
                offered = {tuple(nodes[j].state[:n_env]) for j in targets}
                absent = sorted(listed - offered) if not ended else []
                total = len(absent)
                examples = [_fmt_state(dict(zip(env_names, e))) for e in absent[:3]]
                env_ok = offered <= listed
            else:
                missing = false if ended else allowed_env & ~bdd.exist(game.yp_bits, s)
                examples, total = [], 0
                if missing != false:
                    for m in bdd.pick_iter(missing, care_vars=game.xp_bits):
                        examples.append(_fmt_state(dict(zip(env_names, game.decode_env(m, primed=True)))))
                        if len(examples) == 3:
                            break
                    total = int(round(bdd.count(missing, nvars=len(game.xp_bits))))
                env_ok = (s & ~allowed_env) == false
            if total:
                more = f" (and {total - len(examples)} more)" if total > len(examples) else ""
                res.add(
                    "missing-move",
                    f"from {_fmt_state(named(node.state))}, {total} env move(s) allowed by ENVTRANS "
                    f"have no successor: {', '.join(examples)}{more}",
                    [i], [named(node.state)],
                )
            # S <= A & SYSTRANS(L(v)), without SYSTRANS's cofactor at L(v) (the
            # most costly operation of this loop) and without dd's ``<=``,
            # which builds ``SYSTRANS | ~(L(v) & S)``: ``&`` with a
            # complement only walks the small side's paths.
            if not env_ok or (here & s & ~sys_trans) != false:
                for j in targets:
                    c = self.primed_cube(j)
                    if (tuple(nodes[j].state[:n_env]) not in listed if listed is not None
                            else (c & ~allowed_env) != false):
                        res.add("illegal-env",
                                f"{_fmt_state(named(node.state))} -> {_fmt_state(named(nodes[j].state))}: "
                                "ENVTRANS does not allow this env move",
                                [i, j], [named(node.state), named(nodes[j].state)])
                    elif (here & c & ~sys_trans) != false:
                        res.add("illegal-sys",
                                f"{_fmt_state(named(node.state))} -> {_fmt_state(named(nodes[j].state))}: "
                                "SYSTRANS does not allow this move",
                                [i, j], [named(node.state), named(nodes[j].state)])

    # -- 4. Definition 1 ------------------------------------------------------
    def annotation_range(self, which: Iterable[int]) -> None:
        res, nodes, n_goals = self.res, self.nodes, self.n_goals
        res.checks.append("annotation (Definition 1)")
        for i in which:
            node = nodes[i]
            problems = []
            if not (isinstance(node.mode, int) and 0 <= node.mode < n_goals):
                problems.append(f"mode {node.mode} not in 0..{n_goals - 1}")
            if not (isinstance(node.rgrad, int) and node.rgrad >= 0):
                problems.append(f"rgrad {node.rgrad} is not a non-negative integer")
            if problems:
                res.add("annotation-range", "; ".join(problems), [i],
                        [self.named(node.state)] if self.good[i] else [])

    def annotation_goal(self, i: int) -> None:
        """Rule 1 at node ``i``."""
        if not (self.good[i] and self.in_range(i)):
            return
        node = self.nodes[i]
        at_goal = self.sat_sys(i)[node.mode]
        if at_goal != (node.rgrad == 0):
            what = ("satisfies" if at_goal else "does not satisfy")
            self.res.add("annotation-goal",
                         f"rgrad {node.rgrad} but the state {what} sys goal {node.mode}",
                         [i], [self.named(node.state)])

    def annotation_edge(self, i: int, j: int) -> None:
        """Rules 2 and 3 on the edge ``i -> j`` (after ``domains``: it runs on
        every edge, so which nodes have a well-formed state and annotation
        is worked out once)."""
        rankable = self._rankable
        if rankable is None:
            rankable = self._rankable = [g and self.in_range(k) for k, g in enumerate(self.good)]
        if not (rankable[i] and rankable[j]):
            return
        res, node, succ = self.res, self.nodes[i], self.nodes[j]
        if node.rgrad != 0:
            if succ.mode != node.mode:
                res.add("annotation-mode",
                        f"rgrad {node.rgrad} > 0 but mode {node.mode} -> {succ.mode}",
                        [i, j], self._named_pair(node, succ))
                return
            if node.rgrad > succ.rgrad:
                return
            blocked = any(not a and not b for a, b in zip(self.sat_env(i), self.sat_env(j)))
            if not blocked:
                res.add("annotation-progress",
                        f"rgrad {node.rgrad} -> {succ.rgrad} and no env goal "
                        "violated at both ends",
                        [i, j], self._named_pair(node, succ))
        else:
            sat = self.sat_sys(i)
            unmet = [r for r in _between(node.mode, succ.mode, self.n_goals) if not sat[r]]
            if unmet:
                res.add("annotation-advance",
                        f"mode {node.mode} -> {succ.mode} skips sys goal(s) "
                        f"{', '.join(map(str, unmet))} that the state does not satisfy",
                        [i, j], self._named_pair(node, succ))

    def _named_pair(self, node, succ) -> list[dict[str, int]]:
        return [self.named(node.state), self.named(succ.state)]

    # -- 5. the GR(1) objective on the automaton graph ----------------------
    def reachable(self) -> set[int]:
        """Nodes reachable from the (well-formed) initial nodes (in a
        reachability game, not through a goal node: the play ends there)."""
        reach: set[int] = set()
        stack = [i for i in self.initial_nodes()]
        reach.update(stack)
        good, succs = self.good, self.succs
        while stack:
            i = stack.pop()
            if self.reach and self.sat_sys(i)[0]:
                continue
            for j in succs[i]:
                if good[j] and j not in reach:
                    reach.add(j)
                    stack.append(j)
        return reach

    def objective(self, reach: set[int], sources: set[int] | None = None) -> int:
        """Bad SCCs in ``reach``; with ``sources``, only those through a cycle
        that meets ``sources`` (nodes on a ~goal path from a source back to a
        source).  Returns the number of nodes whose SCCs were computed."""
        res, nodes, good, succs = self.res, self.nodes, self.good, self.succs
        res.checks.append("objective (reachability)" if self.reach else "objective")
        n_env = len(self.game.env_goals)
        examined = 0
        for goal in range(self.n_goals):
            if self.progress is not None:
                self.progress(lambda: f"verify: cycles avoiding sys goal {goal} ({goal + 1} of {self.n_goals})")
            at_goal = self._sys_tables[goal]

            def free(v: int) -> bool:
                return v in reach and not at_goal(nodes[v].state)

            if sources is None:
                keep = [v for v in reach if not self.sat_sys(v)[goal]]
            else:
                # forward from the sources, then backward to them, inside ~goal
                fwd = {v for v in sources if free(v)}
                out: set[int] = set()  # seen, not free
                stack = list(fwd)
                preds: dict[int, list[int]] = {}
                while stack:
                    v = stack.pop()
                    for w in succs[v]:
                        if w not in fwd:
                            if w in out or not good[w] or not free(w):
                                out.add(w)
                                continue
                            fwd.add(w)
                            stack.append(w)
                        preds.setdefault(w, []).append(v)
                back = {v for v in sources if v in fwd}
                stack = list(back)
                while stack:
                    w = stack.pop()
                    for v in preds.get(w, ()):
                        if v not in back:
                            back.add(v)
                            stack.append(v)
                keep = sorted(back)
            examined += len(keep)
            for comp in strongly_connected(keep, succs):
                if len(comp) == 1:
                    (v,) = comp
                    if v not in succs[v]:
                        continue
                if all(any(self.sat_env(v)[j] for v in comp) for j in range(n_env)):
                    members = sorted(comp)
                    res.add("objective",
                            f"a cycle through {len(members)} reachable node(s) never satisfies sys goal "
                            f"{goal}" + (" yet meets every env goal" if n_env else "")
                            + " (showing up to 5)",
                            members[:5], [self.named(nodes[v].state) for v in members[:5]])
        return examined


def strongly_connected(keep: list[int], succs: list[list[int]]) -> Iterable[list[int]]:
    """The strongly connected components of the automaton restricted to the
    nodes ``keep`` (ids into ``succs``, the successor lists), each once.

    Tarjan's algorithm, iterative (an automaton's paths are longer than
    Python's recursion limit), on the successor lists as they are: a
    networkx graph of the same nodes cost 13x more to build and search
    (0.23 s against 0.017 s for 15,757 nodes of a 128x128 gridworld's
    automaton), most of the objective check on large automata."""
    n = len(succs)
    inside = bytearray(n)
    for v in keep:
        inside[v] = 1
    index = [-1] * n
    low = [0] * n
    on_stack = bytearray(n)
    stack: list[int] = []
    counter = 0
    for root in keep:
        if index[root] >= 0:
            continue
        index[root] = low[root] = counter
        counter += 1
        stack.append(root)
        on_stack[root] = 1
        work = [(root, iter(succs[root]))]
        while work:
            v, successors = work[-1]
            for w in successors:
                if not inside[w]:
                    continue
                if index[w] < 0:
                    index[w] = low[w] = counter
                    counter += 1
                    stack.append(w)
                    on_stack[w] = 1
                    work.append((w, iter(succs[w])))
                    break
                if on_stack[w] and index[w] < low[v]:
                    low[v] = index[w]
            else:
                work.pop()
                if work:
                    u = work[-1][0]
                    if low[v] < low[u]:
                        low[u] = low[v]
                if low[v] == index[v]:
                    component = []
                    while True:
                        w = stack.pop()
                        on_stack[w] = 0
                        component.append(w)
                        if w == v:
                            break
                    yield component


def verify(
    game: Any,
    strategy: Strategy,
    init: InitMode | str = InitMode.ALL_ENV_EXIST_SYS_INIT,
    annotation: bool = True,
    reach: bool = False,
    progress: Callable[[Callable[[], str]], None] | None = None,
) -> VerifyResult:
    """Check ``strategy`` against ``game`` (a compiled spec); see the module
    docstring.  ``reach``: as a strategy of the reachability game of
    ``game``.  ``progress`` (see ``fixpoint.Stats``): called every 256
    nodes while checking their moves, and per goal of the objective."""
    init = InitMode(init) if not isinstance(init, InitMode) else init
    if reach:
        game = reach_game(game)
    c = _Checker(game, strategy, init, annotation, reach, progress)
    if not c.variables():
        return c.res  # states cannot be interpreted
    everything = range(len(strategy.nodes))
    c.domains(everything)
    c.edges()
    c.initial()
    c.moves(everything)
    if annotation:
        c.annotation_range(everything)
        for i in everything:
            c.annotation_goal(i)
            for j in c.succs[i]:
                c.annotation_edge(i, j)
    c.objective(c.reachable())
    return c.res


# ---------------------------------------------------------------- incremental


@dataclass
class _Difference:
    """How the changed game's moves differ from the original's, outside N.

    ``moved``: states outside N whose SYSTRANS changed or whose ENVTRANS
    gained a move.  ``restricted``: the other states outside N whose
    ENVTRANS lost moves and nothing else.  ``removed_env``: every env
    valuation (primed) some removed env move enters, or None when there are
    too many to list (then ``restricted`` is folded into ``moved``).
    """

    moved: Any
    restricted: Any
    removed_env: frozenset | None


_REMOVED_ENV_LIMIT = 4096


def _difference(original: Any, changed: Any, region: Any) -> _Difference:
    bdd = original.bdd
    nxt = original.xp_bits + original.yp_bits
    outside = original.care & ~region
    steps = original.care_next & outside
    sys_diff = bdd.apply("xor", original.sys_trans, changed.sys_trans)
    env_gained = changed.env_trans & ~original.env_trans
    moved = bdd.exist(nxt, (sys_diff | env_gained) & steps)
    lost = original.env_trans & ~changed.env_trans & steps & ~moved
    restricted = bdd.exist(nxt, lost)
    if restricted == bdd.false:
        return _Difference(moved, restricted, frozenset())
    entered = bdd.exist(original.x_bits + original.y_bits + original.yp_bits, lost)
    if bdd.count(entered, nvars=len(original.xp_bits)) > _REMOVED_ENV_LIMIT:
        return _Difference(moved | restricted, bdd.false, None)
    removed = frozenset(
        original.decode_env(m, primed=True) for m in bdd.pick_iter(entered, care_vars=original.xp_bits)
    )
    return _Difference(moved, restricted, removed)


def _local_precondition(original: Any, changed: Any, region: Any) -> tuple[str | None, _Difference | None]:
    """``(None, difference)`` if incremental checking applies, else ``(why, None)``.

    It applies when ``changed`` has the variables, initial conditions and
    goals of ``original``.  ``difference`` describes the states outside
    ``region`` (N) whose outgoing transitions changed: none when the
    changes only touch transitions out of N (the intended case); otherwise
    the nodes carrying such states are re-checked as well (a ``blocksys``
    of a cell also changes the moves out of obstacle cells, which no node
    carries; a ``blockenv`` removes env moves out of every state, and only
    the nodes with a successor entering the blocked value need a look).
    """
    if original.bdd is not changed.bdd:
        return "the two games do not share a BDD manager", None
    if _spec_variables(original) != _spec_variables(changed):
        return "the games declare different variables", None
    same = (
        original.env_init == changed.env_init
        and original.sys_init == changed.sys_init
        and original.care == changed.care
        and len(original.sys_goals) == len(changed.sys_goals)
        and len(original.env_goals) == len(changed.env_goals)
        and all(a == b for a, b in zip(original.sys_goals, changed.sys_goals))
        and all(a == b for a, b in zip(original.env_goals, changed.env_goals))
    )
    if not same:
        return "the changed game has other initial conditions or goals", None
    return None, _difference(original, changed, region)


def _key(node) -> tuple:
    return (tuple(node.state), node.mode)


def _duplicates(keys: list) -> set:
    seen: set = set()
    dup: set = set()
    for k in keys:
        if k in seen:
            dup.add(k)
        seen.add(k)
    return dup


_TRANS = operator.attrgetter("trans")
_STATE = operator.attrgetter("state")
_INITIAL = operator.attrgetter("initial")


def _all_node_ids(transes: list, n: int) -> bool:
    """Every list of ``transes`` holds only plain ints in 0..n-1: ``_node_ids``
    of each, in a few passes at C speed over all of them (a big automaton
    has millions of edges)."""
    if set(map(type, transes)) - {list}:
        return False
    flat = list(chain.from_iterable(transes))
    return not flat or (set(map(type, flat)) == {int} and min(flat) >= 0 and max(flat) < n)


def _node_ids(trans: Any, n: int) -> bool:
    """``trans`` is a list of plain ints in 0..n-1 (checked at C speed: the
    common case; anything else gets a look item by item)."""
    if type(trans) is not list:
        return False
    if not trans:
        return True
    try:
        return set(map(type, trans)) == {int} and min(trans) >= 0 and max(trans) < n
    except TypeError:
        return False


#: ``_ids_in`` looks a set of states up state by state up to this many.
_LOOKUP_STATES = 4096


def _goals(game: Any) -> tuple:
    return game.bdd, tuple(game.sys_goals), tuple(game.env_goals)


@dataclass(eq=False)
class Baseline:
    """What a passed check established about an automaton, kept from one
    ``PatchSession`` step to the next so that the next ``verify_local``
    costs what that patch changed, not the automaton's size.

    It describes ``nodes``, a snapshot of the checked automaton's node list
    (the Node objects themselves: a patch never changes one, it replaces
    those it changes), for the goals of the game it was checked for: per id
    the successor list and initial flag, the predecessors, the ids of each
    state, the edge and initial counts, the goal tables; and, the fact
    ``verify`` does not give, that *no cycle of the automaton is bad,
    reachable or not*.  With that fact the next check needs no
    reachability of the old automaton (``_verify_shared`` re-checks the old
    unreachable ids only because a cycle among them was never looked at):
    a bad cycle of the new automaton without a touched node would be a
    cycle of the old one with the same goal labels.  And the new automaton
    has the fact again when the search for bad cycles through the touched
    nodes, which ``_verify_shared`` runs as if every node were reachable,
    finds none; then ``advance`` updates the tables at the changed ids.
    Otherwise the baseline is rebuilt from the checked automaton
    (``establish``: O(nodes + edges), with an SCC search on all of it) or,
    after a failed check, cleared.

    ``establish`` trusts, as ``verify_local`` does of its old automaton,
    that the automaton passed ``verify``; it checks domains, successor ids
    and the cycles itself.
    """

    nodes: list = field(default_factory=list)
    goals: tuple = ()
    transes: list = field(default_factory=list)
    initial_flags: list = field(default_factory=list)
    preds: list = field(default_factory=list)
    by_state: dict = field(default_factory=dict)
    edges: int = 0
    initial: int = 0
    sys_tables: list = field(default_factory=list)
    env_tables: list = field(default_factory=list)
    # Per id, whether it *waits*: rgrad > 0 and an edge within its mode that
    # does not lower rgrad; per mode, the rgrads of the waiting nodes.
    waiting: bytearray = field(default_factory=bytearray)
    wait_ranks: dict = field(default_factory=dict)
    valid: bool = False

    def describes(self, game: Any, strategy: Strategy) -> bool:
        """The facts are those of ``strategy`` (its very Node objects) for ``game``'s goals."""
        nodes = strategy.nodes
        return (self.valid and len(nodes) == len(self.nodes) and self.goals[0] is game.bdd
                and self.goals == _goals(game)
                and (nodes is self.nodes or not any(map(operator.is_not, nodes, self.nodes))))

    def clear(self) -> None:
        self.valid = False
        self.nodes, self.transes, self.initial_flags, self.preds = [], [], [], []
        self.by_state, self.sys_tables, self.env_tables = {}, [], []
        self.waiting, self.wait_ranks = bytearray(), {}

    def establish(self, game: Any, strategy: Strategy, annotated: bool = True) -> bool:
        """Rebuild the facts from ``strategy`` (which passed ``verify`` for
        ``game``, with Definition 1 if ``annotated``); False, and cleared,
        when some cycle of it is bad.

        With Definition 1 holding on every edge, every bad cycle passes
        through a waiting node (its node of least rgrad, see
        ``_cycles_in_modes``), so the search starts from those only: on a
        1024x1024 gridworld's 521,505 nodes, the few next to the obstacle's
        square.  Otherwise the SCCs of the whole automaton are searched."""
        self.clear()
        c = _Checker(game, strategy, InitMode.ALL_ENV_EXIST_SYS_INIT, annotation=annotated)
        if not c.variables():
            return False
        n = len(strategy.nodes)
        c.domains(range(n))
        c.edges()
        c.annotation_range(range(n))  # (waiting compares ranks)
        if not c.res.ok:
            return False
        waiting = [v for v in range(n) if _waiting(c, v)]
        if annotated:
            floor: dict[int, int] = {}
            for v in waiting:
                node = c.nodes[v]
                floor[node.mode] = min(floor.get(node.mode, node.rgrad), node.rgrad)
            if not _cycles_in_modes(c, set(waiting), floor)[0]:
                return False
        else:
            c.objective(range(n))  # every node taken as reachable
            if not c.res.ok:
                return False
        self.nodes = list(strategy.nodes)
        self.goals = _goals(game)
        self.transes, self.initial_flags = c.transes, c.initial_flags
        self.edges, self.initial = c.res.edges, c.res.initial
        self.sys_tables, self.env_tables = c._sys_tables, c._env_tables
        preds: list[list[int]] = [[] for _ in range(n)]
        by_state: dict[tuple, list[int]] = {}
        for v, (trans, node) in enumerate(zip(self.transes, self.nodes)):
            for x in trans:
                preds[x].append(v)
            by_state.setdefault(tuple(node.state), []).append(v)
        self.preds, self.by_state = preds, by_state
        self.waiting = bytearray(n)
        for v in waiting:
            self.waiting[v] = 1
            node = self.nodes[v]
            self.wait_ranks.setdefault(node.mode, Counter())[node.rgrad] += 1
        self.valid = True
        return True

    def floor(self, modes: Iterable[int], old: list, new: list, waits: dict[int, bool],
              gone: Iterable[int]) -> dict[int, int]:
        """For ``_cycles_in_modes``: per mode of ``modes``, the least rgrad of
        a waiting node of ``new``, where the ids in ``waits`` (id -> waits)
        are those whose waiting may differ from the old automaton's (``old``,
        the nodes described) and ``gone`` the old ids past ``new``'s end."""
        delta: dict[int, Counter] = {}
        for v in chain(waits, gone):
            if v < len(self.waiting) and self.waiting[v]:
                delta.setdefault(old[v].mode, Counter())[old[v].rgrad] -= 1
        for v, w in waits.items():
            if w:
                delta.setdefault(new[v].mode, Counter())[new[v].rgrad] += 1
        out = {}
        for mode in modes:
            ranks = self.wait_ranks.get(mode, Counter()) | Counter()  # (a copy)
            ranks.update(delta.get(mode, ()))
            low = [r for r, k in ranks.items() if k > 0]
            if low:
                out[mode] = min(low)
        return out

    def lists(self, new: list, changed: list[int]) -> tuple[list, list, int, int]:
        """The successor lists, initial flags, edge and initial counts of
        ``new`` (the old automaton's but at the ``changed`` ids, and
        truncated or extended to ``new``'s length)."""
        m, n_old = len(new), len(self.nodes)
        transes, flags = self.transes[:m], self.initial_flags[:m]
        edges = self.edges - sum(map(len, self.transes[m:]))
        initial = self.initial - sum(map(bool, self.initial_flags[m:]))
        for v in changed:
            node = new[v]
            if v < n_old:
                edges -= len(transes[v])
                initial -= bool(flags[v])
                transes[v], flags[v] = node.trans, node.initial
            else:
                transes.append(node.trans)
                flags.append(node.initial)
            edges += len(node.trans)
            initial += bool(node.initial)
        return transes, flags, edges, initial

    def advance(self, game: Any, strategy: Strategy, changed: list[int], n_old: int,
                waits: dict[int, bool]) -> None:
        """Describe ``strategy`` (the old automaton but at the ``changed``
        ids, and ``n_old`` ids before), which passed ``verify_local`` with
        every cycle good, for ``game`` (which has the old goals); ``waits``:
        whether each node waits, for every id where that may have changed."""
        new = strategy.nodes
        m = len(new)
        old_nodes, preds, by_state = self.nodes, self.preds, self.by_state
        gone = [v for v in changed if v < n_old]
        gone.extend(range(m, n_old))
        for v in gone:
            for x in self.transes[v]:
                preds[x].remove(v)
            ids = by_state[tuple(old_nodes[v].state)]
            ids.remove(v)
            if not ids:
                del by_state[tuple(old_nodes[v].state)]
        self.transes, self.initial_flags, self.edges, self.initial = self.lists(new, changed)
        del preds[m:]
        preds.extend([] for _ in range(m - len(preds)))
        for v in changed:
            for x in self.transes[v]:
                preds[x].append(v)
            by_state.setdefault(tuple(new[v].state), []).append(v)
        waiting, ranks = self.waiting, self.wait_ranks
        for v in chain(waits, range(m, n_old)):
            if v < n_old and waiting[v]:
                mode, rank = old_nodes[v].mode, old_nodes[v].rgrad
                count = ranks[mode]
                count[rank] -= 1
                if not count[rank]:
                    del count[rank]
                    if not count:
                        del ranks[mode]
        del waiting[m:]
        waiting.extend(bytes(m - len(waiting)))
        for v, w in waits.items():
            waiting[v] = w
            if w:
                ranks.setdefault(new[v].mode, Counter())[new[v].rgrad] += 1
        self.nodes = list(new)
        self.goals = _goals(game)
        self.valid = True


#: Below this many nodes ``verify_patch`` runs the full ``verify``.  On the
#: paper's 4x20 worlds (session 12: 40 trials per density, each check on a
#: freshly compiled game after the patch), the mean check was, with this
#: limit at 48 / 100 / never: 1.47 / 1.40 / 1.74 ms at density 0.1, 1.16 /
#: 1.10 / 1.17 ms at 0.3, 0.79 / 0.73 / 0.73 ms at 0.5; below about 100
#: nodes ``verify_local``'s fixed cost (the tables of D and N, the diff of
#: the two games) outweighs what it skips, from there on it wins (250
#: nodes: 3.4 against 5.6 ms).
LOCAL_CHECK_FROM = 100


def verify_patch(
    changed_game: Any,
    old_strategy: Strategy | None,
    new_strategy: Strategy,
    region: Any,
    init: InitMode | str = InitMode.ALL_ENV_EXIST_SYS_INIT,
    original_game: Any = None,
    progress: Callable[[Callable[[], str]], None] | None = None,
    baseline: Baseline | None = None,
) -> VerifyResult:
    """The check of a patch's result that ``patch`` and ``gr1patch patch``
    run: ``verify_local`` (same arguments), or on an automaton of fewer than
    ``LOCAL_CHECK_FROM`` nodes the full ``verify``, which is as strong and
    cheaper there (and ``baseline`` is cleared); ``checks[0]`` says which ran."""
    if len(new_strategy.nodes) < LOCAL_CHECK_FROM:
        if baseline is not None:
            baseline.clear()
        res = verify(changed_game, new_strategy, init=init, progress=progress)
        res.checks.insert(0, f"full (a small automaton: {len(new_strategy.nodes)} nodes)")
        return res
    return verify_local(changed_game, old_strategy, new_strategy, region, init=init,
                        original_game=original_game, progress=progress, baseline=baseline)


def verify_local(
    changed_game: Any,
    old_strategy: Strategy | None,
    new_strategy: Strategy,
    region: Any,
    touched_nodes: Iterable[int] = (),
    init: InitMode | str = InitMode.ALL_ENV_EXIST_SYS_INIT,
    annotation: bool = True,
    original_game: Any = None,
    progress: Callable[[Callable[[], str]], None] | None = None,
    baseline: Baseline | None = None,
) -> VerifyResult:
    """Incremental ``verify`` of ``new_strategy`` for ``changed_game`` after a patch.

    ``baseline`` (a ``PatchSession``'s, across its steps): if it describes
    ``old_strategy`` for ``original_game``, the O(nodes) passes below are
    replaced by look-ups in it (see ``Baseline``); on return it describes
    ``new_strategy`` for ``changed_game`` if the check passed and no cycle
    of ``new_strategy`` is bad, reachable or not, and is invalid otherwise.

    Preconditions (the caller's): ``old_strategy`` passed ``verify`` (with
    the same ``annotation``) for ``original_game``; ``region`` is a BDD of
    states containing the neighbourhood N of the change (the ``.edc``'s N
    suffices; the grown N is fine too).  Checked here, symbolically
    (``_local_precondition``): the two games share variables, initial
    conditions and goals, and D -- the states whose outgoing transitions
    differ, ``exists next. (T xor T')`` -- lies in N.  ``.edc`` files meet
    this when every changed edge starts in N (``restrict``/``relax`` with
    S1 in N, ``blocksys``/``blockenv`` of a value entered only from N).
    When D leaves N, the nodes whose state lies in D \\ N are re-checked
    as well (a ``blocksys`` of a cell also changes the moves out of the
    obstacle cells, which no node carries, so this costs nothing there),
    except where D \\ N only lost env moves (a ``blockenv`` removes the
    moves into its value from every state): there only the nodes with a
    successor entering an env valuation that some removed move enters are
    re-checked, since the other nodes' moves all stay legal and fewer env
    moves need no more successors; when these are more than half the
    automaton, or ``old_strategy`` /
    ``original_game`` is missing, or initial conditions or goals differ,
    the full ``verify`` runs instead and ``checks[0]`` says why.

    When at least half the new nodes are the old node at their id, or
    differ from it only by a rank shift, as a patch leaves them,
    ``_verify_shared`` decides what to re-check by id instead (its
    docstring says how and why that suffices): O(nodes) only in passes at C
    speed (the old Node objects a patch kept are found by identity), a
    walk of the old automaton and the objective's search along the touched
    nodes' modes.  Otherwise (the nodes were renumbered), as follows.

    What is re-checked (the same per-node and per-edge checks as ``verify``,
    shared code): nodes are matched to old nodes by their (state, mode) key
    (unique in both automata); a new node is *touched* if it is unmatched,
    its state lies in N (or it is one of the nodes of D above), it is
    listed in ``touched_nodes``, or it differs from its old node in
    successor keys, initial flag, or ``rgrad == 0``, or its old node was
    unreachable.  Then:

    - domains, env-move coverage / legality and Definition 1 item 1 on the
      touched nodes; item 2/3 on the edges out of touched nodes and on every
      other edge whose ``rgrad`` order (<, =, >) differs from the old edge's
      (a patch rescales a mode's ranks: an order-preserving renumbering
      keeps every comparison, so those edges keep their verdict);
    - initial coverage if the set of initial states changed;
    - the SCC objective on the nodes lying on a (goal-free) cycle through a
      *fresh* node (a touched node that is unmatched, was unreachable, or has
      an edge its old node lacks), found by a forward and a backward search
      from them.

    Why that suffices: an untouched node has the same state, mode, successor
    states and annotation (up to order) as a node of the old automaton, its
    state is not in D so ENVTRANS/SYSTRANS out of it are the original ones
    (or it only lost env moves, none of them one it takes), and goals are
    unchanged; the strategy check and
    Definition 1 are per node / per edge and read only these, so they keep
    the old (passing) verdict.  A bad cycle made only of untouched nodes
    would be a cycle of the old automaton with the same goal labels,
    reachable there (unreachable old nodes count as touched), which the old
    ``verify`` excluded; so every bad cycle meets a touched node.  The same
    holds for a cycle whose every edge joins matched, formerly reachable
    nodes by an edge of the old automaton, whether or not its nodes are
    touched (a node that only lost edges, as after a ``blockenv``); so every
    bad cycle has a fresh node, and an untouched node is never fresh.

    Cost: the BDD work (ENVTRANS/SYSTRANS cofactors, cubes) only on the
    touched nodes, plus a few BDD operations on the whole relations for D;
    the rest is O(nodes + edges) Python list and dict work (matching, the
    rank-order comparison, reachability, membership in N and D, goal
    labels looked up in tables enumerated once per goal).  The SCC check
    (networkx, O(nodes + edges) of the graph it is given) runs only on the
    nodes of goal-free cycles through touched nodes; the forward search
    that finds them may walk much of the automaton (a play leaves N and
    avoids goal i until it reaches it), at one table lookup per node.
    Rerunning the SCC check on the whole automaton would cost the same
    order; the restriction saves the networkx graph construction.
    """
    init = InitMode(init) if not isinstance(init, InitMode) else init
    base = None
    if baseline is not None:
        if old_strategy is not None and original_game is not None and baseline.describes(original_game,
                                                                                          old_strategy):
            base = baseline
        baseline.valid = False  # until this check passes
    try:
        res, step = _verify_local(changed_game, old_strategy, new_strategy, region, touched_nodes, init,
                                  annotation, original_game, progress, base)
    except BaseException:
        if baseline is not None:
            baseline.clear()
        raise
    if baseline is not None:
        if not res.ok:
            baseline.clear()
        elif step is not None:
            baseline.advance(changed_game, new_strategy, *step)
        else:
            baseline.establish(changed_game, new_strategy, annotation)
    return res


def _verify_local(changed_game, old_strategy, new_strategy, region, touched_nodes, init, annotation,
                  original_game, progress, base):
    """``verify_local``'s result, and when ``base`` was used and every cycle
    of ``new_strategy`` was found good, what ``Baseline.advance`` needs."""
    why = None
    changed = split = None
    if old_strategy is None:
        why = "no old strategy given"
    elif original_game is None:
        why = "no original game given"
    else:
        why, diff = _local_precondition(original_game, changed_game, region)
        if why is None:
            if base is not None:
                changed = _changed_ids(new_strategy.nodes, old_strategy.nodes)
                split = _split(changed, old_strategy.nodes, new_strategy.nodes)
                if split is None:
                    base = None
            rewritten = set(split[0]) if split is not None else set()
            moved = _ids_in(changed_game, diff.moved, new_strategy, base, rewritten)
            moved += _entering(changed_game, diff, new_strategy)
            if 2 * len(moved) > len(new_strategy.nodes):
                why = (f"the changes alter transitions out of the states of {len(moved)} of the "
                       f"{len(new_strategy.nodes)} nodes outside N")
        if why is None and (old_strategy.env != new_strategy.env or old_strategy.sys != new_strategy.sys):
            why = "the old and new strategies declare different variables"
    if why is not None:
        res = verify(changed_game, new_strategy, init=init, annotation=annotation, progress=progress)
        res.checks.insert(0, f"full (incremental not applicable: {why})")
        return res, None

    game = changed_game
    new, old = new_strategy.nodes, old_strategy.nodes
    n_old = len(old)
    if base is not None:
        c = _Checker(game, new_strategy, init, annotation, progress=progress, base=base,
                     lists=base.lists(new, changed))
    else:
        c = _Checker(game, new_strategy, init, annotation, progress=progress)
    if not c.variables():
        return c.res, None
    if changed is None:
        changed = _changed_ids(new, old)
        split = _split(changed, old, new)
    if split is not None:
        shared = _verify_shared(c, old, region, moved, touched_nodes, changed, *split, base=base)
        if shared is not None:
            return shared
    c.edges()

    # Match new nodes to old ones by a (state, mode) key unique on both sides.
    old_keys = [_key(node) for node in old]
    new_keys = [_key(node) for node in new]
    old_by_key = {k: u for u, k in enumerate(old_keys)}
    new_by_key = {k: v for v, k in enumerate(new_keys)}
    dup_old = _duplicates(old_keys) if len(old_by_key) < n_old else set()
    dup_new = _duplicates(new_keys) if len(new_by_key) < len(new) else set()
    get = old_by_key.get
    if dup_old or dup_new:
        match: list[int | None] = [None if k in dup_old or k in dup_new else get(k) for k in new_keys]
    else:
        match = [get(k) for k in new_keys]
    # A state of True or 1.0 where the old node's has 1 matches it, but fails
    # the domain check: such a node is not matched, so it is re-checked.
    for v in compress(range(len(new)), map(operator.not_, map(_exact, map(_STATE, new)))):
        match[v] = None

    old_trans = list(map(_TRANS, old))
    old_succs = old_trans if _all_node_ids(old_trans, n_old) else [
        t if _node_ids(t, n_old) else [j for j in t if isinstance(j, int) and 0 <= j < n_old] for t in old_trans]
    old_reach: set[int] = {u for u, n in enumerate(old) if n.initial}
    stack = list(old_reach)
    while stack:
        u = stack.pop()
        for x in old_succs[u]:
            if x not in old_reach:
                old_reach.add(x)
                stack.append(x)

    in_region = set(_nodes_in(game, region, new_strategy))
    touched = set(in_region)
    touched.update(moved)
    touched.update(v for v in touched_nodes if 0 <= v < len(new))
    for v, node in enumerate(new):
        if v in touched:
            continue
        u = match[v]
        if u is None or u not in old_reach:
            touched.add(v)
            continue
        o = old[u]
        if (
            o.initial != node.initial
            or (o.rgrad == 0) != (node.rgrad == 0)
            or len(c.succs[v]) != len(node.trans)
            or not _same_successors([match[w] for w in c.succs[v]], old_succs[u])
        ):
            touched.add(v)
    order = sorted(touched)

    c.domains(order)
    old_init = {tuple(n.state) for n in old if n.initial}
    new_init = {tuple(new[i].state) for i in c.initial_nodes()}
    if old_init != new_init or any(not c.good[i] for i, n in enumerate(new) if n.initial):
        c.initial()
    c.moves(order)
    edges_checked = 0
    if annotation:
        c.annotation_range(range(len(new)))  # plain integer tests
        for v in order:
            c.annotation_goal(v)
            for w in c.succs[v]:
                c.annotation_edge(v, w)
                edges_checked += 1
        # Untouched nodes' successors are matched (their keys are the old
        # successors'); if, within every mode, the untouched nodes' ranks
        # kept their order, so did each edge between two of them, and only
        # the edges into touched nodes need a look.
        kept = _rank_order_kept(new, old, match, touched)
        # Otherwise (a patch may shift the ranks of a mode's kept nodes by
        # different amounts) an edge whose two ends moved by the same amount
        # kept its order, and only the others are compared.
        shift = _rank_shifts(new, old, match)
        for v, node in enumerate(new):
            if v in touched or (kept and touched.isdisjoint(c.succs[v])):
                continue
            o = old[match[v]]  # untouched: matched
            sv = shift[v]
            for w in c.succs[v]:
                if sv is not None and shift[w] == sv:
                    continue
                x = match[w]
                ow = old[x] if x is not None else None
                if ow is None or _cmp(node.rgrad, new[w].rgrad) != _cmp(o.rgrad, ow.rgrad):
                    c.annotation_edge(v, w)
                    edges_checked += 1
    reach = c.reachable()

    def fresh(v: int) -> bool:
        """Unmatched, unreachable before, or with an edge the old automaton lacks."""
        u = match[v]
        if u is None or u not in old_reach:
            return True
        before = old_succs[u]
        return any(match[w] not in before for w in c.succs[v])

    examined = c.objective(reach, sources={v for v in touched if v in reach and fresh(v)})
    c.res.checks.insert(
        0,
        f"incremental: {len(touched)} of {len(new)} node(s) re-checked "
        f"({len(in_region)} in the N given), {edges_checked} edge(s), objective on {examined} node-goal pair(s)",
    )
    return c.res, None


_INTS = frozenset((int,))


def _exact(state) -> bool:
    """Every value of ``state`` is an int (not a bool, a float or anything
    else equal to one), at C speed."""
    return _INTS.issuperset(map(type, state))


def _changed_ids(new: list, old: list) -> list[int]:
    """Ids whose node is not the old automaton's own Node object at that id
    (in a few passes at C speed), and the ids past the old automaton's end."""
    k = min(len(new), len(old))
    out = list(compress(range(k), map(operator.is_not, new, old)))
    out.extend(range(k, len(new)))
    return out


def _waiting(c: _Checker, v: int) -> bool:
    """Node ``v`` has rgrad > 0 and an edge within its mode that does not
    lower rgrad (of well-formed annotations: after annotation-range)."""
    nodes = c.nodes
    node = nodes[v]
    rank, mode = node.rgrad, node.mode
    if rank == 0:
        return False
    for w in c.succs[v]:
        succ = nodes[w]
        if succ.mode == mode and succ.rgrad >= rank:
            return True
    return False


def _split(changed: list[int], old: list, new: list) -> tuple[list[int], dict[int, int]] | None:
    """The ``changed`` ids split into *rewritten* ones and *re-ranked* ones
    (id -> new rgrad - old rgrad), as ``_verify_shared`` defines them; None
    when more than half the new nodes are rewritten."""
    m, n_old = len(new), len(old)
    rewritten: list[int] = []
    shift: dict[int, int] = {}
    for v in changed:
        if v < n_old:
            a, b = old[v], new[v]
            # (_exact and the types: a value of 1.0 where the old one has 1 is
            # equal, but fails a check the old value passed, so it must be
            # re-checked)
            if (a.state == b.state and _exact(b.state) and a.mode == b.mode and type(a.mode) is type(b.mode)
                    and a.initial == b.initial and a.trans == b.trans and _exact(b.trans)):
                ra, rb = a.rgrad, b.rgrad
                if ra == rb and type(ra) is type(rb):
                    continue
                if type(ra) is int and type(rb) is int and rb >= 0 and (ra == 0) == (rb == 0):
                    shift[v] = rb - ra
                    continue
        rewritten.append(v)
        if 2 * len(rewritten) > m:
            return None
    return rewritten, shift


def _ids_in(game: Any, u: Any, strategy: Strategy, base: Baseline | None, rewritten: set[int]) -> list[int]:
    """``_nodes_in(game, u, strategy)``, by ``base``'s ids per state when
    ``u`` has at most ``_LOOKUP_STATES`` states: ``base`` describes the old
    automaton, where every id of ``strategy`` below its length that is not
    in ``rewritten`` has its old state; the ids in ``rewritten`` are
    looked at one by one."""
    if u == game.false:
        return []
    if base is None or game.count(u) > _LOOKUP_STATES:
        return _nodes_in(game, u, strategy)
    states = coder(game).states(u)
    nodes, m = strategy.nodes, len(strategy.nodes)
    get = base.by_state.get
    out = [v for st in states for v in get(st, ()) if v < m and v not in rewritten]
    if rewritten:
        wanted = set(states)
        n_vars = len(game.variables)
        for v in rewritten:
            if v < m:
                st = nodes[v].state
                try:
                    if len(st) == n_vars and _exact(st) and tuple(st) in wanted:
                        out.append(v)
                except TypeError:  # not a state at all: fails the domain check
                    pass
    out.sort()
    return out


def _verify_shared(c: _Checker, old: list, region: Any, moved: list[int], touched_nodes: Iterable[int],
                   changed: list[int], rewritten: list[int], shift: dict[int, int],
                   base: Baseline | None = None) -> tuple[VerifyResult, tuple | None] | None:
    """``verify_local`` by node id, when at most half the new nodes differ
    from the old node at their id other than by a rank shift: as a patch
    leaves an automaton (it edits a copy-on-write list of the old Node
    objects, and may shift the ranks above a gap).  No node needs matching
    by key.  ``changed``: the ids whose Node object is not the old one (the
    others are *shared*).  None when too many ids changed, or ``old``'s
    successor lists are not node ids (which its verification rules out):
    the caller then matches by key.

    A changed id whose node equals the old one but for rgrad is *re-ranked*
    if both ranks are integers, 0 in both or in neither; the others are
    *rewritten*.  A shared or re-ranked node has the state, mode, initial
    flag and successor ids the old (verified) automaton gave it, and so,
    when its successors are not rewritten, its old moves between unchanged
    states; the per-node and per-edge checks keep their old verdict there,
    outside N and the changed states outside N (``moved``), except rule 2's
    rank comparison on an edge whose ends shifted by different amounts,
    which is redone.  Re-checked in full (*touched*): the rewritten ids, the
    nodes with a successor id rewritten or gone (their moves and edges read
    that successor), the nodes in N or ``moved``, ``touched_nodes``, and the
    ids of old nodes that were unreachable.  A bad cycle without a touched
    node would consist of untouched nodes joined by old edges, reachable in
    the old automaton (its unreachable ids are touched) with the same goal
    labels, which the old ``verify`` excluded; so the SCC objective is
    checked only on cycles through touched nodes.  It is first run as if
    every node were reachable (a superset, so a pass is a pass) and, only if
    that finds a bad cycle, again on the reachable part.

    With ``base``, a Baseline of ``old``: the nodes pointing at a rewritten
    or gone id are found among its old predecessors (a node that is not
    rewritten has its old successor list), N's nodes by its ids per state,
    the old unreachable ids need no re-check (no cycle of ``old`` is bad,
    reachable or not), and the cycle search stops below each mode's least
    waiting rank (``Baseline.floor``).  Returns the result and, when the
    search as if every node were reachable found no bad cycle, what
    ``Baseline.advance`` needs (else None in its place).
    """
    new = c.nodes
    m, n_old = len(new), len(old)
    ids = set(rewritten)
    ids.update(range(m, n_old))
    lists = c.transes
    if base is not None:
        # Who points at an id is in the old automaton's predecessor lists:
        # a node that is not rewritten has its old successor list.
        into = {p for x in ids if x < n_old for p in base.preds[x]}
        pointing = sorted(v for v in into if v < m and v not in ids and not ids.isdisjoint(lists[v]))
    else:
        lists = list(lists)
        for v in rewritten:
            lists[v] = ()  # touched anyway; and its list may hold anything
        pointing = list(compress(range(m), map(operator.not_, map(ids.isdisjoint, lists))))
        # The old successor lists and initial flags: a shared node's are the new ones.
        k = min(m, n_old)
        old_succs = c.transes[:k]
        old_succs.extend(n.trans for n in old[k:])
        for v in changed:
            if v < k:
                old_succs[v] = old[v].trans
        changed_ids = set(changed)
        stack = [u for u in compress(range(k), c.initial_flags) if u not in changed_ids]
        stack.extend(v for v in chain(changed, range(k, n_old)) if v < n_old and old[v].initial)
        old_reach = bytearray(n_old)
        for u in stack:
            old_reach[u] = 1
        try:
            while stack:
                for x in old_succs[stack.pop()]:
                    if not old_reach[x]:
                        old_reach[x] = 1
                        stack.append(x)
        except (IndexError, TypeError):  # not a verified automaton after all (ids are checked on the new one)
            return None

    # The other nodes' successor ids are the old ones, and none is gone.
    c.edges(sorted(chain(rewritten, pointing)))
    in_region = _ids_in(c.game, region, c.strategy, base, ids)
    touched = set(rewritten)
    touched.update(pointing)
    touched.update(in_region)
    touched.update(moved)
    touched.update(v for v in touched_nodes if 0 <= v < m)
    if base is None:
        touched.update(compress(range(min(m, n_old)), map(operator.not_, old_reach)))
    order = sorted(touched)

    c.domains(order)
    # (not a closure over c: a cycle through the checker would keep its
    # BDDs alive past the command, which CUDD reports at exit)
    good, nodes, n_goals = c.good, c.nodes, c.n_goals
    c._rankable = _Lazy(lambda k: good[k] and _in_range(nodes[k], n_goals))
    was_initial = [old[u].state for u in chain(rewritten, range(m, n_old)) if u < n_old and old[u].initial]
    is_initial = [new[v].state for v in rewritten if new[v].initial]
    if not _same_multiset(was_initial, is_initial) or any(new[v].initial and not c.good[v] for v in order):
        c.initial()
    c.moves(order)
    edges_checked = 0
    if c.annotation:
        c.annotation_range(order)
        for v in order:
            c.annotation_goal(v)
            for w in c.succs[v]:
                c.annotation_edge(v, w)
                edges_checked += 1
        if shift:
            # Rule 2 compares the ranks of an edge's ends: redone where
            # they shifted by different amounts (an untouched end that is
            # not re-ranked kept its rank).
            into = set(shift)
            if base is not None:
                ends = {p for x in into for p in base.preds[x] if p < m and not into.isdisjoint(lists[p])}
            else:
                ends = set(compress(range(m), map(operator.not_, map(into.isdisjoint, lists))))
            ends.update(shift)
            for v in sorted(ends - touched):
                sv = shift.get(v, 0)
                for w in c.succs[v]:
                    if shift.get(w, 0) != sv:
                        c.annotation_edge(v, w)
                        edges_checked += 1

    sources = {v for v in order if c.good[v]}
    real = c.res
    waits = floor = None
    if base is not None and c.annotation and real.ok:
        # The nodes whose waiting (Baseline) may differ from the old one's:
        # changed ones, and those with a successor changed or gone.
        redo = {v for v in changed if v < m}
        redo.update(pointing)
        redo.update(p for x in shift for p in base.preds[x] if p < m)
        waits = {v: _waiting(c, v) for v in redo}
        floor = base.floor({nodes[v].mode for v in sources}, old, nodes, waits, range(m, n_old))
    closed = False  # no bad cycle through the sources, reachable or not
    if c.annotation and real.ok:
        clean, examined = _cycles_in_modes(c, sources, floor)
        where = f"objective on {examined} node(s), cycles within a mode"
        if clean:
            real.checks.append("objective")
            closed = True
    else:
        c.res = VerifyResult()
        try:
            examined = c.objective(_Good(c.good), sources)
            clean = c.res.ok
        finally:
            trial, c.res = c.res, real
        where = f"objective on {examined} node-goal pair(s)"
        if clean:
            real.checks.extend(trial.checks)
            closed = True
    if not clean:
        reach = c.reachable()
        examined = c.objective(reach, {v for v in sources if v in reach})
        where = f"objective on {examined} node-goal pair(s)"
    real.checks.insert(
        0,
        f"incremental: {len(touched)} of {m} node(s) re-checked ({len(in_region)} in the N given), "
        f"{edges_checked} edge(s), {where}; {m - len(rewritten)} node(s) kept as they were"
        + (f" ({len(shift)} re-ranked)" if shift else "")
        + ("; the old automaton's facts from the session's baseline" if base is not None else ""),
    )
    # With the old automaton's every cycle good, so is the new one's: a
    # cycle without a touched node is an old one (see Baseline).
    return real, ((changed, n_old, waits) if waits is not None and closed else None)


def _cycles_in_modes(c: _Checker, sources: set[int], floor: dict[int, int] | None = None) -> tuple[bool, int]:
    """(no bad cycle through ``sources`` as if every node were reachable,
    nodes searched), when the annotation holds on every edge.

    Then every cycle avoiding some sys goal i stays in one mode at rgrad > 0:
    in mode i, rgrad 0 would be goal i (rule 1) and only out of rgrad 0 may
    the mode change (rule 2); so a cycle that changes mode advances through
    all modes cyclically, entering mode i or skipping it at a node that
    satisfies goal i (rule 3).  Conversely a cycle in mode m at rgrad > 0
    avoids goal m.  So the bad cycles are the cycles meeting every env goal
    among the nodes of one mode at rgrad > 0, searched forward from the
    sources without leaving their mode: on a gridworld, the path to the
    mode's goal, not the other modes' paths back to N.

    When every edge out of the nodes searched strictly decreases rgrad (an
    integer: annotation-range held), they hold no cycle at all and the SCCs are
    not computed: on a gridworld without waiting for the obstacle, the
    common case, that was half of this search.

    ``floor``: per mode, the least rgrad of a node of the mode at rgrad > 0
    with an edge that does not lower rgrad (none: no entry).  A cycle's node
    of least rgrad is such a node, so no node below the floor lies on a
    cycle, and the search stops there (on a gridworld, where the robot
    waits for the obstacle, instead of at the mode's goal).
    """
    nodes, succs, good = c.nodes, c.succs, c.good
    inside = bytearray(len(nodes))
    keep: list[int] = []
    flat = False  # an edge out of a searched node whose rgrad does not decrease
    nowhere = float("inf")
    for s in sources:
        src = nodes[s]
        if inside[s] or src.rgrad == 0:
            continue
        mode = src.mode
        low = 1 if floor is None else floor.get(mode, nowhere)
        if src.rgrad < low:
            continue
        inside[s] = 1
        keep.append(s)
        stack = [s]
        while stack:
            v = stack.pop()
            rank = nodes[v].rgrad
            for w in succs[v]:
                node = nodes[w]
                if node.rgrad >= rank:
                    flat = True
                if not inside[w] and node.mode == mode and node.rgrad >= low and good[w]:
                    inside[w] = 1
                    keep.append(w)
                    stack.append(w)
    if not flat:
        return True, len(keep)
    n_env = len(c.game.env_goals)
    for comp in strongly_connected(keep, succs):
        if len(comp) == 1 and comp[0] not in succs[comp[0]]:
            continue
        if all(any(c.sat_env(v)[j] for v in comp) for j in range(n_env)):
            return False, len(keep)
    return True, len(keep)


class _Lazy(dict):
    """``f(k)`` by ``[k]``, each computed once."""

    def __init__(self, f: Callable[[int], Any]):
        super().__init__()
        self.f = f

    def __missing__(self, k: int) -> Any:
        v = self[k] = self.f(k)
        return v


class _Good:
    """The nodes with a well-formed state, as ``_Checker.objective``'s
    ``reach``: a superset of the reachable ones, at no cost."""

    __slots__ = ("good",)

    def __init__(self, good: list[bool]):
        self.good = good

    def __contains__(self, v: int) -> bool:
        return self.good[v]


def _same_multiset(a: list, b: list) -> bool:
    try:
        return Counter(map(tuple, a)) == Counter(map(tuple, b))
    except TypeError:  # a state holding something unhashable: not the same
        return False


def _entering(game: Any, diff: _Difference, strategy: Strategy) -> list[int]:
    """Nodes in ``diff.restricted`` with a successor whose env values
    ``diff.removed_env`` holds: the only ones there whose moves may have
    turned illegal (their other moves are still allowed, and fewer env
    moves need no more successors)."""
    removed = diff.removed_env
    if not removed:
        return []
    nodes, k = strategy.nodes, len(game.env_vars)
    # At C speed where the states are tuples and the successor lists hashable ids.
    try:
        env_parts = map(operator.itemgetter(slice(0, k)), map(_STATE, nodes))
        into = set(compress(range(len(nodes)), map(removed.__contains__, env_parts)))
        entering = list(compress(range(len(nodes)), map(operator.not_, map(into.isdisjoint, map(_TRANS, nodes)))))
    except TypeError:
        into = {w for w, node in enumerate(nodes) if tuple(node.state[:k]) in removed}
        entering = [v for v, node in enumerate(nodes) if _meets(into, node.trans)]
    if not entering:
        return []
    inside = _GoalTable(game, diff.restricted)
    n_vars = len(game.variables)
    return [v for v in entering if len(nodes[v].state) == n_vars and inside(nodes[v].state)]


def _meets(ids: set[int], trans: list) -> bool:
    try:
        return not ids.isdisjoint(trans)
    except TypeError:  # a successor that is not even hashable: look at the node
        return True


def _same_successors(now: list, before: list[int]) -> bool:
    """The matched ids of a node's successors are its old node's successors
    (as a multiset; an unmatched successor, None, never is)."""
    if now == before:
        return True
    if None in now or len(now) != len(before):
        return False
    return sorted(now) == sorted(before)


def _rank_order_kept(new: list, old: list, match: list, touched: set[int]) -> bool:
    """Within each mode, ``rgrad`` of the untouched (so matched) nodes is a
    strictly increasing function of their old ``rgrad`` (what Algorithm 2's
    rescaling does to kept nodes): then every comparison between two of them
    is the old one.  Definition 1 compares ranks only along edges inside a
    mode."""
    by_mode: dict[Any, list[tuple[int, int]]] = {}
    for v, u in enumerate(match):
        if u is None or v in touched:
            continue
        a, b = old[u].rgrad, new[v].rgrad
        if type(a) is not int or type(b) is not int:
            return False
        by_mode.setdefault(new[v].mode, []).append((a, b))
    for pairs in by_mode.values():
        pairs.sort()
        for (a1, b1), (a2, b2) in zip(pairs, pairs[1:]):
            if (b1 != b2) if a1 == a2 else (b1 >= b2):
                return False
    return True


def _rank_shifts(new: list, old: list, match: list) -> list[int | None]:
    """Per new node, its ``rgrad`` minus its old node's (None when unmatched
    or not both plain integers)."""
    out: list[int | None] = [None] * len(new)
    for v, u in enumerate(match):
        if u is not None:
            a, b = new[v].rgrad, old[u].rgrad
            if type(a) is int and type(b) is int:
                out[v] = a - b
    return out


def _cmp(a, b) -> int:
    return (a > b) - (a < b)


def _nodes_in(game: Any, u: Any, strategy: Strategy) -> list[int]:
    """Nodes (with a well-formed state) whose state lies in the set ``u``."""
    if u == game.false:
        return []
    table = _GoalTable(game, u)
    n_vars = len(game.variables)
    states = list(map(_STATE, strategy.nodes))
    # (a state outside the domains may be misread either way, see
    # _GoalTable, but such a node is re-checked anyway: it cannot match a
    # node of the valid old automaton)
    if set(map(len, states)) == {n_vars}:
        fast = table.holding(states)
        if fast is not None:
            return fast
    return [i for i, st in enumerate(states) if len(st) == n_vars and table(st)]


def _report_missing_init(res, game, missing, care_vars, decode, var_names, message) -> None:
    if missing == game.bdd.false:
        return
    for k, m in enumerate(game.bdd.pick_iter(missing, care_vars=care_vars)):
        values = decode(m)
        res.add("initial", f"{message}: {_fmt_state(dict(zip(var_names, values)))}",
                [], [dict(zip(var_names, values))])
        if k + 1 >= MAX_PER_KIND:
            # count the rest without listing them
            total = int(round(game.bdd.count(missing, nvars=len(care_vars)))) if care_vars else 1
            res.counts["initial"] += max(0, total - MAX_PER_KIND)
            break


def mark_initial(game: Any, strategy: Strategy) -> int:
    """Flag as initial every node whose state satisfies ``ENVINIT & SYSINIT``.

    For strategies that carry no initial flags (aut version 0).  (Under
    ``ONE_SIDE_INIT`` one of the two is empty, so this is the other.)
    Returns the number of nodes flagged.
    """
    cond = game.env_init & game.sys_init & game.care
    names = len(game.variables)
    count = 0
    for node in strategy.nodes:
        if len(node.state) != names or not all(
            isinstance(x, int) and v.low <= x <= v.high for v, x in zip(game.variables, node.state)
        ):
            continue
        if game.bdd.let(game.state_assignment(node.state), cond) == game.bdd.true:
            node.initial = True
            count += 1
    return count
