"""The on-disk store of compiled games (compiler.store): hits rebuild the
same game, anything odd is a miss, and the CLI uses it."""

from __future__ import annotations

import os
import pickle
from pathlib import Path

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.compiler import store
from gr1patch.compiler.store import load_or_compile
from gr1patch.grammar.ast import InitMode
from gr1patch.solver import synthesize
from gr1patch.solver.verify import verify

SPEC = """\
ENV: e [0,2];
SYS: x y [0,4];
ENVINIT: e = 0;
ENVTRANS: [](e = 0 -> e' != 2);
ENVGOAL: []<> (e = 1);
SYSINIT: y = 0 & !x;
SYSTRANS: [](y = 0 -> y' <= 1) & [](y = 1 -> y' <= 2) & [](y = 2 -> y' >= 1 & y' <= 3)
  & [](y = 3 -> y' >= 2) & [](x' <-> e = 2);
SYSGOAL: []<> (y = 4) & []<> (y = 0 & !x);
"""


@pytest.fixture
def where(tmp_path, monkeypatch):
    d = tmp_path / "store"
    monkeypatch.setenv("GR1PATCH_CACHE_DIR", str(d))
    monkeypatch.delenv("GR1PATCH_CACHE", raising=False)
    return d


def _table(game) -> list:
    """The game's BDDs as store.save writes them (canonical for one order)."""
    table: list = []
    ids: dict = {}
    roots = [store._ref(getattr(game, f), table, ids) for f in store._ONE]
    roots += [store._ref(u, table, ids) for f in store._MANY for u in getattr(game, f)]
    return [table, roots, sorted(game.bdd.vars, key=game.bdd.level_of_var)]


@pytest.mark.parametrize("backend", ["cudd", "autoref"])
def test_a_hit_rebuilds_the_same_game(where, backend):
    spec, game, hit = load_or_compile(SPEC, "s.spc", backend=backend)
    assert not hit and len(list(where.glob("*.game"))) == 1
    spec2, game2, hit2 = load_or_compile(SPEC, "s.spc", backend=backend)
    assert hit2 and game2.bdd is not game.bdd and game2.backend == backend
    assert spec2 == spec and spec2.file == "s.spc"
    assert _table(game2) == _table(game)
    s1, s2 = synthesize(game).strategy, synthesize(game2).strategy
    assert [(n.state, n.mode, n.rgrad, n.trans) for n in s1.nodes] == [
        (n.state, n.mode, n.rgrad, n.trans) for n in s2.nodes]
    assert verify(game2, s1).ok and verify(game, s2).ok


def test_the_key_separates_text_name_init_and_backend(where):
    load_or_compile(SPEC, "s.spc")
    assert not load_or_compile(SPEC + "# edited\n", "s.spc")[2]
    assert not load_or_compile(SPEC, "other.spc")[2]
    assert not load_or_compile(SPEC, "s.spc", init=InitMode.ALL_INIT)[2]
    assert not load_or_compile(SPEC, "s.spc", backend="autoref")[2]
    assert load_or_compile(SPEC, "s.spc")[2]


def test_warnings_come_back_with_a_hit(where):
    text = "ENV: a;\nSYS: b c;\nSYSTRANS: [](a | b & c');\n"
    first = load_or_compile(text, "w.spc")[0].warnings
    spec, _, hit = load_or_compile(text, "w.spc")
    assert hit and first and [w.format() for w in spec.warnings] == [w.format() for w in first]


def test_a_corrupt_or_foreign_entry_is_a_miss(where):
    load_or_compile(SPEC, "s.spc")
    (entry,) = where.glob("*.game")
    good = entry.read_bytes()
    entry.write_bytes(good[:100])
    assert not load_or_compile(SPEC, "s.spc")[2]
    assert load_or_compile(SPEC, "s.spc")[2]  # rewritten whole on the miss
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 1  # still unpickles, perhaps: the digest says no
    entry.write_bytes(bytes(flipped))
    assert not load_or_compile(SPEC, "s.spc")[2]


def test_an_entry_that_is_not_a_regular_file_is_a_miss(where):
    """A FIFO in an entry's place would block the read forever."""
    import os

    load_or_compile(SPEC, "s.spc")
    (entry,) = where.glob("*.game")
    entry.unlink()
    os.mkfifo(entry)
    assert not load_or_compile(SPEC, "s.spc")[2]


def _planted(where, entry: Path, payload: bytes) -> None:
    # A payload with a valid header: only the unpickler stands in its way.
    entry.write_bytes(store._header(entry.stem, payload) + payload)


def test_an_entry_cannot_run_code(where):
    load_or_compile(SPEC, "s.spc")
    (entry,) = where.glob("*.game")
    mark = where / "pwned"

    class Evil:
        def __reduce__(self):
            return (os.system, ("touch " + str(mark),))

    _planted(where, entry, pickle.dumps({"format": store.FORMAT, "key": entry.stem, "spec": Evil()}))
    assert not load_or_compile(SPEC, "s.spc")[2]
    # A dotted name reaches through an allowed module's globals to eval.
    code = f"__import__('os').system('touch {mark}')".encode()
    payload = (b"\x80\x04\x8c\x14gr1patch.grammar.ast\x8c\x10__builtins__.get\x93"
               b"\x8c\x04eval\x85R\x8c" + bytes([len(code)]) + code + b"\x85R.")
    _planted(where, entry, payload)
    assert not load_or_compile(SPEC, "s.spc")[2]
    assert not mark.exists()


def test_turned_off_or_unwritable_it_just_compiles(where, monkeypatch, tmp_path):
    monkeypatch.setenv("GR1PATCH_CACHE", "off")
    assert not load_or_compile(SPEC, "s.spc")[2] and not where.exists()
    monkeypatch.delenv("GR1PATCH_CACHE")
    blocker = tmp_path / "file"
    blocker.write_text("not a directory")
    monkeypatch.setenv("GR1PATCH_CACHE_DIR", str(blocker / "store"))
    spec, game, hit = load_or_compile(SPEC, "s.spc")
    assert not hit and synthesize(game).strategy.nodes


def test_a_formula_too_deep_to_pickle_is_compiled_not_stored(where):
    text = "ENV: e;\nSYS: y;\nSYSTRANS: [](" + "!" * 5000 + "e | y');\nSYSGOAL: []<> y;\n"
    for _ in range(2):
        spec, game, hit = load_or_compile(text, "deep.spc")
        assert not hit and synthesize(game).strategy.nodes
    assert not list(where.glob("*.game")) and not list(where.glob(".tmp-*"))


def test_names_and_texts_with_lone_surrogates(where):
    # What a non-UTF-8 locale makes of odd bytes in a file name or on stdin.
    name = "s\udcff.spc"
    spec, game, hit = load_or_compile(SPEC + "# \udcfe\n", name)
    assert not hit and spec.file == name
    assert load_or_compile(SPEC + "# \udcfe\n", name)[2]


def test_least_recently_used_entries_go(where, monkeypatch):
    monkeypatch.setattr(store, "MAX_ENTRIES", 3)
    for k in range(5):
        load_or_compile(SPEC + f"# {k}\n", "s.spc")
        # Distinct, increasing mtimes whatever the file system's resolution.
        t = 1_000_000 + k
        newest = max(where.glob("*.game"), key=lambda p: p.stat().st_mtime_ns)
        os.utime(newest, (t, t))
    assert len(list(where.glob("*.game"))) == 3
    assert load_or_compile(SPEC + "# 4\n", "s.spc")[2]
    assert not load_or_compile(SPEC + "# 0\n", "s.spc")[2]


def test_patch_after_synth_reads_the_store(where, tmp_path):
    spec = tmp_path / "s.spc"
    spec.write_text(SPEC)
    runner = CliRunner()
    r = runner.invoke(cli, ["synth", str(spec), "-o", str(tmp_path / "a.json"), "-v"])
    assert r.exit_code == 0, r.output
    assert "compile" in r.stderr and "from the store" not in r.stderr
    edc = tmp_path / "c.edc"
    edc.write_text("".join(f"{e} {x} {y}\n" for e in range(3) for x in (0, 1) for y in range(5))
                   + "blocksys 1 2\n")
    outs = []
    for env in ({}, {"GR1PATCH_CACHE": "off"}):
        r = runner.invoke(cli, ["patch", str(spec), "-a", str(tmp_path / "a.json"), "-e", str(edc), "-v"], env=env)
        assert r.exit_code == 0, r.output
        assert ("compiled game read from the store" in r.stderr) == (not env)
        outs.append(r.stdout)
    assert outs[0] == outs[1]


def test_where_the_store_lives(monkeypatch, tmp_path):
    monkeypatch.delenv("GR1PATCH_CACHE", raising=False)
    monkeypatch.delenv("GR1PATCH_CACHE_DIR", raising=False)
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert store.store_dir() == tmp_path / "xdg" / "gr1patch"
    monkeypatch.setenv("GR1PATCH_CACHE_DIR", str(tmp_path / "mine"))
    assert store.store_dir() == tmp_path / "mine"
    for off in ("off", "OFF", "0", "no", "false"):
        monkeypatch.setenv("GR1PATCH_CACHE", off)
        assert store.store_dir() is None
