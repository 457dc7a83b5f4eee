"""Bit-blasting lowered formulas into SLUGS' prefix notation with ``$`` sharing.

Integers use SLUGS' encoding (its structured compiler): ``x`` of ``lo..hi`` is the unsigned word
``u = x − lo`` of n bits, n the least with 2ⁿ > hi − lo, lowest bit first, named ``x@0.lo.hi``,
``x@1``, …; an enumeration of n symbols is the integer 0..n−1 of its symbol's index.  A
comparison ``Σ cᵢ·xᵢ + k ⋈ 0`` (exact values) is rewritten over the words,

    Σ cᵢ·xᵢ + k = Σ cᵢ·uᵢ + K,   K = k + Σ cᵢ·loᵢ,
    ⇔  Σ_{cᵢ>0} cᵢ·uᵢ + max(K, 0)  ⋈  Σ_{cᵢ<0} |cᵢ|·uᵢ + max(−K, 0),

so both sides are sums of non-negative words: a ripple-carry adder that keeps its carry (one
bit wider than its wider operand, never wrapping), multiplication by a constant as shift-and-add,
and an unsigned comparator built from the lowest bit up,

    lt₋₁ = 0 (for <) or 1 (for ≤),  ltᵢ = (¬aᵢ ∧ bᵢ) ∨ (¬(aᵢ ⊕ bᵢ) ∧ ltᵢ₋₁),

over operands padded with 0 to one width.  Every gate is one element of the line's ``$`` buffer
(structurally hashed, constants folded), so the text is linear in the size of the formula DAG.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

from stride.compiler.ir import BoolDomain, Domain, EnumDomain, IntDomain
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
    postorder,
)

Sig = str
"""A signal: a complete prefix formula — ``1``, ``0``, a bit name, ``! bit`` or ``? i``."""
Word = list[Sig]
"""An unsigned integer, lowest bit first."""


def int_range(domain: Domain) -> tuple[int, int]:
    """The integer range SLUGS encodes ``domain`` as (enumerations: their indices)."""
    if isinstance(domain, IntDomain):
        return domain.lo, domain.hi
    if isinstance(domain, EnumDomain):
        return 0, len(domain.symbols) - 1
    raise TypeError(f"{domain} is not an integer domain")


def bit_names(name: str, lo: int, hi: int) -> list[str]:
    """SLUGS' names for the bits of integer ``name`` of ``lo..hi``.

    A single-valued range gets one bit (fixed to 0 by its range constraint) where SLUGS'
    compiler writes none, so that the variable stays visible in the file."""
    n = max(1, (hi - lo).bit_length())
    return [f"{name}@0.{lo}.{hi}" if k == 0 else f"{name}@{k}" for k in range(n)]


def range_constraint(bits: list[str], size: int) -> str:
    """SLUGS' own range formula ``u < size`` over ``bits`` (as its compiler writes it)."""
    text = "0"
    for k, b in enumerate(bits):
        text = ("| ! " if (size >> k) & 1 else "& ! ") + b + " " + text
    return text


class Circuit:
    """The ``$`` buffer of one formula line."""

    def __init__(self, names: Mapping[str, str], domains: Mapping[str, Domain]) -> None:
        self.names = names
        self.domains = domains
        self.elements: list[str] = []
        self._hash: dict[str, Sig] = {}
        self._memo: dict[int, Sig] = {}

    # -- gates ------------------------------------------------------------------------------------

    def _gate(self, text: str) -> Sig:
        hit = self._hash.get(text)
        if hit is None:
            self.elements.append(text)
            hit = self._hash[text] = f"? {len(self.elements) - 1}"
        return hit

    def not_(self, a: Sig) -> Sig:
        if a == "1":
            return "0"
        if a == "0":
            return "1"
        return a[2:] if a.startswith("! ") else "! " + a

    def and_(self, a: Sig, b: Sig) -> Sig:
        if a == "0" or b == "0":
            return "0"
        if a == "1":
            return b
        if b == "1" or a == b:
            return a
        if a > b:
            a, b = b, a
        return self._gate(f"& {a} {b}")

    def or_(self, a: Sig, b: Sig) -> Sig:
        if a == "1" or b == "1":
            return "1"
        if a == "0":
            return b
        if b == "0" or a == b:
            return a
        if a > b:
            a, b = b, a
        return self._gate(f"| {a} {b}")

    def xor(self, a: Sig, b: Sig) -> Sig:
        if a == "0":
            return b
        if b == "0":
            return a
        if a == "1":
            return self.not_(b)
        if b == "1":
            return self.not_(a)
        if a == b:
            return "0"
        if a > b:
            a, b = b, a
        return self._gate(f"^ {a} {b}")

    # -- words ------------------------------------------------------------------------------------

    def var_word(self, name: str, primed: bool) -> Word:
        lo, hi = int_range(self.domains[name])
        tick = "'" if primed else ""
        return [b + tick for b in bit_names(self.names[name], lo, hi)]

    @staticmethod
    def const_word(value: int) -> Word:
        return ["1" if (value >> k) & 1 else "0" for k in range(value.bit_length())]

    def add(self, a: Word, b: Word) -> Word:
        """``a + b`` exactly: a word one bit longer than the longer operand (then trimmed)."""
        width = max(len(a), len(b))
        a, b = a + ["0"] * (width - len(a)), b + ["0"] * (width - len(b))
        out, carry = [], "0"
        for x, y in zip(a, b, strict=True):
            t = self.xor(x, y)
            out.append(self.xor(t, carry))
            carry = self.or_(self.and_(x, y), self.and_(t, carry))
        out.append(carry)
        while out and out[-1] == "0":
            out.pop()
        return out

    def times(self, word: Word, c: int) -> Word:
        """``c · word`` for a constant c ≥ 1, by shift-and-add."""
        total: Word = []
        for k in range(c.bit_length()):
            if (c >> k) & 1:
                total = self.add(total, ["0"] * k + word)
        return total

    def less(self, a: Word, b: Word, or_equal: bool) -> Sig:
        """``a < b`` (or ``a ≤ b``) on unsigned words."""
        width = max(len(a), len(b))
        a, b = a + ["0"] * (width - len(a)), b + ["0"] * (width - len(b))
        lt = "1" if or_equal else "0"
        for x, y in zip(a, b, strict=True):
            lt = self.or_(self.and_(self.not_(x), y), self.and_(self.not_(self.xor(x, y)), lt))
        return lt

    def equal(self, a: Word, b: Word) -> Sig:
        width = max(len(a), len(b))
        a, b = a + ["0"] * (width - len(a)), b + ["0"] * (width - len(b))
        eq = "1"
        for x, y in zip(a, b, strict=True):
            eq = self.and_(eq, self.not_(self.xor(x, y)))
        return eq

    # -- formulas ---------------------------------------------------------------------------------

    def compare(self, e: BCompare) -> Sig:
        k = e.const
        pos: Word = []
        neg: Word = []
        for name, primed, c in e.terms:
            lo, _ = int_range(self.domains[name])
            k += c * lo
            term = self.times(self.var_word(name, primed), abs(c))
            if c > 0:
                pos = self.add(pos, term)
            else:
                neg = self.add(neg, term)
        if k > 0:
            pos = self.add(pos, self.const_word(k))
        elif k < 0:
            neg = self.add(neg, self.const_word(-k))
        op = e.op
        if op == "=":
            return self.equal(pos, neg)
        if op == "!=":
            return self.not_(self.equal(pos, neg))
        if op in ("<", "<="):
            return self.less(pos, neg, op == "<=")
        return self.less(neg, pos, op == ">=")

    def formula(self, root: BExpr) -> Sig:
        """The signal of ``root``; shared lowered nodes are built once."""
        binary: dict[str, Callable[[Sig, Sig], Sig]] = {
            "->": lambda a, b: self.or_(self.not_(a), b),
            "<->": lambda a, b: self.not_(self.xor(a, b)),
            "^": self.xor,
        }
        memo = self._memo
        for node in postorder(root):
            if isinstance(node, BConst):
                sig = "1" if node.value else "0"
            elif isinstance(node, BVar):
                sig = self.names[node.name] + ("'" if node.primed else "")
            elif isinstance(node, BBit):
                sig = self.var_word(node.name, node.primed)[node.k]
            elif isinstance(node, BNot):
                sig = self.not_(memo[id(node.arg)])
            elif isinstance(node, BAnd):
                sig = "1"
                for a in node.args:
                    sig = self.and_(sig, memo[id(a)])
            elif isinstance(node, BOr):
                sig = "0"
                for a in node.args:
                    sig = self.or_(sig, memo[id(a)])
            elif isinstance(node, BBinary):
                sig = binary[node.op](memo[id(node.lhs)], memo[id(node.rhs)])
            else:
                sig = self.compare(node)
            memo[id(node)] = sig
        return memo[id(root)]

    def line(self, root: BExpr) -> str:
        """The slugsin line of formula ``root``: ``$ n e0 … e(n−1)`` or a single signal."""
        sig = self.formula(root)
        if not self.elements:
            return sig
        if sig != f"? {len(self.elements) - 1}":
            self.elements.append(sig)
        return f"$ {len(self.elements)} " + " ".join(self.elements)


def is_integer(domain: Domain) -> bool:
    return not isinstance(domain, BoolDomain)
