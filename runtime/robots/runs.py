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
from collections.abc import Callable, Mapping, Sequence
from dataclasses import replace

import numpy as np
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.dsl.world import Cell
from stride.runtime.robots import mission_scene
from stride.runtime.robots.cassie import STANCE_HALF_WIDTH
from stride.runtime.robots.playback import SceneFrame
from stride.runtime.robots.walk import COM_HEIGHT, SWING_LIFT, follow_path

PAUSE = 1.0
"""Seconds a step without a move lasts."""
TURN_IN_PLACE = math.radians(30.0)
"""A stretch whose first cell lies more than this off the biped's heading starts with a turn
on the spot."""
TURN_INCREMENT = math.radians(22.5)
TURN_STEP_SECONDS = 0.35
QUAD_SPEED = 1.0
"""The quadcopter's speed (m/s) when the mission has no biped to set the pace."""


def _standing(frame: SceneFrame, t: float) -> SceneFrame:
    return replace(frame, t=t)


def cells_frames(
    mission: Mission,
    cells: Mapping[str, Sequence[Cell]],
    doors_open: Sequence[frozenset[str]] = (),
    *,
    obstacles: Mapping[str, Sequence[Cell]] | None = None,
    fps: float = 15.0,
    pause: float = PAUSE,
) -> list[SceneFrame]:
    """Scene frames of a run given as each agent's cell after every step (``cells[name][k]``)
    and the doors open after every step (see the module docstring). Agents not named stay
    where they start; ``obstacles`` gives the moving obstacles' cells after every step (they
    drive straight from cell centre to cell centre in each step's time, as the quadcopter)."""
    agents = {a.name: a for a in mission.agents}
    movers = {o.name: o for o in mission.obstacles}
    obstacles = obstacles or {}
    unknown = sorted(set(cells) - set(agents)) + sorted(set(obstacles) - set(movers))
    if unknown:
        raise StrideError(Diagnostic.error(
            f"the run names agents or obstacles {unknown} that mission '{mission.name}' does "
            "not have", mission.span,
            hint=f"agents: {sorted(agents)}, obstacles: {sorted(movers)}"))
    lengths = {len(v) for v in (*cells.values(), *obstacles.values())}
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
            first = waypoints[0]
            towards = math.atan2(first[1] - stand.com[1], first[0] - stand.com[0])
            if abs(_wrap(towards - stand.heading)) > TURN_IN_PLACE:
                turn = turn_in_place(stand, towards, fps, t0,
                                     lambda px, py: mission_scene.ground_at(mission, px, py))
                walk += turn
                stand = turn[-1]
                t0 = stand.t + 1 / fps
            frames, passed = follow_path(
                waypoints, start=stand.com[:2], heading=stand.heading, fps=fps,
                ground=lambda px, py: mission_scene.ground_at(mission, px, py))
            walk += [replace(f, t=f.t + t0) for f in frames]
            for i, t in enumerate(passed):
                times[k + i] = t + t0
            stand = walk[-1]
            k = j + 1
        frames_out = walk or [_standing(stand, 0.0)]
    else:  # no biped: the quadcopter (or the obstacles) set the pace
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
    mover_paths = {
        name: np.array([centre(c) for c in [movers[name].start, *route]])
        for name, route in obstacles.items()
    }
    out = []
    for f in frames_out:
        q = None
        if quad_path is not None:
            q = _interpolate(times, quad_path, f.t)
        doors = frozenset(n for n, t in opened.items() if f.t >= t)
        moving = {n: _interpolate(times, p, f.t)[:2] for n, p in mover_paths.items()}
        out.append(replace(f, quad=q, doors_open=doors, obstacles={**f.obstacles, **moving}))
    return out


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def turn_in_place(stand: SceneFrame, heading: float, fps: float, t0: float,
                  ground: Callable[[float, float], float] | None = None) -> list[SceneFrame]:
    """Cassie turning on the spot from ``stand`` to ``heading``: the CoM still, the feet
    stepping alternately to their places beside it at headings :data:`TURN_INCREMENT` apart,
    each step :data:`TURN_STEP_SECONDS` long with a :data:`~stride.runtime.robots.walk.
    SWING_LIFT` lift. (The phase-space planner's steps all move the CoM forward, so a turn
    from standing is kinematic, not planned by Algorithm 1.) ``ground(x, y)`` puts the feet
    down on the ground (default: at the height each foot has in ``stand``)."""
    delta = _wrap(heading - stand.heading)
    increments = max(1, math.ceil(abs(delta) / TURN_INCREMENT - 1e-9))
    x, y, _ = stand.com
    feet = dict(stand.feet)
    frames: list[SceneFrame] = []
    n = max(2, round(TURN_STEP_SECONDS * fps))
    t = t0
    for inc in range(1, increments + 1):
        yaw = stand.heading + delta * inc / increments
        for side, sign in (("left", 1.0), ("right", -1.0)) if delta > 0 else (
                ("right", -1.0), ("left", 1.0)):
            a = np.array(feet[side])
            bx = x - sign * STANCE_HALF_WIDTH * math.sin(yaw)
            by = y + sign * STANCE_HALF_WIDTH * math.cos(yaw)
            z = float(a[2]) if ground is None else ground(bx, by)
            b = np.array([bx, by, z])
            other = "right" if side == "left" else "left"
            for i in range(1, n + 1):
                u = i / n
                p = a + (b - a) * (0.5 - 0.5 * math.cos(math.pi * u))
                p[2] = a[2] + (z - a[2]) * u + SWING_LIFT * math.sin(math.pi * u)
                feet = {**feet, side: (float(p[0]), float(p[1]), float(p[2]))}
                heading_now = stand.heading + delta * (inc - 1 + u) / increments
                frames.append(replace(stand, t=t, heading=heading_now, stance=other,
                                      feet=dict(feet)))
                t += 1 / fps
            feet[side] = (float(b[0]), float(b[1]), float(b[2]))
    frames.append(replace(stand, t=t, heading=heading, feet=dict(feet)))
    return frames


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


def machine_run(
    mission: Mission, machine: object, steps: int, *, seed: int = 0
) -> tuple[dict[str, list[Cell]], dict[str, list[Cell]]]:
    """A run of a compiled (certified) navigation controller: from its initial node, ``steps``
    moves along edges chosen at random (``seed``) among those the environment may take (each
    edge's label is an allowed input). Returns the biped's cells and the obstacles' cells after
    every step, from the machine's valuations (``<agent>.x/.y``, ``<obstacle>.x/.y``)."""
    import random

    initial = getattr(machine, "initial", None)
    edges = getattr(machine, "edges", None)
    valuation = getattr(machine, "valuation", None)
    if initial is None or edges is None or valuation is None:
        raise TypeError(f"machine_run needs a compiled Machine, not {type(machine).__name__}")
    rng = random.Random(seed)
    node = initial[0]
    names = [a.name for a in mission.agents] + [o.name for o in mission.obstacles]
    trace: dict[str, list[Cell]] = {n: [] for n in names}
    for _ in range(steps):
        choices = edges[node]
        if not choices:
            break
        _, node = rng.choice(choices)
        values = valuation(node)
        for n in names:
            if f"{n}.x" in values:
                trace[n].append((int(values[f"{n}.x"]), int(values[f"{n}.y"])))
    agents = {a.name for a in mission.agents}
    return ({n: c for n, c in trace.items() if n in agents and c},
            {n: c for n, c in trace.items() if n not in agents and c})
