"""Lowering Game IR formulas to what SLUGS can say: Boolean connectives over boolean variables
and linear comparisons ``Σ cᵢ·xᵢ + k ⋈ 0`` of integer variables.

Both exporters start here.  Enumerations become their symbol's index (0..n−1); boolean
comparisons become ``<->``/``^``; an ``Ite`` formula becomes ``(c ∧ a) ∨ (¬c ∧ b)``; and an
``Ite`` *term* inside a comparison is lifted by case split,

    t[ite(c, a, b)] ⋈ u  ≡  (c ∧ t[a] ⋈ u) ∨ (¬c ∧ t[b] ⋈ u),

after which every comparison is linear and is brought to the normal form
``lhs − rhs = Σ cᵢ·xᵢ + k ⋈ 0`` (exact integers, values not offsets).  Lowering is memoised by
node identity, so a shared IR sub-formula lowers to one shared node.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    Const,
    Domain,
    EnumDomain,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Ite,
    Not,
    Or,
    Sub,
    Var,
    Xor,
)
from stride.dsl.diagnostics import Diagnostic, StrideError


@dataclass(frozen=True, eq=False)
class BConst:
    value: bool


@dataclass(frozen=True, eq=False)
class BVar:
    """A boolean variable (current or next value)."""

    name: str
    primed: bool


@dataclass(frozen=True, eq=False)
class BNot:
    arg: BExpr


@dataclass(frozen=True, eq=False)
class BAnd:
    args: tuple[BExpr, ...]


@dataclass(frozen=True, eq=False)
class BOr:
    args: tuple[BExpr, ...]


@dataclass(frozen=True, eq=False)
class BBinary:
    """``lhs op rhs`` for op one of ``->``, ``<->``, ``^``."""

    op: str
    lhs: BExpr
    rhs: BExpr


@dataclass(frozen=True, eq=False)
class BCompare:
    """``Σ coef·value(name, primed) + const  op  0`` over integer/enumeration variables."""

    op: str
    terms: tuple[tuple[str, bool, int], ...]
    const: int


@dataclass(frozen=True, eq=False)
class BBit:
    """Bit ``k`` of the offset word ``value − lo`` of an integer variable (SLUGS' own bit)."""

    name: str
    primed: bool
    k: int
    lo: int
    hi: int

    def runs(self) -> list[tuple[int, int]]:
        """The value intervals on which the bit is set."""
        return bit_runs(self.lo, self.hi, self.k)


def bit_runs(lo: int, hi: int, k: int) -> list[tuple[int, int]]:
    """The maximal value intervals [a, b] ⊆ lo..hi whose offset ``v − lo`` has bit ``k`` set."""
    runs = []
    start = 1 << k
    while start <= hi - lo:
        runs.append((lo + start, lo + min(start + (1 << k) - 1, hi - lo)))
        start += 1 << (k + 1)
    return runs


BExpr = BConst | BVar | BNot | BAnd | BOr | BBinary | BCompare | BBit
Linear = tuple[dict[tuple[str, bool], int], int]
Case = tuple[tuple[tuple[BExpr, bool], ...], Linear]
B_TRUE, B_FALSE = BConst(True), BConst(False)


def _holds(op: str, value: int) -> bool:
    """``value op 0``."""
    return {"=": value == 0, "!=": value != 0, "<": value < 0, "<=": value <= 0,
            ">": value > 0, ">=": value >= 0}[op]


def children(e: BExpr) -> tuple[BExpr, ...]:
    if isinstance(e, BNot):
        return (e.arg,)
    if isinstance(e, BAnd | BOr):
        return e.args
    if isinstance(e, BBinary):
        return (e.lhs, e.rhs)
    return ()


def postorder(e: BExpr) -> Iterator[BExpr]:
    """Every node of ``e`` once (by identity), children first; iterative (DAGs can be deep)."""
    done: set[int] = set()
    stack: list[tuple[BExpr, bool]] = [(e, False)]
    while stack:
        node, expanded = stack.pop()
        if id(node) in done:
            continue
        if expanded:
            done.add(id(node))
            yield node
            continue
        stack.append((node, True))
        stack.extend((c, False) for c in reversed(children(node)) if id(c) not in done)


class Lowering:
    """Lowers the formulas of one game (memo shared across its conjuncts)."""

    def __init__(self, game: Game) -> None:
        self.game = game
        self._memo: dict[int, BExpr] = {}
        self._cases: dict[int, list[Case]] = {}
        self._keep: list[Expr] = []  # keeps memoised nodes alive so ids stay unique

    def domain(self, name: str) -> Domain:
        if not self.game.has_var(name):
            raise StrideError(Diagnostic.error(f"formula mentions undeclared variable '{name}'"))
        return self.game.var(name).domain

    def kind(self, e: Expr) -> str:
        """'bool', 'int' or 'enum': the type of the value of ``e``."""
        while isinstance(e, Ite):
            e = e.then
        if isinstance(e, Const):
            v = e.value
            return "bool" if isinstance(v, bool) else "int" if isinstance(v, int) else "enum"
        if isinstance(e, Var):
            d = self.domain(e.name)
            return "bool" if isinstance(d, BoolDomain) else "int" if isinstance(d, IntDomain) \
                else "enum"
        if isinstance(e, Add | Sub):
            return "int"
        return "bool"

    def formula(self, e: Expr) -> BExpr:
        """The lowered form of formula ``e``."""
        hit = self._memo.get(id(e))
        if hit is not None:
            return hit
        out = self._formula(e)
        self._memo[id(e)] = out
        self._keep.append(e)
        return out

    def _formula(self, e: Expr) -> BExpr:
        if isinstance(e, Const):
            if not isinstance(e.value, bool):
                raise _ill_typed(f"constant {e.value!r} used as a formula")
            return B_TRUE if e.value else B_FALSE
        if isinstance(e, Var):
            if not isinstance(self.domain(e.name), BoolDomain):
                raise _ill_typed(f"non-boolean variable '{e.name}' used as a formula")
            return BVar(e.name, e.primed)
        if isinstance(e, Not):
            return BNot(self.formula(e.arg))
        if isinstance(e, And):
            return BAnd(tuple(self.formula(a) for a in e.args)) if e.args else B_TRUE
        if isinstance(e, Or):
            bit = self._as_bit(e)
            if bit is not None:
                return bit
            return BOr(tuple(self.formula(a) for a in e.args)) if e.args else B_FALSE
        if isinstance(e, Implies):
            return BBinary("->", self.formula(e.lhs), self.formula(e.rhs))
        if isinstance(e, Iff):
            return BBinary("<->", self.formula(e.lhs), self.formula(e.rhs))
        if isinstance(e, Xor):
            return BBinary("^", self.formula(e.lhs), self.formula(e.rhs))
        if isinstance(e, Ite):
            c = self.formula(e.cond)
            return BOr((BAnd((c, self.formula(e.then))), BAnd((BNot(c), self.formula(e.orelse)))))
        if isinstance(e, Compare):
            return self._compare(e)
        raise _ill_typed(f"term {type(e).__name__} used as a formula")

    def _as_bit(self, e: Or) -> BBit | None:
        """``e`` as "bit k of x" if it is exactly the disjunction of x's intervals with that
        bit set (the form the slugsin importer gives SLUGS' bits), else None."""
        runs: list[tuple[int, int]] = []
        var: Var | None = None
        for a in e.args:
            bounds = [a] if isinstance(a, Compare) else list(a.args) if isinstance(a, And) else []
            if not bounds or len(bounds) > 2:
                return None
            lo_b, hi_b = -(1 << 62), 1 << 62
            for b in bounds:
                if not (isinstance(b, Compare) and isinstance(b.lhs, Var)
                        and isinstance(b.rhs, Const) and type(b.rhs.value) is int):
                    return None
                if var is None:
                    var = b.lhs
                elif (b.lhs.name, b.lhs.primed) != (var.name, var.primed):
                    return None
                c = b.rhs.value
                if b.op == "=":
                    lo_b, hi_b = max(lo_b, c), min(hi_b, c)
                elif b.op == "<=":
                    hi_b = min(hi_b, c)
                elif b.op == ">=":
                    lo_b = max(lo_b, c)
                else:
                    return None
            runs.append((lo_b, hi_b))
        if var is None or not self.game.has_var(var.name):
            return None
        d = self.domain(var.name)
        if not isinstance(d, IntDomain):
            return None
        runs = [(max(a, d.lo), min(b, d.hi)) for a, b in runs]
        for k in range((d.hi - d.lo).bit_length()):
            if runs == bit_runs(d.lo, d.hi, k):
                return BBit(var.name, var.primed, k, d.lo, d.hi)
        return None

    def _compare(self, e: Compare) -> BExpr:
        kind = self.kind(e.lhs)
        if kind != self.kind(e.rhs):
            raise _ill_typed(f"comparison of {kind} with {self.kind(e.rhs)}")
        if kind == "bool":
            if e.op not in ("=", "!="):
                raise _ill_typed(f"'{e.op}' between formulas")
            return BBinary("<->" if e.op == "=" else "^", self.formula(e.lhs),
                           self.formula(e.rhs))
        if kind == "enum":
            if e.op not in ("=", "!="):
                raise _ill_typed(f"'{e.op}' between enumeration values")
            return self._enum_compare(e)
        alternatives: list[BExpr] = []
        for guards_l, (lin_l, k_l) in self.cases(e.lhs):
            for guards_r, (lin_r, k_r) in self.cases(e.rhs):
                atom = self._linear(e.op, lin_l, k_l, lin_r, k_r)
                alternatives.append(_guarded(guards_l + guards_r, atom))
        return alternatives[0] if len(alternatives) == 1 else BOr(tuple(alternatives))

    def _enum_compare(self, e: Compare) -> BExpr:
        """``a = b`` on enumerations compares symbols; a variable's value is its symbol's index."""
        alternatives: list[BExpr] = []
        for guards_l, a in self.enum_cases(e.lhs):
            for guards_r, b in self.enum_cases(e.rhs):
                if isinstance(a, str) and isinstance(b, str):
                    atom: BExpr = B_TRUE if (a == b) == (e.op == "=") else B_FALSE
                elif isinstance(a, str) or isinstance(b, str):
                    var, sym = (b, a) if isinstance(a, str) else (a, b)
                    assert isinstance(var, tuple) and isinstance(sym, str)
                    d = self.domain(var[0])
                    assert isinstance(d, EnumDomain)
                    if sym in d.symbols:
                        atom = BCompare(e.op, ((var[0], var[1], 1),), -d.symbols.index(sym))
                    else:
                        atom = B_FALSE if e.op == "=" else B_TRUE
                else:
                    atom = self._enum_pair(e.op, a, b)
                alternatives.append(_guarded(guards_l + guards_r, atom))
        return alternatives[0] if len(alternatives) == 1 else BOr(tuple(alternatives))

    def enum_cases(self, t: Expr) -> list[tuple[tuple[tuple[BExpr, bool], ...],
                                                str | tuple[str, bool]]]:
        """An enumeration term as guarded alternatives: a literal or a variable."""
        if isinstance(t, Const) and isinstance(t.value, str):
            return [((), t.value)]
        if isinstance(t, Var):
            return [((), (t.name, t.primed))]
        if isinstance(t, Ite):
            c = self.formula(t.cond)
            return ([(((c, True), *g), x) for g, x in self.enum_cases(t.then)]
                    + [(((c, False), *g), x) for g, x in self.enum_cases(t.orelse)])
        raise _ill_typed(f"{type(t).__name__} used as an enumeration value")

    def _linear(self, op: str, lin_l: dict[tuple[str, bool], int], k_l: int,
                lin_r: dict[tuple[str, bool], int], k_r: int) -> BExpr:
        coeffs: dict[tuple[str, bool], int] = dict(lin_l)
        for key, c in lin_r.items():
            coeffs[key] = coeffs.get(key, 0) - c
        terms = tuple((n, p, c) for (n, p), c in coeffs.items() if c != 0)
        const = k_l - k_r
        if not terms:
            return B_TRUE if _holds(op, const) else B_FALSE
        if len(terms) == 1 and abs(terms[0][2]) == 1:
            # x ⋈ c with c outside x's range is constant (SLUGS' parser would reject x = c)
            d = self.domain(terms[0][0])
            lo, hi = (d.lo, d.hi) if isinstance(d, IntDomain) else (0, d.size() - 1)
            c = -const * terms[0][2]
            sign = terms[0][2]
            values = [sign * v + const for v in (lo, hi)]
            if c < lo or c > hi:
                if all(_holds(op, v) for v in values):
                    return B_TRUE
                if not any(_holds(op, v) for v in values):
                    return B_FALSE
        return BCompare(op, terms, const)

    def _enum_pair(self, op: str, a: tuple[str, bool], b: tuple[str, bool]) -> BExpr:
        """``a = b`` for enumeration variables: equal symbols (their indices may differ)."""
        da, db = self.domain(a[0]), self.domain(b[0])
        assert isinstance(da, EnumDomain) and isinstance(db, EnumDomain)
        if da.symbols == db.symbols:
            return BCompare(op, ((a[0], a[1], 1), (b[0], b[1], -1)), 0)
        pairs: list[BExpr] = [
            BAnd((BCompare("=", ((a[0], a[1], 1),), -i), BCompare("=", ((b[0], b[1], 1),), -j)))
            for i, s in enumerate(da.symbols) for j, t in enumerate(db.symbols) if s == t]
        same: BExpr = BOr(tuple(pairs)) if pairs else B_FALSE
        return same if op == "=" else BNot(same)

    def cases(self, t: Expr) -> list[Case]:
        """The term ``t`` as guarded linear forms: ``t = Σ lin + k`` where the guards hold."""
        hit = self._cases.get(id(t))
        if hit is not None:
            return hit
        out: list[Case]
        if isinstance(t, Const):
            v = t.value
            if isinstance(v, bool):
                raise _ill_typed("a boolean constant used as a number")
            if not isinstance(v, int):
                raise _ill_typed(f"enumeration literal '{v}' used as a number")
            out = [((), ({}, v))]
        elif isinstance(t, Var):
            out = [((), ({(t.name, t.primed): 1}, 0))]
        elif isinstance(t, Add | Sub):
            sign = 1 if isinstance(t, Add) else -1
            out = []
            for ga, (la, ka) in self.cases(t.lhs):
                for gb, (lb, kb) in self.cases(t.rhs):
                    lin = dict(la)
                    for key, c in lb.items():
                        lin[key] = lin.get(key, 0) + sign * c
                    out.append((ga + gb, (lin, ka + sign * kb)))
        elif isinstance(t, Ite):
            cond = self.formula(t.cond)
            out = [(((cond, True), *g), lin) for g, lin in self.cases(t.then)]
            out += [(((cond, False), *g), lin) for g, lin in self.cases(t.orelse)]
        else:
            raise _ill_typed(f"formula {type(t).__name__} used as a number")
        self._cases[id(t)] = out
        self._keep.append(t)
        return out


def _guarded(guards: tuple[tuple[BExpr, bool], ...], atom: BExpr) -> BExpr:
    if not guards:
        return atom
    return BAnd((*(g if positive else BNot(g) for g, positive in guards), atom))


def _ill_typed(message: str) -> StrideError:
    return StrideError(Diagnostic.error(f"ill-typed game formula: {message}"))
