"""Fine-cell terrain heights of the coarse cells (thesis §3.2: "the fine abstraction also
models the terrain height for each fine-level cell, allowing the action planner to choose the
correct step height Δz_foot").

Room cells are flat at their floor height (``'u': free(height 0.8 m)`` in the legend).  A run of
stairs cells (``'s': stairs(up 0.2 m)``, one tread rise) joins the floor west of the run to the
floor east of it: the m = |Δfloor| / rise risers are spread evenly over the run's fine columns.
A cell's *profile* is its column heights (integer millimetres) relative to the floor at its west
edge; ``east`` is the height at its east edge, so crossing east from profile p at column c into
profile q at column c′ changes the height by q[c′] + p.east − p[c] (and crossing west by
q[c′] − q.east − p[c]).  Stairs run east–west only: their north and south neighbours must be
walls, which the navigation game's "only east or west on stairs" rule then matches.
"""

from __future__ import annotations

from dataclasses import dataclass

from stride.dsl.diagnostics import Diagnostic, DiagnosticBag
from stride.dsl.world import Cell, Grid

FLAT = "flat"


@dataclass(frozen=True)
class Profile:
    name: str
    heights: tuple[int, ...]
    """Per fine column, millimetres above the floor at the cell's west edge."""

    @property
    def east(self) -> int:
        return self.heights[-1]

    def levels(self) -> dict[int, list[int]]:
        """height → the columns at that height."""
        out: dict[int, list[int]] = {}
        for c, h in enumerate(self.heights):
            out.setdefault(h, []).append(c)
        return out


@dataclass(frozen=True)
class Terrain:
    profiles: tuple[Profile, ...]
    by_cell: dict[Cell, str]
    """coarse cell → profile name (every non-wall cell)."""

    def profile(self, name: str) -> Profile:
        return next(p for p in self.profiles if p.name == name)

    def height(self, grid: Grid, cell: Cell, col: int) -> float:
        """Absolute ground height (m) at fine column ``col`` of ``cell``."""
        return self._base(grid, cell) + self.profile(self.by_cell[cell]).heights[col] / 1000.0

    def _base(self, grid: Grid, cell: Cell) -> float:
        c, r = cell
        west = c
        while west >= 0 and grid.kinds[r][west] == "stairs":
            west -= 1
        base = grid.level((west, r)) if west >= 0 else 0.0
        for k in range(west + 1, c):
            base += self.profile(self.by_cell[(k, r)]).east / 1000.0
        return base


def terrain_of(grid: Grid, fine_cols: int, bag: DiagnosticBag) -> Terrain:
    """The profiles of ``grid``'s cells; problems with stairs go to ``bag``."""
    profiles: dict[tuple[int, ...], str] = {tuple([0] * fine_cols): FLAT}
    by_cell: dict[Cell, str] = {}
    for c in grid.cells():
        if grid.kind(c) not in ("wall", "stairs"):
            by_cell[c] = FLAT
    for row in range(grid.rows):
        for first, last in grid.row_runs(row, "stairs"):
            _run(grid, row, list(range(first, last + 1)), fine_cols, bag, profiles, by_cell)
    named = tuple(Profile(n, h) for h, n in sorted(profiles.items(), key=lambda kv: kv[1]))
    return Terrain(tuple(sorted(named, key=lambda p: (p.name != FLAT, p.name))), by_cell)


def _run(grid: Grid, row: int, run: list[int], fine_cols: int, bag: DiagnosticBag,
         profiles: dict[tuple[int, ...], str], by_cell: dict[Cell, str]) -> None:
    span = grid.row_spans[row]
    west, east = run[0] - 1, run[-1] + 1
    for c in run:
        for r in (row - 1, row + 1):
            if 0 <= r < grid.rows and grid.kinds[r][c] != "wall":
                bag.add(Diagnostic.error(
                    f"the stairs at {grid.describe((c, row))} can be entered from "
                    f"{grid.describe((c, r))}", span,
                    hint="stairs run east–west: put walls north and south of them"))
                return
    if west < 0 or east >= grid.cols or "wall" in (grid.kinds[row][west], grid.kinds[row][east]):
        bag.add(Diagnostic.error(
            f"the stairs at {grid.describe((run[0], row))} need a floor cell at both ends "
            "(west and east)", span, hint="stairs join the floor west of them to the floor east"))
        return
    rise = grid.level((run[0], row))
    lo, hi = grid.level((west, row)), grid.level((east, row))
    if rise <= 0.0:
        bag.add(Diagnostic.error(f"the stairs at {grid.describe((run[0], row))} need a "
                                 "positive tread rise", span,
                                 hint="write the legend entry as 'stairs(up 0.2 m)'"))
        return
    m = round(abs(hi - lo) / rise)
    if m < 1 or abs(m * rise - abs(hi - lo)) > 1e-6:
        bag.add(Diagnostic.error(
            f"the stairs at {grid.describe((run[0], row))} rise {rise:g} m per tread but the "
            f"floors at their ends differ by {abs(hi - lo):g} m", span,
            hint="give the rooms floor heights a whole number of treads apart, e.g. "
                 "'u': free(height 0.8 m) with stairs(up 0.2 m)"))
        return
    sign = 1 if hi > lo else -1
    total = len(run) * fine_cols
    risers = [round(k * total / (m + 1)) for k in range(1, m + 1)]
    mm = round(rise * 1000)

    def height(g: int) -> int:
        return sign * mm * sum(1 for r in risers if g >= r)

    for i, c in enumerate(run):
        base = height(i * fine_cols - 1) if i else 0
        prof = tuple(height(i * fine_cols + k) - base for k in range(fine_cols))
        name = profiles.setdefault(prof, f"stairs{len(profiles) - 1}")
        by_cell[(c, row)] = name
