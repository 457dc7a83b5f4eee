"""The escape hatch: a ``game`` block is any GR(1) game, its formulas placed by role and
temporal words (:mod:`stride.compiler.abstractions.common`)."""

from __future__ import annotations

from stride.compiler import ir
from stride.compiler.abstractions.common import LoweringContext, formula_conjuncts
from stride.compiler.abstractions.formulas import Scope, VarSym
from stride.dsl.ast import DomainNode, GameDecl


def domain(d: DomainNode) -> ir.Domain:
    if d.kind == "bool":
        return ir.BoolDomain()
    if d.kind == "enum":
        return ir.EnumDomain(d.symbols)
    return ir.IntDomain(d.lo, d.hi)


def lower_game(decl: GameDecl, ctx: LoweringContext, source: str | None) -> ir.Game:
    scope = Scope()
    for v in decl.variables:
        ctx.var(v.name.text, domain(v.domain), v.owner, v.span)
        scope.symbols[v.name.text] = VarSym(v.name.text, domain(v.domain))
    formula_conjuncts(ctx, scope, decl.formulas)
    ctx.bag.raise_if_errors()
    return ctx.game(decl.name.text, source)
