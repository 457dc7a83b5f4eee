"""Importer for SLUGS' ``.structuredslugs`` format: text → Game IR.

The dialect is that of SLUGS' structured-slugs compiler (``tools/StructuredSlugsParser``):
declarations ``name`` (boolean) or ``name:lo...hi`` (bounded integer) in ``[INPUT]`` and
``[OUTPUT]``, and one formula per line in the six formula sections.  Operator precedence, from
loosest to tightest, every binary operator associating to the left as in SLUGS' grammar::

    <->   ->   ^   | (\\/, ||)   & (/\\, &&)   ! ~ X next   = != < <= > >=   + -

so ``a -> b -> c`` is ``(a -> b) -> c`` and ``!x = 3`` is ``!(x = 3)``.  ``TRUE``, ``FALSE``,
parentheses (``(…)`` or ``[…]``), primes ``x'`` and the next operator ``X``/``next`` are accepted;
``#`` starts a comment.

Arithmetic: SLUGS' compiler widens every sum by one bit (its adder keeps the carry), offsets each
variable by its declared minimum and compares unsigned words, so ``+`` and the comparisons are
exact there as in the IR: ``s_c' = s_c + 1`` with ``s_c = 90`` of ``0...90`` is simply false.
Where SLUGS differs, stride is the more permissive: SLUGS rejects ``-`` ("Subtraction is
currently unsupported") and negative lower bounds (its numeral encoder does not terminate on a
negative constant); stride reads both with exact integer semantics.  SLUGS silently accepts a
comparison of a variable with a constant outside its range (it is then constant); stride reports
``x = c``/``x != c`` with such a ``c`` as an error since it is almost always a mistake.
"""

from __future__ import annotations

import re
from pathlib import PurePath

from stride.compiler.ir import (
    FALSE,
    TRUE,
    Add,
    And,
    BoolDomain,
    Compare,
    CompareOp,
    Conjunct,
    Const,
    Expr,
    Game,
    Iff,
    Implies,
    IntDomain,
    Not,
    Or,
    Owner,
    Section,
    Sub,
    Var,
    Variable,
    Xor,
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
from stride.dsl.diagnostics import DiagnosticBag, Note, Span

_TOKEN = re.compile(
    r"(?P<ws>\s+)"
    r"|(?P<num>[0-9]+)"
    r"|(?P<id>[A-Za-z_][A-Za-z0-9_.@]*'?)"
    r"|(?P<op><-->|<->|-->|->|/\\|\\/|&&|\|\||!=|<=|>=|[!~&|^()\[\]=<>+\-*])"
    r"|(?P<comment>\#.*)"
    r"|(?P<bad>.)"
)
_CANONICAL = {"<-->": "<->", "-->": "->", "/\\": "&", "&&": "&", "\\/": "|", "||": "|", "~": "!"}
_PRECEDENCE = {"<->": 1, "->": 2, "^": 3, "|": 4, "&": 5}
_COMPARE = frozenset(("=", "!=", "<", "<=", ">", ">="))
_TEMPORAL = frozenset(("F", "G", "U", "W"))
KEYWORDS = frozenset(("TRUE", "FALSE", "X", "next", "LEASTSIGNIFICANTBITOVERWRITES")) | _TEMPORAL
_DECLARATION = re.compile(
    r"(?P<name>[A-Za-z_][A-Za-z0-9_.]*)\s*(?::\s*(?P<lo>-?[0-9]+)\s*\.\.\.\s*(?P<hi>-?[0-9]+))?"
)
_END = "end of line"


class _Error(Exception):
    def __init__(self, message: str, start: int, end: int, hint: str | None = None) -> None:
        super().__init__(message)
        self.message, self.start, self.end, self.hint = message, start, end, hint


class _LineParser:
    """Recursive descent over one line's tokens; ``kinds[i]`` is 'num', 'id' or the operator."""

    def __init__(self, owner: StructuredParser, line: Line, section: Section) -> None:
        self.o = owner
        self.section = section
        self.kinds: list[str] = []
        self.texts: list[str] = []
        self.cols: list[int] = []
        for m in _TOKEN.finditer(line.text):
            group = m.lastgroup
            if group == "ws" or group == "comment":
                continue
            col = m.start() + 1
            if group == "bad":
                raise _Error(f"unexpected character '{m.group()}'", col, col)
            text = m.group()
            self.kinds.append(_CANONICAL.get(text, text) if group == "op" else str(group))
            self.texts.append(text)
            self.cols.append(col)
        self.kinds.append(_END)
        self.texts.append(_END)
        self.cols.append(len(line.text.rstrip()) + 1)
        self.pos = 0
        self.next_scope = False

    # -- helpers ------------------------------------------------------------------------------

    def end_col(self, i: int) -> int:
        return self.cols[i] + max(len(self.texts[i]), 1) - 1

    def fail_expected(self, what: str) -> _Error:
        i = self.pos
        after = f" after '{self.texts[i - 1]}'" if i > 0 else ""
        found = "" if self.kinds[i] == _END else f", found '{self.texts[i]}'"
        return _Error(f"expected {what}{after}{found}", self.cols[i], self.end_col(i))

    def need_bool(self, e: Expr, is_int: bool, start: int) -> Expr:
        if is_int:
            raise _Error("expected a formula, found an integer expression",
                         self.cols[start], self.end_col(self.pos - 1),
                         hint="compare it with a value, e.g. 'x = 3'")
        return e

    def need_int(self, e: Expr, is_int: bool, start: int) -> Expr:
        if not is_int:
            raise _Error("expected an integer expression, found a formula",
                         self.cols[start], self.end_col(self.pos - 1),
                         hint="'=' and the other comparisons compare integers; "
                              "use '<->' for booleans")
        return e

    # -- grammar ------------------------------------------------------------------------------

    def parse(self) -> Expr:
        e, is_int = self.formula(1, "a formula")
        if self.kinds[self.pos] != _END:
            i = self.pos
            raise _Error(f"unexpected '{self.texts[i]}' after the formula",
                         self.cols[i], self.end_col(i))
        return self.need_bool(e, is_int, 0)

    def formula(self, min_prec: int, what: str) -> tuple[Expr, bool]:
        start = self.pos
        lhs, is_int = self.unary(what)
        while True:
            op = self.kinds[self.pos]
            prec = _PRECEDENCE.get(op)
            if prec is None or prec < min_prec:
                return lhs, is_int
            lhs = self.need_bool(lhs, is_int, start)
            is_int = False
            self.pos += 1
            args = [lhs, self.operand(prec)]
            if op == "&" or op == "|":
                while self.kinds[self.pos] == op:
                    self.pos += 1
                    args.append(self.operand(prec))
                lhs = And(tuple(args)) if op == "&" else Or(tuple(args))
            elif op == "->":
                lhs = Implies(args[0], args[1])
            elif op == "<->":
                lhs = Iff(args[0], args[1])
            else:
                lhs = Xor(args[0], args[1])

    def operand(self, prec: int) -> Expr:
        start = self.pos
        e, is_int = self.formula(prec + 1, "a formula")
        return self.need_bool(e, is_int, start)

    def unary(self, what: str) -> tuple[Expr, bool]:
        kind = self.kinds[self.pos]
        start = self.pos
        if kind == "!":
            self.pos += 1
            e, is_int = self.unary("a formula")
            return Not(self.need_bool(e, is_int, start + 1)), False
        if kind == "id" and self.texts[self.pos] in ("X", "next"):
            if self.next_scope:
                raise _Error("nested next operators are not allowed",
                             self.cols[start], self.end_col(start))
            self.pos += 1
            self.next_scope = True
            e, is_int = self.unary("a formula")
            self.next_scope = False
            return self.need_bool(e, is_int, start + 1), False
        return self.comparison(what)

    def comparison(self, what: str) -> tuple[Expr, bool]:
        start = self.pos
        lhs, is_int = self.additive(what)
        op = self.kinds[self.pos]
        if op not in _COMPARE:
            return lhs, is_int
        lhs = self.need_int(lhs, is_int, start)
        op_at = self.pos
        self.pos += 1
        rstart = self.pos
        rhs, r_int = self.additive("an integer expression")
        rhs = self.need_int(rhs, r_int, rstart)
        if self.kinds[self.pos] in _COMPARE:
            i = self.pos
            raise _Error("comparisons cannot be chained", self.cols[i], self.end_col(i),
                         hint="combine them with '&', e.g. 'a < b & b < c'")
        return self.o.compare(op, lhs, rhs, self, (start, op_at, rstart)), False

    def additive(self, what: str) -> tuple[Expr, bool]:
        start = self.pos
        lhs, is_int = self.primary(what)
        while self.kinds[self.pos] in ("+", "-"):
            op = self.kinds[self.pos]
            lhs = self.need_int(lhs, is_int, start)
            self.pos += 1
            rstart = self.pos
            rhs, r_int = self.primary("an integer expression")
            rhs = self.need_int(rhs, r_int, rstart)
            lhs, is_int = (Add(lhs, rhs) if op == "+" else Sub(lhs, rhs)), True
        if self.kinds[self.pos] == "*":
            i = self.pos
            raise _Error("multiplication '*' is not supported", self.cols[i], self.end_col(i))
        return lhs, is_int

    def primary(self, what: str) -> tuple[Expr, bool]:
        i = self.pos
        kind = self.kinds[i]
        if kind == "num":
            self.pos += 1
            return self.o.const(int(self.texts[i])), True
        if kind == "id":
            self.pos += 1
            return self.o.variable(self, i)
        if kind == "(" or kind == "[":
            close = ")" if kind == "(" else "]"
            self.pos += 1
            e, is_int = self.formula(1, "a formula")
            if self.kinds[self.pos] != close:
                j = self.pos
                found = "the end of the line" if self.kinds[j] == _END else f"'{self.texts[j]}'"
                raise _Error(f"expected '{close}' to close the '{kind}' at column {self.cols[i]},"
                             f" found {found}", self.cols[j], self.end_col(j))
            self.pos += 1
            return e, is_int
        if kind == "-":
            raise _Error("negative numbers are not supported; move the term to the other side",
                         self.cols[i], self.end_col(i))
        raise self.fail_expected(what)


class StructuredParser:
    """Reads one ``.structuredslugs`` text; ``parse()`` returns the game or raises StrideError."""

    def __init__(self, text: str, filename: str) -> None:
        self.text = text
        self.file = filename
        self.bag = DiagnosticBag()
        self.variables: dict[str, Variable] = {}
        self._vars: dict[tuple[str, bool], Var] = {}
        self._consts: dict[int, Const] = {}
        self._atoms: dict[tuple[str, str, bool, int], Compare] = {}

    # -- shared nodes (IR nodes compare by identity, so equal atoms are built once) -------------

    def const(self, value: int) -> Const:
        c = self._consts.get(value)
        if c is None:
            c = self._consts[value] = Const(value)
        return c

    def var(self, name: str, primed: bool) -> Var:
        v = self._vars.get((name, primed))
        if v is None:
            v = self._vars[(name, primed)] = Var(name, primed)
        return v

    def variable(self, lp: _LineParser, i: int) -> tuple[Expr, bool]:
        text = lp.texts[i]
        primed = text.endswith("'")
        name = text[:-1] if primed else text
        start, end = lp.cols[i], lp.end_col(i)
        if name in ("TRUE", "FALSE") and not primed:
            return (TRUE if name == "TRUE" else FALSE), False
        if name in _TEMPORAL:
            raise _Error(f"temporal operator '{name}' is not allowed in a GR(1) section",
                         start, end)
        decl = self.variables.get(name)
        if decl is None:
            raise _Error(f"unknown variable '{name}'", start, end,
                         hint="declare it in [INPUT] or [OUTPUT]")
        if lp.next_scope:
            if primed:
                raise _Error(f"'{text}' is primed inside a next operator", start, end)
            primed = True
        why = access_error(lp.section, decl.owner, primed)
        if why is not None:
            kind = "output" if decl.owner == "sys" else "input"
            shown = name + ("'" if primed else "")
            raise _Error(f"{why}: '{shown}' is an {kind}", start, end)
        return self.var(name, primed), isinstance(decl.domain, IntDomain)

    def compare(self, op: str, lhs: Expr, rhs: Expr, lp: _LineParser,
                at: tuple[int, int, int]) -> Expr:
        """``lhs op rhs``; a variable compared (=, !=) with a constant outside its range is an
        error.  Atoms ``x op c`` are shared."""
        var, const = (lhs, rhs) if isinstance(lhs, Var) else (rhs, lhs)
        if isinstance(var, Var) and isinstance(const, Const) and isinstance(const.value, int):
            domain = self.variables[var.name].domain
            assert isinstance(domain, IntDomain)
            value = const.value
            if op in ("=", "!=") and not domain.lo <= value <= domain.hi:
                k = at[2] if const is rhs else at[0]
                raise _Error(f"value {value} is outside {var.name}'s range "
                             f"{domain.lo}..{domain.hi}", lp.cols[k], lp.end_col(k))
            if var is lhs:
                key = (op, var.name, var.primed, value)
                atom = self._atoms.get(key)
                if atom is None:
                    atom = self._atoms[key] = Compare(_op(op), var, const)
                return atom
        return Compare(_op(op), lhs, rhs)

    # -- file level -----------------------------------------------------------------------------

    def parse(self) -> Game:
        lines = list(read_lines(self.text, self.file, self.bag))
        for line in lines:
            if line.section in DECLARATION_SECTIONS:
                self.declare(line, DECLARATION_SECTIONS[line.section])
        sections: dict[Section, list[Conjunct]] = {s: [] for s in Section}
        errors = 0
        for line in lines:
            section = FORMULA_SECTIONS.get(line.section)
            if section is None:
                continue
            try:
                formula = _LineParser(self, line, section).parse()
            except _Error as err:
                errors += 1
                if errors <= MAX_ERRORS:
                    self.bag.error(err.message,
                                   Span(self.file, line.number, err.start, line.number, err.end),
                                   hint=err.hint)
                continue
            span = line.span(self.file)
            sections[section].append(Conjunct(formula, span, conjunct_label(section, line.number)))
        if errors > MAX_ERRORS:
            self.bag.error(f"{errors - MAX_ERRORS} more errors not shown", None)
        self.bag.raise_if_errors()
        return Game(
            name=PurePath(self.file).stem,
            variables=tuple(self.variables.values()),
            env_init=tuple(sections[Section.ENV_INIT]),
            env_safety=tuple(sections[Section.ENV_SAFETY]),
            env_liveness=tuple(sections[Section.ENV_LIVENESS]),
            sys_init=tuple(sections[Section.SYS_INIT]),
            sys_safety=tuple(sections[Section.SYS_SAFETY]),
            sys_liveness=tuple(sections[Section.SYS_LIVENESS]),
            source=self.file,
        )

    def declare(self, line: Line, owner: Owner) -> None:
        content = line.text.split("#", 1)[0].strip()
        span = line.span(self.file)
        m = _DECLARATION.fullmatch(content)
        if m is None:
            self.bag.error(f"malformed declaration '{content}'", span,
                           hint="declare a boolean as 'name' and an integer as 'name:0...9'")
            return
        name = m.group("name")
        if name in KEYWORDS:
            self.bag.error(f"'{name}' is a keyword and cannot name a variable", span)
            return
        if name in self.variables:
            first = self.variables[name].span
            self.bag.error(f"variable '{name}' is declared twice", span,
                           notes=[Note("first declared here", first)] if first else ())
            return
        domain: BoolDomain | IntDomain = BoolDomain()
        if m.group("lo") is not None:
            lo, hi = int(m.group("lo")), int(m.group("hi"))
            if lo > hi:
                self.bag.error(f"empty range {lo}...{hi} for '{name}'", span,
                               hint="the lower bound comes first")
                return
            domain = IntDomain(lo, hi)
        self.variables[name] = Variable(name, domain, owner, span)


def _op(op: str) -> CompareOp:
    assert op in _COMPARE
    return op  # type: ignore[return-value]


def parse_structuredslugs(text: str, filename: str) -> Game:
    """The game a ``.structuredslugs`` text describes (see the module docstring for the dialect).

    Each non-empty line of a formula section becomes one conjunct whose span is the line and
    whose label names the section and line.  Errors raise
    :class:`~stride.dsl.diagnostics.StrideError` with every diagnostic found (one per line).
    """
    return StructuredParser(text, filename).parse()
