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
   goal").  With Theorem 3 this certifies a winning strategy.
5. ``objective``, independently of the annotation: for each sys goal i, the
   part of the automaton reachable from the initial nodes, minus the nodes
   satisfying goal i, has no strongly connected component with a cycle that
   meets every env goal (no env goals: no cycle at all).  This is exactly
   "every infinite execution from an initial node visits goal i infinitely
   often or eventually avoids some env goal".

Loops run over automaton nodes and edges only, never over the state space.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import networkx as nx

from gr1patch.grammar.ast import InitMode

from .automaton import Strategy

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
            "annotation": self.annotation,
            "checks": self.checks,
            "counts": {k: self.counts[k] for k in KINDS if k in self.counts},
            "violations": {
                k: [v.to_json(strategy) for v in self.violations[k]]
                for k in KINDS
                if k in self.violations
            },
        }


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


def verify(
    game: Any,
    strategy: Strategy,
    init: InitMode | str = InitMode.ALL_ENV_EXIST_SYS_INIT,
    annotation: bool = True,
) -> VerifyResult:
    """Check ``strategy`` against ``game`` (a compiled spec); see the module docstring."""
    init = InitMode(init) if not isinstance(init, InitMode) else init
    bdd = game.bdd
    nodes = strategy.nodes
    res = VerifyResult(
        nodes=len(nodes),
        edges=sum(len(n.trans) for n in nodes),
        initial=sum(1 for n in nodes if n.initial),
        annotation=annotation,
        init=init,
    )
    names = [v.name for v in game.variables]

    def named(state) -> dict[str, int]:
        return dict(zip(names, state))

    # -- 1. variables, domains, edges --------------------------------------
    res.checks.append("variables")
    env_decl, sys_decl = _spec_variables(game)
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
        return res  # states cannot be interpreted

    res.checks.append("domains")
    good = [True] * len(nodes)
    for i, node in enumerate(nodes):
        st = node.state
        if len(st) != len(names):
            good[i] = False
            res.add("domain", f"state has {len(st)} values, expected {len(names)}", [i])
            continue
        bad = [
            f"{v.name}={x} not in [{v.low},{v.high}]"
            for v, x in zip(game.variables, st)
            if isinstance(x, bool) or not isinstance(x, int) or not v.low <= x <= v.high
        ]
        if bad:
            good[i] = False
            res.add("domain", "; ".join(bad), [i], [named(st)])
    for i, node in enumerate(nodes):
        for j in node.trans:
            if not (isinstance(j, int) and 0 <= j < len(nodes)):
                res.add("edge", f"successor {j!r} is not a node (0..{len(nodes) - 1})", [i])
    succs = [
        [j for j in node.trans if isinstance(j, int) and 0 <= j < len(nodes)] for node in nodes
    ]

    # Per-node BDD constants, valid nodes only.
    assignment = {i: game.state_assignment(nodes[i].state) for i in range(len(nodes)) if good[i]}

    def holds(i: int, u) -> bool:
        return bdd.let(assignment[i], u) == bdd.true

    # -- 2. initial coverage ------------------------------------------------
    res.checks.append(f"initial ({init.value})")
    initial_nodes = [i for i, n in enumerate(nodes) if n.initial and good[i]]
    spec = game.spec
    if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
        cond = game.env_init & game.sys_init
        covered = bdd.false
        for i in initial_nodes:
            if holds(i, cond):
                covered |= game.state_cube(nodes[i].state)
            else:
                res.add("initial", "initial node's state violates ENVINIT & SYSINIT",
                        [i], [named(nodes[i].state)])
        missing = game.env_init & ~bdd.exist(game.y_bits, covered)
        _report_missing_init(
            res, game, missing, game.x_bits, game.decode_env,
            [v.name for v in game.env_vars],
            "no initial node with this env valuation (satisfying ENVINIT) and a state satisfying SYSINIT",
        )
    elif init is InitMode.ALL_INIT or spec.sys_init is None or spec.env_init is not None:
        cond = game.env_init & game.sys_init & game.care
        covered = bdd.false
        for i in initial_nodes:
            if holds(i, cond):
                covered |= game.state_cube(nodes[i].state)
            else:
                res.add("initial", "initial node's state violates ENVINIT & SYSINIT",
                        [i], [named(nodes[i].state)])
        missing = cond & ~covered
        _report_missing_init(
            res, game, missing, game.x_bits + game.y_bits, game.decode, names,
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
    res.checks.append("strategy")
    for i, node in enumerate(nodes):
        if not good[i]:
            continue
        a = assignment[i]
        allowed_env = bdd.let(a, game.env_trans)  # over env' bits
        sys_ok = bdd.let(a, game.sys_trans)  # over env', sys' bits
        legal = allowed_env & sys_ok
        targets = [j for j in succs[i] if good[j]]
        s = bdd.false
        for j in targets:
            s |= game.state_cube(nodes[j].state, primed=True)
        missing = allowed_env & ~bdd.exist(game.yp_bits, s)
        if missing != bdd.false:
            env_names = [v.name for v in game.env_vars]
            examples = []
            for m in bdd.pick_iter(missing, care_vars=game.xp_bits):
                examples.append(_fmt_state(dict(zip(env_names, game.decode_env(m, primed=True)))))
                if len(examples) == 3:
                    break
            total = int(round(bdd.count(missing, nvars=len(game.xp_bits)))) if game.xp_bits else 1
            more = f" (and {total - len(examples)} more)" if total > len(examples) else ""
            res.add(
                "missing-move",
                f"from {_fmt_state(named(node.state))}, {total} env move(s) allowed by ENVTRANS "
                f"have no successor: {', '.join(examples)}{more}",
                [i], [named(node.state)],
            )
        if s & ~legal != bdd.false:
            for j in targets:
                c = game.state_cube(nodes[j].state, primed=True)
                if c & ~allowed_env != bdd.false:
                    res.add("illegal-env",
                            f"{_fmt_state(named(node.state))} -> {_fmt_state(named(nodes[j].state))}: "
                            "ENVTRANS does not allow this env move",
                            [i, j], [named(node.state), named(nodes[j].state)])
                elif c & ~sys_ok != bdd.false:
                    res.add("illegal-sys",
                            f"{_fmt_state(named(node.state))} -> {_fmt_state(named(nodes[j].state))}: "
                            "SYSTRANS does not allow this move",
                            [i, j], [named(node.state), named(nodes[j].state)])

    # Goal satisfaction per node (used by the annotation and objective checks).
    n_goals = len(game.sys_goals)
    sat_sys = {i: [holds(i, g) for g in game.sys_goals] for i in assignment}
    sat_env = {i: [holds(i, g) for g in game.env_goals] for i in assignment}

    # -- 4. Definition 1 ------------------------------------------------------
    if annotation:
        res.checks.append("annotation (Definition 1)")
        in_range = [False] * len(nodes)
        for i, node in enumerate(nodes):
            problems = []
            if not (isinstance(node.mode, int) and 0 <= node.mode < n_goals):
                problems.append(f"mode {node.mode} not in 0..{n_goals - 1}")
            if not (isinstance(node.rgrad, int) and node.rgrad >= 0):
                problems.append(f"rgrad {node.rgrad} is not a non-negative integer")
            if problems:
                res.add("annotation-range", "; ".join(problems), [i],
                        [named(node.state)] if good[i] else [])
            else:
                in_range[i] = True
        for i, node in enumerate(nodes):
            if not (good[i] and in_range[i]):
                continue
            at_goal = sat_sys[i][node.mode]
            if at_goal != (node.rgrad == 0):
                what = ("satisfies" if at_goal else "does not satisfy")
                res.add("annotation-goal",
                        f"rgrad {node.rgrad} but the state {what} sys goal {node.mode}",
                        [i], [named(node.state)])
            for j in succs[i]:
                if not (good[j] and in_range[j]):
                    continue
                succ = nodes[j]
                states = [named(node.state), named(succ.state)]
                if node.rgrad != 0:
                    if succ.mode != node.mode:
                        res.add("annotation-mode",
                                f"rgrad {node.rgrad} > 0 but mode {node.mode} -> {succ.mode}",
                                [i, j], states)
                        continue
                    blocked = any(not a and not b for a, b in zip(sat_env[i], sat_env[j]))
                    if not blocked and not node.rgrad > succ.rgrad:
                        res.add("annotation-progress",
                                f"rgrad {node.rgrad} -> {succ.rgrad} and no env goal "
                                "violated at both ends",
                                [i, j], states)
                else:
                    unmet = [r for r in _between(node.mode, succ.mode, n_goals) if not sat_sys[i][r]]
                    if unmet:
                        res.add("annotation-advance",
                                f"mode {node.mode} -> {succ.mode} skips sys goal(s) "
                                f"{', '.join(map(str, unmet))} that the state does not satisfy",
                                [i, j], states)

    # -- 5. the GR(1) objective on the automaton graph ----------------------
    res.checks.append("objective")
    g = nx.DiGraph()
    g.add_nodes_from(i for i in range(len(nodes)) if good[i])
    g.add_edges_from((i, j) for i in range(len(nodes)) if good[i] for j in succs[i] if good[j])
    reach: set[int] = set()
    for i in initial_nodes:
        if i not in reach:
            reach.add(i)
            reach |= nx.descendants(g, i)
    n_env = len(game.env_goals)
    for goal in range(n_goals):
        keep = [i for i in reach if not sat_sys[i][goal]]
        sub = g.subgraph(keep)
        for comp in nx.strongly_connected_components(sub):
            if len(comp) == 1:
                (v,) = comp
                if not sub.has_edge(v, v):
                    continue
            if all(any(sat_env[v][j] for v in comp) for j in range(n_env)):
                members = sorted(comp)
                res.add("objective",
                        f"a cycle through {len(members)} reachable node(s) never satisfies sys goal "
                        f"{goal}" + (" yet meets every env goal" if n_env else "")
                        + " (showing up to 5)",
                        members[:5], [named(nodes[v].state) for v in members[:5]])
    return res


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
