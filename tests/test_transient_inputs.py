"""Transient inputs (inputs whose current value no rule reads): the compiler and the certifier
find the same ones, the merged machine is exactly the quotient of the unmerged one up to them,
the certifier rejects a merge of an input that is read, and the emitted tables and the runtime
follow edges by their own inputs."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference.check_machine import check_machine
from strategies.games import games
from stride.compiler.certify import CertificationError, certify
from stride.compiler.certify.check import unread_inputs
from stride.compiler.emit import Provenance, write
from stride.compiler.emit.build import compile_game
from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    Conjunct,
    Expr,
    Game,
    Iff,
    Implies,
    Ite,
    Not,
    Or,
    Section,
    Sub,
    Var,
    Variable,
    Xor,
)
from stride.compiler.machine import Machine
from stride.compiler.pipeline import check
from stride.compiler.strategy import extract
from stride.compiler.transient import READING_SECTIONS, transient_inputs
from stride.runtime.controller import load


def toggle_game() -> Game:
    """``b`` toggles every step (its current value is read); ``a`` is free and only ``a′`` is
    read: the system copies ``a′ ∨ b′`` into ``y`` and must see ``a′ ∨ b`` infinitely often."""
    variables = (Variable("a", BoolDomain(), "env"), Variable("b", BoolDomain(), "env"),
                 Variable("y", BoolDomain(), "sys"))
    return Game(
        "toggle", variables,
        env_init=(Conjunct(Not(Var("b")), label="b starts false"),),
        env_safety=(Conjunct(Iff(Var("b", True), Not(Var("b"))), label="b toggles"),),
        sys_init=(Conjunct(Not(Var("y")), label="y starts false"),),
        sys_safety=(Conjunct(Iff(Var("y", True), Or((Var("a", True), Var("b", True)))),
                             label="y copies a or b"),),
        sys_liveness=(Conjunct(Or((Var("a", True), Var("b"))), label="a next or b now"),),
    )


def test_the_transient_inputs_of_a_game() -> None:
    g = toggle_game()
    assert transient_inputs(g) == unread_inputs(g) == ("a",)
    # the initial conditions may read them; reading one in ρs makes it an ordinary input
    g2 = g.with_section(Section.ENV_INIT, (Conjunct(And((Not(Var("a")), Not(Var("b"))))),))
    assert transient_inputs(g2) == ("a",)
    g3 = _reading_a(g)
    assert transient_inputs(g3) == unread_inputs(g3) == ()


def _reading_a(g: Game) -> Game:
    """``g`` with the assumption that ``a`` stays true once true (which reads ``a``)."""
    return g.with_section(Section.ENV_SAFETY,
                          (*g.env_safety, Conjunct(Implies(Var("a"), Var("a", True)))))


def _forget(e: Expr, name: str) -> Expr:
    """``e`` reading the next value of ``name`` where it read the current one."""
    def go(x: Expr) -> Expr:
        match x:
            case Var(n, primed) if n == name and not primed:
                return Var(n, True)
            case Not(a):
                return Not(go(a))
            case And(args):
                return And(tuple(go(a) for a in args))
            case Or(args):
                return Or(tuple(go(a) for a in args))
            case Implies(a, b) | Iff(a, b) | Xor(a, b):
                return type(x)(go(a), go(b))  # type: ignore[call-arg]
            case Compare(op, a, b):
                return Compare(op, go(a), go(b))
            case Ite(c, a, b):
                return Ite(go(c), go(a), go(b))
            case Add(a, b):
                return Add(go(a), go(b))
            case Sub(a, b):
                return Sub(go(a), go(b))
        return x
    return go(e)


@st.composite
def games_with_a_transient_input(draw: st.DrawFn) -> Game:
    """A random game in which ρe, ρs, Ji and Gj read one input's next value wherever they
    read its current one (θe, θs still read it)."""
    g = draw(games(min_bits=4, max_bits=8))
    env = g.env_vars
    var = env[draw(st.integers(0, len(env) - 1))]
    for section in READING_SECTIONS:
        g = g.with_section(section, [replace(c, formula=_forget(c.formula, var.name))
                                     for c in g.section(section)])
    return g


def _quotient_map(plain: Machine, merged: Machine) -> dict[int, int]:
    """The map from the unmerged machine's nodes, as successors, onto the merged one's: it
    commutes with every edge (same labels) and preserves goals, outputs and the non-transient
    inputs; initial nodes start as the same initial nodes (an initial node reached by an edge
    is the first initial node alike up to the transient inputs).  Asserts it is well defined
    and onto, by a walk of the product of the two machines."""
    assert len(plain.initial) == len(merged.initial)
    for p, q in zip(plain.initial, merged.initial, strict=True):
        assert plain.values[p] == merged.values[q]  # initial nodes keep their whole state
    keep = [k for k, v in enumerate(plain.variables) if v.name not in merged.transient]
    h: dict[int, int] = {}
    seen = set(zip(plain.initial, merged.initial, strict=True))
    queue = list(seen)
    while queue:
        p, q = queue.pop()
        assert plain.goal[p] == merged.goal[q]
        assert [plain.values[p][k] for k in keep] == [merged.values[q][k] for k in keep]
        assert [lbl for lbl, _ in plain.edges[p]] == [lbl for lbl, _ in merged.edges[q]]
        for (_, ps), (_, qs) in zip(plain.edges[p], merged.edges[q], strict=True):
            assert h.setdefault(ps, qs) == qs
            if (ps, qs) not in seen:
                seen.add((ps, qs))
                queue.append((ps, qs))
    assert {q for _, q in seen} == set(range(merged.num_nodes))
    # no two non-initial merged nodes are alike up to the transient inputs
    keys = [(tuple(merged.values[n][k] for k in keep), merged.goal[n])
            for n in range(merged.num_nodes) if n not in set(merged.initial)]
    assert len(keys) == len(set(keys))
    return h


@settings(max_examples=30, deadline=None)
@given(games_with_a_transient_input(), st.lists(st.integers(0, 7), max_size=12),
       st.integers(0, 7))
def test_the_merged_machine_is_the_quotient(game: Game, moves: list[int], start: int) -> None:
    assert transient_inputs(game) == unread_inputs(game) and transient_inputs(game)
    res = check(game)
    if not res.realizable:
        return
    merged, _ = extract(res.solution)
    plain, _ = extract(res.solution, merge_transient=False)
    assert merged.transient == transient_inputs(game) and plain.transient == ()
    assert merged.num_nodes <= plain.num_nodes
    _quotient_map(plain, merged)
    certify(game, merged)
    assert check_machine(game, merged) == []
    if not plain.initial:
        return
    # the same answers on a run of random inputs
    k = start % len(plain.initial)
    p, q = plain.initial[k], merged.initial[k]
    for move in moves:
        if not plain.edges[p]:
            assert not merged.edges[q]
            break
        label = plain.edges[p][move % len(plain.edges[p])][0]
        p, q = plain.successor(p, label), merged.successor(q, label)  # type: ignore[assignment]
        assert p is not None and q is not None
        assert plain.outputs_of(p) == merged.outputs_of(q)


@settings(max_examples=20, deadline=None)
@given(games(max_bits=6))
def test_compiler_and_certifier_agree_on_random_games(game: Game) -> None:
    assert transient_inputs(game) == unread_inputs(game)


def _machine(game: Game) -> Machine:
    res = check(game)
    assert res.realizable
    return extract(res.solution)[0]


def test_the_toggle_machine_merges() -> None:
    g = toggle_game()
    res = check(g)
    merged, _ = extract(res.solution)
    plain, _ = extract(res.solution, merge_transient=False)
    assert merged.num_nodes < plain.num_nodes
    _quotient_map(plain, merged)
    certify(g, merged)
    # some edge's label differs from its successor's stored a: the label is the next value
    a = merged.inputs.index("a")
    assert any(lbl[a] != merged.values[s][0] for _, lbl, s in merged.iter_edges())


def test_certify_rejects_a_merge_of_an_input_that_is_read() -> None:
    """A machine that merges two nodes differing in ``b`` (read: ``b′ = ¬b``) fails shape
    check 1, with a message naming the input; one declaring ``b`` transient fails too."""
    g = toggle_game()
    m = _machine(g)
    b = m.inputs.index("b")
    src, label, dst = next((s, lbl, d) for s, lbl, d in m.iter_edges())
    twin = next(n for n in range(m.num_nodes) if m.values[n][b] != label[b])
    edges = list(m.edges)
    edges[src] = tuple((lbl, twin if lbl == label else d) for lbl, d in edges[src])
    bad = replace(m, edges=tuple(edges))
    with pytest.raises(CertificationError) as err:
        certify(g, bad)
    text = str(err.value.diagnostics[0].message) + " ".join(
        n.message for n in err.value.diagnostics[0].notes)
    assert "label is not the successor's value of 'b'" in text
    assert "'b' is not a transient input" in text
    with pytest.raises(CertificationError, match="declares the input 'b' transient"):
        certify(g, replace(m, transient=("a", "b")))


def test_certify_judges_an_edge_by_its_label() -> None:
    """Flipping ``a`` in an edge's label (allowed to differ from the successor's stored ``a``)
    breaks ``y′ = a′ ∨ b′`` on that edge or makes two edges alike: certify rejects it."""
    g = toggle_game()
    m = _machine(g)
    a = m.inputs.index("a")
    n = next(k for k in range(m.num_nodes) if len(m.edges[k]) == 2)
    row = list(m.edges[n])
    lbl, succ = row[0]
    row[0] = (tuple(not x if i == a else x for i, x in enumerate(lbl)), succ)
    edges = list(m.edges)
    edges[n] = tuple(sorted(row))
    with pytest.raises(CertificationError, match="compiler bug"):
        certify(g, replace(m, edges=tuple(edges)))


@pytest.mark.parametrize("backend", ["python", "c"])
def test_emitted_controller_follows_edge_inputs(backend: str, tmp_path: Path) -> None:
    g = toggle_game()
    comp = compile_game(g, "toggle", Provenance(source="toggle"))
    again = compile_game(g, "toggle", Provenance(source="toggle"), backend="cudd")
    assert comp.files == again.files
    assert comp.machine.transient == ("a",)
    write(comp.files, tmp_path)
    meta = json.loads((tmp_path / "toggle.json").read_text())["stride"]
    assert meta["format_version"] == 2 and meta["transient_inputs"] == ["a"]
    assert len(meta["edge_input"]) == meta["num_nodes"]
    assert "Transient inputs" in comp.files["toggle.py"]
    assert "Transient inputs" in comp.files["toggle.h"]
    ctrl = load(tmp_path / "toggle.json", backend, cache=tmp_path / "cache")
    m = comp.machine
    node = m.initial[0]
    assert ctrl.init(dict(zip(m.inputs, m.values[node][:2], strict=True))) == m.outputs_of(node)
    for step in range(12):
        prev = node
        label, node = m.edges[node][step % len(m.edges[node])]
        assert ctrl.step(dict(zip(m.inputs, label, strict=True))) == m.outputs_of(node)
        assert ctrl.node == node
        assert ctrl.info.successor(ctrl.node, 0) in (None, *(s for _, s in m.edges[node]))
    # backtracking's twins compare on the non-transient inputs: the alternatives are the
    # successors, for the last inputs, of the nodes equal to the previous one up to a, whose
    # outputs differ from the current node's (computed here from the machine itself)
    keep = [k for k, v in enumerate(m.variables) if v.name not in m.transient]
    twins = [q for q in range(m.num_nodes)
             if [m.values[q][k] for k in keep] == [m.values[prev][k] for k in keep]]
    expected = sorted({s for q in twins for lbl, s in m.edges[q]
                       if lbl == label and m.outputs_of(s) != m.outputs_of(node)})
    assert ctrl.alternatives() == expected


def test_a_game_without_transient_inputs_keeps_format_1(tmp_path: Path) -> None:
    comp = compile_game(_reading_a(toggle_game()), "plain", Provenance(source="plain"))
    assert comp.machine.transient == ()
    meta = json.loads(comp.files["plain.json"])["stride"]
    assert meta["format_version"] == 1 and "transient_inputs" not in meta
    assert "edge_input" not in meta and "Transient" not in comp.files["plain.py"]
