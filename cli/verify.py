"""``gr1patch verify``: independent check of a strategy automaton against a spec."""

from __future__ import annotations

import json
import sys

import click

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_spec
from gr1patch.solver.formats import (
    ANNOTATION_GR1C,
    annotation_convention,
    annotation_unknown,
    detect_format,
    read_strategy,
)
from gr1patch.solver.reachability import is_reach_strategy
from gr1patch.solver.verified import record
from gr1patch.solver.verify import mark_initial, verify as verify_strategy

from .common import (
    EXIT_NEGATIVE,
    EXIT_OK,
    Progress,
    bdd_option,
    game_kind_error,
    guarded,
    init_option,
    read_input,
    reorder_option,
)


@click.command("verify")
@click.argument("spec_path", metavar="SPEC")
@click.argument("strategy_path", metavar="STRATEGY")
@init_option
@click.option("--no-annotation", "no_annotation", is_flag=True,
              help="Do not check the reach annotation (Definition 1); use for gr1c's "
                   "strategies, whose mode/rgrad follow another convention.")
@click.option("--reach", is_flag=True,
              help="Check it as a strategy of the reachability game (gr1patch rg); implied by "
                   "SYSGOAL: <> f and by the JSON gr1patch rg writes, needed for an empty SYSGOAL "
                   "read that way.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@bdd_option
@reorder_option
@guarded
def verify(spec_path: str, strategy_path: str, init, no_annotation: bool, reach: bool, as_json: bool,
           bdd: str | None) -> None:
    """Check that STRATEGY (gr1c JSON or aut, ours or gr1c's) is a winning strategy for SPEC.

    Checks the variables and domains, initial coverage (--init), that every
    node answers every env move with a legal move, the reach annotation
    (Definition 1 of the paper; skip with --no-annotation; skipped, with a
    note, for gr1c's JSON and for a strategy without one), and the GR(1)
    objective on the automaton graph; for a reachability game, that every
    play reaches the goal or keeps the environment from an env goal (a goal
    node ends the play).  Exit 0 if all hold, 1 with a report
    of the violations otherwise, 2 on unreadable input.
    """
    ok, output, note = _check(spec_path, strategy_path, init, not no_annotation, reach, as_json, bdd)
    if note is not None:
        click.echo(f"note: {note}", err=True)
    click.echo(output)
    sys.exit(EXIT_OK if ok else EXIT_NEGATIVE)


def _check(spec_path: str, strategy_path: str, init, annotation: bool, reach: bool, as_json: bool,
           bdd: str | None) -> tuple[bool, str, str | None]:
    """(ok, text to print, note) -- in its own frame so that no BDD outlives
    the command in a traceback (CUDD complains when its manager goes first)."""
    spec_text, spec_name = read_input(spec_path)
    spec = parse_spec(spec_text, spec_name, init=init)
    text, name = read_input(strategy_path)
    # JSON names its variables: a mismatch is a verification failure (exit 1),
    # not a reading error.  aut does not: it is read with the spec's.
    is_aut = bool(text.strip()) and detect_format(text) == "aut"
    strategy = read_strategy(text, name, spec if is_aut else None)
    why = ("--reach asks for a reachability game" if reach
           else f"{name} is a reachability game's strategy (its JSON says so)")
    reach = reach or spec.reach or is_reach_strategy(strategy)
    error = game_kind_error(spec, spec_text, reach, why)
    if error is not None:
        raise error
    game = compile_spec(spec, backend=bdd)
    note = None
    if is_aut and _aut_version(text) == 0:
        n = mark_initial(game, strategy)
        note = (f"aut version 0 has no initial flags: {n} node(s) whose state satisfies "
                "ENVINIT & SYSINIT taken as initial")
    skipped = None
    if annotation and annotation_unknown(strategy):
        skipped = ("the strategy carries no reach annotation (rgrad -1, unknown, on every node): "
                   "Definition 1 not checked (gr1patch convert --recompute-annotation --spec SPEC adds one)")
    elif annotation and not is_aut and annotation_convention(strategy) == ANNOTATION_GR1C:
        # gr1c's files are to work unchanged; their mode/rgrad mean something
        # else, and the objective is checked on the graph whatever they say.
        why = ("its JSON says so" if "producer" in strategy.extra
               else "its JSON has no gr1patch metadata in \"extra\"")
        skipped = (f"the strategy is read as gr1c's ({why}), whose mode/rgrad follow another "
                   "convention: Definition 1 not checked, the rest is (gr1patch patch recomputes "
                   "an annotation)")
    if skipped is not None:
        annotation = False
        note = skipped if note is None else f"{note}; {skipped}"
    with Progress() as progress:
        result = verify_strategy(game, strategy, init=init, annotation=annotation, reach=reach,
                                 progress=progress)
    if result.ok and annotation and not reach:
        record(game, init, text)  # gr1patch patch need not check this input again
    if not result.ok and not reach and not spec.sys_goals:
        # An empty SYSGOAL reads as GR(1)'s []<>True unless told otherwise,
        # and an aut file cannot say it is gr1patch rg's.
        hint = ("SYSGOAL is empty, so this was checked as a GR(1) game (goal []<>True); a strategy "
                "of the reachability game (gr1patch rg: block the environment) is checked with --reach")
        note = hint if note is None else f"{note}; {hint}"
    if as_json:
        data = result.to_json(strategy)
        if note is not None:
            data["note"] = note
        return result.ok, json.dumps(data, indent=2), None
    return result.ok, (result.summary() if result.ok else result.report(strategy)), note


def _aut_version(text: str) -> int:
    """1 if the first non-blank, non-comment line is a lone version number, else 0."""
    for line in text.splitlines():
        stripped = line.strip()
        if stripped and not stripped.startswith("#"):
            return 1 if len(stripped.split()) == 1 else 0
    return 1
