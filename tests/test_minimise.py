"""``minimise`` builds the machine a plain partition refinement builds (tests/reference/
minimise_plain.py): on random machines with repeated valuations, with and without transient
inputs, and on the machines extracted from random games."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st
from reference.minimise_plain import minimise_plain
from strategies.games import games
from stride.compiler.ir import BoolDomain, IntDomain, Variable
from stride.compiler.machine import Machine
from stride.compiler.pipeline import check
from stride.compiler.strategy import extract, minimise

VARIABLES = (Variable("x", IntDomain(0, 1), "env"), Variable("t", BoolDomain(), "env"),
             Variable("y", IntDomain(0, 2), "sys"))
LABELS = [(x, t) for x in (0, 1) for t in (False, True)]


@st.composite
def machines(draw: st.DrawFn) -> Machine:
    n = draw(st.integers(1, 14))
    kinds = draw(st.integers(1, 6))  # few distinct valuations, so that nodes can merge
    palette = draw(st.lists(st.tuples(st.integers(0, 1), st.booleans(), st.integers(0, 2)),
                            min_size=kinds, max_size=kinds))
    values = tuple(draw(st.sampled_from(palette)) for _ in range(n))
    edges = []
    for _ in range(n):
        labels = draw(st.lists(st.sampled_from(LABELS), unique=True, max_size=3))
        edges.append(tuple((lbl, draw(st.integers(0, n - 1))) for lbl in sorted(labels)))
    return Machine(variables=VARIABLES, inputs=("x", "t"), outputs=("y",), values=values,
                   goal=tuple(draw(st.integers(0, 1)) for _ in range(n)), edges=tuple(edges),
                   initial=tuple(draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=3))),
                   transient=draw(st.sampled_from([(), ("t",)])))


@settings(max_examples=300, deadline=None)
@given(machines())
def test_minimise_equals_plain_refinement(machine: Machine) -> None:
    small = minimise(machine)
    assert small == minimise_plain(machine)
    assert minimise(small) == minimise_plain(small)


def test_minimise_merges_and_keeps_distinct_machines_whole() -> None:
    """Two nodes of one valuation with the same edges merge; a machine whose valuations all
    differ comes back equal (its initial nodes listed once)."""
    a, b = (0, False, 1), (1, True, 2)
    twins = Machine(variables=VARIABLES, inputs=("x", "t"), outputs=("y",), values=(a, a, b),
                    goal=(1, 0, 0), edges=(((LABELS[0], 2),), ((LABELS[0], 2),), ()),
                    initial=(0, 1))
    merged = minimise(twins)
    assert merged.values == (a, b) and merged.goal == (0, 0) and merged.initial == (0,)
    assert merged.edges == (((LABELS[0], 1),), ())
    distinct = Machine(variables=VARIABLES, inputs=("x", "t"), outputs=("y",), values=(a, b),
                       goal=(1, 0), edges=(((LABELS[1], 1),), ((LABELS[0], 0),)),
                       initial=(1, 1, 0))
    assert minimise(distinct) == Machine(**{**distinct.__dict__, "initial": (1, 0)})


@settings(max_examples=25, deadline=None)
@given(games(max_bits=7), st.booleans())
def test_minimise_extracted_machines_like_plain_refinement(game, merge) -> None:  # type: ignore[no-untyped-def]
    res = check(game)
    if not res.realizable:
        return
    machine, _ = extract(res.solution, merge_transient=merge)
    assert minimise(machine) == minimise_plain(machine)


def test_a_merged_block_keeps_its_least_goal_in_large_machines_too() -> None:
    """2,500 pairs of equivalent nodes, the first of each with goal 1, the second with 0: every
    merged node has goal 0 (the rule once held only below 2,000 blocks)."""
    pairs = 2_500
    variables = (Variable("x", IntDomain(0, 1), "env"), Variable("y", IntDomain(0, pairs), "sys"))
    values = tuple((0, k // 2) for k in range(2 * pairs))
    edges = tuple((((0,), k),) for k in range(2 * pairs))  # each node loops on itself
    machine = Machine(variables=variables, inputs=("x",), outputs=("y",), values=values,
                      goal=tuple(1 - k % 2 for k in range(2 * pairs)), edges=edges,
                      initial=(0,))
    small = minimise(machine)
    assert small.num_nodes == pairs
    assert set(small.goal) == {0}
    assert small.edges == tuple((((0,), b),) for b in range(pairs))
