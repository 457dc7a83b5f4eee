"""Violation resolution, the VR block of Figure 4.1 (§4.3.3).

Given a violation — an obstacle r met by an agent that cannot resolve it — the VR block finds
the agents p whose capabilities include c_r (c_r ∈ C_p) and asks one of them to come to a cell
of L_r.  Among capable agents it picks the one with the shortest path (in cells it may enter,
as known now) to a cell of L_r, ties broken by the mission's agent order and then by the cell's
index, so the choice is deterministic.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from stride.compiler.abstractions.multiagent import Resolvable, Team, TeamAgent
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.dsl.world import Cell
from stride.runtime.coordination.environment import DELTA, successor


class NoResolver(StrideError):
    """No agent with the needed capability can reach the obstacle."""


@dataclass(frozen=True)
class Request:
    """``helper`` is asked to perform c_r at ``cell`` ∈ L_r for ``blocked``."""

    obstacle: Resolvable
    blocked: str
    helper: str
    cell: Cell
    distance: int


def distances(team: Team, start: Cell, passable: Callable[[Cell], bool]) -> dict[Cell, int]:
    """Breadth-first path lengths from ``start`` over cells ``passable`` accepts."""
    dist = {start: 0}
    todo = deque([start])
    while todo:
        c = todo.popleft()
        for action in DELTA:
            n = successor(c, action)
            if n not in dist and passable(n):
                dist[n] = dist[c] + 1
                todo.append(n)
    return dist


def find_helper(team: Team, obstacle: Resolvable, blocked: str, positions: Mapping[str, Cell],
                passable: Callable[[TeamAgent, Cell], bool]) -> Request:
    """The request the VR block broadcasts for ``obstacle`` (see the module docstring)."""
    best: Request | None = None
    for agent in team.agents:
        if obstacle.capability not in agent.capabilities or agent.name == blocked:
            continue
        def ok(c: Cell, a: TeamAgent = agent) -> bool:
            return passable(a, c)

        dist = distances(team, positions[agent.name], ok)
        for cell in sorted(obstacle.cells, key=team.grid.index):
            if cell in dist and (best is None or dist[cell] < best.distance):
                best = Request(obstacle, blocked, agent.name, cell, dist[cell])
    if best is None:
        raise NoResolver(Diagnostic.error(
            f"no agent with '{obstacle.capability}' can reach "
            + ", ".join(team.name_of(c) for c in obstacle.cells)
            + f" to resolve '{obstacle.name}' for {blocked}", obstacle.span,
            hint="give another agent the capability, or change the map"))
    return best
