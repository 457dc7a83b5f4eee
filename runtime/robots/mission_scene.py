"""The MuJoCo scene of a mission: floor, walls, stairs, doors, moving obstacles and agents.

World frame (metres): x east = (col + 0.5)·cell, y north = (rows − row − 0.5)·cell (row 0 is
the map's top, northern row), z up = the cell's ground height (:func:`cell_center`), which is
the world's :meth:`~stride.dsl.world.Grid.ground`: a room cell's floor height from the legend
(``'u': free(height 0.8 m)``), and on a run of stairs cells a height rising from the floor west
of the run to the floor east of it.

Geometry: wall cells become boxes, runs of cells merged into rectangles that cover exactly the
wall cells; raised floors become blocks (merged by height); a run of stairs climbs in treads of
the legend's rise (``'s': stairs(up 0.2 m)``, :data:`DEFAULT_RISE` without one), each tread a
block; each door cell (legend kind ``door``, or a resolvable resolved by ``push``) gets a double
door whose two leaves close across the passage and, open, fold flat against the cell's sides;
obstacles are mobile-robot-sized mocap cylinders; a biped is Cassie standing at its start, a
quadcopter the hector quadrotor hovering :data:`QUAD_ALTITUDE` above its start. Places and
``uncertain`` cells are drawn on the floor (visual only); wheeled and ground agents have no
geometry here.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from functools import lru_cache

import numpy as np
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.dsl.world import Cell, Grid
from stride.runtime.robots import cassie, quadrotor
from stride.runtime.robots.pinocchio_model import PinocchioRobot, build_pinocchio
from stride.runtime.robots.scene import (
    Agent,
    Box,
    Door,
    MovingObstacle,
    Scene,
    SceneGeometry,
    Stair,
    build_scene,
)
from stride.runtime.robots.transforms import Matrix, quat_matrix, transform, yaw_matrix

DEFAULT_RISE = 0.2
"""Rise of a ``stairs`` legend kind written without a height (metres)."""
WALL_HEIGHT = 2.0
"""Walls stand this far above the highest ground (above Cassie and the quadrotor's flight)."""
QUAD_ALTITUDE = 1.4
"""The quadrotor's height above the ground of its cell."""
OBSTACLE_RADIUS = 0.3
OBSTACLE_HEIGHT = 0.45
"""Moving obstacles are mobile robots: 0.6 m across, 0.45 m tall."""
DOOR_THICKNESS = 0.06
MARKER_COLOURS = ((0.2, 0.7, 0.3, 1.0), (0.95, 0.65, 0.1, 1.0), (0.3, 0.5, 0.9, 1.0),
                  (0.8, 0.3, 0.7, 1.0))
"""Places are drawn as 1.2 m squares on the floor in these colours (visual only)."""
HEADINGS = {"east": 0.0, "north": math.pi / 2, "west": math.pi, "south": -math.pi / 2}

def mission_grid(mission: Mission) -> tuple[Grid, float]:
    """The mission's grid and cell size (m); a diagnostic when it has neither."""
    return _grid(mission)


def _grid(mission: Mission) -> tuple[Grid, float]:
    grid = mission.grid
    where = mission.world_span or mission.span
    if grid is None:
        raise StrideError(
            Diagnostic.error(
                f"mission '{mission.name}' has no world to simulate",
                where,
                hint='add a world block: world NAME { cell 1 m  map """ … """ }',
            )
        )
    if grid.cell_size is None:
        raise StrideError(
            Diagnostic.error(
                f"world '{grid.name}' has no cell size, so its cells have no size in metres",
                where,
                hint="add e.g. 'cell 2.7 m' to the world block",
            )
        )
    return grid, float(grid.cell_size)


def ground_heights(mission: Mission) -> dict[Cell, float]:
    """Ground height (metres) of every cell that is not a wall (:meth:`Grid.ground`)."""
    grid, _ = _grid(mission)
    return {cell: grid.ground(cell) for cell in grid.cells() if grid.kind(cell) != "wall"}


def _stair_runs(grid: Grid) -> list[tuple[int, int, int, float, float, float]]:
    """Each row's east–west runs of stairs cells: (row, first col, last col, floor west,
    floor east, tread rise)."""
    runs = []
    for row in range(grid.rows):
        for first, last in grid.row_runs(row, "stairs"):
            col = last + 1
            lo = grid.level((first - 1, row)) if first > 0 else 0.0
            hi = grid.level((col, row)) if col < grid.cols else lo
            rise = max(grid.level((c, row)) for c in range(first, last + 1)) or DEFAULT_RISE
            runs.append((row, first, last, lo, hi, rise))
    return runs


@lru_cache(maxsize=32)
def _support(grid: Grid, size: float) -> tuple[Stair, ...]:
    """The blocks the robots stand on: raised floors and stairs treads."""
    blocks: list[Stair] = []
    by_height: dict[float, list[Cell]] = {}
    for cell in grid.cells():
        if grid.kind(cell) not in ("wall", "stairs") and grid.level(cell) > 1e-9:
            by_height.setdefault(grid.level(cell), []).append(cell)
    for h, cells in sorted(by_height.items()):
        for rect in merge_cells(cells):
            cx, cy, sx, sy = _rect(grid, size, rect)
            blocks.append(Stair(f"floor{len(blocks)}", (cx, cy), (sx, sy), h))
    runs = _stair_runs(grid)
    merged: list[tuple[int, int, int, int, float, float, float]] = []
    for row, first, last, lo, hi, rise in runs:  # stack equal runs of consecutive rows
        prev = merged[-1] if merged else None
        same = prev is not None and prev[2:] == (first, last, lo, hi, rise)
        if prev is not None and same and prev[1] == row - 1:
            merged[-1] = (prev[0], row, first, last, lo, hi, rise)
        else:
            merged.append((row, row, first, last, lo, hi, rise))
    for r0, r1, first, last, lo, hi, rise in merged:
        treads = max(1, round(abs(hi - lo) / rise))
        x0, length = first * size, (last - first + 1) * size
        y0, y1 = (grid.rows - r1 - 1) * size, (grid.rows - r0) * size
        for k in range(treads):
            h = lo + (hi - lo) * (k + 0.5) / treads
            if h <= 1e-9:
                continue
            cx = x0 + length * (k + 0.5) / treads
            blocks.append(Stair(f"stairs{len(blocks)}", (cx, (y0 + y1) / 2),
                                (length / treads, y1 - y0), h))
    return tuple(blocks)


def ground_at(mission: Mission, x: float, y: float) -> float:
    """The height of the surface a foot at world ``(x, y)`` stands on: the top of the raised
    floor or stairs tread there, else the floor (0)."""
    grid, size = _grid(mission)
    top = 0.0
    for block in _support(grid, size):
        if (abs(x - block.center[0]) <= block.size[0] / 2 + 1e-9
                and abs(y - block.center[1]) <= block.size[1] / 2 + 1e-9):
            top = max(top, block.height)
    return top


def cell_center(mission: Mission, cell: Cell) -> tuple[float, float, float]:
    """The centre of ``cell`` = (col, row) on its ground, in the world frame (metres)."""
    grid, size = _grid(mission)
    if not grid.contains(cell):
        raise StrideError(
            Diagnostic.error(
                f"cell {cell} is outside the map ({grid.cols} columns × {grid.rows} rows)",
                mission.world_span,
            )
        )
    col, row = cell
    return ((col + 0.5) * size, (grid.rows - row - 0.5) * size, grid.ground(cell))


def merge_cells(cells: Iterable[Cell]) -> list[tuple[int, int, int, int]]:
    """Disjoint rectangles ``(col0, row0, col1, row1)`` (inclusive) covering exactly ``cells``:
    runs along each row, stacked with equal runs of the rows below."""
    todo = set(cells)
    out = []
    for c, r in sorted(todo, key=lambda cell: (cell[1], cell[0])):
        if (c, r) not in todo:
            continue
        c1 = c
        while (c1 + 1, r) in todo:
            c1 += 1
        r1 = r
        while all((k, r1 + 1) in todo for k in range(c, c1 + 1)):
            r1 += 1
        for rr in range(r, r1 + 1):
            for k in range(c, c1 + 1):
                todo.discard((k, rr))
        out.append((c, r, c1, r1))
    return out


def _rect(grid: Grid, size: float, rect: tuple[int, int, int, int]) -> tuple[float, ...]:
    """Centre (x, y) and extent (x, y) of a rectangle of cells."""
    c0, r0, c1, r1 = rect
    x0, x1 = c0 * size, (c1 + 1) * size
    y0, y1 = (grid.rows - r1 - 1) * size, (grid.rows - r0) * size
    return (x0 + x1) / 2, (y0 + y1) / 2, x1 - x0, y1 - y0


def door_cells(mission: Mission) -> dict[str, Cell]:
    """Door name → cell: resolvables on door cells or resolved by ``push`` under their own
    names, other door cells as ``door_<col>_<row>``."""
    grid, _ = _grid(mission)
    doors: dict[str, Cell] = {}
    for res in mission.resolvables:
        if grid.kind(res.cell) == "door" or (res.resolved_by and res.resolved_by[0] == "push"):
            doors[res.name] = res.cell
    taken = set(doors.values())
    for cell in grid.cells("door"):
        if cell not in taken:
            doors[f"door_{cell[0]}_{cell[1]}"] = cell
    return doors


def _door_leaves(
    mission: Mission, name: str, cell: Cell, size: float, height: float
) -> list[tuple[Door, float]]:
    """The two leaves of a door and each one's opening angle."""
    grid = mission.grid
    assert grid is not None
    x, y, _ = cell_center(mission, cell)
    c, r = cell

    def open_(nb: Cell) -> bool:
        return grid.contains(nb) and grid.kind(nb) != "wall"

    east_west = open_((c - 1, r)) or open_((c + 1, r))
    if east_west and (open_((c, r - 1)) or open_((c, r + 1))):
        east_west = open_((c - 1, r)) and open_((c + 1, r))
    half = size / 2 - DOOR_THICKNESS / 2
    leaves = []
    for k, sign in ((1, 1.0), (2, -1.0)):
        if east_west:  # passage along x: leaves close across y, hinged on the side walls
            hinge, yaw = (x, y - sign * half), sign * math.pi / 2
        else:  # passage along y: leaves close across x
            hinge, yaw = (x - sign * half, y), (0.0 if sign > 0 else math.pi)
        leaf = Door(f"{name}-{k}", hinge, size / 2 - DOOR_THICKNESS, height, DOOR_THICKNESS, yaw)
        leaves.append((leaf, -sign * math.pi / 2 if east_west else sign * math.pi / 2))
    return leaves


@lru_cache(maxsize=1)
def _cassie() -> tuple[PinocchioRobot, Matrix]:
    robot = build_pinocchio(cassie.cassie_tree())
    return robot, cassie.standing_pose(robot).q


def cassie_robot() -> PinocchioRobot:
    """Cassie's Pinocchio model (shared, built once)."""
    return _cassie()[0]


def standing_at(x: float, y: float, z: float, yaw: float) -> Matrix:
    """Cassie's standing configuration turned to ``yaw`` with its CoM above ``(x, y)`` and its
    soles on ground ``z``."""
    robot, q = _cassie()  # the standing pose: CoM above the origin, heading east
    turn = yaw_matrix(yaw)
    root = quat_matrix(np.array([q[6], q[3], q[4], q[5]]))  # Pinocchio stores x, y, z, w
    pelvis = turn @ np.asarray(q[:3]) + (x, y, z)
    return robot.set_root(q, transform(turn @ root, pelvis))


class MissionScene:
    """A mission's scene and the names playback needs to drive it."""

    def __init__(self, mission: Mission, scene: Scene, doors: dict[str, list[tuple[str, float]]],
                 bipeds: list[str], quads: list[str]) -> None:
        self.mission = mission
        self.scene = scene
        self.doors = doors
        """Mission door name → [(scene leaf name, open angle)]."""
        self.bipeds = bipeds
        self.quads = quads


def mission_geometry(mission: Mission) -> tuple[SceneGeometry, dict[str, list[tuple[str, float]]]]:
    """The scene geometry of ``mission`` and its doors' leaves (see the module docstring)."""
    grid, size = _grid(mission)
    heights = ground_heights(mission)
    top = max(heights.values(), default=0.0) + WALL_HEIGHT
    walls: list[Box] = []
    for k, rect in enumerate(merge_cells(grid.cells("wall"))):
        cx, cy, sx, sy = _rect(grid, size, rect)
        walls.append(Box(f"w{k}", (cx, cy, top / 2), (sx, sy, top)))
    stairs = list(_support(grid, size))
    doors: list[Door] = []
    leaves: dict[str, list[tuple[str, float]]] = {}
    for name, cell in sorted(door_cells(mission).items()):
        for leaf, angle in _door_leaves(mission, name, cell, size, top):
            doors.append(leaf)
            leaves.setdefault(name, []).append((leaf.name, angle))
    obstacles = [
        MovingObstacle(o.name, cell_center(mission, o.start)[:2], OBSTACLE_RADIUS, OBSTACLE_HEIGHT)
        for o in mission.obstacles
    ]
    agents: list[Agent] = []
    for a in mission.agents:
        x, y, z = cell_center(mission, a.start)
        yaw = HEADINGS.get(a.heading, 0.0)
        if a.kind == "biped":
            agents.append(Agent(a.name, cassie.cassie_tree(), q=standing_at(x, y, z, yaw)))
        elif a.kind == "quadcopter":
            pose = transform(yaw_matrix(yaw), (x, y, z + QUAD_ALTITUDE))
            agents.append(Agent(a.name, quadrotor.quadrotor_tree(), pose=pose))
    markers = []
    for k, place in enumerate(sorted(mission.places.values(), key=lambda p: p.name)):
        if grid.contains(place.cell) and grid.kind(place.cell) != "wall":
            px, py, pz = cell_center(mission, place.cell)
            top = ground_at(mission, px, py)
            markers.append(Box(place.name, (px, py, top + 0.004), (1.2, 1.2, 0.008),
                               rgba=MARKER_COLOURS[k % len(MARKER_COLOURS)]))
    for cell in grid.cells("uncertain"):  # traversability sensed at runtime: marked, no body
        ux, uy, _ = cell_center(mission, cell)
        markers.append(Box(f"uncertain_{cell[0]}_{cell[1]}",
                           (ux, uy, ground_at(mission, ux, uy) + 0.003),
                           (0.95 * size, 0.95 * size, 0.006), rgba=(0.95, 0.85, 0.35, 0.6)))
    geometry = SceneGeometry(
        markers=markers,
        floor_size=(grid.cols * size + 2.0, grid.rows * size + 2.0),
        floor_center=(grid.cols * size / 2, grid.rows * size / 2),
        walls=walls,
        stairs=stairs,
        doors=doors,
        obstacles=obstacles,
        agents=agents,
    )
    return geometry, leaves


def build_mission_scene(mission: Mission) -> MissionScene:
    """Build and compile ``mission``'s scene."""
    geometry, leaves = mission_geometry(mission)
    scene = build_scene(geometry)
    return MissionScene(
        mission,
        scene,
        leaves,
        [a.name for a in mission.agents if a.kind == "biped"],
        [a.name for a in mission.agents if a.kind == "quadcopter"],
    )
