"""Write a ``Spec`` back as gr1c text, every operator application in parentheses.

``parse_spec(format_spec(spec)) == spec`` holds for every spec the parser
produces (and for any well-formed AST): parenthesising every ``!``, ``&``,
``|``, ``->`` and ``<->`` leaves nothing to precedence.  ``echo_lines`` gives
one fully parenthesised formula per line, as gr1c's ``-p`` option echoes
them, so users can see how precedence was read.
"""

from __future__ import annotations

from .ast import Binary, Cmp, Const, Expr, Nary, Not, Spec, Var, Variable, fold


def _leaf(e: Expr) -> str:
    if isinstance(e, Const):
        return "True" if e.value else "False"
    if isinstance(e, Var):
        return e.name + ("'" if e.primed else "")
    if isinstance(e, Cmp):
        return f"{e.name}{chr(39) if e.primed else ''}{e.op}{e.value}"
    raise TypeError(f"not a formula leaf: {e!r}")


def _node(e: Expr, args: list[str]) -> str:
    if isinstance(e, Not):
        return f"(!{args[0]})"
    if isinstance(e, Nary):
        return "(" + f" {e.op} ".join(args) + ")"
    if isinstance(e, Binary):
        return f"({args[0]} {e.op} {args[1]})"
    raise TypeError(f"not a formula: {e!r}")


def format_formula(e: Expr) -> str:
    """``e`` in gr1c syntax with every operator application parenthesised."""
    return fold(e, _leaf, _node)


def _decl(v: Variable) -> str:
    return v.name if v.domain is None else f"{v.name} [{v.low},{v.high}]"


def _conjuncts(prefix: str, formulas: tuple[Expr, ...]) -> str:
    return "\n  & ".join(prefix + format_formula(f) for f in formulas)


def format_spec(spec: Spec) -> str:
    """The whole specification as gr1c text (every section written out)."""
    goal = "<>" if spec.reach else "[]<>"
    lines = [
        "ENV: " + " ".join(_decl(v) for v in spec.env_vars) + ";",
        "SYS: " + " ".join(_decl(v) for v in spec.sys_vars) + ";",
        "",
        "ENVINIT: " + ("" if spec.env_init is None else format_formula(spec.env_init)) + ";",
        "ENVTRANS:\n    " + _conjuncts("[]", spec.env_trans) + ";",
        "ENVGOAL:\n    " + _conjuncts("[]<>", spec.env_goals) + ";",
        "",
        "SYSINIT: " + ("" if spec.sys_init is None else format_formula(spec.sys_init)) + ";",
        "SYSTRANS:\n    " + _conjuncts("[]", spec.sys_trans) + ";",
        "SYSGOAL:\n    " + _conjuncts(goal, spec.sys_goals) + ";",
    ]
    return "\n".join(lines) + "\n"


def echo_lines(spec: Spec) -> list[str]:
    """One line per formula, ``SECTION: formula``, fully parenthesised."""
    out: list[str] = []
    if spec.env_init is not None:
        out.append("ENVINIT: " + format_formula(spec.env_init))
    if spec.sys_init is not None:
        out.append("SYSINIT: " + format_formula(spec.sys_init))
    out += ["ENVTRANS: []" + format_formula(f) for f in spec.env_trans]
    out += ["SYSTRANS: []" + format_formula(f) for f in spec.sys_trans]
    out += ["ENVGOAL: []<>" + format_formula(f) for f in spec.env_goals]
    goal = "<>" if spec.reach else "[]<>"
    out += [f"SYSGOAL: {goal}" + format_formula(f) for f in spec.sys_goals]
    return out
