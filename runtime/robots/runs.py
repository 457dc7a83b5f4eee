"""Runs on the coarse grid (cells per step) as scene frames for playback.

A run — the coordination layer's :class:`~stride.runtime.coordination.coordinator.Run`, or any
cell path per agent — says where each agent is after each step and which doors are open. Here
the mission's biped walks it: each stretch of steps in which it changes cell becomes one walk
through the cells' centres, planned step by step by the phase-space planner
(:func:`~stride.runtime.robots.walk.follow_path`); a step in which it stays is a pause of
``pause`` seconds standing. The run's step ``k`` ends when the biped passes its cell of step
``k``; the quadcopter flies straight from cell centre to cell centre in each step's time, at
:data:`~stride.runtime.robots.mission_scene.QUAD_ALTITUDE`, and a door first open after step
``k`` starts to swing open when step ``k`` begins (the biped pushes it open as it walks in).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import replace

import numpy as np
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.dsl.world import Cell
from stride.runtime.robots import mission_scene
from stride.runtime.robots.cassie import STANCE_HALF_WIDTH
from stride.runtime.robots.playback import SceneFrame
from stride.runtime.robots.walk import COM_HEIGHT, follow_path

PAUSE = 1.0
"""Seconds a step without a move lasts."""
QUAD_SPEED = 1.0
"""The quadcopter's speed (m/s) when the mission has no biped to set the pace."""


def _standing(frame: SceneFrame, t: float) -> SceneFrame:
    return replace(frame, t=t)


def cells_frames(
    mission: Mission,
    cells: Mapping[str, Sequence[Cell]],
    doors_open: Sequence[frozenset[str]] = (),
    *,
    fps: float = 15.0,
    pause: float = PAUSE,
) -> list[SceneFrame]:
    """Scene frames of a run given as each agent's cell after every step (``cells[name][k]``)
    and the doors open after every step (see the module docstring). Agents not named stay
    where they start."""
    agents = {a.name: a for a in mission.agents}
    unknown = sorted(set(cells) - set(agents))
    if unknown:
        raise StrideError(Diagnostic.error(
            f"the run names agents {unknown} that mission '{mission.name}' does not have",
            mission.span, hint=f"agents: {sorted(agents)}"))
    lengths = {len(v) for v in cells.values()}
    if len(lengths) > 1:
        raise StrideError(Diagnostic.error(
            f"the run's agents have different numbers of steps: {sorted(lengths)}", mission.span))
    steps = lengths.pop() if lengths else 0
    biped = next((a for a in mission.agents if a.kind == "biped"), None)
    quad = next((a for a in mission.agents if a.kind == "quadcopter"), None)

    def path(agent: str) -> list[Cell]:
        start = agents[agent].start
        return [start, *cells.get(agent, [start] * steps)]

    def centre(cell: Cell) -> tuple[float, float, float]:
        return mission_scene.cell_center(mission, cell)

    times = [0.0] * (steps + 1)  # times[k]: the end of step k (times[0]: the start)
    walk: list[SceneFrame] = []
    if biped is not None:
        route = path(biped.name)
        x, y, _ = centre(route[0])
        heading = mission_scene.HEADINGS.get(biped.heading, 0.0)
        stand = _initial_stand(mission, x, y, heading)
        k = 1
        while k <= steps:
            if route[k] == route[k - 1]:  # a pause
                t0 = walk[-1].t if walk else 0.0
                n = max(1, round(pause * fps))
                walk += [_standing(stand, t0 + (i + 1) / fps) for i in range(n)]
                times[k] = walk[-1].t
                k += 1
                continue
            j = k
            while j + 1 <= steps and route[j + 1] != route[j]:
                j += 1
            waypoints = [centre(c)[:2] for c in route[k:j + 1]]
            t0 = walk[-1].t + 1 / fps if walk else 0.0
            frames, passed = follow_path(
                waypoints, start=stand.com[:2], heading=stand.heading, fps=fps,
                ground=lambda px, py: mission_scene.ground_at(mission, px, py))
            walk += [replace(f, t=f.t + t0) for f in frames]
            for i, t in enumerate(passed):
                times[k + i] = t + t0
            stand = walk[-1]
            k = j + 1
        frames_out = walk or [_standing(stand, 0.0)]
    else:
        for k in range(1, steps + 1):
            moved = quad is not None and path(quad.name)[k] != path(quad.name)[k - 1]
            size = float(mission.grid.cell_size or 1.0) if mission.grid else 1.0
            times[k] = times[k - 1] + (size / QUAD_SPEED if moved else pause)
        n = int(math.floor(times[-1] * fps + 1e-9)) + 1
        frames_out = [SceneFrame(i / fps, (0.0, 0.0, 0.0), 0.0, "left", {}, {})
                      for i in range(n)]
    if frames_out[-1].t < times[-1] - 1e-9:  # the run ends between two samples: end on it
        frames_out.append(replace(frames_out[-1], t=times[-1]))
    quad_path = None
    if quad is not None:
        route = path(quad.name)
        quad_path = np.array([centre(c) for c in route]) + (0.0, 0.0, mission_scene.QUAD_ALTITUDE)
    opened: dict[str, float] = {}
    for k, names in enumerate(doors_open[:steps]):
        for name in names:
            opened.setdefault(name, times[k])  # open after step k+1: swings as it begins
    out = []
    for f in frames_out:
        q = None
        if quad_path is not None:
            q = _interpolate(times, quad_path, f.t)
        doors = frozenset(n for n, t in opened.items() if f.t >= t)
        out.append(replace(f, quad=q, doors_open=doors))
    return out


def _initial_stand(mission: Mission, x: float, y: float, heading: float) -> SceneFrame:
    """Standing at the start: CoM above ``(x, y)``, soles beside it."""
    z = mission_scene.ground_at(mission, x, y)
    side = np.array([-math.sin(heading), math.cos(heading)]) * STANCE_HALF_WIDTH
    feet = {"left": (x + side[0], y + side[1], z), "right": (x - side[0], y - side[1], z)}
    return SceneFrame(0.0, (x, y, z + COM_HEIGHT), heading, "left", feet, {})


def _interpolate(
    times: Sequence[float], points: np.ndarray, t: float
) -> tuple[float, float, float]:
    k = int(np.searchsorted(times, t, side="right"))
    if k <= 0:
        p = points[0]
    elif k >= len(times):
        p = points[-1]
    else:
        t0, t1 = times[k - 1], times[k]
        s = (t - t0) / (t1 - t0) if t1 > t0 else 1.0
        p = points[k - 1] + (points[k] - points[k - 1]) * s
    return (float(p[0]), float(p[1]), float(p[2]))


def run_frames(mission: Mission, run: object, *, fps: float = 15.0,
               pause: float = PAUSE) -> list[SceneFrame]:
    """Scene frames of a coordination :class:`~stride.runtime.coordination.coordinator.Run`
    (its ``steps``: each step's ``agents[name].cell`` and ``doors_open``)."""
    steps = getattr(run, "steps", None)
    if steps is None:
        raise TypeError(f"run_frames needs a coordination Run, not {type(run).__name__}")
    names = [a.name for a in mission.agents if a.kind in ("biped", "quadcopter")]
    cells = {n: [s.agents[n].cell for s in steps] for n in names if steps and n in steps[0].agents}
    return cells_frames(mission, cells, [frozenset(s.doors_open) for s in steps], fps=fps,
                        pause=pause)
