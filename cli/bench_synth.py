"""``gr1patch bench synth``: synthesis benchmarks over the corpus and the arbiter/lift families.

A subcommand of the ``bench`` group (``cli/bench.py``), registered in
``cli/main.py``; the logic is ``gr1patch.solver.bench_synth``.
"""

from __future__ import annotations

import io
import platform
from pathlib import Path

import click

from gr1patch.compiler.bdd import check_settings

from .common import check_output_path, guarded, write_output


@click.command("synth")
@click.option("--limit", type=click.FloatRange(min=0.1), default=60.0, show_default=True, metavar="SECONDS",
              help="Wall time of each instance's process, its start-up included (Python and imports: "
                   "about 0.3 s); the process is killed there, and a family stops at its first instance "
                   "over it.")
@click.option("--csv", "csv_path", default=None, metavar="FILE", help="Also write one row per instance.")
@click.option("--families", default="arbiter,lift", show_default=True, metavar="F,...",
              help="Spec families to run for N = 4..MAX_N ('' for none).")
@click.option("--max-n", type=click.IntRange(min=1), default=10, show_default=True, help="Largest family size.")
@click.option("--corpus", "corpus", default=None, metavar="DIR",
              help="gr1c corpus directory [default: ../shared/corpus/gr1c beside the checkout]; "
                   "'none' to skip it.")
@click.option("--verify", "verify_strategy", is_flag=True, help="Also verify every strategy (not timed).")
@guarded
def synth(limit: float, csv_path: str | None, families: str, max_n: int, corpus: str | None,
          verify_strategy: bool) -> None:
    """Realizability and synthesis time, strategy nodes and peak memory per instance.

    Each instance runs in its own subprocess (peak memory is its ru_maxrss,
    CUDD's C heap included).  Times are wall-clock seconds.
    """
    from gr1patch.solver import bench_synth as bs

    fams = [f.strip() for f in families.split(",") if f.strip()]
    unknown = [f for f in fams if f not in bs.FAMILIES]
    if unknown:
        raise click.BadParameter(f"unknown families {', '.join(unknown)}; known: {', '.join(bs.FAMILIES)}",
                                 param_hint="--families")
    if corpus is None:
        where = bs.default_corpus()
    elif corpus.lower() == "none":
        where = None
    else:
        where = Path(corpus)
        if not where.is_dir():
            raise click.BadParameter(f"{corpus}: not a directory", param_hint="--corpus")
    check_settings()  # else every instance's process fails on it
    check_output_path(csv_path)
    if where is None:
        click.echo("bench synth: no corpus (skipped)", err=True)

    def progress(row) -> None:
        click.echo(f"bench synth: {row.instance}: {row.verdict}", err=True)

    rows = bs.run(where, fams, max_n=max_n, limit=limit, verify_strategy=verify_strategy, progress=progress)
    click.echo(f"# {platform.node()} {platform.machine()}, Python {platform.python_version()}, "
               f"limit {limit:g} s")
    click.echo(bs.format_table(rows), nl=False)
    if csv_path is not None:
        table = io.StringIO()
        bs.write_csv(rows, table)
        write_output(table.getvalue(), csv_path)
        click.echo(f"CSV: {csv_path} ({len(rows)} rows)")
