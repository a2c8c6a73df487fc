"""The record of verified strategy files (``solver.verified``): what hits,
what misses, and how ``synth --verify``, ``verify`` and ``patch`` use it."""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest
from click.testing import CliRunner

import gr1patch.cli.synth as synth_cli
from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec
from gr1patch.compiler.store import game_digest
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import InitMode
from gr1patch.solver.changes import apply_changes
from gr1patch.solver.verified import record, recorded

EXAMPLES = Path(__file__).resolve().parents[1] / "specs" / "examples"
SPEC, EDC, BLOCKED = (EXAMPLES / n for n in ("gridworld.spc", "gridworld-block.edc", "gridworld-blocked.spc"))

TOGGLE = """\
ENV: e;
SYS: x [0,2];
SYSINIT: x = 0;
SYSTRANS: [](x = 0 -> x' = 1) & [](x = 1 -> (x' = 0 | x' = 2)) & [](x = 2 -> x' = 0);
SYSGOAL: []<>(x = 2);
"""


@pytest.fixture
def store(tmp_path, monkeypatch) -> Path:
    where = tmp_path / "store"
    monkeypatch.setenv("GR1PATCH_CACHE_DIR", str(where))
    monkeypatch.delenv("GR1PATCH_CACHE", raising=False)
    return where


def run(*args) -> object:
    return CliRunner().invoke(cli, [str(a) for a in args])


def game_of(text: str):
    return compile_spec(parse_spec(text, "<spec>"))


def report_of(tmp_path: Path, *args) -> dict:
    rep = tmp_path / "report.json"
    r = run("patch", *args, "--report", rep)
    assert r.exit_code == 0, r.output
    return json.loads(rep.read_text())["verify"]


def test_a_record_is_for_that_text_game_and_init(store):
    game = game_of(TOGGLE)
    assert not recorded(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert record(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert recorded(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert recorded(game_of(TOGGLE + "# a comment changes the text, not the game\n"),
                    InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert not recorded(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text ")
    assert not recorded(game, InitMode.ALL_INIT, "text")
    assert not recorded(game_of(TOGGLE.replace("x = 2);", "x = 1);")), InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert not recorded(game_of(TOGGLE.replace("x [0,2]", "x [0,3]")), InitMode.ALL_ENV_EXIST_SYS_INIT, "text")


def test_one_side_init_records_tell_an_empty_sysinit_from_true(store, tmp_path):
    """``SYSINIT:;`` and ``SYSINIT: True;`` compile to one game, but under
    ONE_SIDE_INIT the first asks for every state as an initial node and the
    second for one: a strategy verified for one is not taken for the other."""
    spec = ("SYS: y [0,2];\nSYSINIT: {};\n"
            "SYSTRANS: [](y = 0 -> y' = 0) & [](y = 1 -> y' = 1) & [](y = 2 -> y' = 2);\nSYSGOAL: []<> True;\n")
    one, every = tmp_path / "one.spc", tmp_path / "every.spc"
    one.write_text(spec.format("True"))
    every.write_text(spec.format(""))
    s = tmp_path / "s.json"
    assert run("synth", "--init", "ONE_SIDE_INIT", one, "--verify", "-o", s).exit_code == 0
    edc = tmp_path / "e.edc"
    edc.write_text("1\nrelax 1 2\n")
    r = run("patch", "--init", "ONE_SIDE_INIT", every, "-a", s, "-e", edc, "-o", tmp_path / "p.json")
    assert r.exit_code == 2 and "not a valid annotated strategy" in r.output, r.output
    assert not (tmp_path / "p.json").exists()


def test_least_recently_used_entries_go(store, monkeypatch):
    import gr1patch.solver.verified as verified

    monkeypatch.setattr(verified, "MAX_ENTRIES", 2)
    game, init = game_of(TOGGLE), InitMode.ALL_ENV_EXIST_SYS_INIT
    for text in ("a", "b"):
        assert record(game, init, text)
    entries = list((store / "verified").iterdir())
    for k, p in enumerate(entries):  # both used long ago
        os.utime(p, (1000 + k, 1000 + k))
    assert recorded(game, init, "a")  # a hit is a use: now "b" is the oldest
    assert record(game, init, "c")
    assert recorded(game, init, "a") and recorded(game, init, "c") and not recorded(game, init, "b")


def test_turned_off_nothing_is_recorded(store, monkeypatch):
    monkeypatch.setenv("GR1PATCH_CACHE", "off")
    game = game_of(TOGGLE)
    assert not record(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text")
    assert not recorded(game, InitMode.ALL_ENV_EXIST_SYS_INIT, "text")


def test_a_spec_changed_by_an_edc_is_the_game_of_the_changed_spec_written_out():
    text = SPEC.read_text()
    spec = parse_spec(text, str(SPEC))
    game = compile_spec(spec)
    changed = apply_changes(game, parse_edc(EDC.read_text(), spec, str(EDC)))
    assert game_digest(changed) == game_digest(game_of(BLOCKED.read_text()))
    assert game_digest(changed) != game_digest(game)


def test_synth_verify_then_patch_skips_the_input_check(store, tmp_path):
    plain, checked = tmp_path / "plain.json", tmp_path / "checked.json"
    assert run("synth", SPEC, "-o", plain).exit_code == 0
    assert report_of(tmp_path, SPEC, "-a", plain, "-e", EDC)["input"] == "full"
    r = run("synth", SPEC, "--verify", "-v", "-o", checked)
    assert r.exit_code == 0 and "verify: ok" in r.output
    assert report_of(tmp_path, SPEC, "-a", checked, "-e", EDC)["input"] == "recorded"
    assert report_of(tmp_path, SPEC, "-a", checked, "-e", EDC, "--init", "ALL_INIT")["input"] == "full"


def test_verify_records_and_patch_outputs_chain(store, tmp_path):
    nominal, first, second = (tmp_path / f"{n}.json" for n in ("nominal", "first", "second"))
    assert run("synth", SPEC, "-o", nominal).exit_code == 0
    assert run("verify", SPEC, nominal).exit_code == 0
    assert report_of(tmp_path, SPEC, "-a", nominal, "-e", EDC, "-o", first)["input"] == "recorded"
    # The output was checked against SPEC changed by EDC: the changed spec
    # written out (BLOCKED) is the same game, so the next patch of the chain
    # takes it as verified; a sys relax changes nothing.
    relax = tmp_path / "relax.edc"
    relax.write_text("2 12 0 0\nrelax 2 12 0 0 2 12 0 0\n")
    rep = report_of(tmp_path, BLOCKED, "-a", first, "-e", relax, "-o", second)
    assert rep["input"] == "recorded" and rep["mode"] == "incremental"
    assert report_of(tmp_path, BLOCKED, "-a", second, "-e", relax, "--verify", "none")["input"] == "recorded"


def test_a_changed_file_is_checked_again_and_refused(store, tmp_path):
    nominal = tmp_path / "nominal.json"
    assert run("synth", SPEC, "--verify", "-o", nominal).exit_code == 0
    data = json.loads(nominal.read_text())
    node = next(iter(data["nodes"].values()))
    node["trans"] = []  # an answer to no env move
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(data))
    out = tmp_path / "out.json"
    r = run("patch", SPEC, "-a", broken, "-e", EDC, "-o", out)
    assert r.exit_code == 2 and "not a valid annotated strategy" in r.output
    assert not out.exists()


def test_synth_verify_writes_nothing_when_the_check_fails(store, tmp_path, monkeypatch):
    class Failed:
        ok = False

        def report(self, strategy):
            return "node 0: no successor for an env move"

    monkeypatch.setattr(synth_cli, "verify", lambda *a, **k: Failed())
    out = tmp_path / "s.json"
    r = run("synth", SPEC, "--verify", "-o", out)
    assert r.exit_code == 1 and "internal error: the synthesized strategy does not verify" in r.output
    assert not out.exists()


def test_rg_verify_checks_the_reachability_strategy(store, tmp_path):
    spec = tmp_path / "reach.spc"
    spec.write_text(TOGGLE.replace("[]<>(x = 2)", "<>(x = 2)"))
    r = run("rg", spec, "--verify", "-v")
    assert r.exit_code == 0 and "verify: ok" in r.output
