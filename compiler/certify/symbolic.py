"""The certifier's own BDD encoding of initial conditions and ρe, for counting allowed moves.

Deliberately simple, so that it is obviously correct and independent of the solver's encoding:
a variable of k values gets ⌈log₂ k⌉ bits (offset binary, at least one); a *term* is a map from
each value it can take to the BDD of "the term has that value" (so ``+``, ``-`` and comparisons
enumerate value pairs); a formula is a BDD.  Values are the evaluator's integers
(:class:`~stride.compiler.certify.evaluate.SymbolTable`).
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Sequence

from stride.compiler.bdd import Function, Manager, make_manager
from stride.compiler.certify.evaluate import EvaluationError, SymbolTable
from stride.compiler.certify.expressions import Shapes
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

_COMPARE: dict[str, Callable[[int, int], bool]] = {
    "=": operator.eq, "!=": operator.ne, "<": operator.lt,
    "<=": operator.le, ">": operator.gt, ">=": operator.ge,
}


def _numbers(v: Variable, table: SymbolTable) -> list[int]:
    d = v.domain
    if isinstance(d, BoolDomain):
        return [0, 1]
    if isinstance(d, IntDomain):
        return list(d.values())
    assert isinstance(d, EnumDomain)
    return [table.ids[s] for s in d.symbols]


class Encoding:
    """Bits for the current values of every variable and the next values of ``primed``."""

    def __init__(self, variables: Sequence[Variable], primed: Sequence[str], table: SymbolTable,
                 backend: str = "oxidd", shapes: Shapes | None = None) -> None:
        self.mgr: Manager = make_manager(backend)
        self.table = table
        self.vars = {v.name: v for v in variables}
        self.bits: dict[tuple[str, bool], list[int]] = {}
        self.numbers = {v.name: _numbers(v, table) for v in variables}
        for v in variables:
            width = max(1, (v.domain.size() - 1).bit_length())
            for primed_copy in (False, True):
                if primed_copy and v.name not in primed:
                    continue
                self.bits[(v.name, primed_copy)] = [
                    self.mgr.add_var(f"{v.name}{chr(39) if primed_copy else ''}#{b}")
                    for b in range(width)
                ]
        self._terms: dict[tuple[str, bool], dict[int, Function]] = {}
        self._shapes = shapes if shapes is not None else Shapes()
        self._forms: dict[int, Function] = {}
        self._term_maps: dict[int, dict[int, Function]] = {}
        """The BDDs built so far, by shape, kept across :meth:`formula` calls: the
        case-by-case conjuncts of generated games repeat their guards' comparisons."""

    # -- codes -------------------------------------------------------------------------------

    def code_cube(self, name: str, primed: bool, code: int) -> Function:
        f = self.mgr.true
        for b, idx in enumerate(self.bits[(name, primed)]):
            f = f & (self.mgr.var(idx) if (code >> b) & 1 else ~self.mgr.var(idx))
        return f

    def assignment(self, name: str, primed: bool, code: int) -> dict[int, bool]:
        return {idx: bool((code >> b) & 1) for b, idx in enumerate(self.bits[(name, primed)])}

    def code_of(self, name: str, value: Value) -> int:
        return self.numbers[name].index(self.table.number(self.vars[name], value))

    def valid(self, names: Sequence[str], primed: bool) -> Function:
        """Every named variable holds a code of its domain."""
        f = self.mgr.true
        for n in names:
            f = f & self.mgr_or(self.var_term(n, primed).values())
        return f

    def mgr_or(self, fs: object) -> Function:
        acc = self.mgr.false
        for g in fs:  # type: ignore[attr-defined]
            acc = acc | g
        return acc

    # -- expressions -------------------------------------------------------------------------

    def var_term(self, name: str, primed: bool) -> dict[int, Function]:
        key = (name, primed)
        if key not in self.bits:
            raise EvaluationError(f"'{name}{chr(39) if primed else ''}' may not be read here")
        if key not in self._terms:
            self._terms[key] = {
                num: self.code_cube(name, primed, code)
                for code, num in enumerate(self.numbers[name])
            }
        return self._terms[key]

    def shape(self, e: Expr) -> int:
        """The number of ``e``'s shape (:class:`~.expressions.Shapes`)."""
        return self._shapes.number(e)

    def formula(self, e: Expr) -> Function:
        memo = self._forms
        tmemo = self._term_maps
        mgr = self.mgr

        def is_bool(node: Expr) -> bool:
            match node:
                case Const(value):
                    return isinstance(value, bool)
                case Var(name):
                    return isinstance(self.vars[name].domain, BoolDomain)
                case Ite(_, a, _):
                    return is_bool(a)
                case Add() | Sub():
                    return False
            return True

        def term(node: Expr) -> dict[int, Function]:
            key = self.shape(node)
            if key in tmemo:
                return tmemo[key]
            result: dict[int, Function]
            if is_bool(node):
                f = form(node)
                result = {0: ~f, 1: f}
            else:
                match node:
                    case Const(value):
                        num = self.table.ids[value] if isinstance(value, str) else int(value)
                        result = {num: mgr.true}
                    case Var(name, primed):
                        result = self.var_term(name, primed)
                    case Add(a, b) | Sub(a, b):
                        op = operator.add if isinstance(node, Add) else operator.sub
                        result = {}
                        for x, fx in term(a).items():
                            for y, fy in term(b).items():
                                z = op(x, y)
                                g = fx & fy
                                result[z] = result[z] | g if z in result else g
                    case Ite(c, a, b):
                        fc = form(c)
                        ta, tb = term(a), term(b)
                        result = {}
                        for k in set(ta) | set(tb):
                            result[k] = ((fc & ta[k]) if k in ta else mgr.false) | (
                                (~fc & tb[k]) if k in tb else mgr.false)
                    case _:
                        raise EvaluationError(f"not a term: {node!r}")
            tmemo[key] = result
            return result

        def form(node: Expr) -> Function:
            key = self.shape(node)
            if key in memo:
                return memo[key]
            f: Function
            match node:
                case Const(value):
                    if not isinstance(value, bool):
                        raise EvaluationError(f"not a formula: {node!r}")
                    f = mgr.true if value else mgr.false
                case Var(name, primed):
                    f = self.var_term(name, primed)[1]
                case Not(a):
                    f = ~form(a)
                case And(args):
                    f = mgr.true
                    for a in args:
                        f = f & form(a)
                case Or(args):
                    f = mgr.false
                    for a in args:
                        f = f | form(a)
                case Implies(a, b):
                    f = ~form(a) | form(b)
                case Iff(a, b):
                    f = ~(form(a) ^ form(b))
                case Xor(a, b):
                    f = form(a) ^ form(b)
                case Ite(c, a, b):
                    f = mgr.ite(form(c), form(a), form(b))
                case Compare(op, a, b):
                    ta, tb = term(a), term(b)
                    cmp = _COMPARE[op]
                    f = mgr.false
                    if len(tb) == 1 or len(ta) == 1:
                        for x, fx in ta.items():
                            for y, fy in tb.items():
                                if cmp(x, y):
                                    f = f | (fx & fy)
                    else:
                        for x, fx in ta.items():
                            ys = [fy for y, fy in tb.items() if cmp(x, y)]
                            if ys:
                                f = f | (fx & self.mgr_or(ys))
                case _:
                    raise EvaluationError(f"not a formula: {node!r}")
            memo[key] = f
            return f

        return form(e)
