"""What every abstraction shares: a context collecting variables and labelled conjuncts (each
with the span of the mission construct it comes from), and the placement of user formulas.

A formula line goes to the section its role and temporal words name (thesis eq. 2.7):

    assume init φ → θe      assume always φ → ρe      assume always eventually φ → Je
    guarantee init φ → θs   guarantee always φ → ρs   guarantee always eventually φ → Gs
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from stride.compiler import ir
from stride.compiler.abstractions.formulas import FormulaError, Scope, Translator
from stride.dsl.diagnostics import DiagnosticBag, Span, warn
from stride.dsl.syntax import Formula

TEMPORAL_FORMS = {
    (): None,
    ("init",): "init",
    ("always",): "safety",
    ("always", "eventually"): "liveness",
}


@dataclass
class LoweringContext:
    bag: DiagnosticBag = field(default_factory=DiagnosticBag)
    variables: list[ir.Variable] = field(default_factory=list)
    sections: dict[ir.Section, list[ir.Conjunct]] = field(
        default_factory=lambda: {s: [] for s in ir.Section})

    def var(self, name: str, domain: ir.Domain, owner: ir.Owner, span: Span | None) -> None:
        self.variables.append(ir.Variable(name, domain, owner, span))

    def add(self, section: ir.Section, f: ir.Expr, span: Span | None, label: str) -> None:
        self.sections[section].append(ir.Conjunct(f, span, label))

    def env_init(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.ENV_INIT, f, span, label)

    def env_safety(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.ENV_SAFETY, f, span, label)

    def env_liveness(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.ENV_LIVENESS, f, span, label)

    def sys_init(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.SYS_INIT, f, span, label)

    def sys_safety(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.SYS_SAFETY, f, span, label)

    def sys_liveness(self, f: ir.Expr, span: Span | None, label: str) -> None:
        self.add(ir.Section.SYS_LIVENESS, f, span, label)

    def game(self, name: str, source: str | None) -> ir.Game:
        s = self.sections
        S = ir.Section
        return ir.Game(name, tuple(self.variables),
                       env_init=tuple(s[S.ENV_INIT]), env_safety=tuple(s[S.ENV_SAFETY]),
                       env_liveness=tuple(s[S.ENV_LIVENESS]), sys_init=tuple(s[S.SYS_INIT]),
                       sys_safety=tuple(s[S.SYS_SAFETY]),
                       sys_liveness=tuple(s[S.SYS_LIVENESS]), source=source)


def not_lowered_yet(ctx: LoweringContext, message: str, span: Span | None, hint: str) -> None:
    ctx.bag.error(message, span, hint=hint)


def section_of(f: Formula) -> ir.Section | None:
    form = TEMPORAL_FORMS.get(f.temporal)
    if form is None:
        return None
    env = f.role == "assume"
    return {
        ("init", True): ir.Section.ENV_INIT, ("safety", True): ir.Section.ENV_SAFETY,
        ("liveness", True): ir.Section.ENV_LIVENESS, ("init", False): ir.Section.SYS_INIT,
        ("safety", False): ir.Section.SYS_SAFETY, ("liveness", False): ir.Section.SYS_LIVENESS,
    }[(form, env)]


def formula_conjuncts(ctx: LoweringContext, scope: Scope, formulas: Iterable[Formula]) -> None:
    """Translate user formulas into conjuncts labelled by their role and temporal words."""
    translator = Translator(scope)
    env_names = {v.name for v in ctx.variables if v.owner == "env"}
    for f in formulas:
        section = section_of(f)
        if section is None:
            form = (f"'{f.role}' needs 'init', 'always' or 'always eventually'" if not f.temporal
                    else f"'{f.role} {' '.join(f.temporal)}' is not a GR(1) form")
            ctx.bag.error(form, f.temporal_span,
                          hint=f"write '{f.role} init φ', '{f.role} always φ' or "
                               f"'{f.role} always eventually φ'")
            continue
        try:
            expr = translator.formula(f.expr)
        except FormulaError as err:
            ctx.bag.add(err.diagnostic)
            continue
        primed = {n for n, p in ir.variables_of(expr) if p}
        if section in (ir.Section.ENV_INIT, ir.Section.SYS_INIT) and primed:
            ctx.bag.error("an init formula cannot mention next values", f.span,
                          hint="drop the primes (') or use 'always'")
            continue
        if section is ir.Section.ENV_SAFETY and primed - env_names:
            bad = ", ".join(sorted(primed - env_names))
            ctx.bag.error(f"an assumption cannot constrain the next value of the system's "
                          f"{bad}", f.span,
                          hint="in the Mealy step the environment moves first: it may read "
                               "current outputs, and only the next values of inputs")
            continue
        if section is ir.Section.ENV_SAFETY and not primed:
            warn("this assumption mentions no next value, so it constrains only the state "
                 "the environment moves from: where it is false the environment has no legal "
                 "move and the system wins by getting there", f.span,
                 hint="prime the inputs it is about (e.g. o.cell') to restrict the "
                      "environment's moves")
        text = f"{f.role} {' '.join(f.temporal)}".strip()
        ctx.add(section, expr, f.span, f"{text} (line {f.span.line})")
