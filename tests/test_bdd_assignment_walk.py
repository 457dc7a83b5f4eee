"""``Manager.assignment_walk``: one walk shared by many functions over the same variables lists,
for each, what ``assignments`` lists (every satisfying assignment, least first) and what brute
force over a truth table finds — on every back end, in level order and out of it, whatever
sub-diagrams earlier calls left in the walk's memo."""

from __future__ import annotations

import itertools
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.compiler.bdd.cudd_backend import CuddManager
from stride.compiler.bdd.oxidd_backend import OxiddManager

N = 7
CONFIGS = ("oxidd", "oxidd-bdd", "cudd")
Expr = tuple[Any, ...]

formulas: st.SearchStrategy[Expr] = st.recursive(
    st.one_of(st.tuples(st.just("var"), st.integers(0, N - 1)),
              st.tuples(st.just("const"), st.booleans())),
    lambda sub: st.one_of(
        st.tuples(st.just("not"), sub),
        st.tuples(st.sampled_from(["and", "or", "xor"]), sub, sub),
    ),
    max_leaves=10,
)


def fresh(config: str) -> Any:
    m: Any
    if config == "oxidd":
        m = OxiddManager("bcdd", node_capacity=1 << 16, cache_capacity=1 << 10)
    elif config == "oxidd-bdd":
        m = OxiddManager("bdd", node_capacity=1 << 16, cache_capacity=1 << 10)
    else:
        m = CuddManager(reordering=False)
    for i in range(N):
        m.add_var(f"x{i}")
    return m


_MANAGERS: dict[str, Any] = {}


def shared(config: str) -> Any:
    if config not in _MANAGERS:
        _MANAGERS[config] = fresh(config)
    return _MANAGERS[config]


def ev(e: Expr, a: dict[int, bool]) -> bool:
    op = e[0]
    if op == "var":
        return a.get(e[1], False)
    if op == "const":
        return bool(e[1])
    if op == "not":
        return not ev(e[1], a)
    left, right = ev(e[1], a), ev(e[2], a)
    return {"and": left and right, "or": left or right, "xor": left != right}[op]


def build(m: Any, e: Expr) -> Any:
    op = e[0]
    if op == "var":
        return m.var(e[1])
    if op == "const":
        return m.true if e[1] else m.false
    if op == "not":
        return ~build(m, e[1])
    left, right = build(m, e[1]), build(m, e[2])
    return {"and": left & right, "or": left | right, "xor": left ^ right}[op]


def support(e: Expr) -> set[int]:
    if e[0] == "var":
        return {e[1]}
    if e[0] == "const":
        return set()
    return set().union(*(support(sub) for sub in e[1:]))


def brute_force(e: Expr, over: list[int]) -> list[tuple[bool, ...]]:
    """The satisfying assignments to ``over``, least first (itertools.product's order:
    False before True, the first variable most significant)."""
    return [values for values in itertools.product((False, True), repeat=len(over))
            if ev(e, dict(zip(over, values, strict=True)))]


def essential(e: Expr) -> set[int]:
    """The variables ``e`` depends on (its syntactic support may mention more)."""
    return {v for v in support(e)
            if any(ev(e, {**a, v: False}) != ev(e, {**a, v: True})
                   for bits in itertools.product((False, True), repeat=N)
                   for a in [dict(enumerate(bits))])}


@settings(max_examples=60, deadline=None)
@given(st.lists(formulas, min_size=1, max_size=6), st.permutations(list(range(N))),
       st.sets(st.integers(0, N - 1)), st.sampled_from(CONFIGS))
def test_a_shared_walk_lists_what_assignments_and_brute_force_list(
    es: list[Expr], order: list[int], extra: set[int], config: str
) -> None:
    """One walk over ``over`` (level order or a permutation of it) for several functions, which
    share sub-diagrams when they share subformulas; each call's list equals ``assignments``'
    and brute force's, and a second call (from the memo) the same again."""
    m = shared(config)
    cover = set().union(*(support(e) for e in es)) | extra
    for over in (sorted(cover), [v for v in order if v in cover]):
        walk = m.assignment_walk(over)
        for e in [*es, *es]:
            got = walk(build(m, e))
            assert got == m.assignments(build(m, e), over) == brute_force(e, over), (e, over)
            got.clear()  # the caller's list: changing it leaves the memo alone
        assert [walk(build(m, e)) for e in es] == [brute_force(e, over) for e in es]


@settings(max_examples=40, deadline=None)
@given(formulas, st.sampled_from(CONFIGS))
def test_a_walk_refuses_a_function_outside_its_variables(e: Expr, config: str) -> None:
    m = shared(config)
    needed = essential(e)
    if not needed:
        return
    over = sorted(set(range(N)) - {min(needed)})
    walk = m.assignment_walk(over)
    assert len(walk(m.true)) == 1 << len(over)  # memo entries first
    with pytest.raises(ValueError, match="not among those"):
        walk(build(m, e))
    with pytest.raises(ValueError, match="not among those"):  # and again, from the memo
        walk(build(m, e))


def test_walk_edge_cases() -> None:
    for config in CONFIGS:
        m = shared(config)
        x, y = m.var(0), m.var(1)
        assert m.assignment_walk([])(m.true) == [()]
        assert m.assignment_walk([])(m.false) == []
        walk = m.assignment_walk([1, 0])
        assert walk(m.false) == []
        assert walk(x ^ y) == [(False, True), (True, False)]
        assert walk(x) == [(False, True), (True, True)]
        assert walk(m.true) == [(a, b) for a in (False, True) for b in (False, True)]
        with pytest.raises(ValueError, match="repeat"):
            m.assignment_walk([0, 0])
        with pytest.raises(ValueError, match="does not exist"):
            m.assignment_walk([0, N])


def test_cudd_walk_follows_a_reordering() -> None:
    """CUDD may reorder between calls: the walk is made afresh for the new levels."""
    m = CuddManager(reordering=False)
    for i in range(4):
        m.add_var(f"x{i}")
    f = (m.var(0) & m.var(3)) | (m.var(1) & ~m.var(2))
    over = [0, 1, 2, 3]
    walk = m.assignment_walk(over)
    before = walk(f)
    m.dd_bdd.reorder({"x3": 0, "x2": 1, "x1": 2, "x0": 3})
    assert m.level_order() == [3, 2, 1, 0]
    after = walk(f)
    assert before == after == m.assignments(f, over)
    assert after == [values for values in itertools.product((False, True), repeat=4)
                     if (values[0] and values[3]) or (values[1] and not values[2])]
