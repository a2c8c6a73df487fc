"""Shared CLI plumbing: exit codes, error reporting, atomic output, options."""

from __future__ import annotations

import functools
import os
import sys
import tempfile
import time
from pathlib import Path
from typing import Callable

import click

from gr1patch.grammar.ast import InitMode
from gr1patch.grammar.errors import InputError, decode_text
from gr1patch.solver.automaton import changed_nodes
from gr1patch.solver.formats import write_dot

# gr1c's exit codes, so scripts written for gr1c keep working.
EXIT_OK = 0
EXIT_NEGATIVE = 1
EXIT_BAD_INPUT = 2
EXIT_UNREALIZABLE = 3


def guarded(fn: Callable) -> Callable:
    """Turn InputError into its message and exit code 2, never a traceback."""

    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        try:
            return fn(*args, **kwargs)
        except InputError as e:
            click.echo(e.format(), err=True)
            sys.exit(EXIT_BAD_INPUT)
        except OSError as e:
            name = getattr(e, "filename", None)
            where = f"{name}: " if name else ""
            click.echo(f"gr1patch: error: {where}{e.strerror or e}", err=True)
            sys.exit(EXIT_BAD_INPUT)

    return wrapper


#: Spec warnings printed in full before the rest are counted in one line.
WARNINGS_SHOWN = 20


def echo_warnings(warnings, all_in: str = " (gr1patch check --json lists them all)") -> None:
    """A spec's (or ``.edc``'s) warnings on standard error, the first
    ``WARNINGS_SHOWN`` in full (a generated spec can have tens of
    thousands); ``all_in`` says where the rest can be read."""
    for w in warnings[:WARNINGS_SHOWN]:
        click.echo(w.format(), err=True)
    if len(warnings) > WARNINGS_SHOWN:
        rest = len(warnings) - WARNINGS_SHOWN
        click.echo(f"{warnings[0].file}: warning: {rest:,} more warning{'s' if rest > 1 else ''} not shown"
                   + all_in, err=True)


def read_input(path: str) -> tuple[str, str]:
    """(text, display name) of a file argument; ``-`` is standard input."""
    if path == "-":
        return decode_text(sys.stdin.buffer.read(), "<stdin>"), "<stdin>"
    return decode_text(Path(path).read_bytes(), path), path


def check_output_path(path: str | None) -> None:
    """Raise InputError, naming ``path``, when ``write_output`` could not
    write there: commands call it before their work, so that a typo in an
    output path costs nothing and leaves nothing behind."""
    if path is None or path == "-":
        return
    if path == "":
        raise InputError("cannot write the output: the file name is empty", "gr1patch")
    target = Path(path)
    if target.is_dir():
        raise InputError("cannot write the output: it is a directory", path)
    if path.endswith(("/", os.sep)):  # (Path drops the slash: it would become a file's name)
        raise InputError("cannot write the output: the name ends with '/' (a directory's); "
                         "expected a file name", path)
    directory = target.parent if str(target.parent) else Path(".")
    if directory.exists() and not directory.is_dir():
        raise InputError(f"cannot write the output: {str(directory)!r} is not a directory", path)
    if not directory.is_dir():
        raise InputError(f"cannot write the output: directory {str(directory)!r} does not exist", path)


def write_output(text: str | bytes, path: str | None) -> None:
    """Write ``text`` to ``path`` atomically (temp file + rename), or stdout."""
    write_outputs([(text, path)])


def write_outputs(outputs: list[tuple[str | bytes, str | None]]) -> None:
    """Write several outputs of one result, all or none: every path is
    checked and every file written to a temp file before the first rename,
    so that a failure leaves no output beside a missing one.  A path of
    None or ``-`` is standard output, written last."""
    for _, path in outputs:
        check_output_path(path)
    stdout = [data for data, path in outputs if path is None or path == "-"]
    files = [(_bytes(data), Path(path)) for data, path in outputs if path is not None and path != "-"]
    # A device or pipe (e.g. /dev/stdout) is written through, never replaced.
    devices = [(data, target) for data, target in files if target.exists() and not target.is_file()]
    regular = [(data, target) for data, target in files if not target.exists() or target.is_file()]
    temps: list[tuple[str, Path]] = []
    target: Path | None = None
    try:
        for data, target in regular:
            directory = target.parent if str(target.parent) else Path(".")
            fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=directory)
            temps.append((tmp, target))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            # mkstemp creates 0600; give the file the permissions open() would.
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o666 & ~umask)
        for tmp, target in temps:
            os.replace(tmp, target)
    except BaseException as e:
        for tmp, _ in temps:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        if isinstance(e, OSError) and target is not None:
            # (named after the output, not the temp file beside it)
            raise InputError(f"cannot write the output: {e.strerror or e}", str(target)) from None
        raise
    for data, target in devices:
        try:
            with open(target, "wb") as f:
                f.write(data)
        except OSError as e:
            raise InputError(f"cannot write the output: {e.strerror or e}", str(target)) from None
    for data in stdout:
        click.echo(data, nl=isinstance(data, str) and not data.endswith("\n"))


def _bytes(data: str | bytes) -> bytes:
    return data if isinstance(data, bytes) else data.encode("utf-8")


class InitModeType(click.ParamType):
    """``--init`` value, case-insensitive, gr1c's names."""

    name = "init"

    def convert(self, value, param, ctx):
        if isinstance(value, InitMode):
            return value
        try:
            return InitMode.parse(value)
        except ValueError as e:
            self.fail(str(e), param, ctx)


init_option = click.option(
    "--init",
    "init",
    type=InitModeType(),
    default="ALL_ENV_EXIST_SYS_INIT",
    show_default=True,
    help="Interpretation of ENVINIT/SYSINIT: ALL_ENV_EXIST_SYS_INIT, ALL_INIT or ONE_SIDE_INIT.",
)

bdd_option = click.option(
    "--bdd",
    "bdd",
    type=click.Choice(["cudd", "autoref"], case_sensitive=False),
    default=None,
    envvar="GR1PATCH_BDD",
    help="BDD backend (default: cudd when importable, else autoref; env GR1PATCH_BDD).",
)


def _set_reorder(ctx, param, value):
    # compile_spec reads GR1PATCH_REORDER when no explicit choice is passed,
    # so the option reaches every compilation the command makes.
    if value is not None:
        os.environ["GR1PATCH_REORDER"] = value.lower()
    return value


reorder_option = click.option(
    "--reorder",
    type=click.Choice(["auto", "on", "off"], case_sensitive=False),
    default=None,
    envvar="GR1PATCH_REORDER",
    expose_value=False,
    callback=_set_reorder,
    help="CUDD variable reordering while compiling: auto (sift once, keep the order if the "
    "transition relations shrink 4x; if a BDD passes 100,000 nodes while compiling, start over in the "
    "variables' order of appearance; default), on (dynamic reordering), off (declared order).",
)


def game_kind_error(spec, text: str, reach: bool, why: str | None = None) -> InputError | None:
    """A reachability goal ``<> f`` is for ``rg`` only, ``[]<>`` goals for
    the GR(1) commands; an empty SYSGOAL suits both.  ``why``: what asks
    for a reachability game, if not the ``rg`` command."""
    if spec.reach == reach or not spec.sys_goals:
        return None
    pos = spec.sys_goals[0].pos
    if reach and why is not None:
        message = f"{why}, but SYSGOAL has '[]<>' goals (a GR(1) game)"
    elif reach:
        message = ("gr1patch rg solves reachability games: SYSGOAL must be one goal '<> f' "
                   "(or empty), found a '[]<>' goal (GR(1): use gr1patch synth)")
    else:
        message = ("this is a reachability game (SYSGOAL: <> f): solve it with gr1patch rg; "
                   "this command needs '[]<>' goals")
    return InputError(message, spec.file, pos.line, pos.column, text)


class Progress:
    """A status line on stderr for long work, only when stderr is a terminal.

    Called with a message maker (``fixpoint.Stats.progress``); draws
    nothing in the first second (quick commands stay quiet), then redraws
    in place at most four times a second.  Use it as a context manager:
    leaving clears the line, so that what follows (``-v`` logs, errors)
    starts clean.
    """

    DELAY = 1.0
    INTERVAL = 0.25

    def __init__(self, stream=None, clock: Callable[[], float] = time.monotonic):
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = bool(getattr(self.stream, "isatty", lambda: False)())
        self.clock = clock
        self.start = clock()
        self.last = None
        self.drawn = False

    def __call__(self, message: Callable[[], str]) -> None:
        if not self.enabled:
            return
        now = self.clock()
        if now - self.start < self.DELAY or (self.last is not None and now - self.last < self.INTERVAL):
            return
        self.last = now
        self.stream.write(f"\rgr1patch: {message()} ({now - self.start:.0f} s)\033[K")
        self.stream.flush()
        self.drawn = True

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        if self.drawn:
            self.stream.write("\r\033[K")
            self.stream.flush()
            self.drawn = False


def dot_diff(old, new, what: str) -> str:
    """DOT of ``new`` with the nodes it does not share with ``old`` marked
    (``automaton.changed_nodes``) and a caption saying how many, against
    ``what``."""
    marked, gone = changed_nodes(old, new)
    caption = (f"red dashed outline: {len(marked)} of {len(new.nodes)} node(s) new or rewired "
               f"against {what}; {gone} (state, mode) pair(s) of it gone")
    return write_dot(new, changed=marked, caption=caption)
