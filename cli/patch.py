"""``gr1patch patch``: repair a strategy locally after game edge changes."""

from __future__ import annotations

import json
import os
import sys
import time
from dataclasses import replace

import click

from gr1patch.grammar import parse_edc
from gr1patch.grammar.ast import InitMode
from gr1patch.grammar.errors import InputError
from gr1patch.solver.annotate import AnnotationError, recompute_annotation
from gr1patch.solver.changes import apply_changes, neighbourhood_bdd
from gr1patch.solver.formats import (
    ANNOTATION_GR1C,
    ANNOTATION_OURS,
    WRITERS,
    annotation_convention,
    annotation_unknown,
    check_variables,
    detect_format,
    read_strategy,
)
from gr1patch.solver.patch import PatchError, patch as patch_strategy
from gr1patch.solver.reachability import is_reach_strategy
from gr1patch.solver.fixpoint import Stats
from gr1patch.solver.synth import StrategyTooLarge, Unrealizable, synthesize
from gr1patch.solver.verified import record, recorded
from gr1patch.solver.verify import mark_initial, verify, verify_patch

from .common import (
    EXIT_BAD_INPUT,
    EXIT_NEGATIVE,
    Progress,
    bdd_option,
    check_output_path,
    dot_diff,
    echo_warnings,
    guarded,
    init_option,
    read_input,
    reorder_option,
    write_outputs,
)
from .synth import format_option, load_game, log, output_option, verbose_option
from .verify import _aut_version


@click.command("patch")
@click.argument("spec_path", metavar="SPEC")
@click.option("-a", "strategy_path", required=True, metavar="STRATEGY", help="Nominal strategy (JSON or aut) for SPEC.")
@click.option("-e", "edc_path", required=True, metavar="CHANGES.edc", help="Edge changes and neighbourhood N.")
@format_option
@output_option
@init_option
@bdd_option
@reorder_option
@verbose_option
@click.option("--max-grow", "max_grow", type=click.IntRange(min=0), default=None,
              help="Growth steps of N allowed when a local problem is lost (default: until N stops growing).")
@click.option("--report", "report_path", default=None, metavar="FILE.json", help="Write the patch report as JSON.")
@click.option("--no-verify", "no_verify", is_flag=True,
              help="Skip the check of the input strategy against SPEC (the result is still verified, "
                   "in full: the incremental check relies on a verified input).")
@click.option("--verify", "verify_mode", type=click.Choice(["full", "incremental", "none"]),
              default="incremental", show_default=True,
              help="How the patched strategy is checked before it is written: the whole automaton, "
                   "only what the patch can have changed (nodes in N, new and changed nodes, edges "
                   "across the boundary), or not at all.")
@click.option("--fallback", "fallback", is_flag=True,
              help="When no local patch exists but the changed game is realizable, resynthesize "
                   "globally on the changed game (and say so).")
@guarded
def patch(spec_path: str, strategy_path: str, edc_path: str, fmt: str, output: str | None, init: InitMode,
          bdd: str | None, verbose: bool, max_grow: int | None, report_path: str | None, no_verify: bool,
          verify_mode: str, fallback: bool) -> None:
    """Patch STRATEGY for SPEC to the game changed by CHANGES.edc (paper, Algorithms 1-2).

    Only the part of the strategy around the change is re-solved, with the
    local mu-calculus formula of the paper; N grows when the local problem
    is lost there.  STRATEGY may be gr1c's: its reach annotation (another
    convention) is recomputed to Definition 1 first, which is said on
    stderr.  STRATEGY is verified in full first, unless gr1patch verify,
    synth --verify or an earlier patch accepted this very file for this
    game.  The result is verified (--verify) before it is written; with
    -t dot, the nodes the patch added or rewired are outlined in red.  SPEC
    is a GR(1) game ('[]<>' goals): strategies of reachability games
    (gr1patch rg) are not patched.  Exit
    0 with the patched strategy, 1 if no patch exists (the message names
    the goal mode and why) or on an internal error, 2 on bad input (a
    STRATEGY that is not a winning strategy for SPEC included).
    """
    if report_path is not None and output is not None and _same_file(report_path, output):
        raise click.BadParameter(f"{report_path} is also the output (-o): one would overwrite the other",
                                 param_hint="--report")
    check_output_path(output)
    check_output_path(report_path)
    code = _run(spec_path, strategy_path, edc_path, fmt, output, init, bdd, verbose, max_grow, report_path,
                no_verify, verify_mode, fallback)
    if code:
        sys.exit(code)


def _run(spec_path: str, strategy_path: str, edc_path: str, fmt: str, output: str | None, init: InitMode,
         bdd: str | None, verbose: bool, max_grow: int | None, report_path: str | None, no_verify: bool,
         verify_mode: str, fallback: bool) -> int:
    """The command's work; returns the exit code.  In its own frame so that
    no BDD outlives the command in a traceback (CUDD complains when its
    manager is collected before its nodes)."""
    t0 = time.perf_counter()
    spec, game = load_game(spec_path, init, bdd, verbose)
    text, name = read_input(strategy_path)
    strategy = read_strategy(text, name, spec)
    if is_reach_strategy(strategy):
        raise InputError("this is a reachability game's strategy (its JSON says so, as gr1patch rg "
                         "writes it): patching reachability games is not supported", name)
    check_variables(strategy, spec, name)
    if text.strip() and detect_format(text) == "aut" and _aut_version(text) == 0:
        n = mark_initial(game, strategy)
        click.echo(f"{name}: note: aut version 0 has no initial flags: {n} node(s) whose state "
                   "satisfies ENVINIT & SYSINIT taken as initial", err=True)
    edc_text, edc_name = read_input(edc_path)
    changes = parse_edc(edc_text, spec, edc_name)
    echo_warnings(changes.warnings, all_in="")
    t_input = time.perf_counter()
    strategy, input_check = _definition1_strategy(game, strategy, text, name, spec.file, init, no_verify)
    if strategy is None:
        return input_check  # the exit code, after a message
    verified_input = input_check != "skipped"
    log(verbose, f"input strategy: {INPUT_CHECKS[input_check]}; {time.perf_counter() - t_input:.4f} s")

    t1 = time.perf_counter()
    fallback_nodes = None
    failure = None
    try:
        with Progress() as progress:
            result, changed, report = patch_strategy(game, strategy, changes, max_grow=max_grow, init=init,
                                                     check=False, progress=progress)
    except PatchError as e:
        failure = str(e)
    if failure is not None:
        if not fallback:
            click.echo(f"gr1patch: no patch: {failure}", err=True)
            return EXIT_NEGATIVE
        changed = apply_changes(game, changes)
        lost = False
        try:
            with Progress() as progress:
                result = synthesize(changed, init, stats=Stats(progress=progress)).strategy
        except Unrealizable:
            lost = True
        except StrategyTooLarge as e:
            click.echo(f"gr1patch: no patch: {failure}; --fallback: {e}", err=True)
            return EXIT_NEGATIVE
        if lost:
            click.echo(f"gr1patch: no patch: {failure}; --fallback: the changed game is unrealizable, "
                       "so there is nothing to resynthesize", err=True)
            return EXIT_NEGATIVE
        fallback_nodes = len(result.nodes)
        click.echo(f"gr1patch: no local patch ({failure}); --fallback: resynthesized globally, "
                   f"{fallback_nodes} nodes", err=True)
        report = None
    t_patch = time.perf_counter() - t1

    # Never write an invalid strategy.
    check_mode = verify_mode
    reason = None  # why the full check ran where the incremental one was asked for
    if check_mode == "incremental" and fallback_nodes is not None:
        check_mode, reason = "full", "a globally resynthesized automaton: no earlier one to compare with"
    elif check_mode == "incremental" and not verified_input:
        check_mode, reason = "full", "the input strategy was not checked (--no-verify): nothing to compare with"
    t2 = time.perf_counter()
    outcome = None
    if check_mode == "full":
        with Progress() as progress:
            outcome = verify(changed, result, init=init, progress=progress)
    elif check_mode == "incremental":
        region = neighbourhood_bdd(game, changes) & game.care
        with Progress() as progress:
            outcome = verify_patch(changed, strategy, result, region, init=init, original_game=game,
                                   progress=progress)
    t_verify = time.perf_counter() - t2
    if outcome is not None and check_mode == "incremental" and outcome.checks[0].startswith("full"):
        # verify_patch ran the full check (a small automaton, or a change that is not local)
        check_mode = "full"
        what = outcome.checks[0].removeprefix("full ")
        reason = what.strip("()")
    elif outcome is not None:
        what = outcome.checks[0].removeprefix("incremental: ") if check_mode == "incremental" else "all nodes"
        if reason is not None:
            what += f" ({reason})"
    if outcome is not None:
        log(verbose, f"verify ({check_mode}): {what}; {t_verify:.4f} s")
        if not outcome.ok:
            if not verified_input:
                # The patch of a valid strategy verifies: first rule out the
                # input that --no-verify took unchecked.
                given = verify(game, strategy, init=init)
                if not given.ok:
                    click.echo(f"{name}: error: the strategy is not a valid annotated strategy for "
                               f"{spec.file} (not checked before patching: --no-verify), so neither is "
                               "its patch:", err=True)
                    click.echo(given.report(strategy), err=True)
                    return EXIT_BAD_INPUT
            click.echo("gr1patch: internal error: the patched strategy does not verify:", err=True)
            click.echo(outcome.report(result), err=True)
            return EXIT_NEGATIVE
    else:
        log(verbose, "verify: skipped (--verify none)")

    verification = {
        "input": input_check,
        "mode": check_mode,
        "requested": verify_mode,
        "reason": reason,
        "ok": None if outcome is None else outcome.ok,
        "checks": [] if outcome is None else outcome.checks,
        "time": t_verify,
    }
    if report is not None:
        if report.nodes_input != report.nodes_before:
            click.echo(f"{name}: note: its {report.nodes_input} nodes became {report.merge_note()}", err=True)
        report.timings["verify"] = t_verify
        report.timings["command total"] = time.perf_counter() - t0
        for line in report.lines():
            log(verbose, line)
        if report.grow_steps and not verbose:
            # The patch was less local than the .edc asked: said even without -v.
            click.echo(f"gr1patch: note: N grew from {report.n_states_initial:,} to {report.n_states_final:,} "
                       f"states in {report.grow_steps} growth step(s) (affected nodes outside it, or the "
                       "local game lost inside it); -v or --report says more", err=True)
        if report.unchanged:
            log(verbose, "no node is affected: the strategy is unchanged")
        data = report.to_json()
    else:
        data = {"fallback": {"resynthesized": True, "nodes": fallback_nodes, "time": t_patch},
                "timings": {"verify": t_verify, "command total": time.perf_counter() - t0}}
    data["verify"] = verification
    out = dot_diff(strategy, result, "the input strategy") if fmt == "dot" else WRITERS[fmt](result)
    # The report describes the written strategy: both or neither.
    outputs = [(out, output)]
    if report_path is not None:
        outputs.append((json.dumps(data, indent=2) + "\n", report_path))
    write_outputs(outputs)
    if outcome is not None and fmt in ("json", "aut"):
        record(changed, init, out)  # the next patch in a chain need not check it again
    return 0


#: How ``patch`` took its input strategy (the report's "verify": "input").
INPUT_CHECKS = {
    "full": "verified in full",
    "recorded": "verified earlier (gr1patch verify, synth --verify or patch accepted this file "
                "for this game), not checked again",
    "recomputed": "annotation recomputed, then verified in full",
    "skipped": "not checked (--no-verify)",
}


def _definition1_strategy(game, strategy, text: str, name: str, spec_file: str, init: InitMode,
                          no_verify: bool):
    """(strategy, how it was checked: a key of ``INPUT_CHECKS``): the input
    strategy with a Definition 1 annotation (recomputed when needed), checked.

    gr1c's JSON is recomputed outright; an aut file (no metadata) is taken as
    ours when it verifies with its annotation and recomputed when only the
    annotation fails; our own JSON must verify as it is.  A file recorded as
    verified for this game (``solver.verified``) is not checked again.
    (None, exit code) after a message: ``EXIT_BAD_INPUT`` when the strategy
    is not a valid (winning) strategy for the game, ``EXIT_NEGATIVE`` on an
    internal error.
    """
    convention = annotation_convention(strategy)
    unknown = annotation_unknown(strategy)
    full = None
    if convention != ANNOTATION_GR1C and not unknown:
        if no_verify:
            return strategy, "skipped"
        if recorded(game, init, text):
            return _ours(strategy), "recorded"
        with Progress() as progress:
            full = verify(game, strategy, init=init, progress=progress)
        if full.ok:
            return _ours(strategy), "full"
        if convention is not None:  # our own JSON claims Definition 1: a broken one is refused
            click.echo(f"{name}: error: the strategy is not a valid annotated strategy for {spec_file}:",
                       err=True)
            click.echo(full.report(strategy), err=True)
            return None, EXIT_BAD_INPUT
    with Progress() as progress:
        plain = verify(game, strategy, init=init, annotation=False, progress=progress)
    if not plain.ok:
        click.echo(f"{name}: error: the strategy is not a valid annotated strategy for {spec_file}:", err=True)
        click.echo((full or plain).report(strategy), err=True)
        return None, EXIT_BAD_INPUT
    try:
        recomputed = recompute_annotation(game, strategy)
    except AnnotationError as e:
        click.echo(f"{name}: error: cannot recompute a Definition 1 reach annotation: {e}", err=True)
        return None, EXIT_BAD_INPUT
    why = ("it carries no reach annotation (rgrad -1, unknown)" if unknown
           else "it uses gr1c's annotation convention" if convention == ANNOTATION_GR1C
           else "its annotation is not a Definition 1 reach annotation")
    click.echo(f"{name}: note: {why}; recomputed the goal modes and reach annotation from the automaton "
               f"({len(strategy.nodes)} -> {len(recomputed.nodes)} nodes)", err=True)
    check = verify(game, recomputed, init=init)
    if not check.ok:  # a bug in recompute_annotation, never the user's
        click.echo("gr1patch: internal error: the recomputed annotation does not verify:", err=True)
        click.echo(check.report(recomputed), err=True)
        return None, EXIT_NEGATIVE
    return recomputed, "recomputed"


def _ours(strategy):
    """``strategy``, said to carry a Definition 1 annotation (it verified
    with it), so that the patched file says so even when the input (an aut
    file) could not."""
    if annotation_convention(strategy) == ANNOTATION_OURS:
        return strategy
    return replace(strategy, extra={**strategy.extra, "annotation": ANNOTATION_OURS})


def _same_file(a: str, b: str) -> bool:
    """Whether two output paths name one file (``-`` is standard output)."""
    if a == "-" or b == "-":
        return a == b
    return os.path.realpath(a) == os.path.realpath(b)
