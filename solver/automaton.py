"""The strategy automaton: nodes labelled with a state, goal mode and reach annotation.

This is the explicit object every command passes around (synth writes it,
verify checks it, patch rewrites it).  Node ids are list indices
``0..N-1``; readers of foreign files (gr1c's JSON uses memory addresses as
ids) renumber in file order and keep the original ids in ``source_ids`` for
messages.

``mode`` is RA1 of the paper (the system goal being pursued) and ``rgrad``
is RA2 (the reach annotation value; 0 exactly at states satisfying goal
``mode``, Definition 1).  ``rgrad == -1`` means "unknown" (aut files may say
so).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

# (name, domain): domain None for Boolean, else (low, high) inclusive.
VarDecl = tuple[str, "tuple[int, int] | None"]


@dataclass
class Node:
    state: tuple[int, ...]
    mode: int
    rgrad: int
    initial: bool
    trans: list[int] = field(default_factory=list)


@dataclass
class Strategy:
    env: list[VarDecl]
    sys: list[VarDecl]
    nodes: list[Node] = field(default_factory=list)
    # Producer metadata (written under JSON "extra"); free-form.
    extra: dict = field(default_factory=dict)
    # Ids as they appeared in the file read, when not 0..N-1 (for messages).
    source_ids: list[str] | None = None

    @property
    def variables(self) -> list[VarDecl]:
        return self.env + self.sys

    def node_name(self, i: int) -> str:
        """The id a user sees for node ``i`` (the file's own id if read)."""
        if self.source_ids is not None:
            return self.source_ids[i]
        return str(i)

    def initial_nodes(self) -> list[int]:
        return [i for i, n in enumerate(self.nodes) if n.initial]

    def graph(self) -> nx.DiGraph:
        """The automaton as a networkx DiGraph on node indices."""
        g = nx.DiGraph()
        g.add_nodes_from(range(len(self.nodes)))
        for i, n in enumerate(self.nodes):
            g.add_edges_from((i, j) for j in n.trans)
        return g

    def state_dict(self, i: int) -> dict[str, int]:
        """Node ``i``'s state by variable name."""
        return {name: v for (name, _), v in zip(self.variables, self.nodes[i].state)}


def changed_nodes(old: Strategy, new: Strategy) -> tuple[set[int], int]:
    """(ids of ``new``'s nodes that are not in ``old``, number of ``old``'s
    (state, mode) keys missing from ``new``), for a reviewer's view of a
    patch.  A node is unchanged when ``old`` has a node of its (state, mode)
    with the same initial flag and the same successors' (state, mode)s;
    ranks are not compared (a patch may shift a whole mode's).  Matching is
    by key, not by id, so the two may come from separate files."""
    def key(nodes: list[Node], i: int) -> tuple:
        n = nodes[i]
        return (tuple(n.state), n.mode)

    def shape(nodes: list[Node], i: int) -> tuple:
        n = nodes[i]
        return (bool(n.initial), frozenset(key(nodes, j) for j in n.trans if 0 <= j < len(nodes)))

    before: dict[tuple, set] = {}
    for i in range(len(old.nodes)):
        before.setdefault(key(old.nodes, i), set()).add(shape(old.nodes, i))
    changed = {i for i in range(len(new.nodes)) if shape(new.nodes, i) not in before.get(key(new.nodes, i), ())}
    now = {key(new.nodes, i) for i in range(len(new.nodes))}
    return changed, sum(1 for k in before if k not in now)
