"""Patching (solver/patch.py) through the API: corpus examples, random
paper-style gridworlds (initial cell or goal inside N, N that must grow), a
chain of successive blocks through PatchSession, env-edge changes, and
failures (unrealizable changed game, --max-grow)."""

from __future__ import annotations

import gc
import re
from pathlib import Path

import pytest

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import InitMode
from gr1patch.solver.changes import apply_changes, neighbourhood_bdd
from gr1patch.solver.formats import read_strategy, write_json
from gr1patch.solver.patch import PatchError, PatchSession, patch
from gr1patch.solver.realizability import realizable
from gr1patch.solver.synth import synthesize
from gr1patch.solver.verify import _nodes_in, verify
from gr1patch.specs import example_path, families
from gr1patch.specs import gridworld as gw
from test_explicit import PARTWIN  # gr1c's trivial_partwin.spc

EXAMPLES = Path(__file__).resolve().parents[1] / "specs" / "examples"
CORPUS = Path(__file__).resolve().parents[1].parent / "shared" / "corpus" / "gr1c" / "patching"
CORPUS_PAIRS = sorted(p.with_suffix("") for p in CORPUS.glob("*.edc")) if CORPUS.is_dir() else []


def load(text: str, name: str = "<test>"):
    spec = parse_spec(text, name)
    return spec, compile_spec(spec)


def check_patched(changed, result, changes, sys_offset: int):
    """The result verifies against phi' (annotation included) and never
    enters a state forbidden by a blocksys command of ``changes``."""
    v = verify(changed, result)
    assert v.ok, v.report(result)
    for c in changes.changes:
        if c.command == "blocksys":
            bad = [n for n in result.nodes if n.state[sys_offset:] == c.target]
            assert not bad, f"patched strategy enters the blocked SYS state {c.target}"


# ---------------------------------------------------------------- corpus


def corpus_cases():
    cases = [pytest.param(EXAMPLES / "gridworld.spc", EXAMPLES / "gridworld-block.edc", id="bundled-gridworld")]
    for stem in CORPUS_PAIRS:
        cases.append(pytest.param(stem.with_suffix(".spc"), stem.with_suffix(".edc"), id=stem.name))
    return cases


def test_corpus_is_there():
    if not CORPUS_PAIRS:
        pytest.skip(f"gr1c corpus not found at {CORPUS}")
    assert len(CORPUS_PAIRS) >= 2


@pytest.mark.parametrize("spec_path, edc_path", corpus_cases())
def test_corpus_example_patches(spec_path, edc_path):
    spec, game = load(spec_path.read_text(), str(spec_path))
    strategy = synthesize(game).strategy
    changes = parse_edc(edc_path.read_text(), spec, str(edc_path))
    assert any(c.command == "blocksys" for c in changes.changes)
    result, changed, report = patch(game, strategy, changes)
    assert not report.unchanged
    check_patched(changed, result, changes, len(game.env_vars))
    # The blocked cell was visited before (otherwise nothing is tested).
    blocked = {c.target for c in changes.changes if c.command == "blocksys"}
    assert any(n.state[len(game.env_vars):] in blocked for n in strategy.nodes)


def test_bundled_example_needs_growth_and_max_grow_zero_fails():
    spec_path, edc_path = EXAMPLES / "gridworld.spc", EXAMPLES / "gridworld-block.edc"
    spec, game = load(spec_path.read_text(), str(spec_path))
    strategy = synthesize(game).strategy
    changes = parse_edc(edc_path.read_text(), spec, str(edc_path))
    _, _, report = patch(game, strategy, changes)
    assert report.grow_steps > 0
    assert report.n_states_final > report.n_states_initial
    with pytest.raises(PatchError, match=r"goal mode \d+.*max-grow 0"):
        patch(game, strategy, changes, max_grow=0)
    # Enough growth steps succeed.
    patch(game, strategy, changes, max_grow=report.grow_steps)
    # The report's phases, indexing the strategy included, add up to its total.
    t = report.timings
    assert list(t)[:5] == ["index", "setup", "affected", "local", "merge"]
    assert sum(t[k] for k in ("index", "setup", "affected", "local", "merge")) <= t["total"]
    session = PatchSession(game, strategy)
    assert "index" not in session.apply(changes).timings  # prepared once, before the step


# ------------------------------------------------- random paper-style gridworlds

# (rows, density, seed): worlds whose strategy visits a cell that can be
# blocked keeping the spec realizable.  The set covers the initial cell in
# N, a goal in N, and N that must grow (asserted below, not assumed).
TRIALS = [
    (4, 0.1, 0), (4, 0.1, 1), (4, 0.1, 2), (4, 0.3, 0), (4, 0.3, 1), (4, 0.3, 3),
    (4, 0.5, 1), (4, 0.7, 8), (6, 0.1, 0), (6, 0.1, 2), (6, 0.3, 2), (6, 0.3, 3),
    (6, 0.5, 0), (6, 0.5, 1), (6, 0.5, 2), (6, 0.7, 0),
]  # fmt: skip

_results: dict[tuple, dict] = {}


def run_trial(rows, density, seed) -> dict:
    key = (rows, density, seed)
    if key in _results:
        return _results[key]
    world = gw.gridworld(rows, 20, density, seed)
    text = gw.world_spec(world)
    spec, game = load(text)
    strategy = synthesize(game).strategy
    b = gw.block(world, strategy, seed, spec_text=text, is_realizable=gw.solver_realizable)
    changes = parse_edc(b.edc_text, spec, "<block>")
    cells_in_n = {(s[2], s[3]) for s in changes.neighbourhood}
    result, changed, report = patch(game, strategy, changes)
    v = verify(changed, result)
    # The changed spec text compiles to the same game: verify against it too.
    _, game2 = load(b.changed_spec_text)
    v2 = verify(game2, read_strategy(write_json(result), "<patched>", parse_spec(b.changed_spec_text, "<c>")))
    out = dict(
        cell=b.cell,
        init_in_n=world.init in cells_in_n,
        goal_in_n=any(g in cells_in_n for g in world.goals),
        grow=report.grow_steps,
        ok=v.ok,
        ok_text=v2.ok,
        report=v.report(result),
        visits=[n.state for n in result.nodes if (n.state[2], n.state[3]) == b.cell],
        visited_before=any((n.state[2], n.state[3]) == b.cell for n in strategy.nodes),
    )
    _results[key] = out
    return out


@pytest.mark.parametrize("rows, density, seed", TRIALS)
def test_gridworld_block_patch(rows, density, seed):
    r = run_trial(rows, density, seed)
    assert r["visited_before"]
    assert r["ok"], r["report"]
    assert r["ok_text"]
    assert not r["visits"], f"patched strategy enters the blocked cell {r['cell']}"


def test_gridworld_trials_cover_the_hard_cases():
    results = [run_trial(*t) for t in TRIALS]
    assert any(r["init_in_n"] for r in results), "no trial has the initial cell in N"
    assert any(r["goal_in_n"] for r in results), "no trial has a goal cell in N"
    assert any(r["init_in_n"] and r["goal_in_n"] for r in results)
    assert any(r["grow"] > 0 for r in results), "no trial needs N to grow"
    assert any(r["grow"] > 0 and r["goal_in_n"] for r in results)


# ------------------------------------------------------------ chain of blocks

CHAIN = (6, 0.1, 0)  # a world with room for 20 successive blocks (25 found)
CHAIN_LENGTH = 20


def test_chain_of_blocks_through_session():
    rows, density, seed = CHAIN
    world = gw.gridworld(rows, 20, density, seed)
    text = gw.world_spec(world)
    spec, game = load(text)
    session = PatchSession(game, synthesize(game).strategy)
    grown = 0
    for k in range(CHAIN_LENGTH):
        b = gw.block(world, session.strategy, 100 + k, spec_text=text, is_realizable=gw.solver_realizable)
        changes = parse_edc(b.edc_text, spec, f"<block {k}>")
        before = session.game
        report = session.apply(changes)
        grown += report.grow_steps > 0
        if report.grow_steps and report.check.startswith("incremental"):
            # The check re-checks the nodes in the .edc's N, not in the grown one.
            given = int(re.search(r"\((\d+) in the N given\)", report.check).group(1))
            region = neighbourhood_bdd(before, changes) & before.care
            assert given == len(_nodes_in(session.game, region, session.strategy)), report.check
        v = verify(session.game, session.strategy)
        assert v.ok, f"block {k} at {b.cell}:\n" + v.report(session.strategy)
        blocked = set(b.world.robot_blocked)
        assert not [n for n in session.strategy.nodes if (n.state[2], n.state[3]) in blocked]
        # The session's game is the changed spec's game.
        world, text = b.world, b.changed_spec_text
    assert len(session.reports) == CHAIN_LENGTH
    assert grown > 0
    _, final = load(text)
    assert verify(final, session.strategy).ok


def test_session_reports_do_not_keep_the_steps_local_games():
    """Every step's report stays in ``session.reports``; it used to hold
    that step's whole local game (for a count read on demand), so a long
    online chain grew by one local game a step: here the live BDD nodes
    with the reports kept were about twice those with them dropped."""
    rows, density, seed = CHAIN
    world = gw.gridworld(rows, 20, density, seed)
    text = gw.world_spec(world)
    spec, game = load(text)
    session = PatchSession(game, synthesize(game).strategy)
    for k in range(12):
        b = gw.block(world, session.strategy, 300 + k, spec_text=text, is_realizable=gw.solver_realizable)
        session.apply(parse_edc(b.edc_text, spec, f"<block {k}>"))
        world, text = b.world, b.changed_spec_text
    gc.collect()
    kept = len(game.bdd)
    counts = [r.conjuncts_kept for r in session.reports]  # still readable
    session.reports.clear()
    gc.collect()
    assert kept < 1.15 * len(game.bdd)
    assert all(env + sys > 0 for env, sys in counts)


def test_session_keeps_the_bdd_of_its_node_states_up_to_date(monkeypatch):
    """Large automata find the nodes in a grown N through the BDD of their
    states, kept up to date by the merge across patches (forced here on a
    small one)."""
    from gr1patch.solver import patch as patch_module
    from gr1patch.solver.changes import coder

    monkeypatch.setattr(patch_module, "SCAN_NODES", 0)
    world = gw.gridworld(*CHAIN[:1], 20, *CHAIN[1:])
    text = gw.world_spec(world)
    spec, game = load(text)
    session = PatchSession(game, synthesize(game).strategy)
    built = 0
    for k in range(6):
        b = gw.block(world, session.strategy, 200 + k, spec_text=text, is_realizable=gw.solver_realizable)
        session.apply(parse_edc(b.edc_text, spec, f"<block {k}>"))
        index = session._index
        if index.node_states is not None:
            built += 1
            assert index.node_states == coder(game).states_bdd(n.state for n in session.strategy.nodes)
        assert verify(session.game, session.strategy).ok
        world, text = b.world, b.changed_spec_text
    assert built


def test_session_unchanged_on_failure():
    spec, game = load(CORRIDOR)
    session = PatchSession(game, synthesize(game).strategy)
    before = session.strategy
    with pytest.raises(PatchError):
        session.apply(parse_edc("1\n2\n3\nblocksys 2\n", spec))
    assert session.strategy is before and session.game is game and not session.reports


@pytest.mark.parametrize("check", [True, False])
def test_session_unchanged_after_an_internal_error(monkeypatch, check):
    """An internal error in the middle of a merge (forced here) leaves the
    session's strategy and game as they were, and the next step works."""
    from gr1patch.solver import patch as patch_module

    text = example_path("gridworld.spc").read_text()
    world = gw.parse_world(text)
    spec, game = load(text)
    session = PatchSession(game, synthesize(game).strategy)
    first = gw.block(world, session.strategy, 1, spec_text=text, is_realizable=gw.solver_realizable)
    session.apply(parse_edc(first.edc_text, spec), check=check)
    strategy, changed = session.strategy, session.game
    snapshot = [(n.state, n.mode, n.rgrad, n.initial, list(n.trans)) for n in strategy.nodes]
    real = patch_module._compact

    def broken(index, dead, c):
        real(index, dead, c)
        raise RuntimeError("forced")

    monkeypatch.setattr(patch_module, "_compact", broken)
    second = gw.block(first.world, strategy, 2, spec_text=first.changed_spec_text,
                      is_realizable=gw.solver_realizable)
    nxt = parse_edc(second.edc_text, spec)
    with pytest.raises(RuntimeError, match="forced"):
        session.apply(nxt, check=check)
    assert session.game is changed
    assert [(n.state, n.mode, n.rgrad, n.initial, list(n.trans)) for n in session.strategy.nodes] == snapshot
    monkeypatch.setattr(patch_module, "_compact", real)
    # The index rebuilt from the strategy kept its (already spaced) ranks:
    # they used to grow by RANK_SPACING at every such rebuild.
    session.prepare()
    assert [n.rgrad for n in session._index.nodes] == [rank for _, _, rank, _, _ in snapshot]
    session.apply(nxt, check=check)
    assert verify(session.game, session.strategy).ok


# ------------------------------------------------------------ env-edge changes

# e can never become true; x must visit 3.  0 -> 1 -> 3 is the short way,
# 0 -> 4 -> 5 -> 3 the long one; when e' holds the system may not enter 3.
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

# e toggles freely (but is false infinitely often); x walks 0..3, not into 3 when e'.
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


def patched(text: str, edc: str, **kw):
    spec, game = load(text)
    strategy = synthesize(game).strategy
    changes = parse_edc(edc, spec, "<edc>")
    result, changed, report = patch(game, strategy, changes, **kw)
    v = verify(changed, result)
    assert v.ok, v.report(result)
    return strategy, result, report


def test_env_relax_cond2_needs_growth():
    # The strategy goes 0 -> 1 -> 3; now the env may set e at (e=0, x=1),
    # which forbids 3 and forces 0: the patch must take the long way.
    strategy, result, report = patched(ENV_RELAX, "0 1\n0 0\n0 3\nrelax 0 1 1\n")
    assert any(n.state == (0, 1) for n in strategy.nodes)
    assert report.affected_cond2 >= 1 and report.affected_cond1 == 0
    assert report.grow_steps > 0
    assert not any(n.state[1] == 1 for n in result.nodes)  # x = 1 is now a trap
    assert any(n.state[1] == 4 for n in result.nodes)


def test_env_relax_at_goal_node_is_repaired():
    # Cond2 at the goal node (x = 3): excluded from U_i by eq. (6), repaired anyway.
    strategy, result, report = patched(ENV_RELAX, "0 3\n0 0\nrelax 0 3 1\n")
    assert report.affected_cond2 == 1 and report.affected_goal_nodes == 1
    goal = [n for n in result.nodes if n.state == (0, 3)]
    assert goal and len(goal[0].trans) == 2  # an answer to e' = 0 and to e' = 1


def test_env_restrict_drops_edges():
    strategy, result, report = patched(TOGGLE, "0 1\n0 2\nrestrict 0 1 1\n")
    assert report.affected_cond1 == report.affected_cond2 == 0
    node = next(n for n in result.nodes if n.state == (0, 1))
    assert all(result.nodes[j].state[0] == 0 for j in node.trans)


@pytest.mark.parametrize("text, edc", [
    pytest.param(None, None, id="bundled-gridworld"),
    pytest.param(TOGGLE, "0 0\nblockenv 1\n", id="blockenv"),
    pytest.param(ENV_RELAX, "0 1\n0 0\n0 3\nrelax 0 1 1\n", id="env-relax"),
])
def test_patch_on_the_autoref_backend(text, edc):
    """The patch and its incremental check on dd.autoref (pure Python BDDs,
    the fallback when CUDD is missing), as on CUDD."""
    if text is None:
        text = (EXAMPLES / "gridworld.spc").read_text()
        edc = (EXAMPLES / "gridworld-block.edc").read_text()
    spec = parse_spec(text, "<test>")
    game = compile_spec(spec, backend="autoref")
    strategy = synthesize(game).strategy
    changes = parse_edc(edc, spec, "<edc>")
    result, changed, report = patch(game, strategy, changes, check=True)
    assert not report.unchanged
    v = verify(changed, result)
    assert v.ok, v.report(result)


def test_blockenv_prunes_unreachable_nodes():
    strategy, result, report = patched(TOGGLE, "0 0\nblockenv 1\n")
    assert not any(n.state[0] == 1 for n in result.nodes)
    assert len(result.nodes) < len(strategy.nodes)
    assert report.nodes_removed > 0


def test_sys_restrict_at_goal_node():
    # The goal node x = 3 may no longer move to 0: repaired via mode 1.
    strategy, result, report = patched(TOGGLE, "0 3\n0 0\nrestrict 0 3 0 0\nrestrict 0 3 1 0\n")
    assert report.affected_goal_nodes == 1
    assert not any(
        n.state[1] == 3 and result.nodes[j].state[1] == 0 for n in result.nodes for j in n.trans
    )


@pytest.mark.parametrize("n", ["0 0", "1 1"])
def test_affected_goal_node_outside_n_grows_n(n):
    # Regression: the goal node (x = 3) lay outside N, and its repair read
    # moves off the TRANS restricted to N, where the restrict conjunct was
    # dropped: the removed edge 3 -> 0 stayed (illegal-sys, internal error).
    strategy, result, report = patched(TOGGLE, f"{n}\nrestrict 0 3 0 0\nrestrict 0 3 1 0\n")
    assert report.affected_goal_nodes == 1 and report.grow_steps > 0


def test_unrealizable_block_outside_n_is_a_patch_error():
    # Regression (6x20, density 0.5, seed 4, radius 0: N is the blocked cell
    # alone): the goal node next to the cell lay outside N and got an illegal
    # two-cell jump; now N grows to it and the unrealizable game is reported.
    world = gw.gridworld(6, 20, 0.5, 4)
    text = gw.world_spec(world)
    spec, game = load(text)
    strategy = synthesize(game).strategy
    b = gw.block(world, strategy, 4, radius=0)
    with pytest.raises(PatchError, match=r"goal mode \d+.*unrealizable"):
        patch(game, strategy, parse_edc(b.edc_text, spec))


def test_sys_relax_leaves_strategy_unchanged():
    spec, game = load(TOGGLE)
    strategy = synthesize(game).strategy
    changes = parse_edc("0 0\n0 1\nrelax 0 0 0 2\n", spec)
    result, changed, report = patch(game, strategy, changes)
    assert report.unchanged
    assert result is strategy
    assert report.affected_cond1 == report.affected_cond2 == 0
    assert verify(changed, result).ok


# ------------------------------------------------------------ failures


def test_unrealizable_changed_game_names_mode_and_reason():
    spec, game = load(CORRIDOR)
    strategy = synthesize(game).strategy
    with pytest.raises(PatchError, match=r"goal mode \d+.*unrealizable"):
        patch(game, strategy, parse_edc("1\n2\n3\nblocksys 2\n", spec))


# ------------------------------------------------------------ patch again


def test_output_patched_again_via_json():
    spec_path, edc_path = EXAMPLES / "gridworld.spc", EXAMPLES / "gridworld-block.edc"
    text = spec_path.read_text()
    spec, game = load(text, str(spec_path))
    result, changed, _ = patch(game, synthesize(game).strategy, parse_edc(edc_path.read_text(), spec))
    blocked_text = (EXAMPLES / "gridworld-blocked.spc").read_text()
    bspec, bgame = load(blocked_text)
    again = read_strategy(write_json(result), "<patched>", bspec)
    assert verify(bgame, again, annotation=True).ok
    world = gw.parse_world(blocked_text)
    b = gw.block(world, again, 1, spec_text=blocked_text, is_realizable=gw.solver_realizable)
    result2, changed2, _ = patch(bgame, again, parse_edc(b.edc_text, bspec))
    check_patched(changed2, result2, parse_edc(b.edc_text, bspec), 2)
    _, game3 = load(b.changed_spec_text)
    assert verify(game3, result2).ok


# ------------------------------------------- specs where most states are goals

ARBITER2 = """\
ENV: r1 r2;
SYS: g1 g2;
ENVINIT: !r1 & !r2;
ENVTRANS:
  [](((r1 & !g1) | (!r1 & g1)) -> ((r1' & r1) | (!r1' & !r1)))
& [](((r2 & !g2) | (!r2 & g2)) -> ((r2' & r2) | (!r2' & !r2)));
ENVGOAL: []<>!(r1 & g1) & []<>!(r2 & g2);
SYSINIT: !g1 & !g2;
SYSTRANS: [](!g1' | !g2')
& [](((r1 & g1) | (!r1 & !g1)) -> ((g1 & g1') | (!g1 & !g1')))
& [](((r2 & g2) | (!r2 & !g2)) -> ((g2 & g2') | (!g2 & !g2')));
SYSGOAL: []<>((r1 & g1) | (!r1 & !g1)) & []<>((r2 & g2) | (!r2 & !g2));
"""

LIFT2 = """\
ENV: b1 b2;
SYS: f1 f2;
ENVINIT: !b1 & !b2;
ENVTRANS: [](((b1 & f1) -> !b1') & ((b1 & !f1) -> b1')) & [](((b2 & f2) -> !b2') & ((b2 & !f2) -> b2'));
SYSINIT: f1 & !f2;
SYSTRANS: [](((f1 & f2')) -> (b1 | b2)) & [](!(f1 & f2)) & [](f1 -> (f1' | f2')) & [](f2 -> (f1' | f2'));
SYSGOAL: []<>(f1 | b1 | b2) & []<>(b1 -> f1) & []<>(b2 -> f2);
"""


@pytest.mark.parametrize("text, edc", [
    # A goal node whose next mode is its own (every other goal holds there)
    # enters a replaced node: that node is a seed too (was "entry ... was not
    # a seed", an internal error).
    (ARBITER2, "1 0 0 0\nrestrict 1 0 0 0 1 1 1 0\n"),
    # The detour must pass through goal states that have no node: lost at
    # maximal N without new goal nodes.
    (ARBITER2, "0 1 1 0\nrestrict 0 1 1 0 0 1 0 0\n"),
    # The repaired goal node's only move leads to a goal state of the next
    # mode without a node (was "goal node 6 has no move into the patched mode 0").
    (LIFT2, "0 0 0 1\nrestrict 0 0 0 1 1 0 1 0\n"),
])
def test_patch_through_new_goal_nodes(text, edc):
    spec, game = load(text)
    strategy = synthesize(game).strategy
    result, changed, report = patch(game, strategy, parse_edc(edc, spec), check="full")
    assert verify(changed, result).ok
    assert verify(apply_changes(game, parse_edc(edc, spec)), result).ok




def test_kept_goal_nodes_leading_into_a_lost_state_are_replanned():
    """Letting the environment raise ze from (0 0 0 0) makes that state
    losing in every mode.  Two goal nodes lead there: the one at that very
    state has no move left and is removed; the initial goal node and the
    other one are re-planned (their moves are chosen again).  The paper's
    local problem alone is lost at maximal N here."""
    spec, game = load(PARTWIN)
    strategy = synthesize(game).strategy
    changes = parse_edc("0 0 0 0\nrelax 0 0 0 0 0 1\n", spec)
    result, changed, report = patch(game, strategy, changes, check="full")
    assert report.replan_rounds > 0 and report.new_goal_nodes
    assert verify(changed, result).ok
    assert not [n for n in result.nodes if n.state == (0, 0, 0, 0)]


# The env may stay at e forever (then it misses its goal); x cycles 0 -> 1 -> 2 -> 0.
RING3 = """\
ENV: e;
SYS: x [0,2];
SYSINIT: x=0;
ENVTRANS: [](e -> e');
SYSTRANS: [](x=0 -> (x'=0 | x'=1)) & [](x=1 -> (x'=1 | x'=2)) & [](x=2 -> (x'=0 | x'=2)) & [](!(e' & x'=0));
ENVGOAL: []<>(!e);
SYSGOAL: []<>(x=1) & []<>(x=0);
"""


@pytest.mark.parametrize("edc", ["blockenv 0\nblocksys 2\n", "blocksys 2\nblockenv 0\n"])
def test_several_changes_where_a_replaced_node_also_lost_a_move(edc):
    """The blockenv removes moves of nodes that the blocksys's local
    strategy replaces without a new node in their place: they go, with the
    moves (was an internal error, "list.remove(x): x not in list")."""
    spec, game = load(RING3)
    strategy = synthesize(game).strategy
    changes = parse_edc(edc, spec)
    result, changed, report = patch(game, strategy, changes, check="full")
    assert verify(apply_changes(game, changes), result).ok
    assert result.nodes and all(n.state[1] != 2 and n.state[0] == 1 for n in result.nodes if not n.initial)


def test_report_counts_eq6_apart_from_replanned_nodes():
    """|U_i| is eq. (6)'s set; the nodes re-planning adds are counted apart
    (they used to be added to |U_i|, which then exceeded Cond1 + Cond2)."""
    spec, game = load(families.arbiter(2))
    strategy = synthesize(game).strategy
    changes = parse_edc("0 0 0 0\n0 0 0 1\n0 0 1 1\n1 0 0 0\nblockenv 0 1\nrelax 1 0 0 0 0 0\n"
                        "restrict 0 0 0 1 0 0 0 0\n", spec)
    result, changed, report = patch(game, strategy, changes, check="full")
    data = report.to_json()
    assert report.replan_rounds > 0 and sum(m.replanned for m in report.modes) > 0
    affected = data["affected"]
    assert sum(affected["U_i"].values()) + affected["goal_nodes"] <= affected["cond1"] + affected["cond2"]
    assert any("re-planned" in line for line in report.lines())


@pytest.mark.parametrize("init, sysinit", [(InitMode.ALL_ENV_EXIST_SYS_INIT, ""),
                                           (InitMode.ONE_SIDE_INIT, "SYSINIT: e = 1;\n")])
def test_init_given_as_a_string_is_the_init_mode(init, sysinit):
    """InitMode is a str enum: its value must work as the member does (the
    patch re-chooses the lost initial state in both cases; given the value,
    it used to refuse)."""
    spec = parse_spec("ENV: e [0,2];\nSYS: s;\nSYSTRANS: [](s' <-> (e' = 1));\n" + sysinit, "x", init=init)
    game = compile_spec(spec)
    strategy = synthesize(game, init).strategy
    changes = parse_edc("1 0\nrestrict 1 0 2 0\n", spec)
    by_member = patch(game, strategy, changes, init=init, check="full")[0]
    by_value = patch(game, strategy, changes, init=init.value, check="full")[0]
    assert [(n.state, n.mode, n.rgrad, n.initial, n.trans) for n in by_value.nodes] == [
        (n.state, n.mode, n.rgrad, n.initial, n.trans) for n in by_member.nodes]
    session = PatchSession(game, strategy, init=init.value)
    assert session.apply(changes).initial_rechosen == 1
    assert verify(apply_changes(game, changes), session.strategy, init=init).ok


RANDOM_CHANGE_SPECS = [
    pytest.param(ARBITER2, id="arbiter2"),
    pytest.param(LIFT2, id="lift2"),
    pytest.param(PARTWIN, id="partwin"),
    pytest.param(families.arbiter(3), id="arbiter3"),
    pytest.param(families.lift(3), id="lift3"),
]


def _random_change_sets(text: str, commands: int, trials: int, seed: int) -> tuple[int, int]:
    """(patched, refused) over ``trials`` random .edc files of 1 to
    ``commands`` restrict/relax/block changes, each next to a random node,
    N those nodes' states; every realizable change set must be patched and
    the result verify against the changed game, the others be refused."""
    import random

    spec, game = load(text)
    strategy = synthesize(game).strategy
    nodes = strategy.nodes
    ne = len(spec.env_vars)
    rng = random.Random(seed)
    fmt = lambda vals: " ".join(map(str, vals))  # noqa: E731
    done = refused = 0
    for _ in range(trials):
        states, cmds = [], []
        for _ in range(rng.randint(1, commands) if commands > 1 else 1):
            n = nodes[rng.randrange(len(nodes))]
            w = nodes[rng.choice(n.trans)]
            env = [rng.randint(0, 1) for _ in range(ne)]
            states.append(fmt(n.state))
            cmds.append(rng.choice([
                f"restrict {fmt(n.state)} {fmt(w.state)}",
                f"restrict {fmt(n.state)} {fmt(w.state[:ne])}",
                f"relax {fmt(n.state)} {fmt(env)}",
                f"blocksys {fmt(w.state[ne:])}",
                f"blockenv {fmt(w.state[:ne])}",
            ]))
        edc = "".join(x + "\n" for x in dict.fromkeys(states)) + "".join(c + "\n" for c in cmds)
        changes = parse_edc(edc, spec)
        try:
            result, changed, _ = patch(game, strategy, changes, check="full")
        except PatchError:
            assert not realizable(apply_changes(game, changes)).realizable, edc
            refused += 1
            continue
        assert verify(changed, result).ok, edc
        done += 1
    return done, refused


@pytest.mark.parametrize("text", RANDOM_CHANGE_SPECS)
def test_random_changes_are_patched_exactly_when_realizable(text):
    """One random change next to a random node, N a single state.
    (Fuzzing such specs found the seed, new-goal-node and re-planning cases:
    most of their states satisfy some goal.)"""
    done, refused = _random_change_sets(text, 1, 120, 7)
    assert done > 40 and refused > 0


@pytest.mark.parametrize("text", RANDOM_CHANGE_SPECS)
def test_random_change_sets_are_patched_exactly_when_realizable(text):
    """One to four changes in one .edc, each at its own node: one change
    may remove moves of a node that another's local strategy replaces."""
    done, refused = _random_change_sets(text, 4, 60, 11)
    assert done > 10 and refused > 0


def test_session_chain_of_random_changes_keeps_its_index(monkeypatch):
    """Successive random changes on a three-client arbiter through one
    PatchSession (patches through new goal nodes included): every result
    verifies, refusals leave the session as it was, and the index stays the
    automaton's (node ids, (state, mode) keys, predecessor lists, the BDD of
    the node states)."""
    import random
    from collections import Counter

    from gr1patch.solver import patch as patch_module
    from gr1patch.solver.changes import coder

    monkeypatch.setattr(patch_module, "SCAN_NODES", 0)
    spec, game = load(families.arbiter(3))
    session = PatchSession(game, synthesize(game).strategy)
    rng = random.Random(3)
    fmt = lambda vals: " ".join(map(str, vals))  # noqa: E731
    done = new_goals = 0
    for _ in range(25):
        nodes = session.strategy.nodes
        n = nodes[rng.randrange(len(nodes))]
        w = nodes[rng.choice(n.trans)]
        env = [rng.randint(0, 1) for _ in range(3)]
        cmd = rng.choice([f"restrict {fmt(n.state)} {fmt(w.state)}", f"relax {fmt(n.state)} {fmt(env)}"])
        before = session.strategy
        try:
            session.apply(parse_edc(fmt(n.state) + "\n" + cmd + "\n", spec))
        except PatchError:
            assert session.strategy is before
            continue
        done += 1
        new_goals += session.reports[-1].new_goal_nodes
        assert verify(session.game, session.strategy).ok, cmd
        index = session._index
        assert {(m.state, m.mode): i for i, m in enumerate(index.nodes)} == index.by_key
        assert Counter((j, i) for i, m in enumerate(index.nodes) for j in m.trans) == \
            Counter((j, i) for j, ps in enumerate(index.preds) for i in ps)
        if index.node_states is not None:
            assert index.node_states == coder(game).states_bdd(m.state for m in index.nodes)
    assert done >= 10 and new_goals > 0


@pytest.mark.parametrize("text, edc", [
    (ARBITER2, "0 1 1 0\nrestrict 0 1 1 0 0 1 0 0\n"),
    (PARTWIN, "0 0 0 0\nrelax 0 0 0 0 0 1\n"),
])
def test_incremental_check_catches_a_broken_new_goal_node(text, edc):
    """The default check (verify_local) must not let a bad result through on
    the last-resort paths either: drop one successor of a node the patch
    created or re-planned, and the incremental check fails."""
    from gr1patch.solver.automaton import Node, Strategy
    from gr1patch.solver.changes import neighbourhood_bdd
    from gr1patch.solver.verify import verify_local

    spec, game = load(text)
    strategy = synthesize(game).strategy
    changes = parse_edc(edc, spec)
    result, changed, report = patch(game, strategy, changes, check=False)
    assert report.new_goal_nodes
    old = {(n.state, n.mode): n.trans for n in strategy.nodes}
    touched = [i for i, n in enumerate(result.nodes) if len(n.trans) > 1 and n.rgrad == 0
               and [result.nodes[j].state for j in n.trans]
               != [strategy.nodes[j].state for j in old.get((n.state, n.mode), [])]]
    assert touched
    region = neighbourhood_bdd(game, changes)
    assert verify_local(changed, strategy, result, region, original_game=game).ok
    for i in touched:
        nodes = [Node(n.state, n.mode, n.rgrad, n.initial, list(n.trans)) for n in result.nodes]
        nodes[i].trans = nodes[i].trans[1:]
        broken = Strategy(result.env, result.sys, nodes, dict(result.extra))
        assert not verify_local(changed, strategy, broken, region, original_game=game).ok, i


# ------------------------------------------------- initial choices, foreign automata

# The system picks s initially (empty SYSINIT); afterwards s' is e' = 1.
FOLLOW_E = """ENV: e [0,2];
SYS: s;
SYSTRANS: [](s' <-> (e' = 1));
"""


def test_a_lost_initial_state_is_chosen_again():
    """Under the default init the initial sys values are the system's choice:
    when the change makes the chosen initial state losing, the patch picks
    another one for that env valuation (here a kept node's state)."""
    spec, game = load(FOLLOW_E)
    strategy = synthesize(game).strategy
    start = next(n.state for n in strategy.nodes if n.initial and n.state[0] == 1)
    assert start == (1, 0)  # least sys values first; e' = 2 then forces s' = 0
    changes = parse_edc("1 0\nrestrict 1 0 2 0\n", spec)
    result, changed, report = patch(game, strategy, changes)
    assert report.initial_rechosen == 1 and "1 initial node(s) re-chosen" in report.lines()[2]
    assert report.to_json()["initial_rechosen"] == 1
    v = verify(changed, result)
    assert v.ok, v.report(result)
    assert sorted(n.state for n in result.nodes if n.initial) == [(0, 0), (1, 1), (2, 0)]


def test_a_lost_initial_state_is_chosen_again_under_one_side_init():
    one = InitMode.ONE_SIDE_INIT
    spec = parse_spec(FOLLOW_E + "SYSINIT: e = 1;\n", "<test>", init=one)  # the system picks one state
    game = compile_spec(spec)
    strategy = synthesize(game, one).strategy
    assert [n.state for n in strategy.nodes if n.initial] == [(1, 0)]
    result, changed, report = patch(game, strategy, parse_edc("1 0\nrestrict 1 0 2 0\n", spec), init=one)
    assert report.initial_rechosen == 1
    v = verify(changed, result, init=one)
    assert v.ok, v.report(result)
    assert [n.state for n in result.nodes if n.initial] == [(1, 1)]


def test_a_lost_initial_state_is_refused_where_init_fixes_it():
    spec = parse_spec(FOLLOW_E, "<test>", init=InitMode.ALL_INIT)
    game = compile_spec(spec)
    strategy = synthesize(game, InitMode.ALL_INIT).strategy
    changes = parse_edc("1 0\nrestrict 1 0 2 0\n", spec)
    with pytest.raises(PatchError, match="unrealizable"):
        patch(game, strategy, changes, init=InitMode.ALL_INIT)


# Found by cross-checking with gr1py (tests/test_gr1py.py): its strategy for
# this spec, with the annotation recomputed, has nodes 7 and 11 of one state
# and mode; the patch crashed on it (its index holds one node per key).
TWINS_SPEC = """ENV: e0 [0,2];
SYS: s0 [0,1] s1;
ENVINIT: (e0 != 2);
SYSINIT: (s1 -> (s1 >= 0));
SYSTRANS: []((s1' != 0) -> (s0' = 0));
SYSGOAL: []<>(e0 <= 1) & []<>s1;
ENVTRANS: []((s1 | s1) -> (s1 >= 1)) & []((s1 <-> (e0 = 0)) -> (e0' != 2));
"""
TWINS_AUT = """1
0 0 1 0 1 0 0 2 3 4
1 1 0 1 1 0 0 5 6 7
2 0 0 1 0 1 0 8 9
3 1 0 1 0 1 0 8 9 10
4 2 0 1 0 1 0 11 6 5
5 0 0 0 0 0 0 2 3 4
6 1 0 0 0 0 0 2 3
7 2 0 0 0 0 1 12 13
8 0 0 0 0 1 1 2 3 4
9 1 0 0 0 1 1 2 3
10 2 0 0 0 1 1 2 3
11 2 0 0 0 0 1 6 5
12 0 0 1 0 0 0 5 6
13 1 0 1 0 0 0 5 6 7
"""


def test_foreign_automaton_with_two_nodes_of_one_state_and_mode():
    """gr1c's and gr1py's automata (annotation recomputed) may hold several
    nodes of one (state, mode); the patch merges each group first."""
    from gr1patch.solver.patch import one_node_per_key

    spec, game = load(TWINS_SPEC)
    twins = read_strategy(TWINS_AUT, "twins.aut", spec)
    assert verify(game, twins).ok
    merged = one_node_per_key(twins)
    assert len({(n.state, n.mode) for n in merged.nodes}) == len(merged.nodes) < len(twins.nodes)
    assert verify(game, merged).ok
    assert one_node_per_key(merged) is merged
    changes = parse_edc("0 1 0\n0 0 1\n0 0 0\n1 0 0\n2 0 0\nblocksys 0 0\n", spec)
    result, changed, _ = patch(game, twins, changes)
    v = verify(changed, result)
    assert v.ok, v.report(result)


def test_a_session_can_freeze_the_heap_for_online_use():
    game = compile_spec(parse_spec(example_path("gridworld.spc").read_text(), "gridworld.spc"))
    nominal = synthesize(game).strategy
    try:
        gc.unfreeze()
        PatchSession(game, nominal).prepare()
        assert gc.get_freeze_count() == 0  # off by default: process-wide
        session = PatchSession(game, nominal, freeze_heap=True)
        session.prepare()
        # the session's own nodes and the game's syntax tree are frozen
        assert gc.get_freeze_count() > len(nominal.nodes)
        collected = {id(o) for o in gc.get_objects()}  # what later collections walk
        assert not any(id(n) in collected for n in session.strategy.nodes)
    finally:
        gc.unfreeze()


def test_grown_local_game_restricts_only_what_n_gained():
    """A growth step builds the local game from the smaller one (only the
    states N gained are restricted anew): its relations, moves and
    post-image are those of the local game built from scratch on the grown N."""
    from gr1patch.solver.changes import neighbourhood_bdd
    from gr1patch.solver.patch import _LocalGame

    spec = parse_spec((EXAMPLES / "gridworld.spc").read_text(), "gridworld.spc")
    game = compile_spec(spec)
    changes = parse_edc((EXAMPLES / "gridworld-block.edc").read_text(), spec, "gridworld-block.edc")
    changed = apply_changes(game, changes)
    small = _LocalGame(changed, neighbourhood_bdd(game, changes) & game.care, None)
    small.post()  # so that the grown game takes moves and post-image over too
    for _ in range(2):
        region = (small.region | small.post()) & game.care
        assert region != small.region
        grown = _LocalGame(changed, region, None, grown_from=small)
        fresh = _LocalGame(changed, region, None)
        assert (grown.env, grown.sys, grown.moves(), grown.post()) == (
            fresh.env, fresh.sys, fresh.moves(), fresh.post())
        small = grown


def test_node_outside_n_to_re_plan_is_not_called_affected():
    """With --max-grow 0, a lost local problem makes its entries'
    predecessors re-planned; one outside N was reported as an "affected
    node" (a QA finding): the message now says why it must change."""
    world = gw.gridworld(4, 20, 0.3, 0, is_realizable=gw.solver_realizable)
    text = gw.world_spec(world)
    spec = parse_spec(text, "<world>")
    game = compile_spec(spec)
    nominal = synthesize(game).strategy
    b = gw.block(world, nominal, 0, radius=1, spec_text=text, is_realizable=gw.solver_realizable)
    with pytest.raises(PatchError, match=r"goal mode \d+: node \d+ \(state [\d ]+\) lies outside N and must be "
                                         r"re-planned: it leads where the local problem is lost"):
        patch(game, nominal, parse_edc(b.edc_text, spec, "<block>"), max_grow=0, check=False)
    patch(game, nominal, parse_edc(b.edc_text, spec, "<block>"))  # with growth it patches
