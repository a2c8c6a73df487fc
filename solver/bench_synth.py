"""``gr1patch bench synth``: realizability and synthesis times, nodes, peak memory.

Instances: every spec of the gr1c corpus (reachability games solved as
``gr1patch rg`` does, noted "rg"; the corpus is ``../shared/corpus/gr1c``
beside the checkout, or ``--corpus DIR``; skipped when absent) and the arbiter / lift families of
Piterman, Pnueli and Sa'ar for N = 4..max_n.  A family stops at its first
instance that exceeds the time limit.

Each instance runs in a fresh Python subprocess (``python -m
gr1patch.solver.bench_synth KIND ARG``), so that its peak resident memory
(``ru_maxrss``, which includes CUDD's C heap, unlike tracemalloc) is its
own, and so that the time limit can stop it.  Times are wall-clock
seconds measured in the child (``time.perf_counter``): parse + compile,
realizability (the winning set), synthesis (ranking and automaton).
"""

from __future__ import annotations

import csv
import json
import os
import resource
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Callable, Iterable, Optional, TextIO

from gr1patch.grammar.errors import InputError

FAMILIES = ("arbiter", "lift")
MIN_N = 4


@dataclass
class Row:
    """One instance's measurements (times in seconds, memory in MiB)."""

    instance: str
    verdict: str  # realizable / unrealizable / timeout / error
    compile_s: Optional[float] = None
    realizability_s: Optional[float] = None
    synthesis_s: Optional[float] = None
    nodes: Optional[int] = None
    peak_mib: Optional[float] = None
    cpu_s: Optional[float] = None  # the child's user + system CPU, imports included
    verified: str = ""  # "yes" / "NO" / "" (not checked)
    note: str = ""


COLUMNS = [f.name for f in fields(Row)]
HEADERS = {
    "instance": "instance",
    "verdict": "verdict",
    "compile_s": "parse+compile s",
    "realizability_s": "realizability s",
    "synthesis_s": "synthesis s",
    "nodes": "nodes",
    "peak_mib": "peak MiB",
    "cpu_s": "CPU s",
    "verified": "verified",
    "note": "note",
}


def default_corpus() -> Optional[Path]:
    """``../shared/corpus/gr1c`` beside the checkout (or the working directory)."""
    here = Path(__file__).resolve().parent.parent
    for base in (here, Path.cwd()):
        p = base.parent / "shared" / "corpus" / "gr1c"
        if p.is_dir():
            return p
    return None


def corpus_specs(corpus: Optional[Path]) -> list[Path]:
    """The corpus's specs, sorted."""
    if corpus is None or not Path(corpus).is_dir():
        return []
    return sorted(Path(corpus).rglob("*.spc"))


# -- the child: one instance, in its own process ---------------------------


def measure(kind: str, arg: str, verify_strategy: bool = False,
            partial: Optional[Callable[[dict], None]] = None) -> dict:
    """Run one instance in this process; the fields of a ``Row`` as a dict.

    ``partial`` gets the row so far once realizability is decided (so a
    synthesis that runs past the limit still reports its realizability).
    """
    from gr1patch.compiler import compile_spec
    from gr1patch.grammar import parse_spec

    from .fixpoint import Stats
    from .reachability import realizable_reach, synthesize_reach
    from .realizability import realizable
    from .synth import synthesize

    if kind == "file":
        name, text = arg, Path(arg).read_text()
    else:
        from gr1patch.specs.families import FAMILIES as GEN

        name, text = f"{kind}({arg})", GEN[kind](int(arg))
    out: dict = {"instance": name}
    t0 = time.perf_counter()
    spec = parse_spec(text, name)
    game = compile_spec(spec)
    t1 = time.perf_counter()
    stats = Stats()
    if spec.reach:
        out["note"] = "rg"
    real = (realizable_reach if spec.reach else realizable)(game, stats=stats)  # default init semantics
    t2 = time.perf_counter()
    out.update(compile_s=t1 - t0, realizability_s=t2 - t1)
    if not real.realizable:
        out["verdict"] = "unrealizable"
    else:
        out["verdict"] = "realizable"
        if partial is not None:
            partial({**out, "note": "synthesis not finished", **_usage()})
        result = (synthesize_reach if spec.reach else synthesize)(game, stats=stats, real=real)
        out["synthesis_s"] = time.perf_counter() - t2
        out["nodes"] = len(result.strategy.nodes)
        if verify_strategy:
            from .verify import verify

            if partial is not None:
                partial({**out, "note": "verification not finished", **_usage()})
            out["verified"] = "yes" if verify(game, result.strategy, reach=spec.reach).ok else "NO"
    out.update(_usage())
    return out


def _usage() -> dict:
    u = resource.getrusage(resource.RUSAGE_SELF)
    return {"peak_mib": u.ru_maxrss / 1024.0, "cpu_s": u.ru_utime + u.ru_stime}


def _child(argv: list[str]) -> int:
    kind, arg = argv[0], argv[1]
    verify_strategy = "--verify" in argv[2:]
    def emit(row: dict) -> None:
        sys.stdout.write(json.dumps(row) + "\n")
        sys.stdout.flush()

    try:
        row = measure(kind, arg, verify_strategy, partial=emit)
    except Exception as e:  # reported as a row, never a traceback
        # An input error says what and where itself; anything else needs its kind.
        note = e.format() if isinstance(e, InputError) else f"{type(e).__name__}: {e}"
        row = {"instance": arg if kind == "file" else f"{kind}({arg})", "verdict": "error",
               "note": note[:200]}
    emit(row)
    return 0


# -- the parent -------------------------------------------------------------


def run_instance(kind: str, arg: str, limit: float, verify_strategy: bool = False) -> Row:
    """One instance in a fresh subprocess, killed after ``limit`` seconds."""
    name = arg if kind == "file" else f"{kind}({arg})"
    cmd = [sys.executable, "-m", "gr1patch.solver.bench_synth", kind, arg]
    if verify_strategy:
        cmd.append("--verify")
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, stdin=subprocess.DEVNULL,
                         text=True, env=env)
    timed_out = False
    try:
        stdout, stderr = p.communicate(timeout=limit)
    except subprocess.TimeoutExpired:
        timed_out = True
        p.kill()
        stdout, stderr = p.communicate()
    wall = time.perf_counter() - t0
    for line in reversed(stdout.splitlines()):
        if line.startswith("{"):
            d = json.loads(line)
            row = Row(**{k: d.get(k, getattr(Row(name, ""), k)) for k in COLUMNS})
            if timed_out:
                row.verdict = "timeout" if row.verdict not in ("realizable", "unrealizable") else row.verdict
                if row.synthesis_s is None:
                    row.note = f"synthesis over {limit:g} s"
                elif row.note == "verification not finished":
                    row.note = f"verification over {limit:g} s"
                else:
                    row.note = f"over {limit:g} s"
            return row
    if timed_out:
        return Row(name, "timeout", note=f"over {limit:g} s")
    err = (stderr.strip().splitlines() or [f"exit {p.returncode}"])[-1]
    return Row(name, "error", note=f"{err[:200]} (after {wall:.1f} s)")


def _total(row: Row) -> float:
    return sum(x or 0.0 for x in (row.compile_s, row.realizability_s, row.synthesis_s))


def run(
    corpus: Optional[Path],
    families: Iterable[str] = FAMILIES,
    max_n: int = 10,
    limit: float = 60.0,
    verify_strategy: bool = False,
    progress: Optional[Callable[[Row], None]] = None,
) -> list[Row]:
    """Every instance (corpus first, then each family by increasing N)."""
    rows: list[Row] = []

    def add(row: Row) -> None:
        rows.append(row)
        if progress is not None:
            progress(row)

    for path in corpus_specs(corpus):
        row = run_instance("file", str(path), limit, verify_strategy)
        if row.verdict == "skipped":
            continue
        row.instance = str(Path(path).relative_to(corpus))
        add(row)
    for fam in families:
        for n in range(MIN_N, max_n + 1):
            row = run_instance(fam, str(n), limit, verify_strategy)
            add(row)
            if row.verdict in ("timeout", "error") or row.note or _total(row) > limit:
                break
    return rows


def _cell(row: Row, col: str) -> str:
    v = getattr(row, col)
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.1f}" if col in ("peak_mib", "cpu_s") else f"{v:.3f}"
    if isinstance(v, int):
        return f"{v:,}"
    if col == "note":  # a spec error's source line and caret are for the CSV: one line per instance
        return v.split("\n", 1)[0]
    return str(v)


def format_table(rows: list[Row]) -> str:
    """A plain-text table, one line per instance."""
    cols = [c for c in COLUMNS if c != "note" or any(r.note for r in rows)]
    cells = [[HEADERS[c] for c in cols]] + [[_cell(r, c) for c in cols] for r in rows]
    widths = [max(len(line[k]) for line in cells) for k in range(len(cols))]
    left = {"instance", "verdict", "verified", "note"}

    def fmt(line: list[str]) -> str:
        return "  ".join(
            s.ljust(w) if c in left else s.rjust(w) for s, w, c in zip(line, widths, cols)
        ).rstrip()

    out = [fmt(cells[0]), "  ".join("-" * w for w in widths)]
    out += [fmt(line) for line in cells[1:]]
    return "\n".join(out) + "\n"


def write_csv(rows: list[Row], f: TextIO) -> None:
    """One row per instance into the text file ``f`` (opened with ``newline=""``)."""
    w = csv.DictWriter(f, fieldnames=COLUMNS)
    w.writeheader()
    for r in rows:
        w.writerow({k: ("" if v is None else v) for k, v in asdict(r).items()})


if __name__ == "__main__":
    sys.exit(_child(sys.argv[1:]))
