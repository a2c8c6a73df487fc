"""Typed AST of gr1c specifications (.spc) and edge changes (.edc).

Every node is a frozen dataclass carrying its source position.  Positions do
not take part in equality, so ``parse(print(spec)) == spec`` compares meaning
and shape, not layout.  Conjunctions and disjunctions are n-ary (``Nary``):
gr1c puts ``&`` and ``|`` on one left-associative level, so a long chain of
one operator is a flat tuple and the compiler can fold it without recursion.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass, field
from typing import Callable, Iterator, TypeVar, Union


@dataclass(frozen=True)
class Pos:
    """A place in a source file (1-based line and column)."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


NOWHERE = Pos("<generated>", 0, 0)


def _pos() -> Pos:
    return field(default=NOWHERE, compare=False, repr=False)


@dataclass(frozen=True)
class Const:
    """``True`` or ``False``.  ``spelling`` is ``"TRUE"``/``"FALSE"`` when
    written so (other tools' spelling): gr1c reads those as names, so a
    spec that declares such a variable means the variable (``grammar.checks``)."""

    value: bool
    pos: Pos = _pos()
    spelling: str = field(default="", compare=False, repr=False)


@dataclass(frozen=True)
class Var:
    """A Boolean variable used as a formula, ``x`` or ``x'``."""

    name: str
    primed: bool = False
    pos: Pos = _pos()


CMP_OPS = ("=", "!=", "<", "<=", ">", ">=")


@dataclass(frozen=True)
class Cmp:
    """A variable (maybe primed) compared with a number: ``x' <= 3``."""

    name: str
    primed: bool
    op: str
    value: int
    pos: Pos = _pos()


@dataclass(frozen=True)
class Not:
    arg: "Expr"
    pos: Pos = _pos()


@dataclass(frozen=True)
class Nary:
    """``&`` or ``|`` over two or more operands, in source order."""

    op: str
    args: tuple["Expr", ...]
    pos: Pos = _pos()
    # True when the source wrote this node inside parentheses; used only to
    # warn about unparenthesised mixes of & and |.
    grouped: bool = field(default=False, compare=False, repr=False)


@dataclass(frozen=True)
class Binary:
    """``->`` or ``<->`` (left-associative, as in gr1c)."""

    op: str
    left: "Expr"
    right: "Expr"
    pos: Pos = _pos()


Expr = Union[Const, Var, Cmp, Not, Nary, Binary]


def children(e: Expr) -> tuple[Expr, ...]:
    if isinstance(e, Not):
        return (e.arg,)
    if isinstance(e, Nary):
        return e.args
    if isinstance(e, Binary):
        return (e.left, e.right)
    return ()


T = TypeVar("T")


def fold(e: Expr, leaf: Callable[[Expr], T], node: Callable[[Expr, list[T]], T]) -> T:
    """Post-order fold of an expression without Python recursion.

    ``leaf(e)`` handles Const/Var/Cmp; ``node(e, results)`` handles an inner
    node given its children's results in order.  Parenthesis nesting of any
    depth is fine: the stack is explicit.
    """
    stack: list[tuple[Expr, bool]] = [(e, False)]
    results: list[T] = []
    while stack:
        cur, expanded = stack.pop()
        kids = children(cur)
        if not kids:
            results.append(leaf(cur))
        elif expanded:
            n = len(kids)
            args = results[-n:]
            del results[-n:]
            results.append(node(cur, args))
        else:
            stack.append((cur, True))
            for k in reversed(kids):
                stack.append((k, False))
    return results[0]


def walk(e: Expr) -> Iterator[Expr]:
    """Every node of ``e`` (pre-order, iterative)."""
    stack = [e]
    while stack:
        cur = stack.pop()
        yield cur
        stack.extend(reversed(children(cur)))


@dataclass(frozen=True)
class Variable:
    """A declared variable: Boolean (``domain is None``) or integer ``[lo, hi]``."""

    name: str
    domain: tuple[int, int] | None = None
    pos: Pos = _pos()

    @property
    def is_bool(self) -> bool:
        return self.domain is None

    @property
    def low(self) -> int:
        return 0 if self.domain is None else self.domain[0]

    @property
    def high(self) -> int:
        return 1 if self.domain is None else self.domain[1]

    @property
    def nbits(self) -> int:
        """Bits of the binary encoding of ``value - low``: at least one."""
        return max(1, (self.high - self.low).bit_length())

    def values(self) -> range:
        return range(self.low, self.high + 1)


class InitMode(str, enum.Enum):
    """gr1c's interpretations of the initial conditions (``--init``)."""

    ALL_ENV_EXIST_SYS_INIT = "ALL_ENV_EXIST_SYS_INIT"
    ALL_INIT = "ALL_INIT"
    ONE_SIDE_INIT = "ONE_SIDE_INIT"

    @classmethod
    def parse(cls, text: str) -> "InitMode":
        """Case-insensitive lookup; raises ValueError naming the choices."""
        key = text.strip().upper()
        for m in cls:
            if m.value == key:
                return m
        raise ValueError(
            f"unknown init interpretation {text!r}; expected one of "
            + ", ".join(m.value for m in cls)
        )


SECTIONS = ("ENVINIT", "SYSINIT", "ENVTRANS", "SYSTRANS", "ENVGOAL", "SYSGOAL")


@dataclass(frozen=True)
class Spec:
    """A GR(1) specification as written (before any compilation).

    ``env_init``/``sys_init`` are single formulas (``None`` when omitted or
    empty, meaning True).  TRANS and GOAL sections are tuples of conjuncts in
    source order (repeated sections appended).  An empty ``sys_goals`` means
    one goal ``[]<>True`` for GR(1) games; ``reach`` marks gr1c's
    reachability form ``SYSGOAL: <> f;`` (then ``sys_goals`` has at most one
    element and an empty tuple means "block the environment").
    """

    env_vars: tuple[Variable, ...] = ()
    sys_vars: tuple[Variable, ...] = ()
    env_init: Expr | None = None
    sys_init: Expr | None = None
    env_trans: tuple[Expr, ...] = ()
    sys_trans: tuple[Expr, ...] = ()
    env_goals: tuple[Expr, ...] = ()
    sys_goals: tuple[Expr, ...] = ()
    reach: bool = False
    file: str = field(default="<string>", compare=False)
    # Positions of section headers, for messages about whole sections.
    section_pos: dict[str, Pos] = field(default_factory=dict, compare=False, repr=False)
    # Warnings found while parsing and checking (see grammar.checks).
    warnings: tuple = field(default=(), compare=False, repr=False)

    @property
    def variables(self) -> tuple[Variable, ...]:
        """All variables, ENV first then SYS, in declaration order."""
        return self.env_vars + self.sys_vars

    def variable(self, name: str) -> Variable | None:
        for v in self.variables:
            if v.name == name:
                return v
        return None

    def is_env(self, name: str) -> bool:
        return any(v.name == name for v in self.env_vars)


EDGE_COMMANDS = ("restrict", "relax", "blocksys", "blockenv")


@dataclass(frozen=True)
class EdgeChange:
    """One command of an .edc file.

    ``restrict``/``relax``: ``source`` is a complete state; ``target`` holds
    either only ENV values (``env_move``: an environment edge) or a complete
    state (a system edge).  ``blocksys``/``blockenv``: ``source`` is None and
    ``target`` holds the SYS (resp. ENV) values that may never be entered.
    """

    command: str
    source: tuple[int, ...] | None
    target: tuple[int, ...]
    env_move: bool
    pos: Pos = _pos()


@dataclass(frozen=True)
class EdgeChanges:
    """A parsed .edc file: the neighbourhood N (complete states) and commands."""

    neighbourhood: tuple[tuple[int, ...], ...]
    changes: tuple[EdgeChange, ...]
    file: str = field(default="<string>", compare=False)
    #: Diagnostics (``grammar.errors.Diagnostic``) of legal but suspicious
    #: commands; printed by ``gr1patch patch``.
    warnings: tuple = field(default=(), compare=False)
