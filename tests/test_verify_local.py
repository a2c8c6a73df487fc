"""Incremental verification after a patch (solver.verify.verify_local):
good patches accepted with only part of the automaton re-checked,
mutations inside and outside N caught, rank rescaling accepted, and a
change outside N (or a missing old strategy) falls back to the full verify."""

from __future__ import annotations

import copy
from dataclasses import replace
from pathlib import Path

import pytest

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.solver.changes import apply_changes, neighbourhood_bdd
from gr1patch.solver.patch import PatchError, PatchSession, patch
from gr1patch.solver.synth import synthesize
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver import verify as verify_module
from gr1patch.solver.verify import _local_precondition, _nodes_in, verify, verify_local, verify_patch
from gr1patch.specs import gridworld as gw
from gen import mutate

EXAMPLES = Path(__file__).resolve().parents[1] / "specs" / "examples"
SPEC = EXAMPLES / "gridworld.spc"
EDC = EXAMPLES / "gridworld-block.edc"


@pytest.fixture(scope="module")
def patched():
    spec = parse_spec(SPEC.read_text(), str(SPEC))
    game = compile_spec(spec)
    old = synthesize(game).strategy
    changes = parse_edc(EDC.read_text(), spec, str(EDC))
    new, changed, _ = patch(game, old, changes, check=False)
    region = neighbourhood_bdd(game, changes) & game.care
    return game, changed, old, new, region


@pytest.fixture(scope="module")
def env_blocked():
    """The bundled example after ``blockenv 1 12``: the obstacle may no longer
    enter (1, 12), which removes env moves out of every state next to it."""
    spec = parse_spec(SPEC.read_text(), str(SPEC))
    game = compile_spec(spec)
    old = synthesize(game).strategy
    start = " ".join(map(str, old.nodes[0].state))
    changes = parse_edc(f"{start}\nblockenv 1 12\n", spec, "<edc>")
    new, changed, _ = patch(game, old, changes, check=False)
    region = neighbourhood_bdd(game, changes) & game.care
    return game, changed, old, new, region


def local(p, new=None, **kw):
    game, changed, old, new0, region = p
    return verify_local(changed, old, new if new is not None else new0, region, original_game=game, **kw)


def in_region(p, strategy):
    game, _, _, _, region = p
    return [i for i, n in enumerate(strategy.nodes)
            if game.restrict(region, game.state_assignment(n.state)) == game.true]


def test_good_patch_accepted_incrementally(patched):
    game, changed, old, new, region = patched
    assert verify(changed, new).ok
    r = local(patched)
    assert r.ok, r.report(new)
    assert r.checks[0].startswith("incremental:")
    rechecked = int(r.checks[0].split()[1])
    assert 0 < rechecked < len(new.nodes)


def test_verify_patch_checks_a_small_automaton_in_full(patched, monkeypatch):
    """The check patch and gr1patch patch run: the full verify below
    LOCAL_CHECK_FROM nodes (cheaper there), verify_local from it on; both
    catch a dropped successor."""
    game, changed, old, new, region = patched
    small = len(new.nodes) < verify_module.LOCAL_CHECK_FROM
    r = verify_patch(changed, old, new, region, original_game=game)
    assert r.ok and r.checks[0].startswith("full (a small automaton" if small else "incremental:")
    monkeypatch.setattr(verify_module, "LOCAL_CHECK_FROM", 0 if small else len(new.nodes) + 1)
    r = verify_patch(changed, old, new, region, original_game=game)
    assert r.ok and r.checks[0].startswith("incremental:" if small else "full (a small automaton")
    broken = copy.deepcopy(new)
    i = next(i for i in in_region(patched, broken) if broken.nodes[i].trans)
    broken.nodes[i].trans.pop()
    for limit in (0, len(new.nodes) + 1):
        monkeypatch.setattr(verify_module, "LOCAL_CHECK_FROM", limit)
        assert not verify_patch(changed, old, broken, region, original_game=game).ok


def test_precondition_holds_for_the_edc(patched):
    """blocksys also changes the moves out of obstacle cells (outside N),
    but no node can be there: the occupiable changed states lie in N."""
    game, changed, old, new, region = patched
    why, diff = _local_precondition(game, changed, region)
    bdd = game.bdd
    differs = bdd.apply("xor", game.env_trans, changed.env_trans) | bdd.apply("xor", game.sys_trans, changed.sys_trans)
    d = bdd.exist(game.xp_bits + game.yp_bits, differs & game.care_next) & game.care
    outside = diff.moved | diff.restricted
    assert why is None and outside == d & ~region
    assert outside != game.false
    assert _nodes_in(game, outside, old) == _nodes_in(game, outside, new) == []


def test_unchanged_strategy_accepted_against_itself(patched):
    game, _, old, _, region = patched
    r = verify_local(game, old, old, region, original_game=game)
    assert r.ok and r.checks[0].startswith("incremental:")


def test_dropped_successor_inside_n_caught(patched):
    new = copy.deepcopy(patched[3])
    v = next(i for i in in_region(patched, new) if len(new.nodes[i].trans) > 1)
    new.nodes[v].trans.pop()
    r = local(patched, new)
    assert not r.ok and "missing-move" in r.kinds()
    assert r.kinds() <= verify(patched[1], new).kinds()


def test_wrong_rgrad_inside_n_caught(patched):
    new = copy.deepcopy(patched[3])
    v = next(i for i in in_region(patched, new) if new.nodes[i].rgrad > 0)
    new.nodes[v].rgrad = 0
    r = local(patched, new)
    assert not r.ok and "annotation-goal" in r.kinds()


def test_redirected_edge_outside_n_caught(patched):
    """The diff against the old automaton finds changes outside N too."""
    new = copy.deepcopy(patched[3])
    inside = set(in_region(patched, new))
    v = next(i for i, n in enumerate(new.nodes) if i not in inside and n.rgrad > 1 and n.trans)
    here = new.nodes[v].state
    w = next(j for j, n in enumerate(new.nodes)
             if abs(n.state[2] - here[2]) + abs(n.state[3] - here[3]) > 2)  # a jump
    new.nodes[v].trans[0] = w
    r = local(patched, new)
    assert not r.ok and "illegal-sys" in r.kinds()
    assert r.kinds() == verify(patched[1], new).kinds()


def test_order_preserving_rescaling_accepted_and_order_change_caught(patched):
    new = copy.deepcopy(patched[3])
    for n in new.nodes:
        n.rgrad *= 3  # what Algorithm 2's alpha does
    r = local(patched, new)
    assert r.ok, r.report(new)
    # Raise the rank at the end of an untouched progress edge outside N:
    # only the order check can see it (successors and zero-ness unchanged).
    inside = set(in_region(patched, new))
    changed = patched[1]
    for v, n in enumerate(new.nodes):
        if v in inside or n.rgrad == 0:
            continue
        for w in n.trans:
            m = new.nodes[w]
            if w in inside or m.rgrad == 0 or m.mode != n.mode or m.rgrad >= n.rgrad:
                continue
            saved, m.rgrad = m.rgrad, n.rgrad + 1
            if "annotation-progress" in verify(changed, new).kinds():
                r = local(patched, new)
                assert not r.ok and "annotation-progress" in r.kinds()
                return
            m.rgrad = saved
    pytest.fail("no progress edge outside N to break")


def test_occupied_changed_states_outside_n_are_rechecked(patched):
    game, _, old, _, _ = patched
    # N is one state, but the cell (1, 2) can be entered from its neighbours.
    changes = parse_edc("0 0 1 1\nblocksys 1 2\n", game.spec, "<edc>")
    changed = apply_changes(game, changes)
    region = neighbourhood_bdd(game, changes) & game.care
    r = verify_local(changed, old, old, region, original_game=game)
    assert r.checks[0].startswith("incremental:")
    assert r.kinds() == verify(changed, old).kinds()


def test_blockenv_checked_incrementally(env_blocked):
    """Nodes outside N that only lost env moves keep their verdict unless a
    successor enters the blocked value; the patched strategy (which dropped
    those successors) is accepted without the full verify."""
    game, changed, old, new, region = env_blocked
    assert len(new.nodes) < len(old.nodes)
    r = local(env_blocked)
    assert r.ok, r.report(new)
    assert verify(changed, new).ok
    assert r.checks[0].startswith("incremental:")
    assert int(r.checks[0].split()[1]) < len(new.nodes)
    # Those nodes only lost edges: no cycle through them is new.
    assert "objective on 0 node-goal pair(s)" in r.checks[0]


FLIP = """\
ENV: e;
SYS: x [0,2];
SYSTRANS: [](x = 0 -> (x' = 0 | x' = 1)) & [](x = 1 -> (x' = 1 | x' = 2))
& [](x = 2 -> (x' = 2 | x' = 0)) & [](e' -> x' != 2);
ENVGOAL: []<> !e;
SYSGOAL: []<> x = 2;
"""


def test_blockenv_of_a_value_entered_from_everywhere_stays_incremental():
    """``blockenv 1`` removes an env move out of every state; once the patch
    has dropped the successors with e = 1, no node takes a removed move, so
    no node outside N needs the full check."""
    spec = parse_spec(FLIP, "<flip>")
    game = compile_spec(spec)
    old = synthesize(game).strategy
    assert any(n.state[0] == 1 for n in old.nodes)
    changes = parse_edc("0 0\nblockenv 1\n", spec, "<edc>")
    new, changed, _ = patch(game, old, changes, check=False)
    region = neighbourhood_bdd(game, changes) & game.care
    r = verify_local(changed, old, new, region, original_game=game)
    assert r.ok and verify(changed, new).ok
    assert r.checks[0].startswith("incremental:"), r.checks[0]


def test_blockenv_successor_into_blocked_value_caught(env_blocked):
    """The unpatched strategy still lets the obstacle enter (1, 12): each node
    with such a successor is re-checked, none of them lies in N."""
    game, changed, old, _, region = env_blocked
    r = verify_local(changed, old, old, region, original_game=game)
    assert r.checks[0].startswith("incremental:")
    full = verify(changed, old)
    assert r.kinds() == full.kinds() == {"illegal-env"}
    assert r.counts == full.counts
    assert [v.nodes for v in r.violations["illegal-env"]] == [v.nodes for v in full.violations["illegal-env"]]


FREE = """\
SYS: x [0,7];
SYSGOAL: []<> x = 0;
"""


def test_change_outside_n_falls_back_to_full_verify():
    spec = parse_spec(FREE, "<free>")
    game = compile_spec(spec)
    old = synthesize(game).strategy
    changes = parse_edc("7\nblocksys 3\n", spec, "<edc>")  # enterable from every state
    changed = apply_changes(game, changes)
    region = neighbourhood_bdd(game, changes)
    r = verify_local(changed, old, old, region, original_game=game)
    assert r.checks[0].startswith("full (incremental not applicable: the changes alter transitions out of")
    assert r.kinds() == verify(changed, old).kinds()


def test_without_old_strategy_full_verify(patched):
    game, changed, _, new, region = patched
    r = verify_local(changed, None, new, region, original_game=game)
    assert r.ok and r.checks[0].startswith("full")


LOOP = """\
SYS: x [0,3];
SYSINIT: x = 0;
SYSTRANS: [](x = 0 -> (x' = 1 | x' = 2)) & [](x = 1 -> (x' = 0 | x' = 3))
& [](x = 2 -> (x' = 1 | x' = 3)) & [](x = 3 -> x' = 0);
SYSGOAL: []<> x = 3;
"""


def test_objective_through_touched_node_without_annotation():
    """A cycle avoiding the goal, closed by an edge out of N, is found by the
    restricted SCC search (with the annotation check off)."""
    spec = parse_spec(LOOP, "<loop>")
    game = compile_spec(spec)
    old = Strategy([], [("x", (0, 3))], [
        Node((0,), 0, 2, True, [1]), Node((1,), 0, 1, False, [2]), Node((3,), 0, 0, False, [0])])
    assert verify(game, old).ok
    changes = parse_edc("1\nrestrict 1 3\n", spec, "<edc>")
    changed = apply_changes(game, changes)
    region = neighbourhood_bdd(game, changes)
    new = Strategy([], [("x", (0, 3))], [Node((0,), 0, 2, True, [1]), Node((1,), 0, 1, False, [0])])
    r = verify_local(changed, old, new, region, annotation=False, original_game=game)
    assert r.checks[0].startswith("incremental")
    assert r.kinds() == {"objective"} == verify(changed, new, annotation=False).kinds()


def renumbered(strategy: Strategy, seed: int) -> Strategy:
    """The same automaton with its nodes in another order (ids remapped)."""
    import random

    order = list(range(len(strategy.nodes)))
    random.Random(seed).shuffle(order)
    where = {old: new for new, old in enumerate(order)}
    nodes = [copy.deepcopy(strategy.nodes[u]) for u in order]
    for n in nodes:
        n.trans = [where[x] for x in n.trans]
    return Strategy(strategy.env, strategy.sys, nodes)


@pytest.mark.parametrize("fixture", ["patched", "env_blocked"])
@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("ids", ["kept", "renumbered"])
def test_random_mutations_agree_with_full_verify(request, fixture, seed, ids):
    """Soundness on random single mutations: verify_local fails exactly when
    verify does.  With the ids kept (a copy of every node) nodes are compared
    by id where the patch rewrote at most half of them; renumbered, they are
    matched by (state, mode)."""
    import random

    rng = random.Random(seed)
    patched = request.getfixturevalue(fixture)
    game, changed, old, new0, region = patched
    for _ in range(15):
        new = copy.deepcopy(new0) if ids == "kept" else renumbered(new0, seed)
        v = rng.randrange(len(new.nodes))
        what = mutate(rng, new, v, ["drop", "redirect", "rgrad", "mode", "initial", "state"])
        full = verify(changed, new)
        r = local(patched, new)
        assert r.checks[0].startswith("incremental:")
        if ids == "renumbered":
            assert "kept as they were" not in r.checks[0], r.checks[0]
        assert r.ok == full.ok, (what, v, r.report(new), full.report(new))


@pytest.fixture(scope="module")
def session_second_block():
    """A second new obstacle through a PatchSession (whose ranks are spaced
    out, so that a patch keeps the other nodes as they are): the game and
    strategy before it, as the session leaves them, and after it.  (A
    blockenv here changed the successors of most nodes; the session copies
    the nodes it changes, so those are not shared.)"""
    text = SPEC.read_text()
    spec = parse_spec(text, str(SPEC))
    game = compile_spec(spec)
    session = PatchSession(game, synthesize(game).strategy)
    session.apply(parse_edc(EDC.read_text(), spec, str(EDC)))
    before, original = session.strategy, session.game
    before = Strategy(before.env, before.sys, list(before.nodes))
    world = gw.parse_world(text)
    world = replace(world, robot_blocked=world.robot_blocked + ((2, 2),))
    changes = parse_edc(gw.block(world, before, 0, spec_text=text, is_realizable=gw.solver_realizable).edc_text,
                        spec, "<edc>")
    session.apply(changes, check=False)
    region = neighbourhood_bdd(original, changes) & original.care
    return original, session.game, before, session.strategy, region


def fresh_mutant(rng, strategy: Strategy) -> tuple[Strategy, int, str]:
    """``strategy`` with one random node mutated (``mutate``) on a fresh Node
    put in place of the shared one, as a patch changes nodes; the node's id
    and what was changed."""
    new = Strategy(strategy.env, strategy.sys, list(strategy.nodes))
    v = rng.randrange(len(new.nodes))
    n = new.nodes[v]
    new.nodes[v] = Node(n.state, n.mode, n.rgrad, n.initial, list(n.trans))
    return new, v, mutate(rng, new, v)


@pytest.mark.parametrize("fixture", ["patched", "session_second_block"])
@pytest.mark.parametrize("seed", range(4))
def test_random_mutations_of_shared_nodes_agree_with_full_verify(request, fixture, seed):
    """As a patch leaves it: the new automaton holds the old one's own Node
    objects except where it changed something, which verify_local uses
    instead of matching nodes by key.  A mutation is made the same way, on
    a fresh Node put in place of the old object."""
    import random

    rng = random.Random(100 + seed)
    patched = request.getfixturevalue(fixture)
    game, changed, old, new0, region = patched
    assert sum(a is b for a, b in zip(new0.nodes, old.nodes)) > len(new0.nodes) // 2
    for _ in range(20):
        new, v, what = fresh_mutant(rng, new0)
        full = verify(changed, new)
        r = local(patched, new)
        assert "kept as they were" in r.checks[0], r.checks[0]
        assert r.ok == full.ok, (what, v, r.report(new), full.report(new))


# Definition 1 lets a cycle avoid the goal if each edge either lowers rgrad
# or has a violated env goal at both ends; U1 -> U2 -> U3 -> U1 does so with
# ranks 3, 2, 1 and e false at U3 and U1, yet meets e at U2: a losing cycle
# with a valid annotation, which only the SCC objective sees.
HIDDEN = """\
ENV: e;
SYS: x [0,4];
ENVINIT: !e;
ENVTRANS: [](e' <-> x = 1);
ENVGOAL: []<> e;
SYSINIT: x = 0;
SYSGOAL: []<> x = 4;
"""


@pytest.mark.parametrize("annotation", [True, False])
def test_bad_cycle_once_unreachable_is_found_when_an_edge_reaches_it(annotation):
    """The old automaton passes: its losing cycle is unreachable.  The new one
    redirects only the initial node's edge into it; verify_local re-checks
    the unchanged nodes that were unreachable, and finds the cycle."""
    game = compile_spec(parse_spec(HIDDEN, "<hidden>"))
    u1, u2, u3 = Node((0, 1), 0, 3, False, [3]), Node((1, 2), 0, 2, False, [4]), Node((0, 3), 0, 1, False, [2])
    old = Strategy([("e", None)], [("x", (0, 4))], [
        Node((0, 0), 0, 1, True, [1]), Node((0, 4), 0, 0, False, [0]), u1, u2, u3])
    assert verify(game, old, annotation=annotation).ok
    new = Strategy(old.env, old.sys, list(old.nodes))
    new.nodes[0] = Node((0, 0), 0, 4, True, [2])
    full = verify(game, new, annotation=annotation)
    assert full.kinds() == {"objective"}
    region = game.state_cube((0, 0))
    r = verify_local(game, old, new, region, annotation=annotation, original_game=game)
    assert "kept as they were" in r.checks[0], r.checks[0]
    assert r.kinds() == {"objective"}


def test_unpatched_strategy_is_rechecked_in_n_against_the_changed_game(patched):
    """The old automaton itself (every node shared, none changed) against the
    changed game: its nodes in N move into the blocked cell, and are
    re-checked because their state lies in N."""
    game, changed, old, _, region = patched
    new = Strategy(old.env, old.sys, list(old.nodes))
    full, r = verify(changed, new), local(patched, new)
    assert "kept as they were" in r.checks[0]
    assert not full.ok and not r.ok
    assert r.kinds() == full.kinds()


@pytest.mark.parametrize("rank, kind", [(0, "annotation-goal"), (5, "annotation-goal"), (-1, "annotation-range")],
                         ids=["to-zero", "from-zero", "negative"])
def test_rank_moved_to_or_from_zero_outside_n_caught(patched, rank, kind):
    """A node outside N whose only change is its rgrad is re-ranked, not
    re-checked in full, unless its rank became 0, stopped being 0 or is no
    rank: rules 1 (0 exactly at goal states) and the range must be looked
    at again."""
    game, changed, old, new0, region = patched
    inside = set(in_region(patched, new0))
    v = next(i for i, n in enumerate(new0.nodes) if i not in inside and (n.rgrad == 0) == (rank == 5))
    new = Strategy(new0.env, new0.sys, list(new0.nodes))
    n = new.nodes[v]
    new.nodes[v] = Node(n.state, n.mode, rank, n.initial, list(n.trans))
    full, r = verify(changed, new), local(patched, new)
    assert kind in full.kinds()
    assert "kept as they were" in r.checks[0]
    assert r.kinds() == full.kinds()


@pytest.mark.parametrize("where", ["inside N", "outside N"])
@pytest.mark.parametrize("ids", ["kept", "renumbered"])
def test_state_outside_the_domains_caught(patched, where, ids):
    """The obstacle column set one past its domain (X_0_c is 0..16 in 5
    bits, so the code exists): the goal and N tables read only what the
    states inside the domains need, and such a node must still fail, by
    its domain, whatever it is taken to satisfy."""
    game, changed, old, new0, region = patched
    new = copy.deepcopy(new0) if ids == "kept" else renumbered(new0, 0)
    inside = set(in_region(patched, new))
    v = next(i for i, n in enumerate(new.nodes) if (i in inside) == (where == "inside N") and n.trans)
    k = next(k for k, var in enumerate(game.variables) if var.name == "X_0_c")
    column = game.variables[k]
    assert column.high - column.low + 1 < 1 << len(column.bits)
    st = list(new.nodes[v].state)
    st[k] = column.high + 1
    node = new.nodes[v]
    new.nodes[v] = Node(tuple(st), node.mode, node.rgrad, node.initial, list(node.trans))
    r = local(patched, new)
    assert not r.ok and "domain" in r.kinds(), r.report(new)
    assert "domain" in verify(changed, new).kinds()


@pytest.mark.parametrize("value", [True, 1.0])
@pytest.mark.parametrize("ids", ["kept", "renumbered"])
def test_state_equal_to_the_old_one_but_not_an_int_caught(patched, value, ids):
    """A fresh node outside N whose state has True or 1.0 where the old
    node's has 1: equal in Python, so it looked unchanged (found by a review
    in session 12), but the full verify rejects it by its domain."""
    game, changed, old, new0, region = patched
    new = copy.deepcopy(new0) if ids == "kept" else renumbered(new0, 1)
    inside = set(in_region(patched, new))
    v, k = next((i, k) for i, n in enumerate(new.nodes) if i not in inside for k, x in enumerate(n.state) if x == 1)
    node = new.nodes[v]
    st = list(node.state)
    st[k] = value
    new.nodes[v] = Node(tuple(st), node.mode, node.rgrad, node.initial, list(node.trans))
    assert "domain" in verify(changed, new).kinds()
    r = local(patched, new)
    assert r.checks[0].startswith("incremental:"), r.checks[0]
    assert not r.ok and "domain" in r.kinds(), r.report(new)


# ------------------------------------------------------- across session steps


def same_facts(a: verify_module.Baseline, b: verify_module.Baseline) -> bool:
    """Two baselines state the same facts (predecessors and ids per state as multisets)."""
    from collections import Counter

    return (a.valid and b.valid and a.goals == b.goals and len(a.nodes) == len(b.nodes)
            and all(x is y for x, y in zip(a.nodes, b.nodes))
            and a.transes == b.transes and a.initial_flags == b.initial_flags
            and (a.edges, a.initial) == (b.edges, b.initial)
            and a.waiting == b.waiting and a.wait_ranks == b.wait_ranks
            and [Counter(p) for p in a.preds] == [Counter(p) for p in b.preds]
            and {k: sorted(v) for k, v in a.by_state.items()} == {k: sorted(v) for k, v in b.by_state.items()})


def world_session(rows: int, cols: int, density: float, seed: int):
    """A random gridworld, its spec, and a prepared PatchSession on its nominal strategy."""
    world = gw.gridworld(rows, cols, density, seed)
    text = gw.world_spec(world)
    spec = parse_spec(text, "<world>")
    game = compile_spec(spec)
    session = PatchSession(game, synthesize(game).strategy)
    session.prepare()
    return world, text, spec, session


def test_baseline_follows_a_session_chain():
    """Through a chain of new obstacles on a PatchSession, each step's check
    takes the old automaton's facts from the session's baseline (no pass
    over all nodes), every result passes the full verify, and the baseline
    the steps leave states what one rebuilt from the result would."""
    world, text, spec, session = world_session(6, 20, 0.1, 0)
    assert len(session.strategy.nodes) >= verify_module.LOCAL_CHECK_FROM
    assert session._baseline.valid
    used = 0
    for k in range(8):
        b = gw.block(world, session.strategy, 400 + k, spec_text=text, is_realizable=gw.solver_realizable)
        report = session.apply(parse_edc(b.edc_text, spec, f"<block {k}>"))
        assert verify(session.game, session.strategy).ok
        used += "baseline" in report.check
        fresh = verify_module.Baseline()
        assert fresh.establish(session.game, session.strategy)
        assert same_facts(session._baseline, fresh), k
        world, text = b.world, b.changed_spec_text
    assert used >= 6, [r.check for r in session.reports]


@pytest.mark.parametrize("seed", range(4))
def test_random_mutations_checked_with_a_baseline_agree_with_full_verify(session_second_block, seed):
    """As the session checks a step: the old automaton's facts come from a
    baseline.  A mutation of the result (on a fresh Node, as a patch makes
    them) fails exactly when the full verify does; a passing check leaves
    the baseline describing the result, a failing one clears it."""
    import random

    rng = random.Random(200 + seed)
    original, changed, old, new0, region = session_second_block
    for _ in range(20):
        new, v, what = fresh_mutant(rng, new0)
        base = verify_module.Baseline()
        assert base.establish(original, old)
        full = verify(changed, new)
        r = verify_local(changed, old, new, region, original_game=original, baseline=base)
        assert "baseline" in r.checks[0], r.checks[0]
        assert r.ok == full.ok, (what, v, r.report(new), full.report(new))
        if r.ok:
            fresh = verify_module.Baseline()
            assert fresh.establish(changed, new)
            assert same_facts(base, fresh)
        else:
            assert not base.valid


@pytest.mark.parametrize("annotated", [True, False])
def test_baseline_not_taken_for_an_automaton_with_a_bad_unreachable_cycle(annotated):
    """The baseline states that every cycle is good, reachable or not; an
    automaton with a losing cycle nothing reaches passes ``verify`` but gets
    no baseline (found from the cycle's waiting node when Definition 1 holds,
    by the SCCs otherwise), and the next check looks at the old unreachable
    nodes again (and finds the cycle once an edge reaches it)."""
    game = compile_spec(parse_spec(HIDDEN, "<hidden>"))
    u1, u2, u3 = Node((0, 1), 0, 3, False, [3]), Node((1, 2), 0, 2, False, [4]), Node((0, 3), 0, 1, False, [2])
    old = Strategy([("e", None)], [("x", (0, 4))], [
        Node((0, 0), 0, 1, True, [1]), Node((0, 4), 0, 0, False, [0]), u1, u2, u3])
    assert verify(game, old).ok
    base = verify_module.Baseline()
    assert not base.establish(game, old, annotated) and not base.valid
    new = Strategy(old.env, old.sys, list(old.nodes))
    new.nodes[0] = Node((0, 0), 0, 4, True, [2])
    r = verify_local(game, old, new, game.state_cube((0, 0)), original_game=game, baseline=base)
    assert "baseline" not in r.checks[0]
    assert r.kinds() == {"objective"} and not base.valid


def test_baseline_of_another_automaton_is_not_used(patched):
    """A baseline describes the very Node objects it was built from: for a
    copy of the old automaton (equal nodes, other objects) the check does
    not use it, and passes as without it."""
    game, changed, old, new, region = patched
    base = verify_module.Baseline()
    assert base.establish(game, old)
    other = copy.deepcopy(old)
    r = verify_local(changed, other, new, region, original_game=game, baseline=base)
    assert r.ok and "baseline" not in r.checks[0]
    assert base.valid and base.nodes == list(new.nodes)


def test_baseline_waiting_ranks_agree_with_a_rebuilt_one():
    """The waiting nodes (rgrad > 0 and an edge in the mode not lowering it),
    which bound the cycle search from below, stay those of the automaton
    through a chain where the robot waits for the obstacle."""
    world, text, spec, session = world_session(4, 20, 0.3, 2)
    waited = 0
    for k in range(6):
        b = gw.block(world, session.strategy, 500 + k, spec_text=text, is_realizable=gw.solver_realizable)
        try:
            session.apply(parse_edc(b.edc_text, spec, f"<block {k}>"))
        except PatchError:
            continue
        assert verify(session.game, session.strategy).ok
        if session._baseline.valid:
            fresh = verify_module.Baseline()
            assert fresh.establish(session.game, session.strategy)
            assert session._baseline.waiting == fresh.waiting
            assert session._baseline.wait_ranks == fresh.wait_ranks
            waited += any(fresh.waiting)
        world, text = b.world, b.changed_spec_text
    assert waited


@pytest.mark.parametrize("field", ["mode", "rgrad", "trans"])
@pytest.mark.parametrize("with_baseline", [False, True])
def test_node_equal_to_the_old_one_but_for_a_float_is_rechecked(patched, field, with_baseline):
    """A fresh Node equal (==) to the old one at its id, but holding 1.0
    where the old holds 1 (a mode, a rank, a successor id), fails the full
    verify; it must not pass as the old node kept (it used to, and with a
    Baseline the float id even raised)."""
    game, changed, old, new0, region = patched
    inside = set(in_region(patched, new0))
    v = next(i for i, (a, b) in enumerate(zip(new0.nodes, old.nodes))
             if a is b and i not in inside and a.rgrad > 0 and a.trans)
    n = new0.nodes[v]
    new = Strategy(new0.env, new0.sys, list(new0.nodes))
    new.nodes[v] = Node(n.state, float(n.mode) if field == "mode" else n.mode,
                        float(n.rgrad) if field == "rgrad" else n.rgrad, n.initial,
                        [float(n.trans[0])] + n.trans[1:] if field == "trans" else list(n.trans))
    assert not verify(changed, new).ok
    base = verify_module.Baseline()
    if with_baseline:
        assert base.establish(game, old)
    r = verify_local(changed, old, new, region, original_game=game, baseline=base if with_baseline else None)
    assert not r.ok and r.kinds() == verify(changed, new).kinds()
