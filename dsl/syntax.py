"""Parse mission text into a syntax tree of statements and formulas, every node with a span.

The lark grammar (``mission.lark``, LALR) only knows *statements* — a line of atoms with an
optional ``{ … }`` block — and GR(1) formulas.  This module runs it with
``propagate_positions=True`` and turns lark's tree into the plain dataclasses below; lark's
exceptions are converted here, in one place, into stride diagnostics that say what was found
and what was expected, in words (``expected one of: …``), and name the unclosed ``{`` or ``(``.
After a syntax error the offending line is blanked (keeping its braces) and the text parsed
again, so one run reports several syntax errors (at most :data:`MAX_SYNTAX_ERRORS`), sorted by
position.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field
from importlib import resources
from typing import TypeAlias

import lark
from lark import Token, Tree
from stride.dsl.diagnostics import SOURCES, Diagnostic, Note, Span, StrideError

MAX_SYNTAX_ERRORS = 20

# --------------------------------------------------------------------------------------------
# Atoms and statements


@dataclass(frozen=True)
class Atom:
    """One atom of a statement.  ``kind`` is the lark terminal (``WORD``, ``NUMBER``, ``CHAR``,
    ``STRING``, ``MAPSTR``, ``COMMA``, ``EQUALS``, ``COLON``, ``DOTS``) or ``group`` for a
    parenthesised list, whose atoms are ``items``."""

    kind: str
    text: str
    span: Span
    items: tuple[Atom, ...] = ()

    def is_word(self, *words: str) -> bool:
        return self.kind == "WORD" and (not words or self.text in words)

    def describe(self) -> str:
        if self.kind == "group":
            inner = " ".join(a.text.strip() for a in self.items).replace(" ,", ",")
            return "'(" + inner + ")'"
        if self.kind == "MAPSTR":
            return "a map string"
        return f"'{self.text.strip()}'"


@dataclass(frozen=True)
class Statement:
    atoms: tuple[Atom, ...]
    block: tuple[Node, ...] | None
    span: Span
    """The statement's first line (its atoms), not its block."""

    @property
    def head(self) -> Atom:
        return self.atoms[0]

    @property
    def keyword(self) -> str:
        return self.atoms[0].text if self.atoms[0].kind == "WORD" else ""


# --------------------------------------------------------------------------------------------
# Formulas


@dataclass(frozen=True)
class FNum:
    value: int
    span: Span


@dataclass(frozen=True)
class FBool:
    value: bool
    span: Span


@dataclass(frozen=True)
class FRef:
    name: str
    primed: bool
    span: Span


@dataclass(frozen=True)
class FCell:
    """A ``(col, row)`` literal, compared with a ``.cell`` variable."""

    col: FExpr
    row: FExpr
    span: Span


@dataclass(frozen=True)
class FNot:
    arg: FExpr
    span: Span


@dataclass(frozen=True)
class FBinary:
    """``op`` is one of ``& | -> <-> + -`` or a comparison ``= != < <= > >=``."""

    op: str
    lhs: FExpr
    rhs: FExpr
    span: Span


FExpr: TypeAlias = FNum | FBool | FRef | FCell | FNot | FBinary


@dataclass(frozen=True)
class Formula:
    """``assume`` / ``guarantee`` with temporal words (``init``, ``always``,
    ``always eventually``) and a formula."""

    role: str
    temporal: tuple[str, ...]
    expr: FExpr
    span: Span
    temporal_span: Span


Node: TypeAlias = Statement | Formula


@dataclass
class SyntaxTree:
    file: str
    nodes: tuple[Node, ...]
    diagnostics: list[Diagnostic] = field(default_factory=list)


# --------------------------------------------------------------------------------------------
# The parser


@functools.cache
def _parser() -> lark.Lark:
    grammar = resources.files("stride.dsl").joinpath("mission.lark").read_text(encoding="utf-8")
    return lark.Lark(grammar, parser="lalr", propagate_positions=True, maybe_placeholders=False)


def _tok_span(file: str, tok: Token) -> Span:
    line = tok.line or 1
    col = tok.column or 1
    end_line = tok.end_line or line
    end_col = max((tok.end_column or col + 1) - 1, col)
    if end_line != line:  # a multi-line token (the map): underline its first line
        end_line, end_col = line, col + 2
    return Span(file, line, col, end_line, end_col)


def _tree_span(file: str, tree: Tree[Token]) -> Span:
    m = tree.meta
    if getattr(m, "empty", True):
        return Span.point(file, 1, 1)
    return Span(file, m.line, m.column, m.end_line, max(m.end_column - 1, m.column))


class _Builder:
    def __init__(self, file: str) -> None:
        self.file = file

    def nodes(self, items: list[Tree[Token] | Token]) -> tuple[Node, ...]:
        out: list[Node] = []
        for item in items:
            if isinstance(item, Tree):
                if item.data == "stmt":
                    out.append(self.statement(item))
                elif item.data == "formula":
                    out.append(self.formula(item))
        return tuple(out)

    def atom(self, item: Tree[Token] | Token) -> Atom:
        if isinstance(item, Token):
            return Atom(item.type, str(item), _tok_span(self.file, item))
        items = tuple(self.atom(c) for c in item.children)
        return Atom("group", "(…)", _tree_span(self.file, item), items)

    def statement(self, tree: Tree[Token]) -> Statement:
        atoms: list[Atom] = []
        block: tuple[Node, ...] | None = None
        for child in tree.children:
            if isinstance(child, Tree) and child.data == "block":
                block = self.nodes(list(child.children))
            else:
                atoms.append(self.atom(child))
        span = atoms[0].span.merge(atoms[-1].span)
        return Statement(tuple(atoms), block, span)

    def formula(self, tree: Tree[Token]) -> Formula:
        role_tok = tree.children[0]
        assert isinstance(role_tok, Token)
        temporal = [c for c in tree.children[1:] if isinstance(c, Token) and c.type == "TEMPORAL"]
        expr_tree = tree.children[-1]
        t_span = (_tok_span(self.file, temporal[0]).merge(_tok_span(self.file, temporal[-1]))
                  if temporal else _tok_span(self.file, role_tok))
        expr = self.expr(expr_tree)
        return Formula(str(role_tok), tuple(str(t) for t in temporal), expr,
                       _tree_span(self.file, tree), t_span)

    def expr(self, item: Tree[Token] | Token) -> FExpr:
        if isinstance(item, Token):  # a bare token can only be a parenthesised primary
            raise ValueError(f"unexpected token {item!r} in a formula")
        span = _tree_span(self.file, item)
        kids = item.children
        match item.data:
            case "number":
                tok = kids[0]
                text = str(tok)
                if "." in text or "e" in text.lower():
                    raise _BadFormula(f"'{text}' is not an integer; formulas use integers only",
                                      span)
                return FNum(int(text), span)
            case "true" | "false":
                return FBool(item.data == "true", span)
            case "ref":
                return FRef(str(kids[0]), len(kids) > 1, span)
            case "next_ref":
                word = [k for k in kids if isinstance(k, Token) and k.type == "WORD"][0]
                return FRef(str(word), True, span)
            case "not_":
                return FNot(self.expr(kids[1]), span)
            case "cell_lit":
                parts = [k for k in kids if isinstance(k, Tree)]
                return FCell(self.expr(parts[0]), self.expr(parts[1]), span)
            case "compare":
                return FBinary(str(kids[1]), self.expr(kids[0]), self.expr(kids[2]), span)
            case "implies":
                return FBinary("->", self.expr(kids[0]), self.expr(kids[2]), span)
            case "iff" | "disj" | "conj_" | "sum":
                acc = self.expr(kids[0])
                for k in range(1, len(kids), 2):
                    op = str(kids[k])
                    op = {"\\/": "|", "/\\": "&"}.get(op, op)
                    rhs = self.expr(kids[k + 1])
                    acc = FBinary(op, acc, rhs, span_of(acc).merge(span_of(rhs)))
                return acc
        raise ValueError(f"unknown formula node {item.data!r}")


class _BadFormula(Exception):
    def __init__(self, message: str, span: Span) -> None:
        super().__init__(message)
        self.message = message
        self.span = span


def span_of(e: FExpr) -> Span:
    return e.span


_TOKEN_NAMES = {
    "WORD": "a word", "NUMBER": "a number", "CHAR": "a character such as '#'",
    "STRING": "a string", "MAPSTR": 'a map string """…"""', "COMMA": "','",
    "EQUALS": "'='", "COLON": "':'", "DOTS": "'..'", "LPAR": "'('", "RPAR": "')'",
    "LBRACE": "'{'", "RBRACE": "'}'", "_NL": "end of line", "SEMICOLON": "';'",
    "CMPOP": "a comparison (= != < <= > >=)", "ADDOP": "'+' or '-'", "AND": "'&'",
    "OR": "'|'", "NOT": "'!'", "IMPLIES": "'->'", "IFF": "'<->'", "PRIME": "a prime (')",
    "TEMPORAL": "init / always / always eventually", "ROLE": "assume / guarantee",
    "TRUE": "true", "FALSE": "false", "NEXT": "next(…)", "$END": "end of file",
}
_STATEMENT_PARTS = frozenset({"CHAR", "COLON", "COMMA", "DOTS", "EQUALS", "LPAR", "MAPSTR",
                              "NUMBER", "STRING", "WORD"})
_OPERANDS = frozenset({"FALSE", "LPAR", "NEXT", "NUMBER", "TRUE", "WORD"})
_OPERATORS = {"AND": "&", "OR": "|", "IMPLIES": "->", "IFF": "<->", "CMPOP": "= != < <= > >=",
              "ADDOP": "+ -"}


def _terminal_name(name: str) -> str:
    if name in _TOKEN_NAMES:
        return _TOKEN_NAMES[name]
    try:  # an anonymous terminal ("__ANON_0"): show its text
        return "'" + str(_parser().get_terminal(name).pattern.value) + "'"
    except KeyError:
        return name.lower()


def _expected(names: set[str] | frozenset[str]) -> str:
    """What the parser would have accepted, in words: ``expected X`` or ``expected one of: X, Y``
    (token sets that always come together are named as one thing)."""
    rest = set(names)
    if "_NL" in rest:
        rest.discard("SEMICOLON")  # ';' is a line break; naming both is noise
    parts: list[str] = []
    if _STATEMENT_PARTS <= rest:
        parts.append("more of the statement (a word, number, cell, string, ':', '=' …)")
        rest -= _STATEMENT_PARTS | {"ROLE"}
    if _OPERANDS <= rest:
        parts.append("an operand: a name, a number, true, false, next(x) or '('")
        rest -= _OPERANDS
    ops = [op for op in _OPERATORS if op in rest]
    if ops:
        parts.append("an operator (" + " ".join(_OPERATORS[op] for op in ops) + ")")
        rest -= set(ops)
    parts += sorted({_terminal_name(n) for n in rest})
    if len(parts) == 1:
        return "expected " + parts[0]
    return "expected one of: " + ", ".join(parts)


def _describe_token(tok: Token) -> str:
    if tok.type == "$END":
        return "end of file"
    if tok.type == "_NL":
        return "end of line"
    return f"'{str(tok).strip()}'"


def _open_brackets(text: str) -> tuple[list[Token], list[Token]]:
    """The ``{`` still open at the end of ``text`` and the ``(`` still open at the end of each
    line, found with lark's lexer (which stops quietly at a character it cannot read)."""
    braces: list[Token] = []
    parens: list[Token] = []
    unclosed_parens: list[Token] = []
    try:
        for tok in _parser().lex(text):
            if tok.type == "LBRACE":
                braces.append(tok)
            elif tok.type == "RBRACE" and braces:
                braces.pop()
            elif tok.type == "LPAR":
                parens.append(tok)
            elif tok.type == "RPAR" and parens:
                parens.pop()
            elif tok.type == "_NL":
                unclosed_parens += parens
                parens = []
    except lark.exceptions.LarkError:
        pass
    return braces, unclosed_parens + parens


def _unclosed_paren(text: str, line: int) -> Token | None:
    _, parens = _open_brackets(text)
    on_line = [p for p in parens if p.line == line]
    return on_line[-1] if on_line else None


def _syntax_diagnostic(file: str, text: str, err: lark.exceptions.UnexpectedInput,
                       current: str) -> Diagnostic:
    """The diagnostic of one lark error; ``current`` is the text as parsed (bad lines blanked)."""
    line = max(getattr(err, "line", 1) or 1, 1)
    col = max(getattr(err, "column", 1) or 1, 1)
    if isinstance(err, lark.exceptions.UnexpectedCharacters):
        pos = err.pos_in_stream if err.pos_in_stream is not None else -1
        ch = text[pos] if 0 <= pos < len(text) else "?"
        span = Span(file, line, col, line, col)
        hint = None
        if ch == '"':
            hint = 'strings are "…" on one line; a map is written """ … """'
        allowed = set(err.allowed)
        braces, parens = _open_brackets(current[:pos] if pos >= 0 else current)
        if not braces:
            allowed.discard("RBRACE")
        if not any(p.line == line for p in parens):
            allowed.discard("RPAR")
        else:  # inside '(…)': no block and no line break until the ')'
            allowed -= {"LBRACE", "_NL", "SEMICOLON"}
        return Diagnostic.error(f"unexpected character {ch!r}", span,
                                hint=hint or _expected(allowed))
    if isinstance(err, lark.exceptions.UnexpectedToken):
        tok = err.token
        if tok.type == "$END":
            lines = text.split("\n")  # lark counts lines by "\n" only (not by \v, \f, …)
            if len(lines) > 1 and not lines[-1].strip():
                lines.pop()
            span = Span.point(file, len(lines), max(len(lines[-1]), 1))
            braces, _ = _open_brackets(current)
            if braces:
                brace = braces[-1]
                return Diagnostic.error(
                    f"unexpected end of file: the '{{' on line {brace.line} is never closed",
                    span, notes=[Note("the block opens here", _tok_span(file, brace))],
                    hint="add a '}' where the block ends")
            return Diagnostic.error("unexpected end of file", span,
                                    hint=f"{_expected(err.expected)} (is a '}}' or ')' missing?)")
        span = _tok_span(file, tok)
        if tok.type == "_NL" and "RPAR" in err.expected:
            paren = _unclosed_paren(current, span.line)
            if paren is not None:
                return Diagnostic.error(
                    f"unexpected end of line: the '(' at column {paren.column} is never closed",
                    span, notes=[Note("the '(' is here", _tok_span(file, paren))],
                    hint="add a ')'; a statement and its parentheses end on one line")
        if tok.type == "RBRACE" and "RBRACE" not in err.expected:
            return Diagnostic.error("unexpected '}': no block is open here", span,
                                    hint="remove it, or look for a '{' missing above")
        return Diagnostic.error(f"unexpected {_describe_token(tok)}", span,
                                hint=_expected(err.expected))
    return Diagnostic.error("syntax error", Span.point(file, line, col))


def _blank_line(text: str, line: int, keep_braces: bool) -> str:
    """``text`` with ``line`` blanked; with ``keep_braces`` the line's ``{`` and ``}`` (outside
    strings and comments) and a map's triple quotes stay, after a placeholder word, so a block
    or a map opened or closed on the bad line does not make every later brace an error too."""
    lines = text.split("\n")
    if not 1 <= line <= len(lines):
        return text
    old = lines[line - 1]
    kept = [" "] * len(old)
    if keep_braces:
        quote = False
        k = 0
        while k < len(old):
            ch = old[k]
            if old.startswith('"""', k):  # a map string's quotes stay: the map spans lines
                kept[k:k + 3] = '"""'
                k += 3
                continue
            if ch == '"':
                quote = not quote
            elif ch == "#" and not quote and not (0 < k < len(old) - 1 and old[k - 1] == "'"):
                break
            elif ch in "{}" and not quote:
                kept[k] = ch
            k += 1
        first = next((k for k, ch in enumerate(kept) if ch != " "), None)
        if first is not None and kept[first] == "{":  # a block needs a statement to open it
            kept = ["_", *kept[1:]] if first > 0 else ["_", *kept]
    lines[line - 1] = "".join(kept)
    return "\n".join(lines)


def parse_syntax(text: str, file: str = "<mission>") -> SyntaxTree:
    """The syntax tree of ``text``; raises :class:`StrideError` with every syntax error found.

    The file's text is registered with the diagnostics renderer so errors can quote it."""
    SOURCES.register(file, text)
    errors: list[Diagnostic] = []
    current = text
    while True:
        try:
            tree = _parser().parse(current)
            break
        except lark.exceptions.UnexpectedInput as err:
            diag = _syntax_diagnostic(file, text, err, current)
            errors.append(diag)
            line = diag.span.line if diag.span else 0
            at_end = isinstance(err, lark.exceptions.UnexpectedToken) and err.token.type == "$END"
            on_brace = (isinstance(err, lark.exceptions.UnexpectedToken)
                        and err.token.type in ("LBRACE", "RBRACE"))
            blanked = _blank_line(current, line, keep_braces=not on_brace)
            if at_end or len(errors) >= MAX_SYNTAX_ERRORS or blanked == current:
                raise StrideError(errors) from None
            current = blanked
    if errors:
        raise StrideError(errors)
    builder = _Builder(file)
    try:
        nodes = builder.nodes(list(tree.children))
    except _BadFormula as err:
        raise StrideError(Diagnostic.error(err.message, err.span)) from None
    return SyntaxTree(file, nodes)
