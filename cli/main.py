"""Entry point of the ``gr1patch`` program: the click group and its commands."""

from __future__ import annotations

import gc
import os
import sys

import click

from .common import EXIT_BAD_INPUT, EXIT_NEGATIVE


@click.group(context_settings={"help_option_names": ["-h", "--help"]},
             epilog="Environment: GR1PATCH_BDD (cudd|autoref), GR1PATCH_REORDER (auto|on|off); "
                    "GR1PATCH_CACHE=off, GR1PATCH_CACHE_DIR: the store of compiled games that "
                    "synth, realizable, rg and patch share, and the record of verified strategies "
                    "(default ~/.cache/gr1patch); "
                    "GR1PATCH_TRACEBACK=1: a traceback on an internal error.  "
                    "Exit codes: 0 success, 1 a negative answer, 2 bad input, 3 unrealizable.")
@click.version_option(None, "--version", package_name="gr1patch", prog_name="gr1patch")
def cli() -> None:
    """GR(1) synthesis for gr1c-style specifications, with local strategy patching."""


def main() -> None:
    """Console-script entry: click's usage errors exit 2, as gr1c's do."""
    # A large world's syntax tree and strategy are over a million objects,
    # which every full cyclic collection walks: with Python's default
    # thresholds, on the 1024x1024 corpus gridworld, `patch --no-verify`
    # took 58.6 s and `verify` 48.5 s; with these, 44.0 s and 40.0 s
    # (synth: 113.5 s either way).  This process runs one command, so
    # collecting less often only delays freeing the little cyclic garbage
    # it makes.  The library keeps Python's default.
    gc.set_threshold(200_000, 30, 30)
    try:
        cli.main(standalone_mode=False)
    except click.exceptions.Abort:
        click.echo("Aborted.", err=True)
        sys.exit(1)
    except click.UsageError as e:
        e.show()
        sys.exit(EXIT_BAD_INPUT)
    except click.ClickException as e:
        e.show()
        sys.exit(e.exit_code)
    except click.exceptions.Exit as e:
        sys.exit(e.exit_code)
    except MemoryError:
        click.echo("gr1patch: error: out of memory", err=True)
        sys.exit(EXIT_NEGATIVE)
    except Exception as e:  # a bug: say so in one paragraph, not a traceback
        if os.environ.get("GR1PATCH_TRACEBACK", "").strip() not in ("", "0"):
            raise
        click.echo(f"gr1patch: internal error: {type(e).__name__}: {e}\n"
                   "This is a bug in gr1patch; please report it with the command line and its input "
                   "files (GR1PATCH_TRACEBACK=1 shows the traceback).", err=True)
        sys.exit(EXIT_NEGATIVE)


# Each command lives in its own module; register it here.
from . import convert  # noqa: E402
cli.add_command(convert.convert)
from . import families  # noqa: E402
cli.add_command(families.gridworld)
cli.add_command(families.family)
from . import check  # noqa: E402
cli.add_command(check.check)
from . import verify  # noqa: E402
cli.add_command(verify.verify)
from . import synth  # noqa: E402
cli.add_command(synth.realizable)
cli.add_command(synth.synth)
from . import rg  # noqa: E402
cli.add_command(rg.rg)
from . import patch  # noqa: E402
cli.add_command(patch.patch)
from . import bench  # noqa: E402
cli.add_command(bench.bench)
from . import bench_synth  # noqa: E402
bench.bench.add_command(bench_synth.synth)
