"""Per-agent games of a heterogeneous team (thesis ch. 4): mission → one GR(1) game per agent.

A team mission has several agents, each with capabilities C_p (``capabilities push, sense``)
and one objective ``task patrol A, B``, and resolvable obstacles R unknown at synthesis time
(§4.1).  Its model, :class:`Team`, holds

* O, the static irresolvable obstacles: the map's walls (eq. 4.1, ``□ ¬l`` for every l ∈ O);
* R: every ``door`` and ``uncertain`` cell of the map and every ``resolvable`` statement, each
  with its action c_r and cells L_r (eq. 4.2): a door is pushed open in its own cell
  (eq. 4.4), an uncertain region is sensed from a free 4-neighbour (eq. 4.5), a ``resolvable``
  says ``resolved by CAP at C1, C2, …``; ``actually wall|free`` says what resolving finds
  (default free).  c_r must be some agent's capability and L_r must avoid O (eq. 4.2).

The map with its doors and uncertain cells is the *actual* environment (φ_a); synthesis assumes
the resolvable cells free (φ_s), as the thesis' two environment instances (§4.4).  r blocks p
iff c_r ∉ C_p (eq. 4.3), narrowed to the agent kinds of its ``blocks`` line when there is one;
:meth:`Team.augmented` is the set of cells eq. 4.3 adds to p's safety.

:func:`agent_game` is agent p's navigation game (thesis §4.2, the §3.1 navigation game of
``navigation.py`` for one robot): variables ``p.x, p.y`` (cell), ``p.action`` (stop/N/E/S/W),
``p.heading`` only for an agent with ``no uturns`` (the quadcopter turns on the spot and flies
backwards, §4.4), and ``p.scout`` of Patrol_p(lA, lB) (eq. 4.6)::

    □◇(lA ∧ ¬scout) ∧ □((lA ∧ ¬scout) → ○scout) ∧ □◇(lB ∧ scout) ∧ □((lB ∧ scout) → ○¬scout)

with scout kept elsewhere (it is the memory of which target is pending).  The walls, the extra
cells to avoid (found untraversable, or known resolvables that block p: φ_a^p restricted to
what is known) and the start state are parameters, so the coordination layer resynthesises
from the current state with new objectives (Algorithm 2).

*The other agents.*  The quadcopter flies above Cassie (§4.2), so no guarantee of p mentions
another agent's cell: in p's game the other agents are environment that cannot affect the
winning region.  Carried as input variables (``others=True``: each moves at most one cell per
step and stays off the walls) they multiply the explicit controller by the cells they can be in
(Cassie's game of case study 1: 34 → 1,391 nodes, 0.08 s → 2.6 s per synthesis,
``benchmarks/reports/coordination.md``), so by default they
are left out and the agents interact through the coordination layer only; the runtime keeps
Cassie's belief of the quadcopter with ``runtime.belief`` (``stride.runtime.coordination``).

*Runtime-assignable goals* (Algorithm 3, §4.3.6): with ``assignable``, p reads an input
``p.assist ∈ {none, l…}`` over the cells of L_r it could be asked to visit (θe: none; ρe: a
request stays until p stands in its cell, then returns to none; goal □◇ assist = none), and,
when some resolvable blocks p, an input ``p.hold`` (θe: ¬hold; ρs: hold′ → action′ = stop;
Je: □◇ ¬hold) — the "safe behaviour" of a blocked agent, switched without resynthesis.

:func:`team_game` joins the agents' games under φ_s into one game (all agents as system): what
``stride check`` and ``stride compile`` see for a team mission.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

from stride.compiler import ir
from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.abstractions.navigation import (
    ACTIONS,
    DELTA,
    HEADINGS,
    manhattan_at_most,
    motion_rules,
    off_walls,
)
from stride.dsl.check import Mission
from stride.dsl.diagnostics import Diagnostic, DiagnosticBag, Note, Span, StrideError
from stride.dsl.world import Cell, Grid

Pos = tuple[ir.Expr, ir.Expr]

DEFAULT_CAPABILITY = {"door": "push", "uncertain": "sense"}
"""c_r of the map's resolvable kinds (eqs. 4.4 and 4.5)."""


@dataclass(frozen=True)
class Resolvable:
    """r ∈ R: its cell, action c_r, cells L_r (eq. 4.2) and what resolving it finds."""

    name: str
    cell: Cell
    kind: str
    """``door``, ``uncertain`` or ``resolvable`` (a statement on a free cell)."""
    capability: str
    cells: tuple[Cell, ...]
    blocks_kinds: tuple[str, ...] = ()
    actually: str = "free"
    span: Span | None = None

    def blocks(self, agent: TeamAgent) -> bool:
        """Eq. 4.3: r is an obstacle for p iff c_r ∉ C_p (and p is of a listed kind)."""
        return self.capability not in agent.capabilities and (
            not self.blocks_kinds or agent.kind in self.blocks_kinds)


@dataclass(frozen=True)
class Patrol:
    """Patrol_p(lA, lB), eq. 4.6."""

    a: Cell
    b: Cell


@dataclass(frozen=True)
class TeamAgent:
    name: str
    kind: str
    capabilities: frozenset[str]
    start: Cell
    heading: str
    patrol: Patrol
    no_u_turns: bool
    sees: int | None
    span: Span
    task_span: Span


@dataclass(frozen=True)
class AgentState:
    """Where an agent stands when its game is (re)synthesised."""

    cell: Cell
    heading: str = "north"
    scout: bool = False


@dataclass(frozen=True)
class Assignable:
    """Algorithm 3's inputs of one agent: request cells (``p.assist``) and ``p.hold``."""

    goals: tuple[Cell, ...] = ()
    hold: bool = False


@dataclass(frozen=True)
class Team:
    mission: Mission
    grid: Grid
    agents: tuple[TeamAgent, ...]
    resolvables: tuple[Resolvable, ...]
    regions: tuple[frozenset[Cell], ...] = ()
    """Belief regions for Cassie's belief of the others (empty: one region)."""
    _by_name: dict[str, TeamAgent] = field(default_factory=dict, compare=False, repr=False)

    def __post_init__(self) -> None:
        self._by_name.update({a.name: a for a in self.agents})

    def agent(self, name: str) -> TeamAgent:
        return self._by_name[name]

    def walls(self) -> frozenset[Cell]:
        """O: the static irresolvable obstacles (eq. 4.1)."""
        return frozenset(self.grid.cells("wall"))

    def augmented(self, agent: TeamAgent) -> frozenset[Cell]:
        """The cells eq. 4.3 adds to O for ``agent``: the resolvables that block it."""
        return frozenset(r.cell for r in self.resolvables if r.blocks(agent))

    def assignable(self, agent: TeamAgent) -> Assignable:
        """Algorithm 3's inputs for ``agent``: every cell of L_r of a resolvable it can resolve,
        and a hold input when some resolvable blocks it."""
        goals = sorted({c for r in self.resolvables if r.capability in agent.capabilities
                        for c in r.cells}, key=self.grid.index)
        return Assignable(tuple(goals), any(r.blocks(agent) for r in self.resolvables))

    def name_of(self, cell: Cell) -> str:
        return f"l{self.grid.index(cell)}"


# -- the team model --------------------------------------------------------------------------

def team_of(mission: Mission) -> Team:
    """The team model of a checked mission; :class:`StrideError` for what ch. 4 cannot say."""
    bag = DiagnosticBag()
    grid = mission.grid
    if grid is None:
        span = mission.agents[0].span if mission.agents else mission.span
        raise StrideError(Diagnostic.error("a team mission needs a world map", span,
                                           hint='add a world block with map """ … """'))
    for ob in mission.obstacles:
        bag.error("dynamic obstacles in a team mission are not lowered yet (ch. 4 treats the "
                  "other agents as the environment)", ob.span,
                  hint="remove the obstacle, or give it a mission of its own")
    agents = []
    for ag in mission.agents:
        patrols = [t for t in ag.tasks if t.kind == "patrol"]
        for t in ag.tasks:
            if t.kind != "patrol":
                bag.error(f"a team agent's objective is Patrol(lA, lB) (eq. 4.6), not "
                          f"'{t.kind}'", t.span, hint="write: task patrol A, B")
        if not ag.tasks:
            bag.error(f"agent '{ag.name}' has no objective", ag.span,
                      hint="give it one: task patrol A, B (eq. 4.6)")
        for t in patrols[1:]:
            bag.error("a team agent has one patrol", t.span,
                      notes=[Note("its first patrol is here", patrols[0].span)])
        for t in patrols[:1]:
            if len(t.targets) != 2:
                bag.error(f"Patrol(lA, lB) takes two places, not {len(t.targets)}", t.span,
                          hint="write: task patrol A, B")
        if ag.formulas:
            bag.error("assume/guarantee lines in a team agent are not lowered yet",
                      ag.formulas[0].span, hint="the per-agent games are built from the tasks")
        if patrols and len(patrols[0].targets) == 2:
            t = patrols[0]
            agents.append(TeamAgent(ag.name, ag.kind, frozenset(ag.capabilities), ag.start,
                                    ag.heading, Patrol(t.targets[0].cell, t.targets[1].cell),
                                    ag.no_u_turns is not None,
                                    ag.sees[0] if ag.sees is not None else None, ag.span,
                                    t.span))
    resolvables = _resolvables(mission, grid, bag)
    caps = {c for ag in mission.agents for c in ag.capabilities}
    for r in resolvables:
        if r.capability not in caps:
            bag.error(f"no agent can resolve '{r.name}': none has the capability "
                      f"'{r.capability}' (eq. 4.2: c_r is some agent's capability)", r.span,
                      hint=f"add 'capabilities {r.capability}' to the agent that should "
                           "resolve it")
    bag.raise_if_errors()
    regions = tuple(reg.cells for reg in mission.regions)
    return Team(mission, grid, tuple(agents), tuple(resolvables), regions)


def _resolvables(mission: Mission, grid: Grid, bag: DiagnosticBag) -> list[Resolvable]:
    declared = {r.cell: r for r in mission.resolvables}
    out: list[Resolvable] = []
    for rd in mission.resolvables:
        kind = grid.kind(rd.cell)
        if kind in ("wall", "stairs"):
            bag.error(f"resolvable '{rd.name}' is in {grid.describe(rd.cell)}, a {kind} cell: "
                      "a resolvable obstacle stands where synthesis assumes a free cell",
                      rd.span, hint="put it on a free, door or uncertain cell of the map")
            continue
        if kind == "free":
            kind = "resolvable"
        cap = rd.resolved_by[0] if rd.resolved_by else DEFAULT_CAPABILITY.get(kind)
        if cap is None:
            bag.error(f"resolvable '{rd.name}' does not say how it is resolved", rd.span,
                      hint="add 'resolved by CAP at CELL' (or mark its cell as a door or an "
                           "uncertain region in the map's legend)")
            continue
        cells = rd.resolved_at or _default_cells(grid, rd.cell, kind)
        walls = [c for c in cells if grid.kind(c) == "wall"]
        if walls:
            bag.error(f"resolvable '{rd.name}' would be resolved from "
                      f"{grid.describe(walls[0])}, a wall (eq. 4.2: L_r avoids O)", rd.span,
                      hint="resolve it from a free cell")
            continue
        if not cells:
            bag.error(f"resolvable '{rd.name}' has no free cell to be resolved from", rd.span)
            continue
        out.append(Resolvable(rd.name, rd.cell, kind, cap, tuple(cells), rd.blocks,
                              rd.actually, rd.span))
    for kind in ("door", "uncertain"):
        for c in grid.cells(kind):
            if c in declared:
                continue
            cells = _default_cells(grid, c, kind)
            if not cells:
                bag.error(f"the {kind} at {grid.describe(c)} has no free neighbour to be "
                          "resolved from", cell_span(grid, c))
                continue
            out.append(Resolvable(f"{kind}_{c[0]}_{c[1]}", c, kind, DEFAULT_CAPABILITY[kind],
                                  cells, (), "free", cell_span(grid, c)))
    out.sort(key=lambda r: grid.index(r.cell))
    return out


def cell_span(grid: Grid, cell: Cell) -> Span:
    """The map character of ``cell`` (its row's span narrowed to one column)."""
    row = grid.row_spans[cell[1]]
    col = row.column + cell[0]
    return Span(row.file, row.line, col, row.line, col)


def _default_cells(grid: Grid, cell: Cell, kind: str) -> tuple[Cell, ...]:
    """L_r by kind: the door's own cell (eq. 4.4), else its free 4-neighbours N, E, S, W
    (eq. 4.5)."""
    if kind == "door":
        return (cell,)
    out = []
    for d in HEADINGS:
        dx, dy = DELTA[d]
        n = (cell[0] + dx, cell[1] + dy)
        if grid.contains(n) and grid.kind(n) not in ("wall",):
            out.append(n)
    return tuple(out)


# -- per-agent games -------------------------------------------------------------------------

def _pos(prefix: str, primed: bool = False) -> Pos:
    return ir.Var(f"{prefix}.x", primed), ir.Var(f"{prefix}.y", primed)


def _at(p: Pos, cell: Cell) -> ir.Expr:
    return ir.And((ir.Compare("=", p[0], ir.Const(cell[0])),
                   ir.Compare("=", p[1], ir.Const(cell[1]))))


def agent_game(team: Team, name: str, *, patrol: Patrol | None = None,
               state: AgentState | None = None, avoid: Iterable[Cell] = (),
               assignable: Assignable | None = None, others: bool = False,
               game_name: str | None = None) -> ir.Game:
    """Agent ``name``'s game: its original patrol from its start (φ_s) unless ``patrol`` and
    ``state`` say otherwise; ``avoid`` adds cells to O for it (found untraversable, or known
    resolvables that block it); ``assignable`` adds Algorithm 3's inputs; ``others`` carries
    the other agents' cells as inputs (see the module docstring)."""
    ctx = LoweringContext()
    agent = team.agent(name)
    _agent_into(ctx, team, agent, patrol or agent.patrol,
                state or AgentState(agent.start, agent.heading), frozenset(avoid), assignable)
    if others:
        for other in team.agents:
            if other.name != name:
                _other_into(ctx, team, other)
    return ctx.game(game_name or f"{team.mission.name}_{name}", team.mission.file)


def team_game(team: Team) -> ir.Game:
    """All agents' games under φ_s side by side (every agent a system player)."""
    ctx = LoweringContext()
    for agent in team.agents:
        _agent_into(ctx, team, agent, agent.patrol, AgentState(agent.start, agent.heading),
                    frozenset(), None)
    return ctx.game(team.mission.name, team.mission.file)


def lower_team(mission: Mission, ctx: LoweringContext) -> ir.Game:
    """:func:`team_game` of the mission (the hook of ``abstractions.lower``)."""
    try:
        team = team_of(mission)
    except StrideError as err:
        for d in err.diagnostics:
            ctx.bag.add(d)
        ctx.bag.raise_if_errors()
        raise
    return team_game(team)


def _agent_into(ctx: LoweringContext, team: Team, agent: TeamAgent, patrol: Patrol,
                state: AgentState, avoid: frozenset[Cell], assignable: Assignable | None
                ) -> None:
    grid, a = team.grid, agent.name
    cur, nxt = _pos(a), _pos(a, True)
    ctx.var(f"{a}.x", ir.IntDomain(0, grid.cols - 1), "sys", agent.span)
    ctx.var(f"{a}.y", ir.IntDomain(0, grid.rows - 1), "sys", agent.span)
    if agent.no_u_turns:
        ctx.var(f"{a}.heading", ir.EnumDomain(HEADINGS), "sys", agent.span)
    ctx.var(f"{a}.action", ir.EnumDomain(ACTIONS), "sys", agent.span)
    ctx.var(f"{a}.scout", ir.BoolDomain(), "sys", agent.task_span)
    where = team.name_of(state.cell)
    ctx.sys_init(_at(cur, state.cell), agent.span, f"{a} starts at {where}")
    ctx.sys_init(ir.eq(f"{a}.action", "stop"), agent.span, f"{a} starts standing still")
    motion_rules(ctx, grid, a, span=agent.span, heading=agent.no_u_turns,
                 no_u_turns=agent.span if agent.no_u_turns else None,
                 refs=("succ_r", "O, eq. 4.1"))
    for c in sorted(avoid, key=grid.index):
        span = next((r.span for r in team.resolvables if r.cell == c), cell_span(grid, c))
        ctx.sys_safety(ir.Not(_at(nxt, c)), span,
                       f"{a} never enters {team.name_of(c)} (eq. 4.3, known at runtime)")
    if agent.no_u_turns:
        ctx.sys_init(ir.eq(f"{a}.heading", state.heading), agent.span,
                     f"{a} starts heading {state.heading}")
    _patrol_into(ctx, team, agent, patrol, state.scout)
    if assignable is not None:
        _assignable_into(ctx, team, agent, assignable)


def _patrol_into(ctx: LoweringContext, team: Team, agent: TeamAgent, patrol: Patrol,
                 scout0: bool) -> None:
    """Patrol_p(lA, lB) with its scout proposition (eq. 4.6), scout kept elsewhere."""
    a, span = agent.name, agent.task_span
    cur = _pos(a)
    scout, scout_next = ir.Var(f"{a}.scout"), ir.Var(f"{a}.scout", True)
    la, lb = team.name_of(patrol.a), team.name_of(patrol.b)
    at_a = ir.And((_at(cur, patrol.a), ir.Not(scout)))
    at_b = ir.And((_at(cur, patrol.b), scout))
    ctx.sys_init(scout if scout0 else ir.Not(scout), span,
                 f"{a}.scout starts {'true' if scout0 else 'false'} (heading for "
                 f"{lb if scout0 else la})")
    ctx.sys_safety(ir.Implies(at_a, scout_next), span, f"{a} heads for {lb} after {la} "
                   "(eq. 4.6)")
    ctx.sys_safety(ir.Implies(at_b, ir.Not(scout_next)), span, f"{a} heads for {la} after "
                   f"{lb} (eq. 4.6)")
    ctx.sys_safety(ir.Implies(ir.And((ir.Not(at_a), ir.Not(at_b))), ir.Iff(scout_next, scout)),
                   span, f"{a}.scout keeps its value between {la} and {lb}")
    ctx.sys_liveness(at_a, span, f"{a} visits {la} infinitely often (eq. 4.6)")
    ctx.sys_liveness(at_b, span, f"{a} visits {lb} infinitely often (eq. 4.6)")


def assist_symbol(team: Team, cell: Cell | None) -> str:
    """The value of ``p.assist`` for a request at ``cell`` (``none`` for no request)."""
    return "none" if cell is None else team.name_of(cell)


def _assignable_into(ctx: LoweringContext, team: Team, agent: TeamAgent, spec: Assignable
                     ) -> None:
    a, span = agent.name, agent.span
    cur = _pos(a)
    if spec.goals:
        var = f"{a}.assist"
        symbols = ("none", *(assist_symbol(team, c) for c in spec.goals))
        ctx.var(var, ir.EnumDomain(symbols), "env", span)
        ctx.env_init(ir.eq(var, "none"), span, f"{a} starts with no request (Algorithm 3)")
        for c in spec.goals:
            g = assist_symbol(team, c)
            asked = ir.eq(var, g)
            ctx.env_safety(ir.Implies(ir.And((asked, ir.Not(_at(cur, c)))), ir.eq(var, g, True)),
                           span, f"a request to visit {g} stands until {a} is there")
            ctx.env_safety(ir.Implies(ir.And((asked, _at(cur, c))), ir.eq(var, "none", True)),
                           span, f"a request to visit {g} ends when {a} is there")
        ctx.sys_liveness(ir.eq(var, "none"), span,
                         f"{a} serves every runtime-assigned goal (Algorithm 3)")
    if spec.hold:
        var = f"{a}.hold"
        ctx.var(var, ir.BoolDomain(), "env", span)
        ctx.env_init(ir.Not(ir.Var(var)), span, f"{a} is not held at the start")
        ctx.sys_safety(ir.Implies(ir.Var(var, True), ir.eq(f"{a}.action", "stop", True)), span,
                       f"{a} stands still while held (safe behaviour, Algorithm 3)")
        ctx.env_liveness(ir.Not(ir.Var(var)), span, f"{a} is released infinitely often")


def _other_into(ctx: LoweringContext, team: Team, other: TeamAgent) -> None:
    """Another agent as environment: it starts where it starts, stays off the walls and moves
    at most one cell per step; nothing of the system depends on it (it flies above, §4.2)."""
    o, grid = other.name, team.grid
    cur, nxt = _pos(o), _pos(o, True)
    ctx.var(f"{o}.x", ir.IntDomain(0, grid.cols - 1), "env", other.span)
    ctx.var(f"{o}.y", ir.IntDomain(0, grid.rows - 1), "env", other.span)
    ctx.env_init(_at(cur, other.start), other.span, f"{o} starts at {team.name_of(other.start)}")
    for row in range(grid.rows):
        f = off_walls(grid, nxt, row)
        if f is not None:
            ctx.env_safety(f, grid.row_spans[row], f"{o} never enters a wall of row {row}")
    ctx.env_safety(manhattan_at_most(nxt, cur, 1), other.span,
                   f"{o} moves at most one cell per step")


def is_team_mission(mission: Mission) -> bool:
    """A mission for this abstraction: several agents, or resolvable obstacles (statements, or
    door / uncertain cells in the map)."""
    grid = mission.grid
    marked = grid is not None and any(True for k in ("door", "uncertain") for _ in grid.cells(k))
    return len(mission.agents) > 1 or bool(mission.resolvables) or marked
