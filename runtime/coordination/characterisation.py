"""Environment characterisation, the EC block of thesis Figure 4.1 (§4.3.1).

Before an agent's navigation action is taken, the EC block compares what the agent observes —
the cells its possible actions reach, in the *actual* environment — with what synthesis
assumed (all of them free of resolvable obstacles), and flags a violation when the chosen
action would enter a cell holding an obstacle that blocks the agent (φ_a^p, eq. 4.3).  The
action is not taken: the navigation planner replans it (§4.3.2) and the violation goes on to
resolution (§4.3.3).  Every cell found this way joins the agent's *observed* specifications.
"""

from __future__ import annotations

from dataclasses import dataclass

from stride.compiler.abstractions.multiagent import Resolvable, TeamAgent
from stride.dsl.world import Cell
from stride.runtime.coordination.environment import (
    DELTA,
    Action,
    Environment,
    successor,
)


@dataclass(frozen=True)
class Violation:
    """``agent`` in ``cell`` would enter ``target``, which holds ``obstacle`` (c_r ∉ C_p)."""

    step: int
    agent: str
    cell: Cell
    target: Cell
    action: Action
    obstacle: Resolvable


def observed(actual: Environment, agent: TeamAgent, cell: Cell) -> dict[Cell, Resolvable]:
    """The blocking obstacles in the cells ``agent``'s possible actions reach from ``cell``
    (the thesis assumes sensing adequate for them, §4.3.1)."""
    out = {}
    for action in DELTA:
        c = successor(cell, action)
        r = actual.obstacle_at(c)
        if r is not None and r.blocks(agent):
            out[c] = r
    return out


def characterise(actual: Environment, agent: TeamAgent, cell: Cell, action: Action,
                 step: int) -> Violation | None:
    """The violation ``action`` would cause, or None when the action is safe."""
    target = successor(cell, action)
    r = observed(actual, agent, cell).get(target)
    if r is None:
        return None
    return Violation(step, agent.name, cell, target, action, r)


def safe(actual: Environment, agent: TeamAgent, cell: Cell, action: Action) -> bool:
    """Whether ``action`` keeps ``agent`` in a cell it may stand in (the EC's verdict)."""
    return actual.passable(agent, successor(cell, action))
