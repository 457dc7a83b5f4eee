"""Short videos of missions: a planned walk on a mission's map, a coordination run, or any
run's scene frames.

:func:`scene_video` renders a sequence of :class:`~stride.runtime.robots.playback.SceneFrame`
(from the action planner, the coordination runs or :func:`walk_on_map`) into one MP4 (GIF where
ffmpeg is missing), at a low resolution that software OpenGL renders in well under a second a
frame, and refuses to write a video of a run that collides. :func:`walk_video` is the demo's:
Cassie walking from its start cell along its heading on a mission's map, as far as the map
lets it (phase-space plan, :mod:`~stride.runtime.robots.walk`); :func:`coordination_video` a
multi-agent mission run by the coordination layer (case study 1 by default);
:func:`navigation_video` a certified navigation controller's run (the CDC pick-up by default).
"""

from __future__ import annotations

import math
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from pathlib import Path

from stride.dsl.check import Mission, parse_mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.robots import mission_scene
from stride.runtime.robots.mission_scene import MissionScene
from stride.runtime.robots.playback import PlaybackReport, SceneFrame, play
from stride.runtime.robots.plots import plot_run
from stride.runtime.robots.render import RenderError, mp4_available
from stride.runtime.robots.walk import walk_frames

STEP = 0.4
"""Step length of the demo walk (m; one of Table 3.2's lengths rounded)."""
MARGIN = 0.7
"""How far short of the first wall ahead the demo walk stops (m)."""
DEFAULT_MISSION = Path(__file__).resolve().parents[2] / "examples" / "cdc_pickup.stride"


def walk_on_map(mission: Mission, *, agent: str | None = None, fps: float = 15.0,
                max_steps: int = 10) -> list[SceneFrame]:
    """Scene frames of the mission's biped (``agent``, default the first) walking straight from
    its start cell along its start heading, up to ``max_steps`` steps of :data:`STEP` and no
    nearer than :data:`MARGIN` to the first wall or map edge ahead; a quadcopter, if any,
    hovers above its start and the obstacles stay at theirs."""
    grid = mission.grid
    bipeds = [a for a in mission.agents if a.kind == "biped" and agent in (None, a.name)]
    if grid is None or grid.cell_size is None or not bipeds:
        raise StrideError(Diagnostic.error(
            f"mission '{mission.name}' has no {'biped ' + repr(agent) if agent else 'biped'} "
            "on a map with a cell size to walk",
            mission.span, hint="add a world with 'cell …' and an 'agent NAME : biped' block"))
    walker = bipeds[0]
    heading = mission_scene.HEADINGS.get(walker.heading, 0.0)
    dc, dr = round(math.cos(heading)), -round(math.sin(heading))
    col, row = walker.start
    free = 0
    while grid.contains((col + dc * (free + 1), row + dr * (free + 1))) and grid.kind(
            (col + dc * (free + 1), row + dr * (free + 1))) != "wall":
        free += 1
    room = (free + 0.5) * grid.cell_size - MARGIN
    steps = max(1, min(max_steps, int(room // STEP)))
    x, y, z = mission_scene.cell_center(mission, walker.start)
    quads = [a for a in mission.agents if a.kind == "quadcopter"]
    quad = None
    if quads:
        qx, qy, qz = mission_scene.cell_center(mission, quads[0].start)
        quad = (qx, qy, qz + mission_scene.QUAD_ALTITUDE)

    def ground(px: float, py: float) -> float:
        return mission_scene.ground_at(mission, px, py)

    frames = walk_frames([(STEP, 0.0)] * steps, start=(x, y), heading=heading, fps=fps,
                         ground=ground)
    if quad is None:
        return frames
    return [SceneFrame(f.t, f.com, f.heading, f.stance, f.feet, f.obstacles, quad, f.doors_open)
            for f in frames]


def scene_video(
    mission: Mission,
    frames: Sequence[SceneFrame],
    out: str | Path,
    *,
    fps: float = 15.0,
    width: int = 320,
    height: int = 240,
    keep_frames: bool = False,
    progress: Callable[[int, int], None] | None = None,
    scene: MissionScene | None = None,
    speed: float = 1.0,
) -> tuple[Path, PlaybackReport]:
    """Render ``frames`` of ``mission`` to the video ``out`` (its suffix becomes ``.gif`` when
    ffmpeg is missing) and its top-down picture (:func:`~stride.runtime.robots.plots.
    plot_run`) beside it as ``.png``. With ``keep_frames`` the PNG frames stay in ``out``'s
    stem directory;
    ``scene`` reuses a built scene; ``speed`` above 1 plays the run faster (every frame is
    still checked, every n-th rendered), for frames sampled at ``fps``.
    Raises :class:`StrideError` if the run collides (the collision named), and
    :class:`~stride.runtime.robots.render.RenderError` where no GL is available."""
    out = Path(out)
    if not mp4_available():
        out = out.with_suffix(".gif")
    frames_dir = out.with_suffix("") if keep_frames else Path(tempfile.mkdtemp(prefix="stride-"))
    try:
        report = play(mission, frames, render_dir=frames_dir, fps=fps, width=width,
                      height=height, progress=progress, scene=scene,
                      render_every=max(1, round(speed)))
        if report.collisions:
            first = report.collisions[0]
            raise StrideError(Diagnostic.error(
                f"the run collides: in frame {first.frame} (t = {frames[first.frame].t:.2f} s) "
                f"{first.a} penetrates {first.b} by {first.depth * 1000:.0f} mm "
                f"({len(report.collisions)} contacts in all)", mission.span,
                hint="the plan or its frames are wrong; no video of a colliding run is written"))
        if report.video_path is None:
            raise RenderError(f"{out}: no frames were rendered")
        out.parent.mkdir(parents=True, exist_ok=True)
        shutil.move(str(report.video_path), out)
        plot_run(mission, frames, out.with_suffix(".png"), report)
        return out, report
    finally:
        if not keep_frames:
            shutil.rmtree(frames_dir, ignore_errors=True)


def walk_video(
    out_dir: str | Path,
    mission_path: str | Path = DEFAULT_MISSION,
    *,
    fps: float = 15.0,
    width: int = 320,
    height: int = 240,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """The demo's video: Cassie's walk on ``mission_path``'s map (:func:`walk_on_map`) as
    ``out_dir/<mission>-walk.mp4`` (or ``.gif``)."""
    path = Path(mission_path)
    mission = parse_mission(path.read_text(encoding="utf-8"), str(path))
    frames = walk_on_map(mission, fps=fps)
    video, _ = scene_video(mission, frames, Path(out_dir) / f"{mission.name}-walk.mp4", fps=fps,
                           width=width, height=height, progress=progress)
    return video


CASE_STUDY_1 = DEFAULT_MISSION.parent / "coop_case1.stride"


def coordination_video(
    out_dir: str | Path,
    mission_path: str | Path = CASE_STUDY_1,
    *,
    steps: int = 20,
    fps: float = 10.0,
    speed: float = 4.0,
    width: int = 320,
    height: int = 240,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """A video of a multi-agent mission run by the coordination layer for ``steps`` steps
    (default: case study 1, the door: the quadrotor finds it closed, Cassie pushes it open)
    as ``out_dir/<mission>.mp4``, ``speed`` times faster than real time."""
    from stride.compiler.abstractions.multiagent import team_of
    from stride.runtime.coordination.coordinator import coordinate
    from stride.runtime.robots.runs import run_frames

    path = Path(mission_path)
    mission = parse_mission(path.read_text(encoding="utf-8"), str(path))
    run = coordinate(team_of(mission), steps)
    frames = run_frames(mission, run, fps=fps)
    video, _ = scene_video(mission, frames, Path(out_dir) / f"{mission.name}.mp4", fps=fps,
                           width=width, height=height, progress=progress, speed=speed)
    return video


def navigation_video(
    out_dir: str | Path,
    mission_path: str | Path = DEFAULT_MISSION,
    *,
    machine: object | None = None,
    steps: int = 20,
    seed: int = 0,
    fps: float = 10.0,
    speed: float = 5.0,
    width: int = 320,
    height: int = 240,
    progress: Callable[[int, int], None] | None = None,
) -> Path:
    """A video of a mission's certified navigation controller at work (default: the CDC
    pick-up and drop-off): ``steps`` moves of a random run of its machine (``seed``; the
    obstacle's moves are the environment's, chosen among those the game allows), Cassie
    walking them and the obstacle driving, ``speed`` times faster than real time, as
    ``out_dir/<mission>.mp4``. ``machine`` is the compiled controller's machine
    (:attr:`stride.compiler.emit.build.Compiled.machine`); without it the mission is compiled
    here (tens of seconds for the CDC map)."""
    from stride.runtime.robots.runs import cells_frames, machine_run

    path = Path(mission_path)
    mission = parse_mission(path.read_text(encoding="utf-8"), str(path))
    if machine is None:
        from stride.compiler.emit.build import compile_result
        from stride.compiler.emit.render import Provenance
        from stride.compiler.pipeline import check, load

        result = check(load(path), strategy=True)
        machine = compile_result(result, mission.name, Provenance(source=str(path))).machine
    cells, obstacles = machine_run(mission, machine, steps, seed=seed)
    frames = cells_frames(mission, cells, obstacles=obstacles, fps=fps)
    video, _ = scene_video(mission, frames, Path(out_dir) / f"{mission.name}.mp4", fps=fps,
                           width=width, height=height, progress=progress, speed=speed)
    return video


def demo_videos(
    out_dir: str | Path,
    *,
    pickup_machine: object | None = None,
    log: Callable[[str], None] = print,
) -> dict[str, Path | str]:
    """The demo's videos in ``out_dir``: Cassie's walk on the CDC map, the certified CDC
    pick-up controller at work (only with ``pickup_machine``, the compiled machine the demo
    already has; compiling it here would take tens of seconds) and case study 1. Returns each
    video's path, or the reason it was not made (no GL here, no machine); ``log`` reports
    progress."""
    from stride.runtime.robots.render import rendering_available

    ok, why = rendering_available()
    names = ("walk", "pickup", "case_study_1")
    if not ok:
        log(f"videos: skipped, no offscreen OpenGL ({why})")
        return {name: f"no offscreen OpenGL: {why}" for name in names}
    out: dict[str, Path | str] = {}

    def bar(name: str) -> Callable[[int, int], None]:
        def report(i: int, n: int) -> None:
            if i == n or i % max(1, n // 4) == 0:
                log(f"videos: {name} {i}/{n} frames")
        return report

    jobs: list[tuple[str, Callable[[], Path]]] = [
        ("walk", lambda: walk_video(out_dir, progress=bar("walk"))),
        ("case_study_1", lambda: coordination_video(out_dir, progress=bar("case study 1"))),
    ]
    if pickup_machine is not None:
        jobs.insert(1, ("pickup", lambda: navigation_video(out_dir, machine=pickup_machine,
                                                           progress=bar("pick-up"))))
    else:
        out["pickup"] = "no compiled pick-up controller was passed (pickup_machine)"
    for name, job in jobs:
        t0 = time.perf_counter()
        out[name] = job()
        log(f"videos: wrote {out[name]} in {time.perf_counter() - t0:.1f} s")
    return out
