"""The .edc fast path agrees with the lark parse: same result, or the same error."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gr1patch.grammar import EdcError, parse_edc, parse_spec
from gr1patch.grammar.edc import _fast_parse, _lark_parse

SPEC = parse_spec("ENV: e [0,3] f;\nSYS: s [-2,9] t;")
MALFORMED = sorted((Path(__file__).parent / "malformed").glob("edc_*.edc"))

TOKENS = ["0", "1", "2", "3", "9", "-1", "-2", "07", "10", "-0", "restrict", "relax", "blocksys",
          "blockenv", "block", "x1", "#c", "# x", "\t", " ", "  ", "\r", "\f", "\v", "1-2", "2a", "é",
          "١", "+1", "_w"]


def _outcome(fn, text):
    try:
        return ("ok", fn(text, SPEC, "t.edc"))
    except EdcError as e:
        return ("error", str(e))


def _check(text: str) -> None:
    if not text.endswith("\n"):
        text += "\n"
    reference = _outcome(_lark_parse, text)
    fast = _fast_parse(text, SPEC, "t.edc")
    if fast is not None:
        assert reference == ("ok", fast)
        assert [c.pos for c in fast.changes] == [c.pos for c in reference[1].changes]
    assert _outcome(parse_edc, text) == reference


@settings(max_examples=400, deadline=None)
@given(st.lists(st.lists(st.sampled_from(TOKENS), max_size=9).map(" ".join), max_size=6).map("\n".join))
def test_fast_path_matches_lark(text):
    _check(text)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.tuples(st.integers(-1, 4), st.integers(0, 1), st.integers(-3, 10), st.integers(0, 2)), max_size=5),
    st.lists(st.sampled_from(["restrict 1 0 3 1 2 1", "relax 1 0 3 1 2 1 4 0", "blocksys 9 0", "blockenv 3 1",
                              "  blocksys -2 1 # c", "blocksys 10 0", "relax 1 0 3 1 2"]), max_size=3),
)
def test_well_formed_files_match(states, commands):
    _check("\n".join([" ".join(map(str, s)) for s in states] + commands))


@pytest.mark.parametrize("path", MALFORMED, ids=lambda p: p.name)
def test_malformed_files_fall_back_to_the_same_error(path):
    spec = parse_spec("ENV: e [0,3] f;\nSYS: s [0,9] t;")
    text = path.read_text(encoding="utf-8") + "\n"
    assert _fast_parse(text, spec, str(path)) is None
    with pytest.raises(EdcError) as reference:
        _lark_parse(text, spec, str(path))
    with pytest.raises(EdcError) as got:
        parse_edc(text, spec, str(path))
    assert str(got.value) == str(reference.value)


@pytest.mark.parametrize("text", [
    "0 0 1 0\n\n1 1 9 1\n  blocksys 3 0\n",
    "0 0 1 0\n1 1 9 1 # a comment\n2 0 -2 1\nrelax 1 0 3 1 2 1\n",
    "0 0 1 0\r\n1 1 9 1\r\nblockenv 3 1\r\n",
    "0 0 1 0\n1 1 9\n",
    "0 0 1 0\n1 1 9 1 1\nblocksys 3 0\n",
    "0 0 1 0\nblocksys 3 0\n2 0 -2 1\n",
    "# the relax below\n0 0 1 0\n1 1 9 1\nrelax 1 0 3 1 2 1 4 0\n",
    "0 0 1 0\n1 x 9 1\nblocksys 3 0\n",
    "0 0 1 0\n1 1-9 1\nblocksys 3 0\n",
    "0 0 1 0\n1 \v1 9 1\nblocksys 3 0\n",
])
def test_state_block_boundaries(text):
    _check(text)
    # Every well-formed one is read by the fast path, with its line numbers.
    if _outcome(_lark_parse, text)[0] == "ok":
        assert _fast_parse(text, SPEC, "t.edc") is not None
