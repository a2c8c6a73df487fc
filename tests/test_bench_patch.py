"""Tests of ``gr1patch bench patch-scaling``; no timing assertions."""

from __future__ import annotations

from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.solver import bench_patch


def test_patch_scaling_reports_every_size_verified():
    res = CliRunner().invoke(cli, ["bench", "patch-scaling", "--sizes", "8,12", "--runs", "2", "--blocks", "2"])
    assert res.exit_code == 0, res.output
    rows = [line.split() for line in res.output.splitlines() if line.strip().startswith(("8x8", "12x12"))]
    assert [r[0] for r in rows] == ["8x8", "12x12"]
    for r in rows:
        assert r[-1] == "yes" and int(r[3]) >= 1  # verified; at least one block timed
    assert rows[0][7] == rows[0][9] == "1.00"  # the first size is the ratios' base


def test_runs_take_turns_and_never_share_a_game(monkeypatch):
    seen = []
    real = bench_patch._timed_step

    def spy(game, nominal, changes, check=False):
        out = real(game, nominal, changes, check)
        seen.append((len(nominal.nodes), out[2].game))  # kept alive, so ids stay distinct
        return out

    monkeypatch.setattr(bench_patch, "_timed_step", spy)
    results = bench_patch.run_sizes([8, 12], runs=2, blocks=1)
    assert [r.size for r in results] == [8, 12]
    sizes = [n for n, _ in seen]  # each block twice: check off, check on
    assert sizes[0] == sizes[1] != sizes[2] == sizes[3] and sizes[:4] == sizes[4:]  # 8, 8, 12, 12, 8, ...
    assert len({id(g) for _, g in seen}) == len(seen)


def test_sizes_say_what_is_expected():
    def invoke(sizes):
        return CliRunner().invoke(cli, ["bench", "patch-scaling", "--sizes", sizes, "--runs", "1", "--blocks", "1"])

    res = invoke("")
    assert res.exit_code == 2 and "'': no size given; expected sizes like 32,256" in res.output
    res = invoke("4,32")
    assert res.exit_code == 2 and "'4,32': every size must be >= 8, found 4" in res.output
    help_text = " ".join(CliRunner().invoke(cli, ["bench", "patch-scaling", "--help"]).output.split())
    assert "each N >= 8" in help_text


def test_the_bench_group_names_its_three_benchmarks():
    text = " ".join(CliRunner().invoke(cli, ["bench", "--help"]).output.split())
    assert "(table1), patch cost vs world size (patch-scaling), synthesis times (synth)" in text
    text = " ".join(CliRunner().invoke(cli, ["--help"]).output.split())
    assert "bench Benchmarks: table1 (the paper's Table I), patch-scaling, synth." in text
