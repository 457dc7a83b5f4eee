"""Belief runs of a mission: its certified controller in the loop with belief tracking.

:func:`controller_run` plays a realizable belief mission: each step the robot moves to the cell
its previous action leads to, every obstacle makes a seeded random move under the motion
assumption (stay or one free 4-neighbour, never into the robot's old or new cell), the robot's
sensor reports what it sees from its new cell, the runtime trackers — the twins of the belief
game — turn the observations into the game's inputs (o.x, o.y, o.seen and the belief bits), and
the controller answers with its next action.  :func:`counter_run` turns the environment's
counter-strategy of an unrealizable mission into the same kind of run: there the hidden
obstacle has no true cell, only the abstract state the game gives it.

A run is a list of :class:`Frame`; ``runtime/belief/render.py`` draws them (Figure 3.3).
"""

from __future__ import annotations

import random
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from stride.compiler.abstractions.belief import HIDDEN_CELL, BeliefLayout
from stride.compiler.abstractions.navigation import DELTA
from stride.runtime.belief.tracker import (
    Belief,
    BeliefTracker,
    JointBeliefTracker,
    NoBeliefTracker,
    ObstacleState,
    Visible,
)


@dataclass(frozen=True)
class Frame:
    robot: int
    obstacles: tuple[int | None, ...]
    """The true obstacle cells (None where a counter-play hides an obstacle)."""
    states: tuple[ObstacleState, ...]
    """What the planner tracks for each obstacle (its cell, or its group's belief)."""
    action: str


class Trackers:
    """The mode's trackers, with the game inputs they stand for."""

    def __init__(self, lay: BeliefLayout, robot: int, cells: Sequence[int]) -> None:
        self.lay = lay
        world = lay.world
        self.joint = JointBeliefTracker(world, robot, list(cells)) if lay.mode == "joint" \
            else None
        self.single: list[BeliefTracker | NoBeliefTracker] = []
        if lay.mode == "individual":
            self.single = [BeliefTracker(world, robot, c) for c in cells]
        elif lay.mode == "none":
            self.single = [NoBeliefTracker(world, robot, c) for c in cells]

    def step(self, robot: int, observed: Sequence[int | None]) -> None:
        if self.joint is not None:
            self.joint.step(robot, observed)
            return
        for t, o in zip(self.single, observed, strict=True):
            t.step(robot, o)

    def states(self) -> tuple[ObstacleState, ...]:
        if self.joint is not None:
            j = self.joint
            return tuple(Visible(c) if c is not None else Belief(j.belief) for c in j.cells)
        out: list[ObstacleState] = []
        for t in self.single:
            s = t.state
            out.append(s if isinstance(s, Visible | Belief) else Belief(frozenset([0])))
        return tuple(out)

    def inputs(self) -> dict[str, object]:
        lay, cols = self.lay, self.lay.world.cols
        values: dict[str, object] = {}
        states = self.states()
        for name, state in zip(lay.obstacles, states, strict=True):
            seen = isinstance(state, Visible)
            x, y = (state.cell % cols, state.cell // cols) if isinstance(state, Visible) \
                else HIDDEN_CELL
            values.update({f"{name}.x": x, f"{name}.y": y, f"{name}.seen": seen})
        for g in lay.groups:
            held: frozenset[int] = frozenset()
            for name, state in zip(lay.obstacles, states, strict=True):
                if name in g.obstacles and isinstance(state, Belief):
                    held = state.regions
            values.update({bit: i in held for i, bit in enumerate(g.bits)})
        return values


class Stepper:
    """A controller seen as ``init(inputs)`` / ``step(inputs)`` returning the outputs."""

    def init(self, inputs: Mapping[str, object]) -> Mapping[str, object]:
        raise NotImplementedError

    def step(self, inputs: Mapping[str, object]) -> Mapping[str, object]:
        raise NotImplementedError


def next_cell(lay: BeliefLayout, robot: int, action: str) -> int:
    cols = lay.world.cols
    dx, dy = DELTA.get(action, (0, 0))
    return (robot // cols + dy) * cols + robot % cols + dx


def controller_run(lay: BeliefLayout, controller: Stepper, robot: int, starts: Sequence[int],
                   steps: int, seed: int) -> list[Frame]:
    """``steps`` steps of the controller against seeded random obstacle moves."""
    rng = random.Random(seed)
    world, a = lay.world, lay.robot
    cells = list(starts)
    trackers = Trackers(lay, robot, cells)
    out = controller.init(trackers.inputs())
    action = str(out[f"{a}.action"])
    frames = [Frame(robot, tuple(cells), trackers.states(), action)]
    for _ in range(steps):
        robot2 = next_cell(lay, robot, action)
        moved: list[int] = []
        for c in cells:
            options = sorted(world.moves(c) - {robot, robot2} - set(moved))
            moved.append(rng.choice(options) if options else c)
        cells = moved
        trackers.step(robot2, [world.observe(robot2, c) for c in cells])
        out = controller.step(trackers.inputs())
        got = int(out[f"{a}.y"]) * world.cols + int(out[f"{a}.x"])  # type: ignore[call-overload]
        if got != robot2:
            raise RuntimeError(f"the controller put {a} in l{got}, its action leads to l{robot2}")
        robot, action = robot2, str(out[f"{a}.action"])
        frames.append(Frame(robot, tuple(cells), trackers.states(), action))
    return frames


def counter_run(lay: BeliefLayout, plays: Sequence[Mapping[str, object]]) -> list[Frame]:
    """The environment's winning play (game valuations per step) as frames."""
    cols, a = lay.world.cols, lay.robot
    frames = []
    for v in plays:
        robot = int(v[f"{a}.y"]) * cols + int(v[f"{a}.x"])  # type: ignore[call-overload]
        cells: list[int | None] = []
        states: list[ObstacleState] = []
        for name in lay.obstacles:
            g = lay.group_of(name)
            if v[f"{name}.seen"]:
                c = int(v[f"{name}.y"]) * cols + int(v[f"{name}.x"])  # type: ignore[call-overload]
                cells.append(c)
                states.append(Visible(c))
            else:
                cells.append(None)
                held = frozenset(i for i, bit in enumerate(g.bits) if v[bit])
                states.append(Belief(held) if held else Belief(frozenset(range(len(g.bits)))))
        frames.append(Frame(robot, tuple(cells), tuple(states), str(v[f"{a}.action"])))
    return frames
