"""The certifier's own BDD encoding (stride.compiler.certify.symbolic) gives every formula the
meaning the plain interpreter gives it, also when one encoding builds several formulas in turn
and reuses what it built for structurally equal parts of earlier ones (its shape memo)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from stride.compiler import ir
from stride.compiler.certify.evaluate import SymbolTable
from stride.compiler.certify.symbolic import Encoding
from test_certify_evaluate import VARS, formulas, interpret

NAMES = [v.name for v in VARS]
HI = {"p": 1, "q": 1, "n": 3, "m": 3}


@settings(max_examples=150, deadline=None)
@given(st.lists(formulas(), min_size=1, max_size=3), st.integers(0, 2**31 - 1))
def test_encoding_agrees_with_interpreter(fs: list[ir.Expr], seed: int) -> None:
    table = SymbolTable(VARS, fs)
    enc = Encoding(VARS, NAMES, table)
    built = [enc.formula(f) for f in fs]
    # and the first again from a structurally equal copy: the memo must give the same function
    assert enc.formula(_copy(fs[0])) == built[0]
    rng = np.random.default_rng(seed)
    for _ in range(12):
        cur = {k: int(rng.integers(0, h + 1)) for k, h in HI.items()}
        nxt = {k: int(rng.integers(0, h + 1)) for k, h in HI.items()}
        point: dict[int, bool] = {}
        for name in NAMES:
            point.update(enc.assignment(name, False, enc.code_of(name, _value(name, cur))))
            point.update(enc.assignment(name, True, enc.code_of(name, _value(name, nxt))))
        for f, g in zip(fs, built, strict=True):
            want = bool(interpret(f, cur, nxt))
            assert (enc.mgr.restrict(g, point) == enc.mgr.true) is want, f


def _value(name: str, vals: dict[str, int]) -> object:
    return bool(vals[name]) if name in ("p", "q") else vals[name]


def _copy(e: ir.Expr) -> ir.Expr:
    """A structurally equal expression of fresh objects."""
    match e:
        case ir.Const(v):
            return ir.Const(v)
        case ir.Var(name, primed):
            return ir.Var(name, primed)
        case ir.Not(a):
            return ir.Not(_copy(a))
        case ir.And(args):
            return ir.And(tuple(_copy(a) for a in args))
        case ir.Or(args):
            return ir.Or(tuple(_copy(a) for a in args))
        case ir.Compare(op, a, b):
            return ir.Compare(op, _copy(a), _copy(b))
        case ir.Ite(c, a, b):
            return ir.Ite(_copy(c), _copy(a), _copy(b))
    assert isinstance(e, (ir.Implies, ir.Iff, ir.Xor, ir.Add, ir.Sub))
    return type(e)(_copy(e.lhs), _copy(e.rhs))


def test_equal_shapes_of_different_operators_stay_apart() -> None:
    """x < 1 and x > 1 (and = / != ) are built separately, not confused by the memo."""
    enc = Encoding(VARS, (), SymbolTable(VARS))
    n = ir.Var("n")
    fs = [ir.Compare(op, n, ir.Const(1)) for op in ("<", ">", "=", "!=", "<=", ">=")]
    built = [enc.formula(f) for f in fs]
    assert len(set(built)) == len(built)
    # a boolean constant and the integer of the same value differ as well
    assert enc.formula(ir.Compare("=", ir.Var("p"), ir.Const(True))) == enc.formula(ir.Var("p"))
    assert enc.shape(ir.Const(True)) != enc.shape(ir.Const(1))
