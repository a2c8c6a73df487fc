"""Cross-check with gr1py, an independent explicit-state GR(1) solver by
gr1c's author that reads gr1c's .spc files: on random small specs the
realizability verdicts must agree, and gr1py's strategies must pass our
``verify`` (without the annotation: gr1py writes none).

Two known differences are kept out, both on gr1py's side:

- a state where the environment has no legal move is won by the system in
  gr1c (FORMATS.md, "The game"), by the environment in gr1py: specs with
  such a state are not compared;
- like gr1c, gr1py drops an initial node whose mode is advanced onto an
  existing node, so its strategies may miss initial states: ``initial`` is
  the one violation allowed in them.

The formulas are fully parenthesised: gr1py's parser puts ``&`` above ``|``,
gr1c puts them on one level.
"""

from __future__ import annotations

import contextlib
import io
import random

import pytest

gr1py_cli = pytest.importorskip("gr1py.cli")
gr1py_solve = pytest.importorskip("gr1py.solve")
gr1py_output = pytest.importorskip("gr1py.output")

from gen import random_spec  # noqa: E402
from gr1patch.compiler import compile_spec  # noqa: E402
from gr1patch.grammar import parse_spec  # noqa: E402
from gr1patch.solver.formats import read_strategy  # noqa: E402
from gr1patch.solver.realizability import realizable  # noqa: E402
from gr1patch.solver.verify import verify  # noqa: E402

def _env_can_stall(game) -> bool:
    bdd = game.bdd
    return (game.care & ~bdd.exist(game.xp_bits, game.env_trans & game.care_next)) != bdd.false


def test_verdicts_and_strategies_agree_with_gr1py():
    rng = random.Random(20261213)
    compared = realizable_ones = 0
    for _ in range(250):
        text = random_spec(rng)
        spec = parse_spec(text, "random.spc")
        game = compile_spec(spec)
        if _env_can_stall(game):
            continue
        with contextlib.redirect_stdout(io.StringIO()):  # gr1py's parser prints
            tsys, exprtab = gr1py_cli.loads(text)
            theirs = gr1py_solve.check_realizable(tsys, exprtab)
        ours = realizable(game).realizable
        assert ours == theirs, f"gr1patch says {ours}, gr1py {theirs}:\n{text}"
        compared += 1
        if ours:
            realizable_ones += 1
            automaton = gr1py_solve.synthesize(tsys, exprtab)
            strategy = read_strategy(gr1py_output.dumps_json(tsys.symtab, automaton), "gr1py.json", spec)
            v = verify(game, strategy, annotation=False)
            assert v.kinds() <= {"initial"}, f"{text}\n{v.report(strategy)}"
    # The comparison must not be empty by accident.
    assert compared >= 40 and realizable_ones >= 10, (compared, realizable_ones)
