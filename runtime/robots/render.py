"""Offscreen rendering with ``mujoco.Renderer``: PNG frames, GIF (Pillow) and MP4 (ffmpeg).

The GL back end is chosen when ``stride.runtime.robots`` is imported (:mod:`.gl`);
:func:`rendering_available` says whether rendering can work here and why not. Frames are
``(height, width, 3)`` uint8 arrays. MP4 needs an ``ffmpeg`` executable on ``PATH``
(:func:`mp4_available`); GIF always works.
"""

from __future__ import annotations

import shutil
import subprocess
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from numpy.typing import NDArray
from PIL import Image
from stride.runtime.robots import gl

Frame = NDArray[np.uint8]


class RenderError(RuntimeError):
    """Rendering or video writing is not possible (no GL, no writer), with the reason."""


def rendering_available() -> tuple[bool, str]:
    """Whether offscreen rendering works in this process, and the reason."""
    status = gl.STATUS
    return status.usable, f"MUJOCO_GL={status.backend or '(default)'}: {status.reason}"


def mp4_available() -> bool:
    return shutil.which("ffmpeg") is not None


@dataclass(frozen=True)
class Camera:
    """A free camera looking at ``lookat`` from ``distance`` metres, ``azimuth`` and
    ``elevation`` in degrees (MuJoCo's convention: elevation negative looks down)."""

    lookat: tuple[float, float, float] = (0.0, 0.0, 0.8)
    distance: float = 3.0
    azimuth: float = 135.0
    elevation: float = -15.0

    def to_mjv(self) -> mujoco.MjvCamera:
        cam = mujoco.MjvCamera()
        cam.type = mujoco.mjtCamera.mjCAMERA_FREE
        cam.lookat[:] = self.lookat
        cam.distance = self.distance
        cam.azimuth = self.azimuth
        cam.elevation = self.elevation
        return cam


class OffscreenRenderer:
    """A ``mujoco.Renderer`` with a fixed size; use as a context manager to free GL."""

    def __init__(self, model: mujoco.MjModel, width: int = 640, height: int = 480) -> None:
        ok, why = rendering_available()
        if not ok:
            raise RenderError(f"cannot render: {why}")
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            model.vis.global_.offwidth = max(width, model.vis.global_.offwidth)
            model.vis.global_.offheight = max(height, model.vis.global_.offheight)
        gl.adopt_late()
        try:
            self._renderer = mujoco.Renderer(model, height=height, width=width)
        except Exception as exc:  # GL failures surface as assorted exception types
            raise RenderError(f"cannot create a {width}x{height} renderer ({why}): {exc}") from exc
        self.width, self.height = width, height

    def render(self, data: mujoco.MjData, camera: Camera | None = None) -> Frame:
        """One RGB frame of ``data`` (whose kinematics must be current)."""
        self._renderer.update_scene(data, camera=(camera or Camera()).to_mjv())
        return np.array(self._renderer.render(), dtype=np.uint8)

    def close(self) -> None:
        self._renderer.close()

    def __enter__(self) -> OffscreenRenderer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def save_png(path: str | Path, frame: Frame) -> Path:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(frame).save(p, format="PNG")
    return p


def write_frames(
    directory: str | Path, frames: Iterable[Frame], *, stem: str = "frame"
) -> list[Path]:
    """Write ``stem_00000.png``, ``stem_00001.png``, ... into ``directory``."""
    return [save_png(Path(directory) / f"{stem}_{i:05d}.png", f) for i, f in enumerate(frames)]


def write_gif(path: str | Path, frames: Sequence[Frame], fps: float = 25.0) -> Path:
    """An animated GIF (looping), ``fps`` frames per second (GIF rounds to 10 ms)."""
    if not frames:
        raise RenderError(f"{path}: no frames to write")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    images = [Image.fromarray(f) for f in frames]
    images[0].save(
        p,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        loop=0,
        duration=max(10, int(round(1000.0 / fps))),
        optimize=False,
    )
    return p


def write_mp4(path: str | Path, frames: Sequence[Frame], fps: float = 25.0) -> Path:
    """An H.264 MP4 through ``ffmpeg`` (raw RGB piped in); :class:`RenderError` without it."""
    exe = shutil.which("ffmpeg")
    if exe is None:
        raise RenderError(f"{path}: writing MP4 needs ffmpeg on PATH; write a .gif instead")
    if not frames:
        raise RenderError(f"{path}: no frames to write")
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    h, w = frames[0].shape[:2]
    cmd = [
        exe,
        "-y",
        "-loglevel",
        "error",
        "-f",
        "rawvideo",
        "-pix_fmt",
        "rgb24",
        "-s",
        f"{w}x{h}",
        "-r",
        f"{fps}",
        "-i",
        "-",
        "-vf",
        "pad=ceil(iw/2)*2:ceil(ih/2)*2",
        "-pix_fmt",
        "yuv420p",
        "-c:v",
        "libx264",
        str(p),
    ]
    raw = b"".join(np.ascontiguousarray(f).tobytes() for f in frames)
    done = subprocess.run(cmd, input=raw, capture_output=True, check=False)
    if done.returncode != 0:
        raise RenderError(f"{path}: ffmpeg failed: {done.stderr.decode(errors='replace').strip()}")
    return p


def write_video(path: str | Path, frames: Sequence[Frame], fps: float = 25.0) -> Path:
    """Write ``.gif`` or ``.mp4`` by the file suffix."""
    suffix = Path(path).suffix.lower()
    if suffix == ".gif":
        return write_gif(path, frames, fps)
    if suffix == ".mp4":
        return write_mp4(path, frames, fps)
    raise RenderError(f"{path}: unknown video format {suffix!r}; use .gif or .mp4")
