"""Recompute a Definition 1 reach annotation for a winning automaton (gr1c's, say).

gr1c's strategies are winning but annotated in another convention (it
tests the goal at an edge's *target*, annotates the target for the next
unsatisfied goal, uses the plain sublevel index with 0 only where every sys
goal holds, and its blocking steps keep ``rgrad`` equal without a common
violated env goal).  Converting its numbers is not enough (a blocking step
has no Definition 1 reading), so ``recompute_annotation`` ignores the
input's ``mode``/``rgrad`` and computes both from the automaton graph:

1. **Modes by simulation** (Definition 1, items 1 and 3): the product of the
   automaton with the goal counter, built breadth-first from ``(v, 0)`` for
   every initial node ``v``.  Out of ``(v, m)``: if ``L(v)`` satisfies sys
   goal ``m`` the mode advances to the first goal after ``m`` that ``L(v)``
   does not satisfy (``synth.next_mode``, as our synthesis does), otherwise
   it stays ``m``; the successors are ``(w, m')`` for every successor ``w``
   of ``v``.  A node reached in several modes is split into several
   ``(state, mode)`` nodes; the states, successors' states and initial
   flags are those of the input, so the product is a strategy exactly when
   the input is one (same env coverage, same legality, same initial
   coverage), and every play of the product is a play of the input.
2. **Ranks as a progress measure** per mode ``m`` on the product: 0 at the
   nodes satisfying goal ``m``; then classes numbered 1, 2, ... in the
   order they are found, each relative to all nodes ranked before it:
   *progress* -- unranked nodes all of whose successors are ranked;
   *blocking j* -- the greatest set of unranked nodes violating env goal j
   whose successors are ranked or in the set.  A progress class is tried
   first; when it is empty, blocking classes j = 0, 1, ... (the first
   non-empty one).  Edges into earlier classes decrease ``rgrad``; edges
   inside a blocking class keep it and both ends violate env goal j
   (Definition 1, item 2).  This is the explicit counterpart of the
   ``Y``/``X`` iterates of synthesis.
3. **Impossible** exactly when some node of mode ``m`` gets no rank: then
   the unranked part contains a cycle that avoids goal ``m`` and meets
   every env goal (a bottom strongly connected component with none of the
   two shapes above), i.e. the automaton is not winning, which ``verify
   --no-annotation`` reports as ``objective``.  ``AnnotationError`` names
   the mode and some of the nodes.

Why it always succeeds on a winning automaton: take a bottom SCC C of the
unranked nodes of mode m; if C is a single node without a self-loop it is
progress; otherwise a cycle through all of C would meet every env goal
satisfied somewhere in C, and since every cycle avoiding goal m misses some
env goal j, no node of C satisfies J_j, so C is inside the blocking-j
fixpoint.

The result is a new automaton (nodes renumbered breadth-first, ``extra``
marks the annotation as ours and records where it came from); its size is
at most (input nodes) x (sys goals), and equal to the input's when each
node is reached in one mode only.  Cost: O((nodes + edges) * classes)
Python work, plus one goal evaluation per distinct goal-relevant valuation.
"""

from __future__ import annotations

from collections import deque
from typing import Any

from .automaton import Node, Strategy
from .formats import ANNOTATION_OURS, annotation_convention
from .verify import _GoalTable


class AnnotationError(Exception):
    """No Definition 1 annotation exists for this automaton (it is not winning)."""


def _next_mode(sat: list[bool], mode: int) -> int:
    """Definition 1 item 3 on one state's goal values (as ``synth.next_mode``)."""
    n = len(sat)
    for step in range(1, n + 1):
        p = (mode + step) % n
        if p == mode or not sat[p]:
            return p
    return mode


def recompute_annotation(game: Any, strategy: Strategy) -> Strategy:
    """A copy of ``strategy`` (split by goal mode) with a Definition 1 annotation.

    ``strategy`` should verify with ``annotation=False`` for ``game``; its own
    ``mode``/``rgrad`` are ignored.  Raises AnnotationError when the product
    cannot be ranked (the automaton is not winning); see the module docstring.
    """
    nodes = strategy.nodes
    n_goals = len(game.sys_goals)
    if n_goals == 0:
        raise AnnotationError("the specification has no system goal to annotate")
    n_vars = len(game.variables)
    for i, node in enumerate(nodes):
        if len(node.state) != n_vars:
            raise AnnotationError(
                f"node {strategy.node_name(i)}: state has {len(node.state)} values, expected {n_vars}"
            )
        for j in node.trans:
            if not (isinstance(j, int) and 0 <= j < len(nodes)):
                raise AnnotationError(f"node {strategy.node_name(i)}: successor {j!r} is not a node")
    sys_tables = [_GoalTable(game, g) for g in game.sys_goals]
    env_tables = [_GoalTable(game, g) for g in game.env_goals]
    sat_sys = [[t(n.state) for t in sys_tables] for n in nodes]
    sat_env = [[t(n.state) for t in env_tables] for n in nodes]

    # 1. modes: the product with the goal counter, breadth-first.
    ids: dict[tuple[int, int], int] = {}
    pairs: list[tuple[int, int]] = []
    queue: deque[int] = deque()

    def pid(v: int, m: int) -> int:
        k = ids.get((v, m))
        if k is None:
            k = ids[(v, m)] = len(pairs)
            pairs.append((v, m))
            queue.append(k)
        return k

    initial = [pid(v, 0) for v, n in enumerate(nodes) if n.initial]
    succ: list[list[int]] = []
    while queue:
        k = queue.popleft()
        v, m = pairs[k]
        m2 = _next_mode(sat_sys[v], m) if sat_sys[v][m] else m
        out = [pid(w, m2) for w in nodes[v].trans]
        while len(succ) <= k:
            succ.append([])
        succ[k] = out
    while len(succ) < len(pairs):
        succ.append([])

    # 2. ranks per mode: progress / blocking-j classes (module docstring).
    rank: list[int | None] = [None] * len(pairs)
    preds: list[list[int]] = [[] for _ in pairs]
    for k, out in enumerate(succ):
        for t in out:
            preds[t].append(k)
    for mode in range(n_goals):
        members = [k for k, (v, m) in enumerate(pairs) if m == mode]
        for k in members:
            if sat_sys[pairs[k][0]][mode]:
                rank[k] = 0
        _rank_mode(members, rank, succ, preds, [sat_env[v] for v, _ in pairs], len(env_tables))
        lost = [k for k in members if rank[k] is None]
        if lost:
            shown = ", ".join(strategy.node_name(pairs[k][0]) for k in lost[:5])
            raise AnnotationError(
                f"goal mode {mode}: {len(lost)} node(s) cannot be ranked (input nodes {shown}"
                f"{', ...' if len(lost) > 5 else ''}): from them the automaton has a cycle that "
                f"never satisfies sys goal {mode}"
                + (" yet meets every env goal" if env_tables else "")
                + ", so it is not winning (see `gr1patch verify --no-annotation`)"
            )

    init_set = set(initial)
    out_nodes = [
        Node(tuple(nodes[v].state), m, rank[k], k in init_set, list(succ[k]))
        for k, (v, m) in enumerate(pairs)
    ]
    extra = {key: val for key, val in strategy.extra.items() if key not in ("annotation", "annotation_rule")}
    extra["annotation"] = ANNOTATION_OURS
    extra["annotation_recomputed_from"] = annotation_convention(strategy) or "unknown"
    return Strategy(list(strategy.env), list(strategy.sys), out_nodes, extra)


def _rank_mode(members, rank, succ, preds, sat_env, n_env) -> None:
    """Fill ``rank`` for the unranked ``members`` of one mode, class by class."""
    member = set(members)
    unranked = {k for k in members if rank[k] is None}
    # successors outside the mode only occur out of goal nodes (rank 0)
    pending = {k: sum(1 for t in succ[k] if t in unranked) for k in unranked}
    next_rank = 1

    def assign(cls) -> None:
        nonlocal next_rank
        for k in cls:
            rank[k] = next_rank
            unranked.discard(k)
        for k in cls:
            for p in preds[k]:
                if p in unranked and p in member:
                    pending[p] -= 1
        next_rank += 1

    frontier = [k for k in unranked if pending[k] == 0]
    while unranked:
        if frontier:
            cls = frontier
            assign(cls)
            frontier = sorted({p for k in cls for p in preds[k] if p in unranked and pending[p] == 0})
            continue
        found = None
        for j in range(n_env):
            cand = {k for k in unranked if not sat_env[k][j]}
            # greatest fixpoint: drop nodes with an unranked successor outside cand
            bad = deque(k for k in cand if any(t in unranked and t not in cand for t in succ[k]))
            while bad:
                k = bad.popleft()
                if k not in cand:
                    continue
                cand.discard(k)
                for p in preds[k]:
                    if p in cand:
                        bad.append(p)
            if cand:
                found = sorted(cand)
                break
        if found is None:
            return
        assign(found)
        frontier = sorted(k for k in unranked if pending[k] == 0)
