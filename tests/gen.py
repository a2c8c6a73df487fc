"""Hypothesis strategies for random small GR(1) specifications.

Import it from tests as a plain module (``from gen import specs`` with
``tests/`` on ``sys.path``, which pytest's rootdir conftest-less "rootdir"
insertion does, or ``import tests.gen``).

- ``specs(init=..., max_states=64)``: a ``Spec`` with 2 to 5 variables
  (Booleans and small integers ``[0,n]``, n in 1..3, so non-power-of-two
  domains occur), random formulas in every section, respecting the rules of
  FORMATS.md (primes only in TRANS sections, primed sys variables only in
  SYSTRANS, ENVINIT over env and SYSINIT over sys variables under the default
  interpretation, at most one of ENVINIT/SYSINIT under ONE_SIDE_INIT).
  Comparison constants range one beyond the domain on each side.
- ``reach_specs(init)``: the same, made a reachability game (``<> f``, the
  first sys goal, or no SYSGOAL).
- ``mutate(rng, strategy, v, kinds)``: one random change of a strategy's
  node, for checks that a verifier sees it.
- ``init_and_spec(reach=False)``: a random init interpretation with such a spec.
- ``spec_text(spec)``: the spec written as gr1c ``.spc`` text, every
  operator application parenthesised, so that ``parse_spec(spec_text(s))``
  means the same as ``s`` whatever the precedence rules.
- ``random_spec(rng)``: without hypothesis, for seeded loops (the gr1py
  cross-check, ``tests/bench/fuzz_patch.py --random``): ``.spc`` text with
  2 to 4 variables, fully parenthesised, comparison constants inside the
  domains (gr1py reads no negative numbers), env moves mostly guarded so
  that the environment seldom has no move.
"""

from __future__ import annotations

import dataclasses
import random

from hypothesis import strategies as st

from gr1patch.grammar.ast import (
    CMP_OPS,
    Binary,
    Cmp,
    Const,
    Expr,
    InitMode,
    Nary,
    Not,
    Spec,
    Var,
    Variable,
    fold,
)


@st.composite
def variables(draw, max_states: int = 64) -> tuple[tuple[Variable, ...], tuple[Variable, ...]]:
    """(env_vars, sys_vars): 2 to 5 variables, at least one sys variable."""
    n_env = draw(st.integers(0, 3))
    n_sys = draw(st.integers(max(1, 2 - n_env), min(3, 5 - n_env)))
    budget = max_states
    decls = []
    for k in range(n_env + n_sys):
        remaining = n_env + n_sys - k - 1
        # keep room for the rest as Booleans
        room = budget // (2**remaining)
        sizes = [2] + [s for s in (3, 4) if s <= room]
        size = draw(st.sampled_from(sizes)) if room >= 2 else 2
        if size == 2 and draw(st.booleans()):
            decls.append(None)  # Boolean
        else:
            decls.append((0, size - 1))
        budget //= size
    env = tuple(
        Variable(f"e{k}", d) for k, d in enumerate(decls[:n_env])
    )
    sys = tuple(
        Variable(f"s{k}", d) for k, d in enumerate(decls[n_env:])
    )
    return env, sys


def atoms(
    vs: list[Variable], primed_ok: set[str], current: bool = True, consts: bool = True
) -> st.SearchStrategy[Expr]:
    """Atoms over ``vs``: current values of all (unless ``current`` is
    False), primed values of ``primed_ok``; ``True``/``False`` if ``consts``
    (always when there is nothing else)."""
    choices = []
    for v in vs:
        options = ((False,) if current else ()) + ((True,) if v.name in primed_ok else ())
        for primed in options:
            if v.is_bool:
                choices.append(st.just(Var(v.name, primed)))
            # A Boolean compares as 0/1, also with numbers outside them.
            choices.append(
                st.builds(
                    Cmp,
                    st.just(v.name),
                    st.just(primed),
                    st.sampled_from(CMP_OPS),
                    st.one_of(st.integers(v.low, v.high), st.integers(v.low - 1, v.high + 1)),
                )
            )
    if consts or not choices:
        choices.append(st.builds(Const, st.booleans()))
    return st.one_of(*choices)


def formulas(
    vs: list[Variable],
    primed_ok: set[str] = frozenset(),
    max_leaves: int = 6,
    current: bool = True,
    consts: bool = True,
) -> st.SearchStrategy[Expr]:
    leaves = atoms(vs, set(primed_ok), current, consts)

    def extend(children):
        return st.one_of(
            st.builds(Not, children),
            st.builds(
                Nary,
                st.sampled_from(["&", "|"]),
                st.lists(children, min_size=2, max_size=3).map(tuple),
            ),
            st.builds(Binary, st.sampled_from(["->", "<->"]), children, children),
        )

    return st.recursive(leaves, extend, max_leaves=max_leaves)


def transitions(vs: list[Variable], primed_ok: set[str]) -> st.SearchStrategy[Expr]:
    """A TRANS conjunct: mostly the usual ``guard -> constraint on next values``
    (which makes for games with some play in them), sometimes any formula."""
    guarded = st.builds(
        Binary,
        st.just("->"),
        formulas(vs, max_leaves=3, consts=False),
        formulas(vs, primed_ok, max_leaves=3, current=False, consts=False),
    )
    return st.one_of(guarded, guarded, formulas(vs, primed_ok))


@st.composite
def specs(draw, init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT, max_states: int = 64) -> Spec:
    """A random small spec valid under the initial-condition interpretation ``init``."""
    init = InitMode(init)
    env, sys = draw(variables(max_states))
    allv = list(env + sys)
    env_names = {v.name for v in env}
    all_names = {v.name for v in allv}

    def maybe(strategy):
        return draw(st.one_of(st.none(), strategy))

    if init is InitMode.ALL_ENV_EXIST_SYS_INIT:
        env_init = maybe(formulas(list(env))) if env else None
        sys_init = maybe(formulas(list(sys)))
    else:
        env_init = maybe(formulas(allv))
        sys_init = maybe(formulas(allv))
        if init is InitMode.ONE_SIDE_INIT and env_init is not None and sys_init is not None:
            if draw(st.booleans()):
                env_init = None
            else:
                sys_init = None
    def some(strategy, lo, hi):
        return tuple(draw(strategy) for _ in range(draw(st.integers(lo, hi))))

    env_trans = some(transitions(allv, env_names), 0, 2)
    sys_trans = some(transitions(allv, all_names), 0, 3)
    env_goals = some(formulas(allv, max_leaves=3, consts=False), 0, 2)
    sys_goals = some(formulas(allv, max_leaves=3, consts=False), 0, 3)
    return Spec(
        env_vars=env,
        sys_vars=sys,
        env_init=env_init,
        sys_init=sys_init,
        env_trans=env_trans,
        sys_trans=sys_trans,
        env_goals=env_goals,
        sys_goals=sys_goals,
        file="<generated>",
    )


def reach_specs(init: InitMode = InitMode.ALL_ENV_EXIST_SYS_INIT, max_states: int = 64):
    """A random small reachability game (gr1c's ``rg``): SYSGOAL ``<> f`` or empty."""
    return specs(init, max_states).map(
        lambda s: dataclasses.replace(s, sys_goals=s.sys_goals[:1], reach=bool(s.sys_goals))
    )


@st.composite
def init_and_spec(draw, reach: bool = False) -> tuple[InitMode, Spec]:
    """(init, spec): an init interpretation and a spec valid under it
    (with ``reach``, a reachability game)."""
    init = draw(st.sampled_from(list(InitMode)))
    return init, draw((reach_specs if reach else specs)(init))


# -- printing -----------------------------------------------------------------


def formula_text(e: Expr) -> str:
    """gr1c syntax for ``e``, every operator application in parentheses."""

    def leaf(x):
        if isinstance(x, Const):
            return "True" if x.value else "False"
        prime = "'" if x.primed else ""
        if isinstance(x, Var):
            return x.name + prime
        return f"{x.name}{prime} {x.op} {x.value}"

    def node(x, args):
        if isinstance(x, Not):
            return f"(!{args[0]})"
        if isinstance(x, Nary):
            return "(" + f" {x.op} ".join(args) + ")"
        return f"({args[0]} {x.op} {args[1]})"

    return fold(e, leaf, node)


def _decl(v: Variable) -> str:
    return v.name if v.is_bool else f"{v.name} [{v.low},{v.high}]"


def spec_text(spec: Spec) -> str:
    """The spec as ``.spc`` text (sections in the usual order)."""

    def init(e):
        return formula_text(e) if e is not None else ""

    def conj(prefix, es):
        return " & ".join(f"{prefix}{formula_text(e)}" for e in es)

    lines = [
        "ENV: " + " ".join(_decl(v) for v in spec.env_vars) + ";",
        "SYS: " + " ".join(_decl(v) for v in spec.sys_vars) + ";",
        f"ENVINIT: {init(spec.env_init)};",
        f"SYSINIT: {init(spec.sys_init)};",
        f"ENVTRANS: {conj('[]', spec.env_trans)};",
        f"SYSTRANS: {conj('[]', spec.sys_trans)};",
        f"ENVGOAL: {conj('[]<>', spec.env_goals)};",
        f"SYSGOAL: {conj('<>' if spec.reach else '[]<>', spec.sys_goals)};",
    ]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------ seeded, plain

OPS = ("=", "!=", "<", "<=", ">", ">=")


def _atom(rng: random.Random, variables, primed) -> str:
    name, high = rng.choice(variables)
    p = "'" if name in primed and rng.random() < 0.6 else ""
    if high is None and rng.random() < 0.6:
        return name + p
    return f"({name}{p} {rng.choice(OPS)} {rng.randint(0, high or 1)})"


def _formula(rng: random.Random, variables, primed=frozenset(), depth: int = 2) -> str:
    if depth == 0 or rng.random() < 0.3:
        return _atom(rng, variables, primed) if rng.random() < 0.95 else rng.choice(("True", "False"))
    op = rng.choice(("&", "|", "->", "<->", "!"))
    if op == "!":
        return f"(!{_formula(rng, variables, primed, depth - 1)})"
    return f"({_formula(rng, variables, primed, depth - 1)} {op} {_formula(rng, variables, primed, depth - 1)})"


def random_spec(rng: random.Random) -> str:
    env = [(f"e{k}", rng.choice((None, 1, 2))) for k in range(rng.randint(1, 2))]
    sys_ = [(f"s{k}", rng.choice((None, 1, 2))) for k in range(rng.randint(1, 2))]
    both = env + sys_
    env_names = frozenset(n for n, _ in env)
    all_names = env_names | {n for n, _ in sys_}
    decl = lambda v: v[0] if v[1] is None else f"{v[0]} [0,{v[1]}]"  # noqa: E731
    # Mostly guarded env moves, so that the environment seldom lacks a move.
    env_trans = [f"({_formula(rng, both, depth=1)} -> {_formula(rng, env, env_names, 1)})"
                 if rng.random() < 0.8 else _formula(rng, both, env_names) for _ in range(rng.randint(0, 2))]
    sys_trans = [_formula(rng, both, all_names) for _ in range(rng.randint(1, 2))]
    env_goals = [_formula(rng, both, depth=1) for _ in range(rng.randint(0, 1))]
    sys_goals = [_formula(rng, both, depth=1) for _ in range(rng.randint(1, 2))]
    lines = [
        "ENV: " + " ".join(map(decl, env)) + ";",
        "SYS: " + " ".join(map(decl, sys_)) + ";",
        "ENVINIT: " + (_formula(rng, env, depth=1) if rng.random() < 0.7 else "") + ";",
        "SYSINIT: " + (_formula(rng, sys_, depth=1) if rng.random() < 0.7 else "") + ";",
        "SYSTRANS: " + " & ".join(f"[]{f}" for f in sys_trans) + ";",
        "SYSGOAL: " + " & ".join(f"[]<>{f}" for f in sys_goals) + ";",
    ]
    if env_trans:
        lines.append("ENVTRANS: " + " & ".join(f"[]{f}" for f in env_trans) + ";")
    if env_goals:
        lines.append("ENVGOAL: " + " & ".join(f"[]<>{f}" for f in env_goals) + ";")
    return "\n".join(lines) + "\n"


#: What ``mutate`` may do to a node.
MUTATIONS = ("drop", "redirect", "rgrad", "mode", "initial", "state", "dangling", "gone")


def mutate(rng: random.Random, strategy, v: int, kinds=MUTATIONS) -> str:
    """One random change, of one of ``kinds``, to node ``v`` of ``strategy``
    (in place; the caller copies first what must stay intact); its kind.
    "dangling" adds a successor id past the end; "gone" drops the last node,
    so that its predecessors point past the end."""
    nodes = strategy.nodes
    node = nodes[v]
    what = rng.choice(list(kinds))
    if what == "drop" and node.trans:
        node.trans.pop(rng.randrange(len(node.trans)))
    elif what in ("drop", "redirect") and not node.trans:
        node.trans.append(rng.randrange(len(nodes)))
    elif what == "redirect":
        node.trans[rng.randrange(len(node.trans))] = rng.randrange(len(nodes))
    elif what == "rgrad":
        node.rgrad = rng.choice([0, -1, node.rgrad + 1, rng.randrange(0, max(n.rgrad for n in nodes) + 2)])
    elif what == "mode":
        node.mode = rng.randrange(max(n.mode for n in nodes) + 2)
    elif what == "initial":
        node.initial = not node.initial
    elif what == "state":
        node.state = nodes[rng.randrange(len(nodes))].state
    elif what == "dangling":
        node.trans.append(len(nodes) + rng.randrange(3))
    elif len(nodes) > 1:
        nodes.pop()
    return what
