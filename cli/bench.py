"""``gr1patch bench``: the benchmarks, each one command.

Subcommands live in their own functions; the logic lives in the solver
(``gr1patch.solver.bench_table1`` for ``table1``).
"""

from __future__ import annotations

import io
import sys
import time
from pathlib import Path

import click

from gr1patch.compiler.bdd import check_settings

from .common import EXIT_BAD_INPUT, check_output_path, guarded, write_outputs


@click.group("bench", short_help="Benchmarks: table1 (the paper's Table I), patch-scaling, synth.")
def bench() -> None:
    """Benchmarks: the paper's Table I / Figure 2 (table1), patch cost vs world size (patch-scaling),
    synthesis times (synth)."""


class _Progress:
    """A counter on stderr: redrawn in place on a TTY, else a line every ~10%."""

    def __init__(self, stream=None):
        self.stream = stream if stream is not None else sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()
        self.failed = 0

    def __call__(self, done: int, total: int, trial) -> None:
        self.failed += 0 if trial.ok else 1
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / done * (total - done)
        msg = (f"table1: {done}/{total} trials ({trial.config}), {self.failed} failed, "
               f"{elapsed:.0f} s elapsed, ~{eta:.0f} s left")
        if self.tty:
            width = 24
            filled = int(width * done / total)
            self.stream.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {msg}\033[K")
            if done == total:
                self.stream.write("\n")
            self.stream.flush()
        elif done == total or done % max(1, total // 10) == 0:
            self.stream.write(msg + "\n")
            self.stream.flush()


@bench.command("table1")
@click.option("--trials", type=click.IntRange(min=1), default=30, show_default=True,
              help="Trials per configuration.")
@click.option("--seed", type=int, default=0, show_default=True,
              help="Trial k of each configuration uses seed SEED + k (world and block).")
@click.option("--repeat", type=click.IntRange(min=1), default=1, show_default=True,
              help="Timed runs per measurement; the median is reported.")
@click.option("--configs", "configs_text", default="paper", show_default=True, metavar="RxC:D,...",
              help="Configurations, e.g. 4x20:0.3,6x20:0.7; 'paper' = 4x20 at 0.1, 0.3, 0.5 and 6x20 at 0.7.")
@click.option("--blocks", type=click.Choice(["realizable", "any"]), default="realizable", show_default=True,
              help="realizable: block only cells that keep the changed spec realizable; "
                   "any: any visited cell (unrealizable changes are failures, as in the paper).")
@click.option("--csv", "csv_path", default=None, metavar="FILE", help="Write one row per trial.")
@click.option("--plot", "plot_path", default=None, metavar="FILE.png",
              help="Draw Figure 2 (needs matplotlib: pip install 'gr1patch[bench]').")
@guarded
def table1(trials: int, seed: int, repeat: int, configs_text: str, blocks: str, csv_path: str | None,
           plot_path: str | None) -> None:
    """The paper's random gridworld experiment: Table I and Figure 2.

    Per trial: a realizable gridworld, its nominal strategy, a new static
    obstacle on a visited cell; then global resynthesis of the changed spec
    vs the local patch, both timed cold (parse + compile included) and warm
    (compiled games in memory), both results verified.
    """
    from gr1patch.solver import bench_table1 as t1

    try:
        configs = t1.parse_configs(configs_text)
    except ValueError as e:
        raise click.BadParameter(str(e), param_hint="--configs")
    # A run takes minutes and the CSV is its only per-trial record: every
    # problem with the outputs is found before the first trial.
    check_settings()
    check_output_path(csv_path)
    check_output_path(plot_path)
    plot_format = None
    if plot_path is not None:
        try:
            from matplotlib.backend_bases import FigureCanvasBase
        except ImportError:
            click.echo("gr1patch: error: --plot needs matplotlib: pip install 'gr1patch[bench]'", err=True)
            sys.exit(EXIT_BAD_INPUT)
        plot_format = Path(plot_path).suffix.lstrip(".").lower() or "png"
        known = FigureCanvasBase.get_supported_filetypes()
        if plot_format not in known:
            raise click.BadParameter(f"{plot_path}: matplotlib cannot draw a .{plot_format} file; "
                                     f"expected one of .{', .'.join(known)}", param_hint="--plot")
    results = t1.run(configs, trials, seed=seed, repeat=repeat, blocks=blocks, progress=_Progress())
    click.echo(t1.format_report(results, repeat=repeat, blocks=blocks), nl=False)
    outputs: list[tuple[str | bytes, str]] = []
    if csv_path is not None:
        table = io.StringIO()
        t1.write_csv(results, table)
        outputs.append((table.getvalue(), csv_path))
    if plot_path is not None:
        figure = io.BytesIO()
        t1.plot(results, figure, format=plot_format)
        outputs.append((figure.getvalue(), plot_path))
    write_outputs(outputs)
    if csv_path is not None:
        click.echo(f"CSV: {csv_path} ({len(results)} rows)")
    if plot_path is not None:
        click.echo(f"Figure 2: {plot_path}")


@bench.command("patch-scaling")
@click.option("--sizes", default="32,256", show_default=True, metavar="N,N,...",
              help="World sizes (N x N, obstacle-free), each N >= 8.  256 takes about a minute to parse "
                   "and compile.")
@click.option("--runs", type=click.IntRange(min=1), default=7, show_default=True,
              help="Timed runs per block (median).")
@click.option("--blocks", type=click.IntRange(min=1), default=5, show_default=True,
              help="Blocked cells per size.")
@guarded
def patch_scaling(sizes: str, runs: int, blocks: int) -> None:
    """Warm patch step on an N x N gridworld with a 3x3 N: cost vs world size."""
    from gr1patch.solver import bench_patch

    try:
        ns = [int(x) for x in sizes.split(",") if x.strip()]
    except ValueError:
        raise click.BadParameter(f"{sizes!r}: expected sizes like 32,256", param_hint="--sizes")
    if not ns:
        raise click.BadParameter(f"{sizes!r}: no size given; expected sizes like 32,256", param_hint="--sizes")
    if min(ns) < 8:
        raise click.BadParameter(f"{sizes!r}: every size must be >= 8, found {min(ns)}", param_hint="--sizes")
    check_settings()
    results = bench_patch.run_sizes(ns, runs=runs, blocks=blocks)
    click.echo(bench_patch.format_report(results), nl=False)
