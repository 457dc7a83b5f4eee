"""Importer for SLUGS' bit-level ``.slugsin`` format: text → Game IR.

Every formula line is one Boolean formula in prefix notation (SLUGS'
``GR1Context::parseBooleanFormulaRecurse``): ``& a b``, ``| a b``, ``^ a b``, ``! a``, ``1``,
``0``, a declared variable ``v`` or its next value ``v'``, a buffer ``$ n e0 … e(n-1)`` whose
value is its last element, and ``? i``, which recalls element ``i`` of the innermost enclosing
buffer (it must already be complete).  Buffers are SLUGS' way of sharing sub-formulas; the IR
keeps that sharing: a recalled element is the very same IR node, never a copy.

Integers: SLUGS' structured compiler names the bits of ``x:lo...hi`` ``x@0.lo.hi``, ``x@1``, …,
``x@(n-1)`` with n the least number such that 2ⁿ > hi − lo, and encodes the value as
``x = lo + Σₖ 2ᵏ·bitₖ`` (offset binary, lowest bit first).  This importer rebuilds such integers
as ``IntDomain(lo, hi)`` and turns "bit k of x" into a formula over x, built once per
(variable, bit, primed) and shared:

    bitₖ(x) ⇔ ⋁ { lo + a ≤ x ≤ lo + b : [a, b] a maximal run of offsets in 0..hi−lo with bit k set }

Values of the bits outside lo..hi do not exist in the IR (a variable always holds a value of its
domain); SLUGS excludes them by the range constraints its compiler adds, which are imported as
ordinary conjuncts (they hold for every in-domain valuation).
"""

from __future__ import annotations

import re
from pathlib import PurePath

from stride.compiler.ir import (
    FALSE,
    TRUE,
    And,
    BoolDomain,
    Compare,
    Conjunct,
    Const,
    Expr,
    Game,
    IntDomain,
    Not,
    Or,
    Owner,
    Section,
    Var,
    Variable,
    Xor,
    disj,
)
from stride.compiler.slugs.common import (
    DECLARATION_SECTIONS,
    FORMULA_SECTIONS,
    MAX_ERRORS,
    Line,
    access_error,
    conjunct_label,
    read_lines,
)
from stride.compiler.slugs.lower import bit_runs
from stride.dsl.diagnostics import DiagnosticBag, Note, Span

_BIT0 = re.compile(r"(?P<base>.+)@0\.(?P<lo>-?[0-9]+)\.(?P<hi>-?[0-9]+)")
_BITK = re.compile(r"(?P<base>.+)@(?P<k>[1-9][0-9]*)")


def bits_needed(lo: int, hi: int) -> int:
    """SLUGS' bit count of ``lo...hi``: the least n with 2ⁿ > hi − lo (at least one: a variable
    ``x@0.lo.lo`` is declared, so it has its bit 0)."""
    return max(1, (hi - lo).bit_length())


class _Error(Exception):
    def __init__(self, message: str, token: int, hint: str | None = None) -> None:
        super().__init__(message)
        self.message, self.token, self.hint = message, token, hint


class _Decl:
    __slots__ = ("name", "owner", "span", "int_var", "bit")

    def __init__(self, name: str, owner: Owner, span: Span, int_var: str | None, bit: int):
        self.name, self.owner, self.span, self.int_var, self.bit = name, owner, span, int_var, bit


class SlugsinParser:
    """Reads one ``.slugsin`` text; ``parse()`` returns the game or raises StrideError."""

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.file = filename
        self.bag = DiagnosticBag()
        self.decls: dict[str, _Decl] = {}
        self.variables: dict[str, Variable] = {}
        self._vars: dict[tuple[str, bool], Var] = {}
        self._bits: dict[tuple[str, int, bool], Expr] = {}

    # -- declarations -----------------------------------------------------------------------

    def declare_all(self, lines: list[Line]) -> None:
        order: list[tuple[str, Owner, Span, str | None, int, tuple[int, int] | None]] = []
        for line in lines:
            owner = DECLARATION_SECTIONS.get(line.section)
            if owner is None:
                continue
            name, span = line.text.strip(), line.span(self.file)
            if any(c.isspace() for c in name) or "'" in name:
                self.bag.error(f"malformed variable name '{name}'", span,
                               hint="a variable name is one word without \"'\"")
                continue
            if name in ("0", "1", "&", "|", "^", "!", "$", "?"):
                self.bag.error(f"'{name}' is an operator and cannot name a variable", span)
                continue
            m0 = _BIT0.fullmatch(name)
            mk = _BITK.fullmatch(name)
            if m0:
                lo, hi = int(m0.group("lo")), int(m0.group("hi"))
                order.append((name, owner, span, m0.group("base"), 0, (lo, hi)))
            elif mk:
                order.append((name, owner, span, mk.group("base"), int(mk.group("k")), None))
            else:
                order.append((name, owner, span, None, 0, None))
        ranges = {base: (span, rng) for _, _, span, base, _, rng in order if rng is not None}
        bits: dict[str, dict[int, _Decl]] = {}
        for name, owner, span, base, k, rng in order:
            if base is not None and base not in ranges:
                base = None  # not SLUGS' integer convention: an ordinary boolean
            if name in self.decls:
                self.bag.error(f"variable '{name}' is declared twice", span,
                               notes=[Note("first declared here", self.decls[name].span)])
                continue
            decl = _Decl(name, owner, span, base, k)
            self.decls[name] = decl
            if base is None:
                self._add(Variable(name, BoolDomain(), owner, span))
                continue
            group = bits.setdefault(base, {})
            if group and next(iter(group.values())).owner != owner:
                self.bag.error(f"bit '{name}' of '{base}' is declared in another section than "
                               "its bit 0", span)
            group[k] = decl
            if rng is not None:
                lo, hi = rng
                if lo > hi:
                    self.bag.error(f"empty range {lo}..{hi} in '{name}'", span)
                    continue
                self._add(Variable(base, IntDomain(lo, hi), owner, span))
        for base, group in bits.items():
            span, rng = ranges[base]
            if base not in self.variables:
                continue
            assert rng is not None
            n = bits_needed(*rng)
            if sorted(group) != list(range(n)):
                have = ", ".join(str(k) for k in sorted(group))
                self.bag.error(f"integer '{base}' with range {rng[0]}..{rng[1]} needs bits "
                               f"0..{n - 1}, found bits {have}", span,
                               hint="SLUGS names its bits x@0.lo.hi, x@1, …, x@(n-1)")

    def _add(self, variable: Variable) -> None:
        previous = self.variables.get(variable.name)
        if previous is not None:
            notes = [Note("first declared here", previous.span)] if previous.span else []
            self.bag.error(f"variable '{variable.name}' is declared twice", variable.span,
                           notes=notes)
            return
        self.variables[variable.name] = variable

    # -- atoms --------------------------------------------------------------------------------

    def var(self, name: str, primed: bool) -> Var:
        v = self._vars.get((name, primed))
        if v is None:
            v = self._vars[(name, primed)] = Var(name, primed)
        return v

    def bit(self, name: str, k: int, primed: bool) -> Expr:
        """The formula "bit ``k`` of integer ``name`` (offset by its minimum) is set"."""
        key = (name, k, primed)
        e = self._bits.get(key)
        if e is None:
            domain = self.variables[name].domain
            assert isinstance(domain, IntDomain)
            x = self.var(name, primed)
            parts: list[Expr] = []
            for a, b in bit_runs(domain.lo, domain.hi, k):
                if a == b:
                    parts.append(Compare("=", x, Const(a)))
                elif a == domain.lo:
                    parts.append(Compare("<=", x, Const(b)))
                elif b == domain.hi:
                    parts.append(Compare(">=", x, Const(a)))
                else:
                    parts.append(And((Compare(">=", x, Const(a)), Compare("<=", x, Const(b)))))
            e = self._bits[key] = disj(parts)
        return e

    def atom(self, token: str, section: Section, at: int) -> Expr:
        primed = token.endswith("'")
        name = token[:-1] if primed else token
        decl = self.decls.get(name)
        if decl is None:
            raise _Error(f"unknown variable '{name}'", at,
                         hint="declare it in [INPUT] or [OUTPUT]")
        why = access_error(section, decl.owner, primed)
        if why is not None:
            kind = "output" if decl.owner == "sys" else "input"
            raise _Error(f"{why}: '{token}' is an {kind}", at)
        if decl.int_var is None:
            return self.var(name, primed)
        if decl.int_var not in self.variables:  # its declaration was in error
            raise _Error(f"'{name}' belongs to an ill-declared integer", at)
        return self.bit(decl.int_var, decl.bit, primed)

    # -- formulas -----------------------------------------------------------------------------

    def formula(self, tokens: list[str], section: Section) -> Expr:
        """The formula of one line's ``tokens`` (iteratively: lines can nest deeply)."""
        # A frame is [operator, arguments so far, arity]; '$' frames also act as buffers.
        stack: list[tuple[str, list[Expr], int]] = []
        buffers: list[list[Expr]] = []
        recalled: set[int] = set()
        i, n = 0, len(tokens)
        while True:
            if i >= n:
                what = f" after '{tokens[i - 1]}'" if i else ""
                raise _Error(f"premature end of line: expected an operand{what}", i)
            tok = tokens[i]
            i += 1
            if tok == "&" or tok == "|" or tok == "^":
                stack.append((tok, [], 2))
                continue
            if tok == "!":
                stack.append((tok, [], 1))
                continue
            if tok == "$" or tok == "?":
                if i >= n or not tokens[i].isdigit():
                    what = "the number of buffer elements" if tok == "$" else "an element index"
                    raise _Error(f"'{tok}' must be followed by {what}", min(i, n))
                count = int(tokens[i])
                i += 1
                if tok == "$":
                    if count == 0:
                        raise _Error("a '$' buffer needs at least one element", i - 1)
                    memory: list[Expr] = []
                    stack.append(("$", memory, count))
                    buffers.append(memory)
                    continue
                if not buffers:
                    raise _Error("'?' recalls a buffer element outside any '$' buffer", i - 2)
                memory = buffers[-1]
                if count >= len(memory):
                    raise _Error(f"'? {count}' recalls element {count} of a buffer that has only "
                                 f"{len(memory)} complete element(s) so far", i - 1)
                value = memory[count]
                recalled.add(id(value))
            elif tok == "1":
                value = TRUE
            elif tok == "0":
                value = FALSE
            else:
                value = self.atom(tok, section, i - 1)
            while stack:
                op, args, arity = stack[-1]
                args.append(value)
                if len(args) < arity:
                    break
                stack.pop()
                if op == "$":
                    buffers.pop()
                    value = args[-1]
                    recalled.add(id(value))
                elif op == "!":
                    value = _negation(args[0])
                elif op == "^":
                    value = _xor(args[0], args[1])
                else:
                    value = _flat(op, args, recalled)
            else:
                if i < n:
                    raise _Error(f"stray token '{tokens[i]}' after the formula", i)
                return value


def _negation(a: Expr) -> Expr:
    """``! a``, folding double negations and constants."""
    if isinstance(a, Not):
        return a.arg
    if isinstance(a, Const) and isinstance(a.value, bool):
        return FALSE if a.value else TRUE
    return Not(a)


def _xor(a: Expr, b: Expr) -> Expr:
    """``^ a b``; with a constant operand (SLUGS' compiler tests a bit against a constant as
    ``^ bit 1`` or ``^ bit 0``: 82,000 of them in the thesis' navigation slugsin) just the
    other operand or its negation, which halves the expression nodes the encoder walks."""
    for x, y in ((a, b), (b, a)):
        if isinstance(y, Const) and isinstance(y.value, bool):
            return _negation(x) if y.value else x
    return Xor(a, b)


def _flat(op: str, args: list[Expr], recalled: set[int]) -> Expr:
    """``And``/``Or`` of two arguments, merging an argument of the same kind built in place
    (recalled buffer elements stay as they are, so sharing is kept)."""
    kind = And if op == "&" else Or
    items: list[Expr] = []
    for a in args:
        if isinstance(a, kind) and id(a) not in recalled:
            items.extend(a.args)
        else:
            items.append(a)
    return kind(tuple(items))


def _token_span(file: str, line: Line, token: int) -> Span:
    spans = [(m.start() + 1, m.end()) for m in re.finditer(r"\S+", line.text)]
    if token < len(spans):
        a, b = spans[token]
    else:
        a = b = len(line.text.rstrip()) + 1
    return Span(file, line.number, a, line.number, b)


def parse_slugsin(text: str, filename: str) -> Game:
    """The game a ``.slugsin`` text describes (see the module docstring).

    Each formula line becomes one conjunct spanning the line, labelled with section and line.
    Errors raise :class:`~stride.dsl.diagnostics.StrideError` (one diagnostic per bad line).
    """
    p = SlugsinParser(text, filename)
    lines = list(read_lines(text, filename, p.bag))
    p.declare_all(lines)
    if p.bag.has_errors:  # formulas over ill-declared variables would only repeat the problem
        p.bag.raise_if_errors()
    sections: dict[Section, list[Conjunct]] = {s: [] for s in Section}
    errors = 0
    for line in lines:
        section = FORMULA_SECTIONS.get(line.section)
        if section is None:
            continue
        try:
            formula = p.formula(line.text.split(), section)
        except _Error as err:
            errors += 1
            if errors <= MAX_ERRORS:
                p.bag.error(err.message, _token_span(filename, line, err.token), hint=err.hint)
            continue
        sections[section].append(
            Conjunct(formula, line.span(filename), conjunct_label(section, line.number)))
    if errors > MAX_ERRORS:
        p.bag.error(f"{errors - MAX_ERRORS} more errors not shown", None)
    p.bag.raise_if_errors()
    return Game(
        name=PurePath(filename).stem,
        variables=tuple(p.variables.values()),
        env_init=tuple(sections[Section.ENV_INIT]),
        env_safety=tuple(sections[Section.ENV_SAFETY]),
        env_liveness=tuple(sections[Section.ENV_LIVENESS]),
        sys_init=tuple(sections[Section.SYS_INIT]),
        sys_safety=tuple(sections[Section.SYS_SAFETY]),
        sys_liveness=tuple(sections[Section.SYS_LIVENESS]),
        source=filename,
    )
