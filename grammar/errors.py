"""Diagnostics for people: errors and warnings that name file, line, column.

Every problem with user input (spec, edc, strategy file) is raised as an
``InputError`` (or a subclass); the CLI turns it into exit code 2 and the
text of ``InputError.format()``:

    spec.spc:3:14: error: expected ';' to end the SYSTRANS section, found 'SYSGOAL:'
      SYSTRANS: [] x
                   ^
"""

from __future__ import annotations

import functools
from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One message about a place in a file (``line``/``column`` 0 = unknown).

    ``excerpt`` is what is shown of the source line under the message (the
    line itself, or the part of a long one around ``column``) and ``caret``
    the caret's column in it (0: none).  Only that part is kept: a generated
    spec on one 1 MB line may get tens of thousands of warnings."""

    severity: str  # "error" or "warning"
    message: str
    file: str
    line: int = 0
    column: int = 0
    excerpt: str | None = None
    caret: int = 0

    def format(self) -> str:
        where = self.file
        if self.line:
            where += f":{self.line}"
            if self.column:
                where += f":{self.column}"
        text = f"{where}: {self.severity}: {self.message}"
        if self.excerpt is not None and self.line:
            text += f"\n  {self.excerpt}"
            if self.caret:
                text += "\n  " + " " * (self.caret - 1) + "^"
        return text


def diagnostic(severity: str, message: str, file: str, line: int = 0, column: int = 0,
               text: str | None = None) -> Diagnostic:
    """A ``Diagnostic`` with the excerpt of line ``line`` of ``text``."""
    span = _line_span(text, line)
    if span is None:
        return Diagnostic(severity, message, file, line, column)
    shown, caret = _excerpt(text, *span, column)
    return Diagnostic(severity, message, file, line, column, shown, caret)


#: Longest source line shown whole under a message; a longer one (a
#: generated spec may hold a whole section on one line) is cut to this many
#: characters around the column.
EXCERPT_WIDTH = 100


#: How an excerpt shows the blanks tab, vertical tab and form feed (a
#: space) and the other control characters (a "?": a NUL byte or an escape
#: sequence written raw to a terminal would garble the message; one
#: character each keeps the caret in its column).
_SHOWN = {c: "?" for c in [*range(32), 127]} | {ord(c): " " for c in "\t\v\f"}


def _excerpt(text: str, start: int, end: int, column: int) -> tuple[str, int]:
    """(the part of line ``text[start:end]`` to show, the caret's column in
    it): the line itself when short, else a window around ``column`` with
    ``...`` where it is cut.  Only the window is copied."""
    while end > start and text[end - 1] == "\r":
        end -= 1
    if end - start <= EXCERPT_WIDTH:
        return text[start:end].translate(_SHOWN), column
    cut = 0
    if column:
        cut = max(0, min(column - 1 - EXCERPT_WIDTH // 2, end - start - EXCERPT_WIDTH))
    shown = text[start + cut:start + cut + EXCERPT_WIDTH].translate(_SHOWN)
    if start + cut + EXCERPT_WIDTH < end:
        shown += "..."
    if cut:
        return "..." + shown, column - cut + 3 if column else 0
    return shown, column


def _line_span(text: str | None, line: int) -> tuple[int, int] | None:
    """(start, end) of line ``line`` (1-based) of ``text``, or None.  Lines
    end at ``\n`` only, as the parsers count them (``splitlines`` would also
    cut at a form feed, which a spec may hold as a blank)."""
    if text is None or line < 1:
        return None
    starts = _line_starts(text)
    if line > len(starts):
        return None
    return starts[line - 1], starts[line] - 1 if line < len(starts) else len(text)


@functools.lru_cache(maxsize=4)
def _line_starts(text: str) -> tuple[int, ...]:
    """The offsets where the lines of ``text`` start (one warning per
    comparison of a large spec must not split the whole text each time)."""
    starts = [0]
    i = text.find("\n")
    while i >= 0:
        starts.append(i + 1)
        i = text.find("\n", i + 1)
    return tuple(starts)


class InputError(Exception):
    """Bad user input; carries a ``Diagnostic``.  Exit code 2 in the CLI."""

    def __init__(
        self,
        message: str,
        file: str = "<input>",
        line: int = 0,
        column: int = 0,
        text: str | None = None,
    ):
        self.diagnostic = diagnostic("error", message, file, line, column, text)
        super().__init__(self.diagnostic.format())

    @property
    def message(self) -> str:
        return self.diagnostic.message

    @property
    def file(self) -> str:
        return self.diagnostic.file

    @property
    def line(self) -> int:
        return self.diagnostic.line

    @property
    def column(self) -> int:
        return self.diagnostic.column

    def format(self) -> str:
        return self.diagnostic.format()


class SpecError(InputError):
    """A syntax or semantic error in a .spc file."""


class EdcError(InputError):
    """An error in an .edc (edge change) file."""


def warning(message: str, file: str, line: int = 0, column: int = 0, text: str | None = None) -> Diagnostic:
    return diagnostic("warning", message, file, line, column, text)


def decode_text(data: bytes, file: str, error: type = None) -> str:
    """The UTF-8 text of a file's bytes, a leading byte-order mark dropped;
    ``error`` (``InputError`` by default) at the first byte that is not
    UTF-8, with its line and column, so that a file and the same bytes on
    standard input get the same answer."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        body, at = e.object, e.start  # (after the BOM, if any)
        line_start = body.rfind(b"\n", 0, at) + 1
        line = body.count(b"\n", 0, at) + 1
        column = len(body[line_start:at].decode("utf-8", "replace")) + 1
        raise (error or InputError)(
            f"byte 0x{body[at]:02x} is not UTF-8: the input must be UTF-8 text",
            file, line, column, body.decode("utf-8", "replace"),
        ) from None
