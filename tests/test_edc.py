"""Tests of the edge-change (.edc) parser, which reads a file against a spec."""

from __future__ import annotations

import random
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gr1patch.grammar import (
    EdcError,
    EdgeChange,
    InputError,
    parse_edc,
    parse_edc_file,
    parse_spec,
    parse_spec_file,
)

CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c"
CORPUS_EDCS = sorted(CORPUS.rglob("*.edc")) if CORPUS.is_dir() else []

SPEC = parse_spec("ENV: e [0,3] f;\nSYS: s [0,9] t;")


@pytest.mark.skipif(not CORPUS_EDCS, reason=f"gr1c corpus not found at {CORPUS}")
@pytest.mark.parametrize("path", CORPUS_EDCS, ids=lambda p: p.name)
def test_every_corpus_edc_parses_against_its_spec(path):
    spec = parse_spec_file(path.with_suffix(".spc"))
    changes = parse_edc_file(path, spec)
    assert changes.neighbourhood
    assert all(len(state) == len(spec.variables) for state in changes.neighbourhood)
    assert changes.changes


def test_commands_and_env_moves():
    text = (
        "# neighbourhood\n1 0 3 1\n\n2 1 4 0   # trailing comment\n"
        "restrict 1 0 3 1 2 1\n"
        "relax 1 0 3 1 2 1 4 0\n"
        "blocksys 9 0\n"
        "blockenv 3 1"
    )
    edc = parse_edc(text, SPEC, "c.edc")
    assert edc.neighbourhood == ((1, 0, 3, 1), (2, 1, 4, 0))
    assert edc.changes == (
        EdgeChange("restrict", (1, 0, 3, 1), (2, 1), True),
        EdgeChange("relax", (1, 0, 3, 1), (2, 1, 4, 0), False),
        EdgeChange("blocksys", None, (9, 0), False),
        EdgeChange("blockenv", None, (3, 1), True),
    )
    assert edc.changes[2].pos.line == 7
    assert edc.file == "c.edc"


def test_negative_domains_are_checked():
    spec = parse_spec("SYS: y [-2,2];")
    assert parse_edc("-2\nblocksys -1\n", spec).changes[0].target == (-1,)
    with pytest.raises(EdcError, match="outside its domain"):
        parse_edc("-3\n", spec)


@pytest.mark.parametrize(
    "text, line, column, fragment",
    [
        ("1 0 3\n", 1, 1, "a neighbourhood state has 4 values (e f s t), found 3"),
        ("1 0 3 1\n2 0 10 1\n", 2, 5, "value 10 of 's' is outside its domain [0,9]"),
        ("1 0 3 1\nblocksys 3 1\n2 0 3 1\n", 3, 1, "state line after the first command (line 2)"),
        ("1 0 3 1\nflip 1 2\n", 2, 1, "unknown command 'flip'"),
        ("1 0 3 1\nrestrict 1 0 3 1 2\n", 2, 1, "found 5 values"),
        ("1 0 3 1\nblockenv 1\n", 2, 1, "ENV variables (2 values: e f), found 1"),
        ("1 2 3 1\n", 1, 3, "0 or 1 (Boolean)"),
        ("1 0 3 1 restrict\n", 1, 9, "must start its line"),
    ],
)
def test_errors_name_line_and_column(text, line, column, fragment):
    with pytest.raises(EdcError) as info:
        parse_edc(text, SPEC, "bad.edc")
    e = info.value
    assert (e.file, e.line, e.column) == ("bad.edc", line, column)
    assert fragment in e.message
    assert e.format().startswith(f"bad.edc:{line}:{column}: error: ")


VALID = "1 0 3 1\n2 1 4 0\nrestrict 1 0 3 1 2 1\nrelax 1 0 3 1 2 1 4 0\nblocksys 9 0\n"


@settings(max_examples=200, deadline=None)
@given(st.text(alphabet="0123456789 -\n#restrictblocksysenv:x", max_size=80) | st.text(max_size=40))
def test_arbitrary_text_raises_only_edc_errors(text):
    try:
        parse_edc(text, SPEC)
    except InputError as e:
        assert isinstance(e, EdcError)


@settings(max_examples=200, deadline=None)
@given(st.randoms(use_true_random=False))
def test_mutations_raise_only_edc_errors(rnd: random.Random):
    text = list(VALID)
    i = rnd.randrange(len(text))
    text[i : i + rnd.randrange(3)] = rnd.choice(["", "1", " ", "\n", "x", "-", "9 9"])
    try:
        parse_edc("".join(text), SPEC)
    except InputError as e:
        assert isinstance(e, EdcError)


NO_ENV = parse_spec("SYS: r [0,1] c [0,3];")


@pytest.mark.parametrize(
    "command, says",
    [
        ("restrict 1 2", "removes the only env move from that state"),
        ("relax 1 2", "adds the only env move from that state"),
        ("blockenv", "the environment can never move"),
    ],
)
def test_env_move_commands_without_env_variables_warn(command, says):
    """Legal (an env move has as many values as there are env variables:
    none), but it changes every env move at once: a warning at the command."""
    edc = parse_edc(f"1 2\n{command}\n", NO_ENV, "n.edc")
    assert edc.changes[0].env_move
    (w,) = edc.warnings
    assert (w.file, w.line, w.column) == ("n.edc", 2, 1)
    assert "declares no environment variables" in w.message and says in w.message


def test_system_moves_without_env_variables_do_not_warn():
    assert parse_edc("1 2\nrestrict 1 2 1 3\nblocksys 0 0\n", NO_ENV, "n.edc").warnings == ()


def test_env_moves_with_env_variables_do_not_warn():
    assert parse_edc("1 0 3 1\nrestrict 1 0 3 1 2 1\nblockenv 3 1\n", SPEC).warnings == ()
