"""Task replanning, the TR block of Figure 4.1 (§4.3.4): two methods.

* :class:`Resynthesis` — Algorithm 2 (§4.3.5).  On a violation every agent's current objective
  (its Patrol and the pending target, the scout bit) is pushed onto a stack; the blocked agent
  p_r gets a safe behaviour, Patrol(l_safe, l_safe) with l_safe its cell; the helper gets the
  resolving cell first, Patrol(l_r, lA) with lA its current first target (eqs. 4.8, 4.10,
  4.12, 4.13); every agent is resynthesised from its current state.  When an obstacle is
  resolved the top of the stack is popped and the agents are resynthesised to it, so a new
  obstacle met while resolving another (a chain, §4.4.3) is handled by the same two rules.
* :class:`Assignable` — Algorithm 3 (§4.3.6).  The controllers are synthesised once with the
  runtime-assignable inputs (``p.assist``, ``p.hold``; see ``multiagent``).  A violation sets
  the helper's ``assist`` to the resolving cell and the blocked agent's ``hold``; resolving
  releases the hold (the request ends by itself once the helper is there).  Nothing is
  resynthesised, so the team never pauses.  An obstacle found to be a wall would need new
  controllers (the original ones do not know it), which Algorithm 3 cannot give: that is
  reported as a :class:`CoordinationError`, as the thesis notes for case studies 2 and 3.
"""

from __future__ import annotations

from dataclasses import dataclass

from stride.compiler.abstractions.multiagent import Patrol, Resolvable
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.runtime.coordination.resolution import Request


class CoordinationError(StrideError):
    """The coordination layer cannot go on (said with the obstacle's source line)."""


@dataclass(frozen=True)
class Objective:
    """φ_o^p: Patrol(lA, lB) and the scout bit it (re)starts with (the pending target)."""

    patrol: Patrol
    scout: bool = False


Objectives = dict[str, Objective]


class ObjectiveStack:
    """φ_stack of Algorithm 2.  Each entry is tagged with the obstacle whose violation pushed
    it, so resolutions that come out of order (an outer obstacle of a chain resolved before
    the inner one) restore the right objectives."""

    def __init__(self) -> None:
        self._items: list[tuple[str, Objectives]] = []

    def push(self, objectives: Objectives, obstacle: str = "") -> None:
        self._items.append((obstacle, dict(objectives)))

    def pop(self) -> Objectives:
        if not self._items:
            raise IndexError("pop from an empty objective stack")
        return self._items.pop()[1]

    def resolve(self, obstacle: str, current: Objectives) -> Objectives:
        """The objectives once ``obstacle`` is resolved.  On top of the stack: pop them.
        Deeper (the agents are still busy with a later obstacle): the current objectives stay,
        and the entry pushed above it — saved while this obstacle was being resolved — takes
        over what this one saved, so popping it later restores the objectives from before
        both violations."""
        where = [k for k, (tag, _) in enumerate(self._items) if tag == obstacle]
        if not where:
            raise IndexError(f"no objectives were pushed for obstacle '{obstacle}'")
        k = where[-1]
        if k == len(self._items) - 1:
            return self._items.pop()[1]
        above_tag, _ = self._items[k + 1]
        self._items[k + 1] = (above_tag, self._items[k][1])
        del self._items[k]
        return dict(current)

    def __len__(self) -> int:
        return len(self._items)


class Resynthesis:
    """Algorithm 2: objectives on a stack, controllers resynthesised on every change."""

    name = "resynthesis"
    resynthesises = True

    def __init__(self, objectives: Objectives) -> None:
        self.objectives: Objectives = dict(objectives)
        self.stack = ObjectiveStack()

    def on_violation(self, request: Request, blocked_cell: tuple[int, int],
                     scouts: dict[str, bool]) -> Objectives:
        """Push the current objectives (with the pending targets) and give the blocked agent
        and the helper their new ones; returns the new objectives."""
        self.stack.push({a: Objective(o.patrol, scouts[a]) for a, o in self.objectives.items()},
                        request.obstacle.name)
        helper = self.objectives[request.helper]
        self.objectives[request.blocked] = Objective(Patrol(blocked_cell, blocked_cell))
        self.objectives[request.helper] = Objective(Patrol(request.cell, helper.patrol.a))
        return dict(self.objectives)

    def on_resolved(self, obstacle: Resolvable, outcome: str) -> Objectives:
        """Pop the objectives the resolution restores."""
        self.objectives = self.stack.resolve(obstacle.name, self.objectives)
        return dict(self.objectives)


class Assignable:
    """Algorithm 3: runtime-assignable goals and holds, no resynthesis."""

    name = "assignable"
    resynthesises = False

    def __init__(self) -> None:
        self.assist: dict[str, tuple[int, int]] = {}
        """helper → the cell it is asked to visit."""
        self.hold: dict[str, str] = {}
        """blocked agent → the obstacle it waits for."""

    def on_violation(self, request: Request) -> None:
        if request.helper in self.hold:
            raise CoordinationError(Diagnostic.error(
                f"{request.helper} is held waiting for '{self.hold[request.helper]}' and "
                f"cannot resolve '{request.obstacle.name}': a chain of conflicts needs "
                "Algorithm 2", request.obstacle.span,
                hint="run with the resynthesis method (--method resynthesis)"))
        if request.helper in self.assist:
            raise CoordinationError(Diagnostic.error(
                f"{request.helper} already serves a request; Algorithm 3 assigns one goal at "
                "a time", request.obstacle.span,
                hint="run with the resynthesis method (--method resynthesis)"))
        self.assist[request.helper] = request.cell
        self.hold[request.blocked] = request.obstacle.name

    def on_resolved(self, obstacle: Resolvable, outcome: str) -> None:
        if outcome == "wall":
            raise CoordinationError(Diagnostic.error(
                f"'{obstacle.name}' turned out untraversable: the controllers synthesised "
                "once do not know it, and Algorithm 3 gives no new ones", obstacle.span,
                hint="run with the resynthesis method (--method resynthesis)"))
        for agent in [a for a, name in self.hold.items() if name == obstacle.name]:
            del self.hold[agent]

    def served(self, helper: str, cell: tuple[int, int]) -> None:
        """``helper`` stands in ``cell``: a request for it ends (the game's assumption: a
        request stands until the helper is at its cell, then returns to none)."""
        if self.assist.get(helper) == cell:
            del self.assist[helper]
