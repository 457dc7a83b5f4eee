"""The step height Δz_foot of an action from the fine terrain (thesis §3.2: "the fine abstraction
also models the terrain height for each fine-level cell, allowing the action planner to choose
the correct step height Δz_foot").

Written as a guarantee on the *choice* of the action a_HL = (step′, turn′, dz′), made at the
waypoint x′ in a cell of terrain profile p = terrain′ with heading′: the step will land at
column x″ = x′ + Δcol(heading′ + Δh(turn′), step′) + the outcome's shift, for *every* outcome
the environment may pick (:func:`.motion.outcomes`), and dz′ must equal the height difference
of every such landing — so no foot lands on a tread edge, whatever the outcome.  A landing
across the east edge is in the next cell, whose profile q the environment reveals at the
crossing (any profile: height q[x″ − C] + p.east − p[x′]); across the west edge q[x″ + C] −
q.east − p[x′].  A column where the outcomes disagree admits no step height, so the action is
not taken there.  A step that may cross the north or south edge (stairs have walls there)
must be flat: for a non-flat step height, every landing row y′ + Δrow stays inside the grid.

The table is precomputed per (profile, set of column offsets of the outcomes) and written as
"terrain′ = p ∧ the action is one with these offsets ⇒ ⋁ dz′ = Δz ∧ x′ ∈ the columns where
every landing rises by Δz" — it mentions only next-state variables.
"""

from __future__ import annotations

from collections.abc import Callable

from stride.compiler import ir
from stride.compiler.abstractions.action.geometry import HEADINGS
from stride.compiler.abstractions.action.motion import outcomes
from stride.compiler.abstractions.action.terrain import Profile
from stride.dsl.world import runs

Action = tuple[str, str, int]
"""(step′, turn′, heading′) of a chosen action."""


def landing_offsets(delta: Callable[[int, str], tuple[int, int]],
                    shift: Callable[[int, str, str], tuple[int, int]], step: str, dh: int,
                    h: int, axis: int = 0, straight: bool = False) -> tuple[int, ...]:
    """The column (``axis`` 0) or row (1) offsets of the landing of a step of length ``step``
    turning by ``dh`` from heading ``h``, over its outcomes (sorted, distinct; ``straight``:
    lateral corrections on straight steps too)."""
    h2 = (h + dh) % HEADINGS
    d = delta(h2, step)[axis]
    return tuple(sorted({d + shift(h2, t, lat)[axis]
                         for t, lat in outcomes(dh, h2, straight)}))


def allowed_heights(p: Profile, profiles: tuple[Profile, ...], offsets: tuple[int, ...],
                    col: int) -> int | None:
    """The one step height (mm) every landing at ``offsets`` from column ``col`` of profile
    ``p`` has, or ``None`` when the landings differ."""
    cols = len(p.heights)
    seen: set[int] = set()
    for d in offsets:
        c2 = col + d
        if 0 <= c2 < cols:
            seen.add(p.heights[c2] - p.heights[col])
        elif c2 >= cols:
            seen |= {q.heights[c2 - cols] + p.east - p.heights[col] for q in profiles}
        else:
            seen |= {q.heights[c2 + cols] - q.east - p.heights[col] for q in profiles}
    return seen.pop() if len(seen) == 1 else None


def cols_in(var: ir.Expr, cols: list[int]) -> ir.Expr:
    return ir.disj([ir.Compare("=", var, ir.Const(a)) if a == b else
                    ir.And((ir.Compare(">=", var, ir.Const(a)),
                            ir.Compare("<=", var, ir.Const(b))))
                    for a, b in runs(cols)])


def height_table(profiles: tuple[Profile, ...], heights: tuple[tuple[str, int], ...],
                 actions: dict[tuple[int, ...], list[Action]], staired: bool
                 ) -> list[tuple[ir.Expr, str]]:
    """The guarantees (formula, label) of the step heights: per profile and offset set."""
    out: list[tuple[ir.Expr, str]] = []
    by_mm = {mm: name for name, mm in heights}
    x2 = ir.Var("x", True)
    for p in profiles:
        ncols = len(p.heights)
        for offsets, acts in actions.items():
            chosen = ir.disj([ir.conj([ir.eq("step", s, True), ir.eq("turn", t, True),
                                       ir.Compare("=", ir.Var("heading", True), ir.Const(h))])
                              for s, t, h in acts])
            if staired:
                chosen = ir.And((ir.eq("terrain", p.name, True), chosen))
            where: dict[int, list[int]] = {}
            for c in range(ncols):
                mm = allowed_heights(p, profiles, offsets, c)
                if mm is not None and mm in by_mm:
                    where.setdefault(mm, []).append(c)
            options = [ir.eq("dz", by_mm[mm], True) if len(cs) == ncols else
                       ir.And((ir.eq("dz", by_mm[mm], True), cols_in(x2, cs)))
                       for mm, cs in sorted(where.items())]
            out.append((ir.Implies(chosen, ir.disj(options)),
                        f"on {p.name} ground a step landing {list(offsets)} columns ahead has "
                        "the height difference of every landing as its step height"))
    return out


def inside_rows(rows: int, flat: str, actions: dict[tuple[int, ...], list[Action]]
                ) -> list[tuple[ir.Expr, str]]:
    """A non-flat step lands inside the grid's rows on every outcome (no north or south
    crossing), per set of row offsets."""
    out: list[tuple[ir.Expr, str]] = []
    y2 = ir.Var("y", True)
    for offsets, acts in actions.items():
        lo, hi = max(0, -min(offsets)), rows - 1 - max(0, max(offsets))
        if lo == 0 and hi == rows - 1:
            continue
        chosen = ir.disj([ir.conj([ir.eq("step", s, True), ir.eq("turn", t, True),
                                   ir.Compare("=", ir.Var("heading", True), ir.Const(h))])
                          for s, t, h in acts])
        out.append((ir.Implies(ir.And((chosen, ir.Not(ir.eq("dz", flat, True)))),
                               cols_in(y2, list(range(lo, hi + 1)))),
                    f"a step landing {list(offsets)} rows ahead crosses no north or south edge "
                    "unless it is flat (stairs run east–west)"))
    return out
