"""``gr1patch patch``: repair a strategy locally after game edge changes."""

from __future__ import annotations

import json
import sys
import time

import click

from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import InitMode
from gr1patch.solver.formats import WRITERS, annotation_convention, check_variables, read_strategy
from gr1patch.solver.patch import PatchError, patch as patch_strategy
from gr1patch.solver.verify import verify

from .common import EXIT_NEGATIVE, bdd_option, guarded, init_option, read_input, write_output
from .synth import format_option, load_game, log, verbose_option


@click.command("patch")
@click.argument("spec_path", metavar="SPEC")
@click.option("-a", "strategy_path", required=True, metavar="STRATEGY", help="Nominal strategy (JSON or aut) for SPEC.")
@click.option("-e", "edc_path", required=True, metavar="CHANGES.edc", help="Edge changes and neighbourhood N.")
@format_option
@click.option("-o", "--output", "output", default=None, metavar="FILE", help="Write here (atomically) instead of stdout.")
@init_option
@bdd_option
@verbose_option
@click.option("--max-grow", "max_grow", type=click.IntRange(min=0), default=None,
              help="Growth steps of N allowed when a local problem is lost (default: until N stops growing).")
@click.option("--report", "report_path", default=None, metavar="FILE.json", help="Write the patch report as JSON.")
@click.option("--no-verify", "no_verify", is_flag=True,
              help="Skip the check of the input strategy against SPEC (the result is always verified).")
@guarded
def patch(spec_path: str, strategy_path: str, edc_path: str, fmt: str, output: str | None, init: InitMode,
          bdd: str | None, verbose: bool, max_grow: int | None, report_path: str | None, no_verify: bool) -> None:
    """Patch STRATEGY for SPEC to the game changed by CHANGES.edc (paper, Algorithms 1-2).

    Only the part of the strategy around the change is re-solved, with the
    local mu-calculus formula of the paper; N grows when the local problem
    is lost there.  The result is verified before it is written.  Exit 0
    with the patched strategy, 1 if no patch exists (the message names the
    goal mode and why), 2 on bad input.
    """
    t0 = time.perf_counter()
    spec, game = load_game(spec_path, init, bdd, verbose)
    text, name = read_input(strategy_path)
    strategy = read_strategy(text, name, spec)
    check_variables(strategy, spec, name)
    edc_text, edc_name = read_input(edc_path)
    changes = parse_edc(edc_text, spec, edc_name)
    if annotation_convention(strategy) == "gr1c":
        click.echo(
            f"{name}: error: this strategy uses gr1c's reach annotation convention, not Definition 1; "
            f"resynthesize it with `gr1patch synth {spec_path}` to patch it",
            err=True,
        )
        sys.exit(EXIT_NEGATIVE)
    if not no_verify:
        check = verify(game, strategy, init=init)
        if not check.ok:
            click.echo(f"{name}: error: the strategy is not a valid annotated strategy for {spec.file}:", err=True)
            click.echo(check.report(strategy), err=True)
            sys.exit(EXIT_NEGATIVE)
    try:
        result, _, report = patch_strategy(game, strategy, changes, max_grow=max_grow, init=init)
    except PatchError as e:
        click.echo(f"gr1patch: no patch: {e}", err=True)
        sys.exit(EXIT_NEGATIVE)
    report.timings["command total"] = time.perf_counter() - t0
    for line in report.lines():
        log(verbose, line)
    if report.unchanged:
        log(verbose, "no node is affected: the strategy is unchanged")
    if report_path is not None:
        write_output(json.dumps(report.to_json(), indent=2) + "\n", report_path)
    write_output(WRITERS[fmt](result), output)
