"""Strategy automata on disk: JSON (gr1c v1), gr1c ``aut`` (v0, v1), DOT, txt.

Writers take a ``Strategy`` and return text; readers take text and return a
``Strategy``, raising ``InputError`` (file, line or JSON path, what was
expected) for anything they cannot read.  FORMATS.md sections 3-5 are the
contract.

JSON ``extra``: gr1c writes ``"extra"`` as a string, and so do we, so that
tools reading gr1c's files keep working.  Ours holds a compact JSON object
text (sorted keys), ``Strategy.extra`` merged over the default
``{"annotation": "unknown"}``.  ``annotation`` names the reach-annotation
convention of ``mode``/``rgrad``:

- ``"gr1patch"`` (ours): Definition 1 of the patching paper, tested at the
  edge's *source*: ``rgrad == 0`` exactly at nodes whose state satisfies sys
  goal ``mode``; out of a node with ``rgrad > 0`` the mode is kept and
  ``rgrad`` strictly decreases or both endpoints violate a common env goal;
  out of a node with ``rgrad == 0`` the mode advances.
- ``"gr1c"``: gr1c's own convention (goal tested at the edge's target,
  ``rgrad`` the sublevel index).  The JSON reader sets it for files whose
  ``extra`` is not one of ours (so gr1c's), keeping the producer under
  ``"producer"`` and a non-empty foreign ``extra`` text under ``"text"``.

- ``"unknown"``: nobody said, as for a strategy read from an ``aut`` file
  (which carries no metadata: reading one gives ``extra == {}``) or built
  without ``extra``.  ``gr1patch patch`` then uses the annotation if it
  verifies and recomputes it otherwise, as for an ``aut`` file; a JSON file
  converted from one must not claim more than the ``aut`` did.

Any other ``annotation`` value means ours (synthesis stores a sentence
describing Definition 1 there); ``annotation_convention`` tells them apart.
"""

from __future__ import annotations

import json
import re
from datetime import datetime
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path
from typing import Callable, NoReturn, Union

from gr1patch.grammar.ast import Spec
from gr1patch.grammar.errors import InputError, decode_text
from gr1patch.solver.automaton import Node, Strategy, VarDecl

__all__ = [
    "ANNOTATION_OURS",
    "ANNOTATION_GR1C",
    "ANNOTATION_UNKNOWN",
    "WRITERS",
    "write_json",
    "write_aut",
    "write_dot",
    "write_txt",
    "read_strategy",
    "read_strategy_file",
    "read_json",
    "read_aut",
    "strategy_variables",
    "check_variables",
    "detect_format",
    "annotation_convention",
]

ANNOTATION_OURS = "gr1patch"
ANNOTATION_GR1C = "gr1c"
ANNOTATION_UNKNOWN = "unknown"
# ``extra["game"]`` of a reachability game's strategy (``gr1patch rg``).
GAME_REACHABILITY = "reachability"

# A spec, or the (env, sys) lists of (name, domain) it declares.
Variables = tuple[list[VarDecl], list[VarDecl]]
SpecLike = Union[Spec, Variables, None]


def _producer() -> str:
    try:
        return f"gr1patch {version('gr1patch')}"
    except PackageNotFoundError:
        return "gr1patch"


# ---------------------------------------------------------------- variables


def strategy_variables(spec: Spec) -> Variables:
    """The (env, sys) lists of (name, domain) of a Spec; Booleans -> None."""
    env = [(v.name, None if v.domain is None else tuple(v.domain)) for v in spec.env_vars]
    sys_ = [(v.name, None if v.domain is None else tuple(v.domain)) for v in spec.sys_vars]
    return env, sys_


def _as_variables(spec: SpecLike) -> Variables | None:
    if spec is None:
        return None
    if isinstance(spec, Spec):
        return strategy_variables(spec)
    env, sys_ = spec
    return [(n, None if d is None else tuple(d)) for n, d in env], [
        (n, None if d is None else tuple(d)) for n, d in sys_
    ]


def _domain_text(domain) -> str:
    return "boolean" if domain is None else f"[{domain[0]},{domain[1]}]"


def check_variables(strategy: Strategy, spec: SpecLike, file: str = "<strategy>") -> None:
    """Raise InputError naming the first variable where strategy and spec differ.

    Names, order (ENV then SYS, declaration order) and domains must match.
    """
    want = _as_variables(spec)
    if want is None:
        return
    spec_file = getattr(spec, "file", "the specification")
    for side, have, expect in (("ENV", strategy.env, want[0]), ("SYS", strategy.sys, want[1])):
        for k, (h, e) in enumerate(zip(have, expect)):
            if h[0] != e[0]:
                raise InputError(
                    f"{side} variable {k + 1} of the strategy is \"{h[0]}\" but "
                    f"{spec_file} declares \"{e[0]}\" there "
                    f"({side}: {', '.join(n for n, _ in expect) or 'none'})",
                    file,
                )
            hd = None if h[1] is None else tuple(h[1])
            if hd != e[1]:
                raise InputError(
                    f"{side} variable \"{h[0]}\" has domain {_domain_text(hd)} in the strategy "
                    f"but {_domain_text(e[1])} in {spec_file}",
                    file,
                )
        if len(have) != len(expect):
            if len(have) > len(expect):
                extra = have[len(expect)][0]
                msg = f"the strategy has {side} variable \"{extra}\" that {spec_file} does not declare"
            else:
                missing = expect[len(have)][0]
                msg = f"{spec_file} declares {side} variable \"{missing}\" that the strategy lacks"
            raise InputError(
                f"{msg} (strategy: {len(have)} {side} variables, specification: {len(expect)})",
                file,
            )


def annotation_convention(strategy: Strategy) -> str | None:
    """Which convention ``mode``/``rgrad`` follow, from ``strategy.extra``.

    ``"gr1c"`` for gr1c's files, ``"gr1patch"`` for ours (any other
    ``annotation`` value: synthesis may store a longer description there),
    ``None`` when unknown (aut files carry no metadata; ``"unknown"``).
    """
    value = strategy.extra.get("annotation")
    if value is None or value == ANNOTATION_UNKNOWN:
        return None
    return ANNOTATION_GR1C if value == ANNOTATION_GR1C else ANNOTATION_OURS


def annotation_unknown(strategy: Strategy) -> bool:
    """True when no node carries a reach annotation: ``rgrad`` -1 ("unknown",
    FORMATS.md section 4) everywhere, as gr1py writes aut (its JSON has no
    ``rgrad``, read as -1)."""
    return bool(strategy.nodes) and all(n.rgrad == -1 for n in strategy.nodes)


# ------------------------------------------------------------------ writers


def _domain_json(domain) -> str:
    return '"boolean"' if domain is None else f"[{domain[0]}, {domain[1]}]"


def _extra_text(strategy: Strategy) -> str:
    meta = {"annotation": ANNOTATION_UNKNOWN}
    meta.update(strategy.extra)
    return json.dumps(meta, sort_keys=True, separators=(",", ":"), default=str)


def write_json(strategy: Strategy, date: str | datetime | None = None) -> str:
    """gr1c JSON v1 (FORMATS.md section 3), one node per line, ids "0".."N-1".

    Deterministic: the same strategy gives the same text except ``date``
    (now, local time, unless given as a string or datetime).
    """
    if date is None:
        date = datetime.now()
    if isinstance(date, datetime):
        date = date.strftime("%Y-%m-%d %H:%M:%S")
    dumps = json.dumps
    out = [
        f'{{"version": 1, "gr1c": {dumps(_producer())}, "date": {dumps(date)},\n',
        f' "extra": {dumps(_extra_text(strategy))},\n',
    ]
    for key, decls in (("ENV", strategy.env), ("SYS", strategy.sys)):
        items = ", ".join(f"{{{dumps(n)}: {_domain_json(d)}}}" for n, d in decls)
        out.append(f' "{key}": [{items}],\n')
    out.append(' "nodes": {\n')
    last = len(strategy.nodes) - 1
    for i, n in enumerate(strategy.nodes):
        state = ", ".join(str(int(v)) for v in n.state)
        trans = ", ".join(f'"{j}"' for j in n.trans)
        out.append(
            f'"{i}": {{"state": [{state}], "mode": {int(n.mode)}, "rgrad": {int(n.rgrad)}, '
            f'"initial": {"true" if n.initial else "false"}, "trans": [{trans}]}}'
            + (",\n" if i < last else "\n")
        )
    out.append("}}\n")
    return "".join(out)


def write_aut(strategy: Strategy) -> str:
    """gr1c ``aut`` v1 (FORMATS.md section 4): ``1`` then ``i S I m r t...``."""
    lines = ["1"]
    for i, n in enumerate(strategy.nodes):
        fields = [str(i), *(str(int(v)) for v in n.state), "1" if n.initial else "0",
                  str(int(n.mode)), str(int(n.rgrad)), *(str(j) for j in n.trans)]
        lines.append(" ".join(fields))
    return "\n".join(lines) + "\n"


# Pastel fills, one per goal mode (cycled); readable with black text.
_MODE_COLOURS = (
    "#a6cee3", "#b2df8a", "#fdbf6f", "#cab2d6", "#fb9a99",
    "#ffff99", "#8dd3c7", "#bebada", "#fccde5", "#d9d9d9",
)


def _dot_string(s: str) -> str:
    """A DOT double-quoted string (``\\n`` kept as DOT's line break)."""
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'


def _dot_label(strategy: Strategy, i: int, names: bool, per_line: int = 5) -> str:
    n = strategy.nodes[i]
    if names:
        parts = [f"{name}={v}" for (name, _), v in zip(strategy.variables, n.state)]
        rows = [", ".join(parts[k:k + per_line]) for k in range(0, len(parts), per_line)]
    else:
        rows = ["(" + ", ".join(str(v) for v in n.state) + ")"]
    return "\n".join([strategy.node_name(i), *rows, f"mode {n.mode}, rgrad {n.rgrad}"])


#: Outline of the nodes a diff marks (``write_dot``'s ``changed``).
CHANGED_COLOUR = "#d62728"


def write_dot(strategy: Strategy, names: bool = True, changed: set[int] | None = None,
              caption: str | None = None) -> str:
    """Graphviz digraph (FORMATS.md section 5) for review.

    Node label: id, the state (``x=1, Y_c=4`` with ``names``, else the value
    tuple), ``mode`` and ``rgrad``.  Fill colour by mode; initial nodes have
    a double border and an arrow from an invisible start point.  In a
    reachability game's strategy (``extra`` says so) a goal node, where the
    play ends, has a bold outline and says so.  ``changed``: nodes drawn with
    a thick red outline and a dashed border (what a patch added or rewired,
    see ``automaton.changed_nodes``); ``caption``: a label under the graph.
    """
    reach = strategy.extra.get("game") == GAME_REACHABILITY
    out = [
        "digraph strategy {",
        '  node [shape=box, style="rounded,filled", fontname="Helvetica", fontsize=10];',
        "  edge [arrowsize=0.7];",
    ]
    if caption is not None:
        out.append(f"  label={_dot_string(caption)}; labelloc=b; fontname=\"Helvetica\"; fontsize=11;")
    for i, n in enumerate(strategy.nodes):
        colour = _MODE_COLOURS[n.mode % len(_MODE_COLOURS)] if n.mode >= 0 else "#ffffff"
        attrs = f"label={_dot_string(_dot_label(strategy, i, names))}, fillcolor=\"{colour}\""
        if reach and n.rgrad == 0:
            label = _dot_label(strategy, i, names) + "\ngoal reached: the play ends"
            attrs = f"label={_dot_string(label)}, fillcolor=\"{colour}\", penwidth=3"
        if n.initial:
            attrs += ", peripheries=2"
        if changed is not None and i in changed:
            attrs += f', color="{CHANGED_COLOUR}", penwidth=3, style="rounded,filled,dashed"'
        out.append(f'  n{i} [{attrs}];')
    for i, n in enumerate(strategy.nodes):
        if n.initial:
            out.append(f'  start{i} [shape=point, style=invis, width=0, label=""];')
            out.append(f"  start{i} -> n{i};")
    for i, n in enumerate(strategy.nodes):
        for j in n.trans:
            out.append(f"  n{i} -> n{j};")
    out.append("}")
    return "\n".join(out) + "\n"


def write_txt(strategy: Strategy) -> str:
    """A readable per-node listing in the style of gr1c's/JTLV's text output.

    ::

        State 0 with rgrad 2, mode 0 (initial) -> <x:0, y:1>
            With successors : 1, 4
    """
    n_init = len(strategy.initial_nodes())
    lines = [
        f"Strategy with {len(strategy.nodes)} nodes ({n_init} initial)",
        "ENV: " + (", ".join(f"{n} {_domain_text(d)}" for n, d in strategy.env) or "(none)"),
        "SYS: " + (", ".join(f"{n} {_domain_text(d)}" for n, d in strategy.sys) or "(none)"),
        "",
    ]
    for i, n in enumerate(strategy.nodes):
        state = ", ".join(f"{name}:{v}" for (name, _), v in zip(strategy.variables, n.state))
        init = " (initial)" if n.initial else ""
        lines.append(f"State {strategy.node_name(i)} with rgrad {n.rgrad}, mode {n.mode}{init} -> <{state}>")
        if n.trans:
            lines.append("\tWith successors : " + ", ".join(strategy.node_name(j) for j in n.trans))
        else:
            lines.append("\tWith no successors.")
    return "\n".join(lines) + "\n"


WRITERS: dict[str, Callable[[Strategy], str]] = {
    "json": write_json,
    "aut": write_aut,
    "dot": write_dot,
    "txt": write_txt,
}


# ------------------------------------------------------------------ readers


def detect_format(text: str) -> str:
    """``"json"`` if the text starts with ``{`` after blanks, else ``"aut"``.

    (``[`` counts as JSON too: no aut line starts with it, and the JSON
    reader then says that an object was expected.)
    """
    return "json" if text.lstrip()[:1] in ("{", "[") else "aut"


def read_strategy(text: str, file: str = "<input>", spec: SpecLike = None) -> Strategy:
    """Read a strategy in JSON or aut (auto-detected).

    ``spec`` (a Spec, or ``(env, sys)`` lists of (name, domain)) is required
    for aut, which does not name its variables; for JSON it is optional and,
    if given, must match the file's ENV/SYS (``check_variables``).
    """
    if not any(line.strip() and not line.lstrip().startswith("#") for line in text.splitlines()):
        raise InputError(
            "empty strategy file (nothing but blank lines and comments): expected gr1c JSON "
            "(starting with '{') or aut text (an empty automaton is the version line '1' alone)", file
        )
    if detect_format(text) == "json":
        strategy = read_json(text, file)
        check_variables(strategy, spec, file)
        return strategy
    not_a_strategy(text, file)
    return read_aut(text, file, spec)


_READ = "strategies are read from gr1c JSON or aut"
_NOT_STRATEGIES = (
    (re.compile(r"(strict\s+)?(di)?graph\b"),
     f"this is a Graphviz DOT file; {_READ} (DOT is written for review only: write -t json or -t aut)"),
    (re.compile(r"Strategy with \d+ nodes?\b|State \S+ with rgrad\b"),
     f"this is the text format (-t txt); {_READ} (txt is written for review only: write -t json or -t aut)"),
    (re.compile(r"(ENV|SYS|ENVINIT|SYSINIT|ENVTRANS|SYSTRANS|ENVGOAL|SYSGOAL)\s*:"),
     f"this is a specification (.spc), not a strategy; {_READ}"),
)


def not_a_strategy(text: str, file: str) -> None:
    """InputError when a text that is not JSON starts like a file of another
    kind (DOT, txt, a spec): better than the aut reader's complaint about
    its first line."""
    for lineno, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        for pattern, message in _NOT_STRATEGIES:
            if pattern.match(stripped):
                raise InputError(message, file, lineno, len(line) - len(line.lstrip()) + 1, text)
        return


def read_strategy_file(path: str | Path, spec: SpecLike = None) -> Strategy:
    """``read_strategy`` on the contents of ``path`` (UTF-8)."""
    text = decode_text(Path(path).read_bytes(), str(path))
    return read_strategy(text, str(path), spec)


def _check_value(v, domain, where: str, err) -> int:
    hi_lo = (0, 1) if domain is None else domain
    if isinstance(v, bool) or not isinstance(v, int):
        kind = "0 or 1" if domain is None else f"an integer in [{hi_lo[0]},{hi_lo[1]}]"
        err(f"{where}: expected {kind}, found {_show(v)}")
    if not hi_lo[0] <= v <= hi_lo[1]:
        if domain is None:
            err(f"{where}: value {v} of a Boolean variable, expected 0 or 1")
        err(f"{where}: value {v} outside the domain [{hi_lo[0]},{hi_lo[1]}]")
    return v


def _show(v) -> str:
    try:
        return json.dumps(v)
    except (TypeError, ValueError):
        return repr(v)


# ---- JSON


class _Obj(dict):
    """A JSON object whose keys were not all distinct (json keeps the last)."""

    duplicates: list[str]


def _pairs(pairs):
    # Plain dicts for the usual case: this hook runs once per JSON object
    # (half a million of them in a 1024x1024 gridworld's strategy).
    d = dict(pairs)
    if len(d) == len(pairs):
        return d
    d = _Obj(d)
    seen: set = set()
    d.duplicates = [k for k, _ in pairs if k in seen or seen.add(k)]
    return d


def _duplicates(d: dict) -> list[str]:
    return d.duplicates if isinstance(d, _Obj) else []


def _is_int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def read_json(text: str, file: str = "<input>") -> Strategy:
    """Read gr1c JSON v1 (ours or gr1c's: node ids may be any unique strings).

    Nodes are renumbered in file order; the file's ids are kept in
    ``source_ids`` unless they are already "0".."N-1" in order.
    """
    try:
        data = json.loads(text, object_pairs_hook=_pairs)
    except json.JSONDecodeError as e:
        raise InputError(f"invalid JSON: {e.msg}", file, e.lineno, e.colno, text)
    except RecursionError:
        raise InputError("invalid JSON: nested too deeply", file)

    def line_col(at: int) -> tuple[int, int]:
        return text.count("\n", 0, at) + 1, at - (text.rfind("\n", 0, at) + 1) + 1

    def locate(node_id: str | None, occurrence: int = 1, field: str | None = None,
               item: int | None = None) -> tuple[int, int]:
        """Line and column of node ``node_id``'s key in the text (0, 0 if
        unknown), or of the value of its ``field`` (item ``item`` of a list)."""
        if node_id is None:
            return 0, 0
        pat = re.compile(re.escape(json.dumps(node_id)) + r"\s*:")
        pos, m = max(text.find('"nodes"'), 0), None
        for _ in range(occurrence):
            m = pat.search(text, pos)
            if m is None:
                return 0, 0
            pos = m.end()
        if field is not None:
            at = _value_at(text, m.end(), field, item)
            if at is not None:
                return line_col(at)
        return line_col(m.start())

    def at_key(key: str, within: str | None = None, occurrence: int = 1) -> tuple[int, int]:
        """Line and column of the first ``"key":`` (a top-level key's place
        in any file gr1c or gr1patch writes: none of them repeats it
        inside), or its ``occurrence``-th after the top-level key ``within``
        (a variable's entry in ``ENV`` or ``SYS``)."""
        pos = 0
        if within is not None:
            m = re.search(re.escape(json.dumps(within)) + r"\s*:", text)
            pos = m.end() if m is not None else 0
        pat = re.compile(re.escape(json.dumps(key)) + r"\s*:")
        m = None
        for _ in range(occurrence):
            m = pat.search(text, pos)
            if m is None:
                return at_key(within) if within is not None else (0, 0)
            pos = m.end()
        return line_col(m.start())

    def err(msg: str, node_id: str | None = None, occurrence: int = 1, key: str | None = None,
            within: str | None = None, field: str | None = None, item: int | None = None):
        line, col = (at_key(key, within, occurrence) if key is not None
                     else locate(node_id, occurrence, field, item))
        raise InputError(msg, file, line, col, text if line else None)

    # Where the top-level value starts: a missing key is reported there.
    start = len(text) - len(text.lstrip())
    top = line_col(start)
    if not isinstance(data, dict):
        raise InputError(f"expected a JSON object at the top level, found {type(data).__name__}", file,
                         *top, text)
    for key in ("version", "ENV", "SYS", "nodes"):
        if key not in data:
            raise InputError(f'missing key "{key}" in the top-level object '
                             '(expected "version", "ENV", "SYS", "nodes")', file, *top, text)
    if _duplicates(data):
        err(f'duplicate top-level key "{_duplicates(data)[0]}"', key=_duplicates(data)[0])
    if not _is_int(data["version"]) or data["version"] != 1:
        err(f"unsupported strategy version {_show(data['version'])}, expected 1", key="version")

    names: dict[str, str] = {}  # name -> the side that declared it
    decls: dict[str, list[VarDecl]] = {}
    for side in ("ENV", "SYS"):
        lst = data[side]
        if not isinstance(lst, list):
            err(f"{side}: expected a list of {{name: domain}} objects, found {_show(lst)}", key=side)
        out: list[VarDecl] = []
        for k, item in enumerate(lst):
            where = f"{side}[{k}]"
            if not isinstance(item, dict) or len(item) != 1:
                first = next(iter(item)) if isinstance(item, dict) and item else side
                err(f'{where}: expected one {{"name": domain}} object, found {_show(item)}', key=first,
                    within=None if first == side else side)
            (name, dom), = item.items()
            if name in names:
                err(f'{where}: variable "{name}" declared twice', key=name, within=side,
                    occurrence=2 if names[name] == side else 1)
            names[name] = side
            if dom == "boolean":
                out.append((name, None))
            elif (isinstance(dom, list) and len(dom) == 2 and all(_is_int(b) for b in dom)
                  and dom[0] <= dom[1]):
                out.append((name, (dom[0], dom[1])))
            else:
                err(f'{where}: domain of "{name}" must be "boolean" or [low, high] '
                    f"with integers low <= high, found {_show(dom)}", key=name, within=side)
        decls[side] = out
    variables = decls["ENV"] + decls["SYS"]

    nodes_obj = data["nodes"]
    if not isinstance(nodes_obj, dict):
        err(f"nodes: expected an object mapping node ids to nodes, found {_show(nodes_obj)}", key="nodes")
    if _duplicates(nodes_obj):
        dup = _duplicates(nodes_obj)[0]
        err(f'nodes: duplicate node id "{dup}"', dup, occurrence=2)
    ids = list(nodes_obj)
    index = {nid: k for k, nid in enumerate(ids)}
    nodes = _fast_nodes(ids, nodes_obj, variables, index)
    if nodes is None:
        nodes = _checked_nodes(ids, nodes_obj, variables, index, err)

    extra = _read_extra(data)
    source_ids = None if ids == [str(k) for k in range(len(ids))] else ids
    return Strategy(decls["ENV"], decls["SYS"], nodes, extra, source_ids)


def _value_at(text: str, start: int, field: str, item: int | None) -> int | None:
    """Offset of the value of key ``field`` of the JSON object whose value
    starts at ``start`` (after a node id's colon), or of item ``item`` of that
    list value; None when it cannot be told (the message then points at the
    node).  Only the node's own keys are looked at: nested values are
    skipped whole with the JSON decoder."""
    dec = json.JSONDecoder()
    ws = re.compile(r"[ \t\n\r]*")
    pos = ws.match(text, start).end()
    if not text.startswith("{", pos):
        return None
    pos += 1
    try:
        while True:
            pos = ws.match(text, pos).end()
            key, pos = dec.raw_decode(text, pos)
            pos = ws.match(text, pos).end()
            if not text.startswith(":", pos):
                return None
            pos = ws.match(text, pos + 1).end()
            if key == field:
                break
            _, pos = dec.raw_decode(text, pos)
            pos = ws.match(text, pos).end()
            if not text.startswith(",", pos):
                return None
            pos += 1
        if item is None:
            return pos
        if not text.startswith("[", pos):
            return None
        pos = ws.match(text, pos + 1).end()
        for _ in range(item):
            _, pos = dec.raw_decode(text, pos)
            pos = ws.match(text, pos).end()
            if not text.startswith(",", pos):
                return None
            pos = ws.match(text, pos + 1).end()
        return pos
    except (json.JSONDecodeError, RecursionError):
        return None


def _checked_nodes(ids: list[str], nodes_obj: dict, variables: list[VarDecl], index: dict[str, int],
                   err: Callable[..., NoReturn]) -> list[Node]:
    """The nodes, each checked in full; ``err(message, node_id)`` on the first problem."""
    nodes: list[Node] = []
    for nid in ids:
        raw = nodes_obj[nid]
        base = f"nodes.{json.dumps(nid)}"
        if not isinstance(raw, dict):
            err(f"{base}: expected a node object, found {_show(raw)}", nid)
        if _duplicates(raw):
            err(f'{base}: duplicate key "{_duplicates(raw)[0]}"', nid)
        # gr1py (gr1c's Python sibling) writes no "rgrad": unknown, as aut's -1.
        for key in ("state", "mode", "initial", "trans"):
            if key not in raw:
                err(f'{base}: missing key "{key}" '
                    '(a node has "state", "mode", "rgrad", "initial", "trans")', nid)
        state = raw["state"]
        if not isinstance(state, list):
            err(f"{base}.state: expected a list of {len(variables)} integers, found {_show(state)}", nid,
                field="state")
        if len(state) != len(variables):
            err(f"{base}.state: {len(state)} values, expected {len(variables)} "
                f"(one per variable: {', '.join(n for n, _ in variables) or 'none'})", nid, field="state")
        vals = tuple(
            _check_value(v, d, f"{base}.state[{k}] ({name})", lambda m, k=k: err(m, nid, field="state", item=k))
            for k, (v, (name, d)) in enumerate(zip(state, variables))
        )
        mode, rgrad, initial = raw["mode"], raw.get("rgrad", -1), raw["initial"]
        if not _is_int(mode) or mode < -1:
            err(f"{base}.mode: expected a non-negative integer (goal index) or -1, found {_show(mode)}", nid,
                field="mode")
        if not _is_int(rgrad) or rgrad < -1:
            err(f"{base}.rgrad: expected a non-negative integer or -1 (unknown), found {_show(rgrad)}", nid,
                field="rgrad")
        if not isinstance(initial, bool):
            err(f"{base}.initial: expected true or false, found {_show(initial)}", nid, field="initial")
        trans = raw["trans"]
        if not isinstance(trans, list):
            err(f"{base}.trans: expected a list of node ids, found {_show(trans)}", nid, field="trans")
        succ: list[int] = []
        for k, t in enumerate(trans):
            key = str(t) if _is_int(t) else t
            if not isinstance(key, str):
                err(f"{base}.trans[{k}]: expected a node id (string), found {_show(t)}", nid, field="trans",
                    item=k)
            if key not in index:
                err(f'{base}.trans[{k}]: unknown node id "{key}"', nid, field="trans", item=k)
            succ.append(index[key])
        nodes.append(Node(vals, mode, rgrad, initial, succ))
    return nodes


def _fast_nodes(ids: list[str], nodes_obj: dict, variables: list[VarDecl],
                index: dict[str, int]) -> list[Node] | None:
    """The nodes, when all are well-formed, by checks cheap enough for half a
    million of them; None at the first doubt.  The caller then reads the
    nodes one by one, which names the first problem (or accepts what these
    checks are too strict for, such as integer node ids in "trans")."""
    n = len(variables)
    nodes: list[Node] = []
    append = nodes.append
    successor = index.__getitem__
    try:
        for nid in ids:
            raw = nodes_obj[nid]
            if type(raw) is _Obj:  # a key twice: the checked reader names it
                return None
            state, mode, initial, trans = raw["state"], raw["mode"], raw["initial"], raw["trans"]
            rgrad = raw.get("rgrad", -1)
            if (type(state) is not list or len(state) != n or type(mode) is not int or mode < -1
                    or type(rgrad) is not int or rgrad < -1 or type(initial) is not bool
                    or type(trans) is not list):
                return None
            append(Node(tuple(state), mode, rgrad, initial, list(map(successor, trans))))
    except (KeyError, TypeError, AttributeError):
        return None
    for k, (_, domain) in enumerate(variables):
        lo, hi = (0, 1) if domain is None else domain
        column = [node.state[k] for node in nodes]
        if column and (set(map(type, column)) != {int} or min(column) < lo or max(column) > hi):
            return None
    return nodes


def _read_extra(data: dict) -> dict:
    """Our metadata back from ``extra``; for foreign files, mark gr1c's convention."""
    raw = data.get("extra", "")
    if isinstance(raw, str) and raw.startswith("{"):
        try:
            meta = json.loads(raw)
        except json.JSONDecodeError:
            meta = None
        if isinstance(meta, dict) and "annotation" in meta:
            return dict(meta)
    meta = {"annotation": ANNOTATION_GR1C}
    if "gr1c" in data:
        meta["producer"] = data["gr1c"]
    if raw not in ("", None):
        meta["text"] = raw
    return meta


# ---- aut


def read_aut(text: str, file: str = "<input>", spec: SpecLike = None) -> Strategy:
    """Read gr1c ``aut``: version 1 (``1`` line; ``i S I m r t...``) or 0
    (no version line; ``i S m r t...``).  Needs the variables (from ``spec``).
    """
    variables = _as_variables(spec)
    if variables is None:
        raise InputError(
            "an aut strategy does not name its variables: give the specification "
            "it was synthesized from (gr1patch: --spec SPEC) to read it",
            file,
        )
    env, sys_ = variables
    decls = env + sys_
    nvars = len(decls)
    fast = _fast_aut(text, decls)
    if fast is not None:
        nodes, ids = fast
        source_ids = None if ids == list(range(len(ids))) else [str(i) for i in ids]
        return Strategy(list(env), list(sys_), nodes, {}, source_ids)

    rows: list[tuple[int, list[tuple[str, int]]]] = []  # (line number, [(token, column)])
    for lineno, line in enumerate(text.splitlines(), 1):
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        rows.append((lineno, [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", line)]))

    def err(msg: str, lineno: int = 0, col: int = 0):
        raise InputError(msg, file, lineno, col, text if lineno else None)

    aut_version = 0
    if rows and len(rows[0][1]) == 1:
        lineno, ((tok, col),) = rows[0]
        if tok != "1":
            err(f"unsupported aut version {tok!r}: expected the version line 1 "
                "(version 0 files have no version line)", lineno, col)
        aut_version = 1
        rows = rows[1:]

    min_fields = 1 + nvars + (3 if aut_version == 1 else 2)
    layout = "i S I m r t..." if aut_version == 1 else "i S m r t... (version 0)"

    def as_int(tok: str, col: int, lineno: int, what: str) -> int:
        if not re.fullmatch(r"[+-]?\d+", tok):
            err(f"expected an integer ({what}), found {tok!r}", lineno, col)
        return int(tok)

    ids: list[int] = []
    index: dict[int, int] = {}
    pending: list[tuple[int, list[tuple[str, int]]]] = []
    nodes: list[Node] = []
    for lineno, toks in rows:
        if len(toks) < min_fields:
            err(f"{len(toks)} fields, expected at least {min_fields}: {layout} with "
                f"{nvars} state values ({', '.join(n for n, _ in decls) or 'no variables'})",
                lineno, toks[-1][1])
        tok, col = toks[0]
        nid = as_int(tok, col, lineno, "node id")
        if nid < 0:
            err(f"negative node id {nid}", lineno, col)
        if nid in index:
            err(f"duplicate node id {nid}", lineno, col)
        index[nid] = len(ids)
        ids.append(nid)
        state = []
        for k, (name, dom) in enumerate(decls):
            tok, col = toks[1 + k]
            v = as_int(tok, col, lineno, f"value of {name}")
            _check_value(v, dom, f"state[{k}] ({name})", lambda m: err(m, lineno, col))
            state.append(v)
        pos = 1 + nvars
        initial = False
        if aut_version == 1:
            tok, col = toks[pos]
            if tok not in ("0", "1"):
                err(f"initial flag must be 0 or 1, found {tok!r}", lineno, col)
            initial = tok == "1"
            pos += 1
        tok, col = toks[pos]
        mode = as_int(tok, col, lineno, "goal mode")
        if mode < -1:
            err(f"goal mode must be a non-negative integer or -1, found {mode}", lineno, col)
        tok, col = toks[pos + 1]
        rgrad = as_int(tok, col, lineno, "reach annotation rgrad")
        if rgrad < -1:
            err(f"reach annotation must be non-negative or -1 (unknown), found {rgrad}", lineno, col)
        nodes.append(Node(tuple(state), mode, rgrad, initial, []))
        pending.append((lineno, toks[pos + 2:]))

    for node, (lineno, succ_toks) in zip(nodes, pending):
        for tok, col in succ_toks:
            t = as_int(tok, col, lineno, "successor node id")
            if t not in index:
                err(f"unknown successor node id {t}", lineno, col)
            node.trans.append(index[t])

    source_ids = None if ids == list(range(len(ids))) else [str(i) for i in ids]
    return Strategy(list(env), list(sys_), nodes, {}, source_ids)


_PLAIN_AUT = re.compile(r"[0-9 \t\r\n-]*")


def _fast_aut(text: str, decls: list[VarDecl]) -> tuple[list[Node], list[int]] | None:
    """(nodes, file ids) of a well-formed aut text of plain numbers, by checks
    cheap enough for half a million nodes; None at the first doubt (the
    caller then reads it line by line, which names the first problem)."""
    if not _PLAIN_AUT.fullmatch(text):
        return None
    rows = [r for r in map(str.split, text.splitlines()) if r]
    version = 0
    if rows and len(rows[0]) == 1:
        if rows[0][0] != "1":
            return None
        version, rows = 1, rows[1:]
    nvars = len(decls)
    pos = 1 + nvars + version  # of the goal mode
    ids: list[int] = []
    nodes: list[Node] = []
    pending: list[list[int]] = []
    try:
        for row in rows:
            if len(row) < pos + 2 or (version and row[pos - 1] not in ("0", "1")):
                return None
            values = list(map(int, row))
            mode, rgrad = values[pos], values[pos + 1]
            if mode < -1 or rgrad < -1:
                return None
            ids.append(values[0])
            nodes.append(Node(tuple(values[1:1 + nvars]), mode, rgrad, version == 1 and row[pos - 1] == "1", []))
            pending.append(values[pos + 2:])
    except ValueError:  # "1-2", "--1": not a number
        return None
    if ids and min(ids) < 0 or len(set(ids)) != len(ids):
        return None
    for k, (_, domain) in enumerate(decls):
        lo, hi = (0, 1) if domain is None else domain
        column = [node.state[k] for node in nodes]
        if column and (min(column) < lo or max(column) > hi):
            return None
    successor = {nid: k for k, nid in enumerate(ids)}.__getitem__
    try:
        for node, succ in zip(nodes, pending):
            node.trans = list(map(successor, succ))
    except KeyError:
        return None
    return nodes, ids
