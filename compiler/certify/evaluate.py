"""A vectorised evaluator of IR expressions over arrays of valuations (numpy).

Values are represented as integers: booleans 0/1, integers as themselves, enumeration symbols by
their index in a *global* symbol table (so that two variables with different enumerations compare
by symbol name).  ``evaluate(e, cur, nxt)`` takes, per variable name, an int64 array of current
and of next values (all the same length) and returns a bool array (formulas) or an int64 array
(terms).  Written from the IR's documented semantics alone; it shares nothing with the solver.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt
from stride.compiler.certify.expressions import (
    EvaluationError,
    Shapes,
    children,
    subexpressions,
)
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
)

__all__ = ["EvaluationError", "Grouping", "SymbolTable", "children", "evaluate",
           "subexpressions"]

Array = npt.NDArray[Any]
"""An int64 or bool array (formulas give bool arrays)."""
Columns = Mapping[str, npt.NDArray[np.int64]]


class SymbolTable:
    """Enumeration symbols of all domains and formulas, numbered in sorted order."""

    def __init__(self, variables: Sequence[Variable], formulas: Iterable[Expr] = (),
                 symbols: Iterable[str] = ()) -> None:
        """The symbols of the variables' enumerations, the formulas' string constants and
        ``symbols``."""
        names: set[str] = set(symbols)
        for v in variables:
            if isinstance(v.domain, EnumDomain):
                names.update(v.domain.symbols)
        for f in formulas:
            names.update(n.value for n in subexpressions(f) if isinstance(n, Const)
                         and isinstance(n.value, str))
        self.ids = {s: k for k, s in enumerate(sorted(names))}
        self.by_name = {v.name: v for v in variables}
        self._numbers: dict[str, Callable[[Value], int]] = {}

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
        sizes = set(map(len, rows)) - {len(variables)}
        if sizes:
            raise EvaluationError(f"a valuation of {min(sizes)} values for "
                                  f"{len(variables)} variables")
        by_column = list(zip(*rows, strict=True)) if rows else [() for _ in variables]
        for v, col in zip(variables, by_column, strict=True):
            if set(map(type, col)) <= {_TYPE.get(type(v.domain))}:
                # one type of value: values equal as keys are the same value, numbered once
                known = {x: self.number(v, x) for x in set(col)}
                number: Callable[[Value], int] = known.__getitem__
            else:
                number = self.number_of(v)
            out[v.name] = np.fromiter(map(number, col), dtype=np.int64, count=len(rows))
        return out

    def number_of(self, var: Variable) -> Callable[[Value], int]:
        """:meth:`number` for ``var``, remembering each value's answer (keyed by its type too,
        so that ``True`` and ``1`` stay apart)."""
        found = self._numbers.get(var.name)
        if found is None:
            known: dict[tuple[type, Value], int] = {}

            def number(value: Value) -> int:
                key = (type(value), value)
                n = known.get(key)
                if n is None:
                    n = known[key] = self.number(var, value)
                return n

            found = self._numbers[var.name] = number
        return found


_TYPE: dict[type, type] = {BoolDomain: bool, IntDomain: int, EnumDomain: str}
"""The type of a domain's values (``bool`` is not ``int`` here: ``type`` tells them apart)."""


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


class Grouping:
    """Rows that come in groups sharing their current values: the rows of group ``g`` are
    ``start[g] .. start[g+1]`` (so rows are sorted by group) and ``cur`` holds each variable's
    current value per group — a machine's edges grouped by their source node.  A subformula
    that reads no next value is then evaluated once per group instead of once per row, and
    once per shape (:class:`~.expressions.Shapes`) for all evaluations with this grouping."""

    def __init__(self, cur: Columns, start: npt.NDArray[np.int64],
                 shapes: Shapes | None = None) -> None:
        self.cur = cur
        self.start = np.asarray(start, dtype=np.int64)
        self.size = len(self.start) - 1
        self._of_row: npt.NDArray[np.intp] | None = None
        self.shapes = shapes if shapes is not None else Shapes()
        self.memo: dict[int, Array] = {}
        """Per shape, its value in every group (never written into)."""
        self.table: SymbolTable | None = None
        """The symbol table of those values."""

    def of_row(self) -> npt.NDArray[np.intp]:
        """The group of every row."""
        if self._of_row is None:
            self._of_row = np.repeat(np.arange(self.size, dtype=np.intp), np.diff(self.start))
        return self._of_row

    def rows_of(self, groups: npt.NDArray[np.intp]) -> npt.NDArray[np.intp]:
        """The rows of ``groups`` (ascending group numbers), ascending."""
        lo = self.start[groups]
        counts = self.start[groups + 1] - lo
        ends = np.cumsum(counts)
        total = int(ends[-1]) if len(ends) else 0
        return (np.arange(total, dtype=np.intp)
                - np.repeat(ends - counts - lo, counts).astype(np.intp, copy=False))


class _Rows:
    """Some of the valuations: all of them (``index`` is ``None``) or those at ``index``, with
    each variable's column fetched once per subset.  All of them may come with a
    :class:`Grouping` (``groups``: its groups as rows of their own)."""

    def __init__(self, cur: Columns, nxt: Columns, length: int,
                 index: npt.NDArray[np.intp] | None = None,
                 grouping: Grouping | None = None) -> None:
        self.cur, self.nxt, self.index = cur, nxt, index
        self.length = length if index is None else len(index)
        self.columns: dict[tuple[str, bool], Array] = {}
        self.memo: dict[int, Array] = {}
        self.grouping = grouping
        self.groups = (None if grouping is None else
                       _Rows(grouping.cur, {}, grouping.size))
        self.shared: Grouping | None = None
        """The grouping whose groups these rows are (its memo is theirs)."""
        if self.groups is not None:
            self.groups.shared = grouping

    def column(self, name: str, primed: bool) -> Array:
        key = (name, primed)
        col = self.columns.get(key)
        if col is None:
            cols = self.nxt if primed else self.cur
            if name not in cols:
                raise EvaluationError(f"'{name}{chr(39) if primed else ''}' has no value here")
            col = cols[name] if self.index is None else cols[name][self.index]
            self.columns[key] = col
        return col

    def sub(self, local: npt.NDArray[np.intp]) -> _Rows:
        """The rows at positions ``local`` of this subset."""
        index = local if self.index is None else self.index[local]
        return _Rows(self.cur, self.nxt, 0, index)


def evaluate(e: Expr, table: SymbolTable, cur: Columns, nxt: Columns, length: int,
             grouping: Grouping | None = None) -> Array:
    """``e`` over ``length`` valuations; booleans come back as bool arrays.

    Constants stay scalars and broadcast.  ``∧``, ``∨``, ``→`` and if-then-else evaluate
    their later operands only on the rows the earlier ones leave undecided (case-by-case
    specifications are mostly guards that hold on few rows), so a guarded formula costs the
    guard on every row and its body on the rows where the guard holds.

    With a ``grouping`` of the ``length`` rows, a subformula that reads no next value is
    evaluated once per group, and the operands of ``∧`` and ``∨`` that read none (the guard
    of ``→``) decide whole groups first: the other operands see only the rows of the groups
    they leave undecided."""
    if grouping is not None:
        if int(grouping.start[-1]) != length:
            raise ValueError(f"a grouping of {int(grouping.start[-1])} rows for {length} rows")
        if grouping.table is not table:
            grouping.memo.clear()
            grouping.table = table
    def current_only(node: Expr) -> bool:
        """``node`` reads no next value (asked with a grouping only)."""
        assert grouping is not None
        return grouping.shapes.current_only[grouping.shapes.number(node)]

    def go(node: Expr, rows: _Rows) -> Array:
        key = id(node)
        hit = rows.memo.get(key)
        if hit is not None:
            return hit
        if rows.shared is not None:
            shape = rows.shared.shapes.number(node)
            result = rows.shared.memo.get(shape)
            if result is None:
                result = rows.shared.memo[shape] = _eval(node, rows)
        elif (rows.groups is not None and rows.grouping is not None
                and not isinstance(node, Const) and current_only(node)):
            result = go(node, rows.groups)
            if result.shape:
                result = result[rows.grouping.of_row()]
        else:
            result = _eval(node, rows)
        rows.memo[key] = result
        return result

    def fold(args: Sequence[Expr], rows: _Rows, stop: bool) -> Array:
        """``∧`` (``stop`` false) or ``∨`` (``stop`` true) of the non-empty ``args``."""
        acc = np.broadcast_to(_b(go(args[0], rows)), (rows.length,))
        for a in args[1:]:
            acc = undecided(acc, rows, a, stop)
        return acc

    def by_groups(guard: Array, rows: _Rows, decided: bool, rest: Callable[[_Rows], Array]
                  ) -> Array:
        """Over grouped ``rows``: ``decided`` on the rows of the groups where ``guard`` (one
        value per group) is ``decided``, ``rest`` of the other rows on those."""
        assert rows.groups is not None and rows.grouping is not None
        guard = np.broadcast_to(guard, (rows.groups.length,))
        out = np.full(rows.length, decided)
        open_groups = np.flatnonzero(guard != decided)
        if open_groups.size:
            open_rows = rows.grouping.rows_of(open_groups)
            if open_rows.size:
                out[open_rows] = _b(rest(rows.sub(open_rows)))
        return out

    def undecided(acc: Array, rows: _Rows, node: Expr, stop: bool) -> Array:
        """``acc`` (a bool array over ``rows``) combined with ``node`` on the rows where it is
        not yet ``stop``: the rows where it is ``stop`` keep it."""
        open_rows = np.flatnonzero(acc != stop)
        if open_rows.size == 0:
            return acc
        if open_rows.size == rows.length:
            val = _b(go(node, rows))
            return (acc & val) if not stop else (acc | val)
        val = _b(go(node, rows.sub(open_rows)))
        out = acc.copy()
        out[open_rows] = val
        return out

    def _eval(node: Expr, rows: _Rows) -> Array:
        match node:
            case Const(value):
                if isinstance(value, str):
                    return np.asarray(table.ids[value], dtype=np.int64)
                return np.asarray(value, dtype=np.bool_ if isinstance(value, bool) else np.int64)
            case Var(name, primed):
                col = rows.column(name, primed)
                if isinstance(table.by_name[name].domain, BoolDomain):
                    return col.astype(np.bool_)
                return col
            case Not(a):
                return ~_b(go(a, rows))
            case And(args) | Or(args):
                stop = isinstance(node, Or)  # the value that decides a row
                if not args:
                    return np.asarray(not stop)
                if rows.groups is not None:
                    first = [a for a in args if current_only(a)]
                    if first:
                        later = [a for a in args if not current_only(a)]
                        return by_groups(fold(first, rows.groups, stop), rows, stop,
                                         lambda sub: fold(later, sub, stop))
                return fold(args, rows, stop)
            case Implies(a, b) if rows.groups is not None and current_only(a):
                return by_groups(~_b(go(a, rows.groups)), rows, True, lambda sub: go(b, sub))
            case Implies(a, b):
                guard = np.broadcast_to(_b(go(a, rows)), (rows.length,))
                return undecided(~guard, rows, b, True)
            case Iff(a, b):
                return np.equal(_b(go(a, rows)), _b(go(b, rows)))
            case Xor(a, b):
                return np.not_equal(_b(go(a, rows)), _b(go(b, rows)))
            case Ite(c, a, b):
                cond = np.broadcast_to(_b(go(c, rows)), (rows.length,))
                then_rows, else_rows = np.flatnonzero(cond), np.flatnonzero(~cond)
                if else_rows.size == 0:
                    return go(a, rows)
                if then_rows.size == 0:
                    return go(b, rows)
                x, y = go(a, rows.sub(then_rows)), go(b, rows.sub(else_rows))
                out = np.empty(rows.length, dtype=np.result_type(x, y))
                out[then_rows] = x
                out[else_rows] = y
                return out
            case Add(a, b):
                return _i(go(a, rows)) + _i(go(b, rows))
            case Sub(a, b):
                return _i(go(a, rows)) - _i(go(b, rows))
            case Compare(op, a, b):
                if _is_bool(a, table) != _is_bool(b, table):
                    raise EvaluationError(f"comparison of a formula with a term: {node!r}")
                x64, y64 = _i(go(a, rows)), _i(go(b, rows))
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

    out = go(e, _Rows(cur, nxt, length, grouping=grouping))
    return np.broadcast_to(out, (length,)) if out.shape != (length,) else out
