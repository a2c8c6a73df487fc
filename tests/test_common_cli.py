"""``cli.common.Progress``: the status line of long work, and the solver hooks it reads."""

from __future__ import annotations

import gc
import io

import pytest

from gr1patch.cli.common import Progress
from gr1patch.cli.main import main
from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc_file, parse_spec, parse_spec_file
from gr1patch.solver import Stats, synthesize
from gr1patch.solver.formats import write_json
from gr1patch.solver.patch import PatchSession, patch
from gr1patch.solver.reachability import synthesize_reach
from gr1patch.specs import example_path
from gr1patch.solver.verify import verify


class Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


class Clock:
    def __init__(self):
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_quiet_for_a_second_then_at_most_four_times_a_second_then_cleared():
    out, clock = Terminal(), Clock()
    calls = []

    def message():
        calls.append(clock.now)
        return f"step at {clock.now}"

    with Progress(out, clock) as p:
        for t in (0.2, 0.9, 1.1, 1.2, 1.34, 1.36, 5.0):
            clock.now = t
            p(message)
    assert calls == [1.1, 1.36, 5.0]  # messages are made only when shown
    text = out.getvalue()
    assert text.count("\r") == 4 and text.endswith("\r\033[K")
    assert "gr1patch: step at 5.0 (5 s)\033[K" in text


def test_nothing_but_on_a_terminal():
    out, clock = io.StringIO(), Clock()
    with Progress(out, clock) as p:
        clock.now = 10.0
        p(lambda: "never")
    assert out.getvalue() == ""


def test_a_quick_command_leaves_no_trace():
    out = Terminal()
    with Progress(out, Clock()) as p:
        p(lambda: "too early")
    assert out.getvalue() == ""


def test_solver_and_verify_report_to_the_hook_without_changing_the_result():
    game = compile_spec(parse_spec_file(example_path("gridworld.spc")))
    seen: list[str] = []
    hook = lambda message: seen.append(message())  # noqa: E731
    with_hook = synthesize(game, stats=Stats(progress=hook)).strategy
    assert any(m.startswith("winning set: Z iterations") for m in seen)
    assert any(m.startswith("automaton: ") for m in seen) == (len(with_hook.nodes) > 64)
    date = "2026-01-01 00:00:00"
    assert write_json(with_hook, date=date) == write_json(synthesize(game).strategy, date=date)
    seen.clear()
    assert verify(game, with_hook, progress=hook).ok
    assert any(m.startswith("verify: moves of node ") for m in seen)
    assert any(m.startswith("verify: cycles avoiding sys goal ") for m in seen)


def test_reachability_synthesis_reports_too():
    text = example_path("gridworld.spc").read_text()
    first_goal = text[text.index("SYSGOAL:"):].split("\n&")[0].replace("[]<>", "<>") + ";\n"
    text = text[:text.index("SYSGOAL:")] + first_goal  # reach the first goal once
    game = compile_spec(parse_spec(text, "reach.spc"))
    seen: list[str] = []
    s = synthesize_reach(game, stats=Stats(progress=lambda m: seen.append(m()))).strategy
    assert seen and verify(game, s, reach=True).ok


def test_patch_reports_its_phases_to_the_hook():
    spec = parse_spec_file(example_path("gridworld.spc"))
    game = compile_spec(spec)
    nominal = synthesize(game).strategy
    changes = parse_edc_file(example_path("gridworld-block.edc"), spec)
    seen: list[str] = []
    hook = lambda message: seen.append(message())  # noqa: E731
    result, changed, _ = patch(game, nominal, changes, progress=hook)
    assert seen[0].startswith("patch: indexing the strategy")
    assert any(m.startswith("patch: local problems on N of ") for m in seen)
    assert any(m == "patch: merging the local strategies" for m in seen)
    assert verify(changed, result).ok
    seen.clear()
    session = PatchSession(game, nominal)
    session.apply(changes, progress=hook)
    assert any(m.startswith("patch: local problems") for m in seen)


def test_the_command_collects_cyclic_garbage_less_often(monkeypatch):
    before = gc.get_threshold()
    monkeypatch.setattr("sys.argv", ["gr1patch", "--version"])
    try:
        try:
            main()
        except SystemExit:
            pass
        assert gc.get_threshold() == (200_000, 30, 30)
    finally:
        gc.set_threshold(*before)


def _main_exit(monkeypatch, argv: list[str]) -> int:
    before = gc.get_threshold()
    monkeypatch.setattr("sys.argv", ["gr1patch", *argv])
    try:
        main()
    except SystemExit as e:
        return e.code
    finally:
        gc.set_threshold(*before)
    return 0


def test_an_internal_error_is_a_message_not_a_traceback(monkeypatch, capsys, tmp_path):
    import gr1patch.cli.check as check_cli

    def broken(*args, **kwargs):
        raise KeyError("a bug")

    monkeypatch.setattr(check_cli, "parse_spec", broken)
    spec = tmp_path / "s.spc"
    spec.write_text("SYS: x;\n")
    monkeypatch.delenv("GR1PATCH_TRACEBACK", raising=False)
    assert _main_exit(monkeypatch, ["check", str(spec)]) == 1
    err = capsys.readouterr().err
    assert "gr1patch: internal error: KeyError: 'a bug'" in err and "Traceback" not in err
    monkeypatch.setenv("GR1PATCH_TRACEBACK", "1")
    with pytest.raises(KeyError):
        _main_exit(monkeypatch, ["check", str(spec)])


def _commands(group, prefix=()):
    for name, command in group.commands.items():
        if hasattr(command, "commands"):
            yield from _commands(command, (*prefix, name))
        else:
            yield " ".join((*prefix, name)), command


def test_the_readme_names_the_commands_that_take_bdd_and_reorder():
    import re
    from pathlib import Path

    from gr1patch.cli.main import cli

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text(encoding="utf-8")
    bullet = " ".join(readme.split("- **BDDs**: ", 1)[1].split("\n- ", 1)[0].split())
    named = set(re.findall(r"`--bdd cudd\|autoref` on (.*?);", bullet)[0].replace(" and ", ", ").split(", "))
    for option in ("--bdd", "--reorder"):
        taking = {f"`{name}`" for name, command in _commands(cli)
                  if any(option in p.opts for p in command.params)}
        assert taking == named, option
    assert "on every command;" not in bullet and "`--reorder auto|on|off` is on the same five commands" in bullet
