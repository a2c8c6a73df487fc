"""``gr1patch bench synth`` end to end on one tiny instance (no timing assertions)."""

from __future__ import annotations

import csv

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
