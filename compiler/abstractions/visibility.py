"""The visibility function vis(l_r,c, l_o) of the belief abstraction (thesis §3.4.1).

``vis(r, o)`` is True iff the obstacle cell ``o`` is in the visible range of the robot cell
``r``: both are free cells, ``o`` is within the sensing range of ``r`` and the line of sight
between them is not occluded by a wall.  The authors' implementation used a radius of 4 cells
with line-of-sight occlusion (benchmarks/README.md); the exact rule below is ours.

**Range.**  With ``(dx, dy)`` the column and row offsets from ``r`` to ``o``:

    euclidean   dx² + dy² ≤ R²      (the default: a disc of radius R cells, the authors' radius)
    chebyshev   max(|dx|, |dy|) ≤ R (a (2R+1)×(2R+1) square)
    manhattan   |dx| + |dy| ≤ R     (a diamond)

**Line of sight.**  The sight line is the segment between the two cell *centres*.  It is
blocked iff its relative interior meets the interior of a wall cell: the cells it passes through
are enumerated exactly (an integer supercover walk, no floating point), and none of those strictly
between ``r`` and ``o`` may be a wall.  Since centres lie at half-integer coordinates, the segment
never runs along a cell edge; the only degenerate case is a segment passing *exactly through a
grid corner* (every diagonal |dx| = |dy|, and e.g. offset (3, 1), which passes through the corner
shared by the cells at offsets (1, 0) and (2, 1)).  At such a corner the segment crosses from one
cell to the diagonally opposite one and only touches the two *side* cells at a point.  The
``corner`` parameter decides:

    "permissive"  blocked only if both side cells are walls (a diagonal gap between two walls
                  blocks; a single wall corner, touched at one point, does not) — the default;
    "strict"      blocked if either side cell is a wall (never see past a wall's corner).

The default (Euclidean, R = 4, permissive) is, of the 18 variants tried (three metrics, two
corner rules, R = 3, 4, 5), the one that best reproduces the authors' relation read back from
their CDC navigation specification: it agrees on 1924 of the 1936
(robot cell, obstacle cell) pairs that specification decides; the 12 others are all exact-corner
sight lines, where their relation is not even symmetric (tests/test_visibility.py checks this).
"strict" is the conservative choice for a sensor that must not see round corners.  Both rules
are symmetric — the walk from ``o`` to ``r`` meets the same cells and corners — so the table is
a symmetric matrix, with ``vis[c, c]`` True for every free cell.

The table is computed once per world: ``vis[robot_cell, obstacle_cell]`` over cell indices
``row × columns + column`` (l0 the north-west cell, as in ``stride.dsl.world``).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt

Metric = Literal["euclidean", "chebyshev", "manhattan"]
Corner = Literal["strict", "permissive"]
METRICS: tuple[Metric, ...] = ("euclidean", "chebyshev", "manhattan")
CORNERS: tuple[Corner, ...] = ("strict", "permissive")

DEFAULT_RANGE = 4
"""Sensing range in cells (the authors' visibility radius, benchmarks/README.md)."""

BoolGrid = npt.NDArray[np.bool_]


def wall_array(grid: Sequence[str] | BoolGrid, wall_chars: str = "#") -> BoolGrid:
    """A plain map as a ``rows × cols`` bool array, True at walls.

    Accepts a list of equal-length strings (a character in ``wall_chars`` is a wall, anything
    else free — the map rows of a ``stride.dsl.world.Grid``: ``grid.chars``) or a 2-D bool array.
    """
    if isinstance(grid, np.ndarray):
        if grid.ndim != 2:
            raise ValueError(f"a wall array must be 2-D, got shape {grid.shape}")
        return grid.astype(bool)
    rows = list(grid)
    if not rows or any(len(r) != len(rows[0]) for r in rows):
        raise ValueError("a map must be a non-empty list of rows of equal length")
    return np.array([[ch in wall_chars for ch in r] for r in rows], dtype=bool)


def in_range(dx: int, dy: int, radius: int, metric: Metric) -> bool:
    """The range rule: offset (dx, dy) is within ``radius`` cells under ``metric``."""
    if metric == "euclidean":
        return dx * dx + dy * dy <= radius * radius
    if metric == "chebyshev":
        return max(abs(dx), abs(dy)) <= radius
    if metric == "manhattan":
        return abs(dx) + abs(dy) <= radius
    raise ValueError(f"unknown metric {metric!r}; expected one of {', '.join(METRICS)}")


@dataclass(frozen=True)
class Step:
    """One move of the supercover walk: into ``cell``; ``corner`` holds the two side cells
    (each (col, row)) when the move passes exactly through a grid vertex, else is empty."""

    cell: tuple[int, int]
    corner: tuple[tuple[int, int], ...] = ()


def sight_line(a: tuple[int, int], b: tuple[int, int]) -> Iterator[Step]:
    """The cells the segment from the centre of ``a`` to the centre of ``b`` enters, in order
    (cells are (col, row)); ``b`` is the last.

    Rule (exact, integer arithmetic): with n = |dx|, m = |dy|, the segment crosses its k-th
    vertical cell boundary at t = (2k − 1) / 2n and its j-th horizontal one at t = (2j − 1) / 2m;
    comparing (2k − 1)·m with (2j − 1)·n decides which comes first, and equality means the
    segment passes through the grid vertex where both boundaries meet: it then steps diagonally
    and reports the two side cells it only touches.
    """
    (x, y), (x1, y1) = a, b
    n, m = abs(x1 - x), abs(y1 - y)
    sx, sy = (1 if x1 > x else -1), (1 if y1 > y else -1)
    k = j = 1  # next vertical / horizontal boundary to cross
    while (x, y) != (x1, y1):
        tx = (2 * k - 1) * m if k <= n else None  # numerators over the common 2nm
        ty = (2 * j - 1) * n if j <= m else None
        if tx is not None and (ty is None or tx < ty):
            x += sx
            k += 1
            yield Step((x, y))
        elif ty is not None and (tx is None or ty < tx):
            y += sy
            j += 1
            yield Step((x, y))
        else:
            side = ((x + sx, y), (x, y + sy))
            x, y = x + sx, y + sy
            k += 1
            j += 1
            yield Step((x, y), side)


def line_of_sight(walls: BoolGrid, a: tuple[int, int], b: tuple[int, int],
                  corner: Corner = "permissive") -> bool:
    """True iff no wall occludes the centre-to-centre segment from ``a`` to ``b`` (cells as
    (col, row)): no cell strictly between them on :func:`sight_line` is a wall, and at every
    grid vertex the segment passes through, the side cells do not block under ``corner``
    (``permissive``: not both are walls; ``strict``: neither is)."""
    if corner not in CORNERS:
        raise ValueError(f"unknown corner rule {corner!r}; expected one of {', '.join(CORNERS)}")
    for step in sight_line(a, b):
        if step.corner:
            blocked = [bool(walls[r, c]) for c, r in step.corner]
            if (any(blocked) if corner == "strict" else all(blocked)):
                return False
        if step.cell != b and walls[step.cell[1], step.cell[0]]:
            return False
    return True


def visibility_table(grid: Sequence[str] | BoolGrid, radius: int = DEFAULT_RANGE,
                     metric: Metric = "euclidean", corner: Corner = "permissive") -> BoolGrid:
    """The table vis[robot_cell, obstacle_cell] (cell index = row × cols + col).

    vis[r, o] is True iff r and o are free, o is within ``radius`` of r under ``metric``
    (:func:`in_range`) and :func:`line_of_sight` holds between them.  Wall cells see nothing and
    are seen by nothing.  Each unordered pair is walked once and mirrored (the rule is
    symmetric).
    """
    if radius < 0:
        raise ValueError(f"the sensing range must be ≥ 0 cells, got {radius}")
    if metric not in METRICS:
        raise ValueError(f"unknown metric {metric!r}; expected one of {', '.join(METRICS)}")
    walls = wall_array(grid)
    rows, cols = walls.shape
    size = rows * cols
    vis = np.zeros((size, size), dtype=bool)
    free = [(c, r) for r in range(rows) for c in range(cols) if not walls[r, c]]
    for i, a in enumerate(free):
        ia = a[1] * cols + a[0]
        vis[ia, ia] = True
        for b in free[i + 1:]:
            if not in_range(b[0] - a[0], b[1] - a[1], radius, metric):
                continue
            if line_of_sight(walls, a, b, corner):
                ib = b[1] * cols + b[0]
                vis[ia, ib] = vis[ib, ia] = True
    return vis


def visible_cells(vis: BoolGrid, robot_cell: int) -> frozenset[int]:
    """The cells visible from ``robot_cell`` (a row of the table)."""
    return frozenset(int(i) for i in np.flatnonzero(vis[robot_cell]))
