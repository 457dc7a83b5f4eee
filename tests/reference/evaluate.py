"""An evaluator of Game IR expressions on a (current, next) pair of valuations.

Semantics (``compiler/ir.py``): exact integer arithmetic (Python ``int``, no wrap-around),
comparisons on the exact values, enumeration literals compared by symbol (``=``/``!=`` only).
Values are typed strictly — ``bool``, ``int`` and ``str`` never mix, so ``True = 1`` is an error
rather than Python's ``True == 1`` — because a reference that quietly accepts an ill-typed IR
would hide the very bugs it exists to catch.

An expression is a DAG (nodes compare by identity); :class:`Evaluator` lists its nodes once in
post-order and evaluates each node once per valuation pair.  It also remembers its result per
projection of the valuations onto the variables the expression mentions (its support), since the
explicit solver evaluates the same formula on many pairs that agree there.

Usage::

    ev = Evaluator(formula, [v.name for v in game.variables])
    ev(current_state, next_state)        # states are tuples in ``game.variables`` order
    evaluate(formula, {"x": 1}, {"x": 2})  # one-off, on name -> value mappings
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

from stride.compiler.ir import (
    Add,
    And,
    Compare,
    Const,
    Expr,
    Iff,
    Implies,
    Ite,
    Not,
    Or,
    Sub,
    Value,
    Var,
    Variable,
    Xor,
)

State = tuple[Value, ...]
"""A valuation of every variable, in ``game.variables`` order."""
PartialState = tuple[Value | None, ...]
"""A valuation in which some variables are unknown (``None``), e.g. the system's next values
while the environment's safety assumption is evaluated."""


def valuations(variables: Sequence[Variable]) -> list[tuple[Value, ...]]:
    """Every valuation of ``variables`` (tuples in their order), in lexicographic domain order."""
    domains: list[tuple[Value, ...]] = [tuple(v.domain.values()) for v in variables]
    return [tuple(p) for p in itertools.product(*domains)]


class EvaluationError(Exception):
    """The expression is ill-formed for evaluation (ill-typed, unknown or unavailable variable)."""


def _children(e: Expr) -> tuple[Expr, ...]:
    if isinstance(e, Const | Var):
        return ()
    if isinstance(e, Not):
        return (e.arg,)
    if isinstance(e, And | Or):
        return e.args
    if isinstance(e, Implies | Iff | Xor | Compare | Add | Sub):
        return (e.lhs, e.rhs)
    if isinstance(e, Ite):
        return (e.cond, e.then, e.orelse)
    raise EvaluationError(f"not an IR expression: {e!r}")


def postorder(e: Expr) -> list[Expr]:
    """Every node of ``e`` exactly once (by identity), children before parents."""
    order: list[Expr] = []
    done: set[int] = set()
    stack: list[tuple[Expr, bool]] = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in done:
            continue
        if expanded:
            done.add(id(node))
            order.append(node)
            continue
        stack.append((node, True))
        for child in reversed(_children(node)):
            if id(child) not in done:
                stack.append((child, False))
    return order


def mentioned(e: Expr) -> set[tuple[str, bool]]:
    """The ``(name, primed)`` pairs of the variables ``e`` mentions."""
    return {(n.name, n.primed) for n in postorder(e) if isinstance(n, Var)}


def _kind(v: object) -> str:
    if isinstance(v, bool):
        return "bool"
    if isinstance(v, int):
        return "int"
    if isinstance(v, str):
        return "enum"
    return type(v).__name__


def _bool(v: Value, node: Expr) -> bool:
    if not isinstance(v, bool):
        raise EvaluationError(f"expected a formula, got {_kind(v)} value {v!r} in {node!r}")
    return v


def _int(v: Value, node: Expr) -> int:
    if isinstance(v, bool) or not isinstance(v, int):
        raise EvaluationError(f"expected an integer, got {_kind(v)} value {v!r} in {node!r}")
    return v


def _compare(node: Compare, a: Value, b: Value) -> bool:
    if _kind(a) != _kind(b):
        raise EvaluationError(f"comparison of {_kind(a)} with {_kind(b)} in {node!r}")
    if node.op == "=":
        return a == b
    if node.op == "!=":
        return a != b
    x, y = _int(a, node), _int(b, node)
    if node.op == "<":
        return x < y
    if node.op == "<=":
        return x <= y
    if node.op == ">":
        return x > y
    if node.op == ">=":
        return x >= y
    raise EvaluationError(f"unknown comparison operator {node.op!r}")


def _apply(node: Expr, args: list[Value]) -> Value:
    """The value of ``node`` given its children's values ``args`` (in ``_children`` order)."""
    if isinstance(node, Const):
        if _kind(node.value) not in ("bool", "int", "enum"):
            raise EvaluationError(f"constant of unsupported type: {node!r}")
        return node.value
    if isinstance(node, Not):
        return not _bool(args[0], node)
    if isinstance(node, And):
        return all([_bool(a, node) for a in args])
    if isinstance(node, Or):
        return any([_bool(a, node) for a in args])
    if isinstance(node, Implies):
        return (not _bool(args[0], node)) or _bool(args[1], node)
    if isinstance(node, Iff):
        return _bool(args[0], node) == _bool(args[1], node)
    if isinstance(node, Xor):
        return _bool(args[0], node) != _bool(args[1], node)
    if isinstance(node, Ite):
        if _kind(args[1]) != _kind(args[2]):
            raise EvaluationError(f"branches of {_kind(args[1])} and {_kind(args[2])} in {node!r}")
        return args[1] if _bool(args[0], node) else args[2]
    if isinstance(node, Compare):
        return _compare(node, args[0], args[1])
    if isinstance(node, Add):
        return _int(args[0], node) + _int(args[1], node)
    if isinstance(node, Sub):
        return _int(args[0], node) - _int(args[1], node)
    raise EvaluationError(f"cannot apply {node!r}")


class Evaluator:
    """One expression, ready to be evaluated on valuation tuples in ``names`` order."""

    def __init__(self, expr: Expr, names: Sequence[str]) -> None:
        self.expr = expr
        index = {name: k for k, name in enumerate(names)}
        self._nodes = postorder(expr)
        slot = {id(n): k for k, n in enumerate(self._nodes)}
        self._child_slots = [[slot[id(c)] for c in _children(n)] for n in self._nodes]
        self._var_ref: list[tuple[int, bool] | None] = []
        for n in self._nodes:
            if isinstance(n, Var):
                if n.name not in index:
                    raise EvaluationError(f"unknown variable {n.name!r} in {expr!r}")
                self._var_ref.append((index[n.name], n.primed))
            else:
                self._var_ref.append(None)
        refs = {r for r in self._var_ref if r is not None}
        self.support_current = tuple(sorted(k for k, primed in refs if not primed))
        self.support_next = tuple(sorted(k for k, primed in refs if primed))
        self._cache: dict[tuple[Value | None, ...], Value] = {}

    def __call__(self, current: PartialState, next: PartialState | None = None) -> Value:
        """The value of the expression when the variables hold ``current`` now, ``next`` after."""
        key = tuple(current[k] for k in self.support_current)
        if self.support_next:
            if next is None:
                raise EvaluationError(f"next-step values needed by {self.expr!r}")
            key += tuple(next[k] for k in self.support_next)
        hit = self._cache.get(key)
        if hit is not None:
            return hit
        vals: list[Value] = []
        for node, slots, ref in zip(self._nodes, self._child_slots, self._var_ref, strict=True):
            if ref is None:
                vals.append(_apply(node, [vals[s] for s in slots]))
                continue
            k, primed = ref
            source = next if primed else current
            value = source[k] if source is not None else None
            if value is None:
                when = "next" if primed else "current"
                raise EvaluationError(f"the {when} value of {node!r} is not available")
            vals.append(value)
        result = vals[-1]
        self._cache[key] = result
        return result

    def holds(self, current: PartialState, next: PartialState | None = None) -> bool:
        """The expression's truth value; an error if it is not a formula."""
        return _bool(self(current, next), self.expr)


def evaluate(
    expr: Expr, current: Mapping[str, Value], next: Mapping[str, Value] | None = None
) -> Value:
    """The value of ``expr`` when variable ``n`` holds ``current[n]`` now and ``next[n]`` after.

    Variables are looked up by name; a primed variable needs ``next``.
    """
    names = sorted(set(current) | set(next or {}))
    cur = tuple(current.get(n) for n in names)
    nxt = tuple(next.get(n) for n in names) if next is not None else None
    return Evaluator(expr, names)(cur, nxt)
