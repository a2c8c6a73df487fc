"""Reachability games (gr1c's ``rg``): reach the goal once, or keep the environment from its goals.

A spec whose SYSGOAL is ``<> f`` (FORMATS.md, section 1) asks the system to
reach a state satisfying ``f`` once; with no SYSGOAL at all, ``f`` is False
and the system can win only by leaving the environment without a legal
move or by keeping it, forever, from one of its ``[]<>`` goals.  So a play
is won when it reaches ``f``, when the environment has no move (a finite
play), or when it is infinite and violates some env goal.  The winning set
is the one-goal row of eq. (3) without the outer greatest fixpoint:

    W = mu Y. \\/_j nu X. f | Pre(Y) | (!J_j^e & Pre(X))

(``reach_iterates`` with target ``f`` and top "every state").  The initial
conditions are read as for GR(1) games (``realizability``).

The strategy automaton is built as for GR(1) (``synth.build_automaton``):
one goal, mode 0 on every node, the reach annotation of Definition 1 from
the iterates (``rgrad == 0`` exactly at goal states), and a goal node has
no successors: the play is won there, and the system need not even have a
legal move left.  ``verify(..., reach=True)`` checks exactly that.
"""

from __future__ import annotations

import time
from typing import Any

from gr1patch.compiler import Game, reach_game
from gr1patch.grammar.ast import InitMode

from .fixpoint import Stats, WinningSet, env_goals_or_true, pre, reach_iterates
from .formats import GAME_REACHABILITY
from .realizability import Realizability, realizable
from .synth import DEFAULT_MAX_NODES, SynthesisResult, Unrealizable, build_automaton, initial_states, ranking

ANNOTATION = (
    "gr1patch reach annotation of a reachability game (Definition 1 of Livingston et al., "
    "one goal): rgrad == 0 iff the state satisfies the goal, and such a node ends the play "
    "(no successors); along every edge rgrad strictly decreases, or both states violate a "
    "common env goal"
)


def reach_winning_set(game: Game, stats: Stats | None = None) -> WinningSet:
    """W = mu Y. \\/_j nu X. f | Pre(Y) | (!J_j^e & Pre(X)), with its iterates.

    ``game`` is a reach game (``reach_game``); the WinningSet's ``z`` is W
    and its one goal's iterates give the ranking.
    """
    stats = stats if stats is not None else Stats()
    stats.z_iterations += 1
    it = reach_iterates(
        game.bdd,
        lambda u: pre(game, u, stats),
        game.sys_goals[0],
        env_goals_or_true(game),
        game.care,
        stats=stats,
    )
    return WinningSet(it.y[-1] if it.y else game.bdd.false, [it], stats)


def realizable_reach(
    game: Game,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    stats: Stats | None = None,
) -> Realizability:
    """Decide the reachability game of ``game`` under the init interpretation ``init``."""
    rgame = reach_game(game)
    return realizable(rgame, init, win=reach_winning_set(rgame, stats))


def synthesize_reach(
    game: Game,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    stats: Stats | None = None,
    real: Realizability | None = None,
    max_nodes: int | None = DEFAULT_MAX_NODES,
) -> SynthesisResult:
    """A winning strategy of the reachability game, goal nodes terminal;
    raises Unrealizable, or StrategyTooLarge past ``max_nodes`` nodes.
    ``real``: the verdict of ``realizable_reach``, if already decided."""
    stats = stats if stats is not None else Stats()
    rgame = reach_game(game)
    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    if real is None:
        real = realizable(rgame, init, win=reach_winning_set(rgame, stats))
    timings["winning set"] = time.perf_counter() - t0
    if not real.realizable:
        raise Unrealizable(real)
    t1 = time.perf_counter()
    ranks = [ranking(rgame, real.win.z, rgame.sys_goals[0], real.win.goals[0])]
    strategy = build_automaton(
        rgame, ranks, initial_states(rgame, real, ranks[0], max_nodes), reach=True, progress=stats.progress,
        max_nodes=max_nodes,
    )
    strategy.extra["init"] = real.init.value
    strategy.extra["game"] = GAME_REACHABILITY
    strategy.extra["annotation_rule"] = ANNOTATION
    timings["automaton"] = time.perf_counter() - t1
    return SynthesisResult(strategy, real, stats, timings)


def is_reach_strategy(strategy: Any) -> bool:
    """Whether the strategy says it solves a reachability game (our JSON's ``extra``)."""
    return strategy.extra.get("game") == GAME_REACHABILITY
