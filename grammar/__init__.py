"""Front end of gr1patch: gr1c spec (.spc) and edge-change (.edc) files to a typed AST.

``parse_spec``/``parse_spec_file`` read and check a specification,
``parse_edc`` reads edge changes against a spec, ``format_spec`` writes a
spec back in gr1c syntax.  Bad input raises ``SpecError``/``EdcError``
(both ``InputError``) naming file, line and column.
"""

from .ast import (
    EDGE_COMMANDS,
    SECTIONS,
    Binary,
    Cmp,
    Const,
    EdgeChange,
    EdgeChanges,
    Expr,
    InitMode,
    Nary,
    Not,
    Pos,
    Spec,
    Var,
    Variable,
    fold,
    walk,
)
from .edc import parse_edc, parse_edc_file
from .errors import Diagnostic, EdcError, InputError, SpecError
from .parser import parse_spec, parse_spec_file
from .printer import echo_lines, format_formula, format_spec

__all__ = [
    "EDGE_COMMANDS",
    "SECTIONS",
    "Binary",
    "Cmp",
    "Const",
    "Diagnostic",
    "EdcError",
    "EdgeChange",
    "EdgeChanges",
    "Expr",
    "InitMode",
    "InputError",
    "Nary",
    "Not",
    "Pos",
    "Spec",
    "SpecError",
    "Var",
    "Variable",
    "echo_lines",
    "fold",
    "format_formula",
    "format_spec",
    "parse_edc",
    "parse_edc_file",
    "parse_spec",
    "parse_spec_file",
    "walk",
]
