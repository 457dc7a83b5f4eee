"""Whole-scene playback: Cassie following its plan, the quadrotor its path, obstacles moving.

A plan reaches this module as a sequence of :class:`SceneFrame` (the world frame of
:func:`stride.runtime.robots.mission_scene.cell_center`). :func:`play` builds the mission's
scene once, then for every frame poses Cassie by inverse kinematics (warm-started from the
previous frame), the quadrotor's free-flyer, the obstacles' mocap bodies and the doors, runs
``mj_forward`` and checks for collisions (a robot penetrating a wall, door, obstacle or another
robot). Collisions are reported, not raised: the caller decides whether they are a failure.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import mujoco
import numpy as np
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.robots import cassie, mission_scene
from stride.runtime.robots.ik import IkResult, IkTargets, flat_pose
from stride.runtime.robots.mission_scene import MissionScene
from stride.runtime.robots.render import (
    Camera,
    OffscreenRenderer,
    mp4_available,
    save_png,
    write_video,
)
from stride.runtime.robots.transforms import Matrix, quat_wxyz, yaw_matrix

IK_ITERATIONS = 20
"""Inverse-kinematics iterations per frame (warm-started, a few suffice)."""
PLANTED = 1e-3
"""A foot that moved less than this (m) since the last frame is planted and keeps its yaw."""
DOOR_SECONDS = 1.0
"""A resolved door takes this long to swing open."""


@dataclass(frozen=True)
class SceneFrame:
    """One instant of a plan, in the mission's world frame (metres, radians)."""

    t: float
    """Seconds since start."""
    com: tuple[float, float, float]
    """Cassie's centre of mass. Its height is Cassie's, about 0.86 m above the ground when
    walking (:data:`stride.runtime.robots.walk.COM_HEIGHT`), not the PIPM's apex height
    ``h_apex`` = 0.985 m, which Cassie's legs cannot reach with the feet a step apart."""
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
    """Wall-clock seconds of the frame loop (posing, checking, rendering; building the scene
    is not counted)."""
    realtime_factor: float
    """Plan seconds (first to last frame) per wall-clock second of the loop (above 1: faster
    than real time)."""
    collisions: list[Collision] = field(default_factory=list)
    ik_residual_max: float = 0.0
    """Worst IK residual over all frames (metres: CoM, feet, loop closures)."""
    video_path: Path | None = None
    ik_residuals: tuple[float, ...] = ()
    """Each frame's IK residual (empty when the mission has no biped)."""
    loop_error_mujoco: float = 0.0
    """Worst violation of Cassie's loop closures (MuJoCo's connect equalities, metres) over
    all frames: the IK's loop residual checked independently in MuJoCo."""


class CassiePoser:
    """Poses Cassie frame by frame by inverse kinematics, warm-started from the last frame.

    A planted foot keeps the yaw it landed with (so the stance foot does not twist while the
    heading turns); a foot that moved takes the frame's heading."""

    def __init__(self) -> None:
        self.robot = mission_scene.cassie_robot()
        self.ik = cassie.cassie_ik(self.robot, max_iterations=IK_ITERATIONS)
        self.sole = {side: cassie.sole_frame(side) for side in cassie.SIDES}
        self.q: Matrix | None = None
        self.last_feet: dict[str, tuple[tuple[float, float, float], float]] = {}

    def targets(self, frame: SceneFrame) -> IkTargets:
        feet = {}
        for side, pos in frame.feet.items():
            yaw = frame.heading
            last = self.last_feet.get(side)
            if last is not None and math.dist(last[0], pos) < PLANTED:
                yaw = last[1]
            self.last_feet[side] = (pos, yaw)
            feet[self.sole[side]] = flat_pose(pos, yaw)
        return IkTargets(
            feet=feet, com=np.array(frame.com), root_rotation=yaw_matrix(frame.heading)
        )

    def pose(self, frame: SceneFrame, ground: float) -> IkResult:
        if self.q is None:
            q0 = mission_scene.standing_at(frame.com[0], frame.com[1], ground, frame.heading)
            self.ik.posture = q0.copy()
        else:
            q0 = self.q
        result = self.ik.solve(self.targets(frame), q0)
        self.q = result.q
        return result


def _check_frames(frames: Sequence[SceneFrame], obstacles: set[str], doors: set[str]) -> None:
    problems = []
    last = -math.inf
    for i, f in enumerate(frames):
        if f.stance not in ("left", "right"):
            problems.append(f"frame {i}: stance is {f.stance!r}, not 'left' or 'right'")
        if set(f.feet) - {"left", "right"}:
            problems.append(f"frame {i}: feet are named {sorted(f.feet)}; use 'left', 'right'")
        unknown = set(f.obstacles) - obstacles
        if unknown:
            problems.append(f"frame {i}: the mission has no obstacle {sorted(unknown)} "
                            f"(obstacles: {sorted(obstacles) or 'none'})")
        unknown = set(f.doors_open) - doors
        if unknown:
            problems.append(f"frame {i}: the mission has no door {sorted(unknown)} "
                            f"(doors: {sorted(doors) or 'none'})")
        values = [f.t, *f.com, f.heading, *(c for p in f.feet.values() for c in p)]
        if f.quad is not None:
            values += list(f.quad)
        if not all(math.isfinite(v) for v in values):
            problems.append(f"frame {i}: a time, position or heading is not finite")
        if f.t < last:
            problems.append(f"frame {i}: time {f.t:g} s is before the previous frame's {last:g} s")
        last = f.t
        if len(problems) >= 5:
            break
    if problems:
        raise StrideError([
            Diagnostic.error(p, hint="scene frames come from the plan; see "
                             "stride.runtime.robots.playback.SceneFrame") for p in problems
        ])


COM_RANGE = (0.6, 0.93)
"""Heights of Cassie's CoM above her feet (their mean height, m) that her legs can reach."""


def _check_heights(mission: Mission, frames: Sequence[SceneFrame]) -> None:
    for i, f in enumerate(frames):
        if f.feet:
            base = sum(p[2] for p in f.feet.values()) / len(f.feet)
        else:
            base = mission_scene.ground_at(mission, f.com[0], f.com[1])
        h = f.com[2] - base
        if not COM_RANGE[0] <= h <= COM_RANGE[1]:
            hint = ("0.985 m is the PIPM's apex height h_apex, not Cassie's CoM: Cassie's CoM "
                    "walks about 0.86 m above the ground (stride.runtime.robots.walk."
                    "COM_HEIGHT)" if abs(h - 0.985) < 0.05 else
                    "Cassie's CoM walks about 0.86 m above the ground "
                    "(stride.runtime.robots.walk.COM_HEIGHT)")
            raise StrideError(Diagnostic.error(
                f"frame {i} (t = {f.t:.2f} s) puts Cassie's CoM {h:.3f} m above her feet at "
                f"({f.com[0]:.2f}, {f.com[1]:.2f}); her legs reach {COM_RANGE[0]}–"
                f"{COM_RANGE[1]} m", hint=hint))


def follow_camera(frame: SceneFrame, previous: Camera | None = None,
                  distance: float = 3.5) -> Camera:
    """A camera looking at Cassie (and the quadrotor, if any: at their midpoint, from farther
    the farther apart they are) from the south-east, smoothed from ``previous``."""
    look = np.array(frame.com, dtype=float)
    elevation = -35.0
    if frame.quad is not None:
        quad = np.array(frame.quad, dtype=float)
        distance = max(distance, 1.3 * float(np.linalg.norm(quad[:2] - look[:2])) + 2.0)
        look = 0.5 * (look + quad)
        elevation = -50.0
    if previous is not None:
        look = 0.8 * np.array(previous.lookat) + 0.2 * look
        distance = 0.9 * previous.distance + 0.1 * distance
    return Camera((float(look[0]), float(look[1]), float(look[2])), distance, 135.0, elevation)


def play(
    mission: Mission,
    frames: Sequence[SceneFrame],
    *,
    render_dir: str | Path | None = None,
    video: bool = True,
    fps: float = 30.0,
    progress: Callable[[int, int], None] | None = None,
    width: int = 480,
    height: int = 360,
    camera: Callable[[SceneFrame, Camera | None], Camera] | None = None,
    scene: MissionScene | None = None,
    shadows: bool = False,
    render_every: int = 1,
) -> PlaybackReport:
    """Play ``frames`` in ``mission``'s scene (see the module docstring).

    With ``render_dir``, every frame is rendered (``width`` × ``height``, the ``camera``
    function of the frame and the previous camera, default :func:`follow_camera`) to
    ``render_dir/frame_00000.png``…, and with ``video`` also to ``render_dir/playback.mp4``
    (``.gif`` where ffmpeg is missing) at ``fps`` frames per second; without ``shadows`` (and
    without multisampling) a software-GL frame renders about ten times faster. ``scene`` reuses
    a built :class:`~stride.runtime.robots.mission_scene.MissionScene`. ``render_every`` renders
    only every n-th frame (a faster-than-real-time video; every frame is still checked). Raises
    :class:`~stride.dsl.diagnostics.StrideError` for malformed frames and
    :class:`~stride.runtime.robots.render.RenderError` when rendering is impossible."""
    ms = scene or mission_scene.build_mission_scene(mission)
    _check_frames(frames, {o.name for o in mission.obstacles}, set(ms.doors))
    if ms.bipeds:
        _check_heights(mission, frames)
    model, sc = ms.scene.model, ms.scene
    data = sc.make_data()
    poser = CassiePoser() if ms.bipeds else None
    renderer = None
    out_dir = None
    saved = (model.light_castshadow.copy(), int(model.vis.quality.offsamples))
    if render_dir is not None:
        out_dir = Path(render_dir)
        out_dir.mkdir(parents=True, exist_ok=True)
        if not shadows:
            model.light_castshadow[:] = 0
            model.vis.quality.offsamples = 0
        try:
            renderer = OffscreenRenderer(model, width, height)
        except BaseException:
            model.light_castshadow[:], model.vis.quality.offsamples = saved
            raise
    images = []
    cam: Camera | None = None
    collisions: list[Collision] = []
    residuals: list[float] = []
    loops_mujoco = 0.0
    opened: dict[str, float] = {}
    quad_yaw = 0.0
    last_quad: tuple[float, float, float] | None = None
    started = time.perf_counter()
    try:
        for i, frame in enumerate(frames):
            if poser is not None:
                result = poser.pose(frame, mission_scene.ground_at(mission, *frame.com[:2]))
                residuals.append(max(result.com_error, result.foot_position_error,
                                     result.loop_error))
                sc.set_agent(data, ms.bipeds[0], result.q)
            if ms.quads and frame.quad is not None:
                if last_quad is not None and math.dist(last_quad[:2], frame.quad[:2]) > 1e-4:
                    quad_yaw = math.atan2(frame.quad[1] - last_quad[1],
                                          frame.quad[0] - last_quad[0])
                last_quad = frame.quad
                w, x, y, z = quat_wxyz(yaw_matrix(quad_yaw))
                sc.set_agent(data, ms.quads[0], np.array([*frame.quad, x, y, z, w]))
            for name, (ox, oy) in frame.obstacles.items():
                sc.set_obstacle(data, name, ox, oy)
            for name, leaves in ms.doors.items():
                if name in frame.doors_open:
                    opened.setdefault(name, frame.t)
                share = min(1.0, (frame.t - opened[name]) / DOOR_SECONDS) if name in opened else 0.0
                for leaf, angle in leaves:
                    sc.set_door(data, leaf, share * angle)
            mujoco.mj_forward(model, data)
            collisions += [Collision(i, c.geom, c.other, c.depth) for c in sc.collisions(data)]
            equality = data.efc_type[: data.nefc] == mujoco.mjtConstraint.mjCNSTR_EQUALITY
            if equality.any():  # Cassie's loops, as MuJoCo's connect equalities see them
                loops_mujoco = max(loops_mujoco, float(np.abs(data.efc_pos[: data.nefc]
                                                              [equality]).max()))
            if renderer is not None:
                cam = (camera or follow_camera)(frame, cam)  # every frame: smooth at any speed
            if renderer is not None and out_dir is not None and i % max(1, render_every) == 0:
                image = renderer.render(data, cam)
                save_png(out_dir / f"frame_{i // max(1, render_every):05d}.png", image)
                if video:
                    images.append(image)
            if progress is not None:
                progress(i + 1, len(frames))
    finally:
        if renderer is not None:
            renderer.close()
            model.light_castshadow[:], model.vis.quality.offsamples = saved
    seconds = time.perf_counter() - started
    video_path = None
    if out_dir is not None and video and images:
        suffix = ".mp4" if mp4_available() else ".gif"
        video_path = write_video(out_dir / f"playback{suffix}", images, fps)
    span = (frames[-1].t - frames[0].t) if frames else 0.0
    return PlaybackReport(
        frames=len(frames),
        seconds=seconds,
        realtime_factor=span / seconds if seconds > 0 else math.inf,
        collisions=collisions,
        ik_residual_max=max(residuals, default=0.0),
        video_path=video_path,
        ik_residuals=tuple(residuals),
        loop_error_mujoco=loops_mujoco,
    )
