"""Scenes from missions: the world frame, walls, stairs, doors, obstacles and agents."""

from __future__ import annotations

import math
import re
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from stride.dsl.check import Mission, parse_mission
from stride.dsl.diagnostics import StrideError
from stride.runtime.robots import mission_scene as ms

ROOT = Path(__file__).resolve().parent.parent
EXAMPLES = sorted((ROOT / "examples").glob("*.stride"))
MAPS = [  # worlds with a cell size, in metres
    p for p in EXAMPLES
    if re.search(r"^world ", p.read_text(), re.M) and re.search(r"^\s*cell ", p.read_text(), re.M)
]

STAIRS = '''mission stairs_and_door
world two_floors {
  cell 2 m
  legend { '/': stairs(up 0.2 m)  'u': free(height 0.8 m)  'D': door }
  map """
    ##########
    #../uuuuu#
    #../uuu#D#
    ##########
  """
}
obstacle rover {
  start (6, 1)
  moves 1
}
resolvable gate at (8, 2) { blocks biped; resolved by push at (8, 1) }
agent cassie : biped {
  start (1, 1) heading east
  task visit (6, 2) forever
}
agent drone : quadcopter {
  start (1, 2) heading north
  task visit (5, 1) forever
}
'''


def mission(text: str, name: str = "test.stride") -> Mission:
    return parse_mission(text, name)


@pytest.mark.parametrize("path", EXAMPLES, ids=lambda p: p.stem)
def test_every_example_mission_builds(path: Path) -> None:
    m = parse_mission(path.read_text(), str(path))
    if m.grid is None:  # a game without a world: nothing to simulate, and it says so
        with pytest.raises(StrideError, match="has no world to simulate"):
            ms.build_mission_scene(m)
        return
    if m.grid.cell_size is None:  # a map without metres: said so, with the fix
        with pytest.raises(StrideError, match="has no cell size"):
            ms.build_mission_scene(m)
        return
    built = ms.build_mission_scene(m)
    model = built.scene.model
    assert model.geom("floor").id >= 0
    bipeds = [a.name for a in m.agents if a.kind == "biped"]
    assert built.bipeds == bipeds
    for name in bipeds:  # Cassie stands on its start cell, four loops closed by equalities
        x, y, z = ms.cell_center(m, next(a.start for a in m.agents if a.name == name))
        data = built.scene.make_data()
        pelvis = model.body(f"{name}/pelvis").id
        assert data.subtree_com[pelvis][:2] == pytest.approx((x, y), abs=1e-9)  # CoM above
        assert data.xpos[pelvis][2] == pytest.approx(z + 0.985, abs=1e-6)
        assert built.scene.collisions(data) == []
    assert model.neq == 4 * len(bipeds)
    for obstacle in m.obstacles:
        assert model.body(f"obstacle/{obstacle.name}").mocapid[0] >= 0
    for place in m.places.values():  # drawn on the floor, never touched
        if m.grid.kind(place.cell) != "wall":
            marker = model.geom(f"marker/{place.name}")
            assert model.geom_contype[marker.id] == model.geom_conaffinity[marker.id] == 0
            assert model.geom_pos[marker.id][:2] == pytest.approx(
                ms.cell_center(m, place.cell)[:2])


def test_cell_center_world_frame() -> None:
    m = mission(STAIRS)
    assert m.grid is not None
    assert ms.cell_center(m, (0, 0)) == pytest.approx((1.0, 7.0, 0.0))  # north-west corner
    assert ms.cell_center(m, (9, 3)) == pytest.approx((19.0, 1.0, 0.0))  # south-east corner
    assert ms.cell_center(m, (5, 1)) == pytest.approx((11.0, 5.0, 0.8))  # the raised room
    assert ms.cell_center(m, (3, 2))[2] == pytest.approx(0.4)  # halfway up the stairs
    with pytest.raises(StrideError, match="outside the map"):
        ms.cell_center(m, (10, 0))


def test_a_world_without_cell_size_is_refused() -> None:
    text = 'mission m\nworld w {\n  map """\n    ###\n    #.#\n    ###\n  """\n}\n' \
        "agent r : wheeled {\n  start (1, 1) heading east\n}\n"
    with pytest.raises(StrideError, match="no cell size") as err:
        ms.build_mission_scene(mission(text))
    assert err.value.diagnostics[0].hint and "cell 2.7 m" in err.value.diagnostics[0].hint


def _covered(geometry_walls: list[ms.Box], x: float, y: float) -> int:
    return sum(
        abs(x - w.center[0]) < w.size[0] / 2 and abs(y - w.center[1]) < w.size[1] / 2
        for w in geometry_walls
    )


@pytest.mark.parametrize("path", MAPS, ids=lambda p: p.stem)
def test_wall_boxes_cover_exactly_the_wall_cells(path: Path) -> None:
    m = parse_mission(path.read_text(), str(path))
    grid = m.grid
    assert grid is not None and grid.cell_size is not None
    geometry, _ = ms.mission_geometry(m)
    walls = list(geometry.walls)
    assert len(walls) < sum(1 for _ in grid.cells("wall"))  # runs were merged
    for cell in grid.cells():
        x, y, _ = ms.cell_center(m, cell)
        assert _covered(walls, x, y) == (1 if grid.kind(cell) == "wall" else 0), cell
    area = sum(w.size[0] * w.size[1] for w in walls)
    assert area == pytest.approx(sum(1 for _ in grid.cells("wall")) * grid.cell_size**2)


@given(st.sets(st.tuples(st.integers(0, 7), st.integers(0, 5)), max_size=30))
def test_merged_rectangles_are_disjoint_and_exact(cells: set[tuple[int, int]]) -> None:
    rects = ms.merge_cells(cells)
    covered = [
        (c, r) for c0, r0, c1, r1 in rects for c in range(c0, c1 + 1) for r in range(r0, r1 + 1)
    ]
    assert len(covered) == len(set(covered)) and set(covered) == cells


def test_stairs_and_raised_floor_heights() -> None:
    m = mission(STAIRS)
    heights = ms.ground_heights(m)
    assert heights[(1, 1)] == 0.0 and heights[(5, 2)] == pytest.approx(0.8)
    geometry, _ = ms.mission_geometry(m)
    treads = sorted((s for s in geometry.stairs if s.name.startswith("stairs")),
                    key=lambda s: s.center[0])
    # a 0.8 m climb in 0.2 m risers across one 2 m cell: four treads of 0.5 m
    assert [round(s.height, 9) for s in treads] == [0.1, 0.3, 0.5, 0.7]
    assert all(s.size[0] == pytest.approx(0.5) for s in treads)
    assert ms.ground_at(m, 6.1, 4.0) == pytest.approx(0.1)
    assert ms.ground_at(m, 7.9, 4.0) == pytest.approx(0.7)
    assert ms.ground_at(m, 9.0, 4.0) == pytest.approx(0.8)
    assert ms.ground_at(m, 3.0, 4.0) == 0.0
    built = ms.build_mission_scene(m)
    model = built.scene.model
    tops = sorted(
        round(model.geom_pos[g][2] + model.geom_size[g][2], 9)
        for g in range(model.ngeom) if model.geom(g).name.startswith("stair/stairs")
    )
    assert tops == [0.1, 0.3, 0.5, 0.7]


def test_door_closes_the_passage_and_opens() -> None:
    text = '''mission door
world hall {
  cell 2 m
  legend { 'D': door }
  map """
    #######
    #..D..#
    #######
  """
}
resolvable gate at (3, 1) { blocks biped; resolved by push at (2, 1) }
agent cassie : biped {
  start (1, 1) heading east
}
'''
    m = mission(text)
    built = ms.build_mission_scene(m)
    assert set(built.doors) == {"gate"}
    sc = built.scene
    data = sc.make_data()
    x, y, _ = ms.cell_center(m, (3, 1))
    sc.set_agent(data, "cassie", ms.standing_at(x, y, 0.0, 0.0))
    mujoco.mj_forward(sc.model, data)
    hits = sc.collisions(data)
    assert hits and all(h.other.startswith("door/gate-") for h in hits)
    leaf = sc.model.geom("door/gate-1/slab").id
    closed = data.geom_xpos[leaf].copy()
    assert closed[0] == pytest.approx(x, abs=0.05)  # across the passage, at the cell's middle
    for name, angle in built.doors["gate"]:
        sc.set_door(data, name, angle)
    mujoco.mj_forward(sc.model, data)
    assert sc.collisions(data) == []
    opened = data.geom_xpos[leaf]
    assert abs(opened[1] - y) == pytest.approx(1.0, abs=0.05)  # folded against a side wall
    assert x < opened[0] < x + 1.0


def test_agents_and_obstacles_are_placed() -> None:
    m = mission(STAIRS)
    built = ms.build_mission_scene(m)
    model, data = built.scene.model, built.scene.make_data()
    assert built.quads == ["drone"]
    x, y, z = ms.cell_center(m, (1, 2))
    quad = data.xpos[model.body("drone/base_link").id]
    assert quad == pytest.approx((x, y, z + ms.QUAD_ALTITUDE), abs=1e-9)
    rover = data.mocap_pos[model.body("obstacle/rover").mocapid[0]]
    assert rover[:2] == pytest.approx(ms.cell_center(m, (6, 1))[:2])
    pelvis = model.body("cassie/pelvis").id
    yaw = math.atan2(data.xmat[pelvis][3], data.xmat[pelvis][0])
    assert yaw == pytest.approx(0.0, abs=1e-4)  # heading east (pelvis yaw: a secondary task)
    assert np.isfinite(data.qpos).all()
