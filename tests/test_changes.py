"""solver/changes.py: state sets as BDDs, and the modified game phi'."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings, strategies as st

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.solver.changes import StateCoder, apply_changes, coder

SPEC = """
ENV: a [0,2] b;
SYS: c [1,3] d;
ENVTRANS: [](a' != 2 | b');
SYSTRANS: [](c = 1 -> c' != 3);
"""
# ENV then SYS values; booleans are 0/1.
ALL = list(itertools.product(range(3), range(2), range(1, 4), range(2)))


@pytest.fixture(scope="module", params=["cudd", "autoref"])
def game(request):
    return compile_spec(parse_spec(SPEC, "t.spc"), backend=request.param)


def members(game, u) -> set:
    c = coder(game)
    return {s for s in ALL if (c.cube(s) & u) != game.false}


@settings(max_examples=150, deadline=None)
@given(st.sets(st.sampled_from(ALL)), st.booleans())
def test_states_bdd_is_exactly_the_set(game, states, product):
    if product and states:
        # products of value sets are the common case (robot cells x obstacle positions)
        envs = {s[:2] for s in states}
        syss = {s[2:] for s in states}
        states = {e + y for e in envs for y in syss}
    u = coder(game).states_bdd(list(states) + list(states))
    assert members(game, u) == set(states)
    assert game.count(u) == len(states)
    # Built over the trie (the path of sets larger than SMALL_SET), the same BDD.
    tries = StateCoder(game)
    tries.SMALL_SET = 0
    assert tries.states_bdd(states) == u


def test_states_bdd_of_nothing_is_false(game):
    assert coder(game).states_bdd([]) == game.false


def test_blocksys_removes_exactly_the_moves_into_the_target(game):
    spec = parse_spec(SPEC, "t.spc")
    changes = parse_edc("0 0 1 0\nblocksys 2 1\n", spec, "t.edc")
    changed = apply_changes(game, changes)
    c = coder(game)
    target = c.value_cube(2, 2, primed=True) & c.value_cube(3, 1, primed=True)
    assert changed.sys_trans == game.sys_trans & ~target
    assert changed.env_trans == game.env_trans
