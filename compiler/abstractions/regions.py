"""Belief regions R_b of the belief abstraction (thesis §3.4.1).

The free cells of the coarse grid are partitioned into belief regions; a belief state is a
non-empty set of regions (an element of P(R_b)).  Regions are sets of cell indices
``row × cols + col`` (l0 the north-west cell).  Two ways to obtain them:

* :func:`validate_partition` checks an explicit partition written by the user (the authors'
  ``cdc_map_belief`` used {55}, {44, 56, 57, 58, 70, 71} and the rest); :func:`with_rest` adds
  "the rest" as a last region.
* :func:`auto_regions` (the mission's ``auto N``) builds N regions with the heuristic below.

**The auto heuristic.**  §3.4.1 advises smaller regions around the static obstacles that block
the robot's view, since a small region there lets the planner rule out an obstacle right behind
a wall.  With vis the visibility table (``visibility.py``):

1. *Occlusion score* occ(c) of a free cell c: the number of free cells r within sensing range of
   c (the range rule of ``visibility.in_range``) from which c is *not* visible — how often c
   is hidden behind a wall from nearby.  The cell's *weight* is w(c) = 1 + occ(c).
2. *Seeds*: one per connected component of the free cells first (so every component gets a
   region), the rest by weighted farthest-point sampling: the next seed maximises
   d(c) · w(c), with d(c) the 4-neighbour BFS distance from c to the nearest seed so far.  The
   first seed of a component maximises w(c).  Ties go to the lowest cell index.
3. *Balanced growth*: repeatedly, the region with the least total weight that still has an
   unassigned 4-neighbour takes one: the neighbour nearest (BFS distance) to its seed, lowest
   index on ties; region ties go to the lowest region index.  Balancing *weight*, not size,
   makes regions near occluding walls hold fewer cells.

Every region is grown through 4-adjacency from its seed, so each is connected; every free cell
is reached (each component holds a seed); the whole procedure has no randomness and breaks every
tie by index, so it is deterministic.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Sequence

import numpy as np
from stride.compiler.abstractions.visibility import (
    DEFAULT_RANGE,
    BoolGrid,
    Metric,
    in_range,
    visibility_table,
    wall_array,
)

Region = frozenset[int]
Partition = tuple[Region, ...]


class RegionError(ValueError):
    """A belief-region partition that is not a partition of the free cells."""


def _name(cell: int, cols: int) -> str:
    return f"l{cell} ({cell % cols}, {cell // cols})"


def _names(cells: Iterable[int], cols: int) -> str:
    return ", ".join(_name(c, cols) for c in sorted(cells))


def free_cells(walls: BoolGrid) -> list[int]:
    """The indices of the free (non-wall) cells in reading order."""
    return [int(i) for i in np.flatnonzero(~walls.ravel())]


def neighbours(walls: BoolGrid, cell: int) -> list[int]:
    """The free 4-neighbours (N, E, S, W order) of ``cell``."""
    rows, cols = walls.shape
    r, c = divmod(cell, cols)
    out = []
    for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
        rr, cc = r + dr, c + dc
        if 0 <= rr < rows and 0 <= cc < cols and not walls[rr, cc]:
            out.append(rr * cols + cc)
    return out


def is_connected(walls: BoolGrid, cells: Iterable[int]) -> bool:
    """True iff ``cells`` (non-empty) form one 4-connected piece."""
    todo = set(cells)
    if not todo:
        return False
    start = min(todo)
    seen = {start}
    queue = deque([start])
    while queue:
        for n in neighbours(walls, queue.popleft()):
            if n in todo and n not in seen:
                seen.add(n)
                queue.append(n)
    return seen == todo


def validate_partition(grid: Sequence[str] | BoolGrid,
                       regions: Sequence[Iterable[int]]) -> Partition:
    """Check that ``regions`` partition the free cells and return them as frozensets.

    Rules, each violation a :class:`RegionError` naming the offending cells: at least one region;
    no empty region; every cell index on the map; no wall cell in a region; no cell listed twice
    (in one region or in two); every free cell in some region.
    """
    walls = wall_array(grid)
    rows, cols = walls.shape
    lists = [list(r) for r in regions]
    if not lists:
        raise RegionError("a belief abstraction needs at least one region")
    problems: list[str] = []
    seen: dict[int, int] = {}
    repeated: set[int] = set()
    for i, cells in enumerate(lists):
        if not cells:
            problems.append(f"region {i} is empty")
        off = [c for c in cells if not 0 <= c < rows * cols]
        if off:
            problems.append(f"region {i} names cells off the {cols}×{rows} map: "
                            + ", ".join(f"l{c}" for c in sorted(set(off))))
        on = [c for c in cells if 0 <= c < rows * cols]
        wall = sorted({c for c in on if walls[c // cols, c % cols]})
        if wall:
            problems.append(f"region {i} holds wall cells: {_names(wall, cols)}")
        for c in on:
            if c in seen:
                repeated.add(c)
            seen.setdefault(c, i)
    if repeated:
        problems.append(f"cells in more than one region (or listed twice): "
                        f"{_names(repeated, cols)}")
    missing = [c for c in free_cells(walls) if c not in seen]
    if missing:
        problems.append(f"free cells in no region: {_names(missing, cols)}")
    if problems:
        raise RegionError("; ".join(problems))
    return tuple(frozenset(r) for r in lists)


def with_rest(grid: Sequence[str] | BoolGrid, regions: Sequence[Iterable[int]]) -> Partition:
    """``regions`` plus one last region holding every free cell they leave out ("the rest"),
    validated by :func:`validate_partition` (no rest region is added when nothing is left)."""
    walls = wall_array(grid)
    listed = {c for r in regions for c in r}
    rest = [c for c in free_cells(walls) if c not in listed]
    return validate_partition(walls, [*regions, *([rest] if rest else [])])


def occlusion_scores(walls: BoolGrid, vis: BoolGrid, radius: int = DEFAULT_RANGE,
                     metric: Metric = "euclidean") -> dict[int, int]:
    """occ(c) for every free cell c: the free cells within range of c that do not see c."""
    rows, cols = walls.shape
    free = free_cells(walls)
    occ = {}
    for c in free:
        cr, cc = divmod(c, cols)
        occ[c] = sum(1 for r in free
                     if in_range(r % cols - cc, r // cols - cr, radius, metric) and not vis[r, c])
    return occ


def _bfs(walls: BoolGrid, sources: Iterable[int]) -> dict[int, int]:
    dist = {s: 0 for s in sources}
    queue = deque(sorted(dist))
    while queue:
        c = queue.popleft()
        for n in neighbours(walls, c):
            if n not in dist:
                dist[n] = dist[c] + 1
                queue.append(n)
    return dist


def components(walls: BoolGrid) -> list[list[int]]:
    """The 4-connected components of the free cells, each sorted, ordered by least cell."""
    left = set(free_cells(walls))
    out = []
    while left:
        comp = sorted(_bfs(walls, [min(left)]))
        out.append(comp)
        left -= set(comp)
    return out


def auto_regions(grid: Sequence[str] | BoolGrid, n: int, vis: BoolGrid | None = None,
                 radius: int = DEFAULT_RANGE, metric: Metric = "euclidean") -> Partition:
    """``auto N``: N connected belief regions partitioning the free cells, smaller next to the
    walls that block the view (the heuristic of the module docstring).  ``vis`` defaults to
    ``visibility_table(grid, radius, metric)``."""
    walls = wall_array(grid)
    free = free_cells(walls)
    comps = components(walls)
    if n < 1:
        raise RegionError(f"auto needs at least 1 region, got {n}")
    if n > len(free):
        raise RegionError(f"auto {n}: the map has only {len(free)} free cells")
    if n < len(comps):
        raise RegionError(f"auto {n}: the free cells form {len(comps)} separate pieces, each "
                          f"needs its own region")
    if vis is None:
        vis = visibility_table(walls, radius, metric)
    weight = {c: 1 + s for c, s in occlusion_scores(walls, vis, radius, metric).items()}

    seeds = [max(comp, key=lambda c: (weight[c], -c)) for comp in comps]
    while len(seeds) < n:
        dist = _bfs(walls, seeds)
        seeds.append(max((c for c in free if c not in seeds),
                         key=lambda c: (dist[c] * weight[c], -c)))

    to_seed = [_bfs(walls, [s]) for s in seeds]
    owner = {s: i for i, s in enumerate(seeds)}
    members: list[set[int]] = [{s} for s in seeds]
    total = [weight[s] for s in seeds]
    frontier: list[set[int]] = [set(neighbours(walls, s)) - set(owner) for s in seeds]
    while len(owner) < len(free):
        growing = [i for i in range(n) if frontier[i]]
        i = min(growing, key=lambda j: (total[j], j))
        cell = min(frontier[i], key=lambda c: (to_seed[i][c], c))
        owner[cell] = i
        members[i].add(cell)
        total[i] += weight[cell]
        for f in frontier:
            f.discard(cell)
        frontier[i] |= {m for m in neighbours(walls, cell) if m not in owner}
    return tuple(frozenset(m) for m in members)
