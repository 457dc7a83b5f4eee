"""Executing one action on the fine grid (thesis §3.2, Fig. 3.7): the waypoint's move as a
precomputed delta table, and the crossing flags it sets.

The move of a step is (Δcol, Δrow) = Δ(heading′, step) + shift(heading′, outcome) — the
per-heading table of :mod:`.geometry` plus the environment's nondeterministic outcome: t_nd
forward/backward (one fine cell along the heading, on straight steps) or a lateral waypoint
correction (one cell across it, on the step that completes a turn, §3.6.2).  Given the outcome
the two axes move independently, so the table is written per axis and per *delta value*: one
conjunct "every (step, heading′, outcome) whose entry moves the waypoint by d columns ⇒
x′ = x + d on the torus", so that the column update mentions only {x, x′, wrap_x′} below the
discrete variables, and the row update only {y, y′, wrap_y′}.

*Crossing flags.*  The fine grid wraps like a torus and a wrap is the crossing into the
neighbouring coarse cell; the environment's move says which side it wrapped through in
``wrap_x′ ∈ {none, east, west}`` and ``wrap_y′ ∈ {none, north, south}``, set by the same
conjuncts that move the waypoint (the branch of the modular addition that wraps).  Everything
else that speaks of crossings — the requests, the entry side, the terrain, the keep-out
exceptions, the goal — reads these flags instead of comparing x with x′, so that no guarantee and
no goal couples the current waypoint with the next (measured: that coupling made every
controllable-predecessor step relate x to x′ and y to y′ at once).
"""

from __future__ import annotations

from collections.abc import Callable

from stride.compiler import ir
from stride.compiler.abstractions.action.geometry import CARDINAL, HEADINGS

T_ND = ("nominal", "forward", "backward")
LATERAL = ("none", "left", "right")
OUTCOMES = (("nominal", "none"), ("forward", "none"), ("backward", "none"),
            ("nominal", "left"), ("nominal", "right"))
WRAP_X = ("none", "east", "west")
WRAP_Y = ("none", "north", "south")
AXES = (("x", "wrap_x", "east", "west"), ("y", "wrap_y", "south", "north"))
"""Per axis: coordinate, crossing flag, the side a positive wrap goes through, the negative."""


def outcomes(dh: int, h2: int, straight: bool = False) -> tuple[tuple[str, str], ...]:
    """The outcomes (t_nd, lateral) of a step that turns by ``dh`` and ends at heading ``h2``:
    nominal always; forward/backward on straight steps (eq. 3.3's sagittal recovery); a lateral
    correction on the step that completes a turn (ends at a cardinal heading), and with
    ``straight`` (``corrections straight``) on a straight step at a cardinal heading too."""
    if dh == 0 and straight and h2 in CARDINAL.values():
        return OUTCOMES
    if dh == 0:
        return OUTCOMES[:3]
    if h2 in CARDINAL.values():
        return (OUTCOMES[0], *OUTCOMES[3:])
    return OUTCOMES[:1]


def _v(name: str, primed: bool = False) -> ir.Var:
    return ir.Var(name, primed)


def _c(value: ir.Value) -> ir.Const:
    return ir.Const(value)


def torus_move(coord: str, flag: str, d: int, size: int, pos_side: str, neg_side: str
               ) -> ir.Expr:
    """coord′ = (coord + d) mod size, and flag′ names the side the move wrapped through."""
    cur, nxt = _v(coord), _v(coord, True)
    if d == 0:
        return ir.And((ir.Compare("=", nxt, cur), ir.eq(flag, "none", True)))
    if d > 0:
        return ir.Or((
            ir.conj([ir.Compare("<=", cur, _c(size - 1 - d)),
                     ir.Compare("=", nxt, ir.Add(cur, _c(d))), ir.eq(flag, "none", True)]),
            ir.conj([ir.Compare(">=", cur, _c(size - d)),
                     ir.Compare("=", ir.Add(nxt, _c(size - d)), cur),
                     ir.eq(flag, pos_side, True)])))
    k = -d
    return ir.Or((
        ir.conj([ir.Compare(">=", cur, _c(k)), ir.Compare("=", ir.Add(nxt, _c(k)), cur),
                 ir.eq(flag, "none", True)]),
        ir.conj([ir.Compare("<", cur, _c(k)), ir.Compare("=", nxt, ir.Add(cur, _c(size - k))),
                 ir.eq(flag, neg_side, True)])))


Delta = Callable[[int, str, str, str], tuple[int, int]]
"""(heading′, step, t_nd′, lateral′) → the waypoint's (Δcol, Δrow)."""


def delta_table(steps: tuple[str, ...], delta: Delta) -> list[dict[int, list[tuple[str, int, str,
                                                                                    str]]]]:
    """Per axis (columns, rows): delta value → the (step, heading′, t_nd′, lateral′) entries
    that move the waypoint by it, in a fixed order."""
    table: list[dict[int, list[tuple[str, int, str, str]]]] = [{}, {}]
    for s in steps:
        for h in range(HEADINGS):
            for t, lat in OUTCOMES:
                move = delta(h, s, t, lat)
                for axis in (0, 1):
                    table[axis].setdefault(move[axis], []).append((s, h, t, lat))
    return [dict(sorted(t.items())) for t in table]


def entries_formula(entries: list[tuple[str, int, str, str]]) -> ir.Expr:
    """⋁ step = s ∧ heading′ = h ∧ t_nd′ = t ∧ lateral′ = l over ``entries``, grouped by
    (step, outcome) with the headings as one disjunction."""
    groups: dict[tuple[str, str, str], list[int]] = {}
    for s, h, t, lat in entries:
        groups.setdefault((s, t, lat), []).append(h)
    return ir.disj([ir.conj([
        ir.eq("step", s), ir.eq("t_nd", t, True), ir.eq("lateral", lat, True),
        ir.disj([ir.Compare("=", _v("heading", True), _c(h)) for h in hs])])
        for (s, t, lat), hs in groups.items()])
