"""Strategy readers and writers: JSON v1, aut v0/v1, DOT, txt (FORMATS.md 3-5)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from datetime import datetime

import pytest

from gr1patch.grammar.ast import Spec, Variable
from gr1patch.grammar.errors import InputError
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver.formats import (
    ANNOTATION_GR1C,
    ANNOTATION_OURS,
    ANNOTATION_UNKNOWN,
    WRITERS,
    annotation_convention,
    annotation_unknown,
    check_variables,
    read_strategy,
    read_strategy_file,
    strategy_variables,
    write_aut,
    write_dot,
    write_json,
    write_txt,
)

ENV = [("x", None), ("X_0_c", (0, 17))]
SYS = [("y", None), ("Y_c", (0, 4))]
VARS = (ENV, SYS)
DATE = "2026-12-13 08:00:00"


def small() -> Strategy:
    return Strategy(
        list(ENV),
        list(SYS),
        [
            Node((0, 3, 1, 4), 0, 2, True, [1, 2]),
            Node((1, 17, 0, 0), 0, 1, False, [2]),
            Node((0, 0, 1, 2), 1, 0, True, [0, 1, 2]),
            Node((1, 5, 0, 3), 1, -1, False, []),
        ],
    )


def same_nodes(a: Strategy, b: Strategy) -> None:
    assert a.env == b.env and a.sys == b.sys
    assert a.nodes == b.nodes


def spec_of(env, sys_) -> Spec:
    return Spec(
        env_vars=tuple(Variable(n, d) for n, d in env),
        sys_vars=tuple(Variable(n, d) for n, d in sys_),
        file="s.spc",
    )


# ------------------------------------------------------------------ writers


def test_json_parses_and_round_trips():
    s = small()
    text = write_json(s, date=DATE)
    data = json.loads(text)
    assert data["version"] == 1
    assert data["gr1c"].startswith("gr1patch")
    assert data["date"] == DATE
    assert isinstance(data["extra"], str)
    # Built without metadata: nobody said which annotation it carries.
    assert json.loads(data["extra"])["annotation"] == ANNOTATION_UNKNOWN
    assert data["ENV"] == [{"x": "boolean"}, {"X_0_c": [0, 17]}]
    assert data["SYS"] == [{"y": "boolean"}, {"Y_c": [0, 4]}]
    assert list(data["nodes"]) == ["0", "1", "2", "3"]
    assert data["nodes"]["2"] == {
        "state": [0, 0, 1, 2], "mode": 1, "rgrad": 0, "initial": True, "trans": ["0", "1", "2"]
    }
    back = read_strategy(text, "s.json")
    same_nodes(s, back)
    assert back.source_ids is None
    assert back.extra["annotation"] == ANNOTATION_UNKNOWN and annotation_convention(back) is None
    # Writing what was read gives the same text again.
    assert write_json(back, date=DATE) == text


def test_json_deterministic_except_date():
    a = write_json(small(), date=DATE)
    b = write_json(small(), date=datetime(2030, 1, 2, 3, 4, 5))
    assert a == write_json(small(), date=DATE)
    assert '"date": "2030-01-02 03:04:05"' in b
    assert a.replace(DATE, "2030-01-02 03:04:05") == b
    now = json.loads(write_json(small()))["date"]
    datetime.strptime(now, "%Y-%m-%d %H:%M:%S")


def test_json_extra_metadata_round_trips():
    s = small()
    s.extra = {"spec": "a.spc", "init": "ALL_INIT"}
    back = read_strategy(write_json(s, date=DATE), "s.json")
    assert back.extra == {"annotation": ANNOTATION_UNKNOWN, "spec": "a.spc", "init": "ALL_INIT"}
    assert annotation_convention(back) is None
    s.extra = {"annotation": ANNOTATION_OURS, "spec": "a.spc"}
    back = read_strategy(write_json(s, date=DATE), "s.json")
    assert back.extra == s.extra and annotation_convention(back) == ANNOTATION_OURS
    s.extra = {"annotation": "a long description of Definition 1"}
    back = read_strategy(write_json(s, date=DATE), "s.json")
    assert back.extra == s.extra and annotation_convention(back) == ANNOTATION_OURS
    from_aut = read_strategy(write_aut(s), "s.aut", VARS)
    assert annotation_convention(from_aut) is None
    # aut carries no metadata, so its JSON must not claim more than it did.
    assert annotation_convention(read_strategy(write_json(from_aut, date=DATE), "s.json")) is None


def test_empty_strategy_round_trips():
    s = Strategy(list(ENV), list(SYS), [])
    same_nodes(s, read_strategy(write_json(s, date=DATE), "e.json"))
    same_nodes(s, read_strategy(write_aut(s), "e.aut", VARS))
    assert "digraph" in write_dot(s)


def test_aut_v1_round_trip():
    s = small()
    text = write_aut(s)
    lines = text.splitlines()
    assert lines[0] == "1"
    assert lines[1] == "0 0 3 1 4 1 0 2 1 2"
    assert lines[4] == "3 1 5 0 3 0 1 -1"
    same_nodes(s, read_strategy(text, "s.aut", VARS))
    same_nodes(s, read_strategy(text, "s.aut", spec_of(ENV, SYS)))


def test_aut_v0_read():
    # gr1c's legacy format: no version line, no initial field.
    text = "# legacy\n0 0 3 1 4 0 2 1 2\n\n1 1 17 0 0 0 1 2\n2 0 0 1 2 1 0 0 1 2\n"
    s = read_strategy(text, "old.aut", VARS)
    assert [n.state for n in s.nodes] == [(0, 3, 1, 4), (1, 17, 0, 0), (0, 0, 1, 2)]
    assert [n.trans for n in s.nodes] == [[1, 2], [2], [0, 1, 2]]
    assert [(n.mode, n.rgrad) for n in s.nodes] == [(0, 2), (0, 1), (1, 0)]
    assert not any(n.initial for n in s.nodes)


def test_aut_ids_out_of_order_renumbered():
    text = "1\n5 0 3 1 4 1 0 2 7\n7 1 17 0 0 0 0 1 5\n"
    s = read_strategy(text, "s.aut", VARS)
    assert s.source_ids == ["5", "7"]
    assert [n.trans for n in s.nodes] == [[1], [0]]
    assert s.node_name(1) == "7"


GR1C_JSON = """{"version": 1,
 "gr1c": "0.13.4",
 "date": "2026-03-01 10:11:12",
 "extra": "",
 "ENV": [{"x": "boolean"}, {"X_0_c": [0, 17]}],
 "SYS": [{"y": "boolean"}, {"Y_c": [0, 4]}],
 "nodes": {
"0x1e7c8f0": {
    "state": [0, 3, 1, 4],
    "mode": 0,
    "rgrad": 1,
    "initial": true,
    "trans": ["0x1e7d120", "0x1e7c8f0"] },
"0x1e7d120": {
    "state": [1, 17, 0, 0],
    "mode": 1,
    "rgrad": 0,
    "initial": false,
    "trans": ["0x1e7c8f0"] }
}}
"""


def test_gr1c_json_with_address_ids():
    s = read_strategy(GR1C_JSON, "gr1c.json")
    assert s.source_ids == ["0x1e7c8f0", "0x1e7d120"]
    assert [n.trans for n in s.nodes] == [[1, 0], [0]]
    assert s.nodes[0] == Node((0, 3, 1, 4), 0, 1, True, [1, 0])
    assert s.extra == {"annotation": ANNOTATION_GR1C, "producer": "0.13.4"}
    assert s.node_name(1) == "0x1e7d120"
    assert annotation_convention(s) == ANNOTATION_GR1C
    assert "State 0x1e7d120" in write_txt(s)
    # Converted to ours: ids renumbered, the convention stays labelled.
    ours = json.loads(write_json(s, date=DATE))
    assert list(ours["nodes"]) == ["0", "1"]
    assert json.loads(ours["extra"])["annotation"] == ANNOTATION_GR1C
    check_variables(s, spec_of(ENV, SYS))


def test_read_strategy_file(tmp_path):
    p = tmp_path / "s.json"
    p.write_text(write_json(small(), date=DATE))
    same_nodes(small(), read_strategy_file(p))
    q = tmp_path / "s.aut"
    q.write_text(write_aut(small()))
    same_nodes(small(), read_strategy_file(q, VARS))
    b = tmp_path / "b.json"
    b.write_bytes(b"\xff\xfe{")
    with pytest.raises(InputError, match="UTF-8"):
        read_strategy_file(b)


def test_dot_labels_and_markers():
    text = write_dot(small())
    assert text.startswith("digraph")
    assert "x=0, X_0_c=3, y=1, Y_c=4" in text
    assert "mode 0, rgrad 2" in text
    assert "start0 -> n0;" in text and "start2 -> n2;" in text
    assert "start1" not in text
    assert "n2 -> n1;" in text
    # Colour by mode: nodes 0 and 1 share mode 0, node 2 differs.
    colour = {line.split()[0]: line.split("fillcolor=")[1][:9]
              for line in text.splitlines() if "fillcolor=" in line}
    assert colour["n0"] == colour["n1"] != colour["n2"]
    assert "(0, 3, 1, 4)" in write_dot(small(), names=False)


def test_dot_marks_changed_nodes_and_captions():
    text = write_dot(small(), changed={1}, caption='2 "new"')
    marked = [line.split()[0] for line in text.splitlines() if line.startswith("  n") and "dashed" in line]
    assert marked == ["n1"]
    assert 'label="2 \\"new\\""; labelloc=b;' in text
    assert "dashed" not in write_dot(small())


def test_dot_escapes_quotes():
    s = small()
    s.source_ids = ['a"b', "c\\d", "e", "f"]
    text = write_dot(s)
    assert 'label="a\\"b\\n' in text
    assert 'label="c\\\\d\\n' in text


DOT = shutil.which("dot")


@pytest.mark.skipif(DOT is None, reason="graphviz dot not installed")
@pytest.mark.parametrize("names", [True, False])
def test_dot_accepted_by_graphviz(names):
    s = small()
    s.source_ids = ['a"b', "c\\d", "0x1e7c8f0", "{}<>|"]
    for strategy in (s, small(), Strategy(list(ENV), list(SYS), [])):
        r = subprocess.run([DOT, "-Tsvg"], input=write_dot(strategy, names=names,
                                                            changed={0}, caption='a "diff"\nb'),
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert "<svg" in r.stdout


def test_txt_listing():
    text = write_txt(small())
    assert "State 0 with rgrad 2, mode 0 (initial) -> <x:0, X_0_c:3, y:1, Y_c:4>" in text
    assert "\tWith successors : 1, 2" in text
    assert "State 3 with rgrad -1, mode 1 -> <x:1, X_0_c:5, y:0, Y_c:3>" in text
    assert "With no successors." in text
    assert "ENV: x boolean, X_0_c [0,17]" in text


def test_writers_table():
    assert set(WRITERS) == {"json", "aut", "dot", "txt"}
    for w in WRITERS.values():
        assert isinstance(w(small()), str)


def test_strategy_variables_from_spec():
    env, sys_ = strategy_variables(spec_of(ENV, SYS))
    assert env == ENV and sys_ == SYS


# ---------------------------------------------------------- malformed input


def good_json() -> str:
    return write_json(small(), date=DATE)


def edit_node(i: str, **changes) -> str:
    data = json.loads(good_json())
    data["nodes"][i].update(changes)
    return json.dumps(data, indent=1)


def delete_key(obj_path: tuple, key: str) -> str:
    data = json.loads(good_json())
    target = data
    for k in obj_path:
        target = target[k]
    del target[key]
    return json.dumps(data, indent=1)


def raises(text: str, match: str, spec=None, file="bad") -> InputError:
    with pytest.raises(InputError) as info:
        read_strategy(text, file, spec)
    assert info.value.file == file
    assert match in info.value.message, info.value.message
    return info.value


def test_json_syntax_error_line_column():
    text = good_json().replace('"mode": 0, "rgrad": 1', '"mode": 0 "rgrad": 1')
    e = raises(text, "invalid JSON")
    assert e.line == 7  # the line of node "1"
    assert e.column > 1
    assert "^" in e.format()


def test_json_unknown_trans_id():
    e = raises(edit_node("1", trans=["2", "17"]), 'nodes."1".trans[1]: unknown node id "17"')
    assert e.line > 0 and '"1"' in e.format()



def _line_col_of(text: str, needle: str, after: str) -> tuple[int, int]:
    at = text.index(needle, text.index(after))
    return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1


@pytest.mark.parametrize("indent", [None, 1])
def test_json_node_errors_point_at_the_bad_value(indent):
    """Not at the node's key: at the value of the field, or the list item."""
    data = json.loads(good_json())
    data["nodes"]["2"].update(state=[0, 18, 1, 2], mode="m")
    data["nodes"]["1"]["trans"] = ["2", "17"]
    text = json.dumps(data, indent=indent)
    e = raises(text, 'nodes."1".trans[1]: unknown node id "17"')
    assert (e.line, e.column) == _line_col_of(text, '"17"', '"1": {')
    data["nodes"]["1"]["trans"] = ["2"]
    text = json.dumps(data, indent=indent)
    e = raises(text, 'nodes."2".state[1] (X_0_c): value 18 outside', VARS)
    assert (e.line, e.column) == _line_col_of(text, "18", '"2": {')
    data["nodes"]["2"]["state"] = [0, 1, 1, 2]
    text = json.dumps(data, indent=indent)
    e = raises(text, 'nodes."2".mode: expected a non-negative integer', VARS)
    assert (e.line, e.column) == _line_col_of(text, '"m"', '"2": {')

def test_json_state_length():
    raises(edit_node("0", state=[0, 3, 1]), 'nodes."0".state: 3 values, expected 4')


def test_json_value_outside_domain():
    raises(edit_node("2", state=[0, 18, 1, 2]),
           'nodes."2".state[1] (X_0_c): value 18 outside the domain [0,17]')


def test_json_boolean_value():
    raises(edit_node("2", state=[2, 0, 1, 2]), "value 2 of a Boolean variable, expected 0 or 1")
    raises(edit_node("2", state=[True, 0, 1, 2]), "expected 0 or 1, found true")
    raises(edit_node("2", state=[0, 1.5, 1, 2]), "expected an integer in [0,17], found 1.5")


def test_json_mode_rgrad_initial_types():
    raises(edit_node("3", mode="0"), 'nodes."3".mode: expected a non-negative integer')
    raises(edit_node("3", rgrad=1.0), 'nodes."3".rgrad: expected a non-negative integer or -1')
    raises(edit_node("3", rgrad=-2), 'nodes."3".rgrad')
    raises(edit_node("3", initial=1), 'nodes."3".initial: expected true or false')
    raises(edit_node("3", trans="1"), 'nodes."3".trans: expected a list of node ids')


def test_json_missing_keys():
    raises(delete_key(("nodes", "1"), "mode"), 'nodes."1": missing key "mode"')
    raises(delete_key(("nodes", "1"), "trans"), 'nodes."1": missing key "trans"')
    raises(delete_key((), "SYS"), 'missing key "SYS"')
    # at the top-level object, whose place is known (it had no line before session 12)
    e = raises('\n  {"ENV": [], "SYS": [], "nodes": {}}', 'missing key "version"')
    assert (e.line, e.column) == (2, 3)
    raises(delete_key((), "nodes"), 'missing key "nodes"')


def test_json_without_rgrad_reads_unknown():
    # gr1py, gr1c's Python sibling, writes JSON nodes without "rgrad".
    s = read_strategy(delete_key(("nodes", "1"), "rgrad"), "g.json")
    assert s.nodes[1].rgrad == -1 and not annotation_unknown(s)
    data = json.loads(good_json())
    for node in data["nodes"].values():
        del node["rgrad"]
    assert annotation_unknown(read_strategy(json.dumps(data), "g.json"))


def test_json_duplicate_node_id():
    text = good_json().replace('\n"2": {', '\n"1": {')
    e = raises(text, 'nodes: duplicate node id "1"')
    assert e.line == 8  # the second "1", where node "2" was


def test_json_duplicate_key_in_a_node():
    text = good_json().replace('\n"2": {"state": ', '\n"2": {"state": [1, 1, 1, 1], "state": ', 1)
    assert '"state": [1, 1, 1, 1], "state"' in text
    e = raises(text, 'nodes."2": duplicate key "state"')
    assert e.line == 8


def _key_place(text: str, key: str) -> tuple[int, int]:
    before = text[:text.index(key)]
    return before.count("\n") + 1, len(before) - (before.rfind("\n") + 1) + 1


def test_json_bad_version_and_shape():
    # Each names the line and column of the top-level key it is about.
    text = good_json()
    e = raises(text.replace('"version": 1', '"version": 2'), "unsupported strategy version 2")
    assert (e.line, e.column) == _key_place(text, '"version"')
    e = raises("\n  [1, 2]", "expected a JSON object at the top level")
    assert (e.line, e.column) == (2, 3)
    e = raises(text.replace('{"X_0_c": [0, 17]}', '{"X_0_c": [5, 2]}'),
               'ENV[1]: domain of "X_0_c" must be "boolean" or [low, high]')
    assert (e.line, e.column) == _key_place(text, '"X_0_c"')
    e = raises(text.replace('"nodes": {', '"nodes": [], "x": {'), "nodes: expected an object")
    assert (e.line, e.column) == _key_place(text, '"nodes"')
    raises(good_json().replace('{"Y_c": [0, 4]}', '{"x": [0, 4]}'),
           'SYS[1]: variable "x" declared twice')
    raises(good_json().replace('{"y": "boolean"}', '{"y": "boolean", "z": "boolean"}'),
           "SYS[0]: expected one")


def test_json_version_must_be_the_integer_1():
    for bad in ("true", "1.0"):
        raises(good_json().replace('"version": 1', f'"version": {bad}'), f"unsupported strategy version {bad}")


def test_json_variable_errors_point_at_the_entry():
    data = json.loads(good_json())
    data["ENV"][1] = {"X_0_c": "bool"}
    text = json.dumps(data, indent=2)
    e = raises(text, 'ENV[1]: domain of "X_0_c" must be "boolean"')
    assert (e.line, e.column) == _key_place(text, '"X_0_c"')
    data = json.loads(good_json())
    data["SYS"].append(dict(data["SYS"][0]))
    text = json.dumps(data, indent=2)
    e = raises(text, "declared twice")
    second = text.index('"y"', text.index('"y"') + 1)
    assert e.line == text.count("\n", 0, second) + 1


def test_empty_input():
    raises("  \n", "empty strategy file")
    raises("# nothing here\n\n", "empty strategy file")  # as for an empty file
    assert read_strategy("# the empty automaton\n1\n", "e.aut", VARS).nodes == []


def test_aut_needs_variables():
    e = raises(write_aut(small()), "does not name its variables")
    assert "--spec" in e.message


def test_aut_field_count():
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 17 0 0")
    e = raises(text, "5 fields, expected at least 8", VARS)
    assert e.line == 3


def test_aut_not_integer():
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 17 zero 0 0 0 1 2")
    e = raises(text, "expected an integer (value of y), found 'zero'", VARS)
    assert (e.line, e.column) == (3, 8)


def test_aut_value_outside_domain():
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 18 0 0 0 0 1 2")
    e = raises(text, "value 18 outside the domain [0,17]", VARS)
    assert (e.line, e.column) == (3, 5)
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 17 3 0 0 0 1 2")
    raises(text, "Boolean variable", VARS)


def test_aut_unknown_successor_and_duplicate_id():
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 17 0 0 0 0 1 9")
    e = raises(text, "unknown successor node id 9", VARS)
    assert (e.line, e.column) == (3, 18)
    text = write_aut(small()).replace("\n2 0 0 1 2", "\n1 0 0 1 2")
    e = raises(text, "duplicate node id 1", VARS)
    assert e.line == 4


def test_aut_initial_flag_and_version():
    text = write_aut(small()).replace("1 17 0 0 0 0 1 2", "1 17 0 0 7 0 1 2")
    raises(text, "initial flag must be 0 or 1", VARS)
    e = raises("2\n0 0 3 1 4 1 0 2\n", "unsupported aut version '2'", VARS)
    assert e.line == 1


def test_aut_spec_of_wrong_size():
    # A spec with one variable fewer: the lines have the wrong layout.
    with pytest.raises(InputError):
        read_strategy("1\n0 0 3 1 4 1 0 2 0 0\n", "s.aut", (ENV, SYS[:1] + [("z", None)] * 3))


# -------------------------------------------------------- check_variables


def test_check_variables_match():
    check_variables(small(), spec_of(ENV, SYS))
    check_variables(small(), VARS)


@pytest.mark.parametrize(
    "env, sys_, match",
    [
        (ENV, [("y", None), ("Y_r", (0, 4))], 'SYS variable 2 of the strategy is "Y_c"'),
        (ENV, [("Y_c", (0, 4)), ("y", None)], 'SYS variable 1 of the strategy is "y"'),
        (ENV, [("y", None), ("Y_c", (0, 5))], 'SYS variable "Y_c" has domain [0,4] in the strategy but [0,5]'),
        ([("x", (0, 1)), ("X_0_c", (0, 17))], SYS, 'ENV variable "x" has domain boolean'),
        (ENV[:1], SYS, 'the strategy has ENV variable "X_0_c" that s.spc does not declare'),
        (ENV, SYS + [("z", None)], 's.spc declares SYS variable "z" that the strategy lacks'),
    ],
)
def test_check_variables_mismatch(env, sys_, match):
    with pytest.raises(InputError) as info:
        check_variables(small(), spec_of(env, sys_), "a.json")
    assert match in info.value.message
    assert info.value.file == "a.json"


def test_json_checked_against_spec():
    with pytest.raises(InputError, match="Y_r"):
        read_strategy(good_json(), "a.json", spec_of(ENV, [("y", None), ("Y_r", (0, 4))]))


# ------------------------------------------------------------ property test

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402


@st.composite
def strategies(draw):
    def decls(prefix):
        n = draw(st.integers(0, 3))
        out = []
        for k in range(n):
            hi = draw(st.one_of(st.none(), st.integers(0, 20)))
            out.append((f"{prefix}{k}", None if hi is None else (0, hi)))
        return out

    env, sys_ = decls("e"), decls("s")
    if not env and not sys_:
        sys_ = [("s0", None)]
    variables = env + sys_
    n = draw(st.integers(0, 6))
    nodes = []
    for _ in range(n):
        state = tuple(draw(st.integers(0, 1 if d is None else d[1])) for _, d in variables)
        trans = draw(st.lists(st.integers(0, n - 1), max_size=4))
        nodes.append(Node(state, draw(st.integers(0, 3)), draw(st.integers(-1, 9)),
                          draw(st.booleans()), trans))
    return Strategy(env, sys_, nodes)


@settings(max_examples=60, deadline=None)
@given(strategies())
def test_round_trip_property(s):
    same_nodes(s, read_strategy(write_json(s, date=DATE), "p.json"))
    same_nodes(s, read_strategy(write_aut(s), "p.aut", (s.env, s.sys)))
    write_dot(s)
    write_txt(s)


# ---- the fast readers of big files agree with the careful ones

TOKENS = ["0", "1", "2", "4", "17", "18", "-1", "-2", "-0", "007", "+1", "1.0", "1_0", "x", '"1"', "٣", "",
          "true", "null", "[1]", "{}", "1-2", "#"]


def _outcome(text: str, file: str, careful: bool, monkeypatch) -> object:
    import gr1patch.solver.formats as formats
    with monkeypatch.context() as m:
        if careful:
            m.setattr(formats, "_fast_nodes", lambda *a: None)
            m.setattr(formats, "_fast_aut", lambda *a: None)
        try:
            s = read_strategy(text, file, VARS)
        except InputError as e:
            return ("error", str(e))
        return (s.nodes, s.source_ids)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fmt=st.sampled_from(["json", "aut", "aut0"]), data=st.data())
def test_fast_readers_agree_with_careful_ones(fmt, data, monkeypatch) -> None:
    """Any one token of a written strategy replaced: the fast path reads it
    exactly as the token-by-token reader does, or leaves it to that reader."""
    strategy = small()
    if fmt == "json":
        text = write_json(strategy, date=DATE)
        pattern = r'(?<=[\[\s,:])(-?\d+|true|false|"\d+")(?=[\],\s}])'
    else:
        text = write_aut(strategy)
        if fmt == "aut0":  # no version line, no initial flags
            rows = [r.split() for r in text.splitlines()[1:]]
            text = "".join(" ".join(r[:5] + r[6:]) + "\n" for r in rows)
        pattern = r"\S+"
    spots = [m.span() for m in re.finditer(pattern, text)]
    a, b = data.draw(st.sampled_from(spots))
    text = text[:a] + data.draw(st.sampled_from(TOKENS)) + text[b:]
    assert _outcome(text, "t", False, monkeypatch) == _outcome(text, "t", True, monkeypatch)


@pytest.mark.parametrize("writer, kind", [(write_dot, "Graphviz DOT"), (write_txt, "text format")])
def test_review_formats_are_named_when_read_as_strategies(writer, kind) -> None:
    with pytest.raises(InputError) as info:
        read_strategy(writer(small()), "s.out", VARS)
    assert kind in info.value.message and "-t json or -t aut" in info.value.message
    assert (info.value.line, info.value.column) == (1, 1)


def test_a_spec_given_as_the_strategy_is_named() -> None:
    with pytest.raises(InputError) as info:
        read_strategy("# a comment\n\n  ENV: x;\nSYS: y;\n", "s.spc", VARS)
    assert "this is a specification (.spc), not a strategy" in info.value.message
    assert (info.value.line, info.value.column) == (3, 3)
