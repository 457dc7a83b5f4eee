"""The two environment instances of thesis §4.4: the one synthesis assumes and the actual one.

Synthesis sees the world without its resolvable obstacles (φ_s: every door open, every
uncertain region traversable); the run happens in the actual world (φ_a), where each
resolvable obstacle stands until an agent with its action c_r resolves it from a cell of L_r
(eq. 4.2).  What resolving finds is the mission's ``actually`` (a door opens; an uncertain
region turns out traversable, or untraversable — it then joins O for the agents it blocks,
§4.4.2).  :class:`Environment` is one instance; ``actual=False`` is the assumed one, where no
resolvable obstacle stands anywhere.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from stride.compiler.abstractions.multiagent import Resolvable, Team, TeamAgent
from stride.dsl.world import Cell

Action = str
DELTA: dict[Action, tuple[int, int]] = {"stop": (0, 0), "north": (0, -1), "east": (1, 0),
                                        "south": (0, 1), "west": (-1, 0)}


def successor(cell: Cell, action: Action) -> Cell:
    """succ(l, n_a): the cell an action leads to (§3.4)."""
    dx, dy = DELTA[action]
    return cell[0] + dx, cell[1] + dy


@dataclass
class Environment:
    """One environment instance; ``resolved`` maps a resolvable's name to what was found."""

    team: Team
    actual: bool
    resolved: dict[str, str] = field(default_factory=dict)

    @classmethod
    def assumed(cls, team: Team) -> Environment:
        return cls(team, actual=False)

    @classmethod
    def actual_of(cls, team: Team) -> Environment:
        return cls(team, actual=True)

    def standing(self) -> tuple[Resolvable, ...]:
        """The resolvable obstacles present (none in the assumed instance)."""
        if not self.actual:
            return ()
        return tuple(r for r in self.team.resolvables if r.name not in self.resolved)

    def obstacle_at(self, cell: Cell) -> Resolvable | None:
        return next((r for r in self.standing() if r.cell == cell), None)

    def untraversable(self, agent: TeamAgent) -> frozenset[Cell]:
        """Resolved obstacles found to be walls that block ``agent`` (they joined O for it)."""
        return frozenset(r.cell for r in self.team.resolvables
                         if self.resolved.get(r.name) == "wall" and r.blocks(agent))

    def passable(self, agent: TeamAgent, cell: Cell) -> bool:
        """May ``agent`` stand in ``cell`` in this instance?"""
        grid = self.team.grid
        if not grid.contains(cell) or grid.kind(cell) == "wall":
            return False
        if cell in self.untraversable(agent):
            return False
        r = self.obstacle_at(cell)
        return r is None or not r.blocks(agent)

    def resolve(self, r: Resolvable) -> str:
        """Remove ``r`` (an agent with c_r acted from L_r): what it turned out to be."""
        if r.name in self.resolved:
            raise ValueError(f"{r.name} is already resolved")
        self.resolved[r.name] = r.actually
        return r.actually

    def doors_open(self) -> frozenset[str]:
        return frozenset(r.name for r in self.team.resolvables
                         if r.kind == "door" and self.resolved.get(r.name) == "free")
