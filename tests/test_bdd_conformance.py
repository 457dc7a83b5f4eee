"""One conformance suite for every BDD back end (the protocol in compiler/bdd/protocol.py).

Each back end is injected by the ``mgr`` fixture, as dd's tests/common.py does.  Random formulas
over six variables are drawn by hypothesis; every operation is compared with a truth table
computed here by evaluating the formula on all 64 assignments, never with the back end.
"""

from __future__ import annotations

import itertools
import re
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st
from stride.compiler.bdd import BACKENDS, make_manager
from stride.compiler.bdd.cudd_backend import CuddManager
from stride.compiler.bdd.oxidd_backend import OxiddManager

N = 6
ALL = range(1 << N)  # assignment a gives variable i the value bit i of a
CONFIGS = ("oxidd", "oxidd-bdd", "cudd")

Expr = tuple[Any, ...]
Table = int  # bit a set <=> the function is true under assignment a


def fresh(config: str, num_vars: int = N) -> Any:
    """A manager with ``num_vars`` variables x0, x1, … (small caches: tests build tiny BDDs)."""
    m: Any
    if config == "oxidd":
        m = OxiddManager("bcdd", node_capacity=1 << 20, cache_capacity=1 << 12)
    elif config == "oxidd-bdd":
        m = OxiddManager("bdd", node_capacity=1 << 20, cache_capacity=1 << 12)
    else:
        m = CuddManager(reordering=False)
    for i in range(num_vars):
        assert m.add_var(f"x{i}") == i
    return m


_MANAGERS: dict[str, Any] = {}


def shared(config: str) -> Any:
    """One manager per back end for all hypothesis examples (never reordered or extended)."""
    if config not in _MANAGERS:
        _MANAGERS[config] = fresh(config)
    return _MANAGERS[config]


@pytest.fixture(scope="module", params=CONFIGS)
def config(request: pytest.FixtureRequest) -> str:
    return str(request.param)


@pytest.fixture(scope="module")
def mgr(config: str) -> Any:
    return shared(config)


# -- formulas and their truth tables ---------------------------------------------------------

variables = st.integers(0, N - 1)
formulas: st.SearchStrategy[Expr] = st.recursive(
    st.one_of(st.tuples(st.just("var"), variables), st.tuples(st.just("const"), st.booleans())),
    lambda sub: st.one_of(
        st.tuples(st.just("not"), sub),
        st.tuples(st.sampled_from(["and", "or", "xor"]), sub, sub),
        st.tuples(st.just("ite"), sub, sub, sub),
    ),
    max_leaves=12,
)
var_subsets = st.sets(variables)


def ev(e: Expr, a: int) -> bool:
    """The value of formula ``e`` under assignment ``a``."""
    op = e[0]
    if op == "var":
        return bool(a >> e[1] & 1)
    if op == "const":
        return bool(e[1])
    if op == "not":
        return not ev(e[1], a)
    if op == "and":
        return ev(e[1], a) and ev(e[2], a)
    if op == "or":
        return ev(e[1], a) or ev(e[2], a)
    if op == "xor":
        return ev(e[1], a) != ev(e[2], a)
    assert op == "ite"
    return ev(e[2], a) if ev(e[1], a) else ev(e[3], a)


def table_of(pred: Callable[[int], bool]) -> Table:
    return sum(1 << a for a in ALL if pred(a))


def truth(e: Expr) -> Table:
    return table_of(lambda a: ev(e, a))


def value(t: Table, a: int) -> bool:
    return bool(t >> a & 1)


def build(m: Any, e: Expr) -> Any:
    """The BDD of ``e`` through the protocol's operators."""
    op = e[0]
    if op == "var":
        return m.var(e[1])
    if op == "const":
        return m.true if e[1] else m.false
    if op == "not":
        return ~build(m, e[1])
    if op == "ite":
        return m.ite(build(m, e[1]), build(m, e[2]), build(m, e[3]))
    f, g = build(m, e[1]), build(m, e[2])
    return f & g if op == "and" else f | g if op == "or" else f ^ g


def assignment(a: int) -> dict[int, bool]:
    return {i: bool(a >> i & 1) for i in range(N)}


def table(m: Any, f: Any) -> Table:
    """The truth table of a BDD, read by full cofactors (each must be a constant)."""
    out = 0
    for a in ALL:
        r = m.restrict(f, assignment(a))
        assert r == m.true or r == m.false, "a full cofactor must be constant"
        out |= (r == m.true) << a
    return out


def from_table(m: Any, t: Table) -> Any:
    """The BDD of a truth table as a disjunction of minterms."""
    f = m.false
    for a in ALL:
        if value(t, a):
            cube = m.true
            for i in range(N):
                cube = cube & (m.var(i) if a >> i & 1 else ~m.var(i))
            f = f | cube
    return f


def flip(a: int, vs: Sequence[int], bits: int) -> int:
    """``a`` with the variables ``vs`` set to the bits of ``bits``."""
    for k, v in enumerate(vs):
        a = a & ~(1 << v) | (bits >> k & 1) << v
    return a


def support_of(t: Table) -> frozenset[int]:
    return frozenset(i for i in range(N) if any(value(t, a) != value(t, a ^ 1 << i) for a in ALL))


def least(t: Table, over: Sequence[int]) -> dict[int, bool] | None:
    """Brute force: the first satisfying assignment to ``over`` in lexicographic order."""
    for bits in itertools.product((False, True), repeat=len(over)):
        a = sum(1 << v for v, b in zip(over, bits, strict=True) if b)
        if value(t, a):
            return dict(zip(over, bits, strict=True))
    return None


# -- constants, variables, operators ---------------------------------------------------------


def test_constants_and_variables(mgr: Any) -> None:
    assert mgr.true != mgr.false
    assert ~mgr.true == mgr.false and ~mgr.false == mgr.true
    assert mgr.num_vars == N
    assert [mgr.var_name(i) for i in range(N)] == [f"x{i}" for i in range(N)]
    assert table(mgr, mgr.true) == (1 << (1 << N)) - 1
    assert table(mgr, mgr.false) == 0
    for i in range(N):
        assert table(mgr, mgr.var(i)) == table_of(lambda a, i=i: bool(a >> i & 1))
        assert mgr.var(i) == mgr.var(i) and hash(mgr.var(i)) == hash(mgr.var(i))
        assert mgr.support(mgr.var(i)) == {i}


@given(e=formulas)
def test_operators_match_truth_tables(mgr: Any, e: Expr) -> None:
    f = build(mgr, e)
    t = truth(e)
    assert table(mgr, f) == t, e
    assert f == from_table(mgr, t), e  # canonical: equal functions are equal nodes
    assert hash(f) == hash(from_table(mgr, t))
    assert table(mgr, ~f) == t ^ ((1 << (1 << N)) - 1)


@given(c=formulas, t=formulas, e=formulas)
def test_ite(mgr: Any, c: Expr, t: Expr, e: Expr) -> None:
    f = mgr.ite(build(mgr, c), build(mgr, t), build(mgr, e))
    assert table(mgr, f) == truth(("ite", c, t, e))


def test_functions_are_dict_keys(mgr: Any) -> None:
    x, y = mgr.var(0), mgr.var(1)
    seen = {x & y: "and", x | y: "or", x ^ y: "xor"}
    assert seen[~(~x | ~y)] == "and"
    assert seen[~(~x & ~y)] == "or"
    assert seen[(x & ~y) | (~x & y)] == "xor"
    assert len({x & y, y & x, ~(~y | ~x)}) == 1


# -- quantification and the relational product ----------------------------------------------


@given(e=formulas, vs=var_subsets)
def test_exists_forall(mgr: Any, e: Expr, vs: set[int]) -> None:
    f, t, order = build(mgr, e), truth(e), sorted(vs)
    ex = mgr.exists(f, mgr.varset(vs))
    fa = mgr.forall(f, mgr.varset(vs))
    span = range(1 << len(order))
    assert table(mgr, ex) == table_of(lambda a: any(value(t, flip(a, order, b)) for b in span))
    assert table(mgr, fa) == table_of(lambda a: all(value(t, flip(a, order, b)) for b in span))
    assert mgr.support(ex) <= support_of(t) - vs
    assert mgr.varset(vs).vars == frozenset(vs)


@given(e1=formulas, e2=formulas, vs=var_subsets)
def test_and_exists_is_exists_of_and(mgr: Any, e1: Expr, e2: Expr, vs: set[int]) -> None:
    f, g = build(mgr, e1), build(mgr, e2)
    vset = mgr.varset(vs)
    assert mgr.and_exists(f, g, vset) == mgr.exists(f & g, vset)
    order = sorted(vs)
    t = truth(("and", e1, e2))
    expected = table_of(lambda a: any(value(t, flip(a, order, b)) for b in range(1 << len(order))))
    assert table(mgr, mgr.and_exists(f, g, vset)) == expected


# -- substitution ----------------------------------------------------------------------------


renamings = st.dictionaries(variables, variables)


@given(e=formulas, sigma=renamings)
def test_rename_is_simultaneous_substitution(mgr: Any, e: Expr, sigma: dict[int, int]) -> None:
    f, t = build(mgr, e), truth(e)

    def moved(a: int) -> int:  # the assignment f sees: x takes the value of sigma(x)
        return flip(a, list(sigma), sum((a >> sigma[x] & 1) << k for k, x in enumerate(sigma)))

    r = mgr.renaming(sigma)
    assert r.pairs == tuple(sorted(sigma.items()))
    assert table(mgr, mgr.rename(f, r)) == table_of(lambda a: value(t, moved(a)))
    assert mgr.rename(f, mgr.renaming(list(sigma.items()))) == mgr.rename(f, r)


@given(e=formulas, pairs=st.lists(st.tuples(variables, variables), max_size=3))
def test_rename_swaps(mgr: Any, e: Expr, pairs: list[tuple[int, int]]) -> None:
    sigma: dict[int, int] = {}
    for x, y in pairs:
        if x not in sigma and y not in sigma and x != y:
            sigma[x], sigma[y] = y, x
    f, t = build(mgr, e), truth(e)
    swapped = mgr.rename(f, mgr.renaming(sigma))

    def moved(a: int) -> int:
        return flip(a, list(sigma), sum((a >> sigma[x] & 1) << k for k, x in enumerate(sigma)))

    assert table(mgr, swapped) == table_of(lambda a: value(t, moved(a)))
    assert mgr.rename(swapped, mgr.renaming(sigma)) == f  # a swap is an involution


def test_rename_swap_example(mgr: Any) -> None:
    x, y, z = mgr.var(0), mgr.var(1), mgr.var(2)
    swap = mgr.renaming({0: 1, 1: 0})
    assert mgr.rename(x & ~y, swap) == y & ~x
    assert mgr.rename(x & ~y & z, swap) == y & ~x & z
    assert mgr.rename(x | y, mgr.renaming([(0, 2), (1, 2)])) == z
    assert mgr.rename(x, mgr.renaming({})) == x


@given(e=formulas, partial=st.dictionaries(variables, st.booleans()))
def test_restrict(mgr: Any, e: Expr, partial: dict[int, bool]) -> None:
    f, t = build(mgr, e), truth(e)
    order = list(partial)
    bits = sum(b << k for k, b in enumerate(partial.values()))
    r = mgr.restrict(f, partial)
    assert table(mgr, r) == table_of(lambda a: value(t, flip(a, order, bits)))
    assert mgr.support(r) <= support_of(t) - set(partial)


# -- support, counting, pick -----------------------------------------------------------------


@given(e=formulas)
def test_support(mgr: Any, e: Expr) -> None:
    assert mgr.support(build(mgr, e)) == support_of(truth(e))


@given(e=formulas, extra=var_subsets)
def test_sat_count(mgr: Any, e: Expr, extra: set[int]) -> None:
    f, t = build(mgr, e), truth(e)
    assert mgr.sat_count(f, list(range(N))) == bin(t).count("1")
    over = sorted(support_of(t) | extra)
    assert mgr.sat_count(f, over) == bin(t).count("1") >> (N - len(over))
    assert isinstance(mgr.sat_count(f, over), int)


@given(e=formulas, order=st.permutations(list(range(N))), data=st.data())
def test_pick_is_least_and_equal_across_back_ends(
    e: Expr, order: list[int], data: st.DataObject
) -> None:
    t = truth(e)
    cover = sorted(support_of(t) | data.draw(var_subsets))
    over = [v for v in order if v in cover]
    expected = least(t, over)
    for config in CONFIGS:
        m = shared(config)
        f = build(m, e)
        assert m.pick(f, over) == expected, (config, e, over)
        assert m.pick(f, sorted(over)) == least(t, sorted(over)), (config, e)
        if expected is not None:
            assert list(expected) == over


def test_pick_edge_cases(mgr: Any) -> None:
    x, y = mgr.var(0), mgr.var(1)
    assert mgr.pick(mgr.false, [0, 1]) is None
    assert mgr.pick(mgr.true, []) == {}
    assert mgr.pick(mgr.true, [1, 0]) == {1: False, 0: False}
    assert mgr.pick(x | y, [0, 1]) == {0: False, 1: True}
    assert mgr.pick(x | y, [1, 0]) == {1: False, 0: True}
    assert mgr.pick(x ^ y, [1, 0]) == {1: False, 0: True}


def test_uncovered_support_is_an_error(mgr: Any) -> None:
    f = mgr.var(0) & mgr.var(3)
    with pytest.raises(ValueError, match=r"depends on variables \[3\]"):
        mgr.pick(f, [0, 1])
    with pytest.raises(ValueError, match=r"depends on variables \[3\]"):
        mgr.pick(f, [1, 0])
    with pytest.raises(ValueError, match=r"depends on variables \[3\]"):
        mgr.sat_count(f, [0])
    with pytest.raises(ValueError, match="repeat"):
        mgr.sat_count(f, [0, 3, 0])


@pytest.mark.parametrize("num_vars", [60, 70])
def test_sat_count_exact_beyond_doubles(config: str, num_vars: int) -> None:
    m = fresh(config, num_vars)
    spread = [0, 13, 27, 41, 55, num_vars - 1]  # a six-variable function with gaps between
    x = [m.var(i) for i in spread]
    f = (x[0] & ~x[1]) | (x[2] ^ x[3]) | (x[4] & x[5])
    t = truth(("or", ("or", ("and", ("var", 0), ("not", ("var", 1))),
                      ("xor", ("var", 2), ("var", 3))), ("and", ("var", 4), ("var", 5))))
    ones = bin(t).count("1")
    assert m.sat_count(f, list(range(num_vars))) == ones << (num_vars - N)
    assert m.sat_count(~f, list(range(num_vars))) == (64 - ones) << (num_vars - N)
    assert m.sat_count(m.true, list(range(num_vars))) == 1 << num_vars
    assert m.sat_count(f, spread) == ones


# -- node counts and the manager -------------------------------------------------------------


def test_node_counts(mgr: Any) -> None:
    terminals = mgr.node_count(mgr.var(0)) - 1  # one inner node
    assert terminals in (1, 2)
    assert mgr.node_count(mgr.true) == 1 and mgr.node_count(mgr.false) == 1
    cube = mgr.true
    for k in range(N):
        cube = cube & mgr.var(k)
        assert mgr.node_count(cube) == k + 1 + terminals
    f = build(mgr, ("or", ("and", ("var", 0), ("var", 1)), ("var", 5)))
    assert mgr.node_count(f) >= len(mgr.support(f)) + 1


def test_live_nodes_and_garbage_collection(config: str) -> None:
    m = fresh(config, 12)
    f = m.false
    for i in range(6):
        f = f | (m.var(i) & m.var(i + 6))  # exponential in this order: many nodes
    size = m.node_count(f)
    for _ in range(3):
        junk = [m.var(i) ^ m.var((i + 5) % 12) for i in range(12)]
        del junk
    m.collect_garbage()
    assert m.live_nodes() >= size - 2
    g = m.false
    for i in range(6):
        g = g | (m.var(i) & m.var(i + 6))
    assert g == f and m.node_count(g) == size


def test_level_order_is_creation_order(config: str) -> None:
    assert fresh(config).level_order() == list(range(N))


def test_variable_errors(config: str) -> None:
    m = fresh(config)
    with pytest.raises(ValueError, match="already taken by variable 2"):
        m.add_var("x2")
    with pytest.raises(ValueError, match=r"does not exist: the manager has 6 variables"):
        m.var(6)
    with pytest.raises(ValueError, match="does not exist"):
        m.varset([0, 9])
    with pytest.raises(ValueError, match="renamed twice"):
        m.renaming([(0, 1), (0, 2)])
    with pytest.raises(ValueError, match="does not exist"):
        m.renaming({0: 17})
    assert m.num_vars == N


# -- back-end selection and reordering -------------------------------------------------------


def test_make_manager() -> None:
    assert BACKENDS == ("oxidd", "cudd")
    for name in BACKENDS:
        m = make_manager(name)
        assert m.name == name
        assert m.add_var("a") == 0 and m.add_var("b") == 1
        assert m.level_order() == [0, 1]
    with pytest.raises(ValueError, match=re.escape("unknown BDD back end 'sylvan'; the back "
                                                   "ends are 'oxidd', 'cudd'")):
        make_manager("sylvan")
    with pytest.raises(ValueError, match="no dynamic reordering"):
        make_manager("oxidd", reordering=True)
    assert make_manager("oxidd", reordering=False).name == "oxidd"


def test_oxidd_refuses_reordering() -> None:
    m = fresh("oxidd")
    m.set_reordering(False)
    with pytest.raises(ValueError, match="no dynamic reordering"):
        m.set_reordering(True)


def test_cudd_reordering_switch() -> None:
    m = make_manager("cudd")
    assert isinstance(m, CuddManager) and m.reordering  # cudd's default: sifting on
    m.set_reordering(False)
    assert not m.reordering
    assert not isinstance(make_manager("cudd", reordering=False), OxiddManager)
    assert not make_manager("cudd", reordering=False).reordering  # type: ignore[attr-defined]


def _interleaving_formulas() -> Iterator[Expr]:
    # (x0 ∧ x3) ∨ (x1 ∧ x4) ∨ (x2 ∧ x5) and friends: sifting wants pairs adjacent.
    yield ("or", ("or", ("and", ("var", 0), ("var", 3)), ("and", ("var", 1), ("var", 4))),
           ("and", ("var", 2), ("var", 5)))
    yield ("xor", ("var", 0), ("and", ("var", 5), ("not", ("var", 2))))
    yield ("ite", ("var", 4), ("var", 1), ("or", ("var", 3), ("var", 0)))


def test_cudd_reordering_preserves_functions() -> None:
    m = fresh("cudd")
    exprs = list(_interleaving_formulas())
    before = [build(m, e) for e in exprs]
    picks = [m.pick(f, list(range(N))) for f in before]
    sizes_before = m.node_count(before[0])
    m.reorder()
    order = m.level_order()
    assert sorted(order) == list(range(N))
    assert order != list(range(N)), "sifting should move the paired variables together"
    assert m.node_count(before[0]) < sizes_before
    for e, f, p in zip(exprs, before, picks, strict=True):
        assert table(m, f) == truth(e)
        assert build(m, e) == f  # rebuilt under the new order: the same node
        assert m.pick(f, list(range(N))) == p  # ``over`` no longer in level order
        assert m.pick(f, order) == least(truth(e), order)  # ``over`` in the new level order
        assert m.sat_count(f, list(range(N))) == bin(truth(e)).count("1")
    sigma = {0: 3, 3: 0}
    assert table(m, m.rename(before[0], m.renaming(sigma))) == table(m, before[0])


def test_oxidd_collects_garbage_at_its_threshold() -> None:
    m = OxiddManager("bcdd", node_capacity=1 << 20, cache_capacity=1 << 12, gc_threshold=2000)
    for i in range(16):
        m.add_var(f"x{i}")
    keep = m.false
    for i in range(8):
        keep = keep | (m.var(i) & m.var(i + 8))  # 2^8-ish nodes, held throughout
    keep_size = m.node_count(keep)
    everything = m.varset(range(16))
    peak = 0
    for k in range(300):  # churn: each product is dead right after it is made
        a = m.var(k % 16) ^ m.var((3 * k + 1) % 16) ^ m.var((5 * k + 2) % 16)
        m.and_exists(keep, a | m.var((7 * k) % 16), m.varset([k % 16, (k + 5) % 16]))
        m.exists(keep ^ a, everything)
        peak = max(peak, m.live_nodes())
    assert peak <= 2 * max(2000, 2 * keep_size) + 1000, "dead nodes were not collected"
    rebuilt = m.false
    for i in range(8):
        rebuilt = rebuilt | (m.var(i) & m.var(i + 8))
    assert rebuilt == keep and m.node_count(keep) == keep_size


def test_cudd_memory_limit_raises_memory_error() -> None:
    m = CuddManager(reordering=False, memory_estimate=1 << 23, max_memory=1 << 25)
    for i in range(40):
        m.add_var(f"v{i}")
    f = m.false
    with pytest.raises(MemoryError, match="pass a larger max_memory"):
        for i in range(20):  # 2^21 nodes in this order: more than 32 MB
            f = f | (m.var(i) & m.var(i + 20))


@given(e=formulas, order=st.permutations(list(range(N))), data=st.data())
def test_assignments_are_repeated_picks_on_every_back_end(
    e: Expr, order: list[int], data: st.DataObject
) -> None:
    """``assignments`` lists what repeated least picks find, each excluded in turn: in level
    order (one walk of the nodes) and in any other order (the walk in level order, re-sorted),
    on every back end."""
    t = truth(e)
    cover = sorted(support_of(t) | data.draw(var_subsets))
    for over in ([v for v in order if v in cover], cover):
        expected = []
        rest = t
        while (a := least(rest, over)) is not None:
            expected.append(tuple(a[v] for v in over))
            rest &= ~table_of(lambda x, a=a: all(bool(x >> v & 1) == b for v, b in a.items()))
        for config in CONFIGS:
            m = shared(config)
            assert m.assignments(build(m, e), over) == expected, (config, e, over)
    if len(cover) < N and support_of(t):
        m = shared(CONFIGS[0])
        with pytest.raises(ValueError):
            m.assignments(build(m, e), sorted(support_of(t))[1:])


def test_assignments_edge_cases(mgr: Any) -> None:
    x, y = mgr.var(0), mgr.var(1)
    assert mgr.assignments(mgr.false, [0, 1]) == []
    assert mgr.assignments(mgr.true, []) == [()]
    assert mgr.assignments(mgr.true, [1, 0]) == [(a, b) for a in (False, True)
                                                  for b in (False, True)]
    assert mgr.assignments(x | y, [0, 1]) == [(False, True), (True, False), (True, True)]
    assert mgr.assignments(x ^ y, [1, 0]) == [(False, True), (True, False)]
