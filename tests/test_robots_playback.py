"""Whole-scene playback: a planned walk posed by IK, collisions found or not, rendering."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from stride.dsl.check import Mission, parse_mission
from stride.dsl.diagnostics import StrideError
from stride.runtime.robots import mission_scene as ms
from stride.runtime.robots import playback, render, videos, walk

ROOT = Path(__file__).resolve().parent.parent
CDC = ROOT / "examples" / "cdc_pickup.stride"
AVAILABLE, REASON = render.rendering_available()

#: IK residual bound for a planned walk (CoM, soles and loop closures, metres)
IK_BOUND = 1e-6


@pytest.fixture(scope="module")
def cdc() -> tuple[Mission, ms.MissionScene]:
    m = parse_mission(CDC.read_text(), str(CDC))
    return m, ms.build_mission_scene(m)


def _start(m: Mission) -> tuple[float, float, float]:
    return ms.cell_center(m, m.agents[0].start)


def _walk(m: Mission, steps: int = 4, turn: float = 0.0) -> list[playback.SceneFrame]:
    x, y, _ = _start(m)
    plan = [(0.4, 0.0)] * steps + [(0.4, turn)] * (2 if turn else 0)
    return walk.walk_frames(plan, start=(x, y), fps=30.0)


def test_walk_frames_follow_the_plan() -> None:
    frames = walk.walk_frames([(0.4, 0.0)] * 3 + [(0.38, math.radians(22.5))], fps=50.0)
    times = np.array([f.t for f in frames])
    assert np.allclose(np.diff(times), 1 / 50)
    stances = [f.stance for f in frames]
    switches = [i for i in range(1, len(stances)) if stances[i] != stances[i - 1]]
    assert len(switches) == 4  # one contact switch per step
    for a, b in zip([0, *switches], [*switches, len(frames)], strict=True):
        planted = {frames[i].feet[frames[i].stance] for i in range(a, b)}
        assert len(planted) == 1  # the stance foot does not slide
        assert next(iter(planted))[2] == 0.0
    assert max(f.feet["left"][2] for f in frames) == pytest.approx(walk.SWING_LIFT, abs=5e-3)
    assert all(f.com[2] == pytest.approx(walk.COM_HEIGHT) for f in frames)
    assert frames[-1].heading == pytest.approx(math.radians(22.5))
    assert frames[-1].com[0] > 1.2  # four steps of about 0.4 m


def test_playback_of_a_walk_poses_cassie_and_is_clear(cdc: tuple[Mission, ms.MissionScene]) -> None:
    m, built = cdc
    frames = _walk(m, turn=math.radians(22.5))
    progress: list[tuple[int, int]] = []
    report = playback.play(m, frames, scene=built, progress=lambda i, n: progress.append((i, n)))
    assert report.frames == len(frames) and len(report.ik_residuals) == len(frames)
    assert report.ik_residual_max < IK_BOUND
    assert report.loop_error_mujoco < IK_BOUND  # MuJoCo's connect equalities agree
    assert report.collisions == []
    assert report.realtime_factor > 0 and report.video_path is None
    assert progress[0] == (1, len(frames)) and progress[-1] == (len(frames), len(frames))


def test_cassie_walked_into_a_wall_is_reported(cdc: tuple[Mission, ms.MissionScene]) -> None:
    m, built = cdc
    assert m.grid is not None and m.grid.cell_size is not None
    x, y, _ = _start(m)
    wall_x = 12 * m.grid.cell_size  # the map's east wall (column 12) begins here
    assert m.grid.kind((12, m.agents[0].start[1])) == "wall"
    frame = _walk(m)[0]
    shift = wall_x - x  # move the whole frame so Cassie's CoM is on the wall's face
    inside = replace(
        frame,
        com=(frame.com[0] + shift, frame.com[1], frame.com[2]),
        feet={k: (p[0] + shift, p[1], p[2]) for k, p in frame.feet.items()},
    )
    report = playback.play(m, [frame, inside], scene=built)
    assert report.collisions, "Cassie inside the wall was not reported"
    assert {c.frame for c in report.collisions} == {1}
    assert all(c.b.startswith("wall/") and c.a.startswith("cassie/") for c in report.collisions)
    assert all(c.depth > 1e-3 for c in report.collisions)


def test_an_obstacle_run_into_is_reported(cdc: tuple[Mission, ms.MissionScene]) -> None:
    m, built = cdc
    frames = _walk(m, steps=2)
    far = ms.cell_center(m, m.obstacles[0].start)[:2]
    on_cassie = frames[-1].com[:2]
    frames = [replace(f, obstacles={"mover": far}) for f in frames[:-1]]
    frames.append(replace(frames[-1], t=frames[-1].t + 1 / 30, obstacles={"mover": on_cassie}))
    report = playback.play(m, frames, scene=built)
    assert {c.frame for c in report.collisions} == {len(frames) - 1}
    assert {c.b for c in report.collisions} == {"obstacle/mover"}


def test_a_door_opens_when_resolved() -> None:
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
    m = parse_mission(text, "door.stride")
    x, y, _ = ms.cell_center(m, (3, 1))
    frame = walk.walk_frames([(0.3, 0.0)], start=(x - 0.15, y), fps=10.0)[0]
    frames = [replace(frame, t=0.1 * k, doors_open=frozenset({"gate"}) if k >= 2 else frozenset())
              for k in range(16)]
    report = playback.play(m, frames)
    hit = sorted({c.frame for c in report.collisions})
    assert hit and hit[0] == 0  # the closed door stands where Cassie is
    assert max(hit) < 2 + playback.DOOR_SECONDS / 0.1  # once swung open, the way is clear
    assert all(c.b.startswith("door/gate-") for c in report.collisions)


def test_the_quadrotor_follows_its_path_and_its_crash_is_reported() -> None:
    text = '''mission fly
world hall {
  cell 2 m
  map """
    ######
    #....#
    ######
  """
}
agent drone : quadcopter {
  start (1, 1) heading east
}
'''
    m = parse_mission(text, "fly.stride")
    x, y, z = ms.cell_center(m, (1, 1))
    frames = [
        playback.SceneFrame(t=k * 0.1, com=(0, 0, 0), heading=0.0, stance="left", feet={},
                            obstacles={}, quad=(x + 0.5 * k, y, z + ms.QUAD_ALTITUDE))
        for k in range(16)
    ]  # flies east into the wall at x = 10 m
    report = playback.play(m, frames)
    assert report.ik_residuals == ()  # no biped to pose
    hit = sorted({c.frame for c in report.collisions})
    assert hit and all(x + 0.5 * k + 0.4 > 10.0 for k in hit)  # the arms reach the wall
    assert all(c.a.startswith("drone/") and c.b.startswith("wall/") for c in report.collisions)


def test_malformed_frames_get_a_diagnostic(cdc: tuple[Mission, ms.MissionScene]) -> None:
    m, built = cdc
    frame = _walk(m)[0]
    with pytest.raises(StrideError, match="stance is 'middle'"):
        playback.play(m, [replace(frame, stance="middle")], scene=built)
    with pytest.raises(StrideError, match="no obstacle \\['ghost'\\]"):
        playback.play(m, [replace(frame, obstacles={"ghost": (0.0, 0.0)})], scene=built)
    with pytest.raises(StrideError, match="before the previous frame"):
        playback.play(m, [replace(frame, t=1.0), frame], scene=built)
    with pytest.raises(StrideError, match="CoM 0.98. m above her feet") as err:
        playback.play(m, [replace(frame, com=(*frame.com[:2], 0.985))], scene=built)
    assert "apex height h_apex" in (err.value.diagnostics[0].hint or "")
    with pytest.raises(StrideError, match="not finite"):
        playback.play(m, [replace(frame, com=(math.nan, 0.0, 0.8))], scene=built)


@pytest.mark.skipif(not AVAILABLE, reason=f"no offscreen OpenGL: {REASON}")
def test_playback_renders_frames_and_a_video(
    cdc: tuple[Mission, ms.MissionScene], tmp_path: Path
) -> None:
    m, built = cdc
    frames = _walk(m, steps=1)[::6]
    report = playback.play(m, frames, scene=built, render_dir=tmp_path, fps=5, width=160,
                           height=120)
    pngs = sorted(tmp_path.glob("frame_*.png"))
    assert len(pngs) == len(frames)
    image = np.asarray(Image.open(pngs[0]))
    assert image.shape == (120, 160, 3) and image.std() > 5  # not a blank frame
    assert report.video_path is not None and report.video_path.stat().st_size > 1000
    assert report.video_path.suffix == (".mp4" if render.mp4_available() else ".gif")


def test_the_demo_walk_stays_clear_of_the_walls(cdc: tuple[Mission, ms.MissionScene]) -> None:
    m, built = cdc
    assert m.grid is not None and m.grid.cell_size is not None
    frames = videos.walk_on_map(m, fps=10.0)
    wall_x = 12 * m.grid.cell_size  # the first wall east of the start
    assert frames[-1].com[0] > _start(m)[0] + 2.0  # it walks several steps
    assert max(max(f.com[0], *(p[0] for p in f.feet.values())) for f in frames) < wall_x - 0.5
    report = playback.play(m, frames, scene=built)
    assert report.collisions == [] and report.ik_residual_max < IK_BOUND


@pytest.mark.skipif(not AVAILABLE, reason=f"no offscreen OpenGL: {REASON}")
def test_a_colliding_run_gets_no_video(
    cdc: tuple[Mission, ms.MissionScene], tmp_path: Path
) -> None:
    m, built = cdc
    frame = _walk(m, steps=1)[0]
    into = replace(frame, obstacles={"mover": frame.com[:2]})
    with pytest.raises(StrideError, match="the run collides: in frame 0"):
        videos.scene_video(m, [into], tmp_path / "crash.mp4", width=64, height=48, scene=built)
    assert not list(tmp_path.iterdir())
    video, report = videos.scene_video(m, [frame, replace(frame, t=0.1)], tmp_path / "ok.mp4",
                                       width=64, height=48, scene=built)
    assert video.exists() and video.stat().st_size > 0 and report.collisions == []


STAIRS = '''mission up
world two_floors {
  cell 2 m
  legend { '/': stairs(up 0.2 m)  'u': free(height 0.4 m) }
  map """
    #########
    #../uuuu#
    #########
  """
}
agent cassie : biped {
  start (1, 1) heading east
}
'''


def test_cassie_walks_up_the_stairs_on_their_treads() -> None:
    m = parse_mission(STAIRS, "up.stride")
    frames = videos.walk_on_map(m, fps=10.0, max_steps=16)
    planted = {f.feet[f.stance] for f in frames}
    assert all(p[2] == pytest.approx(ms.ground_at(m, p[0], p[1])) for p in planted)
    assert max(p[2] for p in planted) == pytest.approx(0.4)  # it reaches the upper floor
    assert frames[-1].com[2] == pytest.approx(0.4 + walk.COM_HEIGHT)
    report = playback.play(m, frames)
    assert report.ik_residual_max < IK_BOUND and report.loop_error_mujoco < IK_BOUND
    assert report.collisions == []
