"""Mission formulas → Game IR expressions, with names resolved and types checked.

A :class:`Scope` maps the names a formula may use to game variables (``x``, ``cassie.heading``),
cell pairs (``cassie.cell`` = (``cassie.x``, ``cassie.y``)) and places.  A cell compares with a
cell, a place, ``l<index>`` or a ``(col, row)`` literal, and only by ``=`` / ``!=``:

    c = d  ≡  c.x = d.x ∧ c.y = d.y

Booleans compare by ``<->`` (``=``) and xor (``!=``); enumerations against their own literals.
Type errors are diagnostics at the offending sub-formula, saying what would be valid.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Literal

from stride.compiler import ir
from stride.dsl.diagnostics import Diagnostic, Span
from stride.dsl.syntax import FBinary, FBool, FCell, FExpr, FNot, FNum, FRef

Kind = Literal["bool", "int", "enum", "cell"]


@dataclass(frozen=True)
class VarSym:
    name: str
    domain: ir.Domain


@dataclass(frozen=True)
class CellSym:
    x: str
    y: str


@dataclass(frozen=True)
class PlaceSym:
    cell: tuple[int, int]


Symbol = VarSym | CellSym | PlaceSym


@dataclass
class Scope:
    symbols: dict[str, Symbol] = field(default_factory=dict)
    grid: tuple[int, int] | None = None
    """(columns, rows) of the world map, so ``l<index>`` names a cell in reading order."""

    def names(self) -> list[str]:
        return sorted(self.symbols)


class FormulaError(Exception):
    def __init__(self, message: str, span: Span, hint: str | None = None) -> None:
        super().__init__(message)
        self.diagnostic = Diagnostic.error(message, span, hint=hint)


@dataclass(frozen=True)
class Typed:
    kind: Kind
    expr: ir.Expr | None = None
    domain: ir.Domain | None = None
    cell: tuple[ir.Expr, ir.Expr] | None = None
    literal: str | None = None
    """An unresolved word: an enumeration literal, if the other side is an enumeration."""


class Translator:
    def __init__(self, scope: Scope) -> None:
        self.scope = scope

    def formula(self, e: FExpr) -> ir.Expr:
        t = self.typed(e)
        self._resolved(t, e.span)
        if t.kind != "bool" or t.expr is None:
            raise FormulaError(f"expected a condition (true or false), found {self._what(t)}",
                               e.span, hint="compare it, e.g. x = 3")
        return t.expr

    def _resolved(self, t: Typed, span: Span) -> None:
        """A word that is no variable is an enumeration literal only beside an enumeration;
        where a condition or a number is expected it is an unknown name."""
        if t.literal is not None:
            raise FormulaError(f"unknown name '{t.literal}'", span,
                               hint="known names: " + ", ".join(self.scope.names()))

    def _what(self, t: Typed) -> str:
        if t.literal is not None:
            return f"the word '{t.literal}'"
        return {"int": "a number", "enum": "an enumeration value", "cell": "a cell",
                "bool": "a condition"}[t.kind]

    def typed(self, e: FExpr) -> Typed:
        match e:
            case FNum(value):
                return Typed("int", ir.Const(value))
            case FBool(value):
                return Typed("bool", ir.Const(value))
            case FCell(col, row):
                return Typed("cell", cell=(self.integer(col), self.integer(row)))
            case FRef(name, primed):
                return self.ref(name, primed, e.span)
            case FNot(arg):
                return Typed("bool", ir.Not(self.formula(arg)))
            case FBinary(op, lhs, rhs):
                return self.binary(op, lhs, rhs, e.span)
        raise FormulaError("unsupported formula", e.span)

    def integer(self, e: FExpr) -> ir.Expr:
        t = self.typed(e)
        self._resolved(t, e.span)
        if t.kind != "int" or t.expr is None:
            raise FormulaError(f"expected a number, found {self._what(t)}", e.span)
        return t.expr

    def ref(self, name: str, primed: bool, span: Span) -> Typed:
        sym = self.scope.symbols.get(name)
        if sym is None and self.scope.grid is not None and re.fullmatch(r"l[0-9]+", name):
            cols, rows = self.scope.grid
            index = int(name[1:])
            if primed:
                raise FormulaError(f"'{name}' is a cell, which has no next value", span)
            if index >= cols * rows:
                raise FormulaError(f"cell {name} is outside the {cols}×{rows} map", span,
                                   hint=f"cells are l0 … l{cols * rows - 1} (row × {cols} + col)")
            return Typed("cell", cell=(ir.Const(index % cols), ir.Const(index // cols)))
        if sym is None:
            if primed:
                raise FormulaError(f"unknown variable '{name}'", span,
                                   hint="known names: " + ", ".join(self.scope.names()))
            return Typed("enum", literal=name)
        if isinstance(sym, PlaceSym):
            if primed:
                raise FormulaError(f"'{name}' is a place, which has no next value", span)
            return Typed("cell", cell=(ir.Const(sym.cell[0]), ir.Const(sym.cell[1])))
        if isinstance(sym, CellSym):
            return Typed("cell", cell=(ir.Var(sym.x, primed), ir.Var(sym.y, primed)))
        v = ir.Var(sym.name, primed)
        if isinstance(sym.domain, ir.BoolDomain):
            return Typed("bool", v, sym.domain)
        if isinstance(sym.domain, ir.IntDomain):
            return Typed("int", v, sym.domain)
        return Typed("enum", v, sym.domain)

    def binary(self, op: str, lhs: FExpr, rhs: FExpr, span: Span) -> Typed:
        if op in ("&", "|", "->", "<->"):
            a, b = self.formula(lhs), self.formula(rhs)
            match op:
                case "&":
                    return Typed("bool", ir.And((a, b)))
                case "|":
                    return Typed("bool", ir.Or((a, b)))
                case "->":
                    return Typed("bool", ir.Implies(a, b))
            return Typed("bool", ir.Iff(a, b))
        if op in ("+", "-"):
            a, b = self.integer(lhs), self.integer(rhs)
            return Typed("int", ir.Add(a, b) if op == "+" else ir.Sub(a, b))
        return self.compare(op, lhs, rhs, span)

    def compare(self, op: str, lhs: FExpr, rhs: FExpr, span: Span) -> Typed:
        a, b = self.typed(lhs), self.typed(rhs)
        if a.literal is not None and b.literal is not None:
            raise FormulaError(f"unknown name '{a.literal}'", lhs.span,
                               hint="known names: " + ", ".join(self.scope.names()))
        if a.literal is not None and b.literal is None:
            a, b, lhs, rhs = b, a, rhs, lhs
        if b.literal is not None:
            if a.kind != "enum" or not isinstance(a.domain, ir.EnumDomain):
                raise FormulaError(f"unknown name '{b.literal}'", rhs.span,
                                   hint="known names: " + ", ".join(self.scope.names()))
            if b.literal not in a.domain.symbols:
                raise FormulaError(f"'{b.literal}' is not a value of this variable", rhs.span,
                                   hint="its values: " + ", ".join(a.domain.symbols))
            if op not in ("=", "!="):
                raise FormulaError(f"enumerations compare only by = and !=, not '{op}'", span)
            assert a.expr is not None
            return Typed("bool", ir.Compare(op, a.expr, ir.Const(b.literal)))  # type: ignore[arg-type]
        if a.kind != b.kind:
            raise FormulaError(f"cannot compare {self._what(a)} with {self._what(b)}", span)
        if a.kind == "cell":
            if op not in ("=", "!="):
                raise FormulaError(f"cells compare only by = and !=, not '{op}'", span)
            assert a.cell is not None and b.cell is not None
            same = ir.And((ir.Compare("=", a.cell[0], b.cell[0]),
                           ir.Compare("=", a.cell[1], b.cell[1])))
            return Typed("bool", same if op == "=" else ir.Not(same))
        assert a.expr is not None and b.expr is not None
        if a.kind == "bool":
            if op == "=":
                return Typed("bool", ir.Iff(a.expr, b.expr))
            if op == "!=":
                return Typed("bool", ir.Xor(a.expr, b.expr))
            raise FormulaError(f"conditions compare only by = and !=, not '{op}'", span)
        if a.kind == "enum" and op not in ("=", "!="):
            raise FormulaError(f"enumerations compare only by = and !=, not '{op}'", span)
        return Typed("bool", ir.Compare(op, a.expr, b.expr))  # type: ignore[arg-type]
