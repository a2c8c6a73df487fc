"""``gr1patch convert``: a strategy between JSON, aut, DOT and txt."""

from __future__ import annotations

import click

from gr1patch.grammar import parse_spec_file
from gr1patch.grammar.errors import InputError
from gr1patch.solver.formats import WRITERS, detect_format, read_strategy

from .common import guarded, read_input, write_output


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
@guarded
def convert(strategy: str, fmt: str, output: str | None, spec_path: str | None) -> None:
    """Convert STRATEGY (gr1c JSON or aut, auto-detected; - for stdin) to another format.

    DOT and txt label states by variable name (from the JSON, or the spec for aut).
    """
    text, name = read_input(strategy)
    if text.strip() and detect_format(text) == "aut" and spec_path is None:
        raise InputError(
            "STRATEGY is in aut format, which does not name its variables: "
            "give the specification with --spec SPEC",
            name,
        )
    spec = parse_spec_file(spec_path) if spec_path is not None else None
    result = read_strategy(text, name, spec)
    write_output(WRITERS[fmt](result), output)
