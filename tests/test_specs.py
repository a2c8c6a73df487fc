"""Spec generators: gridworlds (paper Section IV-A), block, arbiter and lift."""

from __future__ import annotations

from pathlib import Path

import pytest
from click.testing import CliRunner

from gr1patch.cli.main import cli
from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import Cmp, InitMode, Nary, Not, walk
from gr1patch.solver import explicit, realizable, synthesize
from gr1patch.solver.fixpoint import winning_set
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.specs import arbiter, example_path, lift
from gr1patch.specs import gridworld as gw

CORPUS = Path(__file__).resolve().parents[2] / "shared" / "corpus" / "gr1c"
PPS = CORPUS / "PitPnuSaa2006"
needs_corpus = pytest.mark.skipif(not PPS.is_dir(), reason="../shared/corpus is absent (a user's clone)")

ANY = lambda w: True  # noqa: E731  (skip the realizability check)


def small_world(seed: int, rows: int = 4, cols: int = 8, density: float = 0.3) -> gw.World:
    return gw.gridworld(rows, cols, density, seed, is_realizable=ANY)


def symbolic_realizable(text: str) -> bool:
    return realizable(compile_spec(parse_spec(text, "<gw>")), InitMode.ALL_ENV_EXIST_SYS_INIT).realizable


# --------------------------------------------------------------- generation


def test_deterministic_per_seed():
    a = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    b = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    assert a == b and gw.world_spec(a) == gw.world_spec(b)
    others = {gw.world_spec(gw.gridworld(4, 20, 0.3, s, is_realizable=ANY)) for s in range(5)}
    assert len(others) == 5


@pytest.mark.parametrize("rows,cols,density", [(4, 20, 0.1), (4, 20, 0.3), (4, 20, 0.5), (6, 20, 0.7)])
def test_world_shape(rows, cols, density):
    w = gw.gridworld(rows, cols, density, 3, is_realizable=ANY)
    assert len(w.blocked) == gw.blocked_count(rows, cols, density) == round(density * rows * cols)
    special = [w.init, *w.goals, w.base]
    assert len(set(special)) == 4
    assert all(w.is_free(p) for p in special)
    assert gw.plausible(w)


@pytest.mark.parametrize(
    "rows,cols,density", [(4, 20, 1.0), (4, 20, -0.1), (1, 3, 0.0), (2, 2, 0.3), (0, 5, 0.0)]
)
def test_bad_parameters(rows, cols, density):
    with pytest.raises(ValueError):
        gw.gridworld(rows, cols, density, 0, is_realizable=ANY)


def test_rejected_worlds_are_redrawn():
    seen = []

    def picky(w):
        seen.append(w)
        return len(seen) >= 3

    w = gw.gridworld(4, 8, 0.3, 1, is_realizable=picky)
    assert w == seen[-1] and len(seen) == 3
    with pytest.raises(RuntimeError):
        gw.gridworld(4, 8, 0.3, 1, is_realizable=lambda w: False, max_tries=5)


# ------------------------------------------------ the text and its comment


def _cells(e, names: tuple[str, str], primed: bool) -> list[tuple[int, int]]:
    """(r, c) for each conjunction ``names[0] = r & names[1] = c`` inside ``e``."""
    out = []
    for node in walk(e):
        if isinstance(node, Nary) and node.op == "&":
            leaves = [a for a in node.args if isinstance(a, Cmp)]
            d = {(a.name, a.primed): a.value for a in leaves if a.op == "="}
            if len(leaves) == 2 and (names[0], primed) in d and (names[1], primed) in d:
                out.append((d[(names[0], primed)], d[(names[1], primed)]))
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_comment_matches_formulas(seed):
    w = gw.gridworld(4, 20, 0.3, seed, is_realizable=ANY)
    text = gw.world_spec(w)
    spec = parse_spec(text, "gw.spc")
    assert not spec.warnings
    assert [v.name for v in spec.env_vars] == ["X_0_r", "X_0_c"]
    assert [v.name for v in spec.sys_vars] == ["Y_r", "Y_c"]
    assert spec.sys_vars[0].domain == (0, 3) and spec.sys_vars[1].domain == (0, 19)
    # The picture read back is the world.
    drawn = gw.parse_world(text, "gw.spc")
    assert drawn == w
    # Blocked cells: the conjuncts []!(Y' at p) with nothing else.
    blocked, collide = set(), set()
    for e in spec.sys_trans:
        if isinstance(e, Not):
            ys = _cells(e, gw.ROBOT_VARS, True)
            xs = _cells(e, gw.OBSTACLE_VARS, True)
            if xs:
                assert ys == xs
                collide.update(xs)
            else:
                blocked.update(ys)
    assert blocked == drawn.blocked
    assert collide == set(drawn.obstacle_cells)
    assert _cells(spec.sys_init, gw.ROBOT_VARS, False) == [drawn.init]
    assert [_cells(g, gw.ROBOT_VARS, False)[0] for g in spec.sys_goals] == list(drawn.goals)
    assert _cells(spec.env_init, gw.OBSTACLE_VARS, False) == [drawn.base]
    assert [_cells(g, gw.OBSTACLE_VARS, False)[0] for g in spec.env_goals] == [drawn.base]


def test_moves_semantically():
    """Robot and obstacle moves allowed by the formulas are exactly the grid's."""
    w = gw.gridworld(4, 10, 0.3, 5, is_realizable=ANY)
    spec = parse_spec(gw.world_spec(w), "gw.spc")
    domains = {v.name: tuple(v.values()) for v in spec.variables}
    sys_t = explicit.compile_formula(Nary("&", spec.sys_trans), domains)
    env_t = explicit.compile_formula(Nary("&", spec.env_trans), domains)
    e = w.base
    ob = set(w.obstacle_cells)
    for p in w.cells():
        if p in w.blocked:
            continue
        # obstacle stays at E: the robot may not enter E
        at = {("Y_r", False): p[0], ("Y_c", False): p[1], ("X_0_r", False): e[0],
              ("X_0_c", False): e[1], ("X_0_r", True): e[0], ("X_0_c", True): e[1]}
        part = explicit.peval(sys_t, at)
        for q in w.cells():
            ok = explicit.evaluate(part, {("Y_r", True): q[0], ("Y_c", True): q[1]})
            want = q in [p] + w.neighbours(p) and q != e
            assert ok == want, (p, q)
    rmax, cmax = w.obstacle_domain
    box = [(r, c) for r in range(rmax + 1) for c in range(cmax + 1)]
    for x in box:
        part = explicit.peval(env_t, {("X_0_r", False): x[0], ("X_0_c", False): x[1]})
        for y in box:
            ok = explicit.evaluate(part, {("X_0_r", True): y[0], ("X_0_c", True): y[1]})
            want = (y in w.obstacle_moves(x)) if x in ob else (y in ob)
            assert ok == want, (x, y)
            if x in ob and y in ob:
                assert want == (x == y or e in (x, y))


def test_parse_world_errors():
    w = small_world(0)
    text = gw.world_spec(w)
    with pytest.raises(gw.SpecError):
        gw.parse_world("ENV: x;\n", "plain.spc")
    bad = text.replace("|I|", "|Q|", 1)
    if bad != text:
        with pytest.raises(gw.SpecError):
            gw.parse_world(bad, "bad.spc")
    # Without the metadata line the picture alone suffices (goals row-major).
    no_meta = "\n".join(ln for ln in text.splitlines() if not ln.startswith(gw.META_TAG))
    w2 = gw.parse_world(no_meta)
    assert (w2.blocked, w2.init, w2.base, set(w2.goals)) == (w.blocked, w.init, w.base, set(w.goals))


# ---------------------------------------------------------------- block


def fake_strategy(world: gw.World, cells) -> Strategy:
    rmax, cmax = world.obstacle_domain
    env = [("X_0_r", (0, rmax)), ("X_0_c", (0, cmax))]
    sys = [("Y_r", (0, world.rows - 1)), ("Y_c", (0, world.cols - 1))]
    nodes = [Node((*world.base, *p), 0, 1, i == 0, [(i + 1) % len(cells)]) for i, p in enumerate(cells)]
    return Strategy(env, sys, nodes)


def _some_path(world: gw.World) -> list:
    """A path of free cells from I to G1 (BFS), as a stand-in strategy."""
    prev = {world.init: None}
    queue = [world.init]
    while queue:
        p = queue.pop(0)
        for q in world.neighbours(p):
            if q not in prev:
                prev[q] = p
                queue.append(q)
    path, p = [], world.goals[0]
    while p is not None:
        path.append(p)
        p = prev[p]
    return path[::-1]


@pytest.mark.parametrize("seed", [0, 1, 2, 3])
def test_block_picks_visited_cell_and_edc_parses(seed):
    w = gw.gridworld(4, 20, 0.3, seed, is_realizable=ANY)
    text = gw.world_spec(w)
    spec = parse_spec(text, "gw.spc")
    path = _some_path(w)
    strat = fake_strategy(w, path)
    allowed = set(gw.block_candidates(w, strat))
    if not allowed:
        pytest.skip("path has no interior cell")
    for s in range(5):
        edc, changed, cell = gw.block(w, strat, s, spec_text=text)
        assert cell in allowed and cell in path
        assert cell not in (w.init, w.base, *w.goals)
        # deterministic
        assert gw.block(w, strat, s, spec_text=text).cell == cell
        changes = parse_edc(edc, spec, "b.edc")
        (cmd,) = changes.changes
        assert cmd.command == "blocksys" and cmd.target == cell
        # N: free cells of the 3x3 block times every obstacle position of the domains
        rmax, cmax = w.obstacle_domain
        robot = {(s_[2], s_[3]) for s_ in changes.neighbourhood}
        want = {(r, c) for r in range(cell[0] - 1, cell[0] + 2) for c in range(cell[1] - 1, cell[1] + 2)
                if w.is_free((r, c))}
        assert robot == want
        assert len(changes.neighbourhood) == len(want) * (rmax + 1) * (cmax + 1)
        # the changed spec = the original + one SYSTRANS conjunct
        new = parse_spec(changed, "changed.spc")
        assert new.sys_trans[:-1] == spec.sys_trans
        assert _cells(new.sys_trans[-1], gw.ROBOT_VARS, True) == [cell]
        assert isinstance(new.sys_trans[-1], Not)
        assert (new.env_trans, new.env_goals, new.sys_goals, new.sys_init) == (
            spec.env_trans, spec.env_goals, spec.sys_goals, spec.sys_init)
        # the picture shows it and generating from the world gives the same text
        w2 = gw.parse_world(changed)
        assert w2.robot_blocked == (cell,)
        assert gw.world_spec(w2) == changed


def test_block_radius_and_no_candidates():
    w = gw.gridworld(4, 20, 0.1, 4, is_realizable=ANY)
    strat = fake_strategy(w, [w.init, w.goals[0], w.goals[1]])
    with pytest.raises(gw.InputError):
        gw.block(w, strat, 0)
    path = _some_path(w)
    strat = fake_strategy(w, path)
    if not gw.block_candidates(w, strat):
        pytest.skip("no interior cell")
    edc, _, cell = gw.block(w, strat, 0, radius=2)
    spec = parse_spec(gw.world_spec(w), "gw.spc")
    robot = {(s[2], s[3]) for s in parse_edc(edc, spec).neighbourhood}
    assert max(abs(r - cell[0]) for r, _ in robot) <= 2
    assert len(robot) > 9


def test_block_twice():
    for seed in range(50):
        w = gw.gridworld(4, 20, 0.1, seed, is_realizable=ANY)
        strat = fake_strategy(w, _some_path(w))
        if len(gw.block_candidates(w, strat)) >= 2:
            break
    _, changed, c1 = gw.block(w, strat, 0)
    w1 = gw.parse_world(changed)
    assert c1 not in gw.block_candidates(w1, strat)
    _, changed2, c2 = gw.block(w1, strat, 0, spec_text=changed)
    assert c2 != c1
    assert gw.parse_world(changed2).robot_blocked == (c1, c2)
    assert gw.world_spec(gw.parse_world(changed2)) == changed2


def test_block_keep_realizable():
    w = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    strat = fake_strategy(w, _some_path(w))
    with pytest.raises(gw.InputError, match="unrealizable"):
        gw.block(w, strat, 0, is_realizable=lambda w: False)
    # Cells that cut I or a goal off are skipped by the graph pre-filter.
    for s in range(10):
        b = gw.block(w, strat, s, is_realizable=ANY)
        assert gw.plausible(b.world)


def test_block_with_synthesized_strategy():
    w = gw.gridworld(4, 20, 0.3, 11)
    text = gw.world_spec(w)
    strat = synthesize(compile_spec(parse_spec(text, "gw.spc"))).strategy
    visited = gw.visited_cells(strat)
    for s in range(3):
        b = gw.block(w, strat, s, spec_text=text, is_realizable=gw.solver_realizable)
        assert b.cell in visited
        assert symbolic_realizable(b.changed_spec_text)


# -------------------------------------------------------------- realizability


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_small_worlds_realizable_explicitly(seed):
    """Independent oracle (explicit solver) on small generated worlds."""
    for rows, cols, d in [(4, 8, 0.3), (3, 6, 0.5)]:
        w = gw.gridworld(rows, cols, d, seed)  # default checker, if any
        assert explicit.realizable(parse_spec(gw.world_spec(w), "gw.spc"))


@pytest.mark.parametrize("seed", [0, 1])
def test_paper_worlds_realizable(seed):
    for rows, d in [(4, 0.1), (4, 0.3), (4, 0.5), (6, 0.7)]:
        w = gw.gridworld(rows, 20, d, seed)
        assert symbolic_realizable(gw.world_spec(w))


# ------------------------------------------------------------ arbiter, lift


def _strip_header(text: str) -> str:
    lines = text.splitlines(keepends=True)
    while lines and lines[0].startswith("#"):
        lines.pop(0)
    return "".join(lines)


@needs_corpus
@pytest.mark.parametrize("fn,n,name", [(arbiter, 2, "arbiter2.spc"), (lift, 3, "liftcon3.spc")])
def test_families_match_corpus(fn, n, name):
    want_text = (PPS / name).read_text()
    got_text = fn(n)
    assert _strip_header(got_text) == want_text
    want = parse_spec(want_text, name)
    got = parse_spec(got_text, "generated")
    assert got == want
    assert explicit.winning_states(got) == explicit.winning_states(want)


@needs_corpus
@pytest.mark.parametrize("fn,n,name", [(arbiter, 2, "arbiter2.spc"), (lift, 3, "liftcon3.spc")])
def test_families_same_winning_set_symbolically(fn, n, name):
    sets = []
    for text in (fn(n), (PPS / name).read_text()):
        game = compile_spec(parse_spec(text, name))
        sets.append(set(game.states(winning_set(game).z)))
    assert sets[0] == sets[1] and sets[0]


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_arbiter_n(n):
    spec = parse_spec(arbiter(n), "arbiter")
    assert [v.name for v in spec.env_vars] == [f"r{i}" for i in range(1, n + 1)]
    assert [v.name for v in spec.sys_vars] == [f"g{i}" for i in range(1, n + 1)]
    assert len(spec.sys_trans) == n * (n - 1) // 2 + n
    assert len(spec.env_goals) == len(spec.sys_goals) == n
    if n <= 3:
        assert explicit.realizable(spec)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_lift_n(n):
    spec = parse_spec(lift(n), "lift")
    assert [v.name for v in spec.env_vars] == [f"b{i}" for i in range(1, n + 1)]
    assert len(spec.sys_trans) == 2 + n
    assert len(spec.sys_goals) == n + 1 and not spec.env_goals
    assert explicit.realizable(spec)


def test_family_bad_n():
    with pytest.raises(ValueError):
        arbiter(0)
    with pytest.raises(ValueError):
        lift(1)


# ------------------------------------------------------------------- examples


def test_bundled_example():
    spc = example_path("gridworld.spc")
    text = spc.read_text()
    w = gw.parse_world(text, "gridworld.spc")
    assert (w.rows, w.cols, w.density) == (4, 20, 0.3)
    assert gw.world_spec(w) == text
    spec = parse_spec(text, "gridworld.spc")
    edc = example_path("gridworld-block.edc").read_text()
    changes = parse_edc(edc, spec, "gridworld-block.edc")
    (cmd,) = changes.changes
    changed_text = example_path("gridworld-blocked.spc").read_text()
    changed = parse_spec(changed_text, "blocked")
    assert _cells(changed.sys_trans[-1], gw.ROBOT_VARS, True) == [cmd.target]
    assert gw.parse_world(changed_text).robot_blocked == (cmd.target,)
    assert gw.edc_text(w, cmd.target, 1, 7) == edc
    assert symbolic_realizable(text) and symbolic_realizable(changed_text)


# ------------------------------------------------------------------------ CLI


def test_cli_gridworld_new(tmp_path):
    runner = CliRunner()
    r = runner.invoke(cli, ["gridworld", "new", "--seed", "7", "--no-check", "-o", str(tmp_path / "d")])
    assert r.exit_code == 0, r.output
    text = (tmp_path / "d" / "gridworld.spc").read_text()
    assert text == gw.world_spec(gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY))
    r = runner.invoke(cli, ["gridworld", "new", "--rows", "3", "--cols", "5", "--density", "0",
                               "--no-check", "-o", str(tmp_path / "w.spc")])
    assert r.exit_code == 0 and (tmp_path / "w.spc").exists()
    r = runner.invoke(cli, ["gridworld", "new", "--no-check"])
    assert r.exit_code == 0 and r.output.startswith("## Gridworld 4x20")


@pytest.mark.parametrize(
    "args",
    [["--density", "1"], ["--density", "-0.5"], ["--rows", "1", "--cols", "3"], ["--rows", "0"]],
)
def test_cli_gridworld_bad_options(args):
    r = CliRunner().invoke(cli, ["gridworld", "new", "--no-check", *args])
    assert r.exit_code == 2
    assert "Error" in r.output


def test_cli_block(tmp_path):
    from gr1patch.solver.formats import write_json

    w = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    spc = tmp_path / "gw.spc"
    spc.write_text(gw.world_spec(w))
    strat = fake_strategy(w, _some_path(w))
    (tmp_path / "s.json").write_text(write_json(strat))
    r = CliRunner().invoke(cli, ["gridworld", "block", str(spc), str(tmp_path / "s.json"),
                                    "--seed", "3", "-o", str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    edc_text, changed, cell = gw.block(w, strat, 3, spec_text=spc.read_text())
    assert f"blocked cell {cell[0]} {cell[1]}" in r.output
    assert (tmp_path / "out" / "gw-block.edc").read_text() == edc_text
    assert (tmp_path / "out" / "gw-blocked.spc").read_text() == changed
    # not a gridworld spec: exit 2 with a message
    other = tmp_path / "a.spc"
    other.write_text(arbiter(2))
    r = CliRunner().invoke(cli, ["gridworld", "block", str(other), str(tmp_path / "s.json")])
    assert r.exit_code == 2


def test_cli_block_writes_both_files_or_neither(tmp_path):
    from gr1patch.solver.formats import write_json

    w = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    spc = tmp_path / "gw.spc"
    spc.write_text(gw.world_spec(w))
    (tmp_path / "s.json").write_text(write_json(fake_strategy(w, _some_path(w))))
    out = tmp_path / "out"
    (out / "gw-blocked.spc").mkdir(parents=True)  # the changed spec's name is taken
    r = CliRunner().invoke(cli, ["gridworld", "block", str(spc), str(tmp_path / "s.json"), "-o", str(out)])
    assert r.exit_code == 2, r.output
    assert f"{out / 'gw-blocked.spc'}: error: cannot write the output: it is a directory" in r.output
    assert [p.name for p in out.iterdir()] == ["gw-blocked.spc"]


def test_cli_block_names_the_strategy_file(tmp_path):
    """A strategy with no cell to block: the message names its file."""
    from gr1patch.solver.formats import write_json

    w = gw.gridworld(4, 20, 0.3, 7, is_realizable=ANY)
    spc = tmp_path / "gw.spc"
    spc.write_text(gw.world_spec(w))
    stuck = fake_strategy(w, [w.init])
    (tmp_path / "stuck.json").write_text(write_json(stuck))
    r = CliRunner().invoke(cli, ["gridworld", "block", str(spc), str(tmp_path / "stuck.json"), "-o",
                                 str(tmp_path / "out")])
    assert r.exit_code == 2, r.output
    assert f"{tmp_path / 'stuck.json'}: error: the strategy visits no cell that can be blocked" in r.output


def test_cli_family(tmp_path):
    runner = CliRunner()
    r = runner.invoke(cli, ["family", "arbiter", "3", "-o", str(tmp_path / "a.spc")])
    assert r.exit_code == 0 and (tmp_path / "a.spc").read_text() == arbiter(3)
    r = runner.invoke(cli, ["family", "lift", "4"])
    assert r.exit_code == 0 and r.output == lift(4)
    r = runner.invoke(cli, ["family", "lift", "1"])
    assert r.exit_code == 2
