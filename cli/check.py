"""The ``gr1patch check`` command: parse and check a spec, print a summary."""

from __future__ import annotations

import json

import click

from gr1patch.grammar import EdgeChanges, InitMode, Spec, echo_lines, parse_edc, parse_spec

from .common import echo_warnings, guarded, init_option, read_input


def _plural(n: int, word: str) -> str:
    return f"{n} {word}" + ("" if n == 1 else "s")


def summary(spec: Spec) -> dict:
    """The machine-readable summary printed by ``check --json``."""
    variables = [
        {
            "name": v.name,
            "side": side,
            "domain": "boolean" if v.is_bool else [v.low, v.high],
            "bits": v.nbits,
        }
        for side, vs in (("env", spec.env_vars), ("sys", spec.sys_vars))
        for v in vs
    ]
    return {
        "file": spec.file,
        "variables": variables,
        "bits": sum(v.nbits for v in spec.variables),
        "sections": {
            "ENVINIT": 0 if spec.env_init is None else 1,
            "SYSINIT": 0 if spec.sys_init is None else 1,
            "ENVTRANS": len(spec.env_trans),
            "SYSTRANS": len(spec.sys_trans),
            "ENVGOAL": len(spec.env_goals),
            "SYSGOAL": len(spec.sys_goals),
        },
        "reach": spec.reach,
        "warnings": [
            {"line": w.line, "column": w.column, "message": w.message} for w in spec.warnings
        ],
    }


def summary_text(spec: Spec) -> str:
    """The human summary printed by ``check``."""
    bits = sum(v.nbits for v in spec.variables)
    lines = [
        f"{spec.file}: {_plural(len(spec.variables), 'variable')} "
        f"({len(spec.env_vars)} env, {len(spec.sys_vars)} sys), {_plural(bits, 'bit')}"
    ]
    width = max(len(v.name) for v in spec.variables)
    for side, vs in (("env", spec.env_vars), ("sys", spec.sys_vars)):
        for v in vs:
            dom = "boolean" if v.is_bool else f"[{v.low},{v.high}]"
            lines.append(f"  {side} {v.name:<{width}}  {dom:<12} {_plural(v.nbits, 'bit')}")
    for name, f in (("ENVINIT", spec.env_init), ("SYSINIT", spec.sys_init)):
        lines.append(f"{name + ':':<10}{'empty (True)' if f is None else '1 formula'}")
    for name, conj in (("ENVTRANS", spec.env_trans), ("SYSTRANS", spec.sys_trans)):
        lines.append(f"{name + ':':<10}{_plural(len(conj), 'conjunct') if conj else 'empty (True)'}")
    lines.append(f"{'ENVGOAL:':<10}{_plural(len(spec.env_goals), 'goal')}")
    if spec.reach:
        sysgoal = "1 goal (reachability game: <> f)"
    elif spec.sys_goals:
        sysgoal = _plural(len(spec.sys_goals), "goal")
    else:
        sysgoal = "0 goals (one goal []<>True; for gr1patch rg: block the environment)"
    lines.append(f"{'SYSGOAL:':<10}{sysgoal}")
    if spec.warnings:
        lines.append(_plural(len(spec.warnings), "warning"))
    return "\n".join(lines)


@click.command()
@click.argument("spec_file", metavar="SPEC")
@click.option("--echo", is_flag=True, help="Print every formula fully parenthesised, one per line.")
@click.option("--json", "as_json", is_flag=True, help="Print a machine-readable summary.")
@click.option(
    "--edc",
    "edc_file",
    metavar="CHANGES.edc",
    default=None,
    help="Also check an edge-change file against SPEC.",
)
@init_option
@guarded
def check(spec_file: str, echo: bool, as_json: bool, edc_file: str | None, init: InitMode) -> None:
    """Parse and check SPEC (a gr1c .spc file, or - for standard input).

    Prints a summary (variables, bits, conjuncts per section, goals) and
    warnings (on standard error).  Exit 0 if the spec is valid, 2 if not.
    """
    text, name = read_input(spec_file)
    spec = parse_spec(text, name, init)
    changes = None
    if edc_file is not None:
        edc_text, edc_name = read_input(edc_file)
        changes = parse_edc(edc_text, spec, edc_name)
    echo_warnings(spec.warnings)
    if as_json:
        data = summary(spec)
        if echo:
            data["formulas"] = echo_lines(spec)
        if changes is not None:
            data["edc"] = {
                "file": changes.file,
                "neighbourhood": len(changes.neighbourhood),
                "commands": [c.command for c in changes.changes],
            }
        click.echo(json.dumps(data, indent=2))
        return
    if echo:
        for line in echo_lines(spec):
            click.echo(line)
    else:
        click.echo(summary_text(spec))
    if changes is not None:
        click.echo(_edc_text(changes))


def _edc_text(changes: EdgeChanges) -> str:
    counts: dict[str, int] = {}
    for c in changes.changes:
        counts[c.command] = counts.get(c.command, 0) + 1
    detail = ", ".join(f"{n} {cmd}" for cmd, n in counts.items()) or "no commands"
    return (
        f"{changes.file}: {_plural(len(changes.neighbourhood), 'neighbourhood state')}, "
        f"{detail}"
    )
