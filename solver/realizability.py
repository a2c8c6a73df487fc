"""Realizability under gr1c's three interpretations of the initial conditions.

FORMATS.md, "Initial conditions":

- ``ALL_ENV_EXIST_SYS_INIT`` (default): for every env valuation satisfying
  ENVINIT the system picks a sys valuation satisfying SYSINIT that is
  winning.  A satisfiable ENVINIT with an unsatisfiable SYSINIT is
  unrealizable (gr1c says realizable and then fails to synthesize).
- ``ALL_INIT``: every state satisfying ENVINIT & SYSINIT is winning.
- ``ONE_SIDE_INIT``: ``ENVINIT: f`` alone means every state satisfying f
  is possible initially; ``SYSINIT: f`` alone means the system chooses one
  state satisfying f; both empty means every state.

No initial state at all (unsatisfiable ENVINIT, or no state satisfying
both under ``ALL_INIT``) is vacuously realizable, with a warning.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from gr1patch.compiler import Game
from gr1patch.grammar.ast import InitMode

from .fixpoint import Stats, WinningSet, winning_set


@dataclass
class Realizability:
    realizable: bool
    init: InitMode
    win: WinningSet
    # What must be won: env valuations (default) or states (otherwise).
    required: Any
    # Part of ``required`` that loses.
    losing: Any
    # ENV-only valuations (default mode) or full states (other modes)?
    losing_is_env: bool
    vacuous: bool = False
    warnings: list[str] = field(default_factory=list)

    def losing_examples(self, game: Game, limit: int = 10) -> list[dict[str, int]]:
        """Up to ``limit`` losing initial valuations, by variable name."""
        out = []
        if self.losing_is_env:
            names = [v.name for v in game.env_vars]
            for a in game.bdd.pick_iter(self.losing, care_vars=game.x_bits):
                out.append(dict(zip(names, game.decode_env(a))))
                if len(out) >= limit:
                    break
        else:
            names = game.state_names()
            for s in game.states(self.losing):
                out.append(dict(zip(names, s)))
                if len(out) >= limit:
                    break
        return out


def one_side_mode(game: Game) -> str:
    """Which side ONE_SIDE_INIT reads: "env" (every state of ENVINIT) or "sys"."""
    return "sys" if game.spec.sys_init is not None and game.spec.env_init is None else "env"


def realizable(
    game: Game,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
    win: WinningSet | None = None,
    stats: Stats | None = None,
) -> Realizability:
    """Decide realizability of ``game`` under the init interpretation ``init``."""
    if win is None:
        win = winning_set(game, stats)
    bdd, z = game.bdd, win.z
    if init == InitMode.ALL_ENV_EXIST_SYS_INIT:
        env_init = bdd.exist(game.y_bits, game.env_init & game.care)
        winning_env = bdd.exist(game.y_bits, game.sys_init & game.env_init & z)
        losing = env_init & ~winning_env
        r = Realizability(losing == bdd.false, init, win, env_init, losing, True)
        r.vacuous = env_init == bdd.false
    elif init == InitMode.ONE_SIDE_INIT and one_side_mode(game) == "sys":
        start = game.sys_init & game.care
        ok = (start & z) != bdd.false
        r = Realizability(ok, init, win, start, bdd.false if ok else start, False)
    else:
        start = game.env_init & game.sys_init & game.care
        losing = start & ~z
        r = Realizability(losing == bdd.false, init, win, start, losing, False)
        r.vacuous = start == bdd.false
    if r.vacuous:
        r.warnings.append(
            "no initial state satisfies the initial conditions: the specification "
            "is vacuously realizable and the strategy is empty"
        )
    return r
