"""build_tables (vectorised over all nodes and edges) gives the tables of the plain per-edge
definition on random machines, and refuses the machines it cannot print: a node with two
edges for one input, an edge whose label is not its successor's input (outside the
transient inputs' digits), reporting the first such edge in node and input-code order.  And
the table printer lays numbers out 16 to a line as before."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.compiler.emit import build_tables
from stride.compiler.emit.render import table_rows
from stride.compiler.ir import BoolDomain, EnumDomain, IntDomain, Value, Variable
from stride.compiler.machine import Machine

VARS = (
    Variable("wind", EnumDomain(("north", "east", "south")), "env"),
    Variable("gust", BoolDomain(), "env"),
    Variable("trim", IntDomain(-2, 1), "sys"),
    Variable("on", BoolDomain(), "sys"),
)
INPUTS = [("north", "east", "south"), (False, True)]
OUTPUTS = [(-2, -1, 0, 1), (False, True)]


def reference(m: Machine) -> tuple[tuple[int, ...], ...]:
    """The tables by their definition (module docstring of stride.compiler.emit.tables):
    mixed-radix codes, the first variable most significant, each node's edges by input
    code."""
    def code(values: tuple[Value, ...], domains: list[tuple[Value, ...]]) -> int:
        out = 0
        for v, dom in zip(values, domains, strict=True):
            out = out * len(dom) + dom.index(v)
        return out

    node_in = tuple(code(vals[:2], INPUTS) for vals in m.values)
    node_out = tuple(code(vals[2:], OUTPUTS) for vals in m.values)
    start, inp, tgt = [0], [], []
    for out in m.edges:
        for c, s in sorted((code(lbl, INPUTS), s) for lbl, s in out):
            inp.append(c)
            tgt.append(s)
        start.append(len(inp))
    init = sorted((node_in[n], n) for n in dict.fromkeys(m.initial))
    return (node_in, node_out, tuple(start), tuple(inp), tuple(tgt),
            tuple(i for i, _ in init), tuple(n for _, n in init))


@st.composite
def machines(draw: st.DrawFn) -> Machine:
    """Nodes with random values; each node's edges one per distinct input (in a shuffled
    order), each into a node with that input, a fresh label tuple or a shared one."""
    n = draw(st.integers(1, 12))
    values = []
    for _ in range(n):
        values.append((draw(st.sampled_from(INPUTS[0])), draw(st.booleans()),
                       draw(st.sampled_from(OUTPUTS[0])), draw(st.booleans())))
    shared: dict[tuple[Value, ...], tuple[Value, ...]] = {}
    edges = []
    for _ in range(n):
        out = []
        targets = draw(st.lists(st.integers(0, n - 1), max_size=6))
        seen: set[tuple[Value, ...]] = set()
        for t in targets:
            label = values[t][:2]
            if label in seen:
                continue
            seen.add(label)
            label = shared.setdefault(label, label) if draw(st.booleans()) else tuple(label)
            out.append((label, t))
        edges.append(tuple(out))
    initial = tuple(draw(st.lists(st.integers(0, n - 1), min_size=1, max_size=4)))
    return Machine(VARS, ("wind", "gust"), ("trim", "on"), tuple(values), tuple([0] * n),
                   tuple(edges), initial)


@settings(max_examples=200, deadline=None)
@given(machines())
def test_tables_agree_with_their_definition(m: Machine) -> None:
    t = build_tables(m, "toy")
    assert (t.node_input, t.node_output, t.edge_start, t.edge_input, t.edge_target,
            t.init_input, t.init_node) == reference(m)
    assert all(type(x) is int for x in (*t.node_input, *t.edge_input, *t.edge_target))


def machine(edges: list[list[tuple[tuple[Value, ...], int]]],
            transient: tuple[str, ...] = ()) -> Machine:
    values = (("north", False, 0, False), ("east", True, 1, True), ("south", False, -2, True))
    return Machine(VARS, ("wind", "gust"), ("trim", "on"), values, (0, 0, 0),
                   tuple(tuple(out) for out in edges), (0,), transient)


def test_two_edges_for_one_input_are_refused() -> None:
    good = [[(("east", True), 1)], [(("south", False), 2), (("north", False), 0)], []]
    build_tables(machine(good), "toy")
    bad = [[(("east", True), 1)], [(("south", False), 2), (("south", False), 2)], []]
    with pytest.raises(ValueError, match="node 1 has two edges for one input"):
        build_tables(machine(bad), "toy")


def test_a_label_must_be_its_successors_input() -> None:
    bad = [[(("east", True), 1)], [(("south", True), 2)], []]
    with pytest.raises(ValueError, match=r"edge 1 -> 2: the label is not the successor's input"):
        build_tables(machine(bad), "toy")
    # the first bad edge in node order, then input-code order, is the one reported
    worse = [[(("east", True), 1), (("north", True), 2)], [(("south", True), 2)], []]
    with pytest.raises(ValueError, match=r"edge 0 -> 2:"):
        build_tables(machine(worse), "toy")


def test_a_transient_input_may_differ_but_no_other() -> None:
    # gust transient: the label's gust may differ from the successor's stored one
    differs = [[(("east", False), 1)], [(("south", True), 2)], []]
    t = build_tables(machine(differs, ("gust",)), "toy")
    assert t.edge_input == (2, 5) and t.node_input[1] == 3 and t.transient == ("gust",)
    wrong = [[(("south", False), 1)], [], []]
    with pytest.raises(ValueError, match=r"edge 0 -> 1:"):
        build_tables(machine(wrong, ("gust",)), "toy")


def test_a_repeat_is_reported_before_a_later_bad_label() -> None:
    both = [[(("north", False), 0), (("north", False), 0), (("south", True), 2)], [], []]
    with pytest.raises(ValueError, match="node 0 has two edges for one input"):
        build_tables(machine(both), "toy")


def test_table_rows() -> None:
    assert table_rows(()) == ""
    assert table_rows((7,)) == "    7,\n"
    text = table_rows(tuple(range(33)))
    lines = text.splitlines()
    assert [len(line.split(",")) - 1 for line in lines] == [16, 16, 1]
    assert lines[1] == "    " + ", ".join(str(k) for k in range(16, 32)) + ","
