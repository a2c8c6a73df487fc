"""``gr1patch bench synth`` end to end on one tiny instance (no timing assertions)."""

from __future__ import annotations

import csv

import pytest

from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.solver import bench_synth


def test_bench_synth_one_instance(tmp_path):
    out_csv = tmp_path / "synth.csv"
    r = CliRunner().invoke(
        cli,
        ["bench", "synth", "--families", "arbiter", "--max-n", "4", "--corpus", "none",
         "--verify", "--csv", str(out_csv)],
    )
    assert r.exit_code == 0, r.output
    lines = r.stdout.splitlines()
    header = next(line for line in lines if line.startswith("instance"))
    for title in ("instance", "verdict", "parse+compile s", "realizability s", "synthesis s",
                  "nodes", "peak MiB", "CPU s", "verified"):
        assert title in header
    row = next(line for line in lines if line.startswith("arbiter(4)"))
    assert "realizable" in row and "yes" in row
    with open(out_csv) as f:
        rows = list(csv.DictReader(f))
    assert [r["instance"] for r in rows] == ["arbiter(4)"]
    assert list(rows[0]) == bench_synth.COLUMNS
    assert rows[0]["verdict"] == "realizable"
    assert int(rows[0]["nodes"]) > 0 and float(rows[0]["peak_mib"]) > 0


def test_bench_synth_rejects_unknown_family():
    r = CliRunner().invoke(cli, ["bench", "synth", "--families", "nope", "--corpus", "none"])
    assert r.exit_code == 2
    assert "unknown families" in r.output


def test_format_table_marks_missing_values():
    rows = [bench_synth.Row("a.spc", "timeout", note="over 1 s"),
            bench_synth.Row("b.spc", "realizable", 0.1, 0.2, 0.3, 1234, 60.0, 1.5, "yes")]
    text = bench_synth.format_table(rows)
    assert "1,234" in text and "over 1 s" in text
    assert text.splitlines()[2].split()[:3] == ["a.spc", "timeout", "-"]


def test_a_reachability_game_is_measured_as_rg_solves_it(tmp_path):
    spec = tmp_path / "reach.spc"
    spec.write_text("ENV: x;\nSYS: y;\nSYSINIT: !y;\nSYSGOAL: <>y;\n")
    row = bench_synth.measure("file", str(spec), verify_strategy=True)
    assert (row["verdict"], row["note"], row["nodes"], row["verified"]) == ("realizable", "rg", 4, "yes")


def test_a_spec_error_is_one_line_of_the_table(tmp_path):
    corpus = tmp_path / "corp"
    corpus.mkdir()
    (corpus / "e1.spc").write_text("ENV: x;\nSYS: y;\nSYSTRANS: [] (y & );\n")
    out_csv = tmp_path / "synth.csv"
    r = CliRunner().invoke(cli, ["bench", "synth", "--families", "", "--corpus", str(corpus),
                                 "--csv", str(out_csv)])
    assert r.exit_code == 0, r.output
    table = r.stdout.splitlines()
    header = next(k for k, line in enumerate(table) if line.startswith("instance"))
    row, = table[header + 2:header + 3]
    assert row.startswith("e1.spc") and row.endswith("e1.spc:3:19: error: expected a formula, found ')'")
    assert table[header + 3:] == [f"CSV: {out_csv} (1 rows)"]
    assert "SpecError" not in r.stdout
    with open(out_csv) as f:
        note = next(csv.DictReader(f))["note"]
    assert note.splitlines()[1:] == ["  SYSTRANS: [] (y & );", "                    ^"]


@pytest.mark.parametrize("target", ["nodir/x.csv", "isdir"])
def test_an_unwritable_csv_is_refused_before_the_run(tmp_path, target):
    (tmp_path / "isdir").mkdir()
    r = CliRunner().invoke(cli, ["bench", "synth", "--families", "arbiter", "--max-n", "4", "--corpus", "none",
                                 "--csv", str(tmp_path / target)])
    assert r.exit_code == 2, r.output
    assert f"{tmp_path / target}: error: cannot write the output" in r.output
    assert "arbiter(4)" not in r.output and "internal error" not in r.output


@pytest.mark.parametrize("name, value", [("GR1PATCH_BDD", "bogus"), ("GR1PATCH_REORDER", "bogus")])
def test_a_bad_bdd_setting_is_refused_before_the_run(monkeypatch, name, value):
    monkeypatch.setenv(name, value)
    r = CliRunner().invoke(cli, ["bench", "synth", "--families", "arbiter", "--max-n", "4", "--corpus", "none"])
    assert r.exit_code == 2, r.output
    assert r.output.startswith(f"gr1patch: error: {name}='bogus' is not")
    assert "arbiter(4)" not in r.output


def test_help_says_the_limit_is_the_whole_process(tmp_path):
    r = CliRunner().invoke(cli, ["bench", "synth", "--help"])
    assert r.exit_code == 0
    assert "start-up included" in " ".join(r.output.split())
