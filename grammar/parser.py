"""Parse gr1c specification text (.spc) into a checked ``Spec``.

The LALR parser of ``spc.lark`` is built once per process and runs with a
``transformer=``: the AST is built while parsing, so no parse tree exists and
nothing recurses over one (a 132 KB gridworld parses in a fraction of a
second).  Chains of one operator are collected into a list during the parse
and become a single flat ``Nary`` node.

Domains: gr1c's ``[0,n]`` and the **extension** ``[m,n]`` for any integers
``m <= n`` (negative numbers allowed in domains and in comparisons); the
compiler encodes ``value - m`` in ``Variable.nbits`` bits.

Syntax errors become ``SpecError`` with a message for people: which section
the error is in, what was expected, what was found; never a lark token name.
"""

from __future__ import annotations

import dataclasses
import threading
from functools import lru_cache
from importlib.resources import files
from pathlib import Path

from lark import Lark, Token, Transformer
from lark.exceptions import UnexpectedCharacters, UnexpectedInput, UnexpectedToken

from .ast import Binary, Cmp, Const, Expr, InitMode, Nary, Not, Pos, Spec, Var, Variable
from .checks import Section, build_spec
from .errors import SpecError, decode_text

HEADERS = {
    "ENV_KW": "ENV",
    "SYS_KW": "SYS",
    "ENVINIT_KW": "ENVINIT",
    "SYSINIT_KW": "SYSINIT",
    "ENVTRANS_KW": "ENVTRANS",
    "SYSTRANS_KW": "SYSTRANS",
    "ENVGOAL_KW": "ENVGOAL",
    "SYSGOAL_KW": "SYSGOAL",
}


class _Chain:
    """An ``&``/``|`` chain still growing during the parse (appends are O(1))."""

    __slots__ = ("op", "items", "pos")

    def __init__(self, op: str, items: list, pos: Pos):
        self.op = op
        self.items = items
        self.pos = pos


def _done(e) -> Expr:
    if isinstance(e, _Chain):
        return Nary(e.op, tuple(e.items), e.pos)
    return e


class _Builder(Transformer):
    """Callbacks run by the LALR parser as it reduces each rule."""

    def __init__(self):
        super().__init__(visit_tokens=False)
        self.file = "<string>"

    def _pos(self, tok: Token) -> Pos:
        return Pos(self.file, tok.line, tok.column)

    # formulas
    def const(self, ch):
        tok = ch[0]
        caps = str(tok) if tok.type in ("TRUE_CAPS", "FALSE_CAPS") else ""
        return Const(tok.type in ("TRUE", "TRUE_CAPS"), self._pos(tok), caps)

    def var(self, ch):
        return Var(str(ch[0]), len(ch) == 2, self._pos(ch[0]))

    def cmp(self, ch):
        name, *rest = ch
        primed = rest[0].type == "PRIME"
        op, value = rest[-2], rest[-1]
        return Cmp(str(name), primed, str(op), int(value), self._pos(name))

    def negation(self, ch):
        return Not(_done(ch[1]), self._pos(ch[0]))

    def nary(self, ch):
        left, op, right = ch
        right = _done(right)
        if isinstance(left, _Chain) and left.op == op:
            left.items.append(right)
            return left
        return _Chain(str(op), [_done(left), right], self._pos(op))

    def binary(self, ch):
        left, op, right = ch
        return Binary(str(op), _done(left), _done(right), self._pos(op))

    def group(self, ch):
        e = _done(ch[1])
        if isinstance(e, Nary):
            return dataclasses.replace(e, grouped=True)
        return e

    # sections
    def vardecl(self, ch):
        name = ch[0]
        domain = (int(ch[2]), int(ch[4])) if len(ch) > 1 else None
        return Variable(str(name), domain, self._pos(name))

    def trans(self, ch):
        return [(self._pos(tok), _done(f)) for tok, f in zip(ch[0::2], ch[1::2])]

    def liveness(self, ch):
        return (False, _done(ch[-1]), self._pos(ch[0]))

    def reach(self, ch):
        return (True, _done(ch[-1]), self._pos(ch[0]))

    def goals(self, ch):
        return list(ch)

    def _section(self, ch) -> Section:
        head, *body = ch
        items = body[0] if len(body) == 2 else []
        kind = HEADERS[head.type]
        if kind in ("ENVINIT", "SYSINIT"):
            items = [(self._pos(head), _done(body[0]))] if len(body) == 2 else []
        return Section(kind, self._pos(head), items, self._pos(body[-1]))

    def env_section(self, ch):
        head, *decls, semi = ch
        return Section(HEADERS[head.type], self._pos(head), decls, self._pos(semi))

    sys_section = env_section
    envinit_section = sysinit_section = _section
    envtrans_section = systrans_section = _section
    envgoal_section = sysgoal_section = _section

    def start(self, ch):
        return list(ch)


_lock = threading.Lock()


@lru_cache(maxsize=None)
def _parser() -> tuple[Lark, _Builder]:
    builder = _Builder()
    grammar = files(__package__).joinpath("spc.lark").read_text(encoding="utf-8")
    lark = Lark(
        grammar,
        parser="lalr",
        lexer="basic",
        transformer=builder,
        propagate_positions=False,
        maybe_placeholders=False,
    )
    return lark, builder


def parse_spec(
    text: str, file: str = "<string>", init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT
) -> Spec:
    """Parse and check a specification; raises ``SpecError`` on bad input.

    Warnings (mixed ``&``/``|`` without parentheses, comparisons with numbers
    outside a domain) are returned in ``spec.warnings``.
    """
    lark, builder = _parser()
    with _lock:
        builder.file = file
        try:
            sections = lark.parse(text)
        except UnexpectedInput as e:
            raise _syntax_error(e, text, file, lark) from None
    return build_spec(sections, file=file, text=text, init=InitMode(init))


def parse_spec_file(path: str | Path, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT) -> Spec:
    """Read ``path`` (UTF-8) and parse it as a specification."""
    text = decode_text(Path(path).read_bytes(), str(path), SpecError)
    return parse_spec(text, str(path), init)


# ---------------------------------------------------------------- errors

_FORMULA_START = {"NAME", "TRUE", "FALSE", "TRUE_CAPS", "FALSE_CAPS", "LPAR", "NOT"}
_OPERATORS = {"AND", "OR", "IMP", "IFF", "SEP_ALWAYS", "SEP_EVENTUALLY"}
_COMPARISONS = {"EQ", "NE", "LT", "LE", "GT", "GE"}
_DECL_SECTIONS = ("ENV", "SYS")
_TRANS_SECTIONS = ("ENVTRANS", "SYSTRANS")
_GOAL_SECTIONS = ("ENVGOAL", "SYSGOAL")


def _join(parts: list[str]) -> str:
    if len(parts) <= 1:
        return "".join(parts)
    return ", ".join(parts[:-1]) + " or " + parts[-1]


def _expected_phrase(expected: set[str], section: str | None, found_header: bool) -> str:
    if "SEMI" in expected and found_header and section:
        if "RPAR" in expected:
            return f"')' to close the '(' and ';' to end the {section} section"
        return f"';' to end the {section} section"
    parts: list[str] = []
    if section in _DECL_SECTIONS:
        if "NAME" in expected:
            parts.append("a variable name")
        if "LBRACKET" in expected:
            parts.append("a domain such as '[0,5]'")
    elif expected & _FORMULA_START:
        parts.append("a formula")
    if expected & _COMPARISONS:
        parts.append("a comparison such as '= 3'")
    if expected & _OPERATORS:
        parts.append("an operator")
    if "ALWAYS" in expected:
        if section in _GOAL_SECTIONS:
            parts.append("'[]<>' to start a goal")
            if "EVENTUALLY" in expected and section == "SYSGOAL":
                parts.append("'<>' (reach once)")
        else:
            parts.append("'[]' to start a conjunct")
    elif "EVENTUALLY" in expected:
        parts.append("'<>' after '[]' (goals are written '[]<> f')")
    if "INT" in expected:
        parts.append("a number")
    if "COMMA" in expected:
        parts.append("','")
    if "RBRACKET" in expected:
        parts.append("']'")
    if "RPAR" in expected:
        parts.append("')' to close the '('")
    if "SEMI" in expected:
        parts.append(f"';' to end the {section} section" if section else "';'")
    if set(HEADERS) & expected:
        parts.append("a section header such as 'SYS:'")
    if not parts:
        parts.append(" or ".join(sorted(expected)))
    return _join(parts)


def _found_phrase(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    value = str(tok).replace("\n", " ")
    if tok.type in ("SEP_ALWAYS", "SEP_EVENTUALLY"):
        value = "& " + value[-2:]
    if len(value) > 20:
        value = value[:20] + "..."
    return f'"{value}"' if "'" in value else f"'{value}'"


def _context(text: str, lark: Lark, upto: int) -> tuple[str | None, Token | None, int]:
    """(current section, last token, open parentheses) before offset ``upto``."""
    section = None
    last = None
    depth = 0
    try:
        for tok in lark.lex(text):
            if tok.start_pos >= upto:
                break
            if tok.type in HEADERS:
                section = HEADERS[tok.type]
                depth = 0
            elif tok.type == "SEMI":
                section = None
            elif tok.type == "LPAR":
                depth += 1
            elif tok.type == "RPAR":
                depth -= 1
            last = tok
    except UnexpectedInput:
        pass
    return section, last, depth


def _end_of(tok: Token) -> tuple[int, int]:
    return tok.end_line, tok.end_column


def _syntax_error(e: UnexpectedInput, text: str, file: str, lark: Lark) -> SpecError:
    if isinstance(e, UnexpectedToken):
        tok = e.token
        at = tok.start_pos if tok.type != "$END" else len(text)
        section, last, depth = _context(text, lark, at)
        found_header = tok.type in HEADERS or tok.type == "$END"
        expected = set(e.expected) if e.expected else set()
        # LALR merges states, so the table may offer ')' with none open.
        if depth <= 0:
            expected.discard("RPAR")
        found = _found_phrase(tok)
        if tok.type == "RPAR" and depth <= 0:
            found += " with no '(' open"
        message = f"expected {_expected_phrase(expected, section, found_header)}, found {found}"
        if expected == {"INT"} and tok.type == "NAME" and last is not None and last.type in _COMPARISONS:
            message += (
                " (as in gr1c, a variable is compared only with a number, "
                f"not with another variable such as '{tok}')"
            )
        if last is not None and (last.type, tok.type) in (("EQ", "GT"), ("LE", "GT")):
            message += " (implication is written '->' and equivalence '<->')"
        if tok.type == "INT" and expected & _FORMULA_START and section not in _DECL_SECTIONS:
            message += (
                " (as in gr1c, a comparison names the variable first: "
                f"'x = {tok}', not '{tok} = x'; the constants are True and False)"
            )
        if section in ("ENVINIT", "SYSINIT") and tok.type in ("ALWAYS", "SEP_ALWAYS"):
            message = (
                f"'[]' is not allowed in {section}: an initial condition is a plain formula "
                "('[]' starts the conjuncts of TRANS and GOAL sections)"
            )
        if found_header and last is not None:
            line, column = _end_of(last)
        elif tok.type == "$END":
            line, column = (_end_of(last) if last is not None else (1, 1))
        else:
            line, column = tok.line, tok.column
        return SpecError(message, file, line, column, text)
    if isinstance(e, UnexpectedCharacters):
        section, _, _ = _context(text, lark, e.pos_in_stream)
        ch = text[e.pos_in_stream] if e.pos_in_stream < len(text) else ""
        where = f" in the {section} section" if section else ""
        if ch == ":":
            message = (
                f"unexpected ':'{where}; section headers are ENV:, SYS:, ENVINIT:, "
                "SYSINIT:, ENVTRANS:, SYSTRANS:, ENVGOAL:, SYSGOAL:"
            )
        else:
            message = f"unexpected character {ch!r}{where}"
        return SpecError(message, file, e.line, e.column, text)
    return SpecError(str(e), file, getattr(e, "line", 0) or 0, getattr(e, "column", 0) or 0, text)
