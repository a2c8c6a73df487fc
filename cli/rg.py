"""``gr1patch rg``: solve a reachability game (gr1c's ``rg``), write its strategy."""

from __future__ import annotations

import sys
import time

import click

from gr1patch.grammar.ast import InitMode
from gr1patch.solver import Stats, Unrealizable
from gr1patch.solver.formats import WRITERS
from gr1patch.solver.reachability import realizable_reach, synthesize_reach

from .common import (
    EXIT_OK,
    EXIT_UNREALIZABLE,
    Progress,
    bdd_option,
    guarded,
    init_option,
    reorder_option,
    write_output,
)
from .synth import format_option, load_game, log, output_option, report_unrealizable, verbose_option


@click.command("rg")
@click.argument("spec_path", metavar="SPEC")
@format_option
@output_option
@click.option("-r", "--realizable", "only_decide", is_flag=True,
              help="Only decide: print Realizable. (exit 0) or Unrealizable. (exit 3).")
@init_option
@bdd_option
@reorder_option
@verbose_option
@guarded
def rg(spec_path: str, fmt: str, output: str | None, only_decide: bool, init: InitMode,
       bdd: str | None, verbose: bool) -> None:
    """Solve the reachability game SPEC: reach the state set of SYSGOAL: <> f once.

    With no SYSGOAL the system must leave the environment without a legal
    move.  Either way it also wins a play that keeps the environment from
    one of its ENVGOAL []<> goals forever.  Exit 0 with the strategy (JSON
    by default; a node where the goal holds ends the play and has no
    successors), 3 if unrealizable (losing initial valuations on stderr),
    2 on bad input, a GR(1) spec included (use synth).
    """
    sys.exit(_run(spec_path, fmt, output, only_decide, init, bdd, verbose))


def _run(spec_path: str, fmt: str, output: str | None, only_decide: bool, init: InitMode,
         bdd: str | None, verbose: bool) -> int:
    """The command's work; returns the exit code.  In its own frame so that
    no BDD outlives the command in a traceback (CUDD complains when its
    manager is collected before its nodes)."""
    spec, game = load_game(spec_path, init, bdd, verbose, reach=True)
    synthesis = None
    if only_decide:
        t0 = time.perf_counter()
        with Progress() as progress:
            stats = Stats(progress=progress)
            result = realizable_reach(game, init, stats)
        log(verbose, f"winning set {time.perf_counter() - t0:.3f} s; {stats.summary()}")
    else:
        try:
            with Progress() as progress:
                stats = Stats(progress=progress)
                synthesis = synthesize_reach(game, init, stats)
        except Unrealizable as e:
            log(verbose, stats.summary())
            result = e.result
        else:
            result = synthesis.realizability
            phases = ", ".join(f"{k} {v:.3f} s" for k, v in synthesis.timings.items())
            log(verbose, f"{phases}; {stats.summary()}; {len(synthesis.strategy.nodes)} nodes")
    for w in result.warnings:
        click.echo(f"{spec.file}: warning: {w}", err=True)
    if not result.realizable:
        report_unrealizable(game, result)
        return EXIT_UNREALIZABLE
    if synthesis is None:
        click.echo("Realizable.")
    else:
        write_output(WRITERS[fmt](synthesis.strategy), output)
    return EXIT_OK
