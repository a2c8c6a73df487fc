"""Parse edge-change files (.edc, FORMATS.md section 2) against a spec.

First the neighbourhood N, one complete state per line (values of all
variables, ENV then SYS, in declaration order; Booleans as 0/1), then
commands: ``restrict S1 S2`` and ``relax S1 S2`` (S1 a complete state, S2
either the env values of an env move or a complete state for a sys move),
``blocksys V`` (SYS values), ``blockenv V`` (ENV values, an extension over
gr1c).  Every count and value is checked against the spec's variables.
"""

from __future__ import annotations

import re
from dataclasses import replace
from functools import lru_cache
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from .ast import EDGE_COMMANDS, EdgeChange, EdgeChanges, Pos, Spec, Variable
from .errors import Diagnostic, EdcError, decode_text, warning


@lru_cache(maxsize=None)
def _parser() -> Lark:
    grammar = files(__package__).joinpath("edc.lark").read_text(encoding="utf-8")
    return Lark(grammar, parser="lalr", lexer="basic", maybe_placeholders=False)


def _names(vs: tuple[Variable, ...]) -> str:
    return " ".join(v.name for v in vs) if vs else "(none)"


class _Reader:
    def __init__(self, spec: Spec, file: str, text: str):
        self.spec = spec
        self.file = file
        self.text = text

    def error(self, message: str, tok: Token) -> EdcError:
        return EdcError(message, self.file, tok.line, tok.column, self.text)

    def values(self, toks: list[Token], variables: tuple[Variable, ...]) -> tuple[int, ...]:
        out = []
        for tok, v in zip(toks, variables):
            value = int(tok)
            if not (v.low <= value <= v.high):
                dom = "0 or 1 (Boolean)" if v.is_bool else f"[{v.low},{v.high}]"
                raise self.error(
                    f"value {value} of '{v.name}' is outside its domain {dom}", tok
                )
            out.append(value)
        return tuple(out)

    def state(self, toks: list[Token], first: Token) -> tuple[int, ...]:
        allv = self.spec.variables
        if len(toks) != len(allv):
            raise self.error(
                f"a neighbourhood state has {len(allv)} values ({_names(allv)}), "
                f"found {len(toks)}",
                first,
            )
        return self.values(toks, allv)

    def command(self, word: Token, toks: list[Token]) -> EdgeChange:
        spec = self.spec
        name = str(word)
        pos = Pos(self.file, word.line, word.column)
        n, ne = len(spec.variables), len(spec.env_vars)
        if name not in EDGE_COMMANDS:
            raise self.error(
                f"unknown command '{name}'; expected one of " + ", ".join(EDGE_COMMANDS), word
            )
        if name in ("restrict", "relax"):
            if len(toks) == n + ne:
                env_move = True
            elif len(toks) == 2 * n:
                env_move = False
            else:
                raise self.error(
                    f"{name} takes a complete state ({n} values: {_names(spec.variables)}) "
                    f"followed by an env move ({ne} values) or a complete state ({n} values), "
                    f"found {len(toks)} values",
                    word,
                )
            source = self.values(toks[:n], spec.variables)
            target_vars = spec.env_vars if env_move else spec.variables
            target = self.values(toks[n:], target_vars)
            return EdgeChange(name, source, target, env_move, pos)
        side = spec.sys_vars if name == "blocksys" else spec.env_vars
        kind = "SYS" if name == "blocksys" else "ENV"
        if len(toks) != len(side):
            raise self.error(
                f"{name} takes the values of the {kind} variables ({len(side)} values: "
                f"{_names(side)}), found {len(toks)}",
                word,
            )
        return EdgeChange(name, None, self.values(toks, side), name == "blockenv", pos)


def parse_edc(text: str, spec: Spec, file: str = "<string>") -> EdgeChanges:
    """Read edge changes for ``spec``; raises ``EdcError`` naming the line.

    Well-formed files take a fast path (:func:`_fast_parse`); anything it does
    not accept, errors included, goes through the lark parser, which alone
    writes the diagnostics.
    """
    if not text.endswith("\n"):
        text += "\n"
    out = _fast_parse(text, spec, file) or _lark_parse(text, spec, file)
    if not spec.env_vars:
        warnings = _no_env_warnings(out, text)
        if warnings:
            out = replace(out, warnings=warnings)
    return out


def _no_env_warnings(changes: EdgeChanges, text: str) -> tuple[Diagnostic, ...]:
    """Env-move commands of a spec without env variables: legal (FORMATS.md:
    an env move has as many values as there are env variables, here none),
    but they change every env move at once, and ``restrict S1`` is more
    likely a system move whose second state was forgotten."""
    out = []
    for c in changes.changes:
        if not c.env_move:
            continue
        if c.command == "restrict":
            what = ("removes the only env move from that state, which then is a dead end the system "
                    "wins; for a system move give a second complete state")
        elif c.command == "relax":
            what = "adds the only env move from that state; for a system move give a second complete state"
        else:
            what = "removes the only env move from every state: the environment can never move"
        out.append(warning(f"the spec declares no environment variables, so this {c.command} is of an env "
                           f"move with no values: it {what}", c.pos.file, c.pos.line, c.pos.column, text))
    return tuple(out)


def _lark_parse(text: str, spec: Spec, file: str) -> EdgeChanges:
    """The reference parse (lark) of ``text`` (ending in a newline), with diagnostics."""
    try:
        tree = _parser().parse(text)
    except UnexpectedInput as e:
        raise _syntax_error(e, text, file) from None
    reader = _Reader(spec, file, text)
    neighbourhood: list[tuple[int, ...]] = []
    changes: list[EdgeChange] = []
    first_command: Token | None = None
    for line in tree.children:
        if isinstance(line, Token):
            continue
        if line.data == "state":
            toks = [t for t in line.children if t.type == "INT"]
            if first_command is not None:
                raise reader.error(
                    f"state line after the first command (line {first_command.line}): the "
                    "neighbourhood states must all come before the commands",
                    toks[0],
                )
            neighbourhood.append(reader.state(toks, toks[0]))
        else:
            word = line.children[0]
            toks = [t for t in line.children[1:] if t.type == "INT"]
            if first_command is None:
                first_command = word
            changes.append(reader.command(word, toks))
    return EdgeChanges(tuple(neighbourhood), tuple(changes), file)


# One line of a well-formed file, in the grammar's own tokens (edc.lark):
# blanks, then an INT or a WORD followed by INTs, each separated by blanks,
# then an optional comment.  Only [ \t\r\f] are blanks (the grammar's
# %ignore), so ``str.split`` on an accepted line yields exactly its tokens.
_BLANK = r"[ \t\r\f]"
_LINE = (
    rf"{_BLANK}*(?:(?:-?[0-9]+|[A-Za-z_][A-Za-z0-9_]*)(?:{_BLANK}+-?[0-9]+)*{_BLANK}*)?(?:#[^\n]*)?"
)
_WELL_FORMED = re.compile(rf"(?:{_LINE}\n)*", re.ASCII)


# What the lines before the first command may hold once comments are cut:
# numbers and blanks (a state line's tokens are then checked by count and
# by the value tables).
_STATE_CHARS = re.compile(r"[0-9 \t\r\f\n-]*", re.ASCII)
_COMMENT = re.compile(r"#[^\n]*")


@lru_cache(maxsize=32)
def _value_table(variables: tuple[Variable, ...]) -> list[dict[str, int]] | None:
    """Per variable, its domain values by their canonical decimal spelling."""
    if sum(v.high - v.low + 1 for v in variables) > 1 << 16:
        return None
    return [{str(x): x for x in range(v.low, v.high + 1)} for v in variables]


def _fast_parse(text: str, spec: Spec, file: str) -> EdgeChanges | None:
    """The parse of a well-formed ``text`` (ending in a newline), or None.

    Lines are split with ``str.split`` and values looked up in per-variable
    tables of their canonical spellings (``"07"`` or a value outside the
    domain misses and falls back), so the result equals the lark path's
    whenever this returns one; None on anything unusual (a syntax error, a
    wrong count, a value outside its domain, an unknown command, a state
    after a command, an unusual spelling): the caller then parses with lark,
    which reports the error exactly as before.
    """
    allv = spec.variables
    tables = _value_table(allv)
    if tables is None:
        return None
    n, ne = len(allv), len(spec.env_vars)
    # The lines before the first command word (N's states, the bulk of a
    # file) are checked and read column by column, with no Python loop per
    # line; the rest line by line.  A command word in a comment only ends
    # this block early.
    found = [at for at in map(text.find, EDGE_COMMANDS) if at >= 0]
    end = text.rfind("\n", 0, min(found)) + 1 if found else len(text)
    head = text[:end]
    if "#" in head:
        head = _COMMENT.sub("", head)
    if _STATE_CHARS.fullmatch(head) is None or not set(map(len, map(str.split, head.split("\n")))) <= {0, n}:
        return None
    rest = text[end:]
    if _WELL_FORMED.fullmatch(rest) is None:
        return None
    tokens = head.split()
    columns = [list(map(tables[k].get, tokens[k::n])) for k in range(n)]
    if any(None in column for column in columns):
        return None
    neighbourhood: list[tuple[int, ...]] = list(zip(*columns))
    env_tables, sys_tables = tables[:ne], tables[ne:]
    changes: list[EdgeChange] = []
    get = dict.get
    for lineno, line in enumerate(rest.split("\n"), text.count("\n", 0, end) + 1):
        hash_at = line.find("#")
        toks = (line if hash_at < 0 else line[:hash_at]).split()
        if not toks:
            continue
        first = toks[0]
        if first[0] == "-" or first[0].isdigit():
            if changes or len(toks) != n:
                return None
            neighbourhood.append(tuple(map(get, tables, toks)))
            continue
        vals = toks[1:]
        if first in ("restrict", "relax"):
            if len(vals) == n + ne:
                env_move, target_tables = True, env_tables
            elif len(vals) == 2 * n:
                env_move, target_tables = False, tables
            else:
                return None
            source: tuple | None = tuple(map(get, tables, vals[:n]))
            target = tuple(map(get, target_tables, vals[n:]))
            if None in source:
                return None
        elif first in ("blocksys", "blockenv"):
            env_move = first == "blockenv"
            side = env_tables if env_move else sys_tables
            if len(vals) != len(side):
                return None
            source, target = None, tuple(map(get, side, vals))
        else:
            return None
        if None in target:
            return None
        column = len(line) - len(line.lstrip(" \t\r\f")) + 1
        changes.append(EdgeChange(first, source, target, env_move, Pos(file, lineno, column)))
    for s in neighbourhood:
        if None in s:
            return None
    return EdgeChanges(tuple(neighbourhood), tuple(changes), file)


def parse_edc_file(path: str | Path, spec: Spec) -> EdgeChanges:
    """Read ``path`` (UTF-8) and parse it as edge changes for ``spec``."""
    text = decode_text(Path(path).read_bytes(), str(path), EdcError)
    return parse_edc(text, spec, str(path))


def _syntax_error(e: UnexpectedInput, text: str, file: str) -> EdcError:
    if isinstance(e, UnexpectedToken):
        tok = e.token
        if tok.type == "WORD":
            message = f"a command ('{tok}') must start its line; expected a number or end of line"
        else:
            message = f"expected a number or end of line, found '{tok}'"
        return EdcError(message, file, tok.line, tok.column, text)
    if isinstance(e, UnexpectedCharacters):
        ch = text[e.pos_in_stream]
        return EdcError(
            f"unexpected character {ch!r}: a line holds numbers (a state) or a command "
            "(" + ", ".join(EDGE_COMMANDS) + ") followed by numbers",
            file,
            e.line,
            e.column,
            text,
        )
    return EdcError(str(e), file, getattr(e, "line", 0) or 0, getattr(e, "column", 0) or 0, text)
