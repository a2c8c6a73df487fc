"""Random edge changes against the patcher, every result checked in full.

Run by hand (not collected by pytest; the CI tests do a small version of
it), e.g. ``python tests/bench/fuzz_patch.py --trials 2000 --seed 7``.

Per trial: one of the specs below and its synthesized strategy, a random
node ``v`` and one of its successors ``w``, one change next to them
(restrict the sys move v -> w, restrict the env move, relax a random env
move from v, blocksys w's sys values, blockenv w's env values), and N = the
states of the nodes within radius 0, 1 or 2 of ``v`` in the automaton.  The
patch (``check="full"``) must succeed exactly when the changed game is
realizable, and its result must pass the full ``verify`` against the
changed game.  Exit 1 if any trial missed a realizable change, returned an
invalid strategy or raised an internal error.
"""

from __future__ import annotations

import argparse
import random
import sys
import time
from collections import Counter
from pathlib import Path

from gr1patch.compiler import compile_spec
from gr1patch.grammar import parse_edc, parse_spec
from gr1patch.grammar.ast import InitMode
from gr1patch.grammar.errors import InputError
from gr1patch.solver.changes import apply_changes
from gr1patch.solver.patch import PatchError, patch
from gr1patch.solver.realizability import realizable
from gr1patch.solver.synth import Unrealizable, synthesize
from gr1patch.solver.verify import verify
from gr1patch.specs.families import arbiter, lift

CORPUS_SPECS = ("counter.spc", "counter3.spc", "adv.spc", "gridworld_env.spc", "gridworld_bool.spc",
                "gridworld_env_bool.spc", "trivial_partwin.spc")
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


def change(rng: random.Random, spec, strategy) -> str:
    """An .edc text: N around a random node, then one random change there."""
    nodes = strategy.nodes
    ne = len(spec.env_vars)
    v = rng.randrange(len(nodes))
    n = nodes[v]
    w = nodes[rng.choice(n.trans)] if n.trans else n

    def values(xs) -> str:
        return " ".join(str(x) for x in xs)

    kind = rng.choice(["restrict-sys", "restrict-env", "relax", "blocksys", "blockenv"])
    if kind == "restrict-sys":
        cmd = f"restrict {values(n.state)} {values(w.state)}"
    elif kind == "restrict-env":
        cmd = f"restrict {values(n.state)} {values(w.state[:ne])}"
    elif kind == "relax":
        env = [rng.randint(x.low, x.high) for x in spec.env_vars]
        cmd = f"relax {values(n.state)} {values(env)}"
    elif kind == "blocksys":
        cmd = f"blocksys {values(w.state[ne:])}"
    else:
        cmd = f"blockenv {values(w.state[:ne])}"
    near = frontier = {v}
    for _ in range(rng.choice([0, 1, 2])):
        frontier = ({x for u in frontier for x in nodes[u].trans}
                    | {u for u, m in enumerate(nodes) if frontier.intersection(m.trans)})
        near = near | frontier
    return "".join(values(nodes[u].state) + "\n" for u in sorted(near)) + cmd + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--init", default="ALL_ENV_EXIST_SYS_INIT", choices=[m.name for m in InitMode])
    ap.add_argument("--corpus", type=Path, default=DEFAULT_CORPUS,
                    help="gr1c corpus directory (its small specs join the families); 'none' to skip")
    args = ap.parse_args(argv)
    init = InitMode[args.init]
    corpus = None if str(args.corpus) == "none" or not args.corpus.is_dir() else args.corpus
    pool = games(init, corpus)
    names = sorted(pool)
    if not names:
        ap.error(f"no spec is realizable and valid under {init.name}")
    rng = random.Random(args.seed)
    counts: Counter = Counter()
    t0 = time.perf_counter()
    for k in range(args.trials):
        name = names[k % len(names)]
        spec, game, strategy = pool[name]
        edc = change(rng, spec, strategy)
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
    print(f"{args.trials} trials on {len(names)} specs, init {init.name}, seed {args.seed}, "
          f"{time.perf_counter() - t0:.0f} s")
    for what, n in sorted(counts.items()):
        print(f"  {n:6d}  {what}")
    bad = counts["MISSED a realizable change"] + counts["INTERNAL error"] + counts["INVALID result"]
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
