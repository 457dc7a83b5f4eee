"""The coarse grid of a world: the map, its legend and cell references (thesis §3.1, ch. 4).

Cells are numbered in reading order, ``l0`` the north-west cell (thesis ch. 4: index = row ×
columns + column), or named ``(col, row)`` with column 0 at the west and row 0 at the north.
Each map row remembers the source line it was written on, so a conjunct about a row of walls can
point at it, and a diagnostic about a cell can show the map around it.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

from stride.dsl.diagnostics import Span

KINDS = ("wall", "free", "door", "uncertain", "stairs")
"""Legend kinds: ``wall`` (static obstacle), ``free``, ``door`` (resolvable by push, §4.4.1),
``uncertain`` (traversability sensed at runtime, §4.4.2), ``stairs`` (east/west moves only)."""

DEFAULT_LEGEND = {"#": "wall", ".": "free"}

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
