"""Local patching of a strategy after game edge changes (paper, Section III).

Names follow the paper so the code can be read against it:

- affected nodes: ``Cond1`` (eq. 4, a chosen sys move became illegal) and
  ``Cond2`` (eq. 5, the environment gained a move); ``U_i`` (eq. 6);
- per goal mode i (Algorithm 1): ``N^i`` (nodes of mode i with state in
  N), ``Entry^i``, ``m*``, ``Exit^i``, and ``Local(B, N)`` (eq. 7) solved
  with Pre of the modified game phi' restricted to N;
- the local strategy with its partial reach annotation (Theorem 4) and the
  merge with the rescaling of RA2 (Algorithm 2, here additive: see below).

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
- Where the init interpretation lets the system pick its initial state
  (the default: per env valuation, a state of SYSINIT; ONE_SIDE_INIT with
  only a SYSINIT: one state of it), an initial node whose state a change
  made losing is given up (blamed like a lost entry, :func:`_propagate`)
  when there is another state to start from, and another one is picked
  (:func:`_initial_choices`): a kept node's, else a state of a local
  winning set; N grows to hold the candidates.  Found by patching random
  small specs.
- A local problem lost inside N, an entry outside the local winning set,
  or an affected node (repaired goal nodes included) outside N grows N by
  one step (:func:`_grow`: the post-image in phi', the states of the
  automaton's predecessors of N's nodes, and the affected states) and
  retries, up to ``max_grow`` steps (None: until N stops growing).  A
  retry continues each mode's local fixpoint from the previous step's when
  that problem's exits and region are contained in the new one's (eq. 7 is
  monotone in B and N), instead of solving it again.
- Last resorts, on the largest N (or at ``max_grow``) before failing: the
  local strategies may also end in new goal nodes
  (:func:`_solve_with_new_goals`); then, round by round, the blame for a
  lost problem moves back (:func:`_propagate`): kept goal nodes that lead
  into a lost entry are re-planned, a goal node with no move into its next
  mode is removed and its predecessors are re-planned.  Found necessary by
  fuzzing arbiters, lifts and gr1c's small specs, where most states satisfy
  some goal and a change can make a goal node's own state losing.

The rescaling (line 20 of Algorithm 2) is done additively: with m_* the
largest exit rank and L the largest local rank (0 at exits), a replaced node
gets ``m_* + l`` (1 <= l <= L), and when that does not fit below m*
(``m_* + L >= m*``) every node of the mode with RA2 >= m* is shifted up by
``m_* + L + 1 - m*`` (instead of multiplying every RA2 of the mode by alpha:
the same order, touching only the nodes above the gap).  Edges into an entry
come from nodes of rank >= m* (shifted with them), so they still decrease;
local edges decrease or keep a common violated env goal (Theorem 4); edges
into an exit drop to <= m_*.  The result carries a valid reach annotation
and can be patched again.

Cost.  Everything the patch step does is proportional to N and to the
touched part of the automaton, not to the world: N's BDD is built from the
.edc states by hash-consing (:meth:`StateCoder.states_bdd`); the local game
is phi''s TRANS conjoined with N (``TRANS & N`` equals the conjunction of the
conjuncts not trivially true on N, restricted to N, and is one BDD
operation; the conjunct counts of the report are computed only when read);
node lookups go through an index (state -> nodes, predecessors) that
:class:`PatchSession` keeps across patches; the merge edits the node list in
place: a replaced node's id is reused by the new node of the same (state,
mode), new nodes are appended, edges are redirected only where needed, and
nodes that became unreachable are found by reference counting from the
removed ones plus a backward search towards an initial node (a full forward
sweep only when that search runs over its budget); freed ids are refilled
from the end so the ids stay 0..N-1.
"""

from __future__ import annotations

import gc
import heapq
import time
from collections import deque
from dataclasses import dataclass, field
from functools import partial
from typing import Any, Callable, Iterable

from gr1patch.compiler import Game
from gr1patch.grammar.ast import EdgeChanges, InitMode

from gr1patch.compiler.bdd import MintermEnumerator, backend_name, set_reordering

from .automaton import Node, Strategy
from .changes import StateCoder, apply_changes, coder
from .fixpoint import GoalIterates, Stats, env_goals_or_true, reach_iterates
from .realizability import one_side_mode, realizable
from .synth import Ranking, next_mode, ranking
from .verify import LOCAL_CHECK_FROM, Baseline, verify, verify_local, verify_patch


#: Up to this many nodes, finding the nodes in a large state set scans them
#: (one BDD operation each) instead of building the BDD of their states.
SCAN_NODES = 512
#: A state looked up in the index costs this many times less than a node's
#: state checked against a BDD (a dict lookup against a cube and an AND).
LOOKUPS_PER_CHECK = 16

#: A PatchSession multiplies the ranks by this when it starts, leaving room
#: for the local ranks of later patches between existing ranks.
RANK_SPACING = 16


class PatchError(Exception):
    """No patch found (exit 1): names the goal mode and why."""


@dataclass
class ModeReport:
    mode: int
    affected: int = 0
    entries: int = 0
    exits: int = 0
    m_star: int | None = None
    shift: int = 0
    local_iterations: int = 0
    local_states: int = 0
    replaced: int = 0
    added: int = 0
    # Nodes of this mode repaired too when kept goal nodes were re-planned
    # (PatchReport.replan_rounds), beyond the |U_i| of eq. (6).
    replanned: int = 0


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
    # The input automaton's nodes: more than nodes_before when several of one
    # (state, mode) were merged, or unreachable ones dropped, first
    # (one_node_per_key; never in our own automata).
    nodes_input: int = 0
    nodes_after: int = 0
    nodes_removed: int = 0
    nodes_added: int = 0
    conjuncts_total: tuple[int, int] = (0, 0)
    pre_calls: int = 0
    unchanged: bool = False
    new_goal_nodes: bool = False  # local strategies allowed to end in new goal nodes
    replan_rounds: int = 0  # rounds that re-planned or removed kept goal nodes (_propagate)
    initial_rechosen: int = 0  # initial nodes given up for another initial state (_initial_choices)
    timings: dict[str, float] = field(default_factory=dict)
    # What the check of the result did (the first line of its VerifyResult's
    # checks); empty when it did not run.
    check: str = ""
    # () -> (env, sys) conjuncts kept on N; counted only when read.
    _conjuncts: Any = field(default=None, repr=False, compare=False)

    @property
    def conjuncts_kept(self) -> tuple[int, int]:
        """TRANS conjuncts of phi' not trivially true on the final N (env, sys)."""
        if callable(self._conjuncts):
            self._conjuncts = self._conjuncts()
        return self._conjuncts if self._conjuncts is not None else (0, 0)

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
            "modes": [dict(vars(m)) for m in self.modes],
            "nodes": {
                "input": self.nodes_input,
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
            "new_goal_nodes": self.new_goal_nodes,
            "replan_rounds": self.replan_rounds,
            "initial_rechosen": self.initial_rechosen,
            "unchanged": self.unchanged,
            "timings": self.timings,
        }

    def merge_note(self) -> str:
        """What ``one_node_per_key`` did to the input, in words."""
        return (f"{self.nodes_before} after merging the nodes of one state and mode and dropping "
                f"those no initial node reaches, before patching")

    def lines(self) -> list[str]:
        out = [
            f"changes applied: {self.changes}",
            f"affected nodes: Cond1 {self.affected_cond1}, Cond2 {self.affected_cond2}, "
            f"goal nodes {self.affected_goal_nodes}",
            f"N: {self.n_states_initial} states given, {self.n_states_final} used "
            f"({self.grow_steps} growth steps"
            + ("; local strategies may end in new goal nodes" if self.new_goal_nodes else "")
            + (f"; {self.replan_rounds} round(s) re-planning kept goal nodes" if self.replan_rounds else "")
            + (f"; {self.initial_rechosen} initial node(s) re-chosen" if self.initial_rechosen else "") + ")",
            f"TRANS conjuncts kept on N: env {self.conjuncts_kept[0]}/{self.conjuncts_total[0]}, "
            f"sys {self.conjuncts_kept[1]}/{self.conjuncts_total[1]}",
        ]
        for m in self.modes:
            out.append(
                f"mode {m.mode}: |U_i| {m.affected}"
                + (f" (+{m.replanned} re-planned)" if m.replanned else "")
                + f", |Entry| {m.entries}, |Exit| {m.exits}, "
                f"m* {m.m_star}, shift {m.shift}, local iterations {m.local_iterations}, "
                f"nodes replaced {m.replaced}, added {m.added}"
            )
        if self.nodes_input != self.nodes_before:
            out.append(f"input: {self.nodes_input} nodes, {self.merge_note()}")
        out.append(
            f"nodes: {self.nodes_before} -> {self.nodes_after} "
            f"(removed {self.nodes_removed}, added {self.nodes_added}); Pre calls {self.pre_calls}"
        )
        if self.check:
            out.append(f"check: {self.check}")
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
    step: int = 1  # local rank l -> RA2 m_* + l * step
    best: Any = None  # the least-rank move relation (see least_rank_relation)
    iterates: GoalIterates | None = None
    solved_exits: Any = None  # the exits ``iterates`` were computed for
    new_goals: Any = None  # goal states without a node that count as exits (see _solve_with_new_goals)
    seed_nodes: list[int] = field(default_factory=list)
    goal_moves: dict[int, list[tuple[int, ...]]] = field(default_factory=dict)


@dataclass
class _Lost:
    """Why the local problems failed on this N: a message, and the nodes to
    blame (entries lost, or a goal node with no move into its next mode)."""

    message: str
    entries: list[int] = field(default_factory=list)
    goal_node: int | None = None


def _outside(c: StateCoder, region: Any, nodes: list[Node], U: dict[int, list[int]],
             goal_nodes: Iterable[int], affected: set[int] | frozenset = frozenset()) -> _Lost:
    """Which node of U (or goal node to repair) lies outside N, named with
    its goal mode; ``affected``: the nodes Cond1/Cond2 gave, the others
    were added when a local problem was lost (re-planned)."""
    candidates = [(m, v) for m, vs in sorted(U.items()) for v in vs] + [(nodes[v].mode, v) for v in goal_nodes]
    for mode, v in candidates:
        if (c.cube(nodes[v].state) & region) == c.false:
            state = " ".join(map(str, nodes[v].state))
            if affected and v not in affected:
                return _Lost(f"goal mode {mode}: node {v} (state {state}) lies outside N and must be "
                             "re-planned: it leads where the local problem is lost")
            return _Lost(f"goal mode {mode}: affected node {v} (state {state}) lies outside N")
    return _Lost("an affected node lies outside N")


class _LocalGame:
    """phi' on N: its TRANS conjoined with N (current state), for Pre restricted to N.

    ``env``/``sys`` equal, on N, the conjunction of the TRANS conjuncts not
    trivially true on N (gr1c's restriction), and are empty off N, so the
    relational products of the local fixpoint only see N's moves.
    """

    def __init__(self, changed: Game, region: Any, region_states: list[tuple[int, ...]] | None,
                 grown_from: "_LocalGame | None" = None):
        self.game = changed
        self.bdd = bdd = changed.bdd
        self.coder: StateCoder = coder(changed)
        self.region = region
        self.region_states = region_states
        self._moves: Any = None
        self._post: Any = None
        smaller = grown_from.region if grown_from is not None else None
        if smaller is not None and (smaller & ~region) == bdd.false:
            # A growth step: only the states N gained are restricted anew
            # (on a 32x40 world grown 19 times, the full restriction of
            # each step was 1 ms, 30% of the step's local problems).  The
            # old and new parts lie on disjoint states, so the moves and
            # their post-image are unions of the parts' too.
            gained = region & ~smaller
            env_new, sys_new = changed.env_trans & gained, changed.sys_trans & gained
            self.env = grown_from.env | env_new
            self.sys = grown_from.sys | sys_new
            if grown_from._moves is not None:
                new_moves = env_new & sys_new
                self._moves = grown_from._moves | new_moves
                if grown_from._post is not None:
                    self._post = grown_from._post | self._post_of(new_moves)
        else:
            self.env = changed.env_trans & region
            self.sys = changed.sys_trans & region
        self.env_goals = env_goals_or_true(changed)
        self.false = bdd.false
        self.xp, self.yp = set(changed.xp_bits), set(changed.yp_bits)
        self.cur = set(changed.x_bits + changed.y_bits)
        self._succ: MintermEnumerator | None = None
        self._region_nodes: list[int] | None = None
        self._choose: Callable[..., list[tuple[int, ...]]] | None = None
        self._pre: dict[Any, Any] = {}  # target -> Pre'(target) & N (see pre)
        if backend_name(bdd) == "cudd":
            from dd.cudd import and_exists as rel_prod

            self.rel_prod: Callable[[Any, Any, set], Any] = rel_prod
        else:
            self.rel_prod = lambda u, v, q: bdd.exist(q, u & v)

    def pre(self, target: Any, stats: Stats) -> Any:
        """Pre'(X) & N, eq. (2) on the relations restricted to N.

        Memoised for this N (a pure function of X here): the local
        fixpoints ask for the same sets again, 41% of the calls on the
        paper's gridworlds (with one env goal, each Y iteration's Pre(Y) is
        the last X iteration's Pre(X); each mode's first Pre(Y) is
        Pre(False)).  CUDD's computed table answers those too, but the
        Python and dd overhead of the three products is most of a Pre on
        these small relations.  ``stats.pre_calls`` counts every call, as
        the synthesis's count does (it has no memo): the bench compares the
        two as work done."""
        stats.pre_calls += 1
        out = self._pre.get(target)
        if out is None:
            sys_can = self.rel_prod(self.sys, self.game.prime(target), self.yp)
            env_escapes = self.rel_prod(self.env, ~sys_can, self.xp)
            out = self._pre[target] = self.region & ~env_escapes
        return out

    def moves_at(self, state: tuple[int, ...]) -> tuple[Any, Any]:
        """(env moves, sys moves) at ``state`` (in N): cofactors over env', sys'."""
        cube = self.coder.cube(state)
        return self.rel_prod(self.env, cube, self.cur), self.rel_prod(self.sys, cube, self.cur)

    def at(self, relation: Any, state: tuple[int, ...]) -> Any:
        """The cofactor of a relation over (current, next) bits at ``state``."""
        return self.rel_prod(relation, self.coder.cube(state), self.cur)

    def chooser(self) -> Callable[..., list[tuple[int, ...]]]:
        """The changed game's ``successor_chooser``, one per local game, so
        that the goal nodes of one pass share its memo; each pass (the goal
        moves of ``_solve``, the merge) clears it when done, since the memo
        holds BDD nodes."""
        if self._choose is None:
            self._choose = self.game.successor_chooser()
        return self._choose

    def successors(self, moves: Any) -> list[tuple[int, ...]]:
        """The next states of ``moves`` (over env', sys'), sorted."""
        if self._succ is None:
            self._succ = MintermEnumerator(self.bdd, self.game.xp_bits + self.game.yp_bits)
        fields = self.game._code_fields
        return sorted(tuple(low + ((c >> off) & mask) for off, mask, low in fields)
                      for c in self._succ.codes(moves))

    def nodes_in_region(self, index: "_Index") -> list[int]:
        """The nodes whose state lies in N; the index must not change
        meanwhile (the merge, which changes it, comes after the last use)."""
        if self._region_nodes is None:
            self._region_nodes = index.nodes_in(self.game, self.region, self.region_states)
        return self._region_nodes

    def moves(self) -> Any:
        """The moves of N, env and sys TRANS together (over current and next bits)."""
        if self._moves is None:
            self._moves = self.env & self.sys
        return self._moves

    def post(self) -> Any:
        """The states the moves of N enter (current bits)."""
        if self._post is None:
            self._post = self._post_of(self.moves())
        return self._post

    def _post_of(self, moves: Any) -> Any:
        game = self.game
        return game.unprime(self.bdd.exist(game.x_bits + game.y_bits, moves))

    def least_rank_relation(self, upto_primed: list[Any], states: Any) -> Any:
        """The moves of the local game into the least rank reachable, for every
        state of ``states`` (inside N) and env move at once: with E_r =
        exists sys'. T & rank<=r', the moves into rank r where E_r first
        holds.  From a state of rank r every env move reaches rank <= r
        (Theorem 4), so this is, state by state, what the synthesis's
        per-node search with limit r returns, for a fixed number of
        relational products per rank instead of a bisection per node."""
        moves = self.moves() & states
        covered = self.false
        best = self.false
        for target in upto_primed:
            e = self.rel_prod(moves, target, self.yp)
            first = e & ~covered
            if first != self.false:
                best |= first & target
                covered = e
        return moves & best

    def conjuncts_kept(self) -> Callable[[], tuple[int, int]]:
        """The count of TRANS conjuncts not trivially true on N, deferred
        (a report reads it only when asked).  It holds N and the conjunct
        lists, not this local game: a ``PatchSession`` keeps every step's
        report, and with it whatever the count would hold."""
        return partial(_conjuncts_kept, self.bdd.false, self.region, self.game.env_trans_parts,
                       self.game.sys_trans_parts)


def _conjuncts_kept(false: Any, region: Any, env_parts: Any, sys_parts: Any) -> tuple[int, int]:
    return (sum(1 for p in env_parts if (region & ~p) != false),
            sum(1 for p in sys_parts if (region & ~p) != false))


def local_fixpoint(local: _LocalGame, exits: Any, region: Any, stats: Stats,
                   start: GoalIterates | None = None) -> GoalIterates:
    """Local(B, N) = mu Y. \\/_j nu X. B | (Pre'(Y) & N) | (!J_j^e & Pre'(X) & N), eq. (7).

    ``region`` (a subset of the local game's N) is the N of eq. (7).
    Returns the iterates (as for a goal of the global fixpoint), from which
    the partial reach annotation of Theorem 4 is read.  ``start``: the
    iterates of the same mode's problem on a smaller N with fewer exits
    (eq. (7) is monotone in B and N), continued instead of recomputed.
    """
    return reach_iterates(
        local.bdd, lambda u: local.pre(u, stats), exits, local.env_goals, exits | region, region, start=start
    )


class _Index:
    """The automaton being patched, with node lookups by state, (state, mode)
    and predecessors, edited in place by the merge.

    ``nodes`` is copy-on-write: Node objects not in ``owned`` still belong
    to the strategy the index was built from and are copied before a change.
    """

    def __init__(self, strategy: Strategy, own: bool = False):
        self.nodes: list[Node] = list(strategy.nodes)
        self.owned: set[int] | None = None if own else set()
        self.node_states: Any = None  # BDD of the nodes' states (see nodes_in)
        self.by_key: dict[tuple[tuple[int, ...], int], int] = {}
        self.by_state: dict[tuple[int, ...], list[int]] = {}
        preds: list[list[int]] = [[] for _ in self.nodes]
        for i, n in enumerate(self.nodes):
            self.by_key[(n.state, n.mode)] = i
            self.by_state.setdefault(n.state, []).append(i)
            for j in n.trans:
                preds[j].append(i)
        self.preds = preds

    def node(self, i: int) -> Node:
        """Node ``i``, ours to change."""
        n = self.nodes[i]
        if self.owned is not None and i not in self.owned:
            n = self.nodes[i] = Node(n.state, n.mode, n.rgrad, n.initial, list(n.trans))
            self.owned.add(i)
        return n

    def nodes_in(self, game: Game, u: Any, states: list | None = None) -> list[int]:
        """Nodes whose state lies in the set ``u`` (``states``: its states, if known).

        When ``u`` has more states than there are nodes, the nodes are
        scanned (small automata) or the states enumerated are those of ``u``
        & (the states of the nodes), a BDD built once and kept up to date
        by the merge."""
        c = coder(game)
        if states is None and u == c.false:
            return []
        if states is None and game.count(u) <= len(self.nodes):
            states = c.states(u)
        elif states is None or len(states) > LOOKUPS_PER_CHECK * len(self.nodes):
            if self.node_states is None and len(self.nodes) <= SCAN_NODES:
                false = c.false
                return [i for i, n in enumerate(self.nodes) if (c.cube(n.state) & u) != false]
            if self.node_states is None:
                self.node_states = c.states_bdd(self.by_state)
            states = c.states(u & self.node_states)
        out: list[int] = []
        get = self.by_state.get
        for s in states:
            out.extend(get(s, ()))
        out.sort()
        return out


def one_node_per_key(strategy: Strategy) -> Strategy:
    """``strategy`` with at most one node per (state, mode), which the patch
    step needs (its index looks nodes up by that key); ``strategy`` itself
    when it has that already, as ours always do.

    Foreign automata need not: gr1c's and gr1py's, after the annotation is
    recomputed (``annotate.recompute_annotation``), can hold two nodes of
    one state and mode with different ranks.  Each group is merged into its
    member of least ``rgrad`` (initial if any member is), every edge into
    the group goes there, and only what the initial nodes reach is kept,
    renumbered breadth-first.  The Definition 1 annotation survives: the
    representative has the same state and mode (so the same goal and mode
    rules) and a rank no higher, so an edge that decreased still does, and
    one that kept its rank between two states violating a common env goal
    keeps it or decreases; the representative's own edges are unchanged.
    """
    nodes = strategy.nodes
    best: dict[tuple[tuple[int, ...], int], int] = {}
    for i, n in enumerate(nodes):
        j = best.setdefault((n.state, n.mode), i)
        if n.rgrad < nodes[j].rgrad:
            best[(n.state, n.mode)] = i
    if len(best) == len(nodes):
        return strategy
    rep = [best[(n.state, n.mode)] for n in nodes]
    initial = {rep[i] for i, n in enumerate(nodes) if n.initial}
    order = sorted(initial)
    new_id = {v: k for k, v in enumerate(order)}
    queue = deque(order)
    while queue:
        for w in nodes[queue.popleft()].trans:
            w = rep[w]
            if w not in new_id:
                new_id[w] = len(order)
                order.append(w)
                queue.append(w)
    merged = [Node(nodes[v].state, nodes[v].mode, nodes[v].rgrad, v in initial,
                   list(dict.fromkeys(new_id[rep[w]] for w in nodes[v].trans))) for v in order]
    return Strategy(strategy.env, strategy.sys, merged, dict(strategy.extra))


def _grow(game: Game, local: _LocalGame, index: _Index, affected_states: Any) -> Any:
    """One growth step of N: its post-image in phi', the states of the
    automaton's predecessors of nodes in N, and the affected states.

    Whether a state of N is won locally depends only on the states reachable
    from it inside N, so the post-image is what gives the local strategy
    room; the predecessors let the detour start earlier (their nodes become
    entries or are replaced).  Other states of the full pre-image in phi'
    are unreachable by the local strategy and only cost: on gridworlds they
    include the robot on any statically blocked cell (no move constraint
    there, so it "jumps" into N), which made two full growth steps turn
    1.5e3 states into 4.8e4 on a 16x40 world.  When this N stops growing it
    is closed under successors, so the local problem is as large as it gets
    for the entries it has."""
    region = local.region
    post = local.post()
    nodes, preds = index.nodes, index.preds
    pred_states = {nodes[u].state for v in local.nodes_in_region(index) for u in preds[v]}
    return (region | post | local.coder.states_bdd(pred_states) | affected_states) & game.care


def patch(
    game: Game,
    strategy: Strategy,
    changes: EdgeChanges,
    max_grow: int | None = None,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    check: bool | str = True,
    progress: Callable[[Callable[[], str]], None] | None = None,
) -> tuple[Strategy, Game, PatchReport]:
    """Patch ``strategy`` (valid for ``game``) to the game changed by ``changes``.

    Returns the new strategy (``strategy`` itself is not changed; nodes the
    patch did not touch are shared with it; a foreign automaton with several
    nodes of one state and mode is merged first, :func:`one_node_per_key`),
    the modified game phi' and a
    report; raises PatchError when no local patch exists within ``max_grow``
    growth steps.  The result is verified (Theorem 3) before it is returned:
    ``check`` True with ``verify_patch`` (``verify_local``, or the full
    check on a small automaton, where it is cheaper), ``"local"`` with
    ``verify_local`` (only what the patch
    can have changed: nodes in N, new or changed nodes, edges across the
    boundary; it falls back to the full check itself when the change is not
    local), ``"full"`` with the full ``verify``, False not at all.
    ``progress`` (see ``fixpoint.Stats``) is told each phase.
    """
    t_start = time.perf_counter()
    init = InitMode(init)  # (its value, a str, must mean the same)
    if progress is not None:
        progress(lambda: f"patch: indexing the strategy ({len(strategy.nodes):,} nodes)")
    n_input = len(strategy.nodes)
    strategy = one_node_per_key(strategy)
    index = _Index(strategy)
    # Part of the patch's time (report "index", in "total"), which a
    # PatchSession pays once for all its steps.
    indexing = time.perf_counter() - t_start
    result, changed, report = _patch(game, strategy, index, changes, max_grow, init, check, progress,
                                     t_start, indexing)
    report.nodes_input = n_input
    return result, changed, report


def _patch(game, strategy, index: _Index, changes, max_grow, init, check, progress=None,
           t_start: float | None = None, indexing: float | None = None, baseline: Baseline | None = None):
    """The patch step on ``index`` (edited in place on success); ``t_start``:
    when the step began (default now), ``indexing``: of that, the time
    spent building ``index``; ``baseline``: for the check (``verify_local``),
    describing ``strategy``; on return it describes the result, or is
    cleared."""
    if t_start is None:
        t_start = time.perf_counter()
    bdd = game.bdd
    reorder = bdd.configure()["reordering"]
    if reorder:
        set_reordering(bdd, False)
    try:
        return _patch_body(game, strategy, index, changes, max_grow, init, check, t_start,
                           progress or _quiet, indexing, baseline)
    finally:
        if reorder:
            set_reordering(bdd, True)


def _quiet(message: Callable[[], str]) -> None:
    """No progress to show."""


def _patch_body(game, strategy, index, changes, max_grow, init, check, t_start, progress, indexing=None,
                baseline=None):
    report = PatchReport(changes=len(changes.changes), nodes_before=len(index.nodes),
                         nodes_input=len(index.nodes))
    if indexing is not None:
        report.timings["index"] = indexing
    t_setup = time.perf_counter()
    progress(lambda: "patch: applying the changes, finding the affected nodes")
    stats = Stats()
    c = coder(game)
    changed = apply_changes(game, changes)
    region_states = list(dict.fromkeys(changes.neighbourhood))
    region = c.states_bdd(region_states) & game.care
    # The check's N: the .edc's, which holds every state whose moves the
    # changes alter (verify_local's precondition).  The nodes the patch
    # rewrote in a grown N are re-checked as rewritten; the others there
    # kept their state, mode, moves and annotation, so looking at them again
    # (thousands after ten growth steps on a 1024x1024 world) proves nothing new.
    given = region
    report.n_states_initial = game.count(region)
    report.timings["setup"] = time.perf_counter() - t_setup

    t0 = time.perf_counter()
    cond1, cond2, dropped = _affected(game, changed, index)
    affected = cond1 | cond2
    nodes = index.nodes
    report.affected_cond1, report.affected_cond2 = len(cond1), len(cond2)
    goal_nodes = sorted(i for i in affected if nodes[i].rgrad == 0)
    report.affected_goal_nodes = len(goal_nodes)
    n_modes = len(game.sys_goals)
    U = {i: sorted(v for v in affected if nodes[v].mode == i and nodes[v].rgrad > 0)
         for i in range(n_modes)}
    u_sizes = {i: len(vs) for i, vs in U.items()}  # eq. (6); re-planning may add to U
    report.timings["affected"] = time.perf_counter() - t0

    if not affected and not dropped:
        report.unchanged = True
        report.n_states_final = report.n_states_initial
        report.nodes_after = len(nodes)
        report.timings["total"] = time.perf_counter() - t_start
        return strategy, changed, report

    t0 = time.perf_counter()
    # The affected goal nodes count too: their repair (_goal_moves) reads
    # moves off the TRANS restricted to N, which is exact only on N (with the
    # goal node outside N, a dropped conjunct let the robot jump two cells:
    # 6x20, density 0.5, seed 4, radius 0).
    affected_states = c.states_bdd(
        {nodes[v].state for vs in U.values() for v in vs} | {nodes[v].state for v in goal_nodes}
    )
    steps = 0
    earlier: dict[int, tuple] = {}  # per mode, the last local problem solved (see _solve_local)
    local = _LocalGame(changed, region, region_states)
    new_goals = False
    removed: set[int] = set()
    # Initial nodes given up (_propagate), where the init interpretation
    # lets the system pick its initial state (choice is None where it does not).
    uninit: set[int] = set()
    choice = _initial_choice(changed, init)
    new_initial: list[tuple[tuple[int, ...], int]] = []
    real: bool | None = None  # phi' realizable; checked once, only on a failure path
    while True:
        progress(lambda: f"patch: local problems on N of {game.count(region):,} states, "
                         f"{steps} growth step(s)")
        if (affected_states & ~region) == game.false:
            failure = _solve(local, index, U, goal_nodes, stats, earlier, new_goals, frozenset(removed),
                             frozenset(uninit))
            if isinstance(failure, dict) and uninit:
                found = _initial_choices(local, index, failure, uninit, removed, choice)
                if isinstance(found, _Lost):
                    failure = found
                else:
                    new_initial = found
            if isinstance(failure, dict):
                locals_ = failure
                break
        else:
            failure = _outside(c, region, nodes, U, goal_nodes, affected)
        bigger = None if max_grow is not None and steps >= max_grow else _grow(changed, local, index, affected_states)
        if bigger is None or bigger == region:
            # Last resorts on this N, before failing (module docstring):
            # local strategies may also end in new goal nodes; then the
            # kept goal nodes that lead where the local problems are lost
            # are re-planned, or removed when they have no move left.  None
            # of it can succeed on an unrealizable phi' (checked once).
            if real is None and (failure.entries or failure.goal_node is not None):
                real = realizable(changed, init).realizable
            if real and not new_goals:
                new_goals = True
                report.new_goal_nodes = True
                continue
            if real and new_goals and _propagate(index, failure, U, goal_nodes, removed, uninit, choice):
                report.replan_rounds += 1
                affected_states = c.states_bdd(
                    {nodes[v].state for vs in U.values() for v in vs} | {nodes[v].state for v in goal_nodes}
                    | {nodes[v].state for v in removed})
                # N must hold the other initial states the system may pick.
                for group in {choice.group(nodes[v].state) for v in uninit}:
                    affected_states |= choice.states(group)
                continue
        failure = failure.message
        if bigger is None:
            raise PatchError(f"{failure}; N not grown further (--max-grow {max_grow})")
        if bigger == region:
            # Say why: a global realizability check of phi' (only on this
            # failure path) tells an unrealizable changed game apart from a
            # local problem lost at maximal N.
            if real is None:
                real = realizable(changed, init).realizable
            if not real:
                why = "the changed game is unrealizable (the system has no winning strategy for it)"
            else:
                why = "the changed game is realizable, but the local problem is lost at maximal N"
            raise PatchError(f"{failure}, and N cannot grow further ({game.count(region)} states): {why}")
        region = bigger
        # The grown N is known only as a BDD: nodes_in enumerates whichever
        # side is smaller (N's states or the automaton's nodes).
        local = _LocalGame(changed, region, None, grown_from=local)
        steps += 1
    report.grow_steps = steps
    report.n_states_final = game.count(region)
    report.conjuncts_total = (len(changed.env_trans_parts), len(changed.sys_trans_parts))
    report._conjuncts = local.conjuncts_kept()
    report.timings["local"] = time.perf_counter() - t0

    t0 = time.perf_counter()
    progress(lambda: "patch: merging the local strategies")
    report.initial_rechosen = len(uninit)
    _merge(local, index, locals_, goal_nodes, dropped, report, uninit, new_initial)
    for m in report.modes:
        m.affected = u_sizes.get(m.mode, 0)
        m.replanned = len(U.get(m.mode, ())) - m.affected
    report.timings["merge"] = time.perf_counter() - t0
    report.pre_calls = stats.pre_calls
    result = Strategy(strategy.env, strategy.sys, index.nodes, dict(strategy.extra))
    report.nodes_after = len(result.nodes)
    if check:
        t0 = time.perf_counter()
        if check == "full":
            if baseline is not None:
                baseline.valid = False  # (freed when next rebuilt: O(nodes), not this step's work)
            v = verify(changed, result, init=init, progress=progress)
        elif check == "local":
            v = verify_local(changed, strategy, result, given, init=init, original_game=game,
                             progress=progress, baseline=baseline)
        else:
            v = verify_patch(changed, strategy, result, given, init=init, original_game=game,
                             progress=progress, baseline=baseline)
        report.timings["verify"] = time.perf_counter() - t0
        report.check = "full" if check == "full" else v.checks[0]
        if not v.ok:
            raise AssertionError("internal error: the patched strategy does not verify:\n" + v.report(result))
    elif baseline is not None:
        baseline.valid = False  # nothing established about the result (freed when next rebuilt)
    report.timings["total"] = time.perf_counter() - t_start
    return result, changed, report


def _propagate(index: _Index, failure: _Lost, U: dict[int, list[int]], goal_nodes: list[int],
               removed: set[int], uninit: set[int], choice: _InitialChoice | None) -> bool:
    """Move the blame for a lost local problem one step back; False if
    nothing new can be blamed.

    A lost entry is entered by kept edges: its predecessors' moves are
    chosen again (goal nodes are repaired, other nodes join U).  A goal node
    with no move into its next mode is removed, and its predecessors are
    blamed the same way.  An initial node cannot be blamed away, except into
    ``uninit`` when the init interpretation lets the system start from
    another state instead (``choice``; :func:`_initial_choices`)."""
    nodes, preds = index.nodes, index.preds

    def rechoosable(v: int) -> bool:
        return (choice is not None and v not in uninit
                and choice.game.count(choice.states(choice.group(nodes[v].state))) > 1)

    def count() -> tuple[int, ...]:
        return sum(len(vs) for vs in U.values()), len(goal_nodes), len(removed), len(uninit)

    before = count()
    blamed: list[int] = []
    if failure.goal_node is not None:
        v = failure.goal_node
        if nodes[v].initial and not rechoosable(v):
            return False
        if nodes[v].initial:
            uninit.add(v)
        removed.add(v)
        if v in goal_nodes:
            goal_nodes.remove(v)
        blamed = [v]
    else:
        blamed = failure.entries
        uninit.update(v for v in blamed if nodes[v].initial and rechoosable(v))
    for s in blamed:
        for u in preds[s]:
            if u in removed or u == s:
                continue
            if nodes[u].rgrad == 0:
                if u not in goal_nodes:
                    goal_nodes.append(u)
            elif u not in U.setdefault(nodes[u].mode, []):
                U[nodes[u].mode].append(u)
    for vs in U.values():
        vs.sort()
    goal_nodes.sort()
    return count() != before


def _affected(game: Game, changed: Game, index: _Index):
    """Cond1 and Cond2 nodes, and edges whose env move is no longer allowed.

    Where SYSTRANS changed, every edge of the nodes there is checked.  Where
    only env moves were removed, only the edges entering an env valuation
    that some removed move enters can be dropped (a ``blockenv`` removes
    moves out of every state, but few edges take them): those are found
    from the nodes with that valuation, by their predecessors."""
    bdd = game.bdd
    c = coder(game)
    false = bdd.false
    nxt = game.xp_bits + game.yp_bits
    nodes = index.nodes
    cond1: set[int] = set()
    dropped: set[tuple[int, int]] = set()
    env_same = changed.env_trans == game.env_trans
    env_t, sys_t = changed.env_trans, changed.sys_trans
    lost_sys = bdd.exist(nxt, game.sys_trans & ~changed.sys_trans)
    checked: list[int] = index.nodes_in(game, lost_sys) if lost_sys != false else []
    for v in checked:
        node = nodes[v]
        here = c.cube(node.state)
        env_ok = env_t & here
        sys_ok = sys_t & here
        for w in node.trans:
            nxt_cube = c.cube(nodes[w].state, primed=True)
            if (env_ok & nxt_cube) == false:
                dropped.add((v, w))
            elif (sys_ok & nxt_cube) == false:
                cond1.add(v)
    if not env_same:
        lost_env = game.env_trans & ~changed.env_trans & ~lost_sys & game.care & game.care_next
        entered = bdd.exist(game.x_bits + game.y_bits + game.yp_bits, lost_env)
        if entered != false:
            done = set(checked)
            k = len(game.env_vars)
            if bdd.count(entered, nvars=len(game.xp_bits)) <= len(nodes):
                removed = {game.decode_env(a, primed=True)
                           for a in bdd.pick_iter(entered, care_vars=game.xp_bits)}
                targets: Any = [w for w, n in enumerate(nodes) if n.state[:k] in removed]
            else:
                targets = range(len(nodes))
            env_ok_at: dict[int, Any] = {}
            for w in targets:
                nxt_cube = c.cube(nodes[w].state, primed=True)
                for v in index.preds[w]:
                    if v in done:
                        continue
                    env_ok = env_ok_at.get(v)
                    if env_ok is None:
                        env_ok = env_ok_at[v] = env_t & c.cube(nodes[v].state)
                    if (env_ok & nxt_cube) == false:
                        dropped.add((v, w))
    cond2: set[int] = set()
    if not env_same:
        gained_env = bdd.exist(game.xp_bits, changed.env_trans & ~game.env_trans)
        cond2 = set(index.nodes_in(game, gained_env))
    return cond1, cond2, dropped


def _mode_problem(local: _LocalGame, index: _Index, mode, region, region_nodes, affected_nodes,
                  repaired: frozenset = frozenset(), removed: frozenset = frozenset(),
                  uninit: frozenset = frozenset()) -> _Local:
    """N^i, Entry^i, m*, Exit^i of Algorithm 1 for one mode (see module docstring).

    ``repaired``: goal nodes whose moves are chosen again (their old edges do
    not make entries); ``removed``: goal nodes that must go (never exits);
    ``uninit``: initial nodes given up (no longer entries for being initial)."""
    nodes = index.nodes
    preds = index.preds
    n_i = [v for v in region_nodes if nodes[v].mode == mode]
    in_n = set(n_i)
    entries = [v for v in n_i if (nodes[v].initial and v not in uninit) or any(u not in in_n for u in preds[v])]
    candidates = [nodes[v].rgrad for v in affected_nodes] + [nodes[v].rgrad for v in entries if nodes[v].rgrad > 0]
    m_star = min(candidates) if affected_nodes else None
    exit_nodes = {nodes[v].state: v for v in n_i
                  if (m_star is None or nodes[v].rgrad < m_star) and v not in removed}
    replaced = {v for v in n_i if nodes[v].state not in exit_nodes}
    # The local strategy starts wherever a kept edge enters a replaced node:
    # from outside N^i, and from an exit too (a goal node whose next mode is
    # this one, e.g. with a single goal, or every other goal holding there).
    seeds = [v for v in replaced
             if (nodes[v].initial and v not in uninit)
             or any(u not in replaced and u not in repaired and u not in removed for u in preds[v])]
    exits = local.coder.states_bdd(exit_nodes)
    goal = local.game.sys_goals[mode]
    return _Local(
        mode=mode,
        region=region & ~(goal & ~exits),
        exits=exits,
        exit_nodes=exit_nodes,
        replaced=replaced,
        entry_states=sorted(nodes[v].state for v in seeds),
        seed_nodes=seeds,
        m_star=m_star,
        m_low=max((nodes[v].rgrad for v in exit_nodes.values()), default=0),
    )


def _solve_local(local: _LocalGame, problem: _Local, stats: Stats, earlier: dict[int, tuple]) -> None:
    """Solve one mode's local problem; ``earlier``: per mode, the exits,
    region and iterates of the last problem solved (a growth step or a
    round before), continued when contained in this one (its exits and
    region inside this one's; after growth m* can drop, which removes
    exits, and new goal rounds shrink them: then it starts afresh)."""
    prev = earlier.get(problem.mode)
    start = None
    false = local.false
    if prev is not None and (prev[0] & ~problem.exits) == false and (prev[1] & ~problem.region) == false:
        start = prev[2]
    it = local_fixpoint(local, problem.exits, problem.region, stats, start)
    # A snapshot: the problem's exits may change afterwards (new goal nodes).
    earlier[problem.mode] = (problem.exits, problem.region, it)
    problem.iterates = it
    problem.iterations = len(it.y)
    problem.win = it.y[-1] if it.y else local.false
    problem.ranks = None  # read off the iterates by _ranks, once this N is the one that worked
    problem.solved_exits = problem.exits


def _ranks(local: _LocalGame, problem: _Local) -> Ranking:
    """The partial reach annotation of Theorem 4 for a solved problem: only
    the merge needs it, so a problem lost on a smaller N never pays for it."""
    if problem.ranks is None:
        problem.ranks = ranking(local.game, local.game.care, problem.solved_exits, problem.iterates)
    return problem.ranks


def _solve(local: _LocalGame, index: _Index, U, goal_nodes, stats, earlier: dict[int, tuple],
           new_goals: bool = False, removed: frozenset = frozenset(), uninit: frozenset = frozenset()):
    """All local problems on the local game's N: dict mode -> _Local, or a
    failure message; ``earlier`` as for :func:`_solve_local`; with
    ``new_goals`` the exits include new goal nodes (:func:`_solve_with_new_goals`)."""
    bdd = local.bdd
    c = local.coder
    region = local.region
    region_nodes = local.nodes_in_region(index)
    locals_: dict[int, _Local] = {}
    repaired = frozenset(goal_nodes)
    problems = {mode: _mode_problem(local, index, mode, region, region_nodes, affected_nodes, repaired, removed,
                                    uninit)
                for mode, affected_nodes in U.items() if affected_nodes}
    if new_goals:
        # New goal nodes may lead into any mode: every mode gets a problem.
        kept = _kept_states(local, index, problems, removed)
        for mode in range(len(local.game.sys_goals)):
            if mode not in problems:
                problems[mode] = _mode_problem(local, index, mode, region, region_nodes, [], repaired, removed,
                                               uninit)
        _solve_with_new_goals(local, problems, kept, stats, earlier)
    else:
        for p in problems.values():
            _solve_local(local, p, stats, earlier)
    for mode, p in problems.items():
        missing = [v for v in p.seed_nodes if (c.cube(index.nodes[v].state) & p.win) == bdd.false]
        if missing:
            return _Lost(f"goal mode {mode}: the local problem is lost from {len(missing)} entry state(s)",
                         entries=missing)
        p.seeds = list(p.entry_states)
        locals_[mode] = p
    try:
        for v in goal_nodes:
            node = index.nodes[v]
            target = next_mode(local.game, c.cube(node.state), node.mode)
            if target not in locals_:
                p = _mode_problem(local, index, target, region, region_nodes, [], repaired, removed, uninit)
                _solve_local(local, p, stats, earlier)
                locals_[target] = p
            p = locals_[target]
            moves = _goal_moves(local, index, node.state, p)
            if moves is None:
                return _Lost(f"goal mode {target}: goal node {v} has no move into the patched mode {target}",
                             goal_node=v)
            p.goal_moves[v] = moves
    finally:
        local.chooser().clear()
    return locals_


@dataclass
class _InitialChoice:
    """Where the init interpretation lets the system pick its initial state:
    under the default one, per env valuation, a state satisfying SYSINIT
    with those env values (``per_env``); under ONE_SIDE_INIT with only a
    SYSINIT, one state satisfying it.  One initial node per group is needed."""

    game: Game
    per_env: bool

    def group(self, state: tuple[int, ...]) -> tuple[int, ...]:
        return state[:len(self.game.env_vars)] if self.per_env else ()

    def states(self, group: tuple[int, ...]) -> Any:
        """The states the system may start from in ``group``."""
        c = coder(self.game)
        u = self.game.sys_init & self.game.care
        for k, value in enumerate(group):
            u &= c.value_cube(k, value)
        return u


def _initial_choice(game: Game, init: InitMode) -> _InitialChoice | None:
    if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
        return _InitialChoice(game, True)
    if init is InitMode.ONE_SIDE_INIT and one_side_mode(game) == "sys":
        return _InitialChoice(game, False)
    return None  # every initial state is required


def _initial_choices(local: _LocalGame, index: _Index, locals_: dict[int, _Local], uninit: set[int],
                     removed: set[int], choice: _InitialChoice):
    """New initial nodes for the groups (see _InitialChoice) whose initial
    nodes were given up: [(state, mode)], or _Lost.

    For each such group without another initial node: a kept node whose
    state the system may start from (any mode: its play from there is a
    play of the kept strategy), else a state of some mode's local winning
    set (a new seed of that mode's local strategy)."""
    game, c = local.game, local.coder
    nodes = index.nodes
    replaced = set().union(*(p.replaced for p in locals_.values()))
    gone = uninit | removed
    have = {choice.group(n.state) for v, n in enumerate(nodes) if n.initial and v not in gone}
    out: list[tuple[tuple[int, ...], int]] = []
    for group in sorted({choice.group(nodes[v].state) for v in uninit} - have):
        allowed = choice.states(group)
        kept = [v for v in index.nodes_in(game, allowed) if v not in replaced and v not in gone]
        if kept:
            out.append((nodes[kept[0]].state, nodes[kept[0]].mode))
            continue
        for mode, p in sorted(locals_.items()):
            states = c.states(p.win & allowed)
            if states:
                if states[0] not in p.seeds:
                    p.seeds.append(states[0])
                out.append((states[0], mode))
                break
        else:
            what = f"for the env valuation {group} " if group else ""
            return _Lost(f"no initial state {what}is won on this N (its initial node's state is lost)")
    return out


def _kept_states(local: _LocalGame, index: _Index, problems: dict[int, _Local], removed: frozenset) -> list[Any]:
    """Per mode, the states of its nodes that the patch keeps, among the
    nodes in N and one step from it: where a new goal node may go."""
    game, bdd = local.game, local.bdd
    post = game.unprime(bdd.exist(game.x_bits + game.y_bits, local.moves()))
    by_mode: list[set] = [set() for _ in game.sys_goals]
    for v in index.nodes_in(game, local.region | post):
        n = index.nodes[v]
        p = problems.get(n.mode)
        if v not in removed and (p is None or v not in p.replaced):
            by_mode[n.mode].add(n.state)
    return [local.coder.states_bdd(states) for states in by_mode]


def _solve_with_new_goals(local: _LocalGame, problems: dict[int, _Local], kept: list[Any],
                          stats: Stats, earlier: dict[int, tuple]) -> None:
    """Solve every mode's local problem with new goal nodes among the exits.

    A new goal node of mode q is a goal-q state in N without a kept node of
    q, from which every env move has a sys move into the territory of the
    mode that follows (Definition 1, item 3: the first goal after q that the
    state does not satisfy): its kept nodes or its local winning set, whose
    exits include that mode's new goal nodes in turn.  The sets are the
    greatest solution, by iteration from all candidates down (eq. (7) is
    monotone in B, so each round shrinks them).  Along any play the modes
    advance at each new goal node, so the GR(1) objective is kept.

    The paper's exits are existing nodes only; where a detour has to pass
    through a goal state that has no node (on arbiters and lifts most
    states satisfy some goal), the local problem is lost even at maximal N
    without these.
    """
    game, bdd = local.game, local.bdd
    goals = game.sys_goals
    n = len(goals)
    base_exits = {mode: p.exits for mode, p in problems.items()}
    # by_next[q]: (j, goal-q candidates whose next mode is j)
    by_next: list[list[tuple[int, Any]]] = []
    new = []
    for q in range(n):
        remaining = local.region & goals[q] & ~kept[q]
        new.append(remaining)
        parts = []
        for step in range(1, n + 1):
            j = (q + step) % n
            if j == q:
                here = remaining
            else:
                here = remaining & ~goals[j]
                remaining = remaining & goals[j]
            if here != bdd.false:
                parts.append((j, here))
            if j == q or remaining == bdd.false:
                break
        by_next.append(parts)
    while True:
        for q, p in problems.items():
            p.new_goals = new[q]
            p.exits = base_exits[q] | new[q]
            p.region = local.region & ~(goals[q] & ~p.exits)
            _solve_local(local, p, stats, earlier)
        territory = [kept[j] | problems[j].win for j in range(n)]
        nxt = [bdd.false] * n
        for q in range(n):
            for j, here in by_next[q]:
                nxt[q] |= here & local.pre(territory[j], stats)
        if nxt == new:
            return
        new = nxt


def _kept(index: _Index, p: _Local, state: tuple[int, ...]) -> int | None:
    v = index.by_key.get((state, p.mode))
    return None if v is None or v in p.replaced else v


def _goal_moves(local: _LocalGame, index: _Index, state, p: _Local):
    """For a repaired goal node: per env move, a successor state in mode p (or None).

    The successor is a kept node of mode p where one exists, else a state of
    p's local winning set.  Kept nodes in N are p's exits (inside the
    winning set, so the chooser prefers them); kept nodes outside N are
    found by enumerating only the moves that leave N, which are few."""
    game = local.game
    false = local.false
    env_moves, sys_here = local.moves_at(state)
    if env_moves == false:
        return []
    moves = env_moves & sys_here
    into_win = moves & game.prime(p.win)
    n_env = len(game.env_vars)
    choice: dict[tuple[int, ...], tuple[int, ...]] = {}
    if into_win != false:
        for t in local.chooser()(into_win, into_win & game.prime(p.exits)):
            choice[t[:n_env]] = t
    leaving = moves & ~game.prime(local.region)
    if leaving != false:
        for t in local.successors(leaving):
            e = t[:n_env]
            old = choice.get(e)
            if _kept(index, p, t) is not None and (old is None or _kept(index, p, old) is None):
                choice[e] = t
    if len(choice) < _count(local.bdd, env_moves, len(local.xp)):
        return None
    return sorted(choice.values())


def _count(bdd: Any, u: Any, nvars: int) -> int:
    """Minterms of ``u`` over ``nvars`` variables (its support among them)."""
    return int(round(bdd.count(u, nvars=nvars))) if nvars else int(u != bdd.false)


def _merge(local: _LocalGame, index: _Index, locals_, goal_nodes, dropped, report,
           uninit: set[int] = frozenset(), new_initial: list[tuple[tuple[int, ...], int]] = ()) -> None:
    """Algorithm 2, in place: local strategies into ``index``, rescaled, pruned;
    the initial nodes in ``uninit`` lose their flag, the (state, mode) of
    ``new_initial`` become initial."""
    game, bdd, c = local.game, local.bdd, local.coder
    false = bdd.false
    nodes = index.nodes
    by_key = index.by_key

    # Line 20 of Algorithm 2, additively: make room for the local ranks
    # 1..L above m_* and below m* (module docstring).
    # The gaps between ranks are used where they exist (a PatchSession
    # spreads the ranks by RANK_SPACING when it starts), so the shift, which
    # scans the mode's nodes, is rare.
    shift: dict[int, int] = {}
    for mode, p in locals_.items():
        m_local = len(_ranks(local, p).upto) - 1
        shift[mode] = 0
        if p.m_star is None:
            p.step = RANK_SPACING
        elif p.m_low + m_local < p.m_star:
            p.step = max(1, (p.m_star - p.m_low) // (m_local + 1))
        else:
            delta = shift[mode] = p.m_low + m_local + 1 - p.m_star
            for i, n in enumerate(nodes):
                if n.mode == mode and n.rgrad >= p.m_star and i not in p.replaced:
                    index.node(i).rgrad += delta

    replaced = set().union(*(p.replaced for p in locals_.values())) if locals_ else set()
    created: dict[tuple[tuple[int, ...], int], int] = {}  # key -> id of its new node
    queue: deque = deque()
    new_trans: dict[int, list[int]] = {}  # rewritten nodes: id -> new successors
    choose = local.chooser()
    prefer: dict[int, Any] = {mode: game.prime(p.exits) for mode, p in locals_.items()}

    def ref_for(state, mode) -> int:
        p = locals_.get(mode)
        if p is None:
            return by_key[(state, mode)]
        v = p.exit_nodes.get(state)
        if v is not None:
            return v
        key = (state, mode)
        v = by_key.get(key)
        if v is not None and v not in p.replaced:
            return v
        j = created.get(key)
        if j is not None:
            return j
        is_goal = p.new_goals is not None and (c.cube(state) & p.new_goals) != false
        rank = 0 if is_goal else p.m_low + p.step * p.ranks.rank_of(game, c.cube(state))
        if v is not None:  # the replaced node's id is reused
            j = v
            n = index.node(j)
            n.rgrad = rank
        else:
            j = len(nodes)
            nodes.append(Node(state, mode, rank, False, []))
            index.preds.append([])
            if index.owned is not None:
                index.owned.add(j)
            by_key[key] = j
            if state not in index.by_state and index.node_states is not None:
                index.node_states |= c.cube(state)
            index.by_state.setdefault(state, []).append(j)
        created[key] = j
        prefer[mode] = prefer[mode] | c.cube(state, primed=True)
        queue.append((j, p))
        return j

    try:
        for p in locals_.values():
            for s in p.seeds:
                ref_for(s, p.mode)
        for v in goal_nodes:
            node = nodes[v]
            target = next_mode(game, c.cube(node.state), node.mode)
            new_trans[v] = [ref_for(t, target) for t in locals_[target].goal_moves[v]]
        while queue:
            j, p = queue.popleft()
            node = nodes[j]
            if node.rgrad == 0:  # a new goal node: into the next mode
                target = next_mode(game, c.cube(node.state), node.mode)
                succ = _goal_moves(local, index, node.state, locals_[target])
                if succ is None:
                    raise AssertionError(f"internal error: new goal node {node.state} has no move into mode {target}")
                new_trans[j] = [ref_for(s, target) for s in succ]
                continue
            if p.best is None:
                # New nodes lie in the local winning set, off the exits.
                p.best = local.least_rank_relation(p.ranks.upto_primed, p.win & ~p.exits)
                # Every state of the local winning set (new nodes lie in it)
                # must answer every env move.
                uncovered = bdd.exist(local.xp, local.env & ~bdd.exist(local.yp, p.best))
                if (uncovered & p.win & ~p.exits) != false:
                    raise AssertionError(f"internal error: the local strategy of mode {p.mode} misses env moves")
            good = local.at(p.best, node.state)
            succ = choose(good, good & prefer[p.mode])
            succ.sort()
            new_trans[j] = [ref_for(s, p.mode) for s in succ]
    finally:
        choose.clear()

    # Edges whose env move is no longer allowed.
    for v, w in dropped:
        if v not in new_trans:
            new_trans[v] = [u for u in nodes[v].trans if (v, u) not in dropped]

    garbage = replaced - set(created.values())
    for v in uninit:
        index.node(v).initial = False
    for state, mode in new_initial:
        p = locals_.get(mode)
        v = by_key[(state, mode)]
        if p is not None and v in p.replaced:
            v = created[(state, mode)]
        index.node(v).initial = True

    # Rewrite edges, keeping the predecessor lists in step.
    preds = index.preds
    lost_pred: set[int] = set()
    for v in garbage:
        for w in nodes[v].trans:
            preds[w].remove(v)
            lost_pred.add(w)
        # A replaced node that lost a move or was a goal node to repair,
        # but that no new node took over: it goes with its edges, and the
        # nodes made for its new successors may have no other predecessor.
        lost_pred.update(w for w in new_trans.pop(v, ()) if w not in garbage)
    for v, succ in new_trans.items():
        for w in nodes[v].trans:
            preds[w].remove(v)
            lost_pred.add(w)
        for w in succ:
            preds[w].append(v)
        index.node(v).trans = succ
    for w in garbage:
        # An edge from a kept node into a replaced node without a new node:
        # only entries are seeds (module docstring), so there must be none.
        if preds[w]:
            raise AssertionError(
                f"internal error: entry {nodes[w].state} of mode {nodes[w].mode} was not a seed")
    lost_pred.update(v for v in uninit if v not in garbage)
    dead = _prune(index, garbage, lost_pred)

    report.modes = []
    for mode, p in sorted(locals_.items()):
        report.modes.append(
            ModeReport(
                mode=mode,
                affected=0,
                entries=len(p.entry_states),
                exits=len(p.exit_nodes),
                m_star=p.m_star,
                shift=shift[mode],
                local_iterations=p.iterations,
                local_states=game.count(p.win),
                replaced=len(p.replaced),
                added=sum(1 for (s, m), j in created.items() if m == mode and j not in dead),
            )
        )
    n_old = report.nodes_before
    report.nodes_removed = len(replaced | {v for v in dead if v < n_old})
    report.nodes_added = sum(1 for j in created.values() if j not in dead)
    _compact(index, dead, c)


def _prune(index: _Index, garbage: set[int], lost_pred: set[int]) -> set[int]:
    """The nodes no longer reachable from an initial node: ``garbage``, what
    only it reached (reference counting), and pred-closed sets without an
    initial node found by a backward search from the nodes that lost a
    predecessor; a forward sweep only when a search exceeds its budget, or
    the searches together have visited as many nodes as the sweep would
    (a ``blockenv`` drops edges all over the automaton)."""
    nodes, preds = index.nodes, index.preds
    dead = set(garbage)
    work = deque(w for w in lost_pred if w not in dead)
    while work:  # reference counting
        w = work.popleft()
        if w in dead or nodes[w].initial or preds[w]:
            continue
        dead.add(w)
        for u in nodes[w].trans:
            preds[u].remove(w)
            work.append(u)
    budget = 64 + 8 * (len(lost_pred) + len(garbage))
    spent, sweep = 0, len(nodes)
    alive: set[int] = set()
    for w in sorted(lost_pred - dead):
        if w in alive or w in dead:
            continue
        seen = {w}
        heap = [w]
        found = False
        while heap:  # best-first towards small ids (synthesis numbers breadth-first)
            u = heapq.heappop(heap)
            if nodes[u].initial or u in alive:
                found = True
                break
            for p in preds[u]:
                if p not in seen:
                    seen.add(p)
                    heapq.heappush(heap, p)
            if len(seen) > budget or spent + len(seen) > sweep:
                return dead | _unreachable(index, dead)
        spent += len(seen)
        if found:
            alive.add(w)
        else:  # a pred-closed set without an initial node
            for u in seen:
                for x in nodes[u].trans:
                    if x not in seen:
                        preds[x].remove(u)
            dead |= seen
    return dead


def _unreachable(index: _Index, dead: set[int]) -> set[int]:
    """Forward sweep: nodes not reachable from an initial node (skipping ``dead``)."""
    nodes, preds = index.nodes, index.preds
    seen = [False] * len(nodes)
    todo = [i for i, n in enumerate(nodes) if n.initial and i not in dead]
    for i in todo:
        seen[i] = True
    while todo:
        i = todo.pop()
        for j in nodes[i].trans:
            if not seen[j]:
                seen[j] = True
                todo.append(j)
    out = {i for i in range(len(nodes)) if not seen[i] and i not in dead}
    for u in out:
        for x in nodes[u].trans:
            if seen[x]:
                preds[x].remove(u)
    return out


def _compact(index: _Index, dead: set[int], c: StateCoder) -> None:
    """Remove ``dead`` nodes, refilling their ids from the end (ids stay 0..N-1)."""
    if not dead:
        return
    nodes, preds = index.nodes, index.preds
    for v in dead:
        n = nodes[v]
        del index.by_key[(n.state, n.mode)]
        lst = index.by_state[n.state]
        lst.remove(v)
        if not lst:
            del index.by_state[n.state]
            if index.node_states is not None:
                index.node_states &= ~c.cube(n.state)
    holes = sorted(dead)
    last = len(nodes) - 1
    for h in holes:
        while last in dead and last > h:
            last -= 1
        if last <= h:
            break
        # move node `last` into hole h
        nodes[h] = nodes[last]
        preds[h] = preds[last]
        if index.owned is not None:
            if last in index.owned:
                index.owned.add(h)
            else:
                index.owned.discard(h)
        n = index.node(h)
        index.by_key[(n.state, n.mode)] = h
        lst = index.by_state[n.state]
        lst[lst.index(last)] = h
        for p in set(preds[h]):
            pn = n if p == last else index.node(p)
            pn.trans = [h if x == last else x for x in pn.trans]
        for x in set(n.trans):
            px = preds[x]
            for k, y in enumerate(px):
                if y == last:
                    px[k] = h
        dead.add(last)
        last -= 1
    keep = len(nodes) - len(holes)
    del nodes[keep:]
    del preds[keep:]
    if index.owned is not None:
        index.owned = {i for i in index.owned if i < keep}


class PatchSession:
    """A compiled game and its current strategy, patched change set after change set.

    The online use of the paper's robot: obstacles appear one after another
    and each patch starts from the previous result, without recompiling.
    The session keeps the node index (state -> nodes, predecessors) across
    patches and edits its own copy of the automaton in place, and keeps
    what each step's check established (the verifier's ``Baseline``, which
    the next check starts from), so a patch step and its check cost what
    they touch, not the automaton's size.  ``strategy`` is
    the current strategy (ids 0..N-1, reachable nodes only); its node list
    is the session's own and changes with the next ``apply`` (copy the list
    to keep it: the Node objects in it are never changed, a patch replaces
    those it changes).  The strategy given to the constructor is never
    changed.

    ``freeze_heap``: for a long online session on a large world.  A
    compiled game keeps its spec's syntax tree, most of the process's
    objects on a large world (828,000 on an open 128x128 gridworld), and
    each full collection of Python's cyclic garbage collector walks them
    all (0.53 s there), at a moment no one picks: in 1,500 successive
    patches on that world one step took 561 ms instead of at most 59.  With
    ``freeze_heap`` ``prepare`` collects once and then freezes what exists
    (``gc.freeze``), which later collections skip: worst step 58 ms.  It
    is a process-wide setting (frozen objects are freed by reference
    counting but never as cyclic garbage), hence off by default.
    """

    def __init__(self, game: Game, strategy: Strategy, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
                 freeze_heap: bool = False):
        self.game = game
        self.strategy = one_node_per_key(strategy)
        self.init = InitMode(init)
        self.freeze_heap = freeze_heap
        self.reports: list[PatchReport] = []
        self._index: _Index | None = None
        self._baseline = Baseline()
        # ``strategy``'s ranks are the session's own, already spread by
        # RANK_SPACING (once a step changed it; also after the way back from
        # an internal error, whose ``before`` is the session's list).
        self._spaced = False

    def prepare(self) -> None:
        """Build the session's own copy of the automaton and its index, and
        the verifier's Baseline of it on an automaton of ``LOCAL_CHECK_FROM``
        nodes or more (O(nodes + edges); done by the first ``apply`` if not
        called before), and with ``freeze_heap`` collect and freeze the heap
        (class docstring).  The Baseline is what lets each step's check cost
        what the step changed; the given strategy is taken as verified, as
        everywhere in the session."""
        if self._index is None:
            s = self.strategy
            k = 1 if self._spaced else RANK_SPACING
            copy = Strategy(s.env, s.sys, [Node(n.state, n.mode, k * n.rgrad if n.rgrad > 0 else n.rgrad,
                                                n.initial, list(n.trans)) for n in s.nodes], dict(s.extra))
            self._index = _Index(copy, own=True)
            self._baseline.clear()
            if len(copy.nodes) >= LOCAL_CHECK_FROM:
                self._baseline.establish(self.game, copy)
            if self.freeze_heap:
                gc.collect()
                gc.freeze()

    def apply(self, changes: EdgeChanges, max_grow: int | None = None, check: bool | str = True,
              progress: Callable[[Callable[[], str]], None] | None = None) -> PatchReport:
        """Patch the current strategy; on PatchError nothing changes, and on
        any other exception (an internal error) ``strategy`` and ``game``
        stay as they were too.

        ``check`` and ``progress`` as for :func:`patch`.  The node objects
        are copied on write during the patch, so the previous automaton
        stays intact (a list copy, no node copies, or the Baseline's own
        snapshot of the list) for ``verify_local`` and for the way back
        after an internal error.
        """
        self.prepare()
        index = self._index
        # The Baseline's snapshot of the node list, when it has one, is a
        # copy of it already (and the check then knows it by identity).
        nodes = self._baseline.nodes if self._baseline.valid else list(index.nodes)
        before = Strategy(self.strategy.env, self.strategy.sys, nodes, self.strategy.extra)
        index.owned = set()
        try:
            strategy, game, report = _patch(self.game, before, index, changes, max_grow, self.init, check,
                                            progress, baseline=self._baseline)
        except PatchError:
            raise
        except BaseException:
            # The index may be half-edited, and with it the current node
            # list after a first step: rebuilt from the copy on next use
            # (with the Baseline).
            self._index = None
            if self.strategy.nodes is index.nodes:
                self.strategy = before
            raise
        finally:
            index.owned = None
        if report.unchanged:
            strategy = self.strategy
        else:
            self._spaced = True
        self.game, self.strategy = game, strategy
        self.reports.append(report)
        return report
