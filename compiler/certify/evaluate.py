"""A vectorised evaluator of IR expressions over arrays of valuations (numpy).

Values are represented as integers: booleans 0/1, integers as themselves, enumeration symbols by
their index in a *global* symbol table (so that two variables with different enumerations compare
by symbol name).  ``evaluate(e, cur, nxt)`` takes, per variable name, an int64 array of current
and of next values (all the same length) and returns a bool array (formulas) or an int64 array
(terms).  Written from the IR's documented semantics alone; it shares nothing with the solver.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    Const,
    EnumDomain,
    Expr,
    Iff,
    Implies,
    IntDomain,
    Ite,
    Not,
    Or,
    Sub,
    Value,
    Var,
    Variable,
    Xor,
    walk,
)

Array = npt.NDArray[Any]
"""An int64 or bool array (formulas give bool arrays)."""
Columns = Mapping[str, npt.NDArray[np.int64]]


class EvaluationError(Exception):
    """An expression the evaluator cannot give a meaning (an IR the front end should refuse)."""


class SymbolTable:
    """Enumeration symbols of all domains and formulas, numbered in sorted order."""

    def __init__(self, variables: Sequence[Variable], formulas: Iterable[Expr] = ()) -> None:
        names: set[str] = set()
        for v in variables:
            if isinstance(v.domain, EnumDomain):
                names.update(v.domain.symbols)
        for f in formulas:
            names.update(n.value for n in walk(f) if isinstance(n, Const)
                         and isinstance(n.value, str))
        self.ids = {s: k for k, s in enumerate(sorted(names))}
        self.by_name = {v.name: v for v in variables}

    def number(self, var: Variable, value: Value) -> int:
        """The evaluator's integer for ``value`` of ``var`` (checked against the domain)."""
        d = var.domain
        if isinstance(d, BoolDomain) and isinstance(value, bool):
            return int(value)
        if isinstance(d, IntDomain) and isinstance(value, int) and not isinstance(value, bool):
            if d.lo <= value <= d.hi:
                return value
        if isinstance(d, EnumDomain) and isinstance(value, str) and value in d.symbols:
            return self.ids[value]
        raise EvaluationError(f"value {value!r} is not in the domain {d} of '{var.name}'")

    def columns(self, variables: Sequence[Variable], rows: Sequence[Sequence[Value]]
                ) -> dict[str, npt.NDArray[np.int64]]:
        """Per variable, the array of its numbers over ``rows`` (valuations in variable order)."""
        out: dict[str, npt.NDArray[np.int64]] = {}
        for k, v in enumerate(variables):
            out[v.name] = np.fromiter((self.number(v, r[k]) for r in rows), dtype=np.int64,
                                      count=len(rows))
        return out


def _is_bool(e: Expr, table: SymbolTable) -> bool:
    match e:
        case Const(value):
            return isinstance(value, bool)
        case Var(name):
            return isinstance(table.by_name[name].domain, BoolDomain)
        case Ite(_, a, _):
            return _is_bool(a, table)
        case Add() | Sub():
            return False
    return True


def _b(x: Array | np.generic) -> Array:
    return np.asarray(x).astype(np.bool_, copy=False)


def _i(x: Array | np.generic) -> Array:
    return np.asarray(x).astype(np.int64, copy=False)


def evaluate(e: Expr, table: SymbolTable, cur: Columns, nxt: Columns, length: int) -> Array:
    """``e`` over ``length`` valuations; booleans come back as bool arrays.

    Constants stay scalars and broadcast; ``∧``, ``∨`` and ``→`` stop early once the result is
    decided for every row (case-by-case specifications are mostly guards that never fire)."""
    memo: dict[int, Array] = {}

    def go(node: Expr) -> Array:
        key = id(node)
        hit = memo.get(key)
        if hit is not None:
            return hit
        result = _eval(node)
        memo[key] = result
        return result

    def _eval(node: Expr) -> Array:
        match node:
            case Const(value):
                if isinstance(value, str):
                    return np.asarray(table.ids[value], dtype=np.int64)
                return np.asarray(value, dtype=np.bool_ if isinstance(value, bool) else np.int64)
            case Var(name, primed):
                cols = nxt if primed else cur
                if name not in cols:
                    raise EvaluationError(f"'{name}{chr(39) if primed else ''}' has no value here")
                col = cols[name]
                if isinstance(table.by_name[name].domain, BoolDomain):
                    return col.astype(np.bool_)
                return col
            case Not(a):
                return ~_b(go(a))
            case And(args):
                acc: Array = np.asarray(True)
                for a in args:
                    acc = acc & _b(go(a))
                    if not acc.any():
                        break
                return acc
            case Or(args):
                acc = np.asarray(False)
                for a in args:
                    acc = acc | _b(go(a))
                    if acc.all():
                        break
                return acc
            case Implies(a, b):
                guard = _b(go(a))
                if not guard.any():
                    return np.asarray(True)
                return ~guard | _b(go(b))
            case Iff(a, b):
                return np.equal(_b(go(a)), _b(go(b)))
            case Xor(a, b):
                return np.not_equal(_b(go(a)), _b(go(b)))
            case Ite(c, a, b):
                return np.where(_b(go(c)), go(a), go(b))
            case Add(a, b):
                return _i(go(a)) + _i(go(b))
            case Sub(a, b):
                return _i(go(a)) - _i(go(b))
            case Compare(op, a, b):
                if _is_bool(a, table) != _is_bool(b, table):
                    raise EvaluationError(f"comparison of a formula with a term: {node!r}")
                x64, y64 = _i(go(a)), _i(go(b))
                if op == "=":
                    return np.equal(x64, y64)
                if op == "!=":
                    return np.not_equal(x64, y64)
                if op == "<":
                    return x64 < y64
                if op == "<=":
                    return x64 <= y64
                if op == ">":
                    return x64 > y64
                if op == ">=":
                    return x64 >= y64
        raise EvaluationError(f"not an expression: {node!r}")

    out = go(e)
    return np.broadcast_to(out, (length,)) if out.shape != (length,) else out
