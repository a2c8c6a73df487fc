"""recompute_annotation (solver/annotate.py): gr1c-convention strategies and
our own strategies with scrambled annotations get a Definition 1 annotation
that verifies; nodes reached in several goal modes are split; automata that
are not winning are refused with the goal mode named."""

from __future__ import annotations

import copy
import random
from pathlib import Path

import pytest

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_spec
from gr1patch.solver.annotate import AnnotationError, recompute_annotation
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver.formats import annotation_convention, read_strategy, write_aut
from gr1patch.solver.synth import synthesize
from gr1patch.solver.verify import verify

STRATEGIES = Path(__file__).resolve().parent / "strategies"
EXAMPLES = Path(__file__).resolve().parents[1] / "specs" / "examples"


def load(spc: str):
    spec = parse_spec((STRATEGIES / spc).read_text(), spc)
    return spec, compile_spec(spec)


def read(spec, name: str) -> Strategy:
    return read_strategy((STRATEGIES / name).read_text(), name, spec)


@pytest.mark.parametrize("spc, aut", [("counter.spc", "counter_gr1c.aut"), ("follow.spc", "follow_gr1c.aut")])
def test_gr1c_strategies_get_a_definition1_annotation(spc, aut):
    spec, game = load(spc)
    s = read(spec, aut)
    assert verify(game, s, annotation=False).ok
    if aut == "counter_gr1c.aut":
        assert not verify(game, s).ok  # gr1c's convention is not Definition 1
    r = recompute_annotation(game, s)
    v = verify(game, r)
    assert v.ok, v.report(r)
    assert annotation_convention(r) == "gr1patch"
    assert len(r.nodes) == len(s.nodes)  # every node is reached in one mode only


def test_counter_matches_our_own_annotation():
    spec, game = load("counter.spc")
    r = recompute_annotation(game, read(spec, "counter_gr1c.aut"))
    assert write_aut(r) == write_aut(read(spec, "counter_ours.aut"))


def test_not_winning_is_refused_naming_the_mode():
    spec, game = load("counter.spc")
    with pytest.raises(AnnotationError, match="goal mode 0: 2 node\\(s\\) cannot be ranked"):
        recompute_annotation(game, read(spec, "counter_gr1c_stuck.aut"))


@pytest.mark.parametrize("spc, aut, kind", [
    ("counter.spc", "counter_gr1c_jump.aut", "illegal-sys"),
    ("follow.spc", "follow_gr1c_illegal_env.aut", "illegal-env"),
    ("follow.spc", "follow_gr1c_missing.aut", "missing-move"),
])
def test_broken_strategies_stay_broken(spc, aut, kind):
    """Recomputing the annotation never hides a bad move."""
    spec, game = load(spc)
    r = recompute_annotation(game, read(spec, aut))
    assert kind in verify(game, r).kinds()


SPLIT = """\
ENV: e;
SYS: x [0,2];
ENVGOAL: []<> e & []<> !e;
SYSGOAL: []<> x = 1 & []<> x = 2;
"""


def test_nodes_reached_in_two_modes_are_split():
    """x' = 1 when e' is false, 2 otherwise: two nodes, each needed in both modes."""
    spec = parse_spec(SPLIT, "<split>")
    game = compile_spec(spec)
    p, q = Node((0, 1), 7, 7, True, [0, 1]), Node((1, 2), 7, 7, True, [0, 1])
    s = Strategy([("e", None)], [("x", (0, 2))], [p, q])
    assert verify(game, s, annotation=False).ok
    r = recompute_annotation(game, s)
    v = verify(game, r)
    assert v.ok, v.report(r)
    assert sorted((n.state, n.mode) for n in r.nodes) == [((0, 1), 0), ((0, 1), 1), ((1, 2), 0), ((1, 2), 1)]
    blocking = next(n for n in r.nodes if n.state == (0, 1) and n.mode == 1)
    assert blocking.rgrad > 0 and r.nodes.index(blocking) in blocking.trans  # waits for e


def scramble(strategy: Strategy, seed: int) -> Strategy:
    rng = random.Random(seed)
    s = copy.deepcopy(strategy)
    for n in s.nodes:
        n.rgrad = rng.randrange(0, 5)
        n.mode = rng.randrange(-1, 3)
    s.extra = {"annotation": "gr1c"}
    return s


@pytest.mark.parametrize("path", [EXAMPLES / "gridworld.spc", STRATEGIES / "follow.spc", STRATEGIES / "counter.spc"])
@pytest.mark.parametrize("seed", [0, 1])
def test_our_strategies_with_scrambled_annotation(path, seed):
    spec = parse_spec(path.read_text(), str(path))
    game = compile_spec(spec)
    ours = synthesize(game).strategy
    bad = scramble(ours, seed)
    assert not verify(game, bad).ok
    r = recompute_annotation(game, bad)
    v = verify(game, r)
    assert v.ok, v.report(r)
    # The modes our synthesis gives are the simulated ones, so no node is split.
    assert sorted((n.state, n.mode) for n in r.nodes) == sorted((n.state, n.mode) for n in ours.nodes)


# ------------------------------------------------------------ gr1patch convert --recompute-annotation


def convert(*args):
    from click.testing import CliRunner

    from gr1patch.cli.main import cli

    return CliRunner().invoke(cli, ["convert", *map(str, args)])


def test_convert_recomputes_the_annotation(tmp_path):
    out = tmp_path / "c.aut"
    r = convert(STRATEGIES / "counter_gr1c.aut", "--spec", STRATEGIES / "counter.spc",
                "--recompute-annotation", "-t", "aut", "-o", out)
    assert r.exit_code == 0, r.output
    assert "recomputed" in r.output
    assert out.read_text() == write_aut(read(parse_spec((STRATEGIES / "counter.spc").read_text()),
                                             "counter_ours.aut"))


def test_convert_recompute_of_aut_v0_marks_initial_nodes(tmp_path):
    out = tmp_path / "f.json"
    r = convert(STRATEGIES / "follow_gr1c_v0.aut", "--spec", STRATEGIES / "follow.spc",
                "--recompute-annotation", "-o", out)
    assert r.exit_code == 0, r.output
    spec, game = load("follow.spc")
    s = read_strategy(out.read_text(), str(out), spec)
    assert verify(game, s).ok and s.initial_nodes()


@pytest.mark.parametrize("fmt", ["json", "aut"])
def test_convert_of_aut_v0_keeps_its_initial_nodes(tmp_path, fmt):
    """aut version 0 has no initial flags: a plain convert flags them as
    verify and patch do (it used to write every node non-initial)."""
    out = tmp_path / f"f.{fmt}"
    r = convert(STRATEGIES / "follow_gr1c_v0.aut", "--spec", STRATEGIES / "follow.spc", "-t", fmt, "-o", out)
    assert r.exit_code == 0, r.output
    assert "taken as initial" in r.output
    spec, game = load("follow.spc")
    s = read_strategy(out.read_text(), str(out), spec)
    assert s.initial_nodes() and verify(game, s, annotation=False).ok


def test_convert_recompute_refuses_a_losing_strategy(tmp_path):
    out = tmp_path / "c.aut"
    r = convert(STRATEGIES / "counter_gr1c_stuck.aut", "--spec", STRATEGIES / "counter.spc",
                "--recompute-annotation", "-o", out)
    assert r.exit_code == 1, r.output
    assert "objective" in r.output and not out.exists()


def test_convert_recompute_needs_the_spec(tmp_path):
    g = tmp_path / "g.json"
    assert convert(STRATEGIES / "counter_ours.aut", "--spec", STRATEGIES / "counter.spc", "-o", g).exit_code == 0
    r = convert(g, "--recompute-annotation")
    assert r.exit_code == 2 and "--spec" in r.output


def test_convert_recompute_refuses_a_reachability_strategy(tmp_path):
    """No SYSGOAL: a GR(1) game to synth, a "block the environment" game to
    rg; the JSON rg wrote says which, and its annotation is rg's."""
    from click.testing import CliRunner

    from gr1patch.cli.main import cli

    spec = tmp_path / "b.spc"
    spec.write_text("ENV: e;\nSYS: s;\nENVTRANS: [](!s);\n")
    rg = tmp_path / "rg.json"
    assert CliRunner().invoke(cli, ["rg", str(spec), "-o", str(rg)]).exit_code == 0
    out = tmp_path / "c.json"
    r = convert(rg, "--spec", spec, "--recompute-annotation", "-o", out)
    assert r.exit_code == 2, r.output
    assert "reachability game's strategy" in r.output and not out.exists()
