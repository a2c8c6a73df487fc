"""The paper's random gridworld experiment (Section IV, Table I, Figure 2).

Per trial (seed ``s``): a realizable gridworld (:func:`gridworld`, seed
``s``), its nominal strategy (:func:`synthesize`), a new static obstacle on a
visited cell (:func:`block`, seed ``s``, radius 1: the paper's 3x3 N), then
two ways to a strategy for the changed spec, each timed in-process with
``time.perf_counter`` (median of ``repeat`` runs, each after ``gc.collect()``):

- **global**: ``parse_spec(changed) + compile_spec + synthesize``;
- **patch**: ``parse_spec(original) + compile_spec + parse_edc + patch``
  (with the patch's check of its result, see below);
- **patch cached**: the original's compiled game comes from
  ``compiler.cache.compile_text``, filled by the nominal synthesis (the
  product path: patch right after synth in one process), then
  ``parse_edc + patch`` with the patch's own check of its result
  (``check=True``: ``verify_patch``, as ``gr1patch patch`` and
  ``PatchSession.apply`` do by default); also timed without that check
  (**unchecked**, the paper's patch alone).  The nominal strategy is the
  in-memory one.  Each run is the first patch on a freshly compiled and
  synthesized game, so no run profits from the memos an earlier patch
  left on it;
- **patch stored**: the same with the check, but the compiled game is read
  from the on-disk store (``compiler.store``, in a temp dir), which the
  nominal synthesis filled.  It is the in-process part of ``gr1patch
  synth`` then ``gr1patch patch``: the process start-up, reading and
  writing the strategy files and the check of the input strategy (none
  when ``synth --verify`` recorded it) are not in it;

and the *warm* times, with the compiled games in memory: ``synthesize`` on
the compiled changed game vs ``patch`` on the compiled original game, with
and without its check, each run on a copy of the game in a fresh BDD manager (read
back from a store), so that no run finds the memos or CUDD's computed
table of an earlier one (until session 11 the copies shared the manager,
and a repeat found the earlier run's BDD operations done).  Both results are verified in full against the compiled changed
spec, outside the timed regions.

Blocks are drawn, by default, only among cells whose blocking leaves the
changed spec realizable (``blocks="realizable"``), so every trial is a
meaningful patch (when no strategy exists there is nothing to compare).  With ``blocks="any"`` the first visited cell is blocked whatever
it does, and unrealizable changes are failures; the patch is run on them
too and must refuse them (the failure says whether it did).  Failures (no world, no
blockable cell, no patch, a result that does not verify, any exception) are
counted and listed with their seed, never dropped.
"""

from __future__ import annotations

import csv
import gc
import math
import statistics
import tempfile
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Callable, Iterable, Optional

from gr1patch.compiler import Game, compile_spec
from gr1patch.compiler.cache import compile_text, forget
from gr1patch.compiler.store import load_or_compile
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.errors import InputError
from gr1patch.specs.gridworld import block, check_parameters, gridworld, solver_realizable, world_spec

from .patch import PatchError, patch
from .synth import Unrealizable, synthesize
from .verify import verify

BLOCK_MODES = ("realizable", "any")
#: Seed offset between redraws of a trial's world (far above any trial count).
REDRAW_STRIDE = 1_000_003
MAX_REDRAWS = 20
UNREALIZABLE = "the changed spec is unrealizable"


@dataclass(frozen=True)
class Config:
    rows: int
    cols: int
    density: float

    @property
    def label(self) -> str:
        return f"{self.rows}x{self.cols}:{self.density:g}"


#: Table I of the paper: 4x20 at densities 0.1, 0.3, 0.5; 6x20 at 0.7.
PAPER_CONFIGS = (Config(4, 20, 0.1), Config(4, 20, 0.3), Config(4, 20, 0.5), Config(6, 20, 0.7))


def parse_config(text: str) -> Config:
    """``RxC:D`` (e.g. ``4x20:0.3``) -> Config; ValueError naming the text."""
    try:
        dims, dens = text.strip().split(":")
        r, c = dims.lower().split("x")
        cfg = Config(int(r), int(c), float(dens))
    except ValueError:
        raise ValueError(f"configuration {text!r}: expected ROWSxCOLS:DENSITY, e.g. 4x20:0.3") from None
    try:
        check_parameters(cfg.rows, cfg.cols, cfg.density)
    except ValueError as e:  # as gridworld new says it, before any trial is run
        raise ValueError(f"configuration {text!r}: {e}") from None
    return cfg


def parse_configs(text: str) -> tuple[Config, ...]:
    """Comma-separated configurations; ``paper`` stands for the paper's four."""
    out: list[Config] = []
    for part in text.split(","):
        part = part.strip()
        if not part:
            continue
        out.extend(PAPER_CONFIGS if part == "paper" else [parse_config(part)])
    if not out:
        raise ValueError("no configuration given")
    return tuple(out)


@dataclass
class Trial:
    """One row of the CSV.  Times in seconds; ``failure`` empty when ok."""

    config: str
    rows: int
    cols: int
    density: float
    trial: int
    seed: int
    block_row: Optional[int] = None
    block_col: Optional[int] = None
    nodes_nominal: Optional[int] = None
    nodes_global: Optional[int] = None
    nodes_patched: Optional[int] = None
    global_cold: Optional[float] = None
    patch_cold: Optional[float] = None
    # Cold patch through compile_text: the nominal synthesis's compiled game
    # is reused from the in-process cache (parse_edc + patch with its check
    # of the result are timed; unchecked: without the check).
    patch_cached: Optional[float] = None
    ratio_cached: Optional[float] = None
    patch_cached_unchecked: Optional[float] = None
    ratio_cached_unchecked: Optional[float] = None
    # Cold patch, with its check, the compiled game read from the on-disk store.
    patch_stored: Optional[float] = None
    ratio_stored: Optional[float] = None
    global_warm: Optional[float] = None
    # Warm patch without / with its check of the result.
    patch_warm: Optional[float] = None
    patch_warm_checked: Optional[float] = None
    ratio_warm_checked: Optional[float] = None
    ratio_cold: Optional[float] = None
    ratio_warm: Optional[float] = None
    global_parse: Optional[float] = None
    global_compile: Optional[float] = None
    global_synth: Optional[float] = None
    patch_parse: Optional[float] = None
    patch_compile: Optional[float] = None
    patch_parse_edc: Optional[float] = None
    patch_patch: Optional[float] = None
    redraws: int = 0
    # Random worlds drawn for the trial, the redraws' included: gridworld()
    # rejects the implausible and the unrealizable ones.
    world_draws: int = 0
    world_seed: Optional[int] = None
    grow_steps: Optional[int] = None
    n_states_initial: Optional[int] = None
    n_states_final: Optional[int] = None
    # Work, machine-independent: Pre calls of the fixpoints (the patch's
    # local ones, growth retries included) and automaton nodes built.
    pre_global: Optional[int] = None
    pre_patch: Optional[int] = None
    nodes_added: Optional[int] = None
    # A floor of the warm ratio that no patch building its new nodes at the
    # synthesis's own cost per node can go under: the share of the warm
    # synthesis spent building the automaton times nodes_added / nodes_global.
    node_floor: Optional[float] = None
    failure: str = ""

    @property
    def ok(self) -> bool:
        return not self.failure


CSV_FIELDS = [f.name for f in fields(Trial)]


def _median_runs(fn: Callable[[], dict], repeat: int) -> dict:
    """Run ``fn`` (returning phase times and a result) ``repeat`` times; the
    run with the median total, plus per-phase medians.

    Each run starts right after a full collection of Python's cyclic
    garbage collector (outside the timer): otherwise a collection that the
    garbage of earlier trials triggers lands in whichever timed region is
    running, and one 3 ms patch in a few dozen was timed at 100-400 ms."""
    runs = []
    for _ in range(max(1, repeat)):
        gc.collect()
        runs.append(fn())
    runs.sort(key=lambda r: r["total"])
    chosen = dict(runs[(len(runs) - 1) // 2])
    for key in runs[0]:
        if key != "result" and isinstance(runs[0][key], float):
            chosen[key] = statistics.median(r[key] for r in runs)
    return chosen


def _cold_global(text: str) -> dict:
    t0 = time.perf_counter()
    spec = parse_spec(text, "<changed>")
    t1 = time.perf_counter()
    game = compile_spec(spec)
    t2 = time.perf_counter()
    res = synthesize(game)
    t3 = time.perf_counter()
    return {"parse": t1 - t0, "compile": t2 - t1, "synth": t3 - t2, "total": t3 - t0, "result": res.strategy}


def _cold_patch(text: str, edc: str, strategy) -> dict:
    t0 = time.perf_counter()
    spec = parse_spec(text, "<nominal>")
    t1 = time.perf_counter()
    game = compile_spec(spec)
    t2 = time.perf_counter()
    changes = parse_edc(edc, spec, "<block.edc>")
    t3 = time.perf_counter()
    result, _, report = patch(game, strategy, changes, check=True)
    t4 = time.perf_counter()
    return {
        "parse": t1 - t0, "compile": t2 - t1, "parse_edc": t3 - t2, "patch": t4 - t3, "total": t4 - t0,
        "result": (result, report),
    }


def _cached_patch(text: str, edc: str, strategy, check: bool = True) -> dict:
    # As in the product path, this is the first patch after the nominal
    # synthesis compiled the game: a patch run before on the same game
    # would have filled the per-game memos (cubes of N's states, minterm
    # walks) and made it look cheaper than it is.
    forget(text, "<nominal>")
    synthesize(compile_text(text, "<nominal>")[1])
    t0 = time.perf_counter()
    spec, game = compile_text(text, "<nominal>")
    changes = parse_edc(edc, spec, "<block.edc>")
    result = patch(game, strategy, changes, check=check)
    return {"total": time.perf_counter() - t0, "result": result}


def _stored_patch(text: str, edc: str, strategy, directory) -> dict:
    t0 = time.perf_counter()
    spec, game, hit = load_or_compile(text, "<nominal>", directory=directory)
    if not hit:
        raise AssertionError("the nominal game is not in the store")
    changes = parse_edc(edc, spec, "<block.edc>")
    result = patch(game, strategy, changes, check=True)
    return {"total": time.perf_counter() - t0, "result": result}


def _was_refused(t: Trial) -> bool:
    return t.failure.startswith(f"{UNREALIZABLE}; the patch refused it too")


def _refused(text: str, edc: str, strategy) -> str:
    """The failure of a trial whose changed spec is unrealizable: the patch
    must refuse it too (anything else is a bug, and says so)."""
    spec, game = compile_text(text, "<nominal>")
    try:
        patch(game, strategy, parse_edc(edc, spec, "<block.edc>"), check=False)
    except PatchError as e:
        return f"{UNREALIZABLE}; the patch refused it too ({e})"
    return f"{UNREALIZABLE}, but the patch returned a strategy"


def _fresh_games(text: str, name: str, directory: Path) -> Callable[[], Game]:
    """A maker of copies of ``text``'s compiled game, each in a fresh BDD
    manager (read back from a store in ``directory``): a warm run on one
    finds neither the memos nor CUDD's computed table of an earlier run,
    whose BDD operations a repeat would otherwise find done."""
    load_or_compile(text, name, directory=directory)

    def make() -> Game:
        _, game, hit = load_or_compile(text, name, directory=directory)
        if not hit:
            raise AssertionError(f"{name} is not in the store")
        return game

    return make


def _timed_on(game: Game, fn: Callable[[Game], object]) -> dict:
    """``fn`` on ``game`` (made for this run: see ``_fresh_games``), timed."""
    t0 = time.perf_counter()
    out = fn(game)
    return {"total": time.perf_counter() - t0, "result": out}


def run_trial(cfg: Config, trial: int, seed: int, repeat: int = 1, blocks: str = "realizable",
              radius: int = 1, max_redraws: int = MAX_REDRAWS) -> Trial:
    """One trial; never raises for a failed trial (``Trial.failure`` says why).

    A world whose strategy visits no blockable cell (with ``blocks=
    "realizable"``: none whose blocking keeps the spec realizable) is
    redrawn with seed ``seed + a * REDRAW_STRIDE`` (a = 1, 2, ...), at most
    ``max_redraws`` times; ``Trial.redraws`` counts them and the report
    states the total.  Running out of redraws is a failure.
    """
    t = Trial(cfg.label, cfg.rows, cfg.cols, cfg.density, trial, seed)
    stage = "generating the world"
    try:
        for attempt in range(max_redraws + 1):
            world_seed = seed + attempt * REDRAW_STRIDE
            stage = "generating the world"
            world = gridworld(cfg.rows, cfg.cols, cfg.density, world_seed, is_realizable=solver_realizable)
            t.world_draws += world.draws
            text = world_spec(world)
            stage = "synthesizing the nominal strategy"
            spec, game = compile_text(text, "<nominal>")
            nominal = synthesize(game).strategy
            stage = "blocking a visited cell"
            try:
                b = block(world, nominal, world_seed, radius=radius, spec_text=text,
                          is_realizable=solver_realizable if blocks == "realizable" else None)
                break
            except InputError:
                if attempt == max_redraws:
                    raise
                t.redraws += 1
        t.world_seed = world_seed
        t.nodes_nominal = len(nominal.nodes)
        t.block_row, t.block_col = b.cell

        stage = "global resynthesis"
        try:
            g = _median_runs(lambda: _cold_global(b.changed_spec_text), repeat)
        except Unrealizable:
            t.failure = _refused(text, b.edc_text, nominal)
            return t
        t.global_cold, t.global_parse, t.global_compile, t.global_synth = (
            g["total"], g["parse"], g["compile"], g["synth"])
        global_strategy = g["result"]
        stage = "patch"
        p = _median_runs(lambda: _cold_patch(text, b.edc_text, nominal), repeat)
        t.patch_cold, t.patch_parse, t.patch_compile, t.patch_parse_edc, t.patch_patch = (
            p["total"], p["parse"], p["compile"], p["parse_edc"], p["patch"])
        patched, report = p["result"]
        t.patch_cached = _median_runs(lambda: _cached_patch(text, b.edc_text, nominal), repeat)["total"]
        t.patch_cached_unchecked = _median_runs(
            lambda: _cached_patch(text, b.edc_text, nominal, check=False), repeat)["total"]
        with tempfile.TemporaryDirectory(prefix="gr1patch-bench-store-") as where:
            load_or_compile(text, "<nominal>", directory=Path(where))  # what gr1patch synth stores
            t.patch_stored = _median_runs(
                lambda: _stored_patch(text, b.edc_text, nominal, Path(where)), repeat)["total"]
        t.grow_steps = report.grow_steps
        t.n_states_initial, t.n_states_final = report.n_states_initial, report.n_states_final
        t.nodes_global, t.nodes_patched = len(global_strategy.nodes), len(patched.nodes)

        stage = "warm runs"
        changed_game = compile_spec(parse_spec(b.changed_spec_text, "<changed>"))
        changes = parse_edc(b.edc_text, spec, "<block.edc>")
        with tempfile.TemporaryDirectory(prefix="gr1patch-bench-warm-") as where:
            fresh_changed = _fresh_games(b.changed_spec_text, "<changed>", Path(where))
            fresh_nominal = _fresh_games(text, "<nominal>", Path(where))
            gw = _median_runs(lambda: _timed_on(fresh_changed(), synthesize), repeat)
            pw = _median_runs(lambda: _timed_on(fresh_nominal(), lambda g: patch(g, nominal, changes, check=False)),
                              repeat)
            pwc = _median_runs(lambda: _timed_on(fresh_nominal(), lambda g: patch(g, nominal, changes, check=True)),
                               repeat)
        t.global_warm, t.patch_warm, t.patch_warm_checked = gw["total"], pw["total"], pwc["total"]
        t.pre_global = gw["result"].stats.pre_calls
        t.pre_patch = pw["result"][2].pre_calls
        t.nodes_added = pw["result"][2].nodes_added
        timings = gw["result"].timings
        t.node_floor = (timings["automaton"] / sum(timings.values())
                        * t.nodes_added / len(gw["result"].strategy.nodes))
        t.ratio_cold = t.patch_cold / t.global_cold
        t.ratio_cached = t.patch_cached / t.global_cold
        t.ratio_cached_unchecked = t.patch_cached_unchecked / t.global_cold
        t.ratio_stored = t.patch_stored / t.global_cold
        t.ratio_warm = t.patch_warm / t.global_warm
        t.ratio_warm_checked = t.patch_warm_checked / t.global_warm

        stage = "verification"
        problems = []
        if not verify(changed_game, global_strategy).ok:
            problems.append("the globally resynthesized strategy does not verify")
        if not verify(changed_game, patched).ok:
            problems.append("the patched strategy does not verify against the changed spec")
        t.failure = "; ".join(problems)
    except Unrealizable:
        t.failure = f"{stage}: {UNREALIZABLE}"
    except PatchError as e:
        t.failure = f"no patch: {e}"
    except Exception as e:  # a failed trial is data, not a crash
        t.failure = f"{stage}: {type(e).__name__}: {e}"
    return t


def run(configs: Iterable[Config], trials: int, seed: int = 0, repeat: int = 1, blocks: str = "realizable",
        progress: Optional[Callable[[int, int, Trial], None]] = None) -> list[Trial]:
    """All trials; trial k of every configuration uses seed ``seed + k``."""
    configs = list(configs)
    total = len(configs) * trials
    out: list[Trial] = []
    for cfg in configs:
        for k in range(trials):
            out.append(run_trial(cfg, k, seed + k, repeat, blocks))
            if progress is not None:
                progress(len(out), total, out[-1])
    return out


# ---------------------------------------------------------------------------
# Summary


@dataclass
class Summary:
    config: str
    density: float
    trials: int
    ok: int
    cold: tuple[float, float, float, float]  # min, mean, max, std dev
    warm: tuple[float, float, float, float]
    cached: tuple[float, float, float, float]
    stored: tuple[float, float, float, float] = (math.nan,) * 4
    cached_unchecked: tuple[float, float, float, float] = (math.nan,) * 4
    warm_checked: tuple[float, float, float, float] = (math.nan,) * 4
    work: tuple[float, float, float, float] = (math.nan,) * 4  # Pre calls patch / synthesize
    floor: tuple[float, float, float, float] = (math.nan,) * 4  # Trial.node_floor
    mean_times: dict[str, float] = field(default_factory=dict)
    mean_phases: dict[str, float] = field(default_factory=dict)
    grew: int = 0
    failures: int = 0
    refused: int = 0  # failures whose changed spec is unrealizable, refused by the patch too
    redraws: int = 0
    draws: int = 0  # Trial.world_draws


def _stats(xs: list) -> tuple[float, float, float, float]:
    xs = [x for x in xs if x is not None]
    if not xs:
        return (math.nan,) * 4
    sd = statistics.stdev(xs) if len(xs) > 1 else 0.0
    return min(xs), statistics.fmean(xs), max(xs), sd


def _mean(xs) -> float:
    xs = [x for x in xs if x is not None]
    return statistics.fmean(xs) if xs else math.nan


def summarize(results: list[Trial]) -> list[Summary]:
    by: dict[str, list[Trial]] = {}
    for t in results:
        by.setdefault(t.config, []).append(t)
    out = []
    for label, ts in by.items():
        ok = [t for t in ts if t.ok]
        out.append(Summary(
            config=label, density=ts[0].density, trials=len(ts), ok=len(ok),
            cold=_stats([t.ratio_cold for t in ok]), warm=_stats([t.ratio_warm for t in ok]),
            cached=_stats([t.ratio_cached for t in ok]),
            stored=_stats([t.ratio_stored for t in ok]),
            cached_unchecked=_stats([t.ratio_cached_unchecked for t in ok]),
            warm_checked=_stats([t.ratio_warm_checked for t in ok]),
            work=_stats([t.pre_patch / t.pre_global for t in ok if t.pre_patch is not None and t.pre_global]),
            floor=_stats([t.node_floor for t in ok]),
            mean_times={k: _mean(getattr(t, k) for t in ok)
                        for k in ("global_cold", "patch_cold", "patch_cached", "patch_cached_unchecked",
                                  "patch_stored", "global_warm", "patch_warm", "patch_warm_checked",
                                  "pre_global", "pre_patch", "nodes_global", "nodes_added")},
            mean_phases={k: _mean(getattr(t, k) for t in ok)
                         for k in ("patch_parse", "patch_compile", "patch_parse_edc", "patch_patch",
                                   "global_parse", "global_compile", "global_synth")},
            grew=sum(1 for t in ok if t.grow_steps),
            failures=len(ts) - len(ok),
            refused=sum(1 for t in ts if _was_refused(t)),
            redraws=sum(t.redraws for t in ts),
            draws=sum(t.world_draws for t in ts),
        ))
    return out


def _fmt_table(header: list[str], rows: list[list[str]]) -> list[str]:
    widths = [max(len(h), *(len(r[i]) for r in rows)) if rows else len(h) for i, h in enumerate(header)]
    line = lambda cells: "  ".join(c.rjust(w) if i else c.ljust(w) for i, (c, w) in enumerate(zip(cells, widths)))  # noqa: E731
    return [line(header), line(["-" * w for w in widths])] + [line(r) for r in rows]


def _r(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.3f}"


def _n(x: float) -> str:
    return "-" if math.isnan(x) else f"{x:.1f}"


def _ms(x: float) -> str:
    return "-" if math.isnan(x) else f"{1000 * x:.1f}"


def format_report(results: list[Trial], repeat: int = 1, blocks: str = "realizable") -> str:
    """Table I (cold and warm ratio patch/global), mean times, cold patch
    phases, growth of N, and the list of failures."""
    sums = summarize(results)
    ratio_cols = ["min", "mean", "max", "std dev"]

    def ratio_table(title: str, field: str) -> list[str]:
        """A table of the ratio statistics ``Summary.<field>``."""
        return ["", title, ""] + _fmt_table(
            ["config", "density", "N", "ok"] + ratio_cols,
            [[s.config, f"{s.density:g}", str(s.trials), str(s.ok)] + [_r(x) for x in getattr(s, field)]
             for s in sums],
        )

    out = [
        "Table I: ratio of patch time to global resynthesis time (cold: parse + compile included)",
        "",
    ]
    out += _fmt_table(
        ["config", "density", "N", "ok"] + ratio_cols + ["grew N", "failures", "unrealizable", "redrawn",
                                                          "draws"],
        [[s.config, f"{s.density:g}", str(s.trials), str(s.ok)] + [_r(x) for x in s.cold]
         + [str(s.grew), str(s.failures), str(s.refused), str(s.redraws), str(s.draws)] for s in sums],
    )
    out += ratio_table("Warm ratio (compiled games in memory, each run on a copy in a fresh BDD manager:"
                       " patch alone / synthesize alone)", "warm")
    out += ratio_table("Warm ratio, the patch with its check of the result (patch + verify_patch / synthesize"
                       " alone)", "warm_checked")
    out += ["", "Work (machine-independent): Pre calls of the patch's local fixpoints (growth retries"
            " included) / of the synthesis; automaton nodes built", ""]
    out += _fmt_table(
        ["config", "density", "N", "ok"] + ratio_cols + ["Pre synth", "Pre patch", "nodes synth", "nodes patch"],
        [[s.config, f"{s.density:g}", str(s.trials), str(s.ok)] + [_r(x) for x in s.work]
         + [_n(s.mean_times[k]) for k in ("pre_global", "pre_patch", "nodes_global", "nodes_added")]
         for s in sums],
    )
    out += ratio_table("Node floor of the warm ratio: (automaton-building share of the warm synthesis) x"
                       " (nodes the patch adds / nodes of the synthesized automaton): the ratio of a patch"
                       " whose local fixpoint were free and whose new nodes cost what the synthesis's nodes"
                       " cost", "floor")
    out += ratio_table("Cold ratio with the nominal compile reused (compile_text cache hit: parse_edc + patch"
                       " with its check of the result / global cold)", "cached")
    out += ratio_table("The same without the patch's check of its result (the paper's patch alone)",
                       "cached_unchecked")
    out += ratio_table("Cold ratio with the nominal game from the on-disk store (the in-process part of"
                       " gr1patch patch after gr1patch synth: read + parse_edc + patch with its check / global"
                       " cold)", "stored")
    out += ["", "Mean absolute times (ms)", ""]
    keys = ("global_cold", "patch_cold", "patch_cached", "patch_cached_unchecked", "patch_stored", "global_warm",
            "patch_warm", "patch_warm_checked")
    out += _fmt_table(
        ["config", "global cold", "patch cold", "patch cached", "unchecked", "patch stored", "global warm",
         "patch warm", "checked"],
        [[s.config] + [_ms(s.mean_times[k]) for k in keys] for s in sums],
    )
    out += ["", "Where the cold time goes (mean ms)", ""]
    out += _fmt_table(
        ["config", "patch: parse", "compile", "parse edc", "patch", "global: parse", "compile", "synth"],
        [[s.config] + [_ms(s.mean_phases[k]) for k in ("patch_parse", "patch_compile", "patch_parse_edc",
                                                       "patch_patch", "global_parse", "global_compile",
                                                       "global_synth")] for s in sums],
    )
    out.append("")
    if blocks == "realizable":
        out.append("Blocks: only cells whose blocking keeps the changed spec realizable are drawn "
                   "(--blocks any: any visited cell).")
    else:
        out.append("Blocks: any visited cell (unrealizable changes count as failures; "
                   "column 'unrealizable': those failures, each refused by the patch too).")
    redrawn = sum(t.redraws for t in results)
    out.append(f"Redrawn worlds: {redrawn} (the strategy visited no blockable cell; the trial's world was "
               f"drawn again with seed + a*{REDRAW_STRIDE}; column 'redrawn', CSV 'world_seed').")
    out.append(f"World draws: {sum(t.world_draws for t in results)} random worlds drawn for "
               f"{len(results)} trials (column 'draws'); gridworld() rejects a draw whose goals the robot "
               "cannot reach or that is unrealizable, and each redraw draws again.")
    out.append(f"Times: time.perf_counter, in-process, median of {repeat} run(s) per trial, each run "
               "after a full garbage collection (not timed); 'checked': the patch's own check of its result (verify_patch) is timed; "
               "both results are then verified in full against the changed spec (not timed).")
    failed = [t for t in results if not t.ok]
    refused = sum(1 for t in failed if _was_refused(t))
    out.append(f"Failures: {len(failed)} of {len(results)} trials"
               + (f" ({refused} with an unrealizable changed spec, which the patch refused too;"
                  f" {len(failed) - refused} other)" if failed else "")
               + (":" if failed else "."))
    for t in failed:
        out.append(f"  {t.config} trial {t.trial} (seed {t.seed}): {t.failure}")
    return "\n".join(out) + "\n"


def write_csv(results: list[Trial], path_or_file) -> None:
    """One row per trial, the columns of :class:`Trial`."""
    def rows(f):
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        w.writeheader()
        for t in results:
            w.writerow({k: ("" if v is None else v) for k, v in asdict(t).items()})

    if hasattr(path_or_file, "write"):
        rows(path_or_file)
    else:
        with open(path_or_file, "w", newline="", encoding="utf-8") as f:
            rows(f)


def plot(results: list[Trial], target, format: Optional[str] = None) -> None:
    """Figure 2: global vs patch time per trial (cold), log-log, unity line
    dashed.  Filled markers: the patch with the nominal compile reused
    (``patch_cached``); hollow: parsing and compiling the spec again
    (``patch_cold``).  ``target``: a path or a binary file; ``format`` as
    matplotlib's ``savefig`` takes it.  Raises ImportError without
    matplotlib."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 5))
    ok = [t for t in results if t.ok]
    markers = "os^Dv<>p"
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for i, label in enumerate(dict.fromkeys(t.config for t in ok)):
        ts = [t for t in ok if t.config == label]
        m, c = markers[i % len(markers)], colors[i % len(colors)]
        ax.scatter([t.global_cold for t in ts], [t.patch_cached for t in ts], marker=m, color=c,
                   s=18, label=f"{label}: patch, nominal compile reused", alpha=0.8)
        ax.scatter([t.global_cold for t in ts], [t.patch_cold for t in ts], marker=m, s=18,
                   facecolors="none", edgecolors=c, alpha=0.6,
                   label=f"{label}: patch, parse + compile again")
    times = [x for t in ok for x in (t.global_cold, t.patch_cold, t.patch_cached) if x]
    if times:
        lo, hi = min(times) / 2, max(times) * 2
        ax.plot([lo, hi], [lo, hi], "k--", linewidth=1, label="unity")
        ax.set_xlim(lo, hi)
        ax.set_ylim(lo, hi)
    ax.set_xscale("log")
    ax.set_yscale("log")
    from matplotlib.ticker import NullFormatter

    for axis in (ax.xaxis, ax.yaxis):
        axis.set_minor_formatter(NullFormatter())  # minor labels overlap on short decades
    ax.set_xlabel("global resynthesis time (s)")
    ax.set_ylabel("patch time (s)")
    ax.set_title("Patch vs global resynthesis of the changed spec (cold)", fontsize=10)
    if ok:  # with no trial to draw, matplotlib warns of a legend without entries
        ax.legend(fontsize=6, loc="upper left")
    fig.tight_layout()
    fig.savefig(target, dpi=150, format=format)
    plt.close(fig)
