"""Safe action replanning in the navigation planner, the NP block of Figure 4.1 (§4.3.2).

:class:`NavigationPlanner` runs one agent's emitted controller (its Mealy machine).  When the
EC block rejects the action just chosen, :meth:`NavigationPlanner.replan` *backtracks to the
previous state of the automaton* and extracts another action:

1. with changed inputs, when the game has them (Algorithm 3's ``p.hold``): the machine is put
   back on the previous node and stepped again with the new inputs — an edge of the certified
   machine, so the new action keeps every guarantee;
2. otherwise with the same inputs: ``Controller.replan`` looks for a known-safe replacement (a
   successor, for the same inputs, of any node with the previous node's valuation).

A candidate is taken only when the EC's ``is_safe`` accepts it; when none is accepted the
agent halts in its cell (where it already stands, so the halt is safe) and the planner reports
that its machine no longer matches the agent until the task replanner gives it a new one.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

from stride.dsl.world import Cell
from stride.runtime.controller import Controller, NoSafeAction, Outputs


@dataclass(frozen=True)
class AgentView:
    """An agent's state read from its machine's outputs."""

    cell: Cell
    action: str
    heading: str | None
    scout: bool


class NavigationPlanner:
    """One agent's controller with the previous node kept for backtracking."""

    def __init__(self, agent: str, controller: Controller, inputs: Mapping[str, object],
                 label: str = "") -> None:
        self.agent = agent
        self.controller = controller
        self.label = label
        self.inputs = dict(inputs)
        self._prev: int | None = None
        self._prev_inputs = dict(inputs)
        self.out: Outputs = controller.init(self.inputs)
        self.halted = False
        """True after a halt no machine edge explains (the machine is out of step)."""

    def view(self) -> AgentView:
        a, out = self.agent, self.out
        heading = out.get(f"{a}.heading")
        return AgentView((int(out[f"{a}.x"]), int(out[f"{a}.y"])), str(out[f"{a}.action"]),
                         None if heading is None else str(heading), bool(out[f"{a}.scout"]))

    def step(self, inputs: Mapping[str, object] | None = None) -> AgentView:
        """Advance one step with the environment's new inputs (default: unchanged)."""
        if self.halted:
            raise RuntimeError(f"{self.agent}'s controller is out of step after a halt; it "
                               "needs a new controller before it can step again")
        if inputs is not None:
            self.inputs = dict(inputs)
        self._prev, self._prev_inputs = self.controller.node, dict(self.inputs)
        self.out = self.controller.step(self.inputs)
        return self.view()

    def replan(self, is_safe: Callable[[AgentView], bool],
               inputs: Mapping[str, object] | None = None) -> AgentView | None:
        """Backtrack and pick a safe action (see the module docstring); None means halt."""
        if inputs is not None and self._prev is not None:
            self.controller.backend.set_node(self._prev)
            self.inputs = dict(inputs)
            self.out = self.controller.step(self.inputs)
            if is_safe(self.view()):
                return self.view()
        try:
            self.out = self.controller.replan(lambda out: is_safe(self._view_of(out)))
            return self.view()
        except NoSafeAction:
            self.halted = True
            return None

    def _view_of(self, out: Outputs) -> AgentView:
        saved, self.out = self.out, out
        try:
            return self.view()
        finally:
            self.out = saved
