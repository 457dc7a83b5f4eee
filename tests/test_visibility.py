"""vis(l_r,c, l_o) and the belief regions R_b of the belief abstraction (thesis §3.4.1)."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from stride.compiler.abstractions.regions import (
    RegionError,
    auto_regions,
    components,
    free_cells,
    is_connected,
    occlusion_scores,
    validate_partition,
    with_rest,
)
from stride.compiler.abstractions.visibility import (
    Step,
    in_range,
    line_of_sight,
    sight_line,
    visibility_table,
    wall_array,
)

CDC = [
    "#############",
    "#.#....##...#",
    "#......##...#",
    "#...#.......#",
    "#......##...#",
    "#...#..##...#",
    "#############",
]
JRNL_CRT3 = [
    "############",
    "####..##...#",
    "####.......#",
    "#......#...#",
    "#..##..#...#",
    "#......#####",
    "############",
]
AUTHORS_CDC_REGIONS = [[55], [44, 56, 57, 58, 70, 71]]
"""cdc_map_belief's partitions (benchmarks/README.md), "the rest" left out."""


def at(col: int, row: int, cols: int = 13) -> int:
    return row * cols + col


wall_grids = st.integers(2, 7).flatmap(
    lambda rows: st.integers(2, 7).flatmap(
        lambda cols: st.lists(st.lists(st.booleans(), min_size=cols, max_size=cols),
                              min_size=rows, max_size=rows))).map(
    lambda g: np.array(g, dtype=bool))


# --- the visibility rule ----------------------------------------------------------------------

@pytest.mark.parametrize("corner", ["strict", "permissive"])
@pytest.mark.parametrize("metric", ["euclidean", "chebyshev", "manhattan"])
def test_table_is_symmetric_with_free_diagonal(metric: str, corner: str) -> None:
    vis = visibility_table(CDC, 4, metric, corner)  # type: ignore[arg-type]
    walls = wall_array(CDC).ravel()
    assert (vis == vis.T).all()
    assert (np.diag(vis) == ~walls).all()
    assert not vis[walls].any() and not vis[:, walls].any()


@given(wall_grids, st.sampled_from(["strict", "permissive"]))
def test_symmetric_on_random_maps(walls: np.ndarray, corner: str) -> None:
    vis = visibility_table(walls, 3, "euclidean", corner)  # type: ignore[arg-type]
    assert (vis == vis.T).all()
    # strict never sees more than permissive
    if corner == "strict":
        assert not (vis & ~visibility_table(walls, 3, "euclidean", "permissive")).any()


@pytest.mark.parametrize(("metric", "count"), [("euclidean", 49), ("chebyshev", 81),
                                                ("manhattan", 41)])
def test_range_on_open_ground(metric: str, count: int) -> None:
    """On an open 11×11 field the centre sees exactly the lattice points in range."""
    field = ["." * 11] * 11
    vis = visibility_table(field, 4, metric)  # type: ignore[arg-type]
    centre = at(5, 5, 11)
    assert vis[centre].sum() == count
    assert vis[centre, at(9, 5, 11)] and not vis[centre, at(10, 5, 11)]
    assert vis[centre, at(8, 8, 11)] == (metric == "chebyshev")


def test_in_range_rules() -> None:
    assert in_range(3, 3, 4, "euclidean") is False and in_range(0, 4, 4, "euclidean")
    assert in_range(4, 4, 4, "chebyshev") and not in_range(5, 0, 4, "chebyshev")
    assert in_range(2, 2, 4, "manhattan") and not in_range(3, 2, 4, "manhattan")
    with pytest.raises(ValueError, match="unknown metric"):
        in_range(0, 0, 1, "taxicab")  # type: ignore[arg-type]
    with pytest.raises(ValueError, match="≥ 0"):
        visibility_table(CDC, -1)


def test_a_wall_blocks() -> None:
    corridor = [".#."]
    assert not visibility_table(corridor)[0, 2]
    assert visibility_table(["..."])[0, 2]


def test_corner_rule() -> None:
    one_side = ["..", "#."]  # the diagonal touches one wall cell at its corner
    both_sides = [".#", "#."]  # a zero-width gap between two walls
    assert visibility_table(one_side, corner="permissive")[0, 3]
    assert not visibility_table(one_side, corner="strict")[0, 3]
    assert not visibility_table(both_sides, corner="permissive")[0, 3]
    assert not visibility_table(both_sides, corner="strict")[0, 3]


def test_sight_line_is_exact() -> None:
    # offset (3, 1) passes through the corner shared by the cells at offsets (1, 0) and (2, 1)
    steps = list(sight_line((0, 0), (3, 1)))
    assert steps == [Step((1, 0)), Step((2, 1), ((2, 0), (1, 1))), Step((3, 1))]
    # offset (2, 1): no corner; a straight line enters each column once
    assert list(sight_line((0, 0), (2, 1))) == [Step((1, 0)), Step((1, 1)), Step((2, 1))]
    assert [s.cell for s in sight_line((4, 4), (1, 4))] == [(3, 4), (2, 4), (1, 4)]
    walls = wall_array(["....", "#..."])
    assert line_of_sight(walls, (0, 0), (3, 1), "strict")  # (0, 1) is not on the line
    assert not line_of_sight(wall_array([".#..", "...."]), (0, 0), (3, 1))


def test_hand_checked_cdc() -> None:
    """From l44 = (5, 3), beside the pillar l43 (see docs/img/visibility.png)."""
    vis = visibility_table(CDC)
    robot = at(5, 3)
    assert not vis[robot, at(3, 3)] and not vis[robot, at(1, 3)]  # straight through the pillar
    assert vis[robot, at(9, 3)]  # 4 cells east along the row
    assert not vis[robot, at(10, 3)]  # 5 cells: out of range
    assert vis[robot, at(6, 1)]  # enters (5, 2), (6, 2), (6, 1): all free
    assert vis[robot, at(3, 1)]  # the diagonal only touches the pillar's corner
    assert not visibility_table(CDC, corner="strict")[robot, at(3, 1)]
    assert not vis[robot, at(9, 1)]  # the wall block l20/l21 hides the east room's north
    assert vis[at(10, 3), at(6, 3)] and not vis[at(10, 3), at(6, 2)]  # 17 > 16 = R²


def _authors_relation(spec: Path) -> dict[tuple[int, int], bool]:
    """vis read back from the authors' CDC specification: a line ``(s_c = R /\\ st = O) -> …``
    lists the obstacle cells visible from R after one move from O, and st' = 91 when some move
    is hidden, so each move n of O is visible (listed) or hidden (unlisted, 91 listed)."""
    free = set(free_cells(wall_array(CDC)))
    pat = re.compile(r"\(s_c = (\d+) /\\ st = (\d+)\) ->(.*)")
    out: dict[tuple[int, int], bool] = {}
    for line in spec.read_text().splitlines():
        m = pat.match(line.strip())
        if not m or int(m[2]) >= 91:
            continue
        r, o = int(m[1]), int(m[2])
        listed = {int(x) for x in re.findall(r"st' = (\d+)", m[3])}
        moves = {o} | {n for n in (o - 13, o + 1, o + 13, o - 1) if n in free}
        for n in moves:
            if n in listed:
                out[r, n] = True
            elif 91 in listed:
                out[r, n] = False
    return out


def test_agrees_with_the_authors_specification(thesis_specs: Path) -> None:
    spec = thesis_specs / "navigation" / "Belief_Evasion_coarse_cdc_map.structuredslugs"
    theirs = _authors_relation(spec)
    assert len(theirs) > 1500
    ours = visibility_table(CDC)
    differ = [(r, o) for (r, o), v in theirs.items() if bool(ours[r, o]) != v]
    assert len(differ) <= 12
    for r, o in differ:  # every disagreement is a sight line through a wall's corner
        steps = list(sight_line((r % 13, r // 13), (o % 13, o // 13)))
        assert any(s.corner and any(CDC[y][x] == "#" for x, y in s.corner) for s in steps)
    # the stricter or larger-range alternatives fit worse
    for kw in ({"corner": "strict"}, {"radius": 5}, {"metric": "chebyshev"}):
        alt = visibility_table(CDC, **kw)  # type: ignore[arg-type]
        assert sum(bool(alt[r, o]) != v for (r, o), v in theirs.items()) > len(differ)


# --- belief regions ---------------------------------------------------------------------------

def test_authors_partitions_with_rest() -> None:
    part = with_rest(CDC, AUTHORS_CDC_REGIONS)
    assert len(part) == 3 and part[0] == {55}
    assert sum(map(len, part)) == len(free_cells(wall_array(CDC)))
    crt3 = with_rest(JRNL_CRT3, [[37, 38, 49, 50], [61, 62], [39], [63, 64], [53, 54, 65, 66]])
    assert len(crt3) == 6 and len(crt3[-1]) == len(free_cells(wall_array(JRNL_CRT3))) - 13
    assert with_rest(CDC, [free_cells(wall_array(CDC))]) == (frozenset(free_cells(
        wall_array(CDC))),)  # nothing left: no empty rest region


def test_partition_errors_name_the_cells() -> None:
    free = free_cells(wall_array(CDC))
    with pytest.raises(RegionError, match=r"free cells in no region: l14 \(1, 1\)$"):
        validate_partition(CDC, [free[1:]])
    with pytest.raises(RegionError, match=r"more than one region.*l55 \(3, 4\)"):
        validate_partition(CDC, [free, [55]])
    with pytest.raises(RegionError, match=r"region 1 holds wall cells: l15 \(2, 1\), l43"):
        validate_partition(CDC, [free, [15, 43]])
    with pytest.raises(RegionError, match=r"off the 13×7 map: l91"):
        validate_partition(CDC, [[*free, 91]])
    with pytest.raises(RegionError, match="region 1 is empty"):
        validate_partition(CDC, [free, []])
    with pytest.raises(RegionError, match="at least one region"):
        validate_partition(CDC, [])


def _check_partition(walls: np.ndarray, part: tuple[frozenset[int], ...], n: int) -> None:
    assert len(part) == n
    validate_partition(walls, part)
    assert all(is_connected(walls, r) for r in part)


@pytest.mark.parametrize("grid", [CDC, JRNL_CRT3], ids=["cdc", "jrnl_crt3"])
@pytest.mark.parametrize("n", [1, 2, 3, 6, 10])
def test_auto_regions_invariants(grid: list[str], n: int) -> None:
    walls = wall_array(grid)
    part = auto_regions(grid, n)
    _check_partition(walls, part, n)
    assert part == auto_regions(list(grid), n)  # deterministic


def test_auto_regions_are_smaller_where_the_view_is_blocked() -> None:
    walls = wall_array(CDC)
    part = auto_regions(CDC, 6)
    occ = occlusion_scores(walls, visibility_table(CDC))
    mean = [sum(occ[c] for c in r) / len(r) for r in part]
    by_size = sorted(range(6), key=lambda i: (len(part[i]), i))
    small, big = by_size[0], by_size[-1]
    assert len(part[big]) > 2 * len(part[small])
    assert mean[small] > mean[big]
    # the open east room (columns 9–11) is one region, untouched by the others
    east = {at(c, r) for c in (9, 10, 11) for r in range(1, 6)}
    assert any(east <= region for region in part)


@given(wall_grids, st.integers(1, 6))
def test_auto_regions_on_random_maps(walls: np.ndarray, n: int) -> None:
    free = free_cells(walls)
    if not len(components(walls)) <= n <= len(free):
        with pytest.raises(RegionError):
            auto_regions(walls, n)
        return
    _check_partition(walls, auto_regions(walls, n, radius=3), n)


def test_auto_regions_errors() -> None:
    with pytest.raises(RegionError, match="at least 1"):
        auto_regions(CDC, 0)
    with pytest.raises(RegionError, match="only 2 free cells"):
        auto_regions(["#..#"], 3)
    with pytest.raises(RegionError, match="2 separate pieces"):
        auto_regions([".#."], 1)
