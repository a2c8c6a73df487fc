"""``gr1patch realizable`` and ``gr1patch synth``: decide a spec, write its strategy."""

from __future__ import annotations

import sys
import time

import click

from gr1patch.compiler.store import load_or_compile, store_dir
from gr1patch.grammar.ast import InitMode
from gr1patch.solver import DEFAULT_MAX_NODES, Stats, StrategyTooLarge, Unrealizable, realizable as decide, synthesize
from gr1patch.solver.formats import WRITERS
from gr1patch.solver.reachability import realizable_reach, synthesize_reach
from gr1patch.solver.verified import record
from gr1patch.solver.verify import verify

from .common import (
    EXIT_NEGATIVE,
    EXIT_OK,
    EXIT_UNREALIZABLE,
    Progress,
    bdd_option,
    check_output_path,
    echo_warnings,
    game_kind_error,
    reorder_option,
    guarded,
    init_option,
    read_input,
    write_output,
)

format_option = click.option(
    "-t",
    "--type",
    "fmt",
    type=click.Choice(sorted(WRITERS)),
    default="json",
    show_default=True,
    help="Output format (gr1c JSON, gr1c aut, Graphviz DOT, plain text).",
)
output_option = click.option(
    "-o", "--output", "output", default=None, metavar="FILE", help="Write here (atomically) instead of stdout."
)
check_option = click.option(
    "--verify", "check", is_flag=True,
    help="Verify the strategy (as gr1patch verify does) before writing it; a later gr1patch patch of "
         "the file then need not check it again.",
)
max_nodes_option = click.option(
    "--max-nodes", type=click.IntRange(min=0), default=DEFAULT_MAX_NODES, show_default=True, metavar="N",
    help="Give up (exit 1) when the strategy automaton would have more than N nodes, before it eats the "
         "machine's memory (a few free env variables make millions); 0: no bound.",
)
verbose_option = click.option(
    "-v", "--verbose", is_flag=True, help="Log fixpoint iterations, Pre calls and time per phase on stderr."
)


def log(verbose: bool, message: str) -> None:
    if verbose:
        click.echo(f"gr1patch: {message}", err=True)


def load_game(spec_path: str, init: InitMode, bdd: str | None, verbose: bool, reach: bool = False):
    """Parse, report warnings, compile, or take all three from the store of
    compiled games (``compiler.store``); (spec, game).  The spec must be a
    GR(1) game, or with ``reach`` a reachability game (``rg``)."""
    t0 = time.perf_counter()
    text, name = read_input(spec_path)
    spec, game, hit = load_or_compile(text, name, init=init, backend=bdd)
    error = game_kind_error(spec, text, reach)
    if error is not None:
        # A traceback holding BDDs can outlive their CUDD manager.
        del game
        raise error
    echo_warnings(spec.warnings)
    t = time.perf_counter() - t0
    if hit:
        log(verbose, f"compiled game read from the store in {t:.3f} s ({game.backend}; {store_dir()})")
    else:
        tm = game.timings
        stored = f", stored {tm['store']:.3f} s" if "store" in tm else ""
        log(verbose, f"parse {tm['parse']:.3f} s, compile {tm['compile']:.3f} s{stored} ({game.backend})")
    return spec, game


def report_unrealizable(game, result) -> None:
    click.echo("Unrealizable.")
    if game.sys_init == game.bdd.false and game.spec.sys_init is not None:
        click.echo("SYSINIT holds in no state within the domains of its variables: "
                   "the system has no initial state to choose.", err=True)
        return
    examples = result.losing_examples(game)
    if examples == [{}]:
        click.echo("No state satisfying the initial conditions is winning.", err=True)
    elif examples:
        what = "initial env valuations" if result.losing_is_env else "initial states"
        click.echo(f"Losing {what} (first {len(examples)}):", err=True)
        for e in examples:
            click.echo("  " + ", ".join(f"{k}={v}" for k, v in e.items()), err=True)


@click.command("realizable")
@click.argument("spec_path", metavar="SPEC")
@init_option
@bdd_option
@reorder_option
@verbose_option
@guarded
def realizable(spec_path: str, init: InitMode, bdd: str | None, verbose: bool) -> None:
    """Decide realizability of SPEC: prints Realizable. (exit 0) or Unrealizable. (exit 3)."""
    sys.exit(solve(spec_path, None, None, init, bdd, verbose))


@click.command("synth")
@click.argument("spec_path", metavar="SPEC")
@format_option
@output_option
@init_option
@bdd_option
@reorder_option
@verbose_option
@check_option
@max_nodes_option
@guarded
def synth(spec_path: str, fmt: str, output: str | None, init: InitMode, bdd: str | None, verbose: bool,
          check: bool, max_nodes: int) -> None:
    """Synthesize a winning strategy for SPEC, annotated with goal mode and reach annotation.

    Exit 0 with the strategy (JSON by default, like gr1c), 3 if SPEC is
    unrealizable (the losing initial valuations are listed on stderr), 1
    if the strategy would have more than --max-nodes nodes.
    """
    sys.exit(solve(spec_path, fmt, output, init, bdd, verbose, check=check, max_nodes=max_nodes))


def solve(spec_path: str, fmt: str | None, output: str | None, init: InitMode, bdd: str | None,
          verbose: bool, reach: bool = False, check: bool = False, max_nodes: int = 0) -> int:
    """``realizable`` (``fmt`` None), ``synth``, and with ``reach`` ``rg``:
    the exit code.  In its own frame so that no BDD outlives the command in
    a traceback (CUDD complains when its manager is collected before its
    nodes).  ``max_nodes``: the bound on the strategy's nodes, 0 none."""
    check_output_path(output)
    spec, game = load_game(spec_path, init, bdd, verbose, reach=reach)
    decide_game = realizable_reach if reach else decide
    synthesize_game = synthesize_reach if reach else synthesize
    synthesis = None
    t0 = time.perf_counter()
    if fmt is None:
        with Progress() as progress:
            stats = Stats(progress=progress)
            result = decide_game(game, init, stats=stats)
        log(verbose, f"winning set {time.perf_counter() - t0:.3f} s; {stats.summary()}")
    else:
        try:
            with Progress() as progress:
                stats = Stats(progress=progress)
                synthesis = synthesize_game(game, init, stats=stats, max_nodes=max_nodes or None)
        except Unrealizable as e:
            log(verbose, stats.summary())
            result = e.result
        except StrategyTooLarge as e:
            click.echo(f"gr1patch: error: {spec.file}: {e}.  {spec.file} is realizable "
                       f"(gr1patch {'rg -r' if reach else 'realizable'} decides it without building the "
                       f"strategy); --max-nodes {e.max_nodes * 10} or --max-nodes 0 lifts the bound.", err=True)
            return EXIT_NEGATIVE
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
        return EXIT_OK
    if check:
        t1 = time.perf_counter()
        with Progress() as progress:
            outcome = verify(game, synthesis.strategy, init=init, reach=reach, progress=progress)
        log(verbose, f"verify: {'ok' if outcome.ok else 'FAILED'}; {time.perf_counter() - t1:.3f} s")
        if not outcome.ok:
            click.echo("gr1patch: internal error: the synthesized strategy does not verify:", err=True)
            click.echo(outcome.report(synthesis.strategy), err=True)
            return EXIT_NEGATIVE
    out = WRITERS[fmt](synthesis.strategy)
    write_output(out, output)
    if check and not reach and fmt in ("json", "aut"):
        record(game, init, out)  # gr1patch patch need not check this file again
    return EXIT_OK
