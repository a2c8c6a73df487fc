"""``gr1patch gridworld new|block`` and ``gr1patch family arbiter|lift``: spec generators."""

from __future__ import annotations

from pathlib import Path

import click

from gr1patch.grammar.errors import InputError
from gr1patch.specs import families as fam
from gr1patch.specs import gridworld as gw

from .common import check_output_path, guarded, read_input, write_output, write_outputs


def _spc_target(output: str | None, default_name: str) -> str | None:
    """``-o``: a path ending in ``.spc`` is the file; anything else a directory."""
    if output is None or output == "-":
        return None
    p = Path(output)
    if p.suffix == ".spc":
        return str(p)
    p.mkdir(parents=True, exist_ok=True)
    return str(p / default_name)


@click.group("gridworld")
def gridworld() -> None:
    """Random gridworlds of the patching paper (Section IV-A) and the block change."""


@gridworld.command("new")
@click.option("--rows", type=click.IntRange(min=1), default=4, show_default=True, help="Grid rows.")
@click.option("--cols", type=click.IntRange(min=1), default=20, show_default=True, help="Grid columns.")
@click.option(
    "--density",
    type=float,
    default=0.3,
    show_default=True,
    help="Block density d in [0, 1): round(d*rows*cols) cells are blocked.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed (same seed, same world).")
@click.option(
    "--check/--no-check",
    default=True,
    show_default=True,
    help="Redraw until the solver finds the world realizable (--no-check: graph pre-filter only).",
)
@click.option("--max-tries", type=click.IntRange(min=1), default=1000, show_default=True,
              help="Give up after this many rejected draws.")
@click.option(
    "-o",
    "--output",
    default=None,
    help="FILE.spc, or a directory (created if needed) to write DIR/gridworld.spc; default stdout.",
)
@guarded
def gridworld_new(rows, cols, density, seed, check, max_tries, output) -> None:
    """Write a random realizable gridworld spec (.spc), deterministic per seed.

    Variables X_0_r, X_0_c (dynamic obstacle, ENV) and Y_r, Y_c (robot, SYS);
    the grid is drawn in a comment at the top of the file.
    """
    try:
        gw.check_parameters(rows, cols, density)
    except ValueError as e:
        raise click.UsageError(str(e))
    target = _spc_target(output, "gridworld.spc")
    check_output_path(target)
    checker = None if check else (lambda w: True)
    try:
        world = gw.gridworld(rows, cols, density, seed, is_realizable=checker, max_tries=max_tries)
    except RuntimeError as e:
        raise click.ClickException(str(e))
    write_output(gw.world_spec(world), target)
    if target is not None:
        click.echo(f"wrote {target}", err=True)


@gridworld.command("block")
@click.argument("spec", type=click.Path(dir_okay=False, allow_dash=True))
@click.argument("strategy", type=click.Path(dir_okay=False))
@click.option("--seed", type=int, default=0, show_default=True, help="Random seed for the cell choice.")
@click.option(
    "--radius",
    type=click.IntRange(min=0),
    default=1,
    show_default=True,
    help="N is the (2r+1)x(2r+1) block of cells around the new obstacle.",
)
@click.option(
    "-o",
    "--output-dir",
    "output_dir",
    default=".",
    show_default=True,
    help="Directory for STEM-block.edc and STEM-blocked.spc (STEM: SPEC's file name without .spc).",
)
@click.option(
    "--keep-realizable",
    is_flag=True,
    help="Choose only cells whose blocking keeps SPEC realizable (checked with the solver).",
)
@guarded
def gridworld_block(spec, strategy, seed, radius, output_dir, keep_realizable) -> None:
    """Block a random cell that STRATEGY visits, for a SPEC made by `gridworld new`.

    Writes the edge changes (.edc: the neighbourhood N, then `blocksys r c`)
    and the changed spec (SPEC plus []!((Y_r' = r) & (Y_c' = c)) in SYSTRANS),
    and prints the blocked cell.  STRATEGY is gr1c JSON or aut.  The cell may
    cut the grid and make the changed spec unrealizable unless
    --keep-realizable is given.
    """
    from gr1patch.grammar import parse_spec
    from gr1patch.solver.formats import read_strategy_file

    stem = Path(spec).stem if spec != "-" else "gridworld"
    out = Path(output_dir)
    edc_path = out / f"{stem}-block.edc"
    spc_path = out / f"{stem}-blocked.spc"
    if out.exists() and not out.is_dir():
        raise InputError("cannot write the output: not a directory", output_dir)
    if out.is_dir():  # one still to be made holds neither file yet
        check_output_path(str(edc_path))
        check_output_path(str(spc_path))
    text, name = read_input(spec)
    parsed = parse_spec(text, name)
    world = gw.parse_world(text, name)
    strat = read_strategy_file(strategy, parsed)
    checker = gw.solver_realizable if keep_realizable else None
    try:
        result = gw.block(world, strat, seed, radius, spec_text=text, is_realizable=checker)
    except InputError as e:  # about the strategy: name its file
        if e.file != "<strategy>":
            raise
        raise InputError(e.message, strategy) from None
    out.mkdir(parents=True, exist_ok=True)
    # The .edc is SPEC's change and the spec its result: both or neither.
    write_outputs([(result.edc_text, str(edc_path)), (result.changed_spec_text, str(spc_path))])
    r, c = result.cell
    click.echo(f"blocked cell {r} {c}")
    click.echo(f"wrote {edc_path} and {spc_path}", err=True)


@click.group("family")
def family() -> None:
    """Benchmark families of Piterman, Pnueli and Sa'ar (2006): arbiter, lift."""


def _family_command(name: str, minimum: int, what: str):
    @family.command(name)
    @click.argument("n", type=click.IntRange(min=minimum))
    @click.option("-o", "--output", default=None, help="Output .spc file (default stdout).")
    @guarded
    def command(n, output) -> None:
        write_output(fam.FAMILIES[name](n), output)

    command.__doc__ = f"Write the {what} spec for N (N >= {minimum})."
    command.help = command.__doc__
    return command


arbiter = _family_command("arbiter", 1, "arbiter with N clients")
lift = _family_command("lift", 2, "lift controller with N floors")
