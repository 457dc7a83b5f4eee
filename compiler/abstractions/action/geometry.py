"""The fine abstraction of one coarse cell (thesis §3.2, §3.6.1, Figure 3.1).

A coarse cell is split into a C × R fine grid (26 × 26 in the thesis); the waypoint l_r,f is a
fine cell (col, row) — column 0 at the west, row 0 at the north, as on the coarse map.  The fine
grid wraps like a torus (the authors' spec): a step across the east edge re-enters at the west
edge, and *that wrap is the crossing into the next coarse cell*, so one action-planner
controller runs through the whole mission without being restarted.

Headings: the ±22.5° heading changes of the keyframe library give 16 headings h ∈ 0..15,
h·22.5° clockwise from north (0 north, 4 east, 8 south, 12 west, as the authors' spec).  A step
of length d at heading h moves the waypoint by the rounded fine-cell vector

    (Δcol, Δrow) = (round(d/f_x · sin θ), round(−d/f_y · cos θ)),   θ = h · 22.5°,

one entry of a per-heading table; a one-cell waypoint shift forward/backward or to the side
moves by the rounded unit vector of the heading (or of the heading ± 90°).

b_safety keep-out (§3.3): a waypoint is kept at least b_safety from every side of the cell
whose neighbour may hold an obstacle; the band of a side is the cells whose centre is closer
than b_safety: col < k_x on the west (k_x = ⌈b_safety/f_x − ½⌉), col > C − 1 − k_x on the east,
likewise for rows.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

HEADINGS = 16
STEP_DEG = 22.5
SIDES = ("north", "east", "south", "west")
"""Coarse directions, as the navigation game's actions."""
CARDINAL = {"north": 0, "east": 4, "south": 8, "west": 12}
OPPOSITE = {"north": "south", "east": "west", "south": "north", "west": "east"}


def round_half_away(v: float) -> int:
    """Round to the nearest integer, halves away from zero (symmetric in the sign)."""
    return int(math.copysign(math.floor(abs(v) + 0.5), v))


def yaw_of(h: int) -> float:
    """World yaw (rad, 0 = east, counter-clockwise positive) of fine heading ``h``."""
    return math.radians(90.0 - STEP_DEG * h)


def unit(h: int) -> tuple[int, int]:
    """The one-fine-cell move (Δcol, Δrow) closest to heading ``h``."""
    t = math.radians(STEP_DEG * (h % HEADINGS))
    return round_half_away(math.sin(t)), round_half_away(-math.cos(t))


@dataclass(frozen=True)
class FineGrid:
    """One coarse cell as a fine grid: size, cell edge lengths (m) and the keep-out bands."""

    cols: int
    rows: int
    cell_size: float
    """The coarse cell's edge (m)."""
    b_safety: float

    @property
    def fx(self) -> float:
        return self.cell_size / self.cols

    @property
    def fy(self) -> float:
        return self.cell_size / self.rows

    @property
    def band_x(self) -> int:
        """Columns of the west (and east) keep-out band."""
        return max(0, math.ceil(self.b_safety / self.fx - 0.5 - 1e-9))

    @property
    def band_y(self) -> int:
        return max(0, math.ceil(self.b_safety / self.fy - 0.5 - 1e-9))

    def delta(self, h: int, d: float) -> tuple[int, int]:
        """Fine-cell move of a step of length ``d`` (m) at heading ``h``."""
        t = math.radians(STEP_DEG * (h % HEADINGS))
        return (round_half_away(d / self.fx * math.sin(t)),
                round_half_away(-d / self.fy * math.cos(t)))

    def in_band(self, side: str, col: int, row: int) -> bool:
        if side == "west":
            return col < self.band_x
        if side == "east":
            return col > self.cols - 1 - self.band_x
        if side == "north":
            return row < self.band_y
        return row > self.rows - 1 - self.band_y

    def crossing(self, col: int, row: int, col2: int, row2: int) -> str | None:
        """The side a move (col, row) → (col2, row2) on the torus wrapped through, if any
        (a wrap is a jump of more than half the grid)."""
        if col - col2 > self.cols // 2:
            return "east"
        if col2 - col > self.cols // 2:
            return "west"
        if row2 - row > self.rows // 2:
            return "north"
        if row - row2 > self.rows // 2:
            return "south"
        return None

    def wrap(self, col: int, row: int) -> tuple[int, int]:
        return col % self.cols, row % self.rows

    def centre(self, col: int, row: int) -> tuple[float, float]:
        """The fine cell's centre relative to the coarse cell's south-west corner (x east,
        y north, metres)."""
        return (col + 0.5) * self.fx, (self.rows - row - 0.5) * self.fy

    def cell_of(self, x: float, y: float) -> tuple[int, int]:
        """The fine cell holding the point (x, y) relative to the south-west corner (unwrapped:
        may lie outside 0..C−1 when the point is outside the coarse cell)."""
        return math.floor(x / self.fx), self.rows - 1 - math.floor(y / self.fy)
