"""World-size scaling of the warm patch step (issue 5, Performance).

An obstacle-free R x R gridworld (built directly as a :class:`World`: the
generator's realizability check is slow for large worlds), its nominal
strategy, then, per run, a new static obstacle on a cell the strategy
visits with the 3x3 N around it, patched warm (compiled game in memory)
through :class:`PatchSession` (the index is kept), twice: with
``check=False`` (the patch alone; the result is verified outside the timed
region) and with ``check=True``, the default, which adds the incremental
verification (``verify_local`` with the session's ``Baseline`` of the
automaton, which ``prepare`` builds with the index: the one-time setup of
an online session, not part of a step).  Each run patches a fresh
session on the nominal strategy and a copy of the compiled game with
empty memos, so every run does the same work, none of it cached by an
earlier run; the runs go round-robin over the sizes and blocks (all set up
first).  The median over runs is reported per block, the median over
blocks per size, and the ratio of each size to the smallest.  Target (of
the patch alone): 256x256 within 2x of 32x32 (cost grows with N, not with
the world).
"""

from __future__ import annotations

import statistics
import time
from dataclasses import dataclass, field, replace

from gr1patch.compiler import Game
from gr1patch.compiler.cache import compile_text
from gr1patch.grammar import parse_edc
from gr1patch.grammar.ast import EdgeChanges
from gr1patch.specs.gridworld import World, edc_text, visited_cells, world_spec

from .automaton import Strategy
from .patch import PatchReport, PatchSession
from .synth import synthesize
from .verify import verify


@dataclass
class SizeResult:
    size: int
    nodes: int
    setup: float  # parse + compile + synthesize, s
    cells: list = field(default_factory=list)
    times: list = field(default_factory=list)  # warm patch step per block (median of the runs), s
    checked: list = field(default_factory=list)  # the same with check=True
    grow: list = field(default_factory=list)
    verified: bool = True

    @property
    def median(self) -> float:
        return statistics.median(self.times)

    @property
    def median_checked(self) -> float:
        return statistics.median(self.checked)


def open_world(size: int) -> World:
    """An obstacle-free size x size world: I bottom-left, goals in the two right
    corners, the obstacle's base E at (1, 1), so that its domain box (anchored
    at 0, FORMATS/gridworld) stays 3x3 and N (robot cells of the 3x3 block x
    every obstacle position of the domains) has the same size in every world."""
    n = size
    return World(n, n, frozenset(), (n - 1, 0), ((n - 1, n - 1), (0, n - 1)), (1, 1))


@dataclass
class _Setup:
    """One size, ready to time: its compiled game, nominal strategy and blocks."""

    result: SizeResult
    game: Game
    nominal: Strategy
    blocks: list[tuple[tuple[int, int], EdgeChanges]] = field(default_factory=list)


def _setup(size: int, blocks: int) -> _Setup:
    t0 = time.perf_counter()
    world = open_world(size)
    text = world_spec(world)
    spec, game = compile_text(text, f"<open {size}x{size}>")
    nominal = synthesize(game).strategy
    setup = _Setup(SizeResult(size, len(nominal.nodes), time.perf_counter() - t0), game, nominal)
    bad = {world.init, world.base, *world.goals, *world.obstacle_cells}
    # Cells the strategy visits, not next to I, a goal or the obstacle, spread out.
    cands = sorted(p for p in visited_cells(nominal)
                   if all(abs(p[0] - q[0]) + abs(p[1] - q[1]) > 1 for q in bad))
    step = max(1, len(cands) // blocks)
    setup.blocks = [(cell, parse_edc(edc_text(world, cell, 1), spec, "<block.edc>"))
                    for cell in cands[::step][:blocks]]
    return setup


def _timed_step(game: Game, nominal: Strategy, changes: EdgeChanges,
                check: bool = False) -> tuple[float, PatchReport, PatchSession]:
    # The session never changes the strategy it is given, so every run
    # starts from ``nominal`` itself; the index (the session's own copy of
    # the automaton) and the verifier's Baseline of it are built outside
    # the timed step.  A copy made here
    # would be freed inside the timed step when the first apply replaces
    # it: O(nodes) of deallocation, not patch work.  The game is a copy
    # with empty memos (same BDDs): a run must not reuse the cubes an
    # earlier run of the same block cached on it.
    session = PatchSession(replace(game, timings={}), nominal)
    session.prepare()
    t = time.perf_counter()
    report = session.apply(changes, check=check)
    return time.perf_counter() - t, report, session


def run_sizes(sizes: list[int], runs: int = 7, blocks: int = 5) -> list[SizeResult]:
    """Every size set up first, then the timed runs round-robin over all
    sizes and blocks, so that a drift of the machine's speed during the
    bench touches every size alike and the ratios stay comparable."""
    setups = [_setup(n, blocks) for n in sizes]
    times: dict[tuple[int, int, bool], list[float]] = {}
    last: dict[tuple[int, int], tuple] = {}
    for _ in range(runs):
        for k, setup in enumerate(setups):
            for b, (_, changes) in enumerate(setup.blocks):
                for check in (False, True):
                    dt, report, session = _timed_step(setup.game, setup.nominal, changes, check)
                    times.setdefault((k, b, check), []).append(dt)  # (a failed check raises)
                last[(k, b)] = (report, session)
    out = []
    for k, setup in enumerate(setups):
        res = setup.result
        for b, (cell, _) in enumerate(setup.blocks):
            report, session = last[(k, b)]
            if not report.grow_steps and report.unchanged:
                continue
            res.cells.append(cell)
            res.times.append(statistics.median(times[(k, b, False)]))
            res.checked.append(statistics.median(times[(k, b, True)]))
            res.grow.append(report.grow_steps)
            res.verified &= verify(session.game, session.strategy).ok
        out.append(res)
    return out


def format_report(results: list[SizeResult]) -> str:
    base, base_checked = results[0].median, results[0].median_checked
    lines = [
        "Warm patch step vs world size (obstacle-free gridworld, 3x3 N, PatchSession)",
        "",
        f"{'':43}{'check off':-^25}  {'check on':-^16}",
        f"{'world':>9}  {'nodes':>6}  {'setup s':>8}  {'blocks':>6}  {'grew':>4}  {'median ms':>9}  "
        f"{'max ms':>7}  {'ratio':>5}  {'median ms':>9}  {'ratio':>5}  verified",
    ]
    for r in results:
        lines.append(
            f"{r.size:>4}x{r.size:<4}  {r.nodes:>6}  {r.setup:>8.1f}  {len(r.times):>6}  "
            f"{sum(1 for g in r.grow if g):>4}  {1000 * r.median:>9.2f}  {1000 * max(r.times):>7.2f}  "
            f"{r.median / base:>5.2f}  {1000 * r.median_checked:>9.2f}  {r.median_checked / base_checked:>5.2f}  "
            f"{'yes' if r.verified else 'NO'}"
        )
    lines.append("")
    lines.append("ratio: median warm patch step / the first size's; per block the median of the runs, "
                 "then the median over the blocks; the runs go round-robin over sizes and blocks.")
    lines.append("check on: PatchSession.apply's default, the patch and its incremental verification "
                 "(verify_local, with the session's Baseline built by prepare); check off: the patch alone.")
    return "\n".join(lines) + "\n"
