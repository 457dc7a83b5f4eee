"""The encoder: a Game IR game becomes a symbolic game over BDDs.

Each variable gets ⌈log2 |domain|⌉ bits (one for a boolean) in offset binary — the value is
``lo + Σ 2^k·b_k`` for integers, the symbol index for enumerations — and every bit has a current
and a next copy.  Non-power-of-two domains get range constraints: on the current bits in the
initial conditions, on the next bits in the transition relation of the variable's owner (an
environment that leaves its domain breaks its assumptions, a system that does breaks its
guarantees — as SLUGS' compiler does).

The static variable order (current and next copies of each bit adjacent) comes from
:mod:`stride.compiler.order` (:data:`ORDERINGS`, :func:`~stride.compiler.order.variable_order`).

Transition relations are built conjunct by conjunct and clustered (:mod:`stride.compiler.cluster`)
for early quantification in the controllable predecessor.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field

from stride.compiler import bitvec as bv
from stride.compiler.bdd.protocol import Function, Manager, Renaming, VarSet
from stride.compiler.cluster import Clusters, make_clusters
from stride.compiler.ir import (
    Add,
    And,
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    EnumDomain,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Ite,
    Not,
    Or,
    Section,
    Sub,
    Value,
    Var,
    Variable,
    Xor,
)
from stride.compiler.order import _VarMasks, bits_for, variable_order
from stride.dsl.diagnostics import Diagnostic, Span, StrideError


@dataclass(frozen=True)
class VarBits:
    """The BDD variables of one game variable: ``cur[k]``/``nxt[k]`` hold bit k (LSB first)."""

    variable: Variable
    cur: tuple[int, ...]
    nxt: tuple[int, ...]

    @property
    def width(self) -> int:
        return len(self.cur)


def value_code(domain: BoolDomain | IntDomain | EnumDomain, value: Value) -> int:
    """The offset-binary code of ``value`` in ``domain``."""
    if isinstance(domain, BoolDomain):
        return int(bool(value))
    if isinstance(domain, IntDomain):
        assert isinstance(value, int)
        return value - domain.lo
    assert isinstance(value, str)
    return domain.symbols.index(value)


def code_value(domain: BoolDomain | IntDomain | EnumDomain, code: int) -> Value:
    if isinstance(domain, BoolDomain):
        return bool(code)
    if isinstance(domain, IntDomain):
        return domain.lo + code
    return domain.symbols[code]


@dataclass
class SymbolicGame:
    """A game over BDDs: every section encoded, transition relations clustered."""

    game: Game
    mgr: Manager
    bits: dict[str, VarBits]
    env_init: Function
    sys_init: Function
    env_trans: Clusters
    sys_trans: Clusters
    env_live: list[Function]
    sys_live: list[Function]
    env_live_labels: list[str]
    sys_live_labels: list[str]
    cur_vars: tuple[int, ...]
    next_vars: tuple[int, ...]
    env_next: VarSet
    sys_next: VarSet
    all_next: VarSet
    all_cur: VarSet
    to_next: Renaming
    to_cur: Renaming
    valid: Function
    """Current states whose every variable holds a value of its domain."""
    parts: dict[Section, list[tuple[Function, Conjunct]]] = field(default_factory=dict)
    """Every conjunct's BDD, by section (without the range constraints)."""
    ranges: dict[str, Function] = field(default_factory=dict)
    """Range constraints: ``env``/``sys`` next values, ``env0``/``sys0`` current values."""
    cluster_limit: int = 2000
    reach: Function | None = None
    """The reachable states, once :func:`stride.compiler.solve.reachable_states` computed them."""
    encode_seconds: float = 0.0
    stats: dict[str, int] = field(default_factory=dict)

    # -- helpers ---------------------------------------------------------------------------
    def prime(self, f: Function) -> Function:
        return self.mgr.rename(f, self.to_next)

    def unprime(self, f: Function) -> Function:
        return self.mgr.rename(f, self.to_cur)

    def state_vars(self, owner: str | None = None) -> list[int]:
        bits = self.bits.values()
        return [b for vb in bits if owner in (None, vb.variable.owner) for b in vb.cur]

    def bit_assignment(self, values: dict[str, Value], primed: bool = False) -> dict[int, bool]:
        out: dict[int, bool] = {}
        for name, value in values.items():
            vb = self.bits[name]
            code = value_code(vb.variable.domain, value)
            idx = vb.nxt if primed else vb.cur
            for k, b in enumerate(idx):
                out[b] = bool((code >> k) & 1)
        return out

    def decode(self, assignment: dict[int, bool], names: Iterable[str], primed: bool = False
               ) -> dict[str, Value]:
        out: dict[str, Value] = {}
        for name in names:
            vb = self.bits[name]
            idx = vb.nxt if primed else vb.cur
            code = sum(1 << k for k, b in enumerate(idx) if assignment.get(b, False))
            dom = vb.variable.domain
            out[name] = code_value(dom, min(code, dom.size() - 1))
        return out

    def restricted(self, keep: Mapping[Section, Sequence[int]]) -> SymbolicGame:
        """The same game with only the conjuncts ``keep`` lists (by index) in the sections it
        names; other sections stay whole.  Shares the manager and the encoding."""
        mgr = self.mgr
        parts = {
            sec: [self.parts[sec][i] for i in keep[sec]] if sec in keep else list(items)
            for sec, items in self.parts.items()
        }
        return _assemble(self.game, mgr, self.bits, parts, self.ranges, self.cluster_limit)



# ---------------------------------------------------------------------------------------------
# Expression encoding


class _EncodeError(Exception):
    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


class ExprEncoder:
    """Encodes IR expressions; memoised by node identity so shared sub-formulas are cheap."""

    def __init__(self, game: Game, mgr: Manager, bits: dict[str, VarBits]) -> None:
        self.game, self.mgr, self.bits = game, mgr, bits
        self._bool: dict[int, tuple[Expr, Function]] = {}
        self._term: dict[int, tuple[Expr, bv.BitVec]] = {}

    # the kind of an expression: "bool", "int" or an EnumDomain
    def kind(self, e: Expr) -> object:
        match e:
            case Const(value):
                if isinstance(value, bool):
                    return "bool"
                if isinstance(value, int):
                    return "int"
                return ("enum-literal", value)
            case Var(name):
                if name not in self.bits:
                    raise _EncodeError(f"unknown variable '{name}'")
                dom = self.bits[name].variable.domain
                if isinstance(dom, BoolDomain):
                    return "bool"
                if isinstance(dom, IntDomain):
                    return "int"
                return dom
            case Add() | Sub():
                return "int"
            case Ite(_, a, _):
                return self.kind(a)
            case _:
                return "bool"

    def var_bits(self, v: Var) -> list[Function]:
        vb = self.bits[v.name]
        return [self.mgr.var(b) for b in (vb.nxt if v.primed else vb.cur)]

    def formula(self, e: Expr) -> Function:
        hit = self._bool.get(id(e))
        if hit is not None:
            return hit[1]
        f = self._formula(e)
        self._bool[id(e)] = (e, f)
        return f

    def _formula(self, e: Expr) -> Function:
        m = self.mgr
        match e:
            case Const(value):
                if isinstance(value, bool):
                    return m.true if value else m.false
                raise _EncodeError(f"the constant {value!r} is used as a formula")
            case Var(name):
                if self.kind(e) != "bool":
                    raise _EncodeError(f"'{name}' is not boolean; compare it with a value")
                return self.var_bits(e)[0]
            case Not(a):
                return ~self.formula(a)
            case And(args):
                f = m.true
                for a in args:
                    f = f & self.formula(a)
                return f
            case Or(args):
                f = m.false
                for a in args:
                    f = f | self.formula(a)
                return f
            case Implies(a, b):
                return ~self.formula(a) | self.formula(b)
            case Iff(a, b):
                return ~(self.formula(a) ^ self.formula(b))
            case Xor(a, b):
                return self.formula(a) ^ self.formula(b)
            case Ite(c, a, b):
                return m.ite(self.formula(c), self.formula(a), self.formula(b))
            case Compare(op, a, b):
                return self._compare(op, a, b)
            case Add() | Sub():
                raise _EncodeError("an arithmetic term is used as a formula; compare it")
        raise _EncodeError(f"not a formula: {e!r}")

    def _compare(self, op: str, a: Expr, b: Expr) -> Function:
        ka, kb = self.kind(a), self.kind(b)
        m = self.mgr
        if ka == "bool" or kb == "bool":
            if ka != kb:
                raise _EncodeError("a boolean is compared with a non-boolean")
            if op not in ("=", "!="):
                raise _EncodeError(f"booleans cannot be ordered with '{op}'")
            f = ~(self.formula(a) ^ self.formula(b))
            return f if op == "=" else ~f
        if isinstance(ka, EnumDomain) or isinstance(kb, EnumDomain) or isinstance(ka, tuple):
            f = self._compare_enum(a, b, ka, kb)
            if op == "=":
                return f
            if op == "!=":
                return ~f
            raise _EncodeError(f"enumeration values cannot be ordered with '{op}'")
        # integers
        fast = self._compare_var_const(op, a, b)
        if fast is not None:
            return fast
        ta, tb = self.term(a), self.term(b)
        if op == "=":
            return bv.equal(m, ta, tb)
        if op == "!=":
            return ~bv.equal(m, ta, tb)
        if op == "<":
            return bv.less(m, ta, tb)
        if op == ">":
            return bv.less(m, tb, ta)
        if op == "<=":
            return ~bv.less(m, tb, ta)
        if op == ">=":
            return ~bv.less(m, ta, tb)
        raise _EncodeError(f"unknown comparison '{op}'")

    def _compare_var_const(self, op: str, a: Expr, b: Expr) -> Function | None:
        flip = {"<": ">", ">": "<", "<=": ">=", ">=": "<=", "=": "=", "!=": "!="}
        if isinstance(a, Const) and isinstance(b, Var):
            a, b, op = b, a, flip[op]
        if not (isinstance(a, Var) and isinstance(b, Const) and isinstance(b.value, int)):
            return None
        if isinstance(b.value, bool):
            return None
        dom = self.bits[a.name].variable.domain
        assert isinstance(dom, IntDomain)
        bits, c, m = self.var_bits(a), b.value - dom.lo, self.mgr
        eq = bv.unsigned_equals_const(m, bits, c) if 0 <= c < dom.size() else m.false
        if op == "=":
            return eq
        if op == "!=":
            return ~eq
        lt = bv.unsigned_less_const(m, bits, c)
        if op == "<":
            return lt
        if op == "<=":
            return lt | eq
        if op == ">":
            return ~(lt | eq)
        return ~lt

    def _compare_enum(self, a: Expr, b: Expr, ka: object, kb: object) -> Function:
        if isinstance(ka, tuple) and isinstance(kb, EnumDomain):
            a, b, ka, kb = b, a, kb, ka
        if not isinstance(ka, EnumDomain) or not isinstance(a, Var):
            raise _EncodeError("an enumeration is compared with something that is not one")
        bits = self.var_bits(a)
        if isinstance(kb, tuple):
            symbol = kb[1]
            if symbol not in ka.symbols:
                raise _EncodeError(
                    f"'{symbol}' is not a value of '{a.name}' (one of {', '.join(ka.symbols)})"
                )
            return bv.unsigned_equals_const(self.mgr, bits, ka.symbols.index(symbol))
        if kb != ka or not isinstance(b, Var):
            raise _EncodeError(f"'{a.name}' is compared with a value of another type")
        f = self.mgr.true
        for x, y in zip(bits, self.var_bits(b), strict=True):
            f = f & ~(x ^ y)
        return f

    def term(self, e: Expr) -> bv.BitVec:
        hit = self._term.get(id(e))
        if hit is not None:
            return hit[1]
        t = self._term_uncached(e)
        self._term[id(e)] = (e, t)
        return t

    def _term_uncached(self, e: Expr) -> bv.BitVec:
        m = self.mgr
        match e:
            case Const(value) if isinstance(value, int) and not isinstance(value, bool):
                return bv.constant(m, value)
            case Var(name):
                dom = self.bits[name].variable.domain if name in self.bits else None
                if not isinstance(dom, IntDomain):
                    raise _EncodeError(
                        f"'{name}' is not an integer; it cannot be used in arithmetic"
                    )
                return bv.unsigned(m, self.var_bits(e), dom.lo, dom.hi)
            case Add(a, b):
                return bv.add(m, self.term(a), self.term(b))
            case Sub(a, b):
                return bv.sub(m, self.term(a), self.term(b))
            case Ite(c, a, b):
                return bv.ite(m, self.formula(c), self.term(a), self.term(b))
        raise _EncodeError("expected an integer term here")


# ---------------------------------------------------------------------------------------------
# The game


def _check_primes(game: Game, section: Section, conjunct: Conjunct, masks: _VarMasks
                  ) -> str | None:
    for name in masks.names(masks.of(conjunct.formula), primed=True):
        owner = game.var(name).owner
        if section in (Section.ENV_INIT, Section.SYS_INIT):
            return f"an initial condition cannot mention the next value {name}'"
        if section is Section.ENV_SAFETY and owner == "sys":
            return (
                f"an environment assumption cannot read the system's next value "
                f"{name}' (the environment moves first)"
            )
    return None


def encode(
    game: Game,
    mgr: Manager,
    *,
    ordering: str = "interleave",
    cluster_limit: int = 100_000,
    levels: Sequence[str] | None = None,
    progress: Callable[[str], None] | None = None,
) -> SymbolicGame:
    """Encode ``game`` on ``mgr`` (a fresh manager).  User errors raise :class:`StrideError`
    with a diagnostic at the offending conjunct.

    ``levels`` fixes the BDD variable order explicitly, top first, by bit names ``x.k`` and
    ``x'.k`` (as :func:`sifted_levels` returns); otherwise ``ordering`` chooses it."""
    import time

    t0 = time.perf_counter()
    masks = _VarMasks(game)
    slots = variable_order(game, ordering, masks)
    cur: dict[str, dict[int, int]] = {v.name: {} for v in game.variables}
    nxt: dict[str, dict[int, int]] = {v.name: {} for v in game.variables}
    if levels is None:
        levels = []
        if ordering == "blocks":  # per variable: its current bits, then its next bits
            for v in game.variables:
                ks = [k for n, k in slots if n == v.name]
                levels += [f"{v.name}.{k}" for k in ks] + [f"{v.name}'.{k}" for k in ks]
        else:
            for name, k in slots:
                levels += [f"{name}.{k}", f"{name}'.{k}"]
    wanted = {f"{name}.{k}" for name, k in slots} | {f"{name}'.{k}" for name, k in slots}
    if set(levels) != wanted or len(levels) != len(wanted):
        raise ValueError("the level order must name every bit of the game exactly once")
    for label in levels:
        base, bit = label.rsplit(".", 1)
        primed = base.endswith("'") and base[:-1] in nxt
        (nxt if primed else cur)[base[:-1] if primed else base][int(bit)] = mgr.add_var(label)
    bits = {
        v.name: VarBits(
            v,
            tuple(cur[v.name][k] for k in range(bits_for(v.domain))),
            tuple(nxt[v.name][k] for k in range(bits_for(v.domain))),
        )
        for v in game.variables
    }
    enc = ExprEncoder(game, mgr, bits)
    errors: list[Diagnostic] = []

    def encode_section(section: Section) -> list[tuple[Function, Conjunct]]:
        out = []
        for conjunct in game.section(section):
            problem = _check_primes(game, section, conjunct, masks)
            try:
                if problem:
                    raise _EncodeError(problem)
                out.append((enc.formula(conjunct.formula), conjunct))
            except _EncodeError as err:
                errors.append(_diagnostic(err.message, conjunct))
        return out

    sections = {s: encode_section(s) for s in Section}
    if errors:
        raise StrideError(errors)

    def domain_constraint(owner: str, primed: bool) -> Function:
        f = mgr.true
        for part in _range_parts(mgr, bits, owner, primed):
            f = f & part
        return f

    ranges = {
        "env": domain_constraint("env", True),
        "sys": domain_constraint("sys", True),
        "env0": domain_constraint("env", False),
        "sys0": domain_constraint("sys", False),
    }
    sym = _assemble(game, mgr, bits, sections, ranges, cluster_limit)
    sym.encode_seconds = time.perf_counter() - t0
    sym.stats = {
        "bdd_vars": mgr.num_vars,
        "env_trans_nodes": sym.env_trans.node_count(),
        "sys_trans_nodes": sym.sys_trans.node_count(),
        "env_clusters": len(sym.env_trans.parts),
        "sys_clusters": len(sym.sys_trans.parts),
    }
    if progress:
        progress(
            f"encoded {len(game.variables)} variables on {mgr.num_vars} BDD variables; "
            f"ρe {sym.stats['env_trans_nodes']} nodes in {sym.stats['env_clusters']} clusters, "
            f"ρs {sym.stats['sys_trans_nodes']} nodes in {sym.stats['sys_clusters']} clusters"
        )
    return sym


def _assemble(
    game: Game,
    mgr: Manager,
    bits: dict[str, VarBits],
    parts: dict[Section, list[tuple[Function, Conjunct]]],
    ranges: dict[str, Function],
    cluster_limit: int,
) -> SymbolicGame:
    def conj(items: Sequence[tuple[Function, Conjunct]]) -> Function:
        f = mgr.true
        for g, _ in items:
            f = f & g
        return f

    env_next = [b for vb in bits.values() if vb.variable.owner == "env" for b in vb.nxt]
    sys_next = [b for vb in bits.values() if vb.variable.owner == "sys" for b in vb.nxt]
    # one range constraint per variable, not one per player: a single conjunct over every
    # next-state variable would be the last cluster mentioning each of them and keep early
    # quantification from quantifying any of them before it (measured: the two-obstacle
    # navigation game's cpre built 10^6-node intermediates that way)
    env_parts = [g for g, _ in parts[Section.ENV_SAFETY]] + _range_parts(mgr, bits, "env")
    sys_parts = [g for g, _ in parts[Section.SYS_SAFETY]] + _range_parts(mgr, bits, "sys")
    env_live = parts[Section.ENV_LIVENESS]
    sys_live = parts[Section.SYS_LIVENESS]
    pairs = [(c, n) for vb in bits.values() for c, n in zip(vb.cur, vb.nxt, strict=True)]
    return SymbolicGame(
        game=game,
        mgr=mgr,
        bits=bits,
        env_init=conj(parts[Section.ENV_INIT]) & ranges["env0"],
        sys_init=conj(parts[Section.SYS_INIT]) & ranges["sys0"],
        env_trans=make_clusters(mgr, env_parts, env_next, cluster_limit),
        sys_trans=make_clusters(mgr, sys_parts, sys_next, cluster_limit),
        env_live=[g for g, _ in env_live] or [mgr.true],
        sys_live=[g for g, _ in sys_live] or [mgr.true],
        env_live_labels=[c.label for _, c in env_live] or ["true"],
        sys_live_labels=[c.label for _, c in sys_live] or ["true"],
        cur_vars=tuple(c for c, _ in pairs),
        next_vars=tuple(n for _, n in pairs),
        env_next=mgr.varset(env_next),
        sys_next=mgr.varset(sys_next),
        all_next=mgr.varset(env_next + sys_next),
        all_cur=mgr.varset([c for c, _ in pairs]),
        to_next=mgr.renaming(pairs),
        to_cur=mgr.renaming([(n, c) for c, n in pairs]),
        valid=ranges["env0"] & ranges["sys0"],
        parts=parts,
        ranges=ranges,
        cluster_limit=cluster_limit,
    )


def _range_parts(mgr: Manager, bits: dict[str, VarBits], owner: str,
                 primed: bool = True) -> list[Function]:
    """The range constraints on the (next, with ``primed``) values of ``owner``'s variables,
    one per variable whose domain is not a power of two (their conjunction is
    ``ranges[owner]``, or ``ranges[owner + "0"]`` on current values)."""
    out = []
    for vb in bits.values():
        dom = vb.variable.domain
        if vb.variable.owner == owner and dom.size() < (1 << vb.width):
            idx = vb.nxt if primed else vb.cur
            out.append(bv.unsigned_less_const(mgr, [mgr.var(b) for b in idx], dom.size()))
    return out


def _diagnostic(message: str, conjunct: Conjunct) -> Diagnostic:
    label = f" (in {conjunct.label})" if conjunct.label else ""
    span: Span | None = conjunct.span
    return Diagnostic.error(message + label, span)
