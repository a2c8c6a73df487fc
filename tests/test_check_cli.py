"""Tests of ``gr1patch check``: summary, --echo, --json, --edc, exit codes, errors."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner
from hypothesis import given, settings
from hypothesis import strategies as st

from gr1patch.cli.main import cli

MALFORMED = Path(__file__).parent / "malformed"
MALFORMED_FILES = sorted(MALFORMED.glob("*.spc")) + sorted(MALFORMED.glob("*.edc"))
# The spec the malformed .edc files are read against.
EDC_BASE = "ENV: e [0,3] f;\nSYS: s [0,9] t;\n"

SPEC = """\
ENV: e;
SYS: x y [0,4];
ENVINIT: !e;
ENVTRANS: [] (e <-> !e');
ENVGOAL: []<> e;
SYSINIT: y = 0;
SYSTRANS: [] (y' <= 4) & [] (x | e & x');
SYSGOAL: []<> y = 4 & []<> (y = 0 & !x);
"""


def run(args, input=None):
    return CliRunner().invoke(cli, args, input=input)


@pytest.fixture
def spec_file(tmp_path):
    p = tmp_path / "s.spc"
    p.write_text(SPEC)
    return p


def test_summary(spec_file):
    r = run(["check", str(spec_file)])
    assert r.exit_code == 0
    out = r.stdout
    assert "3 variables (1 env, 2 sys), 5 bits" in out
    assert re.search(r"env e\s+boolean\s+1 bit\n", out)
    assert re.search(r"sys y\s+\[0,4\]\s+3 bits\n", out)
    assert "SYSTRANS: 2 conjuncts" in out
    assert "SYSGOAL:  2 goals" in out
    assert "ENVGOAL:  1 goal\n" in out
    # the unparenthesised `x | e & x'` is warned about on stderr
    assert f"{spec_file}:7:36: warning:" in r.stderr
    assert "warning" not in out.replace("1 warning", "")


def test_many_warnings_are_counted_after_the_first_twenty(tmp_path):
    """A generated spec on one long line with 3,000 comparisons outside a
    domain: 20 warnings in full, then one line counting the rest; --json
    lists all of them, each with an excerpt of the line, not the line."""
    body = " | ".join(["x'=9"] * 3000)
    p = tmp_path / "gen.spc"
    p.write_text(f"SYS: x [0,3];\nSYSTRANS: [] ({body} | x'=0);\nSYSGOAL: []<> x=0;\n")
    r = run(["check", str(p)])
    assert r.exit_code == 0
    assert r.stderr.count(": warning: x'=9 compares with 9") == 20
    assert r.stderr.rstrip().endswith(f"{p}: warning: 2,980 more warnings not shown "
                                      "(gr1patch check --json lists them all)")
    assert max(len(line) for line in r.stderr.splitlines()) < 200
    data = json.loads(run(["check", "--json", str(p)]).stdout)
    assert len(data["warnings"]) == 3000
    assert data["warnings"][-1]["column"] == len("SYSTRANS: [] (") + 1 + 7 * 2999


def test_stdin_and_echo():
    r = run(["check", "--echo", "-"], input=SPEC)
    assert r.exit_code == 0
    assert r.stdout.splitlines() == [
        "ENVINIT: (!e)",
        "SYSINIT: y=0",
        "ENVTRANS: [](e <-> (!e'))",
        "SYSTRANS: []y'<=4",
        "SYSTRANS: []((x | e) & x')",
        "ENVGOAL: []<>e",
        "SYSGOAL: []<>y=4",
        "SYSGOAL: []<>(y=0 & (!x))",
    ]
    assert "<stdin>:7:" in r.stderr


def test_json(spec_file):
    r = run(["check", "--json", str(spec_file)])
    assert r.exit_code == 0
    data = json.loads(r.stdout)
    assert data["variables"][2] == {"name": "y", "side": "sys", "domain": [0, 4], "bits": 3}
    assert data["bits"] == 5
    assert data["sections"] == {
        "ENVINIT": 1, "SYSINIT": 1, "ENVTRANS": 1, "SYSTRANS": 2, "ENVGOAL": 1, "SYSGOAL": 2
    }
    assert data["reach"] is False
    assert [(w["line"], w["column"]) for w in data["warnings"]] == [(7, 36)]


def test_init_option_changes_checks(tmp_path):
    p = tmp_path / "i.spc"
    p.write_text("ENV: e; SYS: x;\nSYSINIT: e & x;\n")
    assert run(["check", str(p)]).exit_code == 2
    assert run(["check", "--init", "all_init", str(p)]).exit_code == 0


def test_edc_option(spec_file, tmp_path):
    edc = tmp_path / "c.edc"
    edc.write_text("0 1 2\nrestrict 0 1 2 1\nblocksys 0 4\n")
    r = run(["check", str(spec_file), "--edc", str(edc)])
    assert r.exit_code == 0
    assert "c.edc: 1 neighbourhood state, 1 restrict, 1 blocksys" in r.stdout


def test_byte_order_mark_is_ignored(tmp_path):
    # Windows editors start UTF-8 files with a BOM; positions stay those of the text.
    spec = tmp_path / "bom.spc"
    spec.write_bytes(b"\xef\xbb\xbf" + SPEC.encode())
    edc = tmp_path / "bom.edc"
    edc.write_bytes(b"\xef\xbb\xbf0 1 2\nblocksys 0 4\n")
    r = run(["check", str(spec), "--edc", str(edc)])
    assert r.exit_code == 0, r.output
    assert "bom.edc: 1 neighbourhood state" in r.stdout
    spec.write_bytes(b"\xef\xbb\xbfENV: e;\nSYS: x;\nSYSGOAL: []<> (x &);\n")
    r = run(["check", str(spec)])
    assert r.exit_code == 2 and "bom.spc:3:" in r.stderr


def test_bytes_that_are_not_utf8_are_bad_input_from_a_file_and_from_stdin(tmp_path):
    """The same answer both ways, at the line and column of the first bad
    byte (stdin used to be decoded leniently and a comment's bytes passed)."""
    data = b"ENV: x;\nSYS: y; # caf\xe9\nSYSGOAL: []<> y;\n"
    spec = tmp_path / "latin1.spc"
    spec.write_bytes(data)
    for args, kw, name in ((["check", str(spec)], {}, str(spec)), (["check", "-"], {"input": data}, "<stdin>")):
        r = CliRunner().invoke(cli, args, **kw)
        assert r.exit_code == 2, r.output
        assert f"{name}:2:14: error: byte 0xe9 is not UTF-8" in r.stderr
    edc = tmp_path / "latin1.edc"
    edc.write_bytes(b"0 1\n# \xff\n")
    spec.write_text("ENV: x;\nSYS: y;\n")
    r = CliRunner().invoke(cli, ["check", str(spec), "--edc", str(edc)])
    assert r.exit_code == 2 and f"{edc}:2:3: error: byte 0xff is not UTF-8" in r.stderr


def test_missing_file_is_bad_input(tmp_path):
    r = run(["check", str(tmp_path / "none.spc")])
    assert r.exit_code == 2
    assert "none.spc" in r.stderr and "Traceback" not in r.output


def _expectation(path: Path) -> tuple[int, int, str, list[str]]:
    text = path.read_text()
    m = re.search(r"^# expect: (\d+):(\d+): (.*)$", text, re.M)
    assert m, f"{path.name} has no '# expect: LINE:COL: fragment' header"
    args = re.search(r"^# args: (.*)$", text, re.M)
    return int(m.group(1)), int(m.group(2)), m.group(3), args.group(1).split() if args else []


def test_malformed_corpus_is_large_enough():
    assert len(MALFORMED_FILES) >= 40


@pytest.mark.parametrize("path", MALFORMED_FILES, ids=lambda p: p.name)
def test_malformed_file(path, tmp_path):
    line, column, fragment, args = _expectation(path)
    if path.suffix == ".edc":
        base = tmp_path / "base.spc"
        base.write_text(EDC_BASE)
        r = run(["check", *args, str(base), "--edc", str(path)])
    else:
        r = run(["check", *args, str(path)])
    assert r.exit_code == 2
    first = r.stderr.splitlines()[0]
    assert first.startswith(f"{path}:{line}:{column}: error: "), first
    assert fragment in first
    assert "Traceback" not in r.output
    # never a lark terminal name in a message for people
    assert not re.search(r"\b(SEMI|NAME|LPAR|RPAR|SEP_ALWAYS|_KW|\$END|INT)\b", first)


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet="ENVSYTRAIGOL:;[]<>-!&|()'=xye0123 \n#", max_size=100))
def test_cli_never_shows_a_traceback(text):
    r = run(["check", "-"], input=text)
    assert r.exit_code in (0, 2)
    assert "Traceback" not in r.output
    assert r.exception is None or isinstance(r.exception, SystemExit)


@settings(max_examples=100, deadline=None)
@given(st.randoms(use_true_random=False), st.integers(1, 3))
def test_cli_on_mutated_specs_never_shows_a_traceback(rnd, n):
    text = list(SPEC)
    for _ in range(n):
        i = rnd.randrange(len(text))
        text[i : i + rnd.randrange(3)] = rnd.choice(["", ";", "&", "[]", "'", "(", "x", "9", "\n"])
    r = run(["check", "--echo", "-"], input="".join(text))
    assert r.exit_code in (0, 2)
    assert "Traceback" not in r.output
