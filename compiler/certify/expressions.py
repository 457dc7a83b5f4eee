"""Expression structure for the certifier: operands, subexpressions and shapes.

*Shapes* number structurally equal expressions alike.  Generated games repeat subexpressions —
the case-by-case rules of a belief game compare the same cell coordinates in hundreds of
conjuncts, as distinct objects — and the certifier builds or evaluates each shape once: the
BDD of a formula (:mod:`.symbolic`) and the per-node value of a subformula that reads no next
value (:mod:`.evaluate`).  Two expressions share a number exactly when they have the same
operator, the same constant (of the same type: ``True`` is not ``1``), variable or comparison,
and operands of the same shapes in the same order.
"""

from __future__ import annotations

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
    Var,
    Xor,
)
from stride.compiler.ir import children as ir_children


class EvaluationError(Exception):
    """An expression the evaluator cannot give a meaning (an IR the front end should refuse)."""


_PAIRS = frozenset({Implies, Iff, Xor, Compare, Add, Sub})


def children(e: Expr) -> tuple[Expr, ...]:
    """The operands of ``e`` (:class:`EvaluationError` for what is no expression)."""
    t = type(e)
    if t is Const or t is Var:
        return ()
    if t is And or t is Or:
        return e.args  # type: ignore[union-attr]
    if t in _PAIRS:
        return (e.lhs, e.rhs)  # type: ignore[union-attr]
    if t is Not:
        return (e.arg,)  # type: ignore[union-attr]
    if t is Ite:
        return (e.cond, e.then, e.orelse)  # type: ignore[union-attr]
    try:  # subclasses: the IR's own operand rule
        return ir_children(e)
    except TypeError:
        raise EvaluationError(f"not an expression: {e!r}") from None


def subexpressions(e: Expr) -> list[Expr]:
    """``e`` and its subexpressions, each object once."""
    seen: set[int] = set()
    out: list[Expr] = []
    stack = [e]
    while stack:
        n = stack.pop()
        if id(n) in seen:
            continue
        seen.add(id(n))
        out.append(n)
        stack.extend(children(n))
    return out


class Shapes:
    """Numbers of the shapes met so far (kept for the life of this object, which keeps the
    expressions it numbered alive: their ids stay theirs)."""

    def __init__(self) -> None:
        self._numbers: dict[tuple[object, ...], int] = {}
        self.current_only: list[bool] = []
        """Per number, whether the shape reads no next value (what is no expression does)."""
        self._seen: dict[int, int] = {}
        self._alive: list[Expr] = []

    def __len__(self) -> int:
        return len(self._numbers)

    def number(self, e: Expr) -> int:
        """The number of ``e``'s shape; what is no expression gets a number of its own."""
        seen = self._seen
        found = seen.get(id(e))
        if found is not None:
            return found
        key: tuple[object, ...]
        t = type(e)
        if t is Const:
            key = ("const", type(e.value).__name__, e.value)  # type: ignore[union-attr]
            current = True
        elif t is Var:
            key = ("var", e.name, e.primed)  # type: ignore[union-attr]
            current = not e.primed  # type: ignore[union-attr]
        else:
            try:
                operands: tuple[Expr, ...] | None = children(e)
            except EvaluationError:
                operands = None
            if operands is None or isinstance(e, (Const, Var)):
                key = ("object", len(self._numbers))  # a number of its own
                current = False
            else:
                numbers = [self.number(a) for a in operands]
                key = (t, e.op if isinstance(e, Compare) else "", *numbers)
                flags = self.current_only
                current = all([flags[k] for k in numbers])
        found = self._numbers.get(key)
        if found is None:
            found = self._numbers[key] = len(self._numbers)
            self.current_only.append(current)
        seen[id(e)] = found
        self._alive.append(e)
        return found
