"""Tests of the printer: format_spec writes gr1c text that parses back equal."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gr1patch.grammar import (
    Binary,
    Cmp,
    Const,
    Nary,
    Not,
    Spec,
    Var,
    Variable,
    echo_lines,
    format_formula,
    format_spec,
    parse_spec,
    parse_spec_file,
)

CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c"
CORPUS_SPECS = sorted(CORPUS.rglob("*.spc")) if CORPUS.is_dir() else []


@pytest.mark.skipif(not CORPUS_SPECS, reason=f"gr1c corpus not found at {CORPUS}")
@pytest.mark.parametrize("path", CORPUS_SPECS, ids=lambda p: str(p.relative_to(CORPUS)))
def test_round_trip_on_corpus(path):
    spec = parse_spec_file(path)
    again = parse_spec(format_spec(spec))
    assert again == spec
    assert again.reach == spec.reach


def test_formula_is_fully_parenthesised():
    spec = parse_spec("SYS: a b c [0,3];\nSYSINIT: !a & b | c = 2 -> a <-> b;")
    assert format_formula(spec.sys_init) == "(((((!a) & b) | c=2) -> a) <-> b)"


def test_echo_lines_one_formula_per_line():
    spec = parse_spec(
        "ENV: e; SYS: x;\nENVINIT: !e;\nENVTRANS: [] (e <-> !e');\n"
        "SYSTRANS: [] x | e & x' & [] True;\nSYSGOAL: []<> x & []<> !x;"
    )
    assert echo_lines(spec) == [
        "ENVINIT: (!e)",
        "ENVTRANS: [](e <-> (!e'))",
        "SYSTRANS: []((x | e) & x')",
        "SYSTRANS: []True",
        "SYSGOAL: []<>x",
        "SYSGOAL: []<>(!x)",
    ]


def test_reach_goal_is_printed_as_eventually():
    spec = parse_spec("SYS: x;\nSYSGOAL: <> !x;")
    text = format_spec(spec)
    assert "SYSGOAL:\n    <>(!x);" in text
    assert parse_spec(text).reach


# ------------------------------------------------------------ generated specs

ENV = (Variable("e", None), Variable("n", (-2, 3)))
SYS = (Variable("x", None), Variable("s.y", (0, 5)))


def formulas(variables, primed: bool) -> st.SearchStrategy:
    leaves = [st.builds(Const, st.booleans())]
    for v in variables:
        primes = st.booleans() if primed else st.just(False)
        if v.is_bool:
            leaves.append(st.builds(Var, st.just(v.name), primes))
        else:
            leaves.append(
                st.builds(
                    Cmp,
                    st.just(v.name),
                    primes,
                    st.sampled_from(["=", "!=", "<", "<=", ">", ">="]),
                    st.integers(v.low, v.high),
                )
            )

    def extend(inner):
        return st.one_of(
            st.builds(Not, inner),
            st.builds(
                Nary,
                st.sampled_from(["&", "|"]),
                st.lists(inner, min_size=2, max_size=4).map(tuple),
            ),
            st.builds(Binary, st.sampled_from(["->", "<->"]), inner, inner),
        )

    return st.recursive(st.one_of(leaves), extend, max_leaves=10)


@st.composite
def specs(draw) -> Spec:
    state = ENV + SYS
    reach = draw(st.booleans())
    return Spec(
        env_vars=ENV,
        sys_vars=SYS,
        env_init=draw(st.none() | formulas(ENV, False)),
        sys_init=draw(st.none() | formulas(SYS, False)),
        env_trans=tuple(draw(st.lists(formulas(state, False) | formulas(ENV, True), max_size=3))),
        sys_trans=tuple(draw(st.lists(formulas(state, True), max_size=3))),
        env_goals=tuple(draw(st.lists(formulas(state, False), max_size=2))),
        sys_goals=tuple(draw(st.lists(formulas(state, False), min_size=int(reach), max_size=1 if reach else 3))),
        reach=reach,
    )


@settings(max_examples=60, deadline=None)
@given(specs())
def test_round_trip_on_generated_specs(spec):
    again = parse_spec(format_spec(spec))
    assert again == spec
    assert again.reach == spec.reach
