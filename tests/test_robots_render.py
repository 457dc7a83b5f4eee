"""Offscreen rendering: a frame of Cassie standing, PNG and GIF files."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from stride.runtime.robots import cassie, render, scene
from stride.runtime.robots.pinocchio_model import build_pinocchio

AVAILABLE, REASON = render.rendering_available()
needs_gl = pytest.mark.skipif(not AVAILABLE, reason=f"no offscreen OpenGL: {REASON}")


def _scene(with_cassie: bool) -> scene.Scene:
    agents = []
    if with_cassie:
        q = cassie.standing_pose(build_pinocchio(cassie.cassie_tree())).q
        agents.append(scene.Agent("cassie", cassie.cassie_tree(), q=q))
    return scene.build_scene(scene.SceneGeometry(floor_size=(4.0, 4.0), agents=agents))


@needs_gl
def test_renders_cassie_standing(tmp_path: Path) -> None:
    camera = render.Camera(lookat=(0.0, 0.0, 0.6), distance=2.4, azimuth=120, elevation=-10)
    frames = {}
    for with_cassie in (False, True):
        layout = _scene(with_cassie)
        with render.OffscreenRenderer(layout.model, 160, 120) as renderer:
            frames[with_cassie] = renderer.render(layout.make_data(), camera)
    empty, robot = frames[False], frames[True]
    assert robot.shape == (120, 160, 3) and robot.dtype == np.uint8
    changed = np.abs(robot.astype(int) - empty.astype(int)).sum(axis=2) > 30
    assert 0.03 < changed.mean() < 0.6  # the robot covers part of the picture
    rows, cols = np.nonzero(changed)
    assert rows.max() - rows.min() > 50  # tall: legs to pelvis
    path = render.save_png(tmp_path / "cassie.png", robot)
    assert np.array_equal(np.asarray(Image.open(path)), robot)


def test_gif_round_trip(tmp_path: Path) -> None:
    frames = [np.full((8, 10, 3), 40 * k, dtype=np.uint8) for k in range(4)]
    path = render.write_video(tmp_path / "clip.gif", frames, fps=10)
    with Image.open(path) as gif:
        assert gif.n_frames == 4 and gif.size == (10, 8)
    pngs = render.write_frames(tmp_path / "frames", frames)
    assert [p.name for p in pngs] == [f"frame_{k:05d}.png" for k in range(4)]


def test_video_errors(tmp_path: Path) -> None:
    with pytest.raises(render.RenderError, match=r"unknown video format '\.avi'"):
        render.write_video(tmp_path / "clip.avi", [np.zeros((2, 2, 3), np.uint8)])
    with pytest.raises(render.RenderError, match="no frames to write"):
        render.write_gif(tmp_path / "clip.gif", [])
    if not render.mp4_available():
        with pytest.raises(render.RenderError, match="writing MP4 needs ffmpeg"):
            render.write_mp4(tmp_path / "clip.mp4", [np.zeros((2, 2, 3), np.uint8)])
