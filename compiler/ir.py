"""The Game IR: a finite-domain GR(1) game, the contract between front ends and the solver.

A game is a pair of variable sets — environment inputs and system outputs, each with a finite
domain — and six sections of conjuncts (thesis eq. 2.7):

    (θe ∧ □ρe ∧ ⋀i □◇Ji) → (θs ∧ □ρs ∧ ⋀j □◇Gj)

Semantics (the contract; docs/architecture.md):

* Step order is Mealy: each step the environment picks its next values, then the system picks
  its next values knowing them.  ``env_safety`` (ρe) may read current values of all variables and
  next values of environment variables only; ``sys_safety`` (ρs) may read all current and next
  values.  Initial conditions read current values only.  Liveness formulas may mention next-step
  values (as in SLUGS): a liveness conjunct then holds of a *transition*.
* Arithmetic is exact integer arithmetic (no wrap-around); comparisons compare the exact values.
  Enumerations support only ``=`` and ``!=`` against their own literals or variables.
* A variable always holds a value of its domain; an environment that has no legal move loses.
* Initial states, default (``InitSemantics.FORALL_EXISTS``, SLUGS' default):
  ∀e. (∃s. θe) → ∃s. (θe ∧ θs ∧ W);
  ``InitSemantics.ROBOTICS`` (SLUGS ``--sysInitRoboticsSemantics``): ∀e ∀s. (θe ∧ θs) → W.

Expressions are immutable trees (DAGs are allowed: nodes compare and hash by identity, so shared
sub-formulas are cheap; compare meanings through BDDs, not with ``==``).  Every conjunct keeps its
provenance: a source span and a short human label.
"""

from __future__ import annotations

import enum
from collections.abc import Iterable, Iterator
from dataclasses import dataclass, field, replace
from typing import Literal, TypeAlias

from stride.dsl.diagnostics import Span

# --------------------------------------------------------------------------------------------
# Domains and variables


@dataclass(frozen=True)
class BoolDomain:
    def size(self) -> int:
        return 2

    def values(self) -> tuple[bool, ...]:
        return (False, True)

    def __str__(self) -> str:
        return "bool"


@dataclass(frozen=True)
class IntDomain:
    lo: int
    hi: int

    def size(self) -> int:
        return self.hi - self.lo + 1

    def values(self) -> tuple[int, ...]:
        return tuple(range(self.lo, self.hi + 1))

    def __str__(self) -> str:
        return f"{self.lo}..{self.hi}"


@dataclass(frozen=True)
class EnumDomain:
    symbols: tuple[str, ...]

    def size(self) -> int:
        return len(self.symbols)

    def values(self) -> tuple[str, ...]:
        return self.symbols

    def __str__(self) -> str:
        return "{" + ", ".join(self.symbols) + "}"


Domain: TypeAlias = BoolDomain | IntDomain | EnumDomain
Value: TypeAlias = bool | int | str
Owner = Literal["env", "sys"]


@dataclass(frozen=True)
class Variable:
    name: str
    domain: Domain
    owner: Owner
    span: Span | None = None


# --------------------------------------------------------------------------------------------
# Expressions


@dataclass(frozen=True, eq=False)
class Const:
    """A constant: ``bool`` for formulas, ``int`` for terms, ``str`` for an enumeration literal."""

    value: Value


@dataclass(frozen=True, eq=False)
class Var:
    name: str
    primed: bool = False


@dataclass(frozen=True, eq=False)
class Not:
    arg: Expr


@dataclass(frozen=True, eq=False)
class And:
    args: tuple[Expr, ...]


@dataclass(frozen=True, eq=False)
class Or:
    args: tuple[Expr, ...]


@dataclass(frozen=True, eq=False)
class Implies:
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True, eq=False)
class Iff:
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True, eq=False)
class Xor:
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True, eq=False)
class Ite:
    """``if cond then a else b``; a formula when both branches are formulas, else a term."""

    cond: Expr
    then: Expr
    orelse: Expr


CompareOp = Literal["=", "!=", "<", "<=", ">", ">="]
COMPARE_OPS: tuple[str, ...] = ("=", "!=", "<", "<=", ">", ">=")


@dataclass(frozen=True, eq=False)
class Compare:
    op: CompareOp
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True, eq=False)
class Add:
    lhs: Expr
    rhs: Expr


@dataclass(frozen=True, eq=False)
class Sub:
    lhs: Expr
    rhs: Expr


Expr: TypeAlias = Const | Var | Not | And | Or | Implies | Iff | Xor | Ite | Compare | Add | Sub

TRUE = Const(True)
FALSE = Const(False)


def conj(args: Iterable[Expr]) -> Expr:
    items = tuple(args)
    if not items:
        return TRUE
    return items[0] if len(items) == 1 else And(items)


def disj(args: Iterable[Expr]) -> Expr:
    items = tuple(args)
    if not items:
        return FALSE
    return items[0] if len(items) == 1 else Or(items)


def eq(name: str, value: Value, primed: bool = False) -> Expr:
    """``name = value`` (``name`` itself for ``True``, ``!name`` for ``False`` on booleans)."""
    return Compare("=", Var(name, primed), Const(value))


def children(e: Expr) -> tuple[Expr, ...]:
    match e:
        case Const() | Var():
            return ()
        case Not(a):
            return (a,)
        case And(args) | Or(args):
            return args
        case Implies(a, b) | Iff(a, b) | Xor(a, b) | Compare(_, a, b) | Add(a, b) | Sub(a, b):
            return (a, b)
        case Ite(c, a, b):
            return (c, a, b)
    raise TypeError(f"not an expression: {e!r}")


def walk(e: Expr) -> Iterator[Expr]:
    """Every node of ``e`` once (shared sub-expressions are visited once)."""
    seen: set[int] = set()
    stack = [e]
    while stack:
        node = stack.pop()
        if id(node) in seen:
            continue
        seen.add(id(node))
        yield node
        stack.extend(children(node))


def variables_of(e: Expr) -> set[tuple[str, bool]]:
    """The (name, primed) pairs that ``e`` mentions."""
    return {(n.name, n.primed) for n in walk(e) if isinstance(n, Var)}


# --------------------------------------------------------------------------------------------
# Conjuncts and games


class Section(enum.Enum):
    ENV_INIT = "env_init"
    ENV_SAFETY = "env_safety"
    ENV_LIVENESS = "env_liveness"
    SYS_INIT = "sys_init"
    SYS_SAFETY = "sys_safety"
    SYS_LIVENESS = "sys_liveness"

    @property
    def is_assumption(self) -> bool:
        return self.value.startswith("env")

    @property
    def slugs_name(self) -> str:
        return {
            "env_init": "ENV_INIT",
            "env_safety": "ENV_TRANS",
            "env_liveness": "ENV_LIVENESS",
            "sys_init": "SYS_INIT",
            "sys_safety": "SYS_TRANS",
            "sys_liveness": "SYS_LIVENESS",
        }[self.value]


@dataclass(frozen=True)
class Conjunct:
    """One conjunct of a section, with where it came from (span) and a short human label."""

    formula: Expr
    span: Span | None = None
    label: str = ""


class InitSemantics(enum.Enum):
    FORALL_EXISTS = "forall-exists"
    ROBOTICS = "robotics"


@dataclass(frozen=True)
class Game:
    name: str
    variables: tuple[Variable, ...]
    env_init: tuple[Conjunct, ...] = ()
    env_safety: tuple[Conjunct, ...] = ()
    env_liveness: tuple[Conjunct, ...] = ()
    sys_init: tuple[Conjunct, ...] = ()
    sys_safety: tuple[Conjunct, ...] = ()
    sys_liveness: tuple[Conjunct, ...] = ()
    source: str | None = None
    _index: dict[str, Variable] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        self._index.clear()
        self._index.update({v.name: v for v in self.variables})

    @property
    def env_vars(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.owner == "env")

    @property
    def sys_vars(self) -> tuple[Variable, ...]:
        return tuple(v for v in self.variables if v.owner == "sys")

    def var(self, name: str) -> Variable:
        return self._index[name]

    def has_var(self, name: str) -> bool:
        return name in self._index

    def section(self, section: Section) -> tuple[Conjunct, ...]:
        result: tuple[Conjunct, ...] = getattr(self, section.value)
        return result

    def with_section(self, section: Section, conjuncts: Iterable[Conjunct]) -> Game:
        changes: dict[str, object] = {section.value: tuple(conjuncts), "_index": {}}
        return replace(self, **changes)  # type: ignore[arg-type]

    def conjuncts(self) -> Iterator[tuple[Section, int, Conjunct]]:
        for section in Section:
            for i, c in enumerate(self.section(section)):
                yield section, i, c
