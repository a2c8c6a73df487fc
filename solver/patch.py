"""Local patching of a strategy after game edge changes (paper, Section III).

Names follow the paper so the code can be read against it:

- affected nodes: ``Cond1`` (eq. 4, a chosen sys move became illegal) and
  ``Cond2`` (eq. 5, the environment gained a move); ``U_i`` (eq. 6);
- per goal mode i (Algorithm 1): ``N^i`` (nodes of mode i with state in
  N), ``Entry^i``, ``m*``, ``Exit^i``, and ``Local(B, N)`` (eq. 7) solved
  with Pre of the modified game phi' restricted to N;
- the local strategy with its partial reach annotation (Theorem 4) and the
  merge with the alpha rescaling of RA2 (Algorithm 2).

Where we go beyond the paper (each needed on the paper's own experiment,
where gr1c's patch tool fails on most trials):

- ``Entry^i`` counts entries from *any* node outside N^i (a mode switch at
  a goal is an entry) and the initial nodes in N^i; an entry node that is
  a goal node (rgrad 0) is an exit, not an entry, and does not lower m*.
- Nodes of N^i with rgrad < m* (the exits) are kept as they are; only the
  other nodes of N^i are replaced, so the local strategy ends on existing
  nodes and their original edges stay valid (they are not affected: an
  affected node with rgrad > 0 has rgrad >= m*).
- The local game avoids goal-i states that are not exits (a local node
  there would break Definition 1, item 1).
- Goal nodes (rgrad 0) whose move became illegal are excluded from U_i by
  eq. (6); they are repaired too: each env move gets a legal sys move into
  a kept node of the next mode or into that mode's local winning set
  (solving a local problem for that mode if it had none).
- A local problem lost inside N, an entry outside the local winning set,
  or an affected node (repaired goal nodes included) outside N grows N by one step of pre- and
  post-image (in phi') and retries, up to ``max_grow`` steps (None: until
  N stops growing).

The rescaling: with m_* the largest exit rank and l the local rank (0 at
exits), a replaced node gets ``alpha * m_* + l`` and every kept node of the
mode ``alpha * RA2``, alpha the least positive integer with
``alpha * (m* - m_*) > max l`` (line 20 of Algorithm 2).  Edges into an
entry come from nodes of rank >= m*, so they still decrease; local edges
decrease or keep a common violated env goal (Theorem 4); edges into an
exit drop below alpha * m_*.  The result carries a valid reach annotation
and can be patched again.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field, replace
from functools import reduce
from typing import Any

from gr1patch.compiler import Game
from gr1patch.grammar.ast import EdgeChanges, InitMode

from .automaton import Node, Strategy
from .changes import apply_changes, neighbourhood_bdd
from .fixpoint import GoalIterates, Stats, env_goals_or_true, pre
from .realizability import realizable
from .synth import Ranking, _least, next_mode, ranking
from .verify import verify


class PatchError(Exception):
    """No patch found (exit 1): names the goal mode and why."""


@dataclass
class ModeReport:
    mode: int
    affected: int = 0
    entries: int = 0
    exits: int = 0
    m_star: int | None = None
    alpha: int = 1
    local_iterations: int = 0
    local_states: int = 0
    replaced: int = 0
    added: int = 0


@dataclass
class PatchReport:
    changes: int = 0
    affected_cond1: int = 0
    affected_cond2: int = 0
    affected_goal_nodes: int = 0
    n_states_initial: int = 0
    n_states_final: int = 0
    grow_steps: int = 0
    modes: list[ModeReport] = field(default_factory=list)
    nodes_before: int = 0
    nodes_after: int = 0
    nodes_removed: int = 0
    nodes_added: int = 0
    conjuncts_kept: tuple[int, int] = (0, 0)
    conjuncts_total: tuple[int, int] = (0, 0)
    pre_calls: int = 0
    unchanged: bool = False
    timings: dict[str, float] = field(default_factory=dict)

    def to_json(self) -> dict:
        return {
            "changes": self.changes,
            "affected": {
                "cond1": self.affected_cond1,
                "cond2": self.affected_cond2,
                "goal_nodes": self.affected_goal_nodes,
                "U_i": {str(m.mode): m.affected for m in self.modes},
            },
            "neighbourhood": {
                "states_before": self.n_states_initial,
                "states_after": self.n_states_final,
                "grow_steps": self.grow_steps,
            },
            "modes": [vars(m) for m in self.modes],
            "nodes": {
                "before": self.nodes_before,
                "after": self.nodes_after,
                "removed": self.nodes_removed,
                "added": self.nodes_added,
            },
            "conjuncts": {
                "env_kept": self.conjuncts_kept[0],
                "env_total": self.conjuncts_total[0],
                "sys_kept": self.conjuncts_kept[1],
                "sys_total": self.conjuncts_total[1],
            },
            "pre_calls": self.pre_calls,
            "unchanged": self.unchanged,
            "timings": self.timings,
        }

    def lines(self) -> list[str]:
        out = [
            f"changes applied: {self.changes}",
            f"affected nodes: Cond1 {self.affected_cond1}, Cond2 {self.affected_cond2}, "
            f"goal nodes {self.affected_goal_nodes}",
            f"N: {self.n_states_initial} states given, {self.n_states_final} used "
            f"({self.grow_steps} growth steps)",
            f"TRANS conjuncts kept on N: env {self.conjuncts_kept[0]}/{self.conjuncts_total[0]}, "
            f"sys {self.conjuncts_kept[1]}/{self.conjuncts_total[1]}",
        ]
        for m in self.modes:
            out.append(
                f"mode {m.mode}: |U_i| {m.affected}, |Entry| {m.entries}, |Exit| {m.exits}, "
                f"m* {m.m_star}, alpha {m.alpha}, local iterations {m.local_iterations}, "
                f"nodes replaced {m.replaced}, added {m.added}"
            )
        out.append(
            f"nodes: {self.nodes_before} -> {self.nodes_after} "
            f"(removed {self.nodes_removed}, added {self.nodes_added}); Pre calls {self.pre_calls}"
        )
        out.append("time: " + ", ".join(f"{k} {v:.4f} s" for k, v in self.timings.items()))
        return out


@dataclass
class _Local:
    """One goal mode's local problem (Algorithm 1) and its solution."""

    mode: int
    region: Any  # N restricted for this mode (no non-exit goal states)
    exits: Any  # Exit^i as a set of states (B of eq. 7)
    exit_nodes: dict[tuple[int, ...], int]
    replaced: set[int]
    entry_states: list[tuple[int, ...]]
    m_star: int | None  # None: nothing replaced (fresh extension only)
    m_low: int  # m_*: the largest exit rank
    win: Any = None
    ranks: Ranking | None = None
    iterations: int = 0
    seeds: list[tuple[int, ...]] = field(default_factory=list)


def _restricted_game(game: Game, region: Any) -> tuple[Game, tuple[int, int]]:
    """phi' with TRANS cut down to the conjuncts not trivially true on ``region``."""
    bdd = game.bdd
    care_x = bdd.exist(game.y_bits, game.care)
    care_y = bdd.exist(game.x_bits, game.care)
    care_xp = bdd.exist(game.yp_bits, game.care_next)
    care_yp = bdd.exist(game.xp_bits, game.care_next)
    env = [p for p in game.env_trans_parts if (region & ~p) != bdd.false]
    sys = [p for p in game.sys_trans_parts if (region & ~p) != bdd.false]
    env_t = reduce(lambda a, b: a & b, env, care_x & care_xp)
    sys_t = reduce(lambda a, b: a & b, sys, care_y & care_yp)
    return replace(game, env_trans=env_t, sys_trans=sys_t, timings={}), (len(env), len(sys))


def local_fixpoint(game: Game, exits: Any, region: Any, stats: Stats) -> GoalIterates:
    """Local(B, N) = mu Y. \\/_j nu X. B | (Pre'(Y) & N) | (!J_j^e & Pre'(X) & N), eq. (7).

    Returns the iterates (as for a goal of the global fixpoint), from which
    the partial reach annotation of Theorem 4 is read.
    """
    bdd = game.bdd
    env_goals = env_goals_or_true(game)
    it = GoalIterates()
    top = exits | region
    y = bdd.false
    while True:
        live = exits | (pre(game, y, stats) & region)
        y_new = bdd.false
        xs = []
        for jg in env_goals:
            x = top
            while True:
                x_new = live | (~jg & pre(game, x, stats) & region)
                if x_new == x:
                    break
                x = x_new
            xs.append(x)
            y_new |= x
        if y_new == y:
            return it
        y = y_new
        it.y.append(y)
        it.x.append(xs)
        it.live.append(live)


class _Index:
    """Node lookups by state, (state, mode) and predecessors."""

    def __init__(self, strategy: Strategy):
        self.by_key: dict[tuple[tuple[int, ...], int], int] = {}
        self.by_state: dict[tuple[int, ...], list[int]] = {}
        for i, n in enumerate(strategy.nodes):
            self.by_key[(n.state, n.mode)] = i
            self.by_state.setdefault(n.state, []).append(i)
        self.preds: list[list[int]] = [[] for _ in strategy.nodes]
        for i, n in enumerate(strategy.nodes):
            for j in n.trans:
                self.preds[j].append(i)

    def nodes_in(self, game: Game, u: Any, strategy: Strategy) -> list[int]:
        """Nodes whose state lies in the set ``u`` (enumerating the smaller side)."""
        if u == game.false:
            return []
        if game.count(u) <= len(strategy.nodes):
            out = []
            for s in game.states(u):
                out.extend(self.by_state.get(s, ()))
            return sorted(out)
        return [
            i
            for i, n in enumerate(strategy.nodes)
            if game.restrict(u, game.state_assignment(n.state)) == game.true
        ]


def _grow(game: Game, region: Any) -> Any:
    """N plus its one-step post- and pre-image in phi'."""
    step = game.env_trans & game.sys_trans
    post = game.unprime(game.bdd.exist(game.x_bits + game.y_bits, step & region))
    pre_img = game.bdd.exist(game.xp_bits + game.yp_bits, step & game.prime(region))
    return (region | post | pre_img) & game.care


def _states_bdd(game: Game, states) -> Any:
    return reduce(lambda a, s: a | game.state_cube(s), states, game.false)


def patch(
    game: Game,
    strategy: Strategy,
    changes: EdgeChanges,
    max_grow: int | None = None,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    check: bool = True,
) -> tuple[Strategy, Game, PatchReport]:
    """Patch ``strategy`` (valid for ``game``) to the game changed by ``changes``.

    Returns the new strategy, the modified game phi' and a report; raises
    PatchError when no local patch exists within ``max_grow`` growth steps.
    With ``check`` the result is verified (Theorem 3) before it is returned.
    """
    t_start = time.perf_counter()
    report = PatchReport(changes=len(changes.changes), nodes_before=len(strategy.nodes))
    stats = Stats()
    changed = apply_changes(game, changes)
    region = neighbourhood_bdd(game, changes) & game.care
    report.n_states_initial = game.count(region)
    index = _Index(strategy)
    report.timings["setup"] = time.perf_counter() - t_start

    t0 = time.perf_counter()
    cond1, cond2, dropped = _affected(game, changed, strategy, index)
    affected = cond1 | cond2
    report.affected_cond1, report.affected_cond2 = len(cond1), len(cond2)
    goal_nodes = sorted(i for i in affected if strategy.nodes[i].rgrad == 0)
    report.affected_goal_nodes = len(goal_nodes)
    n_modes = len(game.sys_goals)
    U = {i: sorted(v for v in affected if strategy.nodes[v].mode == i and strategy.nodes[v].rgrad > 0)
         for i in range(n_modes)}
    report.timings["affected"] = time.perf_counter() - t0

    if not affected and not dropped:
        report.unchanged = True
        report.n_states_final = report.n_states_initial
        report.nodes_after = len(strategy.nodes)
        report.timings["total"] = time.perf_counter() - t_start
        return strategy, changed, report

    t0 = time.perf_counter()
    # The affected goal nodes count too: their repair (_goal_moves) reads
    # moves off the TRANS restricted to N, which is exact only on N (with the
    # goal node outside N, a dropped conjunct let the robot jump two cells:
    # 6x20, density 0.5, seed 4, radius 0).
    affected_states = _states_bdd(
        game, {strategy.nodes[v].state for vs in U.values() for v in vs} | {strategy.nodes[v].state for v in goal_nodes}
    )
    steps = 0
    while True:
        if (affected_states & ~region) == game.false:
            local_game, kept = _restricted_game(changed, region)
            report.conjuncts_kept = kept
            report.conjuncts_total = (len(changed.env_trans_parts), len(changed.sys_trans_parts))
            failure = _solve(local_game, strategy, index, U, goal_nodes, region, stats)
            if isinstance(failure, dict):
                locals_ = failure
                break
        else:
            failure = "an affected node lies outside N"
        if max_grow is not None and steps >= max_grow:
            raise PatchError(f"{failure}; N not grown further (--max-grow {max_grow})")
        bigger = _grow(changed, region)
        if bigger == region:
            # Say why: a global realizability check of phi' (only on this
            # failure path) tells an unrealizable changed game apart from a
            # local problem lost at maximal N.
            if not realizable(changed, init).realizable:
                why = "the changed game is unrealizable (the system has no winning strategy for it)"
            else:
                why = "the changed game is realizable, but the local problem is lost at maximal N"
            raise PatchError(f"{failure}, and N cannot grow further ({game.count(region)} states): {why}")
        region = bigger
        steps += 1
    report.grow_steps = steps
    report.n_states_final = game.count(region)
    report.timings["local"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    result = _merge(local_game, strategy, index, locals_, goal_nodes, dropped, report)
    for m in report.modes:
        m.affected = len(U.get(m.mode, ()))
    report.timings["merge"] = time.perf_counter() - t0
    report.pre_calls = stats.pre_calls
    report.nodes_after = len(result.nodes)
    if check:
        t0 = time.perf_counter()
        v = verify(changed, result, init=init)
        report.timings["verify"] = time.perf_counter() - t0
        if not v.ok:
            raise AssertionError("internal error: the patched strategy does not verify:\n" + v.report(result))
    report.timings["total"] = time.perf_counter() - t_start
    return result, changed, report


def _affected(game: Game, changed: Game, strategy: Strategy, index: _Index):
    """Cond1 and Cond2 nodes, and edges whose env move is no longer allowed."""
    bdd = game.bdd
    nxt = game.xp_bits + game.yp_bits
    lost_sys = bdd.exist(nxt, game.sys_trans & ~changed.sys_trans)
    lost_env = bdd.exist(game.xp_bits, game.env_trans & ~changed.env_trans)
    gained_env = bdd.exist(game.xp_bits, changed.env_trans & ~game.env_trans)
    cond1: set[int] = set()
    dropped: set[tuple[int, int]] = set()
    for v in index.nodes_in(game, lost_sys | lost_env, strategy):
        node = strategy.nodes[v]
        assign = game.state_assignment(node.state)
        env_ok = game.restrict(changed.env_trans, assign)
        sys_ok = game.restrict(changed.sys_trans, assign)
        for w in node.trans:
            nxt_cube = game.state_cube(strategy.nodes[w].state, primed=True)
            if (env_ok & nxt_cube) == bdd.false:
                dropped.add((v, w))
            elif (sys_ok & nxt_cube) == bdd.false:
                cond1.add(v)
    cond2 = set(index.nodes_in(game, gained_env, strategy))
    return cond1, cond2, dropped


def _mode_problem(game, strategy, index, mode, region, affected_nodes) -> _Local:
    """N^i, Entry^i, m*, Exit^i of Algorithm 1 for one mode (see module docstring)."""
    nodes = strategy.nodes
    n_i = [v for v in index.nodes_in(game, region, strategy) if nodes[v].mode == mode]
    in_n = set(n_i)
    entries = [v for v in n_i if nodes[v].initial or any(u not in in_n for u in index.preds[v])]
    candidates = [nodes[v].rgrad for v in affected_nodes] + [nodes[v].rgrad for v in entries if nodes[v].rgrad > 0]
    m_star = min(candidates) if affected_nodes else None
    exit_nodes = {nodes[v].state: v for v in n_i if m_star is None or nodes[v].rgrad < m_star}
    replaced = {v for v in n_i if nodes[v].state not in exit_nodes}
    exits = _states_bdd(game, exit_nodes)
    goal = game.sys_goals[mode]
    return _Local(
        mode=mode,
        region=region & ~(goal & ~exits),
        exits=exits,
        exit_nodes=exit_nodes,
        replaced=replaced,
        entry_states=sorted(nodes[v].state for v in entries if v in replaced),
        m_star=m_star,
        m_low=max((nodes[v].rgrad for v in exit_nodes.values()), default=0),
    )


def _solve_local(game: Game, problem: _Local, stats: Stats) -> None:
    it = local_fixpoint(game, problem.exits, problem.region, stats)
    problem.iterations = len(it.y)
    problem.win = it.y[-1] if it.y else game.false
    problem.ranks = ranking(game, game.care, problem.exits, it)


def _solve(game, strategy, index, U, goal_nodes, region, stats):
    """All local problems on ``region``: dict mode -> _Local, or a failure message."""
    bdd = game.bdd
    locals_: dict[int, _Local] = {}
    for mode, affected_nodes in U.items():
        if not affected_nodes:
            continue
        p = _mode_problem(game, strategy, index, mode, region, affected_nodes)
        _solve_local(game, p, stats)
        missing = [s for s in p.entry_states if (game.state_cube(s) & ~p.win) != bdd.false]
        if missing:
            return f"goal mode {mode}: the local problem is lost from {len(missing)} entry state(s)"
        p.seeds = list(p.entry_states)
        locals_[mode] = p
    for v in goal_nodes:
        node = strategy.nodes[v]
        cube = game.state_cube(node.state)
        target = next_mode(game, cube, node.mode)
        if target not in locals_:
            p = _mode_problem(game, strategy, index, target, region, [])
            _solve_local(game, p, stats)
            locals_[target] = p
        p = locals_[target]
        moves = _goal_moves(game, strategy, index, node.state, p)
        if moves is None:
            return f"goal mode {target}: goal node {v} has no move into the patched mode {target}"
    return locals_


def _kept(index: _Index, p: _Local, state: tuple[int, ...]) -> int | None:
    v = index.by_key.get((state, p.mode))
    return None if v is None or v in p.replaced else v


def _goal_moves(game: Game, strategy: Strategy, index: _Index, state, p: _Local):
    """For a repaired goal node: per env move, a successor state in mode p (or None)."""
    bdd = game.bdd
    assign = game.state_assignment(state)
    sys_here = game.restrict(game.sys_trans, assign)
    env_moves = game.restrict(game.env_trans, assign)
    out = []
    for a in bdd.pick_iter(env_moves, care_vars=game.xp_bits):
        moves = sys_here & bdd.cube(a)
        choice = None
        for b in bdd.pick_iter(moves, care_vars=game.xp_bits + game.yp_bits):
            t = game.decode(b, primed=True)
            if _kept(index, p, t) is not None:
                choice = t
                break
            if choice is None and (game.state_cube(t) & p.win) != bdd.false:
                choice = t
        if choice is None:
            return None
        out.append(choice)
    return sorted(out)


def _merge(game, strategy, index, locals_, goal_nodes, dropped, report) -> Strategy:
    """Algorithm 2: local strategies into the original, rescaled, pruned."""
    bdd = game.bdd
    nodes = strategy.nodes
    alpha = {}
    offset = {}
    for mode, p in locals_.items():
        m_local = len(p.ranks.upto) - 1
        if p.m_star is None:
            alpha[mode] = 1
        else:
            alpha[mode] = next(k for k in range(1, m_local + 2) if k * (p.m_star - p.m_low) > m_local)
        offset[mode] = alpha[mode] * p.m_low

    new_nodes: list[Node] = []
    key_of_new: dict[tuple[tuple[int, ...], int], int] = {}

    def scaled(v: int) -> int:
        n = nodes[v]
        return n.rgrad * alpha.get(n.mode, 1)

    # Node references: ("old", i) or ("new", j).
    def ref_for(state, mode) -> tuple[str, int]:
        p = locals_.get(mode)
        if p is not None:
            if state in p.exit_nodes:
                return ("old", p.exit_nodes[state])
            v = _kept(index, p, state)
            if v is not None:
                return ("old", v)
            key = (state, mode)
            j = key_of_new.get(key)
            if j is None:
                j = len(new_nodes)
                key_of_new[key] = j
                cube = game.state_cube(state)
                rank = p.ranks.rank_of(game, cube)
                new_nodes.append(Node(state, mode, offset[mode] + rank, False))
                queue.append((j, p))
            return ("new", j)
        return ("old", index.by_key[(state, mode)])

    queue: deque = deque()
    for p in locals_.values():
        for s in p.seeds:
            ref_for(s, p.mode)
    goal_succ: dict[int, list] = {}
    for v in goal_nodes:
        node = nodes[v]
        target = next_mode(game, game.state_cube(node.state), node.mode)
        goal_succ[v] = [ref_for(t, target) for t in _goal_moves(game, strategy, index, node.state, locals_[target])]
    while queue:
        j, p = queue.popleft()
        node = new_nodes[j]
        assign = game.state_assignment(node.state)
        env_moves = game.restrict(game.env_trans, assign)
        sys_here = game.restrict(game.sys_trans, assign)
        local_rank = node.rgrad - offset[p.mode]
        target = p.ranks.upto_primed
        succ = []
        for a in bdd.pick_iter(env_moves, care_vars=game.xp_bits):
            moves = sys_here & bdd.cube(a)
            r = _least(local_rank + 1, lambda r: (moves & target[r]) != bdd.false)
            good = moves & target[r]
            if good == bdd.false:
                raise AssertionError(f"internal error: local strategy has no move from {node.state}")
            choice = bdd.pick(good, care_vars=game.xp_bits + game.yp_bits)
            succ.append(game.decode(choice, primed=True))
        succ.sort()
        node.trans = [ref_for(s, p.mode) for s in succ]

    replaced = set().union(*(p.replaced for p in locals_.values())) if locals_ else set()
    report.modes = []
    for mode, p in sorted(locals_.items()):
        report.modes.append(
            ModeReport(
                mode=mode,
                affected=0,
                entries=len(p.entry_states),
                exits=len(p.exit_nodes),
                m_star=p.m_star,
                alpha=alpha[mode],
                local_iterations=p.iterations,
                local_states=game.count(p.win),
                replaced=len(p.replaced),
                added=sum(1 for (s, m) in key_of_new if m == mode),
            )
        )

    # Assemble: old nodes not replaced keep their ids' order, then new nodes.
    def old_succ(v: int) -> list:
        if v in goal_succ:
            return goal_succ[v]
        out = []
        for w in nodes[v].trans:
            if (v, w) in dropped:
                continue
            wn = nodes[w]
            if w in replaced:
                out.append(ref_for(wn.state, wn.mode))
            else:
                out.append(("old", w))
        return out

    kept_old = [v for v in range(len(nodes)) if v not in replaced]
    succ_old = {v: old_succ(v) for v in kept_old}
    while queue:  # refs created while redirecting edges into replaced nodes
        j, p = queue.popleft()
        raise AssertionError(f"internal error: entry {new_nodes[j].state} of mode {p.mode} was not a seed")

    initial_refs = []
    for v in range(len(nodes)):
        if nodes[v].initial:
            initial_refs.append(("old", v) if v not in replaced else ref_for(nodes[v].state, nodes[v].mode))

    # Prune to what is reachable from the initial nodes, breadth-first.
    order: dict[tuple[str, int], int] = {}
    out_nodes: list[Node] = []
    bfs: deque = deque()
    for r in initial_refs:
        if r not in order:
            order[r] = len(out_nodes)
            out_nodes.append(None)  # type: ignore[arg-type]
            bfs.append(r)
    edges: dict[tuple[str, int], list] = {}
    while bfs:
        r = bfs.popleft()
        succ = succ_old[r[1]] if r[0] == "old" else new_nodes[r[1]].trans
        edges[r] = succ
        for s in succ:
            if s not in order:
                order[s] = len(out_nodes)
                out_nodes.append(None)  # type: ignore[arg-type]
                bfs.append(s)
    initial_set = set(initial_refs)
    for r, i in order.items():
        if r[0] == "old":
            n = nodes[r[1]]
            state, mode, rgrad = n.state, n.mode, scaled(r[1])
        else:
            n = new_nodes[r[1]]
            state, mode, rgrad = n.state, n.mode, n.rgrad
        out_nodes[i] = Node(state, mode, rgrad, r in initial_set, [order[s] for s in edges[r]])
    _compact_ranks(out_nodes)
    report.nodes_removed = sum(1 for v in range(len(nodes)) if ("old", v) not in order)
    report.nodes_added = sum(1 for r in order if r[0] == "new")
    return Strategy(strategy.env, strategy.sys, out_nodes, dict(strategy.extra))


def _compact_ranks(nodes: list[Node]) -> None:
    """Renumber each mode's RA2 values densely (0, 1, 2, ...) keeping their order.

    Definition 1 only compares values and tests for 0, so an order-preserving
    renumbering keeps the annotation valid while stopping the alpha factors
    of successive patches from multiplying up.
    """
    per_mode: dict[int, set[int]] = {}
    for n in nodes:
        # 0 stays 0 (Definition 1, item 1), present or not.
        per_mode.setdefault(n.mode, {0}).add(n.rgrad)
    dense = {m: {r: k for k, r in enumerate(sorted(rs))} for m, rs in per_mode.items()}
    for n in nodes:
        n.rgrad = dense[n.mode][n.rgrad]


class PatchSession:
    """A compiled game and its current strategy, patched change set after change set.

    The online use of the paper's robot: obstacles appear one after another
    and each patch starts from the previous result, without recompiling.
    """

    def __init__(self, game: Game, strategy: Strategy, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT):
        self.game = game
        self.strategy = strategy
        self.init = init
        self.reports: list[PatchReport] = []

    def apply(self, changes: EdgeChanges, max_grow: int | None = None, check: bool = True) -> PatchReport:
        """Patch the current strategy; on PatchError nothing changes."""
        strategy, game, report = patch(self.game, self.strategy, changes, max_grow, self.init, check)
        self.game, self.strategy = game, strategy
        self.reports.append(report)
        return report
