"""``gr1patch convert``: a strategy between JSON, aut, DOT and txt."""

from __future__ import annotations

import sys

import click

from gr1patch.compiler import compile_spec

from gr1patch.grammar import parse_spec_file
from gr1patch.grammar.errors import InputError
from gr1patch.solver.annotate import AnnotationError, recompute_annotation
from gr1patch.solver.formats import WRITERS, check_variables, detect_format, not_a_strategy, read_strategy
from gr1patch.solver.reachability import is_reach_strategy
from gr1patch.solver.verify import mark_initial, verify

from .common import EXIT_NEGATIVE, dot_diff, guarded, read_input, write_output
from .verify import _aut_version


@click.command("convert")
@click.argument("strategy", metavar="STRATEGY")
@click.option(
    "-t", "--type", "fmt",
    type=click.Choice(sorted(WRITERS)),
    default="json",
    show_default=True,
    help="Output format.",
)
@click.option("-o", "--output", "output", default=None, metavar="FILE",
              help="Write to FILE (atomically) instead of standard output.")
@click.option("--spec", "spec_path", default=None, metavar="SPEC",
              help="Specification the strategy belongs to: required for aut input "
                   "(aut does not name variables); for JSON, its variables are checked.")
@click.option("--recompute-annotation", "recompute", is_flag=True,
              help="Replace the goal modes and reach annotation by a Definition 1 annotation "
                   "computed from the automaton (for gr1c's strategies; needs --spec).  The "
                   "strategy must verify without its annotation.")
@click.option("--diff", "diff_path", default=None, metavar="OLD",
              help="With -t dot: mark the nodes that STRATEGY does not share with the strategy OLD "
                   "(same (state, mode), initial flag and successors), e.g. what a patch changed.")
@guarded
def convert(strategy: str, fmt: str, output: str | None, spec_path: str | None, recompute: bool,
            diff_path: str | None) -> None:
    """Convert STRATEGY (gr1c JSON or aut, auto-detected; - for stdin) to another format.

    DOT and txt label states by variable name (from the JSON, or the spec for aut).
    Exit 0, 1 when --recompute-annotation finds the strategy not winning, 2 on bad input.
    """
    if diff_path is not None and fmt != "dot":
        raise click.BadParameter(f"--diff marks nodes in a drawing: it needs -t dot, not -t {fmt}",
                                 param_hint="--diff")
    text, name = read_input(strategy)
    if text.strip() and detect_format(text) == "aut":
        not_a_strategy(text, name)
    if text.strip() and detect_format(text) == "aut" and spec_path is None:
        raise InputError(
            "STRATEGY is in aut format, which does not name its variables: "
            "give the specification with --spec SPEC",
            name,
        )
    if recompute and spec_path is None:
        raise InputError("--recompute-annotation needs the specification: give it with --spec SPEC", name)
    spec = parse_spec_file(spec_path) if spec_path is not None else None
    if recompute and spec.reach:
        raise InputError(
            "--recompute-annotation is for GR(1) strategies; this is a reachability game "
            "(SYSGOAL: <> f), whose strategies gr1patch rg writes annotated",
            spec.file, spec.sys_goals[0].pos.line, spec.sys_goals[0].pos.column,
        )
    result = read_strategy(text, name, spec)
    v0 = text.strip() != "" and detect_format(text) == "aut" and _aut_version(text) == 0
    if recompute and is_reach_strategy(result):
        raise InputError("--recompute-annotation is for GR(1) strategies; this is a reachability game's "
                         "strategy (its JSON says so, as gr1patch rg writes it), annotated already", name)
    if recompute:
        result = _recompute(result, spec, name, v0)
        if result is None:
            sys.exit(EXIT_NEGATIVE)
    elif v0:
        _mark_initial(result, spec, name)
    if diff_path is not None:
        old_text, old_name = read_input(diff_path)
        if old_text.strip() and detect_format(old_text) == "aut":
            not_a_strategy(old_text, old_name)
            if spec is None:
                raise InputError("OLD is in aut format, which does not name its variables: "
                                 "give the specification with --spec SPEC", old_name)
        before = read_strategy(old_text, old_name, spec)
        if before.variables != result.variables:
            raise InputError(f"OLD declares other variables than {name}: they are not two strategies "
                             "of one game", old_name)
        write_output(dot_diff(before, result, old_name), output)
        return
    write_output(WRITERS[fmt](result), output)


def _mark_initial(strategy, spec, name: str) -> None:
    """aut version 0 has no initial flags: flag, as ``verify`` and
    ``patch`` do, the nodes whose state satisfies ENVINIT & SYSINIT, so
    that the converted file does not lose them (in its own frame: no BDD
    outlives the command in a traceback)."""
    n = mark_initial(compile_spec(spec), strategy)
    click.echo(f"{name}: note: aut version 0 has no initial flags: {n} node(s) whose state "
               "satisfies ENVINIT & SYSINIT taken as initial", err=True)


def _recompute(strategy, spec, name: str, aut_v0: bool):
    """The strategy with a recomputed Definition 1 annotation, or None after a
    message (in its own frame: no BDD outlives the command in a traceback)."""
    game = compile_spec(spec)
    check_variables(strategy, spec, name)
    if aut_v0:
        n = mark_initial(game, strategy)
        click.echo(f"{name}: note: aut version 0 has no initial flags: {n} node(s) whose state "
                   "satisfies ENVINIT & SYSINIT taken as initial", err=True)
    plain = verify(game, strategy, annotation=False)
    if not plain.ok:
        click.echo(f"{name}: error: not a winning strategy for {spec.file}, so it has no reach annotation:",
                   err=True)
        click.echo(plain.report(strategy), err=True)
        return None
    try:
        result = recompute_annotation(game, strategy)
    except AnnotationError as e:
        click.echo(f"{name}: error: {e}", err=True)
        return None
    click.echo(f"{name}: note: recomputed the goal modes and reach annotation "
               f"({len(strategy.nodes)} -> {len(result.nodes)} nodes)", err=True)
    return result
