"""The action planner (thesis §3.2–3.3): one coarse cell as a fine grid, as a GR(1) game.

A mission asks for it with a keyframe library on its agent (``keyframes NAME``) and the fine
grid on its world (``fine 26 x 26``, the default when omitted).  :func:`action_spec` reads the
mission — the library's step lengths, heading changes and step heights (verified by
Theorems 2.1.1–2.1.2 when the mission was checked), its transition table, b_safety, the fine
terrain of every coarse cell — and :func:`lower_action_mission` builds the game
(:mod:`.lower`).

*One game for every cell and exit.*  The commanded exit is an input (``req``) and the fine grid
wraps like a torus, so crossing into the next coarse cell is just the wrap and the robot's fine
state (waypoint, heading, stance) carries over: one controller runs the whole mission without
being re-initialised at every cell, which per-exit controllers would need (at entry states
they were not synthesised from).
"""

from __future__ import annotations

import math

from stride.compiler import ir
from stride.compiler.abstractions.action.geometry import CARDINAL, FineGrid
from stride.compiler.abstractions.action.lower import (
    ORDERING,
    ActionSpec,
    heading_steps,
    lower_action,
)
from stride.compiler.abstractions.action.terrain import FLAT, Terrain, terrain_of
from stride.compiler.abstractions.common import LoweringContext
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, DiagnosticBag, StrideError

__all__ = ["ORDERING", "ActionSpec", "FineGrid", "Terrain", "action_spec",
           "lower_action_mission"]

DEFAULT_FINE = (26, 26)
"""The thesis' fine grid (§3.6.1)."""


def action_spec(m: Mission) -> ActionSpec:
    """The action planner's ingredients from a checked mission (diagnostics when missing)."""
    from stride.runtime.locomotion.library import LibraryReport

    bag = DiagnosticBag()
    if not m.agents or m.grid is None:
        raise StrideError(Diagnostic.error(
            "the action planner needs an agent and a world map", m.span,
            hint="add a world block and an agent with 'keyframes NAME'"))
    agent, grid = m.agents[0], m.grid
    if agent.keyframes is None:
        raise StrideError(Diagnostic.error(
            f"agent '{agent.name}' has no keyframe library for the action planner", agent.span,
            hint="declare 'keyframes NAME { … }' and add 'keyframes NAME' to the agent"))
    report = m.keyframes.get(agent.keyframes)
    if not isinstance(report, LibraryReport) or report.table is None:
        raise StrideError(Diagnostic.error(
            f"keyframes '{agent.keyframes}' did not pass verification", agent.span))
    if agent.no_u_turns is None:
        bag.error("the action planner turns at most 90° inside one cell", agent.span,
                  hint="add 'no uturns' to the agent so the navigation planner never reverses")
    if grid.cell_size is None:
        bag.error("the action planner needs the coarse cell size", m.world_span,
                  hint="add 'cell 2.7 m' to the world")
    lib = report.library
    cols, rows = grid.fine or DEFAULT_FINE
    fine = FineGrid(cols, rows, grid.cell_size or 1.0, lib.b_safety)
    steps = tuple(sorted(((n, d) for n, d in lib.step_lengths), key=lambda s: (s[1], s[0])))
    turns = []
    for n, th in lib.headings:
        dh = heading_steps(th)
        if dh is None or abs(dh) > 1:
            bag.error(f"heading change {n} = {math.degrees(th):g}° is not 0 or ±22.5°",
                      agent.span, hint="the action planner's 16 headings need heading changes "
                                       "of 0 and ±22.5° (thesis §3.6.1)")
        else:
            turns.append((n, dh, th))
    if not any(dh == 0 for _, dh, _ in turns):
        bag.error(f"keyframes '{agent.keyframes}' have no straight heading (0°)", agent.span,
                  hint="add 'none 0 deg' to the headings")
    heights = tuple((n, round(v * 1000)) for n, v in lib.step_heights)
    if not any(mm == 0 for _, mm in heights):
        bag.error(f"keyframes '{agent.keyframes}' have no flat step height (0 m)", agent.span,
                  hint="add 'flat 0 m' to the step heights")
    if len(steps) < 4:
        bag.error("the action planner needs at least four step lengths", agent.span,
                  hint="eqs. 3.1–3.2 start a turn with the second-shortest step toward the "
                       "stance foot and the fourth-shortest away from it")
    terrain = terrain_of(grid, cols, bag)
    for d_name, d in steps:
        if fine.delta(0, d) == (0, 0):
            bag.error(f"step length {d_name} = {d:g} m is shorter than half a fine cell "
                      f"({fine.fy:.3f} m)", agent.span, hint="use a coarser fine grid")
    if steps:
        longest_name, longest = steps[-1]
        reach = max(max(abs(a) for a in fine.delta(h, longest)) for h in range(16)) + 1
        if reach > (min(cols, rows) - 1) // 2:
            bag.error(f"step length {longest_name} = {longest:g} m moves the waypoint up to "
                      f"{reach} fine cells, half the {cols} x {rows} fine grid or more "
                      "(a crossing into the next cell would not be told from a step)",
                      agent.span, hint="use a finer grid ('fine 26 x 26') or shorter steps")
    bag.raise_if_errors()
    if agent.start not in terrain.by_cell or terrain.by_cell[agent.start] != FLAT:
        raise StrideError(Diagnostic.error(f"agent '{agent.name}' starts on stairs",
                                           agent.start_span, hint="start on a floor cell"))
    table = report.table
    allowed: dict[tuple[str, str], set[tuple[str, str]]] = {}
    keys = {(a.step_length, a.heading) for a in table.actions}
    for s, t in keys:
        rows_i = [a.index for a in table.actions if (a.step_length, a.heading) == (s, t)]
        ok: set[tuple[str, str]] = set()
        for s2, t2 in keys:
            cols_j = [a.index for a in table.actions if (a.step_length, a.heading) == (s2, t2)]
            if all(table.permitted[i, j] for i in rows_i for j in cols_j):
                ok.add((s2, t2))
        allowed[(s, t)] = ok
    return ActionSpec(
        fine=fine, steps=steps, turns=tuple(turns), heights=heights,
        allowed={k: frozenset(v) for k, v in allowed.items()},
        inward=steps[1][0], outward=steps[3][0], terrain=terrain,
        start=(*_entry_point(cols, rows, agent.heading), CARDINAL[agent.heading]),
        start_side=agent.heading,
        start_terrain=terrain.by_cell[agent.start], turn_start=lib.turn_start,
        corrections=lib.corrections, gait=lib.gait, turn_parity=lib.first_turn == "odd")


def _entry_point(cols: int, rows: int, heading: str) -> tuple[int, int]:
    """Where the robot starts in its cell: just inside the side behind it, as if it had
    entered the cell walking ``heading`` (every later cell is entered that way too), so the
    whole cell lies ahead for its first turn."""
    return {"east": (2, rows // 2), "west": (cols - 3, rows // 2),
            "north": (cols // 2, rows - 3), "south": (cols // 2, 2)}[heading]


def lower_action_mission(m: Mission) -> tuple[ir.Game, ActionSpec]:
    """The action-planner game of ``m``'s agent and the spec the runtime needs."""
    spec = action_spec(m)
    ctx = LoweringContext()
    game = lower_action(spec, ctx, f"{m.name}_action", m.agents[0].span, m.file)
    return game, spec
