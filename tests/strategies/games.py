"""Random small valid GR(1) games (Game IR) for property tests.

A drawn game has 1–5 environment and 1–5 system variables — booleans, small integer ranges
(including non-powers-of-two such as 0..2 or 1..5, and negative bounds) and small enumerations —
with ``min_bits``..``max_bits`` bits of state in all (a domain of k values counts ⌈log₂ k⌉ bits),
and random conjuncts in every section that respect the IR's priming rules: initial conditions read
current values only, ρe reads next values of environment variables only, ρs and the liveness
formulas may read every next value.  Formulas use the boolean connectives, ``if-then-else``,
comparisons and ``+``/``-`` of variables and constants.

The shapes are biased towards guarded constraints (``guard → constraint``), so that roughly half
the games are realizable (see ``tests/test_reference_solver.py::test_random_games_split``).

Usage::

    from hypothesis import given
    from strategies.games import games

    @given(games(max_bits=6))
    def test_something(game): ...
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from hypothesis import strategies as st
from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    CompareOp,
    Conjunct,
    Const,
    Domain,
    EnumDomain,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Ite,
    Not,
    Or,
    Owner,
    Sub,
    Var,
    Variable,
    Xor,
)

ENUM_DOMAINS = (
    EnumDomain(("red", "green")),
    EnumDomain(("a", "b", "c")),
    EnumDomain(("n", "e", "s", "w")),
)
"""Enumerations are drawn from a few fixed domains so that two variables may share one."""

INT_DOMAINS = (
    IntDomain(0, 1),
    IntDomain(0, 2),
    IntDomain(0, 3),
    IntDomain(1, 5),
    IntDomain(-1, 1),
    IntDomain(2, 4),
)

ORDER_OPS: tuple[CompareOp, ...] = ("=", "!=", "<", "<=", ">", ">=")


def bits(domain: Domain) -> int:
    """⌈log₂ |domain|⌉, at least 1: the bits a domain takes in a binary encoding."""
    return max(1, math.ceil(math.log2(domain.size())))


@st.composite
def domains(draw: st.DrawFn, budget: int) -> Domain:
    """A domain of at most ``budget`` bits (``budget`` ≥ 1)."""
    choices: list[Domain] = [BoolDomain(), BoolDomain()]
    choices += [d for d in INT_DOMAINS + ENUM_DOMAINS if bits(d) <= budget]
    return draw(st.sampled_from(choices))


@st.composite
def variable_sets(draw: st.DrawFn, min_bits: int = 2, max_bits: int = 10) -> tuple[Variable, ...]:
    """1–5 env and 1–5 sys variables with ``min_bits``..``max_bits`` bits in all."""
    total = draw(st.integers(max(2, min_bits), max(2, max_bits)))
    n_env = draw(st.integers(1, min(5, total - 1)))
    n_sys = draw(st.integers(1, min(5, total - n_env)))
    owners: list[Owner] = ["env" if k < n_env else "sys" for k in range(n_env + n_sys)]
    # every variable takes at least one bit; spread the rest of the budget over them
    spare = total - len(owners)
    result: list[Variable] = []
    for k, owner in enumerate(owners):
        domain = draw(domains(1 + spare))
        spare -= bits(domain) - 1
        name = f"e{k}" if owner == "env" else f"s{k - n_env}"
        result.append(Variable(name, domain, owner))
    return tuple(result)


class _Scope:
    """Which variables a formula may read, and which of them primed."""

    def __init__(self, variables: Sequence[Variable], primable: Sequence[str], p_prime: float):
        self.variables = list(variables)
        self.primable = set(primable)
        self.p_prime = p_prime

    def of(self, kind: type) -> list[Variable]:
        return [v for v in self.variables if isinstance(v.domain, kind)]


@st.composite
def _ref(draw: st.DrawFn, scope: _Scope, v: Variable) -> Var:
    primed = v.name in scope.primable and draw(st.floats(0, 1)) < scope.p_prime
    return Var(v.name, primed)


@st.composite
def _int_term(draw: st.DrawFn, scope: _Scope) -> Expr:
    ints = scope.of(IntDomain)
    if not ints:
        return Const(draw(st.integers(-1, 3)))
    a = draw(st.sampled_from(ints))
    ref_a = draw(_ref(scope, a))
    shape = draw(
        st.sampled_from(["var", "var", "plus-const", "minus-const", "plus-var", "minus-var"])
    )
    if shape == "var":
        return ref_a
    if shape in ("plus-const", "minus-const"):
        k = Const(draw(st.integers(1, 2)))
        return Add(ref_a, k) if shape == "plus-const" else Sub(ref_a, k)
    ref_b = draw(_ref(scope, draw(st.sampled_from(ints))))
    return Add(ref_a, ref_b) if shape == "plus-var" else Sub(ref_a, ref_b)


@st.composite
def _step(draw: st.DrawFn, scope: _Scope, v: Variable) -> Expr:
    """A relation between a variable's next and current value: the game's dynamics."""
    now, nxt = Var(v.name), Var(v.name, True)
    if isinstance(v.domain, BoolDomain):
        return Iff(nxt, now) if draw(st.booleans()) else Xor(nxt, now)
    if isinstance(v.domain, EnumDomain):
        op: CompareOp = draw(st.sampled_from(["=", "!="]))
        return Compare(op, nxt, now)
    k = draw(st.integers(-1, 1))
    rhs: Expr = now if k == 0 else Add(now, Const(1)) if k > 0 else Sub(now, Const(1))
    return Compare(draw(st.sampled_from(ORDER_OPS)), nxt, rhs)


@st.composite
def _atom(draw: st.DrawFn, scope: _Scope) -> Expr:
    kinds = ["const"]
    if scope.of(BoolDomain):
        kinds += ["bool"] * 4
    if scope.of(IntDomain):
        kinds += ["int-const"] * 3 + ["int-term"] * 2
    if scope.of(EnumDomain):
        kinds += ["enum-const"] * 2 + ["enum-var"]
    steppable = [v for v in scope.variables if v.name in scope.primable]
    if steppable and scope.p_prime > 0:
        kinds += ["step"] * 3
    kind = draw(st.sampled_from(kinds))
    if kind == "step":
        return draw(_step(scope, draw(st.sampled_from(steppable))))
    if kind == "const":
        return Const(draw(st.booleans()))
    if kind == "bool":
        ref = draw(_ref(scope, draw(st.sampled_from(scope.of(BoolDomain)))))
        return Not(ref) if draw(st.booleans()) else ref
    if kind == "int-const":
        v = draw(st.sampled_from(scope.of(IntDomain)))
        assert isinstance(v.domain, IntDomain)
        c = draw(st.integers(v.domain.lo - 1, v.domain.hi + 1))
        return Compare(draw(st.sampled_from(ORDER_OPS)), draw(_ref(scope, v)), Const(c))
    if kind == "int-term":
        lhs: Expr = draw(_int_term(scope))
        rhs: Expr = draw(_int_term(scope))
        if draw(st.integers(0, 5)) == 0:
            cond = draw(_atom(_Scope(scope.of(BoolDomain), sorted(scope.primable), scope.p_prime)))
            lhs = Ite(cond, lhs, Const(draw(st.integers(0, 2))))
        return Compare(draw(st.sampled_from(ORDER_OPS)), lhs, rhs)
    v = draw(st.sampled_from(scope.of(EnumDomain)))
    assert isinstance(v.domain, EnumDomain)
    op: CompareOp = draw(st.sampled_from(["=", "=", "!="]))
    if kind == "enum-var":
        same = [w for w in scope.of(EnumDomain) if w.domain == v.domain]
        return Compare(op, draw(_ref(scope, v)), draw(_ref(scope, draw(st.sampled_from(same)))))
    return Compare(op, draw(_ref(scope, v)), Const(draw(st.sampled_from(v.domain.symbols))))


@st.composite
def formulas(draw: st.DrawFn, scope: _Scope, depth: int = 2) -> Expr:
    """A random formula over ``scope`` of at most ``depth`` connective levels."""
    if depth == 0 or draw(st.integers(0, 2)) == 0:
        return draw(_atom(scope))
    op = draw(st.sampled_from(["not", "and", "and", "or", "or", "implies", "iff", "xor", "ite"]))
    sub = formulas(scope, depth - 1)
    if op == "not":
        return Not(draw(sub))
    if op in ("and", "or"):
        args = tuple(draw(st.lists(sub, min_size=2, max_size=3)))
        return And(args) if op == "and" else Or(args)
    if op == "ite":
        return Ite(draw(sub), draw(sub), draw(sub))
    lhs, rhs = draw(sub), draw(sub)
    if op == "implies":
        return Implies(lhs, rhs)
    return Iff(lhs, rhs) if op == "iff" else Xor(lhs, rhs)


@st.composite
def _guarded(draw: st.DrawFn, guard_scope: _Scope, body_scope: _Scope, bare: bool = True) -> Expr:
    """Mostly ``guard → body`` with the body reading next values; sometimes (``bare``) a formula."""
    if bare and draw(st.integers(0, 3)) == 0:
        return draw(formulas(body_scope))
    return Implies(draw(formulas(guard_scope, 1)), draw(formulas(body_scope, 1)))


@st.composite
def _dynamics(draw: st.DrawFn, v: Variable, guards: _Scope) -> Expr:
    """A conjunct that limits how ``v`` may change in one step; staying put is always allowed.

    Integers move by at most one (|v′ − v| ≤ 1); booleans and enumerations change only when a
    guard on current values holds.  These give random games the reachability structure (a robot
    moving cell by cell) that makes winning regions non-trivial.
    """
    now, nxt = Var(v.name), Var(v.name, True)
    if isinstance(v.domain, IntDomain):
        return And((Compare("<=", nxt, Add(now, Const(1))), Compare(">=", nxt, Sub(now, Const(1)))))
    return Or((Compare("=", nxt, now), draw(formulas(guards, 1))))


@st.composite
def _section(
    draw: st.DrawFn, name: str, shape: st.SearchStrategy[Expr], most: int, least: int = 0
) -> tuple[Conjunct, ...]:
    """``least``..``most`` conjuncts, each count equally likely (``st.lists`` favours few)."""
    count = draw(st.integers(least, most)) if most > least else least
    items = [draw(shape) for _ in range(count)]
    return tuple(Conjunct(f, label=f"{name} {k}") for k, f in enumerate(items))


@st.composite
def games(
    draw: st.DrawFn,
    min_bits: int = 2,
    max_bits: int = 10,
    max_env_liveness: int = 2,
    max_sys_liveness: int = 3,
) -> Game:
    """A random valid game of ``min_bits``..``max_bits`` bits of state (see the module doc)."""
    variables = draw(variable_sets(min_bits, max_bits))
    env = [v for v in variables if v.owner == "env"]
    sys_ = [v for v in variables if v.owner == "sys"]
    env_names = [v.name for v in env]
    sys_names = [v.name for v in sys_]
    current = _Scope(variables, [], 0.0)
    # θe reads environment variables, sometimes system ones too (∀e. (∃s. θe) → …)
    theta_e_scope = current if draw(st.integers(0, 4)) == 0 else _Scope(env, [], 0.0)
    env_next = _Scope(env, env_names, 0.7)
    # ρs: a guard on current values and the environment's move, a body mostly on the system's move
    sys_guard = _Scope(variables, env_names, 0.5)
    if draw(st.integers(0, 3)) == 0:
        sys_body = _Scope(variables, env_names + sys_names, 0.6)
    else:
        sys_body = _Scope(sys_, sys_names, 0.8)
    live = _Scope(variables, env_names + sys_names, draw(st.sampled_from([0.0, 0.0, 0.3])))
    # liveness: often a single atom (a target value to reach), as in a robot's goals
    live_formulas = st.one_of(_atom(live), formulas(live, 1))
    env_dynamics = tuple(
        Conjunct(draw(_dynamics(v, current)), label=f"env_dynamics {v.name}")
        for v in env
        if draw(st.booleans())
    )
    sys_dynamics = tuple(
        Conjunct(draw(_dynamics(v, current)), label=f"sys_dynamics {v.name}")
        for v in sys_
        if draw(st.booleans())
    )
    env_guarded = _guarded(current, env_next, bare=False)
    return Game(
        name="random",
        variables=variables,
        env_init=draw(_section("env_init", formulas(theta_e_scope, 1), 2)),
        sys_init=draw(_section("sys_init", formulas(current, 1), 2)),
        env_safety=env_dynamics + draw(_section("env_safety", env_guarded, 2)),
        sys_safety=sys_dynamics + draw(_section("sys_safety", _guarded(sys_guard, sys_body), 3)),
        env_liveness=draw(_section("env_liveness", live_formulas, max_env_liveness)),
        sys_liveness=draw(_section("sys_liveness", live_formulas, max_sys_liveness)),
    )
