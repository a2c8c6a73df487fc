"""Strategy synthesis: an explicit automaton with a Definition 1 reach annotation.

Nodes are unique (state, mode) pairs, built breadth-first from the initial
nodes; node ids are 0..N-1 in that order.  For every node and every env
move allowed by ENVTRANS there is exactly one successor.

The reach annotation (``rgrad``) of a state for goal i comes from the
goal's iterates at the final Z (paper, Remark 2), refined within a level
because the level index alone is not a Definition 1 annotation when there
are env goals:

- rank 0: the state satisfies J_i^s (Definition 1, item 1);
- level k "progress": states of Y_i^k \\ Y_i^{k-1} that can move into
  Y_i^{k-1} now (``live`` of the iteration);
- level k "blocking j": the remaining states of X_i^{k,j}; they violate
  J_j^e and can stay inside X_i^{k,j}; blocking j gets a higher rank than
  blocking j' < j.

Ranks are numbered consecutively over the non-empty classes in the order
(level 1 progress, level 1 blocking 0, ..., level 2 progress, ...).  The
strategy always moves to a successor of least rank.  From a progress state
that is strictly lower; from a blocking-j state it is either lower or again
blocking j, and then both states violate J_j^e (Definition 1, item 2a) and
the rank does not increase.  At a goal state (rank 0) the mode advances to
the next goal the state does not satisfy (Definition 1, item 3: possibly
past several goals satisfied at once).

This differs from gr1c's own files (see README): gr1c tests the goal at an
edge's target, annotates the target for the next unsatisfied goal, and uses
the plain sublevel index with 0 only where every goal holds.
"""

from __future__ import annotations

import time
from collections import deque
from dataclasses import dataclass, field
from typing import Any, Callable

from gr1patch.compiler import Game, and_exists
from gr1patch.compiler.bdd import set_reordering
from gr1patch.grammar.ast import InitMode

from .automaton import Node, Strategy
from .formats import ANNOTATION_OURS
from .fixpoint import GoalIterates, Stats, env_goals_or_true
from .realizability import Realizability, one_side_mode, realizable

ANNOTATION = (
    "gr1patch reach annotation (Definition 1 of Livingston et al.): rgrad == 0 "
    "iff the state satisfies system goal `mode`; along every edge from rgrad > 0 "
    "the mode is kept and rgrad strictly decreases, or both states violate a "
    "common env goal; from rgrad == 0 the mode advances past the goals the "
    "state satisfies"
)


class Unrealizable(Exception):
    """Synthesis asked of an unrealizable game; carries the verdict."""

    def __init__(self, result: Realizability):
        self.result = result
        super().__init__("Unrealizable.")


#: Default bound on the nodes of a synthesized strategy (``max_nodes``): a
#: few free env variables make an automaton of millions of nodes, which
#: takes gigabytes long before it is written, while realizability stays
#: instant.  The largest strategies of the benchmarks have about 70,000.
DEFAULT_MAX_NODES = 1_000_000


class StrategyTooLarge(Exception):
    """The strategy automaton would have more than ``max_nodes`` nodes;
    raised before it is built when a count shows it (initial nodes, env
    moves from one state), else as soon as the count passes the bound."""

    def __init__(self, max_nodes: int, why: str):
        self.max_nodes = max_nodes
        super().__init__(f"the strategy automaton would have more than {max_nodes:,} nodes ({why})")


@dataclass
class Ranking:
    """Cumulative rank sets of one goal: ``upto[r]`` = states of rank <= r."""

    upto: list[Any]
    upto_primed: list[Any] = field(default_factory=list)

    def rank_of(self, game: Game, cube: Any) -> int:
        """Least r with the state cube inside ``upto[r]``."""
        return _least(len(self.upto), lambda r: (cube & self.upto[r]) != game.bdd.false)


def _least(n: int, ok: Callable[[int], bool]) -> int:
    """Least r in 0..n-1 with ok(r), for monotone ok; ok(n-1) must hold."""
    lo, hi = 0, n - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if ok(mid):
            hi = mid
        else:
            lo = mid + 1
    return lo


def ranking(game: Game, z: Any, goal: Any, it: GoalIterates) -> Ranking:
    """The rank classes of one goal (see module docstring), cumulatively."""
    bdd = game.bdd
    env_goals = env_goals_or_true(game)
    done = goal & z
    upto = [done]
    for k, y in enumerate(it.y):
        level = y & ~done
        if level == bdd.false:
            continue
        progress = level & it.live[k]
        if progress != bdd.false:
            done = done | progress
            upto.append(done)
        for j, _ in enumerate(env_goals):
            blocking = it.x[k][j] & ~done
            if blocking != bdd.false:
                done = done | blocking
                upto.append(done)
    return Ranking(upto, [game.prime(u) for u in upto])


def next_mode(game: Game, state_cube: Any, mode: int) -> int:
    """Definition 1 item 3: the first goal after ``mode`` the state does not satisfy."""
    n = len(game.sys_goals)
    for step in range(1, n + 1):
        p = (mode + step) % n
        if p == mode or (state_cube & game.sys_goals[p]) == game.bdd.false:
            return p
    return mode


@dataclass
class SynthesisResult:
    strategy: Strategy
    realizability: Realizability
    stats: Stats
    timings: dict[str, float]


def strategy_variables(game: Game) -> tuple[list, list]:
    def decl(v):
        return (v.name, None if v.is_bool else (v.low, v.high))

    return [decl(v) for v in game.env_vars], [decl(v) for v in game.sys_vars]


def initial_states(game: Game, real: Realizability, rank0: Ranking,
                   max_nodes: int | None = None) -> list[tuple[int, ...]]:
    """The states of the initial nodes (mode 0), per the init
    interpretation; ``StrategyTooLarge`` if they are more than ``max_nodes``."""
    bdd, z = game.bdd, real.win.z
    if max_nodes is not None:
        n = count_initial(game, real)
        if n > max_nodes:
            raise StrategyTooLarge(max_nodes, f"{n:,} initial nodes")
    if real.init == InitMode.ALL_ENV_EXIST_SYS_INIT:
        out = []
        for a in bdd.pick_iter(real.required, care_vars=game.x_bits):
            env = game.decode_env(a)
            choices = game.env_cube(env) & game.sys_init & z
            best = _least(len(rank0.upto), lambda r: (choices & rank0.upto[r]) != bdd.false)
            pick = bdd.pick(choices & rank0.upto[best], care_vars=game.x_bits + game.y_bits)
            out.append(game.decode(pick))
        return sorted(out)
    if real.init == InitMode.ONE_SIDE_INIT and one_side_mode(game) == "sys":
        choices = real.required & z
        best = _least(len(rank0.upto), lambda r: (choices & rank0.upto[r]) != bdd.false)
        return [game.decode(bdd.pick(choices & rank0.upto[best], care_vars=game.x_bits + game.y_bits))]
    return sorted(game.states(real.required))


def count_initial(game: Game, real: Realizability) -> int:
    """How many initial nodes ``initial_states`` makes (one per initial env
    valuation under ALL_ENV_EXIST_SYS_INIT), counted without them."""
    bdd = game.bdd
    if real.init == InitMode.ALL_ENV_EXIST_SYS_INIT:
        env = bdd.exist(game.y_bits, real.required & game.care)
        return int(round(bdd.count(env, nvars=len(game.x_bits)))) if game.x_bits else int(env != bdd.false)
    if real.init == InitMode.ONE_SIDE_INIT and one_side_mode(game) == "sys":
        return 1
    return game.count(real.required)


def synthesize(
    game: Game,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    stats: Stats | None = None,
    real: Realizability | None = None,
    max_nodes: int | None = DEFAULT_MAX_NODES,
) -> SynthesisResult:
    """A winning strategy automaton with reach annotation; raises
    Unrealizable, or StrategyTooLarge past ``max_nodes`` nodes (None: no
    bound)."""
    stats = stats if stats is not None else Stats()
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if real is None:
        real = realizable(game, init, stats=stats)
    timings["winning set"] = time.perf_counter() - t0
    if not real.realizable:
        raise Unrealizable(real)
    t1 = time.perf_counter()
    z = real.win.z
    ranks = [ranking(game, z, g, it) for g, it in zip(game.sys_goals, real.win.goals)]
    strategy = build_automaton(game, ranks, initial_states(game, real, ranks[0], max_nodes),
                               progress=stats.progress, max_nodes=max_nodes)
    strategy.extra["init"] = real.init.value
    timings["automaton"] = time.perf_counter() - t1
    return SynthesisResult(strategy, real, stats, timings)


#: Least limit from which ``_least_rank_moves`` gallops down before bisecting.
GALLOP_FROM = 16


def _least_rank_moves(game: Game, moves: Any, target: list[Any], limit: int,
                      env_moves: Any) -> tuple[Any, list[tuple[int, Any]]]:
    """(the moves of ``moves`` (over env', sys') into the least rank reachable
    per env move, [(r, the env moves whose least rank is r)]); (False, [])
    when some env move of ``env_moves`` has no move into ``target[limit]``.

    For every env move the least r <= ``limit`` with a sys move into
    ``target[r]`` is found on the monotone sets ``E(r) = exists sys'. moves
    & target[r]`` by bisecting the intervals over which E grows, so only
    the ranks where E grows are pinned down and the cost is per node (a few
    relational products), not per env move.  From a node's own rank (the
    limit of a non-goal node) the least ranks mostly lie a few ranks below
    it, so with a limit of at least ``GALLOP_FROM`` below the top rank the
    search first gallops down (r = limit - 1, limit - 3, limit - 7, ...)
    until E is empty.  Products per node, bisection alone -> this rule: an
    open 128x128 gridworld 11.5 -> 6.9, gr1c's ``jit/2trolls`` 9.2 -> 6.7,
    ``jit/1troll`` 7.9 -> 6.5, arbiter(10) 5.3 -> 5.3, lift(10) 3.5 -> 3.5
    (galloping always: 6.4 and 3.9 on the last two).  The ranks found are
    the same.  ``E(limit)`` must cover ``env_moves``.
    """
    bdd = game.bdd
    false = bdd.false
    yp = game.yp_bits
    cache: dict[int, Any] = {}

    def e(r: int) -> Any:
        u = cache.get(r)
        if u is None:
            u = cache[r] = and_exists(bdd, moves, target[r], yp)
        return u

    best = false
    classes: list[tuple[int, Any]] = []
    top = e(limit)
    if (env_moves & ~top) != false:
        return false, classes
    # (lo, E(lo), hi, E(hi)): the env moves first covered in lo < r <= hi
    # are E(hi) & ~E(lo); lo == -1 stands for "nothing covered".
    stack: list[tuple[int, Any, int, Any]] = []
    if limit < GALLOP_FROM or limit == len(target) - 1:
        stack.append((-1, false, limit, top))
    else:
        hi, ehi, step = limit, top, 1
        while ehi != false:
            lo = hi - step
            elo = e(lo) if lo >= 0 else false
            stack.append((max(lo, -1), elo, hi, ehi))
            hi, ehi, step = lo, elo, 2 * step
    while stack:
        lo, elo, hi, ehi = stack.pop()
        if elo == ehi:
            continue
        if hi - lo == 1:
            first = ehi & ~elo
            best |= target[hi] & first
            classes.append((hi, first))
            continue
        mid = (lo + hi) // 2
        emid = e(mid)
        stack.append((mid, emid, hi, ehi))
        stack.append((lo, elo, mid, emid))
    return moves & best, classes


def build_automaton(
    game: Game,
    ranks: list[Ranking],
    initial: list[tuple[int, ...]],
    reach: bool = False,
    progress: Callable[[Callable[[], str]], None] | None = None,
    max_nodes: int | None = None,
) -> Strategy:
    """Breadth-first construction from initial states (mode 0), least-rank moves.

    Per node, symbolically: the env moves (cofactor of ENVTRANS), the least
    rank each env move can reach (``_least_rank_moves``), among those moves
    the ones into a state that already has a node with that mode (gr1c's
    trick for smaller automata), then one sys move per env move (the
    lexicographically least sys bits); the successors are then enumerated
    at once.  Deterministic: it depends only on the game and ``initial``.
    ``reach``: a reachability game (one goal), whose goal nodes end the
    play and get no successors.  ``progress`` (see ``Stats``) is called
    every 64 nodes.  ``max_nodes``: ``StrategyTooLarge`` as soon as a node
    has more env moves, or the automaton more nodes.
    """
    bdd = game.bdd
    false = bdd.false
    env, sys = strategy_variables(game)
    strategy = Strategy(env, sys, extra={"annotation": ANNOTATION_OURS, "annotation_rule": ANNOTATION})
    ids: dict[tuple[tuple[int, ...], int], int] = {}
    queue: deque[int] = deque()
    reorder = bdd.configure()["reordering"]
    set_reordering(bdd, False)
    choose = game.successor_chooser()
    # Per mode, the primed states that have a node of that mode.
    known = [false] * len(ranks)
    # The env moves from a state depend only on the current bits ENVTRANS
    # reads (on gridworlds, the obstacle's): one cofactor per their values.
    env_bits = sorted(bdd.support(game.env_trans) & set(game.x_bits + game.y_bits))
    env_cofactors: dict[tuple[bool, ...], Any] = {}

    def node_for(state: tuple[int, ...], mode: int, classes: list[tuple[int, Any]] | None = None) -> int:
        """The node of (state, mode), made if new.  ``classes``: those of the
        ``_least_rank_moves`` that chose ``state`` as a successor, where its
        rank is the r of its env move's class (it lies in ``target[r]``, and
        no move for that env move reaches rank r - 1), which saves the
        bisection of ``rank_of``."""
        key = (state, mode)
        i = ids.get(key)
        if i is None:
            i = len(strategy.nodes)
            if max_nodes is not None and i >= max_nodes:
                raise StrategyTooLarge(max_nodes, f"{i:,} made, {len(queue):,} of them still to expand")
            ids[key] = i
            primed = game.state_cube(state, primed=True)
            if classes is None:
                rgrad = ranks[mode].rank_of(game, game.state_cube(state))
            elif len(classes) == 1:
                rgrad = classes[0][0]
            else:
                rgrad = next(r for r, env in classes if (primed & env) != false)
            strategy.nodes.append(Node(state, mode, rgrad, False))
            known[mode] = known[mode] | primed
            queue.append(i)
        return i

    try:
        for s in initial:
            strategy.nodes[node_for(s, 0)].initial = True

        def status() -> str:
            return f"automaton: {len(strategy.nodes)} nodes, {len(queue)} to expand"

        while queue:
            i = queue.popleft()
            if progress is not None and i % 64 == 0:
                progress(status)
            node = strategy.nodes[i]
            assign = game.state_assignment(node.state)
            mode = node.mode
            if node.rgrad == 0 and reach:
                continue
            if node.rgrad == 0:
                mode = next_mode(game, bdd.cube(assign), node.mode)
            target = ranks[mode].upto_primed
            # Least-rank successors: a goal state may move anywhere in Z; any
            # other state never needs more than its own rank.
            limit = len(target) - 1 if node.rgrad == 0 or mode != node.mode else node.rgrad
            env_key = tuple([assign[b] for b in env_bits])
            env_moves = env_cofactors.get(env_key)
            if env_moves is None:
                env_moves = env_cofactors[env_key] = game.restrict(game.env_trans, assign)
                if max_nodes is not None:
                    n = int(round(bdd.count(env_moves, nvars=len(game.xp_bits))))
                    if n > max_nodes:
                        # (one successor per env move: enumerating them is the blow-up)
                        at = ", ".join(f"{k}={v}" for k, v in zip(game.state_names(), node.state))
                        raise StrategyTooLarge(max_nodes, f"the environment has {n:,} moves from {at}")
            if env_moves == false:
                continue  # the environment has no legal move: no successors
            moves = env_moves & game.restrict(game.sys_trans, assign)
            good, classes = _least_rank_moves(game, moves, target, limit, env_moves)
            if good == false:
                raise AssertionError(
                    f"internal error: no winning move from state {node.state} (mode {mode}) "
                    "for some env move"
                )
            succ = choose(good, good & known[mode])
            succ.sort()
            node.trans = [node_for(s, mode, classes) for s in succ]
    finally:
        choose.clear()
        set_reordering(bdd, reorder)
    return strategy
