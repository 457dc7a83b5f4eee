"""Exporters from the Game IR to SLUGS' two input formats, for cross-checking games with SLUGS.

* :func:`to_structuredslugs` writes SLUGS' structured format: integers as ``x:lo...hi``,
  enumerations as the integers 0..n−1 of their symbols' indices (a comment lists them), formulas
  in SLUGS' infix syntax, one line per conjunct.  SLUGS cannot encode a negative constant, so an
  integer with a negative minimum is written shifted to start at 0 and every comparison is
  re-balanced with the shift (the header says so).  The text has no sharing, so a formula DAG
  whose tree form is huge is refused with a diagnostic; ``to_slugsin`` keeps the sharing.
* :func:`to_slugsin` writes the bit-level format SLUGS itself reads, bit-blasted by
  :mod:`stride.compiler.slugs.bitblast` with SLUGS' bit names and range constraints.

Variable names SLUGS cannot take (anything but ``[A-Za-z_][A-Za-z0-9_]*``, and its keywords) are
replaced deterministically: invalid characters become ``_``, a keyword gets a trailing ``_``, and
clashes get ``_2``, ``_3``, … in variable order; names that are already valid never change.
Output is a pure function of the game (no dates, no hashing of ids).
"""

from __future__ import annotations

import re

from stride.compiler.ir import BoolDomain, EnumDomain, Game, IntDomain, Section, Variable, walk
from stride.compiler.ir import Var as IrVar
from stride.compiler.slugs.bitblast import Circuit, bit_names, int_range, range_constraint
from stride.compiler.slugs.common import access_error
from stride.compiler.slugs.lower import (
    BAnd,
    BBinary,
    BBit,
    BCompare,
    BConst,
    BExpr,
    BNot,
    BOr,
    BVar,
    Lowering,
    children,
    postorder,
)
from stride.compiler.slugs.structured import KEYWORDS
from stride.dsl.diagnostics import Diagnostic, StrideError

MAX_TREE_NODES = 2_000_000
"""Largest tree (sharing expanded) one structuredslugs line may hold."""

_VALID = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_SECTION_ORDER = (Section.ENV_INIT, Section.SYS_INIT, Section.ENV_SAFETY, Section.SYS_SAFETY,
                  Section.ENV_LIVENESS, Section.SYS_LIVENESS)
_PREC = {"<->": 1, "->": 2, "^": 3}


def slugs_names(game: Game) -> dict[str, str]:
    """Each variable's SLUGS name (see the module docstring for the rule)."""
    out: dict[str, str] = {}
    taken: set[str] = set()
    for v in game.variables:
        if _VALID.fullmatch(v.name) and v.name not in KEYWORDS:
            out[v.name] = v.name
            taken.add(v.name)
    for v in game.variables:
        if v.name in out:
            continue
        base = re.sub(r"[^A-Za-z0-9_]", "_", v.name)
        if not base or base[0].isdigit():
            base = "v_" + base
        if base in KEYWORDS:
            base += "_"
        candidate, k = base, 2
        while candidate in taken:
            candidate, k = f"{base}_{k}", k + 1
        out[v.name] = candidate
        taken.add(candidate)
    return out


def _header(game: Game, names: dict[str, str], fmt: str) -> list[str]:
    lines = [f"# game '{game.name}' exported by stride ({fmt})"]
    for v in game.variables:
        shown = names[v.name]
        if shown != v.name:
            lines.append(f"# variable '{v.name}' is written as '{shown}'")
        if isinstance(v.domain, EnumDomain):
            table = ", ".join(f"{k} = {s}" for k, s in enumerate(v.domain.symbols))
            lines.append(f"# {shown} is an enumeration: {table}")
        elif fmt == "structuredslugs" and isinstance(v.domain, IntDomain) and v.domain.lo < 0:
            lines.append(f"# {shown} is written shifted by {-v.domain.lo}: it holds "
                         f"{v.name} + {-v.domain.lo} (range {v.domain})")
    return lines


def _expressible(game: Game) -> None:
    """Refuse what SLUGS' sections cannot say (outputs in ENV_INIT, next outputs in ENV_TRANS
    or ENV_LIVENESS), at the conjunct — rather than write a file SLUGS would reject."""
    problems: list[Diagnostic] = []
    for section in _SECTION_ORDER:
        for conjunct in game.section(section):
            seen: set[tuple[str, bool]] = set()
            for node in walk(conjunct.formula):
                if not isinstance(node, IrVar) or not game.has_var(node.name):
                    continue
                key = (node.name, node.primed)
                reason = access_error(section, game.var(node.name).owner, node.primed)
                if reason and key not in seen:
                    seen.add(key)
                    name = node.name + ("'" if node.primed else "")
                    label = f" ({conjunct.label})" if conjunct.label else ""
                    problems.append(Diagnostic.error(
                        f"SLUGS cannot express this conjunct{label}: {reason} ('{name}')",
                        conjunct.span,
                        hint="stride solves such games itself; SLUGS' formats cannot hold them",
                    ))
    if problems:
        raise StrideError(problems)


def _lowered(game: Game) -> tuple[Lowering, dict[Section, list[tuple[str, BExpr]]]]:
    _expressible(game)
    low = Lowering(game)
    sections = {s: [(c.label, low.formula(c.formula)) for c in game.section(s)]
                for s in _SECTION_ORDER}
    return low, sections


# --------------------------------------------------------------------------------------------
# structuredslugs


class _Printer:
    def __init__(self, game: Game, names: dict[str, str]) -> None:
        self.names = names
        self.shift: dict[str, int] = {}
        for v in game.variables:
            if isinstance(v.domain, IntDomain) and v.domain.lo < 0:
                self.shift[v.name] = v.domain.lo

    def declaration(self, v: Variable) -> str:
        name = self.names[v.name]
        if isinstance(v.domain, BoolDomain):
            return name
        lo, hi = int_range(v.domain)
        if lo < 0:
            lo, hi = 0, hi - lo
        return f"{name}:{lo}...{hi}"

    def compare(self, e: BCompare) -> str:
        """``Σ cᵢ·xᵢ + k op 0`` as ``positive terms op negative terms`` (SLUGS has no minus)."""
        k = e.const
        lhs: list[str] = []
        rhs: list[str] = []
        for name, primed, c in e.terms:
            k += c * self.shift.get(name, 0)
            ref = self.names[name] + ("'" if primed else "")
            (lhs if c > 0 else rhs).extend([ref] * abs(c))
        if k > 0:
            lhs.append(str(k))
        elif k < 0:
            rhs.append(str(-k))
        return f"{' + '.join(lhs) or '0'} {e.op} {' + '.join(rhs) or '0'}"

    def bit(self, e: BBit, context: int) -> str:
        """Bit k of x, which structuredslugs cannot name: the disjunction of its intervals."""
        x = self.names[e.name] + ("'" if e.primed else "")
        base = self.shift.get(e.name, 0)
        parts = []
        for a, b in e.runs():
            a, b = a - base, b - base
            parts.append(f"{x} = {a}" if a == b else f"({x} >= {a} & {x} <= {b})")
        if not parts:
            return "FALSE"
        text = " | ".join(parts)
        return f"({text})" if len(parts) > 1 and context > 4 else text

    def show(self, e: BExpr) -> str:
        parts: list[str] = []
        self._show(e, 0, parts)
        return "".join(parts)

    def _show(self, e: BExpr, context: int, out: list[str]) -> None:
        if isinstance(e, BConst):
            out.append("TRUE" if e.value else "FALSE")
            return
        if isinstance(e, BVar):
            out.append(self.names[e.name] + ("'" if e.primed else ""))
            return
        if isinstance(e, BCompare):
            text = self.compare(e)
            out.append(f"({text})" if context >= 7 else text)
            return
        if isinstance(e, BBit):
            out.append(self.bit(e, context))
            return
        if isinstance(e, BNot):
            out.append("!")
            self._show(e.arg, 7, out)
            return
        if isinstance(e, BAnd | BOr):
            if not e.args:
                out.append("TRUE" if isinstance(e, BAnd) else "FALSE")
                return
            prec, op = (5, " & ") if isinstance(e, BAnd) else (4, " | ")
            if len(e.args) == 1:
                self._show(e.args[0], context, out)
                return
            if context > prec:
                out.append("(")
            for i, a in enumerate(e.args):
                if i:
                    out.append(op)
                self._show(a, prec + 1 if not isinstance(a, type(e)) else prec, out)
            if context > prec:
                out.append(")")
            return
        assert isinstance(e, BBinary)
        prec = _PREC[e.op]
        if context > prec:
            out.append("(")
        self._show(e.lhs, prec, out)  # left-associative: the left operand may be at `prec`
        out.append(f" {e.op} ")
        self._show(e.rhs, prec + 1, out)
        if context > prec:
            out.append(")")


def _tree_size(e: BExpr) -> int:
    size: dict[int, int] = {}
    for node in postorder(e):
        size[id(node)] = 1 + sum(size[id(c)] for c in children(node))
    return size[id(e)]


def to_structuredslugs(game: Game, *, annotate: bool = True) -> str:
    """The game as a ``.structuredslugs`` text (see the module docstring).

    With ``annotate`` every conjunct is preceded by a comment holding its label.
    """
    names = slugs_names(game)
    _, sections = _lowered(game)
    printer = _Printer(game, names)
    lines = _header(game, names, "structuredslugs")
    for title, owner in (("[INPUT]", "env"), ("[OUTPUT]", "sys")):
        lines += ["", title]
        lines += [printer.declaration(v) for v in game.variables if v.owner == owner]
    for section in _SECTION_ORDER:
        lines += ["", f"[{section.slugs_name}]"]
        for label, formula in sections[section]:
            size = _tree_size(formula)
            if size > MAX_TREE_NODES:
                raise StrideError(Diagnostic.error(
                    f"conjunct '{label}' has {size} nodes once its sharing is expanded, too many "
                    "for a structuredslugs line", hint="export it with to_slugsin instead"))
            if annotate and label:
                lines.append(f"# {label}")
            lines.append(printer.show(formula))
    return "\n".join(lines) + "\n"


# --------------------------------------------------------------------------------------------
# slugsin


def to_slugsin(game: Game) -> str:
    """The game as a bit-level ``.slugsin`` text with SLUGS' bit names and range constraints.

    Conjuncts keep their order, one line each; SLUGS' range constraints ``lo ≤ x ≤ hi`` (only
    where 2ⁿ ≠ hi − lo + 1) follow the conjuncts of ENV_INIT/SYS_INIT (current values) and
    ENV_TRANS/SYS_TRANS (next values), as SLUGS' structured compiler places them.
    """
    names = slugs_names(game)
    _, sections = _lowered(game)
    domains = {v.name: v.domain for v in game.variables}
    bits: dict[str, list[str]] = {}
    for v in game.variables:
        if isinstance(v.domain, BoolDomain):
            bits[v.name] = [names[v.name]]
        else:
            bits[v.name] = bit_names(names[v.name], *int_range(v.domain))
    lines = _header(game, names, "slugsin")
    for title, owner in (("[INPUT]", "env"), ("[OUTPUT]", "sys")):
        lines += ["", title]
        for v in game.variables:
            if v.owner == owner:
                lines += bits[v.name]
    for section in _SECTION_ORDER:
        lines += ["", f"[{section.slugs_name}]"]
        for label, formula in sections[section]:
            if label:
                lines.append(f"# {label}")
            lines.append(Circuit(names, domains).line(formula))
        limits_of = {Section.ENV_INIT: ("env", False), Section.SYS_INIT: ("sys", False),
                     Section.ENV_SAFETY: ("env", True), Section.SYS_SAFETY: ("sys", True)}
        if section not in limits_of:
            continue
        owner, primed = limits_of[section]
        for v in game.variables:
            if v.owner != owner or isinstance(v.domain, BoolDomain):
                continue
            lo, hi = int_range(v.domain)
            if 1 << len(bits[v.name]) == hi - lo + 1:
                continue
            tick = "'" if primed else ""
            lines.append(f"## Variable limits: {lo}<={names[v.name]}{tick}<={hi}")
            lines.append(range_constraint([b + tick for b in bits[v.name]], hi - lo + 1))
    return "\n".join(lines) + "\n"
