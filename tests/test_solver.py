"""Compiler + solver: encoding, realizability under the init modes, synthesis, CLI."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_spec, parse_spec_file
from gr1patch.grammar.ast import InitMode
from gr1patch.solver import Unrealizable, realizable, synthesize, winning_set
from gr1patch.solver.formats import read_strategy, write_aut, write_json
from gr1patch.solver.reachability import synthesize_reach
from gr1patch.solver.verify import verify

CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c"
# Corpus specs that synthesize within a few seconds (2trolls and the 1024x1024
# gridworld belong in `gr1patch bench synth`).
LARGE = {"2trolls.spc", "gw2goals1obs_1024x1024_o8.spc"}


@pytest.fixture(params=["cudd", "autoref"])
def backend(request):
    return request.param


def solve(text: str, backend: str, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT):
    spec = parse_spec(text, "t.spc", init=init)
    return spec, compile_spec(spec, backend=backend)


COUNTER = """
SYS: y [0,4];
SYSINIT: y=4;
SYSTRANS: []((y=4) -> (y'=3 | y'=4)) & []((y=3) -> (y'=2 | y'=3 | y'=4))
  & []((y=2) -> (y'=1 | y'=2 | y'=3)) & []((y=1) -> (y'=0 | y'=1 | y'=2))
  & []((y=0) -> (y'=0 | y'=1));
SYSGOAL: []<>y=0 & []<>y=4;
"""



def test_a_cudd_manager_is_configured_as_dds_default():
    # new_manager starts smaller tables (startup time) but must leave CUDD's
    # limits where dd's defaults put them.
    dd_cudd = pytest.importorskip("dd.cudd")
    from gr1patch.compiler import new_manager

    assert new_manager("cudd").configure() == dd_cudd.BDD().configure()

def test_integer_encoding_excludes_values_above_the_domain(backend):
    _, game = solve("SYS: y [0,4];", backend)
    assert len(game.sys_vars[0].bits) == 3
    assert game.count(game.care) == 5
    assert sorted(s[0] for s in game.states(game.care)) == [0, 1, 2, 3, 4]


def test_domain_with_lower_bound_is_encoded_from_the_bound(backend):
    _, game = solve("SYS: t [-2,1];\nSYSGOAL: []<>(t = -2);", backend)
    assert game.count(game.care) == 4
    assert sorted(game.states(game.sys_goals[0])) == [(-2,)]


def test_env_moves_follow_envtrans(backend):
    _, game = solve("ENV: x [0,3];\nSYS: y;\nENVTRANS: [](x=1 -> (x'=2 | x'=3));", backend)
    assert game.env_moves((1, 0)) == [(2,), (3,)]
    assert game.env_moves((0, 1)) == [(0,), (1,), (2,), (3,)]


def test_counter_strategy_is_verified_and_annotated(backend):
    _, game = solve(COUNTER, backend)
    result = synthesize(game)
    s = result.strategy
    assert verify(game, s).ok
    assert [n.state for n in s.nodes if n.initial] == [(4,)]
    # Definition 1, item 1: rgrad 0 exactly at states satisfying goal `mode`.
    goals = {0: 0, 1: 4}
    for n in s.nodes:
        assert (n.rgrad == 0) == (n.state[0] == goals[n.mode])


def test_unrealizable_spec_raises_and_names_losing_valuations(backend):
    text = "ENV: x;\nSYS: y;\nSYSTRANS: [](y' <-> !x');\nSYSGOAL: []<>(y & x) ;\nENVTRANS: [](!x');"
    _, game = solve(text, backend)
    r = realizable(game)
    assert not r.realizable
    assert r.losing_examples(game) == [{"x": 0}, {"x": 1}]
    with pytest.raises(Unrealizable):
        synthesize(game)


def test_satisfiable_envinit_with_unsatisfiable_sysinit_is_unrealizable(backend):
    _, game = solve("ENV: x;\nSYS: y;\nSYSINIT: y & !y;", backend)
    assert not realizable(game).realizable


def test_unsatisfiable_envinit_is_vacuously_realizable_with_empty_strategy(backend):
    _, game = solve("ENV: x;\nSYS: y;\nENVINIT: x & !x;", backend)
    result = synthesize(game)
    assert result.realizability.vacuous and result.realizability.warnings
    assert result.strategy.nodes == []


def test_system_wins_by_blocking_an_env_goal(backend):
    # The env must visit x infinitely often but can only when y holds; the
    # system never sets y, so it wins by keeping the env goal false.
    text = "ENV: x;\nSYS: y;\nENVINIT: !x;\nSYSINIT: !y;\nENVTRANS: [](!y -> !x');\nENVGOAL: []<>x;\nSYSGOAL: []<>False;"
    _, game = solve(text, backend)
    result = synthesize(game)
    assert verify(game, result.strategy).ok
    assert all(n.rgrad > 0 for n in result.strategy.nodes)


def test_all_init_and_default_disagree_on_trivial_partwin(backend):
    text = (CORPUS / "trivial_partwin.spc").read_text() if CORPUS.exists() else None
    if text is None:
        pytest.skip("../shared/corpus is absent")
    _, default = solve(text, backend)
    assert realizable(default).realizable
    _, allinit = solve(text, backend, InitMode.ALL_INIT)
    assert not realizable(allinit, InitMode.ALL_INIT).realizable


def test_all_init_makes_every_initial_state_an_initial_node(backend):
    text = "ENV: x;\nSYS: y;\nSYSGOAL: []<>y;"
    _, game = solve(text, backend, InitMode.ALL_INIT)
    s = synthesize(game, InitMode.ALL_INIT).strategy
    assert sorted(n.state for n in s.nodes if n.initial) == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert verify(game, s, init=InitMode.ALL_INIT).ok


def test_one_side_init_with_sysinit_picks_one_state(backend):
    text = "ENV: x;\nSYS: y [0,3];\nSYSINIT: y = 2 | y = 3;\nSYSGOAL: []<>(y=0);"
    spec = parse_spec(text, "t.spc", init=InitMode.ONE_SIDE_INIT)
    game = compile_spec(spec, backend=backend)
    s = synthesize(game, InitMode.ONE_SIDE_INIT).strategy
    assert len([n for n in s.nodes if n.initial]) == 1
    assert verify(game, s, init=InitMode.ONE_SIDE_INIT).ok


def test_winning_set_returns_increasing_sublevels(backend):
    _, game = solve(COUNTER, backend)
    win = winning_set(game)
    for it in win.goals:
        for lo, hi in zip(it.y, it.y[1:]):
            assert (lo & ~hi) == game.false
        assert it.y[-1] == win.z


def test_output_is_deterministic(backend):
    _, g1 = solve(COUNTER, backend)
    _, g2 = solve(COUNTER, backend)
    a = write_json(synthesize(g1).strategy, date="2026-01-01 00:00:00")
    b = write_json(synthesize(g2).strategy, date="2026-01-01 00:00:00")
    assert a == b


def corpus_specs():
    if not CORPUS.exists():
        return []
    return sorted(p for p in CORPUS.rglob("*.spc") if p.name not in LARGE)


@pytest.mark.parametrize("path", corpus_specs(), ids=lambda p: str(p.relative_to(CORPUS)))
def test_corpus_spec_is_realizable_and_its_strategy_verifies(path, backend):
    spec = parse_spec_file(path)
    game = compile_spec(spec, backend=backend)
    result = (synthesize_reach if spec.reach else synthesize)(game)
    check = verify(game, result.strategy, reach=spec.reach)
    assert check.ok, check.report(result.strategy)
    text = write_json(result.strategy)
    assert read_strategy(text, "s.json").nodes == result.strategy.nodes
    assert read_strategy(write_aut(result.strategy), "s.aut", spec).nodes == result.strategy.nodes


def test_corpus_is_present_in_ci():
    if not CORPUS.exists():
        pytest.skip("../shared/corpus is absent (a user's clone)")
    assert corpus_specs()


# -- CLI ------------------------------------------------------------------


def run(args, input=None):
    return CliRunner().invoke(cli, args, input=input)


def test_cli_realizable_exit_codes(tmp_path):
    good = tmp_path / "c.spc"
    good.write_text(COUNTER)
    r = run(["realizable", str(good)])
    assert r.exit_code == 0 and r.output.strip() == "Realizable."
    bad = tmp_path / "u.spc"
    bad.write_text("ENV: x;\nSYS: y;\nSYSTRANS: [](y' <-> !x');\nSYSGOAL: []<>(y & x);\nENVTRANS: [](!x');")
    r = run(["realizable", str(bad)])
    assert r.exit_code == 3 and "Unrealizable." in r.output


def test_cli_unrealizable_because_sysinit_holds_nowhere_says_so(tmp_path):
    spec = tmp_path / "s.spc"
    spec.write_text("ENV: e;\nSYS: s [0,5];\nSYSINIT: s = 7;\nSYSGOAL: []<> s = 1;\n")
    r = run(["realizable", str(spec)])
    assert r.exit_code == 3, r.output
    assert "SYSINIT holds in no state within the domains of its variables" in r.output
    assert "Losing" not in r.output


def test_cli_synth_writes_each_format_atomically(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    for fmt in ("json", "aut", "dot", "txt"):
        out = tmp_path / f"s.{fmt}"
        r = run(["synth", str(spec), "-t", fmt, "-o", str(out)])
        assert r.exit_code == 0, r.output
        assert out.read_text()
    data = json.loads((tmp_path / "s.json").read_text())
    assert data["version"] == 1 and len(data["nodes"]) == 9
    assert run(["verify", str(spec), str(tmp_path / "s.json")]).exit_code == 0


def test_cli_synth_unrealizable_writes_nothing(tmp_path):
    spec = tmp_path / "u.spc"
    spec.write_text("SYS: y;\nSYSINIT: y;\nSYSTRANS: [](!y');\nSYSGOAL: []<>y;")
    out = tmp_path / "s.json"
    r = run(["synth", str(spec), "-o", str(out)])
    assert r.exit_code == 3
    assert not out.exists()


def _free_env(envinit: str) -> str:
    names = " ".join(f"e{i}" for i in range(12))
    return (f"ENV: {names};\nSYS: y;\nENVINIT: {envinit};\nENVGOAL: []<> e0;\n"
            "SYSTRANS: [](y' <-> e0');\nSYSGOAL: []<> y;\n")


@pytest.mark.parametrize("text, why", [
    (_free_env(""), "(4,096 initial nodes)"),
    (_free_env(" & ".join(f"!e{i}" for i in range(12))),
     "(the environment has 4,096 moves from e0=0, e1=0, e2=0, e3=0, e4=0, e5=0, e6=0, e7=0, e8=0, e9=0, "
     "e10=0, e11=0, y=1)"),
    (COUNTER, "(5 made, "),
])
def test_cli_synth_refuses_a_strategy_over_max_nodes_before_building_it(tmp_path, text, why):
    """Twelve free env variables: realizable at once, but 4,096 initial
    nodes, or 4,096 successors of one node (24 such variables took 18 GB);
    the refusal comes from counting, before the nodes are made."""
    spec = tmp_path / "s.spc"
    spec.write_text(text)
    out = tmp_path / "s.json"
    limit = "5" if text is COUNTER else "1000"
    r = run(["synth", str(spec), "--max-nodes", limit, "-o", str(out)])
    assert r.exit_code == 1, r.output
    assert f"{spec}: the strategy automaton would have more than {int(limit):,} nodes {why}" in r.stderr
    assert f"{spec} is realizable (gr1patch realizable decides it" in r.stderr
    assert not out.exists()


def test_cli_max_nodes_is_a_bound_not_a_guess(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    out = tmp_path / "s.json"
    for limit in ("9", "0"):
        r = run(["synth", str(spec), "--max-nodes", limit, "-o", str(out)])
        assert r.exit_code == 0, r.output
        assert len(json.loads(out.read_text())["nodes"]) == 9
    assert run(["synth", str(spec), "--max-nodes", "-1"]).exit_code == 2
    reach = tmp_path / "r.spc"
    reach.write_text("SYS: y [0,4];\nSYSINIT: y=4;\nSYSGOAL: <> y=0;\n")
    r = run(["rg", str(reach), "--max-nodes", "1"])
    assert r.exit_code == 1 and "(gr1patch rg -r decides it" in r.stderr


def test_cli_synth_verbose_logs_fixpoint_counters(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = CliRunner().invoke(cli, ["synth", str(spec), "-v", "-o", str(tmp_path / "s.json")])
    assert r.exit_code == 0
    assert "Pre calls" in r.output and "Z iterations" in r.output


def test_cli_bad_init_option_is_exit_2(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = run(["realizable", str(spec), "--init", "SOMETIMES"])
    assert r.exit_code == 2
    assert "ALL_INIT" in r.output


@pytest.mark.skipif(shutil.which("dot") is None, reason="graphviz dot is not installed")
def test_dot_output_is_accepted_by_graphviz(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    out = tmp_path / "s.dot"
    assert run(["synth", str(spec), "-t", "dot", "-o", str(out)]).exit_code == 0
    subprocess.run(["dot", "-Tsvg", str(out), "-o", str(tmp_path / "s.svg")], check=True)


def test_compile_text_caches_by_exact_text():
    from gr1patch.compiler.cache import clear, compile_text

    clear()
    a = compile_text(COUNTER, "c.spc")
    assert compile_text(COUNTER, "c.spc") is a
    b = compile_text(COUNTER + "\n# edited\n", "c.spc")
    assert b is not a and b[0] == a[0]


def test_forget_drops_one_compiled_text():
    from gr1patch.compiler.cache import clear, compile_text, forget

    clear()
    a = compile_text(COUNTER, "c.spc")
    b = compile_text(COUNTER + "\n# edited\n", "c.spc")
    forget(COUNTER, "c.spc")
    assert compile_text(COUNTER, "c.spc") is not a
    assert compile_text(COUNTER + "\n# edited\n", "c.spc") is b


@pytest.mark.parametrize("choice", ["auto", "on", "off"])
def test_cli_reorder_choices_give_verified_strategies(tmp_path, choice, monkeypatch):
    monkeypatch.delenv("GR1PATCH_REORDER", raising=False)
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    out = tmp_path / "s.json"
    r = run(["synth", str(spec), "--reorder", choice, "-o", str(out)])
    assert r.exit_code == 0, r.output
    assert run(["verify", str(spec), str(out), "--reorder", choice]).exit_code == 0


def test_auto_reorder_steps_in_when_the_declared_order_blows_up(monkeypatch):
    """ENV before SYS and a pair [](e_i' -> s_i') per variable: in the
    declared order the conjunction doubles with each pair (2**20 nodes
    here); auto starts over in the order of appearance, where each pair
    is adjacent (then sifts).  A gridworld keeps the declared order."""
    monkeypatch.delenv("GR1PATCH_REORDER", raising=False)
    n = 20
    text = (f"ENV: {' '.join(f'e{i}' for i in range(n))};\n"
            f"SYS: {' '.join(f's{i}' for i in range(n))};\n"
            f"SYSTRANS: {' & '.join(f'[](e{i}' + chr(39) + f' -> s{i}' + chr(39) + ')' for i in range(n))};\n"
            "SYSGOAL: []<>s0;\n")
    game = compile_spec(parse_spec(text, "pairs.spc"))
    assert game.sys_trans.dag_size < 10 * n
    assert realizable(game).realizable
    declared = [b for v in game.env_vars + game.sys_vars for b in v.bits]
    assert sorted(declared, key=game.bdd.level_of_var) != declared
    grid = compile_spec(parse_spec_file(Path(__file__).resolve().parents[1] / "specs" / "examples" / "gridworld.spc"))
    declared = [b for v in grid.env_vars + grid.sys_vars for b in v.bits]
    assert sorted(declared, key=grid.bdd.level_of_var) == declared


def _pairs_in_one_conjunct(n: int, form: str) -> str:
    q = chr(39)
    if form == "and":
        body = " & ".join(f"(e{i}{q} -> s{i}{q})" for i in range(n))
    else:
        body = "!(" + " | ".join(f"(e{i}{q} & !s{i}{q})" for i in range(n)) + ")"
    return (f"ENV: {' '.join(f'e{i}' for i in range(n))};\n"
            f"SYS: {' '.join(f's{i}' for i in range(n))};\n"
            f"SYSTRANS: [] ({body});\n"
            "SYSGOAL: []<>s0;\n")


@pytest.mark.parametrize("form", ["and", "or"])
def test_auto_reorder_watches_inside_one_conjunct(monkeypatch, form):
    """The same pairs inside ONE conjunct, as an ``&`` chain or (negated)
    an ``|`` chain: the watch is on every chain, so the declared order is
    given up before the conjunct is built whole (2**24 nodes here; it
    used to be: 50 such clauses over 100 variables ran out of memory).
    Measured as the compile fitting in 400 MB of address space."""
    resource = pytest.importorskip("resource")
    monkeypatch.delenv("GR1PATCH_REORDER", raising=False)
    code = ("import sys\n"
            "from gr1patch.grammar.parser import parse_spec\n"
            "from gr1patch.compiler import compile_spec\n"
            "from gr1patch.solver.realizability import realizable\n"
            "game = compile_spec(parse_spec(sys.stdin.read(), 'one.spc'))\n"
            "print(game.sys_trans.dag_size, realizable(game).realizable)\n")

    def limit_memory() -> None:
        resource.setrlimit(resource.RLIMIT_AS, (400 << 20, 400 << 20))

    n = 24
    r = subprocess.run([sys.executable, "-c", code], input=_pairs_in_one_conjunct(n, form),
                       capture_output=True, text=True, preexec_fn=limit_memory)
    assert r.returncode == 0, r.stderr[-500:]
    size, verdict = r.stdout.split()
    assert int(size) < 10 * n
    assert verdict == "True"


def test_order_of_appearance_takes_the_small_clauses_first():
    """A "some request" ENVTRANS naming every env variable first used to
    put all of them before any sys variable, the declared order again (300
    pairs: over 60 s; now under a second): the order of appearance takes
    the clauses of fewest variables first, so each pair stays adjacent."""
    from gr1patch.compiler.game import _appearance_order

    n, q = 6, chr(39)
    text = (f"ENV: {' '.join(f'e{i}' for i in range(n))};\nSYS: {' '.join(f's{i}' for i in range(n))} t;\n"
            f"ENVTRANS: [](" + " | ".join(f"e{i}{q}" for i in range(n)) + ");\n"
            "SYSTRANS: [] (" + " & ".join(f"(e{i}{q} -> s{i}{q})" for i in range(n)) + ");\n"
            "SYSGOAL: []<> s0;\n")
    order = [v.name for v in _appearance_order(parse_spec(text, "req.spc"))]
    assert all(abs(order.index(f"e{i}") - order.index(f"s{i}")) == 1 for i in range(n)), order
    assert order[-1] == "t"  # in no formula


def test_cli_bdd_and_reorder_choices_ignore_case(tmp_path, monkeypatch):
    # as --init does, and as GR1PATCH_REORDER/GR1PATCH_BDD read by the library do
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    assert run(["realizable", str(spec), "--reorder", "AUTO", "--bdd", "CUDD"]).exit_code == 0
    monkeypatch.setenv("GR1PATCH_REORDER", "Off")
    monkeypatch.setenv("GR1PATCH_BDD", "AutoRef")
    r = run(["realizable", str(spec), "-v"])
    assert r.exit_code == 0 and "(autoref" in r.output


def test_cli_bad_reorder_environment_is_exit_2(tmp_path, monkeypatch):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    monkeypatch.setenv("GR1PATCH_REORDER", "sometimes")
    r = run(["synth", str(spec)])
    assert r.exit_code == 2
    assert "auto" in r.output


@pytest.mark.parametrize("name, message", [
    ("GR1PATCH_BDD", "GR1PATCH_BDD='bogus' is not a BDD backend; expected one of cudd, autoref"),
    ("GR1PATCH_REORDER", "GR1PATCH_REORDER='bogus' is not a reordering choice; expected one of auto, on, off"),
])
def test_a_bad_bdd_setting_is_bad_input_in_commands_without_the_option(tmp_path, monkeypatch, name, message):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = run(["synth", str(spec), "-t", "aut", "-o", str(tmp_path / "c.aut")])
    assert r.exit_code == 0, r.output
    monkeypatch.setenv("GR1PATCH_CACHE", "off")
    monkeypatch.setenv(name, "bogus")
    for args in (["gridworld", "new", "-o", str(tmp_path / "w.spc")],
                 ["convert", str(tmp_path / "c.aut"), "--spec", str(spec), "--recompute-annotation",
                  "-o", str(tmp_path / "c.json")]):
        r = run(args)
        assert (r.exit_code, r.output) == (2, f"gr1patch: error: {message}\n"), args
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.aut", "c.spc"]


def test_cli_output_under_a_file_or_empty_says_why(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    (tmp_path / "afile").write_text("")
    r = run(["synth", str(spec), "-o", str(tmp_path / "afile" / "s.json")])
    assert r.exit_code == 2 and f"{str(tmp_path / 'afile')!r} is not a directory" in r.output
    r = run(["synth", str(spec), "-o", ""])
    assert r.exit_code == 2 and "gr1patch: error: cannot write the output: the file name is empty" in r.output


def test_cli_output_name_ending_in_a_slash_is_exit_2(tmp_path):
    """``-o s.json/`` (a directory's name that does not exist) wrote a file
    ``s.json`` before session 12: Path drops the slash."""
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = run(["synth", str(spec), "-o", str(tmp_path / "s.json") + "/"])
    assert r.exit_code == 2 and "the name ends with '/'" in r.output, r.output
    assert not (tmp_path / "s.json").exists()


@pytest.mark.skipif(not os.path.exists("/dev/full"), reason="needs /dev/full (Linux)")
def test_cli_write_error_names_the_output_not_its_temp_file(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = run(["synth", str(spec), "-o", "/dev/full"])
    assert r.exit_code == 2
    assert "/dev/full: error: cannot write the output: No space left on device" in r.output, r.output


def test_cli_output_into_missing_directory_is_exit_2(tmp_path):
    spec = tmp_path / "c.spc"
    spec.write_text(COUNTER)
    r = run(["synth", str(spec), "-o", str(tmp_path / "no" / "s.json")])
    assert r.exit_code == 2
    assert "does not exist" in r.output
    # checked before the work: an unrealizable spec is still exit 2 here
    spec.write_text("SYS: y;\nSYSINIT: y;\nSYSTRANS: [](!y');\nSYSGOAL: []<>y;")
    r = run(["synth", str(spec), "-o", str(tmp_path / "no" / "s.json")])
    assert r.exit_code == 2 and "does not exist" in r.output


# x must reach 0 on a line 0..7; the environment may hold the system still
# while e holds, but e must become false infinitely often.
LINE = """
ENV: e;
SYS: x [0,7];
ENVGOAL: []<> !e;
SYSTRANS: [](x = 0 -> (x' = 0 | x' = 1))
& [](x = 1 -> (x' = 0 | x' = 1 | x' = 2))
& [](x = 2 -> (x' = 1 | x' = 2 | x' = 3))
& [](x = 3 -> (x' = 2 | x' = 3 | x' = 4))
& [](x = 4 -> (x' = 3 | x' = 4 | x' = 5))
& [](x = 5 -> (x' = 4 | x' = 5 | x' = 6))
& [](x = 6 -> (x' = 5 | x' = 6 | x' = 7))
& [](x = 7 -> (x' = 6 | x' = 7))
& []((e & x = 0) -> x' = 0)
& []((e & x = 1) -> x' = 1)
& []((e & x = 2) -> x' = 2)
& []((e & x = 3) -> x' = 3)
& []((e & x = 4) -> x' = 4)
& []((e & x = 5) -> x' = 5)
& []((e & x = 6) -> x' = 6)
& []((e & x = 7) -> x' = 7);
SYSGOAL: []<> (x = 0);
"""


def test_reach_iterates_continued_on_a_larger_region_equal_a_fresh_solve(backend):
    """The patcher's growth steps continue the local fixpoint (eq. 7 is
    monotone in B and N) instead of starting again: same fixpoint, same
    ranking sets, fewer Pre calls."""
    from gr1patch.solver.fixpoint import Stats, pre, reach_iterates
    from gr1patch.solver.synth import ranking

    _, game = solve(LINE, backend)
    bdd = game.bdd
    at = lambda k: game.state_cube((0, k)) | game.state_cube((1, k))  # noqa: E731
    target = at(0)
    small = at(1) | at(2)
    large = small | at(3) | at(4) | at(5)

    def run(region, start=None):
        stats = Stats()
        it = reach_iterates(bdd, lambda u: region & pre(game, u, stats), target, game.env_goals,
                            target | region, region, start=start)
        return it, stats.pre_calls

    first, _ = run(small)
    fresh, fresh_calls = run(large)
    continued, continued_calls = run(large, start=first)
    assert first.y[-1] == target | small
    assert continued.y[-1] == fresh.y[-1] == target | large
    assert continued_calls < fresh_calls
    rank_fresh = ranking(game, game.care, target, fresh).upto
    rank_continued = ranking(game, game.care, target, continued).upto
    assert rank_continued[-1] == rank_fresh[-1]
    # The continued ranking keeps the distance order: x = k never ranks below x = k - 1.
    first_rank = lambda s: next(r for r, u in enumerate(rank_continued) if (s & u) != bdd.false)  # noqa: E731
    ranks = [first_rank(game.state_cube((0, k))) for k in range(6)]
    assert ranks == sorted(ranks) and len(set(ranks)) == 6
