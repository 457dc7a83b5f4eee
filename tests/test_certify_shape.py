"""Bad machines of every kind the certifier's vectorised shape, safety and completeness checks
look for are rejected with a diagnostic (never a traceback), the first bad node reported."""

from __future__ import annotations

from dataclasses import replace

import pytest
from emit_helpers import compiled
from stride.compiler.certify import CertificationError, certify
from stride.compiler.machine import Machine


def mixed() -> tuple[object, Machine]:
    c = compiled("mixed")
    return c.game, c.machine


def rejected(machine: Machine, match: str) -> str:
    game, _ = mixed()
    with pytest.raises(CertificationError, match=match) as err:
        certify(game, machine)  # type: ignore[arg-type]
    diag = err.value.diagnostics[0]
    assert diag.message.startswith("compiler bug")
    return diag.message


def with_edges(m: Machine, node: int, row: list[tuple[tuple[object, ...], object]]) -> Machine:
    edges = list(m.edges)
    edges[node] = tuple(row)  # type: ignore[arg-type]
    return replace(m, edges=tuple(edges))


def busy(m: Machine, k: int = 0) -> int:
    """The k-th node (in order) with at least three edges."""
    return [n for n in range(m.num_nodes) if len(m.edges[n]) >= 3][k]


def test_the_mixed_machine_certifies() -> None:
    game, m = mixed()
    assert certify(game, m).reachable == m.num_nodes  # type: ignore[arg-type]


def test_equal_labels_of_different_objects_are_two_edges_for_one_input() -> None:
    _, m = mixed()
    n = busy(m)
    row = list(m.edges[n])
    row[2] = (tuple(list(row[0][0])), row[0][1])  # an equal label, another tuple
    rejected(with_edges(m, n, row), f"two edges for one input at node {n}")


@pytest.mark.parametrize("succ", [-1, 10**6, 1.5, "3"])
def test_an_edge_to_a_missing_node(succ: object) -> None:
    _, m = mixed()
    n = busy(m)
    row = list(m.edges[n])
    row[1] = (row[1][0], succ)
    rejected(with_edges(m, n, row), f"edge from node {n} to a missing node")


def test_the_first_bad_node_is_reported() -> None:
    _, m = mixed()
    early, late = busy(m, 0), busy(m, 1)
    row = list(m.edges[late])
    row[2] = row[0]
    bad = with_edges(m, late, row)
    row = list(m.edges[early])
    row[0] = (row[0][0], m.num_nodes)
    rejected(with_edges(bad, early, row), f"edge from node {early} to a missing node")
    # at one node, the repeat is reported first
    row.append(row[1])
    rejected(with_edges(bad, early, row), f"two edges for one input at node {early}")


def test_a_missing_initial_node() -> None:
    _, m = mixed()
    rejected(replace(m, initial=(*m.initial, m.num_nodes)), "starts in a missing node")


@pytest.mark.parametrize(("position", "value"), [(3, 7), (3, True), (1, 1), (0, "up")])
def test_a_node_value_outside_its_domain(position: int, value: object) -> None:
    """trim is 0..2 on -2..2 (True is no integer here), gust a boolean (1 is none)."""
    _, m = mixed()
    values = list(m.values)
    row = list(values[5])
    row[position] = value
    values[5] = tuple(row)
    rejected(replace(m, values=tuple(values)), "node value outside its domain")


def test_a_valuation_of_the_wrong_length() -> None:
    _, m = mixed()
    values = list(m.values)
    values[2] = values[2][:3]
    rejected(replace(m, values=tuple(values)), "node value outside its domain")


def test_an_edge_label_outside_its_domain() -> None:
    _, m = mixed()
    n = busy(m)
    row = list(m.edges[n])
    row[1] = (("up", False), row[1][1])
    rejected(with_edges(m, n, row), "edge label outside its domain")


def test_a_label_that_is_not_the_successors_input() -> None:
    _, m = mixed()
    n = busy(m)
    row = list(m.edges[n])
    row[0], row[1] = (row[0][0], row[1][1]), (row[1][0], row[0][1])  # targets swapped
    rejected(with_edges(m, n, row), "whose label is not the successor's value")


def test_an_edge_breaking_a_guarded_assumption() -> None:
    """ρe: gust → wind' ≠ north.  A node with gust on gets an edge into a node with wind
    north: the per-node evaluation of the guard must still find the edge."""
    _, m = mixed()
    n = next(k for k in range(m.num_nodes) if m.values[k][1] is True and m.edges[k])
    north = next(k for k in range(m.num_nodes) if m.values[k][0] == "north")
    label = m.values[north][:2]
    assert all(lbl != label for lbl, _ in m.edges[n])
    message = rejected(with_edges(m, n, [*m.edges[n], (label, north)]), "breaks")
    assert "no north gust twice" in message


def test_a_node_missing_an_input_in_the_middle_of_its_key_group() -> None:
    """Nodes sharing a key (the values ρe reads) share one count: dropping an edge at the
    last such node is still caught, and that node is reported."""
    _, m = mixed()
    key = {}
    for k in range(m.num_nodes):
        key.setdefault(m.values[k][:2], []).append(k)
    group = max(key.values(), key=len)
    assert len(group) >= 2
    n = group[-1]
    rejected(with_edges(m, n, list(m.edges[n])[1:]),
             f"does not answer every input ρe allows at node {n}")


def test_an_assumption_reading_a_next_output_is_a_diagnostic() -> None:
    """ρe reading heading′ (here the tautology heading′ = heading′, which every edge keeps) is
    no formula the certifier's count of allowed inputs can read: a diagnostic naming the
    variable, not a traceback."""
    from stride.compiler.ir import Compare, Conjunct, Var

    game, m = mixed()
    odd = Conjunct(Compare("=", Var("heading", True), Var("heading", True)))
    bad = replace(game, env_safety=(*game.env_safety, odd))  # type: ignore[attr-defined]
    with pytest.raises(CertificationError,
                       match="cannot certify 'mixed': 'heading'' may not be read here"):
        certify(bad, m)  # type: ignore[arg-type]


@pytest.mark.parametrize("change", ["longer", "shorter"])
def test_a_label_with_other_than_one_value_per_input(change: str) -> None:
    """A label with a value too many agrees with its input on every input yet compares
    unequal to it: the node would lose that input silently (found in review)."""
    _, m = mixed()
    n = busy(m)
    row = list(m.edges[n])
    label = row[1][0]
    row[1] = ((*label, "junk") if change == "longer" else label[:-1], row[1][1])
    rejected(with_edges(m, n, row), f"edge label at node {n} with other than")


@pytest.mark.parametrize("field", ["edges", "goal"])
def test_per_node_lists_of_unequal_lengths(field: str) -> None:
    _, m = mixed()
    shorter = replace(m, **{field: getattr(m, field)[:-1]})
    rejected(shorter, "node valuations")
