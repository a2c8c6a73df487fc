"""Controllable predecessor and the GR(1) winning set, returning its iterates.

``pre`` is eq. (2) of the paper; ``winning_set`` is the three-nested
fixpoint of Piterman, Pnueli and Sa'ar (2006), eq. (3) of the paper:

    nu Z. /\\_i mu Y. \\/_j nu X. (J_i^s & Pre(Z)) | Pre(Y) | (!J_j^e & Pre(X))

It returns, for the final Z, every goal's sublevel sets Y_i^1 ⊆ Y_i^2 ⊆ ...
and the X sets of every (i, k, j): strategy extraction and the reach
annotation are read off them (paper, Remark 2), and so is patching.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable

from gr1patch.compiler import Game, and_exists


@dataclass
class Stats:
    """Counters for ``-v``: Pre calls and their time, fixpoint iterations.

    ``progress``, if set, is called once per Y iteration with a message
    maker (evaluated only when shown: cli.common.Progress) that reports
    ``summary``.
    """

    pre_calls: int = 0
    pre_time: float = 0.0
    z_iterations: int = 0
    y_iterations: int = 0
    x_iterations: int = 0
    progress: Callable[[Callable[[], str]], None] | None = field(default=None, repr=False, compare=False)

    def summary(self) -> str:
        return (
            f"Z iterations {self.z_iterations}, Y iterations {self.y_iterations}, "
            f"X iterations {self.x_iterations}, Pre calls {self.pre_calls} "
            f"({self.pre_time:.3f} s)"
        )


def pre(game: Game, target: Any, stats: Stats | None = None) -> Any:
    """Pre(X) = forall env' . (rho_e -> exists sys' . (rho_s & X')), eq. (2).

    A state from which the environment has no legal move is in Pre(X) for
    every X (the system wins there).  The result lies inside the domain.
    """
    t0 = time.perf_counter() if stats is not None else 0.0
    bdd = game.bdd
    sys_can = and_exists(bdd, game.sys_trans, game.prime(target), game.yp_bits)
    env_escapes = and_exists(bdd, game.env_trans, ~sys_can, game.xp_bits)
    result = ~env_escapes & game.care
    if stats is not None:
        stats.pre_calls += 1
        stats.pre_time += time.perf_counter() - t0
    return result


@dataclass
class GoalIterates:
    """The iterates of goal i at the final Z.

    ``y[k]`` is Y_i^{k+1} (``y[-1]`` equals Z); ``x[k][j]`` is the X set of
    env goal j in that iteration; ``live[k]`` is the set that can progress
    now, ``(J_i & Pre(Z)) | Pre(Y_i^k)``.
    """

    y: list[Any] = field(default_factory=list)
    x: list[list[Any]] = field(default_factory=list)
    live: list[Any] = field(default_factory=list)


@dataclass
class WinningSet:
    z: Any
    goals: list[GoalIterates]
    stats: Stats


def env_goals_or_true(game: Game) -> list[Any]:
    """The env goals; no env goal counts as one goal that always holds."""
    return game.env_goals if game.env_goals else [game.care]


def reach_iterates(
    bdd: Any,
    pre_of: Callable[[Any], Any],
    target: Any,
    env_goals: list[Any],
    top: Any,
    region: Any = None,
    stats: Stats | None = None,
    start: GoalIterates | None = None,
) -> GoalIterates:
    """mu Y. \\/_j nu X. target | (Pre(Y) & R) | (!J_j^e & Pre(X) & R), with iterates.

    One row of eq. (3) when ``target`` is ``J_i & Pre(Z)``, ``top`` is Z and
    there is no region R; the local formula eq. (7), ``Local(B, N)``, when
    ``target`` is B and R is N.  Each X starts from ``top`` (a greatest
    fixpoint).

    ``start``: the iterates of a smaller instance (target and region each
    contained in these), whose fixpoint Y0 lies below this one's with
    F(Y0) >= Y0 by monotonicity, so the iteration continues from Y0, and
    its iterates, prefixed to the new ones, still read as a ranking (every
    earlier level's moves are moves of this game too).
    """
    it = GoalIterates()
    y = bdd.false
    if start is not None and start.y:
        it = GoalIterates(list(start.y), [list(xs) for xs in start.x], list(start.live))
        y = start.y[-1]
    guards = [~jg if region is None else ~jg & region for jg in env_goals]
    # Every X iteration starts from ``top``: its Pre is computed once.
    pre_top = None
    while True:
        if stats is not None:
            stats.y_iterations += 1
            if stats.progress is not None:
                stats.progress(lambda: "winning set: " + stats.summary())
        progress = pre_of(y)
        live = target | (progress if region is None else progress & region)
        xs = []
        y_new = bdd.false
        for guard in guards:
            x = top
            while True:
                if stats is not None:
                    stats.x_iterations += 1
                if x is top:
                    if pre_top is None:
                        pre_top = pre_of(top)
                    x_new = live | (guard & pre_top)
                else:
                    x_new = live | (guard & pre_of(x))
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


def _goal_iterates(game: Game, z: Any, goal: Any, stats: Stats) -> GoalIterates:
    """mu Y. \\/_j nu X. (goal & Pre(Z)) | Pre(Y) | (!J_j^e & Pre(X)), with iterates."""
    return reach_iterates(
        game.bdd,
        lambda u: pre(game, u, stats),
        goal & pre(game, z, stats),
        env_goals_or_true(game),
        z,
        stats=stats,
    )


def winning_set(game: Game, stats: Stats | None = None) -> WinningSet:
    """The GR(1) winning set and, for the final Z, every goal's iterates."""
    stats = stats if stats is not None else Stats()
    z = game.care
    while True:
        stats.z_iterations += 1
        z_old = z
        goals = []
        for goal in game.sys_goals:
            it = _goal_iterates(game, z, goal, stats)
            z = it.y[-1] if it.y else game.bdd.false
            goals.append(it)
        if z == z_old:
            return WinningSet(z, goals, stats)
