"""The strategy automaton's helpers (gr1patch.solver.automaton)."""

from __future__ import annotations

from gr1patch.solver.automaton import Node, Strategy, changed_nodes

VARS = ([("e", None)], [("x", (0, 3))])


def strategy(*nodes: Node) -> Strategy:
    return Strategy(*VARS, list(nodes))


def test_changed_nodes_by_key_not_by_id():
    old = strategy(Node((0, 0), 0, 2, True, [1]), Node((0, 1), 0, 1, False, [2]), Node((0, 3), 0, 0, False, [0]))
    # The same automaton renumbered, ranks shifted: nothing changed.
    same = strategy(Node((0, 3), 0, 0, False, [2]), Node((0, 1), 0, 5, False, [0]), Node((0, 0), 0, 9, True, [1]))
    assert changed_nodes(old, same) == (set(), 0)
    # x=1 replaced by x=2 on the way: the new node and the one now leading to it.
    new = strategy(Node((0, 0), 0, 2, True, [1]), Node((0, 2), 0, 1, False, [2]), Node((0, 3), 0, 0, False, [0]))
    assert changed_nodes(old, new) == ({0, 1}, 1)


def test_changed_nodes_sees_initial_flag_and_mode():
    old = strategy(Node((0, 0), 0, 1, True, [1]), Node((0, 3), 0, 0, False, [0]))
    new = strategy(Node((0, 0), 0, 1, False, [1]), Node((0, 3), 1, 0, False, [0]))
    assert changed_nodes(old, new) == ({0, 1}, 1)  # (0,3) in mode 0 is gone
