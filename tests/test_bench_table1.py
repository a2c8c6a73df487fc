"""Tests of ``gr1patch bench table1`` (the paper's Table I / Figure 2); no timing assertions."""

from __future__ import annotations

import csv
import sys

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.solver import bench_table1 as t1


def invoke(*args):
    return CliRunner().invoke(cli, ["bench", "table1", *args])


def test_table1_end_to_end_with_csv(tmp_path):
    out = tmp_path / "t1.csv"
    res = invoke("--trials", "2", "--configs", "4x20:0.3", "--csv", str(out))
    assert res.exit_code == 0, res.output
    text = res.output
    for col in ("config", "density", "N", "min", "mean", "max", "std dev", "grew N", "failures"):
        assert col in text
    assert "Table I" in text and "Warm ratio" in text and "Mean absolute times" in text
    assert "Where the cold time goes" in text and "Node floor of the warm ratio" in text
    assert "4x20:0.3" in text
    assert "Failures:" in text
    rows = list(csv.DictReader(out.open(encoding="utf-8")))
    assert len(rows) == 2
    assert set(t1.CSV_FIELDS) <= set(rows[0])
    for r in rows:
        assert r["config"] == "4x20:0.3"
        if not r["failure"]:
            for k in ("global_cold", "patch_cold", "global_warm", "patch_warm", "ratio_cold"):
                assert float(r[k]) > 0
            assert 0 <= float(r["node_floor"]) <= float(r["nodes_added"]) / float(r["nodes_global"])


def test_trials_are_deterministic_apart_from_times():
    cfg = t1.parse_config("4x20:0.3")
    a, b = t1.run_trial(cfg, 0, 5), t1.run_trial(cfg, 0, 5)
    for k in ("block_row", "block_col", "world_seed", "nodes_nominal", "nodes_patched", "grow_steps", "failure"):
        assert getattr(a, k) == getattr(b, k)


def test_failures_are_listed_not_dropped():
    ok = t1.Trial("4x20:0.3", 4, 20, 0.3, 0, 0, global_cold=1.0, patch_cold=0.5, global_warm=1.0,
                  patch_warm=0.1, ratio_cold=0.5, ratio_warm=0.1, grow_steps=1)
    bad = t1.Trial("4x20:0.3", 4, 20, 0.3, 1, 1, failure="no patch: lost")
    report = t1.format_report([ok, bad])
    assert ("Failures: 1 of 2 trials (0 with an unrealizable changed spec, which the patch refused too;"
            " 1 other):") in report
    assert "trial 1 (seed 1): no patch: lost" in report
    s = t1.summarize([ok, bad])[0]
    assert (s.trials, s.ok, s.failures, s.grew) == (2, 1, 1, 1)


def test_an_unrealizable_block_is_refused_by_the_patch_too():
    # blocks="any" (the paper's way): seed 0 at 4x20:0.5 blocks a cell the
    # robot cannot do without; the trial fails, and says the patch agreed.
    t = t1.run_trial(t1.parse_config("4x20:0.5"), 0, 0, blocks="any")
    assert t.failure.startswith("the changed spec is unrealizable; the patch refused it too (")
    assert "the changed game is unrealizable" in t.failure
    report = t1.format_report([t], blocks="any")
    assert "1 with an unrealizable changed spec, which the patch refused too; 0 other" in report
    assert (t1.summarize([t])[0].failures, t1.summarize([t])[0].refused) == (1, 1)


def test_parse_configs():
    assert t1.parse_configs("paper") == t1.PAPER_CONFIGS
    assert t1.parse_configs("4x20:0.3, 6x20:0.7") == (t1.Config(4, 20, 0.3), t1.Config(6, 20, 0.7))
    with pytest.raises(ValueError, match="ROWSxCOLS:DENSITY"):
        t1.parse_config("4-20")


def test_bad_configs_is_a_usage_error():
    res = invoke("--trials", "1", "--configs", "nonsense")
    assert res.exit_code == 2
    assert "ROWSxCOLS:DENSITY" in res.output


def test_plot_without_matplotlib_exits_2(tmp_path, monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    res = invoke("--trials", "1", "--configs", "4x20:0.3", "--plot", str(tmp_path / "f.png"))
    assert res.exit_code == 2
    assert "pip install 'gr1patch[bench]'" in res.output


def test_plot_writes_figure(tmp_path):
    pytest.importorskip("matplotlib")
    fig = tmp_path / "fig2.png"
    res = invoke("--trials", "1", "--configs", "4x20:0.3", "--plot", str(fig))
    assert res.exit_code == 0, res.output
    assert fig.stat().st_size > 0


def test_timed_patches_never_reuse_an_earlier_runs_memos(monkeypatch, tmp_path):
    from gr1patch.compiler.cache import compile_text
    from gr1patch.solver import patch as patch_module
    from gr1patch.specs.gridworld import block, gridworld, solver_realizable, world_spec

    world = gridworld(4, 20, 0.3, 1, is_realizable=solver_realizable)
    text = world_spec(world)
    spec, game = compile_text(text, "<nominal>")
    nominal = t1.synthesize(game).strategy
    b = block(world, nominal, 1, radius=1, spec_text=text, is_realizable=solver_realizable)
    patched = []
    real_patch = patch_module.patch

    def spy(g, *args, **kwargs):
        patched.append(g)
        # a game patched before carries the patcher's memo
        assert "_state_coder" not in g.__dict__
        return real_patch(g, *args, **kwargs)

    monkeypatch.setattr(t1, "patch", spy)
    fresh = t1._fresh_games(text, "<nominal>", tmp_path)
    for _ in range(2):
        t1._cached_patch(text, b.edc_text, nominal)
        t1._timed_on(fresh(), lambda g: t1.patch(g, nominal, t1.parse_edc(b.edc_text, spec, "<e>"), check=False))
    # and no two runs share a BDD manager (CUDD's computed table)
    assert len({id(g.bdd) for g in patched}) == 4


@pytest.mark.parametrize("option, target", [("--csv", "nodir/t.csv"), ("--csv", "isdir"),
                                            ("--plot", "nodir/f.png"), ("--plot", "isdir")])
def test_an_unwritable_output_is_refused_before_any_trial(tmp_path, option, target):
    if option == "--plot":
        pytest.importorskip("matplotlib")
    (tmp_path / "isdir").mkdir()
    res = invoke("--trials", "1", "--configs", "4x20:0.3", option, str(tmp_path / target))
    assert res.exit_code == 2, res.output
    assert f"{tmp_path / target}: error: cannot write the output" in res.output
    assert "Table I" not in res.output and "trials" not in res.output


def test_a_plot_format_matplotlib_cannot_draw_is_refused_before_any_trial(tmp_path):
    pytest.importorskip("matplotlib")
    res = invoke("--trials", "1", "--configs", "4x20:0.3", "--plot", str(tmp_path / "f.xyz"))
    assert res.exit_code == 2, res.output
    assert "matplotlib cannot draw a .xyz file" in res.output and "Table I" not in res.output


def test_csv_and_plot_are_written_together(tmp_path):
    pytest.importorskip("matplotlib")
    res = invoke("--trials", "1", "--configs", "4x20:0.3", "--csv", str(tmp_path / "t.csv"),
                 "--plot", str(tmp_path / "f.png"))
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.png", "t.csv"]
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize("config, free", [("1x1:0.0", 1), ("2x2:0.3", 3)])
def test_a_configuration_too_small_for_a_world_is_a_usage_error(config, free):
    res = invoke("--trials", "1", "--configs", config)
    assert res.exit_code == 2, res.output
    assert f"configuration {config!r}: a " in res.output
    assert f"has {free} free cell(s); at least 4 are needed" in res.output
    assert "Failures" not in res.output


def test_a_bad_bdd_setting_is_refused_before_any_trial(monkeypatch):
    monkeypatch.setenv("GR1PATCH_BDD", "bogus")
    res = invoke("--trials", "1", "--configs", "4x20:0.3")
    assert res.exit_code == 2, res.output
    assert res.output == ("gr1patch: error: GR1PATCH_BDD='bogus' is not a BDD backend; "
                          "expected one of cudd, autoref\n")
