"""Bit-vector arithmetic over BDDs: exact integer terms for the encoder.

A term is a :class:`BitVec`: two's-complement bits (least significant first) together with the
interval ``[lo, hi]`` its value is known to lie in.  Widths are chosen from the intervals, so
addition and subtraction never overflow: arithmetic is exact, as the Game IR requires.
Comparisons subtract and test the sign and zero bits; comparisons against constants and
equalities of aligned variables take direct paths (cubes, bitwise equivalences).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from stride.compiler.bdd.protocol import Function, Manager


def width_for(lo: int, hi: int) -> int:
    """Two's-complement width that holds every integer of ``[lo, hi]``."""
    w = 1
    while not (-(1 << (w - 1)) <= lo and hi <= (1 << (w - 1)) - 1):
        w += 1
    return w


@dataclass(frozen=True)
class BitVec:
    bits: tuple[Function, ...]
    lo: int
    hi: int

    @property
    def width(self) -> int:
        return len(self.bits)


def constant(mgr: Manager, value: int) -> BitVec:
    w = width_for(value, value)
    bits = tuple(mgr.true if (value >> k) & 1 else mgr.false for k in range(w))
    return BitVec(bits, value, value)


def unsigned(mgr: Manager, bits: Sequence[Function], lo: int, hi: int) -> BitVec:
    """``lo + Σ 2^k·bits[k]``, known to lie in ``[lo, hi]`` (offset binary, as SLUGS encodes)."""
    raw = BitVec((*bits, mgr.false), 0, (1 << len(bits)) - 1)
    if lo == 0:
        return BitVec(raw.bits, 0, min(hi, raw.hi)) if hi >= 0 else raw
    shifted = add(mgr, raw, constant(mgr, lo))
    return BitVec(shifted.bits, lo, hi)


def extend(mgr: Manager, v: BitVec, width: int) -> tuple[Function, ...]:
    if width <= v.width:
        return v.bits[:width]
    return v.bits + (v.bits[-1],) * (width - v.width)


def add(mgr: Manager, a: BitVec, b: BitVec) -> BitVec:
    """Ripple-carry addition at a width that cannot overflow."""
    lo, hi = a.lo + b.lo, a.hi + b.hi
    w = max(width_for(lo, hi), a.width, b.width)
    xa, xb = extend(mgr, a, w), extend(mgr, b, w)
    carry = mgr.false
    out = []
    for x, y in zip(xa, xb, strict=True):
        out.append(x ^ y ^ carry)
        carry = (x & y) | (carry & (x ^ y))
    return _trim(BitVec(tuple(out), lo, hi))


def negate(mgr: Manager, a: BitVec) -> BitVec:
    lo, hi = -a.hi, -a.lo
    w = max(width_for(lo, hi), a.width)
    xa = extend(mgr, a, w)
    carry = mgr.true
    out = []
    for x in xa:
        nx = ~x
        out.append(nx ^ carry)
        carry = nx & carry
    return _trim(BitVec(tuple(out), lo, hi))


def sub(mgr: Manager, a: BitVec, b: BitVec) -> BitVec:
    return add(mgr, a, negate(mgr, b))


def _trim(v: BitVec) -> BitVec:
    w = width_for(v.lo, v.hi)
    return BitVec(v.bits[:w], v.lo, v.hi) if w < v.width else v


def ite(mgr: Manager, cond: Function, a: BitVec, b: BitVec) -> BitVec:
    lo, hi = min(a.lo, b.lo), max(a.hi, b.hi)
    w = max(width_for(lo, hi), a.width, b.width)
    xa, xb = extend(mgr, a, w), extend(mgr, b, w)
    return BitVec(tuple(mgr.ite(cond, x, y) for x, y in zip(xa, xb, strict=True)), lo, hi)


def equal(mgr: Manager, a: BitVec, b: BitVec) -> Function:
    if a.hi < b.lo or b.hi < a.lo:
        return mgr.false
    w = max(a.width, b.width)
    xa, xb = extend(mgr, a, w), extend(mgr, b, w)
    result = mgr.true
    for x, y in zip(xa, xb, strict=True):
        result = result & ~(x ^ y)
    return result


def less(mgr: Manager, a: BitVec, b: BitVec) -> Function:
    """a < b, exactly: the sign bit of a − b at a width where the difference cannot overflow."""
    if a.hi < b.lo:
        return mgr.true
    if a.lo >= b.hi:
        return mgr.false
    d = sub(mgr, a, b)
    return d.bits[-1]


# ---------------------------------------------------------------------------------------------
# Direct paths on the raw (offset-binary) bits of one variable.


def unsigned_equals_const(mgr: Manager, bits: Sequence[Function], value: int) -> Function:
    """Σ 2^k·bits[k] = value."""
    if value < 0 or value >= (1 << len(bits)):
        return mgr.false
    result = mgr.true
    for k in reversed(range(len(bits))):
        result = result & (bits[k] if (value >> k) & 1 else ~bits[k])
    return result


def unsigned_less_const(mgr: Manager, bits: Sequence[Function], value: int) -> Function:
    """Σ 2^k·bits[k] < value, built from the least significant bit up."""
    if value <= 0:
        return mgr.false
    if value >= (1 << len(bits)):
        return mgr.true
    # lt_k: the low k bits, as a number, are below the low k bits of value
    lt = mgr.false
    for k in range(len(bits)):
        if (value >> k) & 1:
            lt = ~bits[k] | lt
        else:
            lt = ~bits[k] & lt
    return lt
