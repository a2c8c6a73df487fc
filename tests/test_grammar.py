"""Tests of the .spc parser and its semantic checks (gr1patch.grammar)."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gr1patch.compiler import compile_spec
from gr1patch.grammar import (
    Binary,
    Cmp,
    Const,
    InitMode,
    InputError,
    Nary,
    Not,
    SpecError,
    Var,
    Variable,
    format_spec,
    parse_spec,
    parse_spec_file,
)

CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c"
CORPUS_SPECS = sorted(CORPUS.rglob("*.spc")) if CORPUS.is_dir() else []
needs_corpus = pytest.mark.skipif(not CORPUS_SPECS, reason=f"gr1c corpus not found at {CORPUS}")

a, b, c = Var("a"), Var("b"), Var("c")


def init_of(formula: str, decl: str = "SYS: a b c;") -> object:
    return parse_spec(f"{decl}\nSYSINIT: {formula};").sys_init


# ------------------------------------------------------------ corpus


@needs_corpus
@pytest.mark.parametrize("path", CORPUS_SPECS, ids=lambda p: str(p.relative_to(CORPUS)))
def test_every_corpus_spec_parses(path):
    spec = parse_spec_file(path)
    assert spec.variables
    assert spec.file == str(path)


@needs_corpus
def test_large_gridworld_parses_without_recursion_error():
    path = CORPUS / "jit" / "gw2goals1obs_1024x1024_o8.spc"
    spec = parse_spec_file(path)
    assert [v.name for v in spec.sys_vars] == ["x", "y"]
    assert spec.sys_vars[0].domain == (0, 1023)
    assert spec.sys_vars[0].nbits == 10
    assert len(spec.sys_trans) > 2000
    assert len(spec.sys_goals) == 2


@needs_corpus
def test_corpus_reachability_specs_have_reach_flag():
    spec = parse_spec_file(CORPUS / "trivial_reach.spc")
    assert spec.reach
    assert spec.sys_goals == (Var("y"),)
    assert spec.env_goals == (Nary("&", (Var("x"), Var("y"))),)


# ------------------------------------------------------------ precedence


@pytest.mark.parametrize(
    "text, expected",
    [
        ("a | b & c", Nary("&", (Nary("|", (a, b)), c))),
        ("!a & b", Nary("&", (Not(a), b))),
        ("a -> b -> c", Binary("->", Binary("->", a, b), c)),
        ("a <-> b -> c", Binary("<->", a, Binary("->", b, c))),
        ("a & b -> c", Binary("->", Nary("&", (a, b)), c)),
        ("a <-> b <-> c", Binary("<->", Binary("<->", a, b), c)),
        ("a & !b | c", Nary("|", (Nary("&", (a, Not(b))), c))),
        ("!a -> b", Binary("->", Not(a), b)),
        ("a -> b | c", Binary("->", a, Nary("|", (b, c)))),
    ],
)
def test_precedence_is_gr1c(text, expected):
    assert init_of(text) == expected


def test_chains_are_flat_and_parentheses_group():
    assert init_of("a & b & c & a") == Nary("&", (a, b, c, a))
    assert init_of("a | (b & c)") == Nary("|", (a, Nary("&", (b, c))))
    assert init_of("(a & b) & c") == Nary("&", (Nary("&", (a, b)), c))
    assert init_of("((a))") == a


def test_atoms():
    spec = parse_spec("ENV: e; SYS: y [0,5];\nSYSTRANS: [] (y' >= 2 & !e' | y != 0 | True | False);")
    (f,) = spec.sys_trans
    assert f == Nary(
        "|",
        (
            Nary("&", (Cmp("y", True, ">=", 2), Not(Var("e", True)))),
            Cmp("y", False, "!=", 0),
            Const(True),
            Const(False),
        ),
    )


def test_upper_case_constants_read_as_gr1cs_and_names_that_start_with_them_are_names():
    spec = parse_spec("SYS: y TRUEx Falsey;\nSYSTRANS: [] (y -> TRUE) & [] (FALSE | TRUEx | Falsey);")
    assert spec.sys_trans == (
        Binary("->", Var("y"), Const(True)),
        Nary("|", (Const(False), Var("TRUEx"), Var("Falsey"))),
    )


def test_declared_true_and_false_are_variables_as_in_gr1c():
    """gr1c has no TRUE/FALSE constants: a spec may name variables so."""
    spec = parse_spec("ENV: TRUE;\nSYS: FALSE [0,2] y;\n"
                      "SYSTRANS: [](y' <-> TRUE') & [](FALSE' != 1 -> !TRUE);\nSYSGOAL: []<>(TRUE | False);")
    assert [v.name for v in spec.env_vars] == ["TRUE"] and spec.sys_vars[0] == Variable("FALSE", (0, 2))
    assert spec.sys_trans == (
        Binary("<->", Var("y", True), Var("TRUE", True)),
        Binary("->", Cmp("FALSE", True, "!=", 1), Not(Var("TRUE"))),
    )
    assert spec.sys_goals == (Nary("|", (Var("TRUE"), Const(False))),)
    # Undeclared, FALSE is still the constant; primed, it is an undeclared name.
    assert parse_spec("ENV: TRUE;\nSYS: y;\nSYSGOAL: []<>(TRUE & FALSE);").sys_goals == (
        Nary("&", (Var("TRUE"), Const(False))),)
    with pytest.raises(SpecError, match="undeclared variable 'TRUE'"):
        parse_spec("SYS: y;\nSYSGOAL: []<>TRUE';")


def test_identifiers_with_dots_and_negative_domains():
    spec = parse_spec("SYS: robot.x [-3,4] ok.1;\nSYSINIT: robot.x = -2 & ok.1;")
    assert spec.sys_vars == (Variable("robot.x", (-3, 4)), Variable("ok.1"))
    assert spec.sys_vars[0].nbits == 3
    assert spec.sys_init == Nary("&", (Cmp("robot.x", False, "=", -2), Var("ok.1")))


# ------------------------------------------------------------ sections


def test_sections_accumulate_and_defaults_are_empty():
    spec = parse_spec(
        "ENV: e;\nSYS: x;\nSYSTRANS: [] x;\nENVTRANS: [] e;\nSYSTRANS: [] !x & [] x';\n"
        "SYSGOAL: []<> x;\nSYSGOAL: []<> !x;"
    )
    assert spec.sys_trans == (Var("x"), Not(Var("x")), Var("x", True))
    assert spec.env_trans == (Var("e"),)
    assert spec.sys_goals == (Var("x"), Not(Var("x")))
    assert spec.env_init is None and spec.sys_init is None and spec.env_goals == ()
    assert not spec.reach


def test_gr1c_superset_layouts():
    text = (
        "ENV: e; SYS: x;  ENVINIT: e; SYSINIT:;\n"
        "SYSTRANS: [] x &\n  # a comment between & and [] (even one holding [])\n  [] !x\n"
        "& [](x -> e) ;\n"
        "SYSGOAL: []<>x\n&\n[]<> !x; # comment on the last line, no newline"
    )
    spec = parse_spec(text)
    assert spec.sys_trans == (Var("x"), Not(Var("x")), Binary("->", Var("x"), Var("e")))
    assert spec.sys_goals == (Var("x"), Not(Var("x")))
    assert spec.env_init == Var("e") and spec.sys_init is None


def test_separator_needs_always_after_and():
    # '& y' without '[]' continues the conjunct, as in gr1c.
    spec = parse_spec("SYS: x y;\nSYSTRANS: [] x & y & [] y;")
    assert spec.sys_trans == (Nary("&", (Var("x"), Var("y"))), Var("y"))


def test_empty_sections():
    spec = parse_spec("ENV:;\nSYS: y [0,3];\nENVINIT:;\nENVTRANS:;\nENVGOAL:;\nSYSTRANS:;\nSYSGOAL:;")
    assert spec.env_vars == () and spec.env_trans == () and spec.sys_goals == ()


def test_reach_goal():
    spec = parse_spec("SYS: x;\nSYSGOAL: <> (x & True);")
    assert spec.reach
    assert spec.sys_goals == (Nary("&", (Var("x"), Const(True))),)


def test_positions_are_recorded():
    spec = parse_spec("SYS: x y;\nSYSTRANS:\n  [] (x ->  y');", file="p.spc")
    (f,) = spec.sys_trans
    assert (f.pos.file, f.pos.line, f.pos.column) == ("p.spc", 3, 9)
    assert (f.right.pos.line, f.right.pos.column) == (3, 13)
    assert spec.sys_vars[1].pos.column == 8
    assert spec.section_pos["SYSTRANS"].line == 2


# ------------------------------------------------------------ checks


def test_boolean_compared_with_0_or_1_is_allowed():
    spec = parse_spec("SYS: x;\nSYSINIT: x = 1 & x != 0;")
    assert spec.sys_init == Nary("&", (Cmp("x", False, "=", 1), Cmp("x", False, "!=", 0)))
    assert spec.warnings == ()


@pytest.mark.parametrize(
    "formula, always",
    [("y != 2", "true"), ("y = 2", "false"), ("y' < 2", "true"), ("y' >= 5", "false"), ("y > -1", "true")],
)
def test_boolean_compared_with_another_number_is_constant_with_a_warning(formula, always):
    """FORMATS.md: a comparison outside the domain is legal and evaluates
    accordingly; a Boolean's domain is {0,1}."""
    spec = parse_spec(f"SYS: y;\nSYSTRANS: []({formula});\n", file="b.spc")
    (w,) = [w for w in spec.warnings if "outside the domain" in w.message]
    assert (w.file, w.line) == ("b.spc", 2)
    assert f"domain {{0,1}} of Boolean 'y': always {always}" in w.message
    game = compile_spec(spec)
    assert (game.sys_trans == game.bdd.true) == (always == "true")


def test_integer_compared_outside_its_domain_says_the_constant():
    spec = parse_spec("SYS: s [0,2];\nSYSGOAL: []<>(s != 7);\n")
    (w,) = spec.warnings
    assert "s!=7 compares with 7, outside the domain [0,2] of 's': always true" in w.message


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("SYS: y [0,2];\nSYSINIT: !y;", "not a Boolean"),
        ("SYS: x;\nSYS: y [3,2];", "empty domain [3,2]"),
        ("ENV: e; SYS: x;\nENVINIT: x;", "ENVINIT may mention only environment variables"),
        ("ENV: e; SYS: x;\nSYSINIT: e;", "SYSINIT may mention only system variables"),
        ("ENV: e; SYS: x;\nENVTRANS: [] x';", "system variable 'x'"),
        ("SYS: x;\nSYSGOAL: []<> x';", "primed variable x' in SYSGOAL"),
        ("SYS: x;\nSYSGOAL: <> x & []<> x;", "mixed"),
    ],
)
def test_semantic_errors(text, fragment):
    with pytest.raises(SpecError) as info:
        parse_spec(text, file="s.spc")
    assert fragment in info.value.message
    assert (info.value.file, info.value.line) == ("s.spc", 2)


def test_init_modes_change_the_init_checks():
    text = "ENV: e; SYS: x;\nENVINIT: e & x;\nSYSINIT: !e;"
    with pytest.raises(SpecError):
        parse_spec(text)
    spec = parse_spec(text, init=InitMode.ALL_INIT)
    assert spec.sys_init == Not(Var("e"))
    with pytest.raises(SpecError, match="ONE_SIDE_INIT"):
        parse_spec(text, init=InitMode.ONE_SIDE_INIT)
    one = parse_spec("ENV: e; SYS: x;\nENVINIT: e & x;", init=InitMode.ONE_SIDE_INIT)
    assert one.env_init == Nary("&", (Var("e"), Var("x")))


def test_warning_for_unparenthesised_mix():
    spec = parse_spec("SYS: a b c;\nSYSINIT: a | b & c;\nSYSTRANS: [] ((a | b) & c) & [] (a | (b & c));", "w.spc")
    (w,) = spec.warnings
    assert (w.severity, w.line, w.column) == ("warning", 2, 16)
    assert "'(a | b) & c'" in w.message and "((a | b) & c)" in w.message


def test_one_warning_per_mixed_formula():
    spec = parse_spec("SYS: a b c d;\nSYSINIT: a | b & c | d;")
    (w,) = spec.warnings
    assert "(((a | b) & c) | d)" in w.message


def test_always_in_init_is_explained():
    with pytest.raises(SpecError, match="not allowed in SYSINIT") as info:
        parse_spec("SYS: a b;\nSYSINIT: a & [] b;")
    assert (info.value.line, info.value.column) == (2, 12)


@pytest.mark.parametrize("text, where, message", [
    ("ENV: x [0,3];\nSYS: y [0,3];\nSYSTRANS: [](y' <= x);", (3, 20),
     "expected a number, found 'x' (as in gr1c, a variable is compared only with a number, not with another "
     "variable such as 'x')"),
    ("SYS: x [0,3];\nSYSGOAL: []<>(3 = x);", (2, 15),
     "expected a formula, found '3' (as in gr1c, a comparison names the variable first: 'x = 3', not "
     "'3 = x'; the constants are True and False)"),
    ("SYS: a b;\nSYSGOAL: []<>a => b;", (2, 17),
     "expected a number, found '>' (implication is written '->' and equivalence '<->')"),
    ("SYS: a b;\nSYSGOAL: []<>(a <=> b);", (2, 19),
     "expected a number, found '>' (implication is written '->' and equivalence '<->')"),
    # (no comparison hint where no formula can be)
    ("SYS: 3y;", (1, 6), "expected a variable name or ';' to end the SYS section, found '3'"),
], ids=["variable-with-variable", "number-first", "=>", "<=>", "number-in-declarations"])
def test_comparisons_gr1c_cannot_read_are_explained(text, where, message):
    with pytest.raises(SpecError) as info:
        parse_spec(text)
    e = info.value
    assert (e.line, e.column) == where
    assert e.message == message


def test_warning_for_constant_outside_domain():
    spec = parse_spec("SYS: y [0,5];\nSYSGOAL: []<> y = 7 | y = 5;")
    (w,) = spec.warnings
    assert (w.line, w.column) == (2, 15)
    assert "outside the domain [0,5]" in w.message


def test_syntax_error_message_names_section_and_never_token_names():
    with pytest.raises(SpecError) as info:
        parse_spec("SYS: x;\nSYSTRANS: [] x\nSYSGOAL: []<> x;", file="f.spc")
    e = info.value
    assert e.message == "expected ';' to end the SYSTRANS section, found 'SYSGOAL:'"
    assert (e.line, e.column) == (2, 15)
    assert e.format().splitlines() == [
        "f.spc:2:15: error: expected ';' to end the SYSTRANS section, found 'SYSGOAL:'",
        "  SYSTRANS: [] x",
        "                ^",
    ]



def test_error_on_a_long_line_shows_the_part_around_the_column():
    # A generated spec may hold a whole section on one line: the excerpt is
    # cut around the error, and the caret still points at it.
    conj = " & ".join(["[](y' -> y)"] * 400)
    text = f"ENV: x;\nSYS: y;\nSYSTRANS: {conj} & [](z' -> y) & {conj};\n"
    with pytest.raises(SpecError) as info:
        parse_spec(text, file="long.spc")
    e = info.value
    assert e.line == 3 and e.column == text.splitlines()[2].index("z'") + 1
    _, src, caret = e.format().splitlines()
    assert src.startswith("  ...") and src.endswith("...") and len(src) < 120
    assert src[caret.index("^"):].startswith("z'")



def test_excerpt_shows_control_characters_as_question_marks():
    """A NUL or ESC byte is not written raw under the message (it would
    garble the terminal); the caret keeps its column."""
    with pytest.raises(SpecError) as info:
        parse_spec("SYS: x;\nSYSINIT: \x1b[2J\tx \x00 ;\n", file="n.spc")
    shown = info.value.format()
    assert "\x00" not in shown and "\x1b" not in shown
    excerpt, caret = shown.splitlines()[1:3]
    assert excerpt == "  SYSINIT: ?[2J x ? ;"
    assert excerpt[caret.index("^")] == "?"

def test_warnings_on_a_long_line_keep_an_excerpt_not_the_line():
    # 80,000 warnings on a 1 MB line each holding the line ran out of memory.
    body = " | ".join(["x'=9"] * 2000)
    spec = parse_spec(f"SYS: x [0,3];\nSYSTRANS: [] ({body} | x'=0);\n", file="gen.spc")
    assert len(spec.warnings) == 2000
    assert all(len(w.excerpt) <= 106 for w in spec.warnings)
    last = spec.warnings[-1].format().splitlines()
    assert last[0].startswith(f"gen.spc:2:{len('SYSTRANS: [] (') + 1 + 7 * 1999}: warning:")
    assert last[1][last[2].index("^"):].startswith("x'=9 | x'=0)")


def test_error_line_is_counted_by_newlines_only():
    # A form feed is a blank to the parser, not a line break.
    text = "ENV: x;\f\nSYS: y;\nSYSINIT: q;\n"
    with pytest.raises(SpecError) as info:
        parse_spec(text, file="ff.spc")
    lines = info.value.format().splitlines()
    assert lines[0].startswith("ff.spc:3:10:")
    assert lines[1] == "  SYSINIT: q;"


# ------------------------------------------------------------ robustness

VALID = """\
ENV: e [0,3] f;
SYS: x y [0,2];
ENVINIT: e = 0 & !f;
ENVTRANS: [] (e' <= 2 | f') & [] (f -> !f');
ENVGOAL: []<> f;
SYSINIT: x & y = 1;
SYSTRANS: [] (x' <-> !x) & [] (y' != 2 | e = 3 -> x);
SYSGOAL: []<> (y = 2) & []<> !x;
"""

ALPHABET = "ENVSYTRAIGOL:;[]<>-!&|()'=xyef0123 \n#,"


def _only_input_errors(text: str) -> None:
    try:
        parse_spec(text)
    except InputError as e:
        assert e.line >= 0 and e.format()


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(alphabet=ALPHABET, max_size=120) | st.text(max_size=60))
def test_arbitrary_text_raises_only_input_errors(text):
    _only_input_errors(text)


@settings(max_examples=300, deadline=None)
@given(st.randoms(use_true_random=False), st.integers(1, 4))
def test_mutated_specs_raise_only_input_errors(rnd: random.Random, n):
    text = list(VALID)
    for _ in range(n):
        i = rnd.randrange(len(text))
        op = rnd.randrange(3)
        if op == 0:
            del text[i]
        elif op == 1:
            text.insert(i, rnd.choice(ALPHABET))
        else:
            text[i] = rnd.choice(ALPHABET)
    _only_input_errors("".join(text))


def test_valid_base_spec_parses_and_round_trips():
    spec = parse_spec(VALID)
    assert parse_spec(format_spec(spec)) == spec
