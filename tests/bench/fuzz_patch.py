"""Random edge changes against the patcher, every result checked in full.

Run by hand (not collected by pytest; the CI tests do a small version of
it), e.g. ``python tests/bench/fuzz_patch.py --trials 2000 --seed 7``.

Per trial: one of the specs below and its synthesized strategy, a random
node ``v`` and one of its successors ``w``, one change next to them
(restrict the sys move v -> w, restrict the env move, relax a random env
move from v, blocksys w's sys values, blockenv w's env values), and N = the
states of the nodes within radius 0, 1 or 2 of ``v`` in the automaton;
with ``--commands K``, 1 to K such changes in one ``.edc``, each at its own
random node, N the union of their neighbourhoods (one patch of several
changes: a node replaced by one change may lose a move to another).  The
patch (``check="full"``) must succeed exactly when the changed game is
realizable, and its result must pass the full ``verify`` against the
changed game.  Exit 1 if any trial missed a realizable change, returned an
invalid strategy or raised an internal error.

``--mutate K`` also checks the incremental verifier: K random one-node
mutations of each patched strategy, made as a patch makes changes (a
fresh Node in place of the shared one), must get the same verdict from
``verify_local`` as from the full ``verify``, checked both without and with
a ``Baseline`` of the old strategy (as a ``PatchSession`` checks its
steps); where that check passes, the baseline it leaves must state what
one rebuilt from the mutant would.

``--random K`` adds K random small specs (``tests/gen.py``'s
``random_spec``, seeded by ``--seed``; the realizable ones are kept), and
``--gr1py`` patches, for those, gr1py's strategy instead of ours (foreign
automata, annotation recomputed as ``gr1patch patch`` does; needs gr1py).
"""

from __future__ import annotations

import argparse
import random
import signal
import sys
import time
from collections import Counter
from pathlib import Path

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import InitMode
from gr1patch.grammar.errors import InputError
from gr1patch.solver.automaton import Node, Strategy
from gr1patch.solver.changes import apply_changes, neighbourhood_bdd
from gr1patch.solver.patch import PatchError, patch
from gr1patch.solver.realizability import realizable
from gr1patch.solver.synth import Unrealizable, synthesize
from gr1patch.solver.verify import Baseline, verify, verify_local
from gr1patch.specs.families import arbiter, lift

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # tests/, for gen

CORPUS_SPECS = ("counter.spc", "counter3.spc", "adv.spc", "gridworld_env.spc", "gridworld_bool.spc",
                "gridworld_env_bool.spc", "trivial_partwin.spc")
GR1PY_SECONDS = 5
DEFAULT_CORPUS = Path(__file__).resolve().parents[3] / "shared" / "corpus" / "gr1c"


def games(init: InitMode, corpus: Path | None) -> dict:
    texts = {f"arbiter({n})": arbiter(n) for n in (2, 3, 4)} | {f"lift({n})": lift(n) for n in (2, 3, 4)}
    if corpus is not None:
        texts |= {name: (corpus / name).read_text() for name in CORPUS_SPECS if (corpus / name).exists()}
    out = {}
    for name, text in texts.items():
        try:
            spec = parse_spec(text, name, init=init)
            game = compile_spec(spec)
            strategy = synthesize(game, init).strategy
        except (Unrealizable, InputError):
            continue  # not every spec is realizable under every init mode
        if strategy.nodes:
            out[name] = (spec, game, strategy)
    return out


def random_games(k: int, seed: int, init: InitMode, from_gr1py: bool) -> dict:
    """Up to ``k`` random small specs with a strategy (gr1py's, annotation
    recomputed, with ``from_gr1py``)."""
    from gen import random_spec

    from gr1patch.solver.annotate import recompute_annotation

    rng = random.Random(seed)
    out = {}
    for n in range(k):
        text = random_spec(rng)
        try:
            spec = parse_spec(text, f"random{n}", init=init)
        except InputError:  # e.g. both init sections under ONE_SIDE_INIT
            continue
        game = compile_spec(spec)
        try:
            strategy = synthesize(game, init).strategy
        except Unrealizable:
            continue
        if from_gr1py:
            strategy = _gr1py_strategy(text, spec, game)
            if strategy is None:
                continue
            strategy = recompute_annotation(game, strategy)
        if strategy.nodes:
            out[f"random{n}"] = (spec, game, strategy)
    return out


def _gr1py_strategy(text: str, spec, game):
    """gr1py's strategy when ours verifies it (gr1py lets the environment win
    where it has no move, and drops some initial nodes, unlike gr1c)."""
    import contextlib
    import io

    from gr1py.cli import loads
    from gr1py.output import dumps_json
    from gr1py.solve import synthesize as gr1py_synthesize

    from gr1patch.solver.formats import read_strategy

    bdd = game.bdd
    if (game.care & ~bdd.exist(game.xp_bits, game.env_trans & game.care_next)) != bdd.false:
        return None  # the environment can stall: gr1py's semantics differ (and it may crash)
    if game.count(game.care) > 24:
        return None  # gr1py's explicit synthesis gets slow
    def too_slow(*_):
        raise TimeoutError

    # gr1py's synthesis sometimes runs for minutes (or does not stop) on a
    # few of these specs: skip a spec after GR1PY_SECONDS.
    previous = signal.signal(signal.SIGALRM, too_slow)
    signal.alarm(GR1PY_SECONDS)
    try:
        with contextlib.redirect_stdout(io.StringIO()):
            tsys, exprtab = loads(text)
            automaton = gr1py_synthesize(tsys, exprtab)
    except TimeoutError:
        return None
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    if automaton is None:
        return None
    strategy = read_strategy(dumps_json(tsys.symtab, automaton), "gr1py.json", spec)
    return strategy if verify(game, strategy, annotation=False).ok else None


def change(rng: random.Random, spec, strategy, commands: int = 1) -> str:
    """An .edc text: N around random nodes, then one random change at each
    (1 to ``commands`` of them, each next to its own node)."""
    nodes = strategy.nodes
    ne = len(spec.env_vars)

    def values(xs) -> str:
        return " ".join(str(x) for x in xs)

    near: set[int] = set()
    cmds = []
    # (one change draws nothing more: the seeds of one-change runs keep their trials)
    for _ in range(rng.randint(1, commands) if commands > 1 else 1):
        v = rng.randrange(len(nodes))
        n = nodes[v]
        w = nodes[rng.choice(n.trans)] if n.trans else n
        kind = rng.choice(["restrict-sys", "restrict-env", "relax", "blocksys", "blockenv"])
        if kind == "restrict-sys":
            cmds.append(f"restrict {values(n.state)} {values(w.state)}")
        elif kind == "restrict-env":
            cmds.append(f"restrict {values(n.state)} {values(w.state[:ne])}")
        elif kind == "relax":
            env = [rng.randint(x.low, x.high) for x in spec.env_vars]
            cmds.append(f"relax {values(n.state)} {values(env)}")
        elif kind == "blocksys":
            cmds.append(f"blocksys {values(w.state[ne:])}")
        else:
            cmds.append(f"blockenv {values(w.state[:ne])}")
        frontier = {v}
        near |= frontier
        for _ in range(rng.choice([0, 1, 2])):
            frontier = ({x for u in frontier for x in nodes[u].trans}
                        | {u for u, m in enumerate(nodes) if frontier.intersection(m.trans)})
            near |= frontier
    return "".join(values(nodes[u].state) + "\n" for u in sorted(near)) + "".join(c + "\n" for c in cmds)


def mutant(rng: random.Random, strategy: Strategy) -> tuple[Strategy, str]:
    """``strategy`` with one node replaced by a changed copy (the rest
    shared), and what was changed."""
    from gen import mutate  # (gen needs hypothesis, a test extra: imported only for --mutate)

    nodes = list(strategy.nodes)
    v = rng.randrange(len(nodes))
    n = nodes[v]
    nodes[v] = Node(n.state, n.mode, n.rgrad, n.initial, list(n.trans))
    out = Strategy(strategy.env, strategy.sys, nodes, strategy.extra)
    what = mutate(rng, out, v)
    return out, f"{what} of node {v}: {n} -> {nodes[v] if v < len(nodes) else 'dropped'}"


def _same_facts(base: Baseline, game, strategy: Strategy) -> bool:
    """``base`` states what a Baseline rebuilt from ``strategy`` would."""
    fresh = Baseline()
    if not fresh.establish(game, strategy):
        return False
    return (all(a is b for a, b in zip(base.nodes, fresh.nodes)) and len(base.nodes) == len(fresh.nodes)
            and base.transes == fresh.transes and base.initial_flags == fresh.initial_flags
            and (base.edges, base.initial) == (fresh.edges, fresh.initial)
            and [Counter(p) for p in base.preds] == [Counter(p) for p in fresh.preds]
            and {k: sorted(v) for k, v in base.by_state.items()} == {k: sorted(v) for k, v in fresh.by_state.items()}
            and base.waiting == fresh.waiting and base.wait_ranks == fresh.wait_ranks)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--init", default="ALL_ENV_EXIST_SYS_INIT", choices=[m.name for m in InitMode])
    ap.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS,
                    help="gr1c corpus directory (its small specs join the families); 'none' to skip")
    ap.add_argument("--random", type=int, default=0, metavar="K",
                    help="also K random small specs (seeded by --seed)")
    ap.add_argument("--mutate", type=int, default=0, metavar="K",
                    help="also K mutations per patched strategy, verify_local against verify")
    ap.add_argument("--commands", type=int, default=1, metavar="K",
                    help="1 to K changes per .edc, each next to its own random node (default 1)")
    ap.add_argument("--gr1py", action="store_true",
                    help="for the random specs, patch gr1py's strategies (needs gr1py)")
    args = ap.parse_args(argv)
    init = InitMode[args.init]
    corpus = None if str(args.corpus) == "none" or not args.corpus.is_dir() else args.corpus
    pool = games(init, corpus)
    if args.random:
        pool |= random_games(args.random, args.seed, init, args.gr1py)
    names = sorted(pool)
    if not names:
        ap.error(f"no spec is realizable and valid under {init.name}")
    rng = random.Random(args.seed)
    counts: Counter = Counter()
    t0 = time.perf_counter()
    for k in range(args.trials):
        name = names[k % len(names)]
        spec, game, strategy = pool[name]
        edc = change(rng, spec, strategy, args.commands)
        where = f"{name}: " + edc.replace("\n", " | ")
        try:
            changes = parse_edc(edc, spec, "<fuzz>")
        except InputError:
            counts["change outside the domains (skipped)"] += 1
            continue
        changed = apply_changes(game, changes)
        real = realizable(changed, init).realizable
        try:
            result, _, report = patch(game, strategy, changes, check="full", init=init)
        except PatchError as e:
            if real:
                counts["MISSED a realizable change"] += 1
                print("MISSED", where, e)
            else:
                counts["refused an unrealizable change"] += 1
            continue
        except Exception as e:  # the point of a fuzzer: report, go on
            counts["INTERNAL error"] += 1
            print("INTERNAL", where, f"{type(e).__name__}: {e}"[:300])
            continue
        if not verify(changed, result, init=init).ok or (not real and result.nodes):
            counts["INVALID result"] += 1
            print("INVALID", where)
        else:
            counts["patched" + (" (strategy unchanged)" if report.unchanged else "")
                   + (" after growing N" if report.grow_steps else "")] += 1
            region = neighbourhood_bdd(game, changes) & game.care
            for _ in range(args.mutate if result.nodes else 0):
                bad, how = mutant(rng, result)
                full = verify(changed, bad, init=init).ok
                local = verify_local(changed, strategy, bad, region, init=init, original_game=game)
                if local.ok != full:
                    counts["verify_local DISAGREED with verify"] += 1
                    print("DISAGREED", where, f"full {full}, local {local.ok}: {local.checks[0]}; {how}")
                else:
                    how = ("shared nodes" if "kept as they were" in local.checks[0]
                           else "key matching" if local.checks[0].startswith("incremental") else "full")
                    counts[f"mutants {'accepted' if full else 'rejected'} by both ({how})"] += 1
                base = Baseline()
                if not base.establish(game, strategy):
                    counts["mutants without a baseline (a bad unreachable cycle)"] += 1
                    continue
                local = verify_local(changed, strategy, bad, region, init=init, original_game=game, baseline=base)
                used = "baseline" in local.checks[0]
                if local.ok != full:
                    counts["verify_local DISAGREED with verify"] += 1
                    print("DISAGREED (baseline)", where, f"full {full}, local {local.ok}: {local.checks[0]}; {how}")
                elif local.ok and base.valid and not _same_facts(base, changed, bad):
                    counts["baseline WRONG after the check"] += 1
                    print("BASELINE", where, how)
                else:
                    counts[f"mutants {'accepted' if full else 'rejected'} by both "
                           f"({'with' if used else 'not using'} a baseline)"] += 1
    print(f"{args.trials} trials on {len(names)} specs, init {init.name}, seed {args.seed}, "
          f"1 to {args.commands} change(s) each, "
          f"{time.perf_counter() - t0:.0f} s")
    for what, n in sorted(counts.items()):
        print(f"  {n:6d}  {what}")
    bad = (counts["MISSED a realizable change"] + counts["INTERNAL error"] + counts["INVALID result"]
           + counts["verify_local DISAGREED with verify"] + counts["baseline WRONG after the check"])
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
