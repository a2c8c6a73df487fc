"""``verify``: mutations of good strategies are caught by the right check;
synthesized strategies pass; gr1c-convention aut files with --no-annotation."""

from __future__ import annotations

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gen import init_and_spec
from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec
from gr1patch.grammar import InitMode, parse_spec
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver.formats import read_strategy, write_aut, write_json
from gr1patch.solver.verify import _between, mark_initial, strongly_connected, verify

HERE = Path(__file__).parent / "strategies"

try:
    import dd.cudd  # noqa: F401

    BACKENDS = ["cudd", "autoref"]
except ImportError:  # pragma: no cover
    BACKENDS = ["autoref"]


@pytest.fixture(params=BACKENDS)
def backend(request):
    return request.param


def game_of(name: str, backend=None, init=InitMode.ALL_ENV_EXIST_SYS_INIT):
    spec = parse_spec((HERE / name).read_text(), str(HERE / name), init=init)
    return compile_spec(spec, backend=backend)


def game_text(text: str, backend=None, init=InitMode.ALL_ENV_EXIST_SYS_INIT):
    return compile_spec(parse_spec(text, "<test>", init=init), backend=backend)


def strategy(game, rows) -> Strategy:
    """rows: (state, mode, rgrad, initial, successors)."""
    decl = lambda v: (v.name, None if v.is_bool else (v.low, v.high))  # noqa: E731
    return Strategy(
        [decl(v) for v in game.env_vars],
        [decl(v) for v in game.sys_vars],
        [Node(tuple(s), m, r, i, list(t)) for s, m, r, i, t in rows],
    )


# Counter (tests/strategies/counter.spc), Definition 1 annotation by hand.
COUNTER = [
    ((4,), 0, 4, True, [1]),
    ((3,), 0, 3, False, [2]),
    ((2,), 0, 2, False, [3]),
    ((1,), 0, 1, False, [4]),
    ((0,), 0, 0, False, [5]),
    ((1,), 1, 3, False, [6]),
    ((2,), 1, 2, False, [7]),
    ((3,), 1, 1, False, [8]),
    ((4,), 1, 0, False, [1]),
]

# follow.spc: (x, y); node 0 waits while x stays false (blocking env goal x).
FOLLOW = [
    ((0, 0), 0, 1, True, [0, 1]),
    ((1, 1), 0, 0, False, [0]),
]


def kinds(result):
    return result.kinds()


def test_between_is_cyclic():
    assert _between(0, 1, 3) == []
    assert _between(0, 2, 3) == [1]
    assert _between(2, 1, 3) == [0]
    assert _between(1, 1, 3) == [2, 0]
    assert _between(0, 0, 1) == []


def test_good_counter(backend):
    g = game_of("counter.spc", backend)
    r = verify(g, strategy(g, COUNTER))
    assert r.ok, r.report()
    assert r.nodes == 9 and r.edges == 9 and r.initial == 1
    assert r.summary().startswith("OK")


def test_good_follow(backend):
    g = game_of("follow.spc", backend)
    r = verify(g, strategy(g, FOLLOW))
    assert r.ok, r.report()


def mutate(rows, fn):
    rows = copy.deepcopy(rows)
    rows = [list(r) for r in rows]
    fn(rows)
    return [tuple(r) for r in rows]


# (spec, rows, mutation, expected kinds exactly)
MUTATIONS = {
    "drop edge": ("follow.spc", FOLLOW, lambda rs: rs[0][4].remove(1), {"missing-move"}),
    "drop the only edge": ("counter.spc", COUNTER, lambda rs: rs[2][4].clear(), {"missing-move"}),
    "redirect edge": ("counter.spc", COUNTER, lambda rs: rs[1].__setitem__(4, [3]),
                      {"illegal-sys"}),
    "redirect edge (env part)": ("follow.spc", FOLLOW, lambda rs: rs[1].__setitem__(4, [1]),
                                 {"illegal-env", "missing-move"}),
    "add illegal successor": ("counter.spc", COUNTER, lambda rs: rs[0][4].append(4), {"illegal-sys"}),
    "add illegal env successor": ("follow.spc", FOLLOW, lambda rs: rs[1][4].append(1), {"illegal-env"}),
    "value out of domain": ("counter.spc", COUNTER, lambda rs: rs[2].__setitem__(0, (7,)),
                            {"domain", "missing-move"}),
    "remove initial flag": ("counter.spc", COUNTER, lambda rs: rs[0].__setitem__(3, False), {"initial"}),
    "raise rgrad": ("counter.spc", COUNTER, lambda rs: rs[2].__setitem__(2, 5), {"annotation-progress"}),
    "rgrad zero off goal": ("counter.spc", COUNTER, lambda rs: rs[2].__setitem__(2, 0),
                            {"annotation-goal", "annotation-advance"}),
    "rgrad positive at goal": ("counter.spc", COUNTER, lambda rs: rs[4].__setitem__(2, 1),
                               {"annotation-goal", "annotation-progress", "annotation-mode"}),
    "unknown rgrad": ("counter.spc", COUNTER, lambda rs: rs[3].__setitem__(2, -1), {"annotation-range"}),
    "mode out of range": ("counter.spc", COUNTER, lambda rs: rs[3].__setitem__(1, 2), {"annotation-range"}),
    "change mode": ("counter.spc", COUNTER, lambda rs: rs[2].__setitem__(1, 1), {"annotation-mode"}),
    "mode skips a goal": ("counter.spc", COUNTER, lambda rs: rs[5].__setitem__(1, 0),
                          {"annotation-advance", "annotation-mode"}),
    "dangling successor": ("counter.spc", COUNTER, lambda rs: rs[8][4].append(42), {"edge"}),
    "negative successor": ("counter.spc", COUNTER, lambda rs: rs[8][4].append(-1), {"edge"}),
    "successor not an int": ("counter.spc", COUNTER, lambda rs: rs[8][4].append("0"), {"edge"}),
    "fractional successor": ("counter.spc", COUNTER, lambda rs: rs[8][4].append(0.5), {"edge"}),
}


@pytest.mark.parametrize("name", sorted(MUTATIONS))
def test_mutation_caught(name, backend):
    spec, rows, fn, expected = MUTATIONS[name]
    g = game_of(spec, backend)
    r = verify(g, strategy(g, mutate(rows, fn)))
    assert not r.ok
    assert kinds(r) == expected, r.report()
    assert "FAILED" in r.summary()


def test_change_value_in_state(backend):
    # y=2 -> y=3 in node 2: the edge 1 -> 2 becomes 3 -> 3 (legal) but 2 -> 3
    # is now 3 -> 1 (illegal), and the annotation breaks.
    g = game_of("counter.spc", backend)
    rows = mutate(COUNTER, lambda rs: rs[2].__setitem__(0, (3,)))
    r = verify(g, strategy(g, rows))
    assert "illegal-sys" in kinds(r)
    r2 = verify(g, strategy(g, rows), annotation=False)
    assert kinds(r2) == {"illegal-sys"}


def test_objective_independent_of_annotation(backend):
    # 4 <-> 3 forever: legal, never reaches goal y=0.
    g = game_of("counter.spc", backend)
    rows = [((4,), 0, 4, True, [1]), ((3,), 0, 3, False, [0])]
    r = verify(g, strategy(g, rows), annotation=False)
    assert kinds(r) == {"objective"}
    assert r.violations["objective"][0].states == [{"y": 4}, {"y": 3}]


def test_objective_with_env_goals(backend):
    # y stays 0 whatever x does: the cycle meets env goal x and misses sys goal y.
    text = "ENV: x; SYS: y; SYSINIT: !y; SYSTRANS: []!y' | x; ENVGOAL: []<>x; SYSGOAL: []<>y;"
    g = game_text(text, backend)
    rows = [((0, 0), 0, 1, True, [0, 1]), ((1, 0), 0, 1, True, [0, 1])]
    r = verify(g, strategy(g, rows), annotation=False)
    assert kinds(r) == {"objective"}
    # The same moves where the env may never raise x: blocking is winning.
    text2 = "ENV: x; SYS: y; ENVINIT: !x; SYSINIT: !y; ENVTRANS: []!x'; ENVGOAL: []<>x; SYSGOAL: []<>y;"
    g2 = game_text(text2, backend)
    r2 = verify(g2, strategy(g2, [((0, 0), 0, 1, True, [0])]))
    assert r2.ok, r2.report()


def test_dead_end_is_fine(backend):
    # From y=1 the environment has no move: the system wins there.
    text = "ENV: x; SYS: y; ENVINIT: !x; SYSINIT: !y; ENVTRANS: []!y; SYSGOAL: []<>y;"
    g = game_text(text, backend)
    rows = [((0, 0), 0, 1, True, [1, 2]), ((0, 1), 0, 0, False, []), ((1, 1), 0, 0, False, [])]
    r = verify(g, strategy(g, rows))
    assert r.ok, r.report()


def test_multiple_goals_advance_at_once(backend):
    # y=0 satisfies goals 0 and 1, so the mode may jump 0 -> 2 (Definition 1, rule 3).
    text = (HERE / "counter.spc").read_text().replace(
        "SYSGOAL: []<>y=0 & []<>y=4;", "SYSGOAL: []<>y=0 & []<>y<=1 & []<>y=4;"
    )
    g = game_text(text, backend)
    rows = [
        ((4,), 0, 4, True, [1]),
        ((3,), 0, 3, False, [2]),
        ((2,), 0, 2, False, [3]),
        ((1,), 0, 1, False, [4]),
        ((0,), 0, 0, False, [5]),
        ((1,), 2, 3, False, [6]),
        ((2,), 2, 2, False, [7]),
        ((3,), 2, 1, False, [8]),
        ((4,), 2, 0, False, [1]),
    ]
    assert verify(g, strategy(g, rows)).ok
    # Jumping 2 -> 1 at y=4 would skip goal 0 (y=0), which y=4 does not satisfy.
    bad = mutate(rows, lambda rs: rs[8].__setitem__(4, [9]) or rs.append([(3,), 1, 2, False, [2]]))
    r = verify(g, strategy(g, bad))
    assert "annotation-advance" in kinds(r)


def test_single_goal_self_mode():
    text = "SYS: y; SYSGOAL: []<>y;"
    g = game_text(text)
    assert verify(g, strategy(g, [((1,), 0, 0, True, [0])])).ok
    assert verify(g, strategy(g, [((0,), 0, 1, True, [1]), ((1,), 0, 0, False, [1])])).ok


def test_initial_coverage_default(backend):
    text = "ENV: x; SYS: y [0,2]; SYSINIT: y=1; SYSTRANS: []y'=1; SYSGOAL: []<>y=1;"
    g = game_text(text, backend)
    good = [((0, 1), 0, 0, True, [0, 1]), ((1, 1), 0, 0, True, [0, 1])]
    assert verify(g, strategy(g, good)).ok
    missing = mutate(good, lambda rs: rs[1].__setitem__(3, False))
    r = verify(g, strategy(g, missing))
    assert kinds(r) == {"initial"}
    assert r.violations["initial"][0].states == [{"x": 1}]
    # an initial node that violates SYSINIT is reported too
    wrong = good + [((0, 2), 0, 1, True, [0, 1])]
    assert kinds(verify(g, strategy(g, wrong))) == {"initial"}


def test_initial_coverage_all_init(backend):
    text = "ENV: x; SYS: y; ENVINIT: x | y; SYSTRANS: []y'; SYSGOAL: []<>y;"
    g = game_text(text, backend, init=InitMode.ALL_INIT)
    rows = [
        ((1, 0), 0, 1, True, [2, 3]),
        ((0, 1), 0, 0, True, [2, 3]),
        ((0, 1), 0, 0, False, [2, 3]),
        ((1, 1), 0, 0, False, [2, 3]),
    ]
    r = verify(g, strategy(g, rows), init=InitMode.ALL_INIT)
    assert kinds(r) == {"initial"}  # (1,1) satisfies ENVINIT & SYSINIT, not initial
    rows[3] = ((1, 1), 0, 0, True, [2, 3])
    assert verify(g, strategy(g, rows), init="ALL_INIT").ok


def test_initial_one_side_sys(backend):
    text = "ENV: x; SYS: y; SYSINIT: y & x; SYSTRANS: []y'; SYSGOAL: []<>y;"
    g = game_text(text, backend, init=InitMode.ONE_SIDE_INIT)
    one = [((1, 1), 0, 0, True, [1, 2]), ((0, 1), 0, 0, False, [1, 2]), ((1, 1), 0, 0, False, [1, 2])]
    assert verify(g, strategy(g, one), init=InitMode.ONE_SIDE_INIT).ok
    none = mutate(one, lambda rs: rs[0].__setitem__(3, False))
    assert kinds(verify(g, strategy(g, none), init=InitMode.ONE_SIDE_INIT)) == {"initial"}


def test_vacuous_empty_strategy(backend):
    g = game_text("ENV: x; SYS: y; ENVINIT: x & !x;", backend)
    assert verify(g, strategy(g, [])).ok


def test_variables_mismatch():
    g = game_of("counter.spc")
    s = strategy(g, COUNTER)
    s.sys = [("y", (0, 5))]
    r = verify(g, s)
    assert kinds(r) == {"variables"}
    s.sys = [("z", (0, 4))]
    assert kinds(verify(g, s)) == {"variables"}


def test_first_twenty_and_counts():
    text = "SYS: y [0,40]; SYSGOAL: []<>y=0;"
    g = game_text(text)
    rows = [((k,), 0, 0, k == 0, [k]) for k in range(41)]
    r = verify(g, strategy(g, rows))
    assert r.counts["annotation-goal"] == 40
    assert len(r.violations["annotation-goal"]) == 20
    assert "first 20 shown" in r.report()


def test_mark_initial():
    g = game_of("follow.spc")
    s = strategy(g, [(st_, m, rg, False, t) for st_, m, rg, _, t in FOLLOW])
    assert mark_initial(g, s) == 1
    assert verify(g, s).ok


# ---------------------------------------------------------------- synthesis


def synthesize_or_none(game, init):
    from gr1patch.solver import Unrealizable, synthesize

    try:
        return synthesize(game, init).strategy
    except Unrealizable:
        return None


@pytest.mark.parametrize("name", ["counter.spc", "follow.spc"])
def test_synthesized_passes(name, backend):
    g = game_of(name, backend)
    s = synthesize_or_none(g, InitMode.ALL_ENV_EXIST_SYS_INIT)
    assert s is not None
    r = verify(g, s)
    assert r.ok, r.report(s)


def test_synthesized_with_env_dead_ends(backend):
    # From s0=0 the environment has no legal move (the system wins there);
    # found by the property below: synthesis must not need a move there.
    g = game_text("ENV:; SYS: s0 [0,2] s1; ENVTRANS: [](s0=0 -> False);", backend)
    s = synthesize_or_none(g, InitMode.ALL_ENV_EXIST_SYS_INIT)
    assert s is not None
    assert verify(g, s).ok


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(init_and_spec())
def test_every_synthesized_strategy_verifies(case):
    init, spec = case
    g = compile_spec(spec)
    s = synthesize_or_none(g, init)
    if s is None:
        return
    r = verify(g, s, init=init)
    assert r.ok, r.report(s)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(init_and_spec(), st.data())
def test_dropped_edge_of_synthesized_strategy_is_caught(case, data):
    init, spec = case
    g = compile_spec(spec)
    s = synthesize_or_none(g, init)
    if s is None or not any(n.trans for n in s.nodes):
        return
    i = data.draw(st.sampled_from([k for k, n in enumerate(s.nodes) if n.trans]))
    node = s.nodes[i]
    j = node.trans.pop(data.draw(st.integers(0, len(node.trans) - 1)))
    n_env = len(g.env_vars)
    env_part = s.nodes[j].state[:n_env]
    r = verify(g, s, init=init)
    if all(s.nodes[k].state[:n_env] != env_part for k in node.trans):
        assert "missing-move" in r.kinds(), r.report(s)


# --------------------------------------------------------------------- CLI


def run(*args):
    result = CliRunner().invoke(cli, list(args))
    # The kept traceback links back to the calling test's frame: a cycle that
    # lets the GC free a CUDD manager before its nodes ("Still N nodes
    # referenced upon shutdown").  Break it.
    if result.exception is not None:
        result.exception.__traceback__ = None
    result.exc_info = None
    return result


def test_cli_ok_and_json():
    r = run("verify", str(HERE / "counter.spc"), str(HERE / "counter_ours.aut"))
    assert r.exit_code == 0, r.output
    assert r.output.startswith("OK:") and r.output.count("\n") == 1
    r = run("verify", "--json", str(HERE / "counter.spc"), str(HERE / "counter_ours.aut"))
    assert r.exit_code == 0
    assert json.loads(r.output)["ok"] is True


def test_cli_json_strategy_round_trip(tmp_path):
    g = game_of("follow.spc")
    p = tmp_path / "s.json"
    p.write_text(write_json(strategy(g, FOLLOW)))
    assert run("verify", str(HERE / "follow.spc"), str(p)).exit_code == 0
    bad = strategy(g, mutate(FOLLOW, lambda rs: rs[0][4].remove(1)))
    p.write_text(write_json(bad))
    r = run("verify", "--json", str(HERE / "follow.spc"), str(p))
    assert r.exit_code == 1
    data = json.loads(r.output)
    assert data["counts"] == {"missing-move": 1}
    assert data["violations"]["missing-move"][0]["nodes"] == ["0"]


def test_cli_variable_mismatch_is_a_violation(tmp_path):
    g = game_of("counter.spc")
    s = strategy(g, COUNTER)
    s.sys = [("z", (0, 4))]
    p = tmp_path / "s.json"
    p.write_text(write_json(s))
    del g  # (a game alive across CliRunner made CUDD warn at GC time)
    r = run("verify", str(HERE / "counter.spc"), str(p))
    assert r.exit_code == 1 and "variables" in r.output


def test_cli_bad_input(tmp_path):
    bad = tmp_path / "bad.aut"
    bad.write_text("1\n0 4 1 0 4 7\n")
    r = run("verify", str(HERE / "counter.spc"), str(bad))
    assert r.exit_code == 2
    assert "bad.aut" in r.output and ":2" in r.output
    spec = tmp_path / "bad.spc"
    spec.write_text("SYS: y;\nSYSTRANS: [] (y ;\n")
    r = run("verify", str(spec), str(HERE / "counter_ours.aut"))
    assert r.exit_code == 2 and "bad.spc:2" in r.output
    r = run("verify", str(HERE / "counter.spc"), str(tmp_path / "absent.json"))
    assert r.exit_code == 2


def test_cli_program_exit_codes():
    # through the console-script entry point (exit codes as the shell sees them)
    cmd = [sys.executable, "-c", "from gr1patch.cli.main import main; main()", "verify"]
    ok = subprocess.run(cmd + [str(HERE / "counter.spc"), str(HERE / "counter_ours.aut")],
                        capture_output=True, text=True)
    assert ok.returncode == 0, ok.stderr
    bad = subprocess.run(cmd + [str(HERE / "counter.spc"), str(HERE / "counter_gr1c.aut")],
                         capture_output=True, text=True)
    assert bad.returncode == 1


# gr1c-convention files (hand-written): structure and objective only.
GR1C = [
    ("counter.spc", "counter_gr1c.aut", set()),
    ("counter.spc", "counter_gr1c_stuck.aut", {"objective"}),
    ("counter.spc", "counter_gr1c_jump.aut", {"illegal-sys"}),
    ("follow.spc", "follow_gr1c.aut", set()),
    ("follow.spc", "follow_gr1c_v0.aut", set()),
    ("follow.spc", "follow_gr1c_missing.aut", {"missing-move"}),
    ("follow.spc", "follow_gr1c_illegal_env.aut", {"illegal-env"}),
]


@pytest.mark.parametrize("spec,aut,expected", GR1C)
def test_gr1c_strategies_no_annotation(spec, aut, expected):
    r = run("verify", "--no-annotation", "--json", str(HERE / spec), str(HERE / aut))
    data = json.loads(r.output)
    assert set(data["counts"]) == expected
    assert r.exit_code == (1 if expected else 0)


def test_strategy_without_annotation_is_checked_without_it(tmp_path):
    r = run("verify", str(HERE / "counter.spc"), str(HERE / "counter_unknown.aut"))
    assert r.exit_code == 0, r.output
    assert "no reach annotation" in r.output and "annotation (Definition 1)" not in r.output
    # Unknown is no licence for a losing strategy: the objective is still checked.
    stuck = tmp_path / "stuck.aut"
    stuck.write_text("1\n0 4 1 0 -1 1\n1 3 0 0 -1 0\n")
    r = run("verify", str(HERE / "counter.spc"), str(stuck))
    assert r.exit_code == 1 and "objective" in r.output


def test_gr1c_annotation_is_not_definition_1():
    r = run("verify", str(HERE / "counter.spc"), str(HERE / "counter_gr1c.aut"))
    assert r.exit_code == 1 and "annotation-mode" in r.output


def _as_gr1c_json(aut_name: str, tmp_path) -> Path:
    """The aut file as gr1c writes JSON: ids like memory addresses, the
    producer under "gr1c", "extra" a free string."""
    spec = parse_spec((HERE / "counter.spc").read_text())
    s = read_strategy((HERE / aut_name).read_text(), aut_name, spec)
    ids = [f"0x55d2b9a3e{k:03x}" for k in range(len(s.nodes))]
    data = {"version": 1, "gr1c": "0.13.0", "date": "2026-12-01 10:00:00", "extra": "",
            "ENV": [{n: "boolean" if d is None else list(d)} for n, d in s.env],
            "SYS": [{n: "boolean" if d is None else list(d)} for n, d in s.sys],
            "nodes": {ids[k]: {"state": list(n.state), "mode": n.mode, "rgrad": n.rgrad, "initial": n.initial,
                               "trans": [ids[j] for j in n.trans]} for k, n in enumerate(s.nodes)}}
    out = tmp_path / (aut_name + ".json")
    out.write_text(json.dumps(data))
    return out


def test_gr1c_json_is_checked_without_definition_1_by_default(tmp_path):
    """gr1c's files must work unchanged: its JSON says it is gr1c's, so its
    annotation (another convention) is not held against Definition 1."""
    r = run("verify", str(HERE / "counter.spc"), str(_as_gr1c_json("counter_gr1c.aut", tmp_path)))
    assert r.exit_code == 0, r.output
    assert "read as gr1c's (its JSON says so)" in r.output
    r = run("verify", str(HERE / "counter.spc"), str(_as_gr1c_json("counter_gr1c_stuck.aut", tmp_path)))
    assert r.exit_code == 1 and "objective" in r.output
    # Without its "gr1c" key the file still reads as gr1c's, and the note says why.
    bare = tmp_path / "bare.json"
    data = json.loads(_as_gr1c_json("counter_gr1c.aut", tmp_path).read_text())
    del data["gr1c"], data["extra"]
    bare.write_text(json.dumps(data))
    r = run("verify", str(HERE / "counter.spc"), str(bare))
    assert r.exit_code == 0, r.output
    assert "read as gr1c's (its JSON has no gr1patch metadata in \"extra\")" in r.output


def test_empty_sysgoal_failure_points_at_reach(tmp_path):
    """A reachability strategy that lost its JSON tag (through aut) fails as
    a GR(1) one; the note says to check it with --reach."""
    spec = tmp_path / "s.spc"
    spec.write_text("ENV: x;\nSYS: y;\nENVTRANS: [](y -> x');\nENVINIT: !x;\nENVTRANS: [](x -> False);\n")
    a, aut, b = tmp_path / "a.json", tmp_path / "a.aut", tmp_path / "b.json"
    assert run("rg", str(spec), "-o", str(a)).exit_code == 0
    assert run("convert", str(a), "-t", "aut", "-o", str(aut)).exit_code == 0
    assert run("convert", str(aut), "--spec", str(spec), "-o", str(b)).exit_code == 0
    r = run("verify", str(spec), str(b))
    assert r.exit_code == 1 and "checked with --reach" in r.output
    assert run("verify", str(spec), str(b), "--reach").exit_code == 0


def test_aut_round_trip_of_good_strategy():
    g = game_of("counter.spc")
    s = read_strategy(write_aut(strategy(g, COUNTER)), "<aut>", g.spec)
    assert verify(g, s).ok


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 30).flatmap(lambda n: st.tuples(
    st.lists(st.lists(st.integers(0, n - 1), max_size=4), min_size=n, max_size=n),
    st.sets(st.integers(0, n - 1)))))
def test_strongly_connected_matches_networkx(graph):
    import networkx as nx

    succs, keep = graph
    g = nx.DiGraph()
    g.add_nodes_from(keep)
    g.add_edges_from((v, w) for v in keep for w in succs[v] if w in keep)
    expected = sorted(sorted(c) for c in nx.strongly_connected_components(g))
    assert sorted(sorted(c) for c in strongly_connected(sorted(keep), succs)) == expected
