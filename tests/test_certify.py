"""The certifier accepts correct controllers and reports broken ones as compiler bugs."""

from __future__ import annotations

from dataclasses import replace

import pytest
from emit_helpers import compiled
from hypothesis import given, settings
from reference.check_machine import check_machine
from strategies.games import games
from stride.compiler.certify import CertificationError, certify
from stride.compiler.machine import Machine
from stride.compiler.pipeline import check
from stride.compiler.strategy import extract


@pytest.mark.parametrize("name", ["traffic", "single_letter", "mixed"])
def test_compiled_controllers_certify(name: str) -> None:
    c = compiled(name)
    report = certify(c.game, c.machine)
    assert report.reachable == c.machine.num_nodes
    assert check_machine(c.game, c.machine) == []


@settings(max_examples=25, deadline=None)
@given(games(max_bits=6))
def test_agrees_with_reference_checker(game) -> None:  # type: ignore[no-untyped-def]
    res = check(game)
    if not res.realizable:
        return
    m, _ = extract(res.solution)
    assert check_machine(game, m) == []
    certify(game, m)
    # a corrupted copy: the reference and the certifier must both reject it
    bad = _drop_an_edge(m)
    if bad is not None:
        assert check_machine(game, bad) != []
        with pytest.raises(CertificationError, match="compiler bug"):
            certify(game, bad)


def _drop_an_edge(m: Machine) -> Machine | None:
    for n in m.initial:
        if m.edges[n]:
            edges = list(m.edges)
            edges[n] = edges[n][1:]
            return replace(m, edges=tuple(edges))
    return None


def test_broken_safety_names_the_conjunct_and_a_trace() -> None:
    c = compiled("mixed")
    m = c.machine
    # redirect one edge to a node with the same input but another heading/trim
    n, (label, succ) = next((n, e[0]) for n, e in enumerate(m.edges) if e)
    twin = next(k for k in range(m.num_nodes) if m.values[k][:2] == label
                and m.values[k][2] != m.values[succ][2])
    edges = list(m.edges)
    edges[n] = ((label, twin),) + edges[n][1:]
    # heading' = wind' holds for every node but initial ones; make the twin break it
    values = list(m.values)
    wrong = next(d for d in ("north", "east", "south", "west") if d != label[0])
    values[twin] = (label[0], label[1], wrong, values[twin][3])
    bad = replace(m, edges=tuple(edges), values=tuple(values))
    with pytest.raises(CertificationError) as err:
        certify(c.game, bad)
    diag = err.value.diagnostics[0]
    assert diag.message.startswith("compiler bug")
    assert "face the wind" in diag.message or "label" in diag.message
    assert diag.notes and "node" in diag.notes[0].message


def test_missing_input_is_reported_with_the_input() -> None:
    c = compiled("traffic")
    bad = _drop_an_edge(c.machine)
    assert bad is not None
    with pytest.raises(CertificationError, match="does not answer every input") as err:
        certify(c.game, bad)
    assert any("allowed input without an edge" in n.message for n in err.value.diagnostics[0].notes)


def test_a_repeated_input_among_unsorted_edges_is_rejected() -> None:
    """A node whose edges repeat one input in place of another (not next to each other, so
    the edge count still matches the allowed inputs) is caught by the shape check."""
    c = compiled("mixed")
    m = c.machine
    n = next(k for k in range(m.num_nodes) if len(m.edges[k]) >= 3)
    row = list(m.edges[n])
    row[2] = row[0]  # [a, b, a, …] instead of [a, b, c, …]
    edges = list(m.edges)
    edges[n] = tuple(row)
    with pytest.raises(CertificationError, match="two edges for one input"):
        certify(c.game, replace(m, edges=tuple(edges)))


def test_liveness_violation_gives_a_lasso() -> None:
    c = compiled("traffic")
    m = c.machine
    # every edge into a node of goal 0 that leaves light1 on is bent back to keep light2
    # forever: replace each successor by a node with the same input and light2 on, if any
    light2 = {lbl: k for k in range(m.num_nodes) for lbl in [m.values[k][:2]]
              if m.values[k][3] is True}
    edges = tuple(tuple((lbl, light2.get(lbl, s)) for lbl, s in out) for out in m.edges)
    bad = replace(m, edges=edges)
    with pytest.raises(CertificationError) as err:
        certify(c.game, bad)
    msg = err.value.diagnostics[0].message
    assert "compiler bug" in msg and "SYS_LIVENESS" in msg
    assert any("cycle" in n.message for n in err.value.diagnostics[0].notes)
