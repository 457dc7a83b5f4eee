"""Whole-scene playback: Cassie following its plan, the quadrotor its path, obstacles moving.

A plan reaches this module as a sequence of :class:`SceneFrame` (the world frame of
:func:`stride.runtime.robots.mission_scene.cell_center`). :func:`play` builds the mission's
scene once, then for every frame poses Cassie by inverse kinematics (warm-started from the
previous frame), the quadrotor's free-flyer, the obstacles' mocap bodies and the doors, runs
``mj_forward`` and checks for collisions (a robot penetrating a wall, door, obstacle or another
robot). Collisions are reported, not raised: the caller decides whether they are a failure.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from stride.dsl.check import Mission


@dataclass(frozen=True)
class SceneFrame:
    """One instant of a plan, in the mission's world frame (metres, radians)."""

    t: float
    """Seconds since start."""
    com: tuple[float, float, float]
    """Cassie's centre of mass."""
    heading: float
    """Cassie's yaw (0 = east, counter-clockwise positive)."""
    stance: str
    """``"left"`` or ``"right"``."""
    feet: dict[str, tuple[float, float, float]]
    """``"left"``/``"right"`` sole positions."""
    obstacles: dict[str, tuple[float, float]]
    """Moving obstacles' centres by mission name (x, y)."""
    quad: tuple[float, float, float] | None = None
    """The quadrotor's position, if the mission has one."""
    doors_open: frozenset[str] = frozenset()
    """Resolvable doors already opened (mission names)."""


class Collision(NamedTuple):
    """A robot penetrating something in frame ``frame`` (index into the frames played): the
    robot's geom ``a``, the other geom ``b`` and the penetration depth in metres."""

    frame: int
    a: str
    b: str
    depth: float


@dataclass(frozen=True)
class PlaybackReport:
    frames: int
    seconds: float
    """Wall-clock seconds the playback took."""
    realtime_factor: float
    """Simulated seconds per wall-clock second (above 1: faster than real time)."""
    collisions: list[Collision] = field(default_factory=list)
    ik_residual_max: float = 0.0
    """Worst IK residual over all frames (metres: CoM, feet, loop closures)."""
    video_path: Path | None = None


def play(
    mission: Mission,
    frames: Sequence[SceneFrame],
    *,
    render_dir: str | Path | None = None,
    video: bool = True,
    fps: float = 30.0,
    progress: Callable[[int, int], None] | None = None,
) -> PlaybackReport:
    """Play ``frames`` in ``mission``'s scene (see the module docstring)."""
    raise NotImplementedError("playback is being written (issue #10)")
