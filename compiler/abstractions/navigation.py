"""The fully observable navigation game of thesis §3.1 and §3.4: mission → Game IR.

State S = L_r,c × L_o × H_r,c × N_a (§3.4) plus task memory.  Variables, for agent ``a`` and
each obstacle ``o``:

    a.x ∈ 0..cols−1, a.y ∈ 0..rows−1   robot cell l_r,c as (col, row)              system
    a.heading ∈ {north, east, south, west}  h_r,c                                  system
    a.action ∈ {stop, north, east, south, west}  navigation action n_a             system
    o.x, o.y                           obstacle cell l_o                           environment

Cells are coordinates, so adjacency is arithmetic (x′ = x + 1) instead of one formula per pair
of cells.  *Who owns the robot cell:* the thesis makes l_r,c an environment input moved
deterministically by the system's previous action; here it is a system output constrained by
the same deterministic rule, which gives the same game with fewer assumptions to state.
*Step order* (Mealy): in every step the action chosen in the previous step is executed — the
robot moves to succ_r(l_r,c, n_a) while the obstacle moves at the same time (environment first:
it picks o′ without knowing the new action) — and then the system picks the next action
knowing o′.  Hence, with δ(n_a) the move of an action:

    ρs:  (a.x′, a.y′) = (a.x, a.y) + δ(a.action)          succ_r (§3.4)
         a.heading′ = a.action if a.action ≠ stop else a.heading
         (a.x′, a.y′) ∉ walls                              static obstacles (§3.1)
         (a.x′, a.y′) ≠ (o.x′, o.y′) ∧ (o.x′, o.y′) ≠ (a.x, a.y)   no collision, no tailgating
    ρe:  (o.x′, o.y′) ∉ walls,  |o.x′ − o.x| + |o.y′ − o.y| ≤ k        (§3.1 b)
         a.action = stop → (o.x′, o.y′) ≠ (a.x, a.y)                  (§3.1 a)
    Je:  □◇ |o.x − a.x| + |o.y − a.y| > K                             (§3.1 c)

|dx| + |dy| ≤ k is written as the four linear inequalities ±dx ± dy ≤ k, and > K as the
disjunction of ±dx ± dy > K.  Tasks add system goals (eq. 4.6 for patrol) and memory; see
:func:`_tasks`.
"""

from __future__ import annotations

from stride.compiler import ir
from stride.compiler.abstractions.common import (
    LoweringContext,
    formula_conjuncts,
    not_lowered_yet,
)
from stride.compiler.abstractions.formulas import CellSym, PlaceSym, Scope, VarSym
from stride.dsl.check import Agent, Mission, Obstacle
from stride.dsl.diagnostics import Span
from stride.dsl.world import Cell, Grid, runs

HEADINGS = ("north", "east", "south", "west")
ACTIONS = ("stop", *HEADINGS)
DELTA = {"north": (0, -1), "east": (1, 0), "south": (0, 1), "west": (-1, 0)}
OPPOSITE = {"north": "south", "east": "west", "south": "north", "west": "east"}

Pos = tuple[ir.Expr, ir.Expr]


def _pos(prefix: str, primed: bool = False) -> Pos:
    return ir.Var(f"{prefix}.x", primed), ir.Var(f"{prefix}.y", primed)


def _at(p: Pos, cell: Cell) -> ir.Expr:
    return ir.And((ir.Compare("=", p[0], ir.Const(cell[0])),
                   ir.Compare("=", p[1], ir.Const(cell[1]))))


def _same(p: Pos, q: Pos) -> ir.Expr:
    return ir.And((ir.Compare("=", p[0], q[0]), ir.Compare("=", p[1], q[1])))


def _shift(e: ir.Expr, d: int) -> ir.Expr:
    return e if d == 0 else ir.Add(e, ir.Const(d))


def _moved(new: ir.Expr, old: ir.Expr, d: int) -> ir.Expr:
    """new = old + d, with no negative constant (new + 1 = old for d = −1)."""
    if d >= 0:
        return ir.Compare("=", new, _shift(old, d))
    return ir.Compare("=", _shift(new, -d), old)


def off_walls(grid: Grid, p: Pos, row: int) -> ir.Expr | None:
    """y = row → x outside every run of walls of that row (None when the row has none)."""
    walls = grid.row_cells(row, "wall")
    if not walls:
        return None
    if len(walls) == grid.cols:
        return ir.Compare("!=", p[1], ir.Const(row))
    outside = [ir.Or((ir.Compare("<", p[0], ir.Const(a)), ir.Compare(">", p[0], ir.Const(b))))
               if a != b else ir.Compare("!=", p[0], ir.Const(a)) for a, b in runs(walls)]
    return ir.Implies(ir.Compare("=", p[1], ir.Const(row)), ir.conj(outside))


def manhattan_at_most(p: Pos, q: Pos, k: int) -> ir.Expr:
    """|p.x − q.x| + |p.y − q.y| ≤ k  ≡  ⋀ over signs of ±(p.x − q.x) ± (p.y − q.y) ≤ k."""
    (px, py), (qx, qy) = p, q
    return ir.conj([
        ir.Compare("<=", ir.Add(px, py), _shift(ir.Add(qx, qy), k)),
        ir.Compare("<=", ir.Add(px, qy), _shift(ir.Add(qx, py), k)),
        ir.Compare("<=", ir.Add(qx, py), _shift(ir.Add(px, qy), k)),
        ir.Compare("<=", ir.Add(qx, qy), _shift(ir.Add(px, py), k)),
    ])


def manhattan_beyond(p: Pos, q: Pos, k: int) -> ir.Expr:
    """|p.x − q.x| + |p.y − q.y| > k  ≡  ⋁ over signs of ±(p.x − q.x) ± (p.y − q.y) > k."""
    (px, py), (qx, qy) = p, q
    return ir.disj([
        ir.Compare(">", ir.Add(px, py), _shift(ir.Add(qx, qy), k)),
        ir.Compare(">", ir.Add(px, qy), _shift(ir.Add(qx, py), k)),
        ir.Compare(">", ir.Add(qx, py), _shift(ir.Add(px, qy), k)),
        ir.Compare(">", ir.Add(qx, qy), _shift(ir.Add(px, py), k)),
    ])


def check_supported(m: Mission, ctx: LoweringContext) -> None:
    """Constructs whose lowering belongs to a later abstraction get a diagnostic, never a
    silently wrong game."""
    for extra in m.agents[1:]:
        not_lowered_yet(ctx, "multi-agent missions (thesis ch. 4) are not lowered yet",
                        extra.span, "keep one agent per mission file for now")
    observed = any(agent.sees is not None for agent in m.agents[:1])
    if m.regions_span is not None and not observed:
        ctx.bag.error("belief regions need partial observability: the agent has no 'sees' "
                      "line", m.regions_span,
                      hint="add 'sees 4 cells, blocked by wall' to the agent, or remove "
                           "'regions' for the fully observable game")
    if m.belief is not None and not observed:
        ctx.bag.error("'belief' needs partial observability: the agent has no 'sees' line",
                      m.belief[1], hint="add 'sees 4 cells, blocked by wall' to the agent, or "
                                        "remove 'belief' for the fully observable game")
    for res in m.resolvables:
        not_lowered_yet(ctx, "resolvable obstacles (§4.1) are not lowered yet", res.span,
                        "mark the cell as a wall or free in the map for now")
    grid = m.grid
    if grid is not None:
        for kind in ("door", "uncertain"):
            for c in grid.cells(kind):
                not_lowered_yet(ctx, f"{kind} cells (§4.4) are not lowered yet", grid.row_spans[
                    c[1]], f"use '#' or '.' for {grid.describe(c)} in the fully observable game")
                break


def lower_navigation(m: Mission, ctx: LoweringContext) -> ir.Game:
    """The navigation game of the mission's agent (see the module docstring for ρe, ρs)."""
    check_supported(m, ctx)
    grid = m.grid
    if grid is None:
        ctx.bag.error("an agent needs a world map to navigate", m.agents[0].span,
                      hint='add a world block with map """ … """')
        ctx.bag.raise_if_errors()
        raise AssertionError("unreachable")
    agent = m.agents[0]
    if agent.sees is not None:  # partial observability: the belief game (§3.4.1, §3.5)
        ctx.bag.raise_if_errors()
        from stride.compiler.abstractions.belief import lower_belief

        return lower_belief(m, ctx)
    a = agent.name
    ctx.var(f"{a}.x", ir.IntDomain(0, grid.cols - 1), "sys", agent.start_span)
    ctx.var(f"{a}.y", ir.IntDomain(0, grid.rows - 1), "sys", agent.start_span)
    ctx.var(f"{a}.heading", ir.EnumDomain(HEADINGS), "sys", agent.start_span)
    ctx.var(f"{a}.action", ir.EnumDomain(ACTIONS), "sys", agent.span)
    for ob in m.obstacles:
        ctx.var(f"{ob.name}.x", ir.IntDomain(0, grid.cols - 1), "env", ob.span)
        ctx.var(f"{ob.name}.y", ir.IntDomain(0, grid.rows - 1), "env", ob.span)
    _robot(ctx, grid, agent)
    for ob in m.obstacles:
        _obstacle(ctx, grid, agent, ob)
    _tasks(ctx, agent)
    agent_formulas(ctx, m, agent, grid)
    ctx.bag.raise_if_errors()
    return ctx.game(m.name, m.file)


def agent_formulas(ctx: LoweringContext, m: Mission, agent: Agent, grid: Grid) -> None:
    """The agent's raw ``assume`` / ``guarantee`` lines over the derived variables: places,
    ``A.cell`` and ``O.cell`` as cells, every declared variable by its name."""
    a = agent.name
    scope = Scope(grid=(grid.cols, grid.rows))
    scope.symbols.update({p.name: PlaceSym(p.cell) for p in m.places.values()})
    scope.symbols[f"{a}.cell"] = CellSym(f"{a}.x", f"{a}.y")
    for ob in m.obstacles:
        scope.symbols[f"{ob.name}.cell"] = CellSym(f"{ob.name}.x", f"{ob.name}.y")
    for v in ctx.variables:
        scope.symbols[v.name] = VarSym(v.name, v.domain)
    formula_conjuncts(ctx, scope, agent.formulas)


def _robot(ctx: LoweringContext, grid: Grid, agent: Agent) -> None:
    a = agent.name
    ctx.sys_init(_at(_pos(a), agent.start), agent.start_span, f"{a} starts at {agent.start}")
    ctx.sys_init(ir.eq(f"{a}.heading", agent.heading), agent.start_span,
                 f"{a} starts heading {agent.heading}")
    ctx.sys_init(ir.eq(f"{a}.action", "stop"), agent.start_span, f"{a} starts standing still")
    motion_rules(ctx, grid, a, span=agent.span, heading=True, no_u_turns=agent.no_u_turns,
                 refs=("succ_r, §3.4", "static obstacles, §3.1"))


def motion_rules(ctx: LoweringContext, grid: Grid, a: str, *, span: Span | None, heading: bool,
                 no_u_turns: Span | None, refs: tuple[str, str]) -> None:
    """Robot ``a``'s moves on the coarse grid (ρs): succ_r of its action (and the heading it
    leaves with, when it has one), never into a wall, only east or west on stairs, and with
    ``no_u_turns`` never the action opposite its heading.  ``refs`` name the thesis' rules for
    the moves and for the walls in the conjuncts' labels (navigation §3.4/§3.1, O of eq. 4.1
    in the team games, which share these rules)."""
    moves_ref, walls_ref = refs
    cur, nxt = _pos(a), _pos(a, True)
    action = ir.Var(f"{a}.action")
    for d in ACTIONS:
        dx, dy = DELTA.get(d, (0, 0))
        parts = [_moved(nxt[0], cur[0], dx), _moved(nxt[1], cur[1], dy)]
        if heading:
            parts.append(ir.Compare("=", ir.Var(f"{a}.heading", True), ir.Var(f"{a}.heading"))
                         if d == "stop" else ir.eq(f"{a}.heading", d, primed=True))
        ctx.sys_safety(ir.Implies(ir.Compare("=", action, ir.Const(d)), ir.conj(parts)), span,
                       f"{a} stays put when its action is stop ({moves_ref})" if d == "stop"
                       else f"{a} moves one cell {d} when its action is {d} ({moves_ref})")
    for row in range(grid.rows):
        f = off_walls(grid, nxt, row)
        if f is not None:
            ctx.sys_safety(f, grid.row_spans[row],
                           f"{a} never enters a wall of row {row} ({walls_ref})")
    for c in grid.cells("stairs"):
        ctx.sys_safety(ir.Implies(_at(nxt, c), ir.disj(
            [ir.eq(f"{a}.action", d, primed=True) for d in ("stop", "east", "west")])),
            grid.row_spans[c[1]], f"{a} moves only east or west on the stairs at "
                                  f"{grid.describe(c)}")
    if no_u_turns is not None:
        for h in HEADINGS:
            ctx.sys_safety(ir.Implies(ir.eq(f"{a}.heading", h, primed=True),
                                      ir.Compare("!=", ir.Var(f"{a}.action", True),
                                                 ir.Const(OPPOSITE[h]))),
                           no_u_turns, f"{a} makes no U-turn when heading {h}")


def _obstacle(ctx: LoweringContext, grid: Grid, agent: Agent, ob: Obstacle) -> None:
    o, a = ob.name, agent.name
    cur, nxt = _pos(o), _pos(o, True)
    robot, robot_next = _pos(a), _pos(a, True)
    ctx.env_init(_at(cur, ob.start), ob.span, f"{o} starts at {ob.start}")
    for row in range(grid.rows):
        f = off_walls(grid, nxt, row)
        if f is not None:
            ctx.env_safety(f, grid.row_spans[row], f"{o} never enters a wall of row {row}")
    ctx.env_safety(manhattan_at_most(nxt, cur, ob.moves), ob.moves_span or ob.span,
                   f"{o} moves at most {ob.moves} cell{'s' if ob.moves != 1 else ''} per turn "
                   "(§3.1 b)")
    if ob.avoids_stopped is not None:
        ctx.env_safety(ir.Implies(ir.eq(f"{a}.action", "stop"), ir.Not(_same(nxt, robot))),
                       ob.avoids_stopped, f"{o} never collides with {a} standing still (§3.1 a)")
    if ob.leaves is not None:
        k, span = ob.leaves
        ctx.env_liveness(manhattan_beyond(cur, robot, k), span,
                         f"{o} is infinitely often more than {k} cell{'s' if k != 1 else ''} "
                         f"away from {a} (§3.1 c)")
    ctx.sys_safety(ir.Not(_same(robot_next, nxt)), ob.span, f"{a} never collides with {o}")
    ctx.sys_safety(ir.Not(_same(nxt, robot)), ob.span,
                   f"{o} never enters the cell {a} is leaving")


def _tasks(ctx: LoweringContext, agent: Agent) -> None:
    """Task goals.  ``visit P0 then … then Pn−1 forever`` counts visits in order with memory
    a.visitK ∈ 0..n−1 (the thesis' requestPending bits for n = 2):

        a.visitK = k ∧ at Pk → a.visitK′ = (k + 1) mod n,   a.visitK = k ∧ ¬at Pk → a.visitK′ = k
        □◇ (a.visitK = n − 1 ∧ at Pn−1)

    ``patrol A, B``: □◇ at A ∧ □◇ at B (eq. 4.6 without the scout flag of ch. 4);
    ``reach P``: memory r′ ↔ r ∨ at P, □◇ r;  ``avoid P``: □ ¬at P′."""
    a = agent.name
    cur, nxt = _pos(a), _pos(a, True)
    for k, task in enumerate(agent.tasks):
        cells = [t.cell for t in task.targets]
        names = [t.text for t in task.targets]
        if task.kind == "visit" and len(cells) == 1 or task.kind == "patrol":
            for t in task.targets:
                ctx.sys_liveness(_at(cur, t.cell), task.span, f"{a} visits {t.text} "
                                 "infinitely often")
        elif task.kind == "visit":
            mem = f"{a}.visit{k}"
            n = len(cells)
            ctx.var(mem, ir.IntDomain(0, n - 1), "sys", task.span)
            ctx.sys_init(ir.eq(mem, 0), task.span, f"{a} is first heading for {names[0]}")
            for i, c in enumerate(cells):
                here = ir.And((ir.eq(mem, i), _at(cur, c)))
                ctx.sys_safety(ir.Implies(here, ir.eq(mem, (i + 1) % n, True)), task.span,
                               f"{a} heads for {names[(i + 1) % n]} after {names[i]}")
                ctx.sys_safety(ir.Implies(ir.And((ir.eq(mem, i), ir.Not(_at(cur, c)))),
                                          ir.eq(mem, i, True)), task.span,
                               f"{a} keeps heading for {names[i]} until it gets there")
            ctx.sys_liveness(ir.And((ir.eq(mem, n - 1), _at(cur, cells[-1]))), task.span,
                             f"{a} visits {' then '.join(names)} in order, infinitely often")
        elif task.kind == "reach":
            mem = f"{a}.reached{k}"
            ctx.var(mem, ir.BoolDomain(), "sys", task.span)
            ctx.sys_init(ir.Not(ir.Var(mem)), task.span, f"{a} has not reached {names[0]} yet")
            ctx.sys_safety(ir.Iff(ir.Var(mem, True), ir.Or((ir.Var(mem), _at(cur, cells[0])))),
                           task.span, f"{a} remembers reaching {names[0]}")
            ctx.sys_liveness(ir.Var(mem), task.span, f"{a} eventually reaches {names[0]}")
        elif task.kind == "avoid":
            for t in task.targets:
                ctx.sys_safety(ir.Not(_at(nxt, t.cell)), task.span, f"{a} never enters "
                               f"{t.text}")
