"""The certifier's vectorised evaluator, which evaluates the later operands of ∧, ∨, →, ite only
on the rows the earlier ones leave undecided, agrees row by row with a plain recursive
interpreter of the IR's semantics on random formulas and random valuations."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.compiler import ir
from stride.compiler.certify.evaluate import Grouping, SymbolTable, evaluate

VARS = (ir.Variable("p", ir.BoolDomain(), "env"), ir.Variable("q", ir.BoolDomain(), "sys"),
        ir.Variable("n", ir.IntDomain(0, 3), "env"), ir.Variable("m", ir.IntDomain(0, 3), "sys"))


def terms() -> st.SearchStrategy[ir.Expr]:
    leaf = st.one_of(st.builds(ir.Var, st.sampled_from(["n", "m"]), st.booleans()),
                     st.builds(ir.Const, st.integers(0, 3)))
    return st.recursive(leaf, lambda t: st.one_of(st.builds(ir.Add, t, t), st.builds(ir.Sub, t, t)),
                        max_leaves=3)


def formulas() -> st.SearchStrategy[ir.Expr]:
    leaf = st.one_of(st.builds(ir.Var, st.sampled_from(["p", "q"]), st.booleans()),
                     st.builds(ir.Const, st.booleans()),
                     st.builds(ir.Compare, st.sampled_from(["=", "!=", "<", "<=", ">", ">="]),
                               terms(), terms()))

    def extend(f: st.SearchStrategy[ir.Expr]) -> st.SearchStrategy[ir.Expr]:
        many = st.lists(f, min_size=0, max_size=4).map(tuple)
        return st.one_of(st.builds(ir.Not, f), st.builds(ir.And, many), st.builds(ir.Or, many),
                         st.builds(ir.Implies, f, f), st.builds(ir.Iff, f, f),
                         st.builds(ir.Xor, f, f), st.builds(ir.Ite, f, f, f))

    return st.recursive(leaf, extend, max_leaves=12)


def interpret(e: ir.Expr, cur: dict[str, int], nxt: dict[str, int]) -> int | bool:
    match e:
        case ir.Const(v):
            assert not isinstance(v, str)
            return v
        case ir.Var(name, primed):
            value = (nxt if primed else cur)[name]
            return bool(value) if name in ("p", "q") else value
        case ir.Not(a):
            return not interpret(a, cur, nxt)
        case ir.And(args):
            return all(interpret(a, cur, nxt) for a in args)
        case ir.Or(args):
            return any(interpret(a, cur, nxt) for a in args)
        case ir.Implies(a, b):
            return (not interpret(a, cur, nxt)) or bool(interpret(b, cur, nxt))
        case ir.Iff(a, b):
            return bool(interpret(a, cur, nxt)) == bool(interpret(b, cur, nxt))
        case ir.Xor(a, b):
            return bool(interpret(a, cur, nxt)) != bool(interpret(b, cur, nxt))
        case ir.Ite(c, a, b):
            return interpret(a, cur, nxt) if interpret(c, cur, nxt) else interpret(b, cur, nxt)
        case ir.Add(a, b):
            return int(interpret(a, cur, nxt)) + int(interpret(b, cur, nxt))
        case ir.Sub(a, b):
            return int(interpret(a, cur, nxt)) - int(interpret(b, cur, nxt))
        case ir.Compare(op, a, b):
            x, y = int(interpret(a, cur, nxt)), int(interpret(b, cur, nxt))
            return {"=": x == y, "!=": x != y, "<": x < y, "<=": x <= y, ">": x > y,
                    ">=": x >= y}[op]
    raise AssertionError(e)


@settings(max_examples=300, deadline=None)
@given(formulas(), st.integers(0, 2**31 - 1), st.integers(1, 40))
def test_masked_evaluation_agrees_with_interpreter(f: ir.Expr, seed: int, rows: int) -> None:
    rng = np.random.default_rng(seed)
    hi = {"p": 1, "q": 1, "n": 3, "m": 3}
    cur = {k: rng.integers(0, h + 1, rows).astype(np.int64) for k, h in hi.items()}
    nxt = {k: rng.integers(0, h + 1, rows).astype(np.int64) for k, h in hi.items()}
    got = evaluate(f, SymbolTable(VARS, [f]), cur, nxt, rows)
    assert got.shape == (rows,)
    for r in range(rows):
        want = interpret(f, {k: int(v[r]) for k, v in cur.items()},
                         {k: int(v[r]) for k, v in nxt.items()})
        assert bool(got[r]) == bool(want), (r, f)


@settings(max_examples=300, deadline=None)
@given(st.lists(formulas(), min_size=1, max_size=3), st.integers(0, 2**31 - 1),
       st.lists(st.integers(0, 5), min_size=1, max_size=12))
def test_grouped_evaluation_agrees_with_interpreter(fs: list[ir.Expr], seed: int,
                                                    sizes: list[int]) -> None:
    """Rows grouped by their current values (a machine's edges by source node, some nodes
    without edges): the per-group evaluation of the subformulas that read no next value —
    shared by shape among the formulas evaluated in turn with one grouping — gives every row
    the interpreter's answer."""
    rng = np.random.default_rng(seed)
    hi = {"p": 1, "q": 1, "n": 3, "m": 3}
    groups = len(sizes)
    rows = sum(sizes)
    node_cur = {k: rng.integers(0, h + 1, groups).astype(np.int64) for k, h in hi.items()}
    start = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    of_row = np.repeat(np.arange(groups), sizes)
    cur = {k: v[of_row] for k, v in node_cur.items()}
    nxt = {k: rng.integers(0, h + 1, rows).astype(np.int64) for k, h in hi.items()}
    grouping = Grouping(node_cur, start)
    table = SymbolTable(VARS, fs)
    for f in [*fs, fs[0]]:
        got = evaluate(f, table, cur, nxt, rows, grouping)
        assert got.shape == (rows,)
        for r in range(rows):
            want = interpret(f, {k: int(v[r]) for k, v in cur.items()},
                             {k: int(v[r]) for k, v in nxt.items()})
            assert bool(got[r]) == bool(want), (r, f)


def test_a_grouping_forgets_its_values_for_another_symbol_table() -> None:
    """Per-group values are kept for the symbol table they were computed with: enumeration
    symbols are numbered per table."""
    colour = ir.Variable("c", ir.EnumDomain(("red", "blue")), "env")
    red = ir.Compare("=", ir.Var("c"), ir.Const("red"))
    node_cur = {"c": np.asarray([0, 1], dtype=np.int64)}
    grouping = Grouping(node_cur, np.asarray([0, 1, 2], dtype=np.int64))
    cur = node_cur
    first = SymbolTable([colour])  # blue = 0, red = 1
    assert evaluate(red, first, cur, {}, 2, grouping).tolist() == [False, True]
    second = SymbolTable([colour], [ir.Const("amber")])  # amber = 0, blue = 1, red = 2
    cur2 = {"c": np.asarray([2, 1], dtype=np.int64)}
    grouping2 = Grouping(cur2, np.asarray([0, 1, 2], dtype=np.int64))
    assert evaluate(red, second, cur2, {}, 2, grouping2).tolist() == [True, False]
    grouping.cur = cur2  # the same grouping, new numbers: its memo must not answer
    assert evaluate(red, second, cur2, {}, 2, grouping).tolist() == [True, False]


def test_grouping_must_cover_the_rows() -> None:
    cols = {k: np.zeros(2, dtype=np.int64) for k in ("p", "q", "n", "m")}
    with pytest.raises(ValueError, match="grouping of 3 rows for 2 rows"):
        evaluate(ir.Var("p"), SymbolTable(VARS), cols, cols, 2,
                 Grouping(cols, np.asarray([0, 1, 3], dtype=np.int64)))
