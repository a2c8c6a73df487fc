"""Diagnostics for people: errors and warnings that name file, line, column.

Every problem with user input (spec, edc, strategy file) is raised as an
``InputError`` (or a subclass); the CLI turns it into exit code 2 and the
text of ``InputError.format()``:

    spec.spc:3:14: error: expected ';' to end the SYSTRANS section, found 'SYSGOAL:'
      SYSTRANS: [] x
                   ^
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Diagnostic:
    """One message about a place in a file (``line``/``column`` 0 = unknown)."""

    severity: str  # "error" or "warning"
    message: str
    file: str
    line: int = 0
    column: int = 0
    source_line: str | None = None

    def format(self) -> str:
        where = self.file
        if self.line:
            where += f":{self.line}"
            if self.column:
                where += f":{self.column}"
        text = f"{where}: {self.severity}: {self.message}"
        if self.source_line is not None and self.line:
            src, caret = excerpt(self.source_line.rstrip("\r\n").replace("\t", " "), self.column)
            text += f"\n  {src}"
            if caret:
                text += "\n  " + " " * (caret - 1) + "^"
        return text


#: Longest source line shown whole under a message; a longer one (a
#: generated spec may hold a whole section on one line) is cut to this many
#: characters around the column.
EXCERPT_WIDTH = 100


def excerpt(src: str, column: int) -> tuple[str, int]:
    """(the part of ``src`` to show, the caret's column in it): ``src`` itself
    when short, else a window around ``column`` with ``...`` where it is cut."""
    if len(src) <= EXCERPT_WIDTH:
        return src, column
    start = 0
    if column:
        start = max(0, min(column - 1 - EXCERPT_WIDTH // 2, len(src) - EXCERPT_WIDTH))
    end = start + EXCERPT_WIDTH
    shown = src[start:end]
    if end < len(src):
        shown += "..."
    if start:
        return "..." + shown, column - start + 3 if column else 0
    return shown, column


def source_line(text: str | None, line: int) -> str | None:
    """Line ``line`` (1-based) of ``text``, or None.  Lines end at ``\n``
    only, as the parsers count them (``splitlines`` would also cut at a form
    feed, which a spec may hold as a blank)."""
    if text is None or line < 1:
        return None
    lines = text.split("\n")
    return lines[line - 1] if line <= len(lines) else None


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
        self.diagnostic = Diagnostic(
            "error", message, file, line, column, source_line(text, line)
        )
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
    return Diagnostic("warning", message, file, line, column, source_line(text, line))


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
