"""``gr1patch convert``: formats, --spec, exit codes, atomic -o."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver.formats import read_strategy, write_aut, write_json

ENV = [("x", None), ("X_0_c", (0, 17))]
SYS = [("y", None)]
SPEC = "ENV: x X_0_c [0,17];\nSYS: y;\nSYSGOAL: []<>y;\n"
DATE = "2026-12-13 08:00:00"


def small() -> Strategy:
    return Strategy(
        list(ENV), list(SYS),
        [Node((0, 3, 1), 0, 1, True, [1]), Node((1, 17, 0), 0, 0, False, [0, 1])],
    )


@pytest.fixture
def files(tmp_path):
    (tmp_path / "s.json").write_text(write_json(small(), date=DATE))
    (tmp_path / "s.aut").write_text(write_aut(small()))
    (tmp_path / "s.spc").write_text(SPEC)
    return tmp_path


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


@pytest.mark.parametrize("fmt", ["json", "aut", "dot", "txt"])
def test_convert_json_to_each(files, fmt):
    r = run("convert", files / "s.json", "-t", fmt)
    assert r.exit_code == 0, r.output
    if fmt == "json":
        data = json.loads(r.stdout)
        assert list(data["nodes"]) == ["0", "1"]
    elif fmt == "aut":
        assert r.stdout.splitlines()[:2] == ["1", "0 0 3 1 1 0 1 1"]
    elif fmt == "dot":
        assert "x=0, X_0_c=3, y=1" in r.stdout
    else:
        assert "State 1 with rgrad 0, mode 0 -> <x:1, X_0_c:17, y:0>" in r.stdout


def test_convert_default_is_json(files):
    r = run("convert", files / "s.json")
    assert r.exit_code == 0
    assert read_strategy(r.stdout, "out").nodes == small().nodes


def test_convert_aut_without_spec(files):
    out = files / "out.json"
    r = run("convert", files / "s.aut", "-t", "json", "-o", out)
    assert r.exit_code == 2
    assert "aut format" in r.stderr and "--spec" in r.stderr
    assert not out.exists()


def test_convert_aut_with_spec(files):
    out = files / "out.dot"
    r = run("convert", files / "s.aut", "-t", "dot", "--spec", files / "s.spc", "-o", out)
    assert r.exit_code == 0, r.output
    assert r.stdout == ""
    assert "x=1, X_0_c=17, y=0" in out.read_text()
    r = run("convert", files / "s.aut", "--spec", files / "s.spc")
    assert r.exit_code == 0
    assert read_strategy(r.stdout, "out").nodes == small().nodes


def test_convert_json_spec_mismatch(files):
    (files / "t.spc").write_text("ENV: x X_0_c [0,16];\nSYS: y;\n")
    r = run("convert", files / "s.json", "--spec", files / "t.spc", "-t", "dot")
    assert r.exit_code == 2
    assert 'ENV variable "X_0_c" has domain [0,17] in the strategy but [0,16]' in r.stderr


def test_convert_bad_spec_exit_2(files):
    (files / "bad.spc").write_text("ENV: x X_0_c [0,17];\nSYS: y;\nSYSGOAL: []<> (y;\n")
    r = run("convert", files / "s.aut", "--spec", files / "bad.spc")
    assert r.exit_code == 2
    assert "bad.spc:3:" in r.stderr


def test_convert_writes_atomically(files):
    out = files / "out.txt"
    r = run("convert", files / "s.json", "-t", "txt", "-o", out)
    assert r.exit_code == 0
    assert out.read_text().startswith("Strategy with 2 nodes")
    # A bad input leaves the existing output untouched and no temp files.
    before = out.read_text()
    bad = files / "bad.json"
    bad.write_text(write_json(small(), date=DATE).replace('"trans": ["1"]', '"trans": ["7"]'))
    r = run("convert", bad, "-t", "txt", "-o", out)
    assert r.exit_code == 2
    assert 'nodes."0".trans[0]: unknown node id "7"' in r.stderr
    assert f"{bad}:6:" in r.stderr
    assert out.read_text() == before
    assert sorted(p.name for p in files.iterdir()) == ["bad.json", "out.txt", "s.aut", "s.json", "s.spc"]


def test_convert_missing_file_and_bad_type(files):
    r = run("convert", files / "nope.json")
    assert r.exit_code == 2
    assert "nope.json" in r.stderr
    r = run("convert", files / "s.json", "-t", "svg")
    assert r.exit_code == 2


def test_convert_stdin():
    r = CliRunner().invoke(cli, ["convert", "-", "-t", "aut"], input=write_json(small(), date=DATE))
    assert r.exit_code == 0
    assert r.stdout.startswith("1\n")


def test_convert_dot_diff_marks_what_differs(files):
    other = small()
    other.nodes[1] = Node((1, 16, 0), 0, 0, False, [0, 1])  # another state
    (files / "t.json").write_text(write_json(other, date=DATE))
    r = run("convert", files / "t.json", "-t", "dot", "--diff", files / "s.json")
    assert r.exit_code == 0, r.output
    marked = [line.split()[0] for line in r.stdout.splitlines() if line.startswith("  n") and "dashed" in line]
    assert marked == ["n0", "n1"]  # n1 is new, n0 now leads to it
    assert "2 of 2 node(s) new or rewired against" in r.stdout and "1 (state, mode) pair(s) of it gone" in r.stdout


def test_convert_diff_needs_dot_and_one_game(files, tmp_path):
    r = run("convert", files / "s.json", "-t", "json", "--diff", files / "s.json")
    assert r.exit_code == 2 and "--diff" in r.output and "-t dot" in r.output
    foreign = Strategy([("z", None)], list(SYS), [Node((0, 1), 0, 0, True, [0])])
    (tmp_path / "f.json").write_text(write_json(foreign, date=DATE))
    r = run("convert", files / "s.json", "-t", "dot", "--diff", tmp_path / "f.json")
    assert r.exit_code == 2 and "other variables" in r.output
    r = run("convert", files / "s.json", "-t", "dot", "--diff", files / "s.aut")
    assert r.exit_code == 2 and "--spec" in r.output
