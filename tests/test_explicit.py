"""The explicit-state reference solver, and the symbolic solver checked against it."""

from __future__ import annotations

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gen import init_and_spec, spec_text, specs
from gr1patch.grammar import InitMode, parse_spec
from gr1patch.grammar.ast import Binary, Cmp, Nary, Not, Spec, Var, Variable
from gr1patch.solver.explicit import ExplicitGame, compile_formula, evaluate, models, realizable

SETTINGS = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def parse(text: str, init=InitMode.ALL_ENV_EXIST_SYS_INIT) -> Spec:
    return parse_spec(text, "<test>", init=init)


COUNTER = """
SYS: y [0,4];
SYSINIT: y=4;
SYSTRANS: []((y=4) -> (y'=3 | y'=4)) & []((y=3) -> (y'=2 | y'=3 | y'=4))
  & []((y=2) -> (y'=1 | y'=2 | y'=3)) & []((y=1) -> (y'=0 | y'=1 | y'=2))
  & []((y=0) -> (y'=0 | y'=1));
SYSGOAL: []<>y=0 & []<>y=4;
"""

PARTWIN = """
ENV: x ze;
SYS: y zs;
ENVINIT: x & !ze;
ENVTRANS: [] (zs -> ze') & []((!ze & !zs) -> !ze');
ENVGOAL: []<>x;
SYSINIT: y;
SYSGOAL: []<>(y&x) & []<>!y & []<> !ze;
"""


def test_does_not_import_bdd_code():
    import gr1patch.solver.explicit as ex

    src = open(ex.__file__).read()
    assert "import dd" not in src and "compiler" not in src.split('"""', 2)[2]


def test_states_are_domain_values_only():
    g = ExplicitGame(parse("ENV: x; SYS: y [0,2];"))
    assert g.states == [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
    # no SYSTRANS: every in-domain next state is a move, nothing beyond y=2
    assert len(g.sys_moves((0, 0), (1,))) == 3
    assert g.env_moves((0, 0)) == [(0,), (1,)]


def test_evaluator():
    doms = {"x": (0, 1), "n": (0, 1, 2)}
    f = compile_formula(Binary("->", Var("x"), Cmp("n", True, ">", 0)), doms)
    assert evaluate(f, {("x", False): 0, ("n", True): 0})
    assert not evaluate(f, {("x", False): 1, ("n", True): 0})
    assert evaluate(f, {("x", False): 1, ("n", True): 2})
    # out-of-domain comparison constants are legal
    assert compile_formula(Cmp("n", False, "<", 7), doms) == ("c", True)
    g = compile_formula(Nary("|", (Not(Var("x")), Cmp("n", False, "=", 2))), doms)
    assert list(models(g, [(("x", False), (0, 1)), (("n", False), (0, 1, 2))])) == [
        (0, 0), (0, 1), (0, 2), (1, 2)
    ]


def test_deep_nesting_is_fine_up_to_the_limit():
    e = Var("x")
    for _ in range(300):
        e = Not(e)
    assert evaluate(compile_formula(e, {"x": (0, 1)}), {("x", False): 1})


def test_counter():
    g = ExplicitGame(parse(COUNTER))
    assert g.winning_states() == {(k,) for k in range(5)}
    assert g.realizable()


def test_partwin_corpus_comment():
    # "1011 is not in winning set, while 1010 is" (ordering x ze y zs)
    g = ExplicitGame(parse(PARTWIN))
    w = g.winning_states()
    assert (1, 0, 1, 1) not in w and (1, 0, 1, 0) in w
    assert g.realizable(InitMode.ALL_ENV_EXIST_SYS_INIT)
    assert not ExplicitGame(parse(PARTWIN, InitMode.ALL_INIT)).realizable(InitMode.ALL_INIT)


def test_dead_end_is_won():
    g = ExplicitGame(parse("ENV: x; SYS: y; ENVTRANS: []!y; SYSTRANS: []y'; SYSGOAL: []<>False;"))
    # from y=1 the environment cannot move: won; from y=0 the system must go to y=1.
    assert g.winning_states() == {(0, 0), (1, 0), (0, 1), (1, 1)}


def test_blocking_env_goal():
    text = "ENV: x; SYS: y; ENVTRANS: []!x'; SYSTRANS: []!y'; ENVGOAL: []<>x; SYSGOAL: []<>y;"
    assert ExplicitGame(parse(text)).realizable()
    text2 = "ENV: x; SYS: y; SYSTRANS: []!y'; ENVGOAL: []<>x; SYSGOAL: []<>y;"
    assert not ExplicitGame(parse(text2)).realizable()


def test_init_modes():
    # SYSINIT unsatisfiable with a satisfiable ENVINIT: unrealizable (default).
    assert not realizable(parse("ENV: x; SYS: y; SYSINIT: y & !y;"))
    # Unsatisfiable ENVINIT: vacuously realizable.
    assert realizable(parse("ENV: x; SYS: y; ENVINIT: x & !x; SYSGOAL: []<>False;"))
    # The system picks y: only y=1 wins.
    text = "ENV: x; SYS: y; SYSTRANS: []y' <-> y; SYSGOAL: []<>y;"
    assert realizable(parse(text))
    assert not realizable(parse(text, InitMode.ALL_INIT), InitMode.ALL_INIT)
    one = "ENV: x; SYS: y; SYSINIT: y | x; SYSTRANS: []y' <-> y; SYSGOAL: []<>y;"
    assert realizable(parse(one, InitMode.ONE_SIDE_INIT), InitMode.ONE_SIDE_INIT)
    env_side = "ENV: x; SYS: y; ENVINIT: y | x; SYSTRANS: []y' <-> y; SYSGOAL: []<>y;"
    assert not realizable(parse(env_side, InitMode.ONE_SIDE_INIT), InitMode.ONE_SIDE_INIT)


def test_no_env_variables():
    g = ExplicitGame(Spec(sys_vars=(Variable("y"),), sys_goals=(Var("y"),)))
    assert g.env_moves((0,)) == [()]
    assert g.realizable()


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from(list(InitMode)).flatmap(specs))
def test_generated_text_parses_to_the_same_spec(spec):
    init = InitMode.ALL_INIT  # the most permissive reading of INIT sections
    assert parse(spec_text(spec), init) == spec


# ---------------------------------------------------- symbolic vs explicit

symbolic = pytest.importorskip("gr1patch.solver")
from gr1patch.compiler import compile_spec  # noqa: E402


def symbolic_winning(game):
    return set(game.states(symbolic.winning_set(game).z))


def symbolic_realizable(game, init) -> bool:
    return symbolic.realizable(game, init).realizable


@SETTINGS
@given(specs(InitMode.ALL_INIT))
def test_winning_set_matches_explicit(spec):
    game = compile_spec(spec)
    assert symbolic_winning(game) == ExplicitGame(spec).winning_states()


@SETTINGS
@given(init_and_spec())
def test_verdict_matches_explicit(case):
    init, spec = case
    assert symbolic_realizable(compile_spec(spec), init) == ExplicitGame(spec).realizable(init)


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(init_and_spec())
def test_verdict_matches_explicit_autoref(case):
    init, spec = case
    game = compile_spec(spec, backend="autoref")
    explicit = ExplicitGame(spec)
    assert symbolic_winning(game) == explicit.winning_states()
    assert symbolic_realizable(game, init) == explicit.realizable(init)
