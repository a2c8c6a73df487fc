"""``gr1patch rg``: solve a reachability game (gr1c's ``rg``), write its strategy."""

from __future__ import annotations

import sys

import click

from gr1patch.grammar.ast import InitMode

from .common import bdd_option, guarded, init_option, reorder_option
from .synth import check_option, format_option, max_nodes_option, output_option, solve, verbose_option


@click.command("rg")
@click.argument("spec_path", metavar="SPEC")
@format_option
@output_option
@click.option("-r", "--realizable", "only_decide", is_flag=True,
              help="Only decide: print Realizable. (exit 0) or Unrealizable. (exit 3).")
@init_option
@bdd_option
@reorder_option
@verbose_option
@check_option
@max_nodes_option
@guarded
def rg(spec_path: str, fmt: str, output: str | None, only_decide: bool, init: InitMode,
       bdd: str | None, verbose: bool, check: bool, max_nodes: int) -> None:
    """Solve the reachability game SPEC: reach the state set of SYSGOAL: <> f once.

    With no SYSGOAL the system must leave the environment without a legal
    move.  Either way it also wins a play that keeps the environment from
    one of its ENVGOAL []<> goals forever.  Exit 0 with the strategy (JSON
    by default; a node where the goal holds ends the play and has no
    successors), 3 if unrealizable (losing initial valuations on stderr),
    2 on bad input, a GR(1) spec included (use synth), 1 if the strategy
    would have more than --max-nodes nodes.
    """
    sys.exit(solve(spec_path, None if only_decide else fmt, output, init, bdd, verbose, reach=True, check=check,
                   max_nodes=max_nodes))
