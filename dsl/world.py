"""The coarse grid of a world: the map, its legend and cell references (thesis §3.1, ch. 4).

Cells are numbered in reading order, ``l0`` the north-west cell (thesis ch. 4: index = row ×
columns + column), or named ``(col, row)`` with column 0 at the west and row 0 at the north.
Each map row remembers the source line it was written on, so a conjunct about a row of walls can
point at it, and a diagnostic about a cell can show the map around it.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass

from stride.dsl.diagnostics import Span

KINDS = ("wall", "free", "door", "uncertain", "stairs")
"""Legend kinds: ``wall`` (static obstacle), ``free``, ``door`` (resolvable by push, §4.4.1),
``uncertain`` (traversability sensed at runtime, §4.4.2), ``stairs`` (east/west moves only)."""

DEFAULT_LEGEND = {"#": "wall", ".": "free"}


def runs(values: Iterable[int]) -> list[tuple[int, int]]:
    """Sorted integers grouped into runs of consecutive values, as (first, last) pairs: the
    columns of a row as few range tests as possible."""
    out: list[tuple[int, int]] = []
    for v in values:
        if out and out[-1][1] == v - 1:
            out[-1] = (out[-1][0], v)
        else:
            out.append((v, v))
    return out

Cell = tuple[int, int]
"""(col, row)."""


@dataclass(frozen=True)
class Grid:
    name: str
    cols: int
    rows: int
    kinds: tuple[tuple[str, ...], ...]
    """kinds[row][col]: a legend kind."""
    chars: tuple[str, ...]
    """The map rows as written."""
    row_spans: tuple[Span, ...]
    """The source span of every map row."""
    cell_size: float | None = None
    """Coarse cell edge in metres, when given."""
    levels: tuple[tuple[float, ...], ...] | None = None
    """levels[row][col]: the legend's length for the cell's character, 0 when it has none: the
    floor height of a room cell (``'u': free(height 0.8 m)``) or the rise of one tread of a
    stairs cell (``'s': stairs(up 0.2 m)``)."""
    fine: tuple[int, int] | None = None
    """The fine grid of one coarse cell (``fine C x R``), for the action planner (§3.2)."""

    def level(self, cell: Cell) -> float:
        return self.levels[cell[1]][cell[0]] if self.levels is not None else 0.0

    def ground(self, cell: Cell) -> float:
        """Ground height (m) at the centre of ``cell``: a room cell's floor height; on a run of
        stairs cells (east–west) the height rises linearly from the floor west of the run to the
        floor east of it (thesis ch. 3 world: two rooms at different heights joined by stairs).
        """
        if self.kind(cell) != "stairs":
            return self.level(cell)
        col, row = cell
        west = col
        while west >= 0 and self.kinds[row][west] == "stairs":
            west -= 1
        east = col
        while east < self.cols and self.kinds[row][east] == "stairs":
            east += 1
        lo = self.level((west, row)) if west >= 0 else 0.0
        hi = self.level((east, row)) if east < self.cols else lo
        run = east - west - 1
        return lo + (hi - lo) * (col - west - 0.5) / run

    def index(self, cell: Cell) -> int:
        return cell[1] * self.cols + cell[0]

    def cell_of(self, index: int) -> Cell:
        return index % self.cols, index // self.cols

    def contains(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.cols and 0 <= cell[1] < self.rows

    def kind(self, cell: Cell) -> str:
        return self.kinds[cell[1]][cell[0]]

    def cells(self, kind: str | None = None) -> Iterator[Cell]:
        for r in range(self.rows):
            for c in range(self.cols):
                if kind is None or self.kinds[r][c] == kind:
                    yield c, r

    def row_cells(self, row: int, kind: str) -> list[int]:
        """Columns of ``row`` holding ``kind``."""
        return [c for c in range(self.cols) if self.kinds[row][c] == kind]

    def row_runs(self, row: int, kind: str) -> list[tuple[int, int]]:
        """The east–west runs of ``kind`` in ``row``, as (first, last) columns."""
        return runs(self.row_cells(row, kind))

    def excerpt(self, cell: Cell, radius: int = 2) -> str:
        """The map around ``cell`` with the cell marked ``@`` (shown in diagnostics)."""
        c0, r0 = cell
        lines = []
        for r in range(max(0, r0 - radius), min(self.rows, r0 + radius + 1)):
            row = "".join(
                "@" if (c, r) == (c0, r0) else self.chars[r][c]
                for c in range(max(0, c0 - radius - 2), min(self.cols, c0 + radius + 3)))
            lines.append(f"row {r}: {row}")
        if not self.contains(cell):
            return f"the map is {self.cols} columns × {self.rows} rows"
        return "map around it (@ marks the cell): " + " | ".join(lines)

    def describe(self, cell: Cell) -> str:
        return f"({cell[0]}, {cell[1]}) = l{self.index(cell)}"
