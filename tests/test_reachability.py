"""Reachability games (gr1c's ``rg``): solver against the explicit one,
strategies with terminal goal nodes, ``verify --reach`` and the ``rg`` command."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings

from gen import init_and_spec, spec_text
from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec, reach_game
from gr1patch.grammar import InitMode, parse_spec, parse_spec_file
from gr1patch.solver import Node, Unrealizable, realizable
from gr1patch.solver.explicit import ExplicitGame
from gr1patch.solver.reachability import (
    is_reach_strategy,
    reach_winning_set,
    realizable_reach,
    synthesize_reach,
)
from gr1patch.solver.verify import verify

CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c"

# gr1c's examples/trivial_reach.spc, with its two SYSGOAL lines.
TRIVIAL_REACH = """
ENV: x;
SYS: y;
ENVINIT: x;
ENVTRANS:;
ENVGOAL: []<>x&y;
SYSINIT: !y;
SYSTRANS:;
SYSGOAL:<>y;
"""
NO_GOAL = TRIVIAL_REACH.replace("SYSGOAL:<>y;", "SYSGOAL:;")
NO_GOAL_NO_ENVGOAL = NO_GOAL.replace("ENVGOAL: []<>x&y;", "")

# The system wins by taking y: from then on the environment has no legal move.
BLOCK_ENV = """
ENV: x;
SYS: y;
ENVTRANS: [](y -> x') & [](y -> !x');
SYSINIT: !y;
"""

# At the goal the system has no legal move left: the play is over anyway.
DEAD_END_GOAL = """
SYS: y;
SYSINIT: !y;
SYSTRANS: [](!y);
SYSGOAL: <>y;
"""


def game_of(text: str, backend: str = "cudd", init=InitMode.ALL_ENV_EXIST_SYS_INIT):
    return compile_spec(parse_spec(text, "t.spc", init=init), backend=backend)


@pytest.fixture(params=["cudd", "autoref"])
def backend(request):
    return request.param


def test_reaching_the_goal_ends_the_play(backend):
    game = game_of(TRIVIAL_REACH, backend)
    s = synthesize_reach(game).strategy
    assert is_reach_strategy(s)
    (first,) = [n for n in s.nodes if n.initial]
    assert first.state == (1, 0) and first.rgrad == 1
    # every env move answered by y' = 1: the goal, where the play ends
    assert sorted(s.nodes[j].state for j in first.trans) == [(0, 1), (1, 1)]
    assert all(s.nodes[j].rgrad == 0 and s.nodes[j].trans == [] for j in first.trans)
    assert verify(game, s, reach=True).ok


def test_no_goal_is_won_by_keeping_the_environment_from_its_goal(backend):
    # the comment of gr1c's trivial_reach.spc: winning "only with infinite plays"
    game = game_of(NO_GOAL, backend)
    s = synthesize_reach(game).strategy
    assert all(n.state[1] == 0 and n.trans for n in s.nodes)
    assert verify(game, s, reach=True).ok


def test_no_goal_and_no_env_goal_is_unrealizable(backend):
    with pytest.raises(Unrealizable):
        synthesize_reach(game_of(NO_GOAL_NO_ENVGOAL, backend))


def test_blocking_the_environment_wins(backend):
    game = game_of(BLOCK_ENV, backend)
    s = synthesize_reach(game).strategy
    ends = [n for n in s.nodes if not n.trans]
    assert ends and all(n.state[1] == 1 for n in ends)
    assert verify(game, s, reach=True).ok


def test_a_goal_without_a_system_move_still_counts(backend):
    game = game_of(DEAD_END_GOAL, backend)
    assert realizable_reach(game).realizable
    s = synthesize_reach(game).strategy
    assert [n.state for n in s.nodes] == [(0,), (1,)]
    assert verify(game, s, reach=True).ok
    # the same spec read as GR(1) ([]<> y) is lost: y can never be left or kept
    gr1 = game_of(DEAD_END_GOAL.replace("<>y", "[]<>y"), backend)
    assert not realizable(gr1).realizable


def test_reach_game_of_an_empty_sysgoal_is_false():
    game = game_of(NO_GOAL)
    assert game.sys_goals == [game.care]  # the GR(1) reading: []<> True
    assert reach_game(game).sys_goals == [game.bdd.false]


def test_a_gr1_game_is_no_reachability_game():
    with pytest.raises(ValueError, match="GR\\(1\\) game"):
        reach_game(game_of(TRIVIAL_REACH.replace("<>y", "[]<>y")))


# -- verify, reach mode -------------------------------------------------------


def test_verify_catches_a_dropped_answer():
    game = game_of(TRIVIAL_REACH)
    s = synthesize_reach(game).strategy
    bad = copy.deepcopy(s)
    bad.nodes[0].trans = bad.nodes[0].trans[:1]
    assert verify(game, bad, reach=True).kinds() == {"missing-move"}


def test_verify_catches_a_cycle_that_never_reaches_the_goal():
    game = game_of(TRIVIAL_REACH.replace("ENVGOAL: []<>x&y;", ""))
    s = synthesize_reach(game).strategy
    bad = copy.deepcopy(s)
    # stay at y = 0 forever: legal, but the goal is never reached
    bad.nodes[0].trans = [len(bad.nodes), 0]
    bad.nodes.append(Node((0, 0), 0, 1, False, [len(bad.nodes), 0]))
    assert "objective" in verify(game, bad, reach=True).kinds()
    assert verify(game, bad, reach=True, annotation=False).kinds() == {"objective"}


def test_verify_checks_edges_out_of_a_goal_node_for_legality_only():
    game = game_of(TRIVIAL_REACH.replace("SYSTRANS:;", "SYSTRANS: [](y -> y');"))
    s = synthesize_reach(game).strategy
    goal = s.nodes[0].trans[0]
    ok = copy.deepcopy(s)
    ok.nodes[goal].trans = [s.nodes[0].trans[1]]  # legal: y stays 1
    assert verify(game, ok, reach=True).ok
    bad = copy.deepcopy(s)
    bad.nodes[goal].trans = [0]  # y 1 -> 0: SYSTRANS forbids it
    assert verify(game, bad, reach=True).kinds() == {"illegal-sys"}


def test_no_play_continues_past_a_goal_node():
    game = game_of(TRIVIAL_REACH.replace("ENVGOAL: []<>x&y;", ""))
    s = synthesize_reach(game).strategy
    after = copy.deepcopy(s)
    # after the goal: y = 0 forever, a cycle that would lose were the play on
    a, b = len(after.nodes), len(after.nodes) + 1
    after.nodes += [Node((0, 0), 0, 1, False, [a, b]), Node((1, 0), 0, 1, False, [a, b])]
    after.nodes[s.nodes[0].trans[0]].trans = [a, b]
    assert verify(game, after, reach=True, annotation=False).ok
    assert "objective" in verify(game, after, annotation=False).kinds()


def test_the_gr1_reading_of_a_reach_strategy_fails():
    # rule 3 is void and the play ends at the goal only in a reachability game
    game = game_of(NO_GOAL)
    s = synthesize_reach(game).strategy
    assert not verify(game, s).ok


# -- against the explicit solver --------------------------------------------


@pytest.mark.parametrize("text, verdict", [
    (TRIVIAL_REACH, True), (NO_GOAL, True), (NO_GOAL_NO_ENVGOAL, False),
    (BLOCK_ENV, True), (DEAD_END_GOAL, True),
])
def test_explicit_solver_on_the_small_games(text, verdict):
    explicit = ExplicitGame(parse_spec(text, "t.spc"))
    assert explicit.realizable(win=explicit.reach_winning_set()) is verdict
    assert realizable_reach(game_of(text)).realizable is verdict


SETTINGS = settings(max_examples=250, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@SETTINGS
@given(init_and_spec(reach=True))
def test_winning_set_verdict_and_strategy_match_explicit(case):
    init, spec = case
    assert parse_spec(spec_text(spec), "g.spc", init=init) == spec
    game = compile_spec(spec)
    explicit = ExplicitGame(spec)
    win = explicit.reach_winning_set()
    assert set(game.states(reach_winning_set(reach_game(game)).z)) == {explicit.states[k] for k in win}
    verdict = explicit.realizable(init, win=win)
    assert realizable_reach(game, init).realizable == verdict
    if verdict:
        s = synthesize_reach(game, init).strategy
        check = verify(game, s, init, reach=True)
        assert check.ok, check.report(s)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(init_and_spec(reach=True))
def test_autoref_agrees(case):
    init, spec = case
    game = compile_spec(spec, backend="autoref")
    explicit = ExplicitGame(spec)
    assert realizable_reach(game, init).realizable == explicit.realizable(init, win=explicit.reach_winning_set())


def test_corpus_gridworld_dreach_walks_to_the_far_corner():
    path = CORPUS / "gridworld_dreach.spc"
    if not path.exists():
        pytest.skip("../shared/corpus is absent (a user's clone)")
    game = compile_spec(parse_spec_file(path))
    s = synthesize_reach(game).strategy
    names = [v.name for v in game.variables]
    cells = [names[n.state.index(1)] for n in s.nodes]
    # from Y_3_0 (its SYSINIT's cell the least-rank pick) three steps to Y_3_3
    assert cells == ["Y_3_0", "Y_3_1", "Y_3_2", "Y_3_3"]
    assert [n.rgrad for n in s.nodes] == [3, 2, 1, 0]


# -- the commands -------------------------------------------------------------


def run(args):
    result = CliRunner().invoke(cli, [str(a) for a in args])
    # The kept traceback would let the GC free a CUDD manager before its
    # nodes (see tests/test_verify.py): break it.
    if result.exception is not None:
        result.exception.__traceback__ = None
    result.exc_info = None
    return result


@pytest.fixture
def files(tmp_path):
    for name, text in [("reach.spc", TRIVIAL_REACH), ("nogoal.spc", NO_GOAL),
                       ("lost.spc", NO_GOAL_NO_ENVGOAL), ("gr1.spc", TRIVIAL_REACH.replace("<>y", "[]<>y"))]:
        (tmp_path / name).write_text(text)
    return tmp_path


def test_rg_writes_a_strategy_that_verify_accepts(files):
    out = files / "s.json"
    r = run(["rg", files / "reach.spc", "-o", out])
    assert r.exit_code == 0, r.output
    data = json.loads(out.read_text())
    assert len(data["nodes"]) == 3
    r = run(["verify", files / "reach.spc", out])
    assert r.exit_code == 0 and r.output.startswith("OK"), r.output
    assert "objective (reachability)" in r.output
    r = run(["verify", "--json", files / "reach.spc", out])
    assert json.loads(r.output)["game"] == "reachability"


def test_check_says_how_each_command_reads_the_goals(files):
    assert "1 goal (reachability game: <> f)" in run(["check", files / "reach.spc"]).output
    assert "for gr1patch rg: block the environment" in run(["check", files / "nogoal.spc"]).output


def test_dot_marks_where_the_play_ends(files):
    r = run(["rg", files / "reach.spc", "-t", "dot"])
    assert r.exit_code == 0
    ends = [line for line in r.output.splitlines() if "goal reached: the play ends" in line]
    assert len(ends) == 2 and all("penwidth=3" in line for line in ends)
    gr1 = run(["synth", files / "gr1.spc", "-t", "dot"]).output
    assert "digraph" in gr1 and "the play ends" not in gr1


def test_rg_realizability_only(files):
    r = run(["rg", "-r", files / "nogoal.spc"])
    assert (r.exit_code, r.output.strip()) == (0, "Realizable.")
    r = run(["rg", "-r", files / "lost.spc"])
    assert r.exit_code == 3 and "Unrealizable." in r.output


def test_rg_unrealizable_writes_nothing(files):
    out = files / "s.json"
    r = run(["rg", files / "lost.spc", "-o", out])
    assert r.exit_code == 3
    assert "Losing initial env valuations" in r.output
    assert not out.exists()


def test_empty_sysgoal_aut_needs_verify_reach(files):
    out = files / "s.aut"
    assert run(["rg", files / "nogoal.spc", "-t", "aut", "-o", out]).exit_code == 0
    # aut carries no "game": read as GR(1) (goal []<> True) it fails
    assert run(["verify", files / "nogoal.spc", out]).exit_code == 1
    r = run(["verify", "--reach", files / "nogoal.spc", out])
    assert r.exit_code == 0, r.output


def test_each_command_refuses_the_other_kind_of_game_naming_the_goal(files):
    r = run(["rg", files / "gr1.spc"])
    assert r.exit_code == 2
    assert "gr1.spc:9:" in r.output and "use gr1patch synth" in r.output
    for cmd in (["synth"], ["realizable"]):
        r = run(cmd + [files / "reach.spc"])
        assert r.exit_code == 2
        assert "reach.spc:9:11: error:" in r.output and "gr1patch rg" in r.output
    assert run(["rg", files / "nogoal.spc", "-o", files / "s.json"]).exit_code == 0
    r = run(["verify", "--reach", files / "gr1.spc", files / "s.json"])
    assert r.exit_code == 2 and "gr1.spc:9:" in r.output and "--reach asks for a reachability game" in r.output
    r = run(["verify", files / "gr1.spc", files / "s.json"])  # the JSON says "reachability"
    assert r.exit_code == 2 and "gr1.spc:9:" in r.output
    assert "s.json is a reachability game's strategy" in r.output


def test_patch_and_recompute_refuse_a_reachability_game(files):
    out = files / "s.json"
    assert run(["rg", files / "reach.spc", "-o", out]).exit_code == 0
    (files / "c.edc").write_text("blocksys 0\n")
    r = run(["patch", files / "reach.spc", "-a", out, "-e", files / "c.edc"])
    assert r.exit_code == 2 and "reachability game" in r.output
    r = run(["convert", out, "--spec", files / "reach.spc", "--recompute-annotation"])
    assert r.exit_code == 2 and "reachability game" in r.output
