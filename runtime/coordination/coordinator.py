"""The coordination layer of thesis Figure 4.1 run over a team: one step at a time.

Each step, for every agent: the **EC** block checks the action its controller chose against the
actual environment (:mod:`.characterisation`); on a violation the **NP** block backtracks in the
automaton for a safe action (:mod:`.replanning`), the **VR** block finds a capable helper
(:mod:`.resolution`) and the **TR** block changes the objectives (:mod:`.tasks`: Algorithm 2,
resynthesis with a stack, or Algorithm 3, runtime-assignable goals).  Then every agent takes its
action in the actual environment (a move into a cell it may not stand in is a bug and raises),
the agents that see keep a belief of the others (``runtime.belief``), and an obstacle is
resolved once an agent with c_r stands in a cell of L_r (only obstacles already met, but
for a door a capable agent walks into on its own way: it pushes it open, and no request
or resynthesis follows).

*Timing.*  Resynthesis starts at the beginning of the step after the violation (the blocked
agent takes its replanned safe action meanwhile) or at once after a resolution; resynthesised
controllers start standing still (their games' initial action is ``stop``), which is the pause
Algorithm 3 avoids.

:func:`coordinate` returns a :class:`Run`: per step each agent's cell, action, heading, scout
and objective, the events, the doors open and the beliefs — what the pictures
(:mod:`.render`) and a 3-D playback (``SceneFrame.quad``, ``SceneFrame.doors_open``) need.
"""

from __future__ import annotations

import json
import tempfile
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from stride.compiler.abstractions.multiagent import (
    AgentState,
    Patrol,
    Resolvable,
    Team,
    TeamAgent,
    assist_symbol,
)
from stride.dsl.diagnostics import Diagnostic
from stride.dsl.world import Cell
from stride.runtime.belief import BeliefTracker, BeliefWorld, Visible
from stride.runtime.coordination.characterisation import Violation, characterise, safe
from stride.runtime.coordination.environment import Environment, successor
from stride.runtime.coordination.replanning import AgentView, NavigationPlanner
from stride.runtime.coordination.resolution import Request, find_helper
from stride.runtime.coordination.synthesis import Synthesised, synthesise
from stride.runtime.coordination.tasks import (
    Assignable,
    CoordinationError,
    Objective,
    Objectives,
    Resynthesis,
)

METHODS = ("resynthesis", "assignable")


@dataclass(frozen=True)
class Event:
    step: int
    kind: str
    """violation, replan, halt, request, objectives, assign, resynthesis, resolved, restored."""
    agent: str
    text: str
    cell: Cell | None = None
    obstacle: str | None = None
    seconds: float | None = None


@dataclass(frozen=True)
class AgentStep:
    cell: Cell
    action: str
    heading: str | None
    scout: bool
    objective: Patrol
    held: bool = False
    """Algorithm 3: the agent stands still for an obstacle being resolved (``p.hold``)."""
    request: Cell | None = None
    """Algorithm 3: the cell the agent is asked to visit (``p.assist``)."""


@dataclass(frozen=True)
class BeliefStep:
    """What ``viewer`` believes about ``other``: seen in a cell, or the cells it may be in."""

    viewer: str
    other: str
    visible: bool
    cells: frozenset[Cell]


@dataclass(frozen=True)
class Step:
    t: int
    agents: dict[str, AgentStep]
    events: tuple[Event, ...]
    doors_open: frozenset[str]
    known: frozenset[str]
    """Obstacles met and not yet resolved."""
    resolved: dict[str, str]
    beliefs: tuple[BeliefStep, ...] = ()


@dataclass
class Run:
    mission: str
    method: str
    team: Team
    steps: list[Step] = field(default_factory=list)
    syntheses: list[Synthesised] = field(default_factory=list)

    @property
    def events(self) -> list[Event]:
        return [e for s in self.steps for e in s.events]

    def cells(self, agent: str) -> list[Cell]:
        return [s.agents[agent].cell for s in self.steps]

    def to_json(self) -> str:
        """The run as JSON (cells as [col, row]); wall times are left out, so the same mission
        gives the same bytes (they are in :meth:`timings`)."""
        def enc(o: object) -> object:
            if isinstance(o, (set, frozenset)):
                return sorted(enc(x) for x in o)  # type: ignore[type-var]
            if isinstance(o, tuple):
                return [enc(x) for x in o]
            if isinstance(o, dict):
                return {str(k): enc(v) for k, v in o.items()}
            if isinstance(o, list):
                return [enc(x) for x in o]
            return o
        steps = []
        for s in self.steps:
            d = asdict(s)
            for e in d["events"]:
                del e["seconds"]
            steps.append(enc(d))
        data = {"mission": self.mission, "method": self.method,
                "agents": [a.name for a in self.team.agents], "steps": steps,
                "syntheses": [{"name": s.name, "nodes": s.nodes} for s in self.syntheses]}
        return json.dumps(data, indent=1, sort_keys=True)

    def timings(self) -> str:
        """Wall time of every synthesis, one line each (seconds; differ from run to run)."""
        return "".join(f"{s.name}: {s.nodes} nodes, {s.seconds:.3f} s ("
                       + ", ".join(f"{k} {v:.3f}" for k, v in s.timings.items()) + ")\n"
                       for s in self.syntheses)


class Coordinator:
    """The four blocks of Figure 4.1 over one team (see the module docstring)."""

    def __init__(self, team: Team, method: str = "resynthesis", workdir: Path | None = None,
                 progress: Callable[[str], None] | None = None) -> None:
        if method not in METHODS:
            raise ValueError(f"unknown method {method!r}; the methods are {', '.join(METHODS)}")
        self.team = team
        self.method = method
        self.progress = progress
        self._tmp = None if workdir is not None else tempfile.TemporaryDirectory(
            prefix="stride-coordinate-")
        self.workdir = workdir if workdir is not None else Path(self._tmp.name)  # type: ignore[union-attr]
        self.actual = Environment.actual_of(team)
        self.assumed = Environment.assumed(team)
        self.known: dict[str, Resolvable] = {}
        self.cells = {a.name: a.start for a in team.agents}
        self.run = Run(team.mission.name, method, team)
        self.t = 0
        self._events: list[Event] = []
        self._rounds = 0
        self._due = False
        objectives = {a.name: Objective(a.patrol) for a in team.agents}
        self.resynthesis = Resynthesis(objectives) if method == "resynthesis" else None
        self.assignable = Assignable() if method == "assignable" else None
        self.planners: dict[str, NavigationPlanner] = {}
        self._synthesise({a.name: AgentState(a.start, a.heading, False) for a in team.agents},
                         objectives, "initial synthesis")
        self.trackers = self._trackers()

    def close(self) -> None:
        if self._tmp is not None:
            self._tmp.cleanup()

    # -- blocks ----------------------------------------------------------------------------
    def _event(self, kind: str, agent: str, text: str, **kw: object) -> None:
        e = Event(self.t, kind, agent, text, **kw)  # type: ignore[arg-type]
        self._events.append(e)
        if self.progress:
            self.progress(f"step {self.t}: {text}")

    def _avoid(self, agent: TeamAgent) -> frozenset[Cell]:
        known = {r.cell for r in self.known.values() if r.blocks(agent)}
        return frozenset(known | self.actual.untraversable(agent))

    def _synthesise(self, states: dict[str, AgentState], objectives: Objectives,
                    why: str) -> None:
        t0 = time.perf_counter()
        parts = []
        for agent in self.team.agents:
            a = agent.name
            obj = objectives[a]
            state = AgentState(states[a].cell, states[a].heading, obj.scout)
            spec = self.team.assignable(agent) if self.assignable is not None else None
            done = synthesise(self.team, a, self.workdir, f"{a}_{self._rounds:02d}",
                              patrol=obj.patrol, state=state, avoid=self._avoid(agent),
                              assignable=spec)
            self.run.syntheses.append(done)
            self.planners[a] = NavigationPlanner(a, done.controller, self._inputs(a),
                                                 done.name)
            parts.append(f"{a} Patrol({self.team.name_of(obj.patrol.a)}, "
                         f"{self.team.name_of(obj.patrol.b)}) {done.nodes} nodes")
        self._rounds += 1
        self._event("resynthesis", "", f"{why}: " + "; ".join(parts),
                    seconds=time.perf_counter() - t0)

    def _inputs(self, agent: str) -> dict[str, object]:
        if self.assignable is None:
            return {}
        spec = self.team.assignable(self.team.agent(agent))
        out: dict[str, object] = {}
        if spec.goals:
            out[f"{agent}.assist"] = assist_symbol(self.team, self.assignable.assist.get(agent))
        if spec.hold:
            out[f"{agent}.hold"] = agent in self.assignable.hold
        return out

    def _passable_known(self, agent: TeamAgent, cell: Cell) -> bool:
        return self.assumed.passable(agent, cell) and cell not in self._avoid(agent)

    def _resolve(self) -> None:
        """An obstacle met before is resolved by a capable agent standing in L_r; one nobody
        has met is resolved only by a capable agent walking into it (Cassie pushing a door
        open on her way), which asks nothing of the task replanner."""
        self._in_passing()
        for r in sorted(self.known.values(), key=lambda r: self.team.grid.index(r.cell)):
            by = next((a for a in self.team.agents if r.capability in a.capabilities
                       and self.cells[a.name] in r.cells), None)
            if by is None:
                continue
            outcome = self.actual.resolve(r)
            del self.known[r.name]
            found = {"free": "open" if r.kind == "door" else "traversable",
                     "wall": "untraversable"}[outcome]
            self._event("resolved", by.name, f"{by.name} resolves {r.name} at "
                        f"{self.team.name_of(r.cell)} by '{r.capability}' from "
                        f"{self.team.name_of(self.cells[by.name])}: {found}", cell=r.cell,
                        obstacle=r.name)
            if self.resynthesis is not None:
                restored = self.resynthesis.on_resolved(r, outcome)
                self._event("restored", "", "objectives popped: " + self._describe(restored))
                self._due = True
            else:
                assert self.assignable is not None
                self.assignable.on_resolved(r, outcome)

    def _in_passing(self) -> None:
        for r in self.actual.standing():
            if r.name in self.known or r.actually != "free" or r.cell not in r.cells:
                continue
            by = next((a for a in self.team.agents if r.capability in a.capabilities
                       and self.cells[a.name] == r.cell), None)
            if by is not None:
                self.actual.resolve(r)
                self._event("resolved", by.name, f"{by.name} resolves {r.name} at "
                            f"{self.team.name_of(r.cell)} by '{r.capability}' on its way "
                            "(nobody had met it)", cell=r.cell, obstacle=r.name)

    def _describe(self, objectives: Objectives) -> str:
        n = self.team.name_of
        return "; ".join(f"{a} Patrol({n(o.patrol.a)}, {n(o.patrol.b)})"
                         for a, o in objectives.items())

    def _violation(self, agent: TeamAgent, view: AgentView, v: Violation) -> AgentView | None:
        a, r, n = agent.name, v.obstacle, self.team.name_of
        self.known[r.name] = r
        self._event("violation", a, f"{a} in {n(v.cell)} finds {r.name} at {n(v.target)} "
                    f"({r.kind}; needs '{r.capability}', which {a} lacks)", cell=v.target,
                    obstacle=r.name)

        def is_safe(alt: AgentView) -> bool:
            return alt.cell == view.cell and safe(self.actual, agent, alt.cell, alt.action)

        request = find_helper(self.team, r, a, self.cells, self._passable_known)
        self._event("request", request.helper, f"{a} asks {request.helper} to "
                    f"{r.capability} {r.name} from {n(request.cell)}", cell=request.cell,
                    obstacle=r.name)
        if self.assignable is not None:
            self.assignable.on_violation(request)
            new = self.planners[a].replan(is_safe, self._inputs(a))
            self._event("assign", request.helper, f"{request.helper}.assist := "
                        f"{n(request.cell)}, {a}.hold := true (no resynthesis)",
                        cell=request.cell, obstacle=r.name)
        else:
            new = self.planners[a].replan(is_safe)
            self._task_replan(request, v)
        if new is None:
            self._event("halt", a, f"{a} halts in {n(view.cell)}: no known-safe alternative "
                        "in its automaton", cell=view.cell)
        else:
            self._event("replan", a, f"{a} backtracks in its automaton: {view.action} → "
                        f"{new.action}", cell=view.cell)
        return new

    def _task_replan(self, request: Request, v: Violation) -> None:
        assert self.resynthesis is not None
        scouts = {a: self.planners[a].view().scout for a in self.planners}
        new = self.resynthesis.on_violation(request, v.cell, scouts)
        self._event("objectives", "", "objectives pushed; now " + self._describe(new))
        self._due = True

    # -- the loop --------------------------------------------------------------------------
    def step(self) -> Step:
        """One step of the team (see the module docstring)."""
        team = self.team
        self._resolve()
        if self._due:
            self._due = False
            assert self.resynthesis is not None
            states = {a: AgentState(self.cells[a], self.planners[a].view().heading or "north")
                      for a in self.planners}
            self._synthesise(states, self.resynthesis.objectives, "resynthesis")
        actions: dict[str, str] = {}
        views: dict[str, AgentView] = {}
        for agent in team.agents:
            a = agent.name
            view = self.planners[a].view()
            if view.cell != self.cells[a]:
                raise RuntimeError(f"{a}'s controller is in {view.cell}, the agent in "
                                   f"{self.cells[a]}")
            v = characterise(self.actual, agent, view.cell, view.action, self.t)
            if v is not None:
                new = self._violation(agent, view, v)
                view = new if new is not None else AgentView(view.cell, "stop", view.heading,
                                                             view.scout)
            views[a] = view
            actions[a] = view.action
        objectives = self._objectives()
        tr = self.assignable
        record = Step(self.t, {a: AgentStep(views[a].cell, actions[a], views[a].heading,
                                            views[a].scout, objectives[a],
                                            tr is not None and a in tr.hold,
                                            None if tr is None else tr.assist.get(a))
                               for a in views},
                      tuple(self._events), self.actual.doors_open(),
                      frozenset(self.known), dict(self.actual.resolved), self._beliefs())
        self._events = []
        self.run.steps.append(record)
        for agent in team.agents:
            a = agent.name
            nxt = successor(self.cells[a], actions[a])
            if not self.actual.passable(agent, nxt):
                raise CoordinationError(Diagnostic.error(
                    f"step {self.t}: {a} would enter {team.name_of(nxt)}, where it cannot "
                    "stand — the coordination layer let an unsafe action through"))
            self.cells[a] = nxt
        if self.assignable is not None:
            for a, cell in list(self.assignable.assist.items()):
                if views[a].cell == cell:
                    self.assignable.served(a, cell)
        for a, planner in self.planners.items():
            if planner.halted:
                continue
            stepped = planner.step(self._inputs(a))
            if stepped.cell != self.cells[a]:
                raise RuntimeError(f"{a}'s controller moved to {stepped.cell}, the agent to "
                                   f"{self.cells[a]}")
        self._track()
        self.t += 1
        return record

    def _objectives(self) -> dict[str, Patrol]:
        if self.resynthesis is not None:
            return {a: o.patrol for a, o in self.resynthesis.objectives.items()}
        return {a.name: a.patrol for a in self.team.agents}

    # -- beliefs of the others (Cassie's belief of the quadcopter, §4.4) -----------------
    def _trackers(self) -> dict[tuple[str, str], tuple[BeliefWorld, BeliefTracker]]:
        team, grid = self.team, self.team.grid
        rows = ["".join("#" if grid.kind((c, r)) == "wall" else "." for c in range(grid.cols))
                for r in range(grid.rows)]
        out = {}
        for viewer in team.agents:
            if viewer.sees is None:
                continue
            regions: list[set[int]] | int = [{grid.index(c) for c in reg}
                                             for reg in team.regions] or 1
            world = BeliefWorld.build(rows, regions, radius=viewer.sees)
            for other in team.agents:
                if other.name != viewer.name:
                    tracker = BeliefTracker(world, grid.index(self.cells[viewer.name]),
                                            grid.index(self.cells[other.name]))
                    out[(viewer.name, other.name)] = (world, tracker)
        return out

    def _track(self) -> None:
        idx = self.team.grid.index
        for (viewer, other), (world, tracker) in self.trackers.items():
            r, o = idx(self.cells[viewer]), idx(self.cells[other])
            tracker.step(r, world.observe(r, o))

    def _beliefs(self) -> tuple[BeliefStep, ...]:
        out = []
        grid = self.team.grid
        for (viewer, other), (_, tracker) in sorted(self.trackers.items()):
            cells = frozenset(grid.cell_of(i) for i in tracker.possible_cells())
            out.append(BeliefStep(viewer, other, isinstance(tracker.state, Visible), cells))
        return tuple(out)


def coordinate(team: Team, steps: int, method: str = "resynthesis", *,
               workdir: Path | None = None, progress: Callable[[str], None] | None = None
               ) -> Run:
    """Run the team for ``steps`` steps under the coordination layer."""
    coordinator = Coordinator(team, method, workdir, progress)
    try:
        for _ in range(steps):
            coordinator.step()
    finally:
        coordinator.close()
    return coordinator.run
