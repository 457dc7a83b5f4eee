"""Runs on the coarse grid as scene frames: Cassie walks the cells, the quadrotor flies them."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from stride.compiler.abstractions.multiagent import team_of
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError
from stride.runtime.coordination.coordinator import coordinate
from stride.runtime.robots import mission_scene as ms
from stride.runtime.robots import playback, plots, runs, walk

ROOT = Path(__file__).resolve().parent.parent
IK_BOUND = 1e-6

ROOMS = '''mission rooms
world rooms {
  cell 2.7 m
  map """
    #######
    #.....#
    #.###.#
    #.....#
    #######
  """
}
agent cassie : biped {
  start (1, 1) heading east
}
agent quad : quadcopter {
  start (5, 3)
}
'''


def test_follow_path_turns_corners_within_the_cells() -> None:
    size = 2.7
    waypoints = [(size, 0.0), (size, -size), (0.0, -size)]  # east, then south, then west
    frames, passed = walk.follow_path(waypoints, start=(0.0, 0.0), heading=0.0, fps=10.0)
    assert len(passed) == 3 and passed == sorted(passed) and passed[-1] < frames[-1].t + 0.1
    com = np.array([f.com[:2] for f in frames])
    assert math.dist(com[-1], waypoints[-1]) < 0.5
    # the corner's overshoot stays well inside a 2.7 m cell (Cassie is about 0.6 m wide)
    assert com[:, 0].max() < size + 0.6 and com[:, 1].min() > -size - 0.6


def test_cells_frames_walk_a_loop_and_fly_with_it() -> None:
    m = parse_mission(ROOMS, "rooms.stride")
    loop = [(2, 1), (3, 1), (4, 1), (5, 1), (5, 2), (5, 3)]
    quad = [(5, 3), (4, 3), (3, 3), (3, 3), (2, 3), (1, 3)]
    frames = runs.cells_frames(m, {"cassie": loop, "quad": quad}, fps=10.0)
    report = playback.play(m, frames)
    assert report.collisions == [] and report.ik_residual_max < IK_BOUND
    assert math.dist(frames[-1].com[:2], ms.cell_center(m, (5, 3))[:2]) < 0.5
    assert frames[0].quad is not None and frames[-1].quad is not None
    assert frames[-1].quad[:2] == pytest.approx(ms.cell_center(m, (1, 3))[:2])
    assert frames[-1].quad[2] == pytest.approx(ms.QUAD_ALTITUDE)


def test_a_run_naming_a_stranger_is_refused() -> None:
    m = parse_mission(ROOMS, "rooms.stride")
    with pytest.raises(StrideError, match="does not have"):
        runs.cells_frames(m, {"robin": [(1, 1)]})
    with pytest.raises(StrideError, match="different numbers of steps"):
        runs.cells_frames(m, {"cassie": [(1, 1)], "quad": [(5, 3), (5, 3)]})


def test_case_study_1_door_is_pushed_open_and_nothing_collides(tmp_path: Path) -> None:
    path = ROOT / "examples" / "coop_case1.stride"
    m = parse_mission(path.read_text(), str(path))
    run = coordinate(team_of(m), 18)
    opened = [k for k, s in enumerate(run.steps) if s.doors_open]
    assert opened, "the run does not open the door in 18 steps"
    frames = runs.run_frames(m, run, fps=8.0)
    report = playback.play(m, frames)
    picture = plots.plot_run(m, frames, tmp_path / "case1.png", report)
    assert Image.open(picture).size[0] > 300  # the map, the paths, the door
    assert report.collisions == []
    assert report.ik_residual_max < IK_BOUND
    doors = [f for f in frames if f.doors_open]
    assert doors and doors[0].doors_open == run.steps[opened[0]].doors_open
    # Cassie walks into the door cell only after it began to swing open
    door = ms.cell_center(m, (8, 3))
    inside = [f.t for f in frames if abs(f.com[0] - door[0]) < 0.3 and abs(f.com[1] - door[1]) < 1]
    assert inside and min(inside) > doors[0].t


PICKUP = '''mission small_pickup
world hall {
  cell 2.7 m
  map """
    #######
    #.....#
    #.#.#.#
    #.....#
    #######
  """
}
place a = (1, 1)
place b = (5, 3)
obstacle rover {
  start (3, 3)
  moves 1
  avoids stopped robot
  eventually leaves beyond 2 cells
}
agent cassie : biped {
  start a heading east
  task visit a then b forever
}
'''


def test_turning_on_the_spot_keeps_the_com_and_ends_at_the_heading() -> None:
    stand = runs._initial_stand(parse_mission(ROOMS, "rooms.stride"), 4.05, 9.45, 0.0)
    frames = runs.turn_in_place(stand, math.pi / 2, 10.0, 0.0)
    assert frames[-1].heading == pytest.approx(math.pi / 2)
    assert all(f.com == stand.com for f in frames)
    left, right = frames[-1].feet["left"], frames[-1].feet["right"]
    assert left[0] == pytest.approx(4.05 - 0.1305) and right[0] == pytest.approx(4.05 + 0.1305)
    assert left[2] == right[2] == 0.0
    report = playback.play(parse_mission(ROOMS, "rooms.stride"), frames)
    assert report.ik_residual_max < IK_BOUND and report.collisions == []


def test_a_certified_controller_run_is_walked_around_the_obstacle(tmp_path: Path) -> None:
    from stride.compiler.emit.build import compile_result
    from stride.compiler.emit.render import Provenance
    from stride.compiler.pipeline import check, load

    source = tmp_path / "small_pickup.stride"
    source.write_text(PICKUP)
    machine = compile_result(check(load(source), strategy=True), "small_pickup",
                             Provenance(source=str(source))).machine
    m = parse_mission(PICKUP, str(source))
    cells, obstacles = runs.machine_run(m, machine, 16, seed=1)
    assert len(cells["cassie"]) == len(obstacles["rover"]) == 16
    assert all(c != o for c, o in zip(cells["cassie"], obstacles["rover"], strict=True))
    frames = runs.cells_frames(m, cells, obstacles=obstacles, fps=8.0)
    assert {tuple(f.obstacles) for f in frames} == {("rover",)}
    report = playback.play(m, frames)
    assert report.collisions == [] and report.ik_residual_max < IK_BOUND
