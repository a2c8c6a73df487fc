"""``gr1patch patch``: output verified and re-patchable, a chain of 20 blocks
through the CLI, env-edge changes from files, bad inputs (exit 2 / 1,
message, nothing written), unrealizable changed game, --max-grow, --report."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_spec
from gr1patch.solver.formats import read_strategy, write_json
from gr1patch.solver.verify import verify
from gr1patch.specs import gridworld as gw
from test_patch import ARBITER2

EXAMPLES = Path(__file__).resolve().parents[1] / "specs" / "examples"
SPEC = EXAMPLES / "gridworld.spc"
BLOCKED = EXAMPLES / "gridworld-blocked.spc"
EDC = EXAMPLES / "gridworld-block.edc"


def run(args):
    return CliRunner().invoke(cli, [str(a) for a in args])


def synth(spec: Path, out: Path) -> Path:
    r = run(["synth", spec, "-o", out])
    assert r.exit_code == 0, r.output
    return out


@pytest.fixture(scope="module")
def nominal(tmp_path_factory) -> Path:
    return synth(SPEC, tmp_path_factory.mktemp("nominal") / "g.json")


def strategy_of(path: Path, spec_text: str):
    return read_strategy(path.read_text(), str(path), parse_spec(spec_text, "<spec>"))


def verifies(spec_text: str, path: Path, **kw) -> bool:
    game = compile_spec(parse_spec(spec_text, "<spec>"))
    return verify(game, strategy_of(path, spec_text), **kw).ok


# ------------------------------------------------------------ success


def test_patch_writes_verified_strategy_that_avoids_the_cell(nominal, tmp_path):
    out, rep = tmp_path / "p.json", tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--report", rep, "-v"])
    assert r.exit_code == 0, r.output
    assert "growth steps" in r.output  # -v report on stderr (mixed in by CliRunner)
    assert verifies(BLOCKED.read_text(), out)
    v = run(["verify", BLOCKED, out])
    assert v.exit_code == 0, v.output
    s = strategy_of(out, BLOCKED.read_text())
    assert not [n for n in s.nodes if (n.state[2], n.state[3]) == (2, 2)]
    report = json.loads(rep.read_text())
    assert report["neighbourhood"]["grow_steps"] >= 1
    assert report["neighbourhood"]["states_after"] > report["neighbourhood"]["states_before"]
    assert report["affected"]["cond1"] > 0
    assert report["nodes"]["after"] == len(s.nodes)
    assert "note: N grew" not in r.output  # -v said it in full


def test_growth_of_n_is_noted_without_v(nominal, tmp_path):
    """The patch was less local than the .edc's N: said without -v too."""
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", tmp_path / "p.json"])
    assert r.exit_code == 0, r.output
    assert re.search(r"^gr1patch: note: N grew from \d+ to [\d,]+ states in \d+ growth step\(s\)", r.output, re.M)


@pytest.mark.parametrize("fmt", ["aut", "txt", "dot"])
def test_other_output_formats(nominal, fmt):
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-t", fmt])
    assert r.exit_code == 0, r.output
    assert r.output.strip()
    if fmt == "dot":  # what the patch changed is marked, and counted under the graph
        marked = sum(1 for line in r.stdout.splitlines() if line.startswith("  n") and "dashed" in line)
        assert marked > 0
        assert f"outline: {marked} of " in r.stdout and "against the input strategy" in r.stdout


def test_aut_input(nominal, tmp_path):
    aut = tmp_path / "g.aut"
    assert run(["convert", nominal, "-t", "aut", "-o", aut]).exit_code == 0
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", aut, "-e", EDC, "-o", out])
    assert r.exit_code == 0, r.output
    assert verifies(BLOCKED.read_text(), out)


def test_output_can_be_patched_again(nominal, tmp_path):
    first = tmp_path / "p1.json"
    assert run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", first]).exit_code == 0
    text = BLOCKED.read_text()
    assert verifies(text, first, annotation=True)
    b = gw.block(gw.parse_world(text), strategy_of(first, text), 3, spec_text=text,
                 is_realizable=gw.solver_realizable)
    spec2, edc2 = tmp_path / "s2.spc", tmp_path / "b2.edc"
    spec2.write_text(b.changed_spec_text)
    edc2.write_text(b.edc_text)
    second = tmp_path / "p2.json"
    r = run(["patch", BLOCKED, "-a", first, "-e", edc2, "-o", second])
    assert r.exit_code == 0, r.output
    assert verifies(b.changed_spec_text, second, annotation=True)
    assert run(["verify", spec2, second]).exit_code == 0


def test_chain_of_20_blocks_through_cli(tmp_path):
    world = gw.gridworld(6, 20, 0.1, 0)  # room for 25 successive blocks
    text = gw.world_spec(world)
    spec = tmp_path / "s0.spc"
    spec.write_text(text)
    strat = synth(spec, tmp_path / "a0.json")
    for k in range(20):
        b = gw.block(world, strategy_of(strat, text), 100 + k, spec_text=text, is_realizable=gw.solver_realizable)
        edc = tmp_path / f"b{k}.edc"
        edc.write_text(b.edc_text)
        out = tmp_path / f"a{k + 1}.json"
        r = run(["patch", spec, "-a", strat, "-e", edc, "-o", out])
        assert r.exit_code == 0, f"block {k} at {b.cell}: {r.output}"
        world, text = b.world, b.changed_spec_text
        spec = tmp_path / f"s{k + 1}.spc"
        spec.write_text(text)
        assert verifies(text, out), f"block {k} at {b.cell}"
        blocked = set(world.robot_blocked)
        assert not [n for n in strategy_of(out, text).nodes if (n.state[2], n.state[3]) in blocked]
        strat = out
    assert len(world.robot_blocked) == 20
    assert run(["verify", spec, strat]).exit_code == 0


# ------------------------------------------------------------ env-edge changes

TOGGLE = """\
ENV: e;
SYS: x [0,3];
ENVINIT: !e;
ENVTRANS: ;
ENVGOAL: []<> !e;
SYSINIT: x = 0;
SYSTRANS: [](x = 0 -> (x' = 0 | x' = 1))
& [](x = 1 -> (x' = 0 | x' = 1 | x' = 2))
& [](x = 2 -> (x' = 1 | x' = 2 | x' = 3))
& [](x = 3 -> (x' = 2 | x' = 3 | x' = 0))
& [](e' -> !(x' = 3));
SYSGOAL: []<> x = 3 & []<> x = 0;
"""

# e can never become true (until relaxed); short way 0 -> 1 -> 3, long way 0 -> 4 -> 5 -> 3.
ENV_RELAX = """\
ENV: e;
SYS: x [0,7];
ENVINIT: !e;
ENVTRANS: [](!e');
ENVGOAL: ;
SYSINIT: x = 0;
SYSTRANS: [](x = 0 -> (x' = 1 | x' = 4))
& [](x = 1 -> (x' = 3 | x' = 0))
& [](x = 4 -> x' = 5)
& [](x = 5 -> x' = 3)
& [](x = 3 -> x' = 0)
& [](!(x' = 2) & !(x' = 6) & !(x' = 7))
& [](e' -> !(x' = 3));
SYSGOAL: []<> x = 3;
"""

# The changed specs, to verify the CLI's output against phi' written as a spec.
TOGGLE_RESTRICTED = TOGGLE.replace("ENVTRANS: ;", "ENVTRANS: [](!(!e & x = 1 & e'));")
TOGGLE_BLOCKENV = TOGGLE.replace("ENVTRANS: ;", "ENVTRANS: [](!e');")
TOGGLE_RELAXED = TOGGLE.replace("[](x = 0 -> (x' = 0 | x' = 1))", "[](x = 0 -> (x' = 0 | x' = 1 | (!e' & x' = 2)))")
ENV_RELAXED = ENV_RELAX.replace("ENVTRANS: [](!e');", "ENVTRANS: [](!e' | (!e & x = 1));")


def write(tmp_path, name, text) -> Path:
    p = tmp_path / name
    p.write_text(text)
    return p


@pytest.mark.parametrize(
    "spec_text, edc, changed_text, unchanged",
    [
        pytest.param(ENV_RELAX, "0 1\n0 0\n0 3\nrelax 0 1 1\n", ENV_RELAXED, False, id="env-relax"),
        pytest.param(TOGGLE, "0 1\n0 2\nrestrict 0 1 1\n", TOGGLE_RESTRICTED, False, id="env-restrict"),
        pytest.param(TOGGLE, "0 0\nblockenv 1\n", TOGGLE_BLOCKENV, False, id="blockenv"),
        pytest.param(TOGGLE, "0 0\n0 1\nrelax 0 0 0 2\n", TOGGLE_RELAXED, True, id="sys-relax"),
    ],
)
def test_env_and_sys_edge_changes(tmp_path, spec_text, edc, changed_text, unchanged):
    spec = write(tmp_path, "s.spc", spec_text)
    changed = write(tmp_path, "c.spc", changed_text)
    e = write(tmp_path, "c.edc", edc)
    a = synth(spec, tmp_path / "a.json")
    out, rep = tmp_path / "p.json", tmp_path / "r.json"
    r = run(["patch", spec, "-a", a, "-e", e, "-o", out, "--report", rep])
    assert r.exit_code == 0, r.output
    assert run(["verify", changed, out]).exit_code == 0
    report = json.loads(rep.read_text())
    assert report["unchanged"] is unchanged
    if unchanged:
        before, after = strategy_of(a, spec_text), strategy_of(out, spec_text)
        assert [(n.state, n.mode, n.rgrad, n.initial, n.trans) for n in before.nodes] == [
            (n.state, n.mode, n.rgrad, n.initial, n.trans) for n in after.nodes
        ]
    if "relax 0 1 1" in edc:
        assert report["affected"]["cond2"] == 1
        assert report["neighbourhood"]["grow_steps"] > 0


# ------------------------------------------------------------ bad inputs


def test_edc_values_outside_the_spec(nominal, tmp_path):
    e = write(tmp_path, "bad.edc", "0 0 1 1\nblocksys 9 99\n")
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", e, "-o", out])
    assert r.exit_code == 2, r.output
    assert "bad.edc:2:" in r.output and "outside its domain" in r.output
    assert not out.exists()


def test_edc_wrong_number_of_values(nominal, tmp_path):
    e = write(tmp_path, "bad.edc", "0 0 1\nblocksys 1 1\n")
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", e, "-o", out])
    assert r.exit_code == 2, r.output
    assert not out.exists()


def test_strategy_for_another_spec(tmp_path):
    other = synth(write(tmp_path, "t.spc", TOGGLE), tmp_path / "t.json")
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", other, "-e", EDC, "-o", out])
    assert r.exit_code == 2, r.output
    assert "variable" in r.output and "declares" in r.output
    assert not out.exists()


def test_strategy_that_does_not_verify(nominal, tmp_path):
    s = strategy_of(nominal, SPEC.read_text())
    victim = next(n for n in s.nodes if n.rgrad > 0 and n.trans)
    victim.trans = victim.trans[:-1] if len(victim.trans) > 1 else []
    victim.rgrad = 0  # breaks Definition 1 as well as the env coverage
    bad = write(tmp_path, "bad.json", write_json(s))
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", bad, "-e", EDC, "-o", out])
    assert r.exit_code == 2, r.output  # bad input, not "no patch exists"
    assert "not a valid annotated strategy" in r.output
    assert not out.exists()
    # Taken unchecked, it gets a patch that does not verify: the input is blamed, not gr1patch.
    r = run(["patch", SPEC, "-a", bad, "-e", EDC, "-o", out, "--no-verify"])
    assert r.exit_code == 2, r.output
    assert "not checked before patching: --no-verify" in r.output and "internal error" not in r.output
    assert not out.exists()


def test_report_and_output_must_differ(nominal, tmp_path):
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--report", tmp_path / "." / "p.json"])
    assert r.exit_code == 2, r.output
    assert "also the output" in r.output and not out.exists()


@pytest.mark.parametrize("target", ["nodir/x.json", "isdir"])
def test_no_report_when_the_output_cannot_be_written(nominal, tmp_path, target):
    (tmp_path / "isdir").mkdir()
    report = tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", tmp_path / target, "--report", report])
    assert r.exit_code == 2, r.output
    assert f"{tmp_path / target}: error: cannot write the output" in r.output
    assert not report.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["isdir"]


def test_a_reachability_strategy_is_refused_as_such(tmp_path):
    # No SYSGOAL: a GR(1) game and, for rg, "block the environment" -- the JSON says which.
    spec = tmp_path / "blk.spc"
    spec.write_text("ENV: x;\nSYS: y;\nSYSINIT: !y;\nENVTRANS: [] !y;\n")
    (tmp_path / "blk.edc").write_text("0 0\nblocksys 1\n")
    r = run(["rg", spec, "-o", tmp_path / "blk.json"])
    assert r.exit_code == 0, r.output
    r = run(["patch", spec, "-a", tmp_path / "blk.json", "-e", tmp_path / "blk.edc", "-o", tmp_path / "p.json"])
    assert r.exit_code == 2, r.output
    assert (f"{tmp_path / 'blk.json'}: error: this is a reachability game's strategy (its JSON says so, "
            "as gr1patch rg writes it): patching reachability games is not supported") in r.output
    assert "Definition 1" not in r.output and not (tmp_path / "p.json").exists()


def test_gr1c_annotation_convention_is_recomputed(nominal, tmp_path):
    """A JSON marked as gr1c's: its modes/rgrad are ignored and recomputed."""
    s = strategy_of(nominal, SPEC.read_text())
    s.extra["annotation"] = "gr1c"
    top = max(n.rgrad for n in s.nodes)
    for n in s.nodes:
        n.rgrad = top - n.rgrad  # scrambled: not Definition 1 any more
    p = write(tmp_path, "g.json", write_json(s))
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", p, "-e", EDC, "-o", out])
    assert r.exit_code == 0, r.output
    assert "gr1c's annotation convention" in r.output and "recomputed" in r.output
    assert verifies(BLOCKED.read_text(), out)


CORRIDOR = """\
SYS: x [0,4];
SYSINIT: x = 0;
SYSTRANS: [](x = 0 -> (x' = 0 | x' = 1))
& [](x = 1 -> (x' = 0 | x' = 1 | x' = 2))
& [](x = 2 -> (x' = 1 | x' = 2 | x' = 3))
& [](x = 3 -> (x' = 2 | x' = 3 | x' = 4))
& [](x = 4 -> (x' = 3 | x' = 4));
SYSGOAL: []<> x = 0 & []<> x = 4;
"""


def test_unrealizable_changed_game(tmp_path):
    spec = write(tmp_path, "c.spc", CORRIDOR)
    a = synth(spec, tmp_path / "a.json")
    e = write(tmp_path, "cut.edc", "1\n2\n3\nblocksys 2\n")
    out = tmp_path / "p.json"
    r = run(["patch", spec, "-a", a, "-e", e, "-o", out])
    assert r.exit_code == 1, r.output
    assert "goal mode" in r.output and "unrealizable" in r.output
    assert not out.exists()


def test_max_grow_zero_on_a_trial_that_needs_growth(nominal, tmp_path):
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--max-grow", "0"])
    assert r.exit_code == 1, r.output
    assert "goal mode" in r.output and "--max-grow 0" in r.output
    r = run(["patch", SPEC, "-a", nominal, "-e", write(tmp_path, "far.edc", "0 0 0 0\nblocksys 2 2\n"),
             "-o", out, "--max-grow", "0"])
    assert r.exit_code == 1, r.output
    assert re.search(r"goal mode \d+: affected node \d+ \(state [\d ]+\) lies outside N", r.output), r.output
    assert not out.exists()
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--max-grow", "1"])
    assert r.exit_code == 0, r.output


# ------------------------------------------------------------ gr1c strategies as input

STRATEGIES = Path(__file__).resolve().parent / "strategies"
COUNTER_EDC = "1\n2\n3\nrelax 1 3\nrestrict 2 3\n"  # the way up must jump from 1 to 3


def counter_changed():
    from gr1patch.grammar import parse_edc
    from gr1patch.solver.changes import apply_changes

    spec = parse_spec((STRATEGIES / "counter.spc").read_text(), "counter.spc")
    game = compile_spec(spec)
    return spec, game, apply_changes(game, parse_edc(COUNTER_EDC, spec, "<edc>"))


@pytest.mark.parametrize("aut, note", [
    ("counter_gr1c.aut", "its annotation is not a Definition 1 reach annotation"),  # aut: no metadata
    ("counter_unknown.aut", "it carries no reach annotation"),  # rgrad -1 everywhere, as gr1py writes
])
def test_foreign_aut_strategy_is_patched(tmp_path, aut, note):
    e = write(tmp_path, "c.edc", COUNTER_EDC)
    out = tmp_path / "p.json"
    r = run(["patch", STRATEGIES / "counter.spc", "-a", STRATEGIES / aut, "-e", e, "-o", out])
    assert r.exit_code == 0, r.output
    assert note in r.output and "recomputed the goal modes and reach annotation" in r.output
    spec, _, changed = counter_changed()
    result = read_strategy(out.read_text(), str(out), spec)
    v = verify(changed, result)
    assert v.ok, v.report(result)
    assert not [n for n in result.nodes for w in n.trans if (n.state, result.nodes[w].state) == ((2,), (3,))]


def test_aut_strategy_converted_to_json_is_patched_as_the_aut_is(tmp_path):
    """aut carries no annotation metadata, so neither does its JSON: both
    get their annotation recomputed (the JSON used to claim ours, and was
    refused)."""
    e = write(tmp_path, "c.edc", COUNTER_EDC)
    js = tmp_path / "c.json"
    r = run(["convert", STRATEGIES / "counter_gr1c.aut", "--spec", STRATEGIES / "counter.spc", "-o", js])
    assert r.exit_code == 0, r.output
    out = tmp_path / "p.json"
    r = run(["patch", STRATEGIES / "counter.spc", "-a", js, "-e", e, "-o", out])
    assert r.exit_code == 0, r.output
    assert "recomputed the goal modes and reach annotation" in r.output
    assert json.loads(json.loads(out.read_text())["extra"])["annotation"] == "gr1patch"
    # An aut input that verifies as it is: its patch says it carries ours.
    again = tmp_path / "q.json"
    aut = tmp_path / "s.aut"
    assert run(["synth", STRATEGIES / "counter.spc", "-t", "aut", "-o", aut]).exit_code == 0
    r = run(["patch", STRATEGIES / "counter.spc", "-a", aut, "-e", e, "-o", again])
    assert r.exit_code == 0, r.output
    assert "recomputed" not in r.output
    assert json.loads(json.loads(again.read_text())["extra"])["annotation"] == "gr1patch"


def test_gr1c_aut_strategy_that_is_not_winning(tmp_path):
    e = write(tmp_path, "c.edc", COUNTER_EDC)
    out = tmp_path / "p.json"
    r = run(["patch", STRATEGIES / "counter.spc", "-a", STRATEGIES / "counter_gr1c_stuck.aut", "-e", e,
             "-o", out])
    assert r.exit_code == 2, r.output
    assert "not a valid annotated strategy" in r.output and "objective" in r.output
    assert not out.exists()


# ------------------------------------------------------------ --verify and --fallback


@pytest.mark.parametrize("mode", ["full", "incremental", "none"])
def test_verify_modes(nominal, tmp_path, mode):
    out, rep = tmp_path / "p.json", tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--verify", mode, "--report", rep, "-v"])
    assert r.exit_code == 0, r.output
    assert verifies(BLOCKED.read_text(), out)
    v = json.loads(rep.read_text())["verify"]
    assert v["mode"] == mode and v["reason"] is None
    if mode == "none":
        assert v["ok"] is None and "skipped" in r.output
    else:
        assert v["ok"] is True
    if mode == "incremental":
        assert v["checks"][0].startswith("incremental:")
        assert re.search(r"^gr1patch: verify \(incremental\): \d+ of \d+ node\(s\) re-checked", r.output, re.M)


def test_report_says_the_full_check_ran_on_a_small_automaton(tmp_path):
    """--verify incremental on an automaton under 100 nodes runs the full
    check (cheaper there): the report's mode and the -v line say "full"."""
    spec = write(tmp_path, "c.spc", CORRIDOR)
    a = synth(spec, tmp_path / "a.json")
    e = write(tmp_path, "c.edc", "2\nrestrict 2 2\n")
    rep = tmp_path / "r.json"
    r = run(["patch", spec, "-a", a, "-e", e, "-o", tmp_path / "p.json", "--report", rep, "-v"])
    assert r.exit_code == 0, r.output
    v = json.loads(rep.read_text())["verify"]
    assert (v["mode"], v["requested"]) == ("full", "incremental")
    assert v["checks"][0].startswith("full (a small automaton")
    assert v["reason"].startswith("a small automaton")
    assert "gr1patch: verify (full): (a small automaton" in r.output


def test_incremental_verify_is_full_without_a_verified_input(nominal, tmp_path):
    rep = tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "--no-verify", "--report", rep])
    assert r.exit_code == 0, r.output
    v = json.loads(rep.read_text())["verify"]
    assert (v["mode"], v["requested"]) == ("full", "incremental")
    assert "not checked (--no-verify)" in v["reason"]


@pytest.mark.parametrize("mode", ["full", "incremental"])
def test_patched_strategy_that_does_not_verify_is_not_written(nominal, tmp_path, monkeypatch, mode):
    import gr1patch.cli.patch as cli_patch

    real = cli_patch.patch_strategy

    def broken(*args, **kw):
        result, changed, report = real(*args, **kw)
        victim = next(n for n in result.nodes if len(n.trans) > 1)
        victim.trans.pop()
        return result, changed, report

    monkeypatch.setattr(cli_patch, "patch_strategy", broken)
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--verify", mode])
    assert r.exit_code == 1, r.output
    assert "internal error: the patched strategy does not verify" in r.output
    assert "missing-move" in r.output
    assert not out.exists()


def test_fallback_resynthesizes_when_no_local_patch(nominal, tmp_path):
    out, rep = tmp_path / "p.json", tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--max-grow", "0", "--fallback",
             "--report", rep])
    assert r.exit_code == 0, r.output
    assert "no local patch" in r.output and "--fallback: resynthesized globally" in r.output
    assert verifies(BLOCKED.read_text(), out)
    data = json.loads(rep.read_text())
    assert data["fallback"]["resynthesized"] is True
    assert data["fallback"]["nodes"] == len(strategy_of(out, BLOCKED.read_text()).nodes)
    assert data["verify"]["mode"] == "full" and data["verify"]["ok"] is True
    assert data["verify"]["reason"].startswith("a globally resynthesized automaton")


def test_fallback_whose_strategy_would_be_too_large_says_so(nominal, tmp_path, monkeypatch):
    import gr1patch.cli.patch as patch_cli

    real = patch_cli.synthesize
    monkeypatch.setattr(patch_cli, "synthesize", lambda *a, **k: real(*a, **k, max_nodes=3))
    out = tmp_path / "p.json"
    r = run(["patch", SPEC, "-a", nominal, "-e", EDC, "-o", out, "--max-grow", "0", "--fallback"])
    assert r.exit_code == 1, r.output
    assert "--fallback: the strategy automaton would have more than 3 nodes" in r.output
    assert "internal error" not in r.output
    assert not out.exists()



def test_env_move_of_a_spec_without_env_variables_is_patched_with_a_warning(tmp_path):
    """``restrict 2`` on a spec with no env variables removes the only env
    move from x=2 (legal, FORMATS.md); likely a typo, so it is said."""
    spec = write(tmp_path, "c.spc", CORRIDOR)
    a = synth(spec, tmp_path / "a.json")
    e = write(tmp_path, "r.edc", "2\nrestrict 2\n")
    r = run(["patch", spec, "-a", a, "-e", e, "-o", tmp_path / "p.json"])
    assert r.exit_code == 0, r.output
    assert re.search(r"r\.edc:2:1: warning: the spec declares no environment variables", r.output)

def test_fallback_with_an_unrealizable_changed_game(tmp_path):
    spec = write(tmp_path, "c.spc", CORRIDOR)
    a = synth(spec, tmp_path / "a.json")
    e = write(tmp_path, "cut.edc", "1\n2\n3\nblocksys 2\n")
    out = tmp_path / "p.json"
    r = run(["patch", spec, "-a", a, "-e", e, "-o", out, "--fallback"])
    assert r.exit_code == 1, r.output
    assert "unrealizable" in r.output and "nothing to resynthesize" in r.output
    assert not out.exists()


def test_patch_through_new_goal_nodes_is_reported(tmp_path):
    """On a two-client arbiter the detour must pass through goal states that
    have no node: the patch succeeds with new goal nodes and says so."""
    spec = tmp_path / "arbiter2.spc"
    spec.write_text(ARBITER2)
    strat = synth(spec, tmp_path / "a.json")
    edc = tmp_path / "c.edc"
    edc.write_text("0 1 1 0\nrestrict 0 1 1 0 0 1 0 0\n")
    out, report = tmp_path / "p.json", tmp_path / "r.json"
    r = run(["patch", spec, "-a", strat, "-e", edc, "-o", out, "--report", report, "-v"])
    assert r.exit_code == 0, r.output
    assert "new goal nodes" in r.output
    assert json.loads(report.read_text())["new_goal_nodes"] is True
    changed = ARBITER2.replace("SYSTRANS: [](!g1' | !g2')",
                               "SYSTRANS: [](!g1' | !g2') & []((!r1 & r2 & g1 & !g2) -> !(!g1' & !g2'))")
    assert verifies(changed, out)


def test_commands_exit_without_cudd_complaining(tmp_path):
    """As the console script runs them (its own process, its garbage
    collector thresholds): no BDD may outlive the command, or CUDD prints
    "Still N nodes referenced upon shutdown" at exit.  A reference cycle
    through the verifier once did that after a patch that changed nothing."""
    import subprocess
    import sys

    (tmp_path / "none.edc").write_text("# no change\n")
    nominal, patched, dot = tmp_path / "n.json", tmp_path / "p.json", tmp_path / "p.dot"
    commands = [
        ["synth", SPEC, "-o", nominal],
        ["patch", SPEC, "-a", nominal, "-e", EDC, "-o", patched, "-v"],
        ["patch", SPEC, "-a", nominal, "-e", tmp_path / "none.edc", "-o", tmp_path / "same.json"],
        ["patch", SPEC, "-a", nominal, "-e", EDC, "--verify", "full", "-t", "dot", "-o", dot],
        ["verify", BLOCKED, patched],
        ["convert", patched, "-t", "dot", "--diff", nominal],
    ]
    for args in commands:
        r = subprocess.run([sys.executable, "-c", "import sys; from gr1patch.cli.main import main; main()",
                            *map(str, args)], capture_output=True, text=True, timeout=120)
        assert r.returncode == 0, (args, r.stderr)
        assert "referenced" not in r.stderr and "Exception ignored" not in r.stderr, (args, r.stderr)


def test_duplicate_nodes_of_the_input_are_merged_and_said(nominal, tmp_path):
    """Two nodes of one state and mode in the input (a valid automaton):
    the patch merges them first, says so on stderr, and the report counts
    the input's nodes apart from those it patched."""
    data = json.loads(Path(nominal).read_text())
    nodes = data["nodes"]
    first = next(k for k in nodes if any(k in n["trans"] for n in nodes.values()))
    nodes["dup"] = dict(nodes[first], trans=list(nodes[first]["trans"]), initial=False)
    pred = next(k for k, n in nodes.items() if first in n["trans"] and k != "dup")
    nodes[pred]["trans"] = ["dup" if t == first else t for t in nodes[pred]["trans"]]
    dup = tmp_path / "dup.json"
    dup.write_text(json.dumps(data))
    assert run(["verify", SPEC, dup]).exit_code == 0
    rep = tmp_path / "r.json"
    r = run(["patch", SPEC, "-a", dup, "-e", EDC, "-o", tmp_path / "p.json", "--report", rep])
    assert r.exit_code == 0, r.output
    counts = json.loads(rep.read_text())["nodes"]
    assert counts["input"] == len(nodes) == counts["before"] + 1
    assert counts["before"] - counts["removed"] + counts["added"] == counts["after"]
    assert f"dup.json: note: its {len(nodes)} nodes became {counts['before']} after merging" in r.output
