"""Semantic checks of a parsed specification, and assembling the ``Spec``.

Errors (``SpecError``, exit code 2), each naming section, line and column:

- no variable declared; a variable declared twice (in ENV, SYS or across);
  an empty domain ``[m,n]`` with ``m > n``;
- a duplicate ENVINIT or SYSINIT section (TRANS and GOAL sections may repeat
  and accumulate, as in gr1c);
- an undeclared variable;
- a primed variable in an INIT or GOAL section, a primed sys variable in
  ENVTRANS;
- depending on the init interpretation (FORMATS.md "Initial conditions"):
  under ``ALL_ENV_EXIST_SYS_INIT`` (default) ENVINIT may mention only env
  variables and SYSINIT only sys variables; under ``ALL_INIT`` and
  ``ONE_SIDE_INIT`` any variable may appear in either; under
  ``ONE_SIDE_INIT`` at most one of ENVINIT/SYSINIT may be non-empty;
- Booleans versus integers.  A Boolean variable is treated as having the
  domain ``[0,1]``: it may be compared with 0 or 1 (``x = 1`` means ``x``,
  ``x != 1`` means ``!x``; any comparison operator is allowed); with any
  other number the comparison is legal and constant (a warning, below), as
  FORMATS.md says of every comparison outside the domain.  An integer
  variable used bare as a formula (``y`` with ``y [0,4]``) is an error: it
  must be compared with a number;
- more than one ``<>`` goal, ``<>`` mixed with ``[]<>`` in SYSGOAL, or
  ``<>`` in ENVGOAL.

Warnings (in ``Spec.warnings``, exit code 0): a formula that mixes ``&`` and
``|`` at one level without parentheses (gr1c reads them left to right, so
``a | b & c`` is ``(a | b) & c``), and a comparison of a variable with a
number outside its domain (legal; it just evaluates accordingly, a Boolean
as 0 or 1, and the warning says to which constant).
"""

from __future__ import annotations

import operator
from dataclasses import dataclass, replace

from .ast import Cmp, Const, Expr, InitMode, Nary, Not, Pos, Spec, Var, Variable, fold, walk
from .errors import Diagnostic, SpecError, warning


@dataclass
class Section:
    """One section as parsed: its kind (``"ENV"``, ..., ``"SYSGOAL"``), the
    position of its header and of its ``;``, and its items:
    ``Variable``s for ENV/SYS, ``(pos, formula)`` for INIT and TRANS
    sections, ``(reach, formula, pos)`` for GOAL sections."""

    kind: str
    pos: Pos
    items: list
    end: Pos


def _err(message: str, pos: Pos, text: str | None) -> SpecError:
    return SpecError(message, pos.file, pos.line, pos.column, text)


def _at(pos: Pos) -> str:
    return f"line {pos.line}, column {pos.column}"


def _declare(sections: list[Section], file: str, text: str | None):
    env: list[Variable] = []
    sys: list[Variable] = []
    seen: dict[str, tuple[Variable, str]] = {}
    for sec in sections:
        if sec.kind not in ("ENV", "SYS"):
            continue
        for v in sec.items:
            if v.domain is not None and v.domain[0] > v.domain[1]:
                lo, hi = v.domain
                raise _err(
                    f"empty domain [{lo},{hi}] of '{v.name}': the lower bound must not "
                    "exceed the upper bound",
                    v.pos,
                    text,
                )
            if v.name in seen:
                first, where = seen[v.name]
                raise _err(
                    f"variable '{v.name}' is declared twice (first in {where} at {_at(first.pos)})",
                    v.pos,
                    text,
                )
            seen[v.name] = (v, sec.kind)
            (env if sec.kind == "ENV" else sys).append(v)
    if not env and not sys:
        decl = [s for s in sections if s.kind in ("ENV", "SYS")]
        pos = decl[-1].pos if decl else (sections[0].pos if sections else Pos(file, 1, 1))
        raise _err("no variables declared: declare at least one variable in ENV: or SYS:", pos, text)
    return tuple(env), tuple(sys)


def _check_formula(
    e: Expr,
    section: str,
    env_names: dict[str, Variable],
    sys_names: dict[str, Variable],
    init: InitMode,
    text: str | None,
    warnings: list[Diagnostic],
) -> None:
    # One warning per unparenthesised mix, at its outermost operator.
    reported: set[int] = set()
    for node in walk(e):
        if isinstance(node, Nary):
            if id(node) not in reported and _check_mix(node, text, warnings):
                inner = node.args[0]
                while isinstance(inner, Nary) and not inner.grouped:
                    reported.add(id(inner))
                    inner = inner.args[0]
            continue
        if not isinstance(node, (Var, Cmp)):
            continue
        name = node.name
        v = env_names.get(name) or sys_names.get(name)
        shown = name + ("'" if node.primed else "")
        if v is None:
            known = list(env_names) + list(sys_names)
            hint = ", ".join(known[:8]) + (", ..." if len(known) > 8 else "")
            raise _err(
                f"undeclared variable '{name}' in {section}; declared variables: {hint}",
                node.pos,
                text,
            )
        is_env = name in env_names
        if node.primed and section not in ("ENVTRANS", "SYSTRANS"):
            raise _err(
                f"primed variable {shown} in {section}: primes (next values) are allowed "
                "only in ENVTRANS and SYSTRANS",
                node.pos,
                text,
            )
        if node.primed and section == "ENVTRANS" and not is_env:
            raise _err(
                f"ENVTRANS may not use the next value {shown} of system variable '{name}': "
                "the environment moves first",
                node.pos,
                text,
            )
        if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
            if section == "ENVINIT" and not is_env:
                raise _err(
                    f"ENVINIT may mention only environment variables, found system variable "
                    f"'{name}' (use --init ALL_INIT to allow any variable)",
                    node.pos,
                    text,
                )
            if section == "SYSINIT" and is_env:
                raise _err(
                    f"SYSINIT may mention only system variables, found environment variable "
                    f"'{name}' (use --init ALL_INIT to allow any variable)",
                    node.pos,
                    text,
                )
        if isinstance(node, Var) and not v.is_bool:
            raise _err(
                f"'{name}' is an integer variable with domain [{v.low},{v.high}], not a "
                f"Boolean: compare it with a number, e.g. {shown}={v.low}",
                node.pos,
                text,
            )
        if isinstance(node, Cmp) and not (v.low <= node.value <= v.high):
            # Legal (FORMATS.md: it evaluates accordingly), and for a Boolean
            # as its value 0 or 1; the comparison is then the same for every
            # value of the domain, which the warning says.
            holds = _COMPARE[node.op](v.low, node.value)
            domain = "{0,1} of Boolean" if v.is_bool else f"[{v.low},{v.high}] of"
            warnings.append(
                warning(
                    f"{shown}{node.op}{node.value} compares with {node.value}, outside the "
                    f"domain {domain} '{name}': always {'true' if holds else 'false'}",
                    node.pos.file,
                    node.pos.line,
                    node.pos.column,
                    text,
                )
            )


_COMPARE = {"=": operator.eq, "!=": operator.ne, "<": operator.lt, "<=": operator.le,
            ">": operator.gt, ">=": operator.ge}


def _check_mix(node: Nary, text: str | None, warnings: list[Diagnostic]) -> bool:
    """Warn (and return True) if ``node`` mixes ``&`` and ``|`` unparenthesised."""
    # The parser puts an unparenthesised chain of the other operator only in
    # the first operand: `a | b & c` is Nary('&', (Nary('|', (a, b)), c)).
    first = node.args[0]
    if isinstance(first, Nary) and first.op != node.op and not first.grouped:
        from .printer import format_formula

        shown = format_formula(node)
        how = f": read as {shown}" if len(shown) <= 100 else ""
        warnings.append(
            warning(
                f"'&' and '|' mixed without parentheses; gr1c reads them left to right on "
                f"one level, so 'a | b & c' is '(a | b) & c'{how}",
                node.pos.file,
                node.pos.line,
                node.pos.column,
                text,
            )
        )
        return True
    return False


def _caps_as_variables(sections: list[Section], names: set[str]) -> None:
    """In place: ``TRUE``/``FALSE`` written as constants name the declared
    variables ``names`` instead, as in gr1c (which has no such constants)."""

    def leaf(x: Expr) -> Expr:
        if isinstance(x, Const) and x.spelling in names:
            return Var(x.spelling, False, x.pos)
        return x

    def node(x: Expr, args: list[Expr]) -> Expr:
        if isinstance(x, Not):
            return replace(x, arg=args[0])
        if isinstance(x, Nary):
            return replace(x, args=tuple(args))
        return replace(x, left=args[0], right=args[1])

    for sec in sections:
        if sec.kind in ("ENVINIT", "SYSINIT", "ENVTRANS", "SYSTRANS"):
            sec.items = [(pos, fold(f, leaf, node)) for pos, f in sec.items]
        elif sec.kind in ("ENVGOAL", "SYSGOAL"):
            sec.items = [(reach, fold(f, leaf, node), pos) for reach, f, pos in sec.items]


def build_spec(
    sections: list[Section],
    file: str = "<string>",
    text: str | None = None,
    init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT,
) -> Spec:
    """Check the parsed sections and assemble them into a ``Spec``."""
    env_vars, sys_vars = _declare(sections, file, text)
    env_names = {v.name: v for v in env_vars}
    sys_names = {v.name: v for v in sys_vars}
    caps = {n for n in ("TRUE", "FALSE") if n in env_names or n in sys_names}
    if caps:
        _caps_as_variables(sections, caps)
    warnings: list[Diagnostic] = []
    inits: dict[str, Section] = {}
    trans: dict[str, list[Expr]] = {"ENVTRANS": [], "SYSTRANS": []}
    goals: dict[str, list[Expr]] = {"ENVGOAL": [], "SYSGOAL": []}
    reach_pos: Pos | None = None
    live_pos: Pos | None = None
    section_pos: dict[str, Pos] = {}
    for sec in sections:
        section_pos.setdefault(sec.kind, sec.pos)
        if sec.kind in ("ENVINIT", "SYSINIT"):
            if sec.kind in inits:
                first = inits[sec.kind].pos
                raise _err(
                    f"second {sec.kind} section ({sec.kind} may appear only once; the first is "
                    f"at {_at(first)})",
                    sec.pos,
                    text,
                )
            inits[sec.kind] = sec
            for _, f in sec.items:
                _check_formula(f, sec.kind, env_names, sys_names, init, text, warnings)
        elif sec.kind in trans:
            for _, f in sec.items:
                _check_formula(f, sec.kind, env_names, sys_names, init, text, warnings)
                trans[sec.kind].append(f)
        elif sec.kind in goals:
            for reach, f, pos in sec.items:
                if reach and sec.kind == "ENVGOAL":
                    raise _err(
                        "ENVGOAL goals are written '[]<> f'; '<> f' (reach once) is allowed "
                        "only in SYSGOAL",
                        pos,
                        text,
                    )
                if sec.kind == "SYSGOAL":
                    if reach and reach_pos is not None:
                        raise _err(
                            f"more than one '<>' goal (the first is at {_at(reach_pos)}): a "
                            "reachability game has at most one goal 'SYSGOAL: <> f;'",
                            pos,
                            text,
                        )
                    if (reach and live_pos is not None) or (not reach and reach_pos is not None):
                        other = live_pos if reach else reach_pos
                        raise _err(
                            f"'<>' and '[]<>' goals mixed in SYSGOAL (the other kind is at "
                            f"{_at(other)}): use either one '<> f' or only '[]<> f' goals",
                            pos,
                            text,
                        )
                    if reach:
                        reach_pos = pos
                    else:
                        live_pos = pos
                _check_formula(f, sec.kind, env_names, sys_names, init, text, warnings)
                goals[sec.kind].append(f)

    def init_formula(kind: str) -> Expr | None:
        sec = inits.get(kind)
        return sec.items[0][1] if sec is not None and sec.items else None

    env_init, sys_init = init_formula("ENVINIT"), init_formula("SYSINIT")
    if init is InitMode.ONE_SIDE_INIT and env_init is not None and sys_init is not None:
        raise _err(
            "under --init ONE_SIDE_INIT at most one of ENVINIT and SYSINIT may be non-empty, "
            f"but ENVINIT (at {_at(inits['ENVINIT'].pos)}) and SYSINIT both are",
            inits["SYSINIT"].pos,
            text,
        )
    warnings.sort(key=lambda d: (d.line, d.column))
    return Spec(
        env_vars=env_vars,
        sys_vars=sys_vars,
        env_init=env_init,
        sys_init=sys_init,
        env_trans=tuple(trans["ENVTRANS"]),
        sys_trans=tuple(trans["SYSTRANS"]),
        env_goals=tuple(goals["ENVGOAL"]),
        sys_goals=tuple(goals["SYSGOAL"]),
        reach=reach_pos is not None,
        file=file,
        section_pos=section_pos,
        warnings=tuple(warnings),
    )
