"""The belief game of thesis §3.4.1 (one obstacle), §3.5 (several, one joint belief) and the
"no belief" baseline of §3.6.4: mission → Game IR.

A mission turns partial observability on with the agent's ``sees N cells[, blocked by wall]``;
``regions …`` gives the belief regions R_b and ``belief joint|individual|none`` the tracking
(default ``joint``).  State, with a the agent and o each obstacle:

    a.x, a.y, a.heading, a.action, task memory      as the navigation game (navigation.py)  sys
    o.x, o.y                                        o's cell while it is seen               env
    o.seen                                          vis(a′, o′): o is in the visible range  env
    G.<region>  (one bit per region of R_b)         the belief b of group G ⊆ P(R_b)        env

A *belief group* G is a set of obstacles sharing one belief: ``joint`` has one group holding
every obstacle (bits ``belief.<region>``, §3.5: each obstacle is a visible cell or "not
visible", plus one joint belief set, empty exactly when all are visible); ``individual`` one
group per obstacle (bits ``o.belief.<region>``); ``none`` is ``individual`` with a single region
holding every free cell, which is exactly §3.6.4's baseline — a hidden obstacle may be in any
non-visible cell.  While o is hidden its coordinates are pinned to (0, 0) (they carry nothing).

**Step.**  r is the robot cell, r′ = r + δ(a.action) the cell the previous action moves it to
(a function of the current state, so the environment knows it, as the authors' s_c input),
vis the table of ``visibility.py``.  The environment picks o′, o.seen′ and b′ by the rule of
:func:`stride.runtime.belief.tracker.allowed_successors` — the runtime tracker is the twin, and
every cell set below is *computed by the tracker's functions*, so there is one definition:

    seen′ → o′ ∈ vis(r′)                                      only visible cells are seen
    seen ∧ seen′ → |o′ − o| ≤ 1                               visible → visible
    seen ∧ ¬seen′ → moves(o) ⊄ vis(r′)                         visible → belief (it can hide)
    ¬seen ∧ seen′ → ⋁_Q b_Q ∧ o′ ∈ reach(Q ∖ vis(r))          belief → visible
    ¬seen ∧ ¬seen′ → ⋁_Q b_Q ∧ reach(Q ∖ vis(r)) ⊄ vis(r′)    belief → belief
    b′_R ↔ (some o of G hidden′) ∧ ( ⋁_{Q ∈ A(r,r′,R)} b_Q
                                     ∨ ⋁_o seen ∧ ¬seen′ ∧ o ∈ V(r′, R) )

with A(r, r′, R) the regions Q whose hidden cells reach a cell of R hidden from r′ (the
belief → belief adjacency) and V(r′, R) the cells from which one move reaches a cell of R hidden
from r′.  A is written once per (r, action) pair, the cell sets as runs of columns per row
(``a ≤ x ≤ b``), so no formula enumerates pairs of obstacle states.

**Safety.**  The robot never collides with a seen obstacle (o.seen′ → o′ ≠ r′) and never
tailgates one (o.seen′ → o′ ≠ r).  A hidden obstacle cannot be in r′ (vis(r′, r′) holds) nor in
r (adjacent free cells see each other), so these two guarantee that the robot never enters a
cell the belief says may hold an obstacle; the belief matters because it bounds where a hidden
obstacle can *reappear* — next to the robot or not (§3.4.1, Figure 3.8).  Assumption (a) reads
stop → ¬(o.seen′ ∧ o′ = r); (c), "eventually leaves beyond K", reads

    □◇ ( o.seen ∧ |o − r| > K  ∨  ¬o.seen ∧ ⋁_Q b_Q ∧ (some cell of Q hidden from r is beyond K) )

— the obstacle is infinitely often *possibly* beyond K.  It is implied by the real assumption,
since the belief always holds the true obstacle (sound), and it is where beliefs pay off: in
the baseline every hidden cell is possible, so an obstacle lurking just out of sight behind a
wall counts as gone, while a belief that it lurks there does not (§3.6.4, Figure 3.8).  (The
authors' own specification assumes □◇ st = 91, "not visible", the weakest form.)
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
from stride.compiler import ir
from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.abstractions.navigation import (
    ACTIONS,
    DELTA,
    HEADINGS,
    _robot,
    _tasks,
    agent_formulas,
    manhattan_at_most,
    manhattan_beyond,
)
from stride.compiler.abstractions.regions import (
    Partition,
    RegionError,
    auto_regions,
    validate_partition,
)
from stride.compiler.abstractions.visibility import BoolGrid, visibility_table
from stride.dsl.check import Agent, Mission
from stride.dsl.diagnostics import Diagnostic, StrideError
from stride.dsl.world import Grid, runs
from stride.runtime.belief.tracker import (
    Belief,
    BeliefWorld,
    Visible,
    allowed_successors,
    possible_cells,
    reach,
)

MODES = ("joint", "individual", "none")
HIDDEN_CELL = (0, 0)
"""Where a hidden obstacle's coordinates are pinned."""

Pos = tuple[ir.Expr, ir.Expr]
Pair = tuple[int, str]
"""(robot cell, action) — the robot's next cell is cell + δ(action)."""


@dataclass(frozen=True)
class Group:
    """Obstacles sharing one belief, and the belief's bit per region."""

    obstacles: tuple[str, ...]
    bits: tuple[str, ...]


@dataclass(frozen=True)
class BeliefLayout:
    """What the lowering chose: the world (walls, vis, regions), the mode, the belief groups.
    The runtime maps tracker states to game valuations with it."""

    world: BeliefWorld
    mode: str
    region_names: tuple[str, ...]
    groups: tuple[Group, ...]
    robot: str
    obstacles: tuple[str, ...]

    def group_of(self, obstacle: str) -> Group:
        return next(g for g in self.groups if obstacle in g.obstacles)


def _walls(grid: Grid) -> BoolGrid:
    return np.array([[k == "wall" for k in row] for row in grid.kinds], dtype=bool)


def mode_of(m: Mission) -> str:
    return m.belief[0] if m.belief is not None else "joint"


def layout(m: Mission, partition: Sequence[Iterable[int]] | None = None,
           names: Sequence[str] | None = None) -> BeliefLayout:
    """The belief layout of a checked mission whose agent has ``sees``; ``partition`` (cell
    indices) overrides the mission's regions — the refinement loop passes its splits here.
    Raises :class:`StrideError` with a diagnostic at the offending construct."""
    grid, agent = m.grid, m.agents[0]
    assert grid is not None and agent.sees is not None
    radius, blocked, sees_span = agent.sees
    walls = _walls(grid)
    if blocked:
        vis = visibility_table(walls, radius, corner="strict" if agent.sees_corners
                               else "permissive")
    else:  # range only: the same table on a map without occluders, walls still unseen
        free = ~walls.ravel()
        vis = visibility_table(np.zeros_like(walls), radius) & free[:, None] & free[None, :]
    mode = mode_of(m)
    span = m.regions_span or sees_span
    try:
        if partition is not None:
            part: Partition = validate_partition(walls, partition)
            region_names = tuple(names) if names is not None else tuple(
                f"r{i}" for i in range(len(part)))
        elif mode == "none":
            if m.regions_span is not None:
                raise StrideError(Diagnostic.error(
                    "'belief none' tracks no regions, but the mission declares some",
                    m.regions_span, hint="remove 'regions', or write 'belief joint' or "
                                         "'belief individual' to use them"))
            part = validate_partition(walls, [np.flatnonzero(free_mask(walls)).tolist()])
            region_names = ("anywhere",)
        elif m.regions_auto is not None:
            part = auto_regions(walls, m.regions_auto, vis, radius)
            region_names = tuple(f"r{i}" for i in range(len(part)))
        elif m.regions:
            part = validate_partition(walls, [[grid.index(c) for c in sorted(r.cells)]
                                              for r in m.regions])
            region_names = tuple(r.name for r in m.regions)
        else:
            raise StrideError(Diagnostic.error(
                "partial observability ('sees') needs belief regions", sees_span,
                hint="add 'regions auto 6' (or an explicit 'regions { … }' partition), or "
                     "'belief none' for the no-belief baseline of §3.6.4"))
    except RegionError as err:
        hint = "belief regions partition the free cells"
        raise StrideError(Diagnostic.error(f"belief regions: {err}", span, hint=hint)) from None
    world = BeliefWorld(walls, vis, part, {c: i for i, r in enumerate(part) for c in r})
    obstacles = tuple(o.name for o in m.obstacles)
    groups: tuple[Group, ...]
    if mode == "joint":
        groups = (Group(obstacles, tuple(f"belief.{n}" for n in region_names)),)
    else:
        groups = tuple(Group((o,), tuple(f"{o}.belief.{n}" for n in region_names))
                       for o in obstacles)
    return BeliefLayout(world, mode, region_names, groups, agent.name, obstacles)


def free_mask(walls: BoolGrid) -> BoolGrid:
    return np.asarray(~walls.ravel())


# -- cell sets as formulas -------------------------------------------------------------------

def cell_set(p: Pos, cells: Iterable[int], cols: int, rows: int) -> ir.Expr:
    """``p ∈ cells`` as runs of columns per row: ⋁_row (y = row ∧ ⋁_run a ≤ x ≤ b)."""
    by_row: dict[int, list[int]] = {}
    for c in sorted(set(cells)):
        by_row.setdefault(c // cols, []).append(c % cols)
    parts = []
    for row, xs in sorted(by_row.items()):
        tests: list[ir.Expr] = []
        for a, b in runs(xs):
            if a == 0 and b == cols - 1:
                tests = []
                break
            if a == b:
                tests.append(ir.Compare("=", p[0], ir.Const(a)))
            else:
                lo = [ir.Compare(">=", p[0], ir.Const(a))] if a > 0 else []
                hi = [ir.Compare("<=", p[0], ir.Const(b))] if b < cols - 1 else []
                tests.append(ir.conj([*lo, *hi]))
        at_row = ir.Compare("=", p[1], ir.Const(row)) if rows > 1 else ir.TRUE
        parts.append(ir.conj([at_row, *([ir.disj(tests)] if tests else [])]))
    return ir.disj(parts)


def _at(p: Pos, cell: int, cols: int) -> ir.Expr:
    return ir.And((ir.Compare("=", p[0], ir.Const(cell % cols)),
                   ir.Compare("=", p[1], ir.Const(cell // cols))))


@dataclass(frozen=True)
class Tables:
    """The belief game's cell sets, all computed by the tracker's functions."""

    pairs: dict[Pair, int]
    """Every (robot cell, action) whose move stays on a free cell → the next robot cell."""
    adjacency: dict[Pair, tuple[frozenset[int], ...]]
    """A(r, r′, R): per pair, per region R, the regions Q whose hidden cells reach R hidden."""
    escapes: dict[int, frozenset[Pair]]
    """Per region Q: the pairs where a hidden obstacle in Q has a hidden successor cell."""
    appear: dict[int, dict[int, frozenset[int]]]
    """Per robot cell r, per region Q: reach(Q ∖ vis(r)), where it may reappear."""
    leave: dict[int, tuple[frozenset[int], ...]]
    """Per next robot cell r′, per region R: cells c with a move into R hidden from r′."""
    can_hide: dict[int, frozenset[int]]
    """Per next robot cell r′: cells c with a move to a cell hidden from r′."""


def tables(world: BeliefWorld) -> Tables:
    rows, cols = world.walls.shape
    free = sorted(world.free())
    nreg = len(world.regions)
    pairs: dict[Pair, int] = {}
    for r in free:
        for d in ACTIONS:
            dx, dy = DELTA.get(d, (0, 0))
            x, y = r % cols + dx, r // cols + dy
            if 0 <= x < cols and 0 <= y < rows and not world.walls[y, x]:
                pairs[(r, d)] = y * cols + x
    adjacency: dict[Pair, tuple[frozenset[int], ...]] = {}
    escapes: dict[int, set[Pair]] = {q: set() for q in range(nreg)}
    for pair, r2 in pairs.items():
        into: list[set[int]] = [set() for _ in range(nreg)]
        for q in range(nreg):
            for s in allowed_successors(world, Belief(frozenset([q])), pair[0], r2):
                if isinstance(s, Belief):
                    escapes[q].add(pair)
                    for target in s.regions:
                        into[target].add(q)
        adjacency[pair] = tuple(frozenset(s) for s in into)
    appear = {r: {q: reach(world, possible_cells(world, Belief(frozenset([q])), r))
                  for q in range(nreg)} for r in free}
    leave: dict[int, tuple[frozenset[int], ...]] = {}
    can_hide: dict[int, frozenset[int]] = {}
    for r2 in free:
        per_region: list[set[int]] = [set() for _ in range(nreg)]
        hide: set[int] = set()
        for c in free:
            for s in allowed_successors(world, Visible(c), r2, r2):
                if isinstance(s, Belief):
                    hide.add(c)
                    for target in s.regions:
                        per_region[target].add(c)
        leave[r2] = tuple(frozenset(s) for s in per_region)
        can_hide[r2] = frozenset(hide)
    return Tables(pairs, adjacency, {q: frozenset(s) for q, s in escapes.items()}, appear,
                  leave, can_hide)


def far_from(world: BeliefWorld, k: int) -> dict[int, frozenset[int]]:
    """Per region Q: the robot cells r from which a hidden obstacle believed in Q may be more
    than ``k`` cells away (some cell of Q hidden from r is beyond k, Manhattan)."""
    cols = world.cols
    out: dict[int, frozenset[int]] = {}
    for q in range(len(world.regions)):
        out[q] = frozenset(
            r for r in world.free()
            if any(abs(c % cols - r % cols) + abs(c // cols - r // cols) > k
                   for c in possible_cells(world, Belief(frozenset([q])), r)))
    return out


# -- the lowering ----------------------------------------------------------------------------

def lower_belief(m: Mission, ctx: LoweringContext,
                 partition: Sequence[Iterable[int]] | None = None,
                 names: Sequence[str] | None = None) -> ir.Game:
    """The belief game of the mission's agent (module docstring); ``partition`` overrides the
    mission's belief regions (cell indices), as the refinement loop does."""
    grid = m.grid
    assert grid is not None
    agent = m.agents[0]
    for ob in m.obstacles:
        if ob.moves != 1:
            ctx.bag.error(f"the belief game models obstacles moving 1 cell per turn, not "
                          f"{ob.moves}", ob.moves_span or ob.span,
                          hint="write 'moves 1' (§3.1 b), or drop 'sees' for the fully "
                               "observable game")
    ctx.bag.raise_if_errors()
    lay = layout(m, partition, names)
    world = lay.world
    cols, rows = grid.cols, grid.rows
    tab = tables(world)
    a = agent.name
    ctx.var(f"{a}.x", ir.IntDomain(0, cols - 1), "sys", agent.start_span)
    ctx.var(f"{a}.y", ir.IntDomain(0, rows - 1), "sys", agent.start_span)
    ctx.var(f"{a}.heading", ir.EnumDomain(HEADINGS), "sys", agent.start_span)
    ctx.var(f"{a}.action", ir.EnumDomain(ACTIONS), "sys", agent.span)
    for ob in m.obstacles:
        ctx.var(f"{ob.name}.x", ir.IntDomain(0, cols - 1), "env", ob.span)
        ctx.var(f"{ob.name}.y", ir.IntDomain(0, rows - 1), "env", ob.span)
        ctx.var(f"{ob.name}.seen", ir.BoolDomain(), "env", ob.span)
    span = m.regions_span or (agent.sees[2] if agent.sees else agent.span)
    for g in lay.groups:
        for bit in g.bits:
            ctx.var(bit, ir.BoolDomain(), "env", span)
    _robot(ctx, grid, agent)
    _Lowering(ctx, m, agent, lay, tab).lower()
    _tasks(ctx, agent)
    agent_formulas(ctx, m, agent, grid)
    ctx.bag.raise_if_errors()
    return ctx.game(m.name, m.file)


class _Lowering:
    def __init__(self, ctx: LoweringContext, m: Mission, agent: Agent, lay: BeliefLayout,
                 tab: Tables) -> None:
        self.ctx, self.m, self.agent, self.lay, self.tab = ctx, m, agent, lay, tab
        assert m.grid is not None
        self.grid = m.grid
        self.cols, self.rows = m.grid.cols, m.grid.rows
        a = agent.name
        self.robot: Pos = (ir.Var(f"{a}.x"), ir.Var(f"{a}.y"))
        self.robot_next: Pos = (ir.Var(f"{a}.x", True), ir.Var(f"{a}.y", True))
        self.action = ir.Var(f"{a}.action")
        self.span = agent.sees[2] if agent.sees else agent.span

    def cells(self, p: Pos, cells: Iterable[int]) -> ir.Expr:
        return cell_set(p, cells, self.cols, self.rows)

    def at(self, cell: int) -> ir.Expr:
        return _at(self.robot, cell, self.cols)

    def pair_set(self, pairs: Iterable[Pair]) -> ir.Expr:
        """(robot cell, action) ∈ pairs, as ⋁_action (a.action = d ∧ robot ∈ cells_d)."""
        by_action: dict[str, list[int]] = {}
        for r, d in pairs:
            by_action.setdefault(d, []).append(r)
        return ir.disj([ir.And((ir.Compare("=", self.action, ir.Const(d)),
                                self.cells(self.robot, by_action[d])))
                        for d in ACTIONS if d in by_action])

    def next_at(self, r2: int) -> ir.Expr:
        """The robot's next cell is r2: ⋁ over the pairs that move it there."""
        return self.pair_set([p for p, t in self.tab.pairs.items() if t == r2])

    def lower(self) -> None:
        for g in self.lay.groups:
            for o in g.obstacles:
                self.obstacle(o, g)
            self.group(g)

    def obstacle(self, o: str, g: Group) -> None:
        ctx, lay, tab, world = self.ctx, self.lay, self.tab, self.lay.world
        ob = next(x for x in self.m.obstacles if x.name == o)
        seen, seen2 = ir.Var(f"{o}.seen"), ir.Var(f"{o}.seen", True)
        cur: Pos = (ir.Var(f"{o}.x"), ir.Var(f"{o}.y"))
        nxt: Pos = (ir.Var(f"{o}.x", True), ir.Var(f"{o}.y", True))
        bits = [ir.Var(b) for b in g.bits]
        start_r = self.grid.index(self.agent.start)
        start_o = self.grid.index(ob.start)
        pinned = ir.And((ir.Compare("=", nxt[0], ir.Const(HIDDEN_CELL[0])),
                         ir.Compare("=", nxt[1], ir.Const(HIDDEN_CELL[1]))))
        if world.vis[start_r, start_o]:
            ctx.env_init(ir.conj([seen, _at(cur, start_o, self.cols)]), ob.span,
                         f"{o} starts at {ob.start}, seen by {lay.robot}")
        else:
            ctx.env_init(ir.conj([ir.Not(seen), ir.Compare("=", cur[0], ir.Const(0)),
                                  ir.Compare("=", cur[1], ir.Const(0))]), ob.span,
                         f"{o} starts at {ob.start}, hidden from {lay.robot}")
        ctx.env_safety(ir.Implies(ir.Not(seen2), pinned), ob.span,
                       f"a hidden {o}'s coordinates are pinned to {HIDDEN_CELL}")
        for r2 in sorted(set(tab.pairs.values())):
            ctx.env_safety(ir.Implies(self.next_at(r2), ir.Implies(
                seen2, self.cells(nxt, world.visible(r2)))), self.span,
                f"{o} is seen only in a cell visible from l{r2} when {lay.robot} moves there "
                "(vis, §3.4.1)")
            ctx.env_safety(ir.Implies(self.next_at(r2), ir.Implies(
                ir.And((seen, ir.Not(seen2))), self.cells(cur, tab.can_hide[r2]))), self.span,
                f"{o} leaves the view of l{r2} only by a move to a hidden cell "
                "(visible → belief, §3.4.1)")
        ctx.env_safety(ir.Implies(ir.And((seen, seen2)), manhattan_at_most(nxt, cur, 1)),
                       ob.moves_span or ob.span,
                       f"{o} moves at most 1 cell per turn while seen (visible → visible, "
                       "§3.1 b)")
        for r in sorted(tab.appear):
            options = [ir.And((bits[q], self.cells(nxt, cells)))
                       for q, cells in sorted(tab.appear[r].items()) if cells]
            ctx.env_safety(ir.Implies(self.at(r), ir.Implies(
                ir.And((ir.Not(seen), seen2)), ir.disj(options))), self.span,
                f"{o} reappears next to a hidden cell of its belief when {lay.robot} is at "
                f"l{r} (belief → visible, §3.4.1)")
        ctx.env_safety(ir.Implies(ir.And((ir.Not(seen), ir.Not(seen2))), ir.disj(
            [ir.And((bits[q], self.pair_set(pairs)))
             for q, pairs in sorted(tab.escapes.items()) if pairs])), self.span,
            f"{o} stays hidden only with a hidden cell to move to (belief → belief, §3.4.1)")
        robot, robot_next = self.robot, self.robot_next
        if ob.avoids_stopped is not None:
            ctx.env_safety(ir.Implies(ir.Compare("=", self.action, ir.Const("stop")), ir.Not(
                ir.And((seen2, ir.Compare("=", nxt[0], robot[0]),
                        ir.Compare("=", nxt[1], robot[1]))))),
                ob.avoids_stopped, f"{o} never collides with {lay.robot} standing still (§3.1 a)")
        if ob.leaves is not None:
            k, lspan = ob.leaves
            far = [ir.And((bits[q], self.cells(robot, cells)))
                   for q, cells in sorted(far_from(world, k).items()) if cells]
            ctx.env_liveness(ir.Or((ir.And((seen, manhattan_beyond(cur, robot, k))),
                                    ir.And((ir.Not(seen), ir.disj(far))))), lspan,
                             f"{o} is infinitely often possibly more than {k} cell"
                             f"{'s' if k != 1 else ''} away from {lay.robot}: seen there, or "
                             "hidden with such a cell in its belief (§3.1 c)")
        ctx.sys_safety(ir.Not(ir.And((seen2, ir.Compare("=", robot_next[0], nxt[0]),
                                      ir.Compare("=", robot_next[1], nxt[1])))),
                       ob.span, f"{lay.robot} never collides with a seen {o}")
        ctx.sys_safety(ir.Not(ir.And((seen2, ir.Compare("=", nxt[0], robot[0]),
                                      ir.Compare("=", nxt[1], robot[1])))),
                       ob.span, f"a seen {o} never enters the cell {lay.robot} is leaving")

    def group(self, g: Group) -> None:
        ctx, tab, world = self.ctx, self.tab, self.lay.world
        bits = [ir.Var(b) for b in g.bits]
        bits2 = [ir.Var(b, True) for b in g.bits]
        name = "the joint belief" if len(g.obstacles) > 1 or self.lay.mode == "joint" \
            else f"{g.obstacles[0]}'s belief"
        start_r = self.grid.index(self.agent.start)
        start_regions = {world.region_of[self.grid.index(ob.start)] for ob in self.m.obstacles
                         if ob.name in g.obstacles
                         and not world.vis[start_r, self.grid.index(ob.start)]}
        ctx.env_init(ir.conj([b if i in start_regions else ir.Not(b)
                              for i, b in enumerate(bits)]), self.span,
                     f"{name} starts as the regions of the hidden obstacles' start cells "
                     "(s_belief^init, §3.5)")
        seen2 = {o: ir.Var(f"{o}.seen", True) for o in g.obstacles}
        seen = {o: ir.Var(f"{o}.seen") for o in g.obstacles}
        hidden2 = ir.disj([ir.Not(s) for s in seen2.values()])
        ctx.env_safety(ir.Implies(ir.Not(hidden2), ir.conj([ir.Not(b) for b in bits2])),
                       self.span, f"{name} is empty while every obstacle is seen (§3.5)")
        for pair, r2 in sorted(tab.pairs.items()):
            upd = []
            for rg, b2 in enumerate(bits2):
                sources: list[ir.Expr] = [bits[q] for q in sorted(tab.adjacency[pair][rg])]
                for o in g.obstacles:
                    cells = tab.leave[r2][rg]
                    if cells:
                        sources.append(ir.conj([seen[o], ir.Not(seen2[o]), self.cells(
                            (ir.Var(f"{o}.x"), ir.Var(f"{o}.y")), cells)]))
                upd.append(ir.Iff(b2, ir.And((hidden2, ir.disj(sources)))
                                  if sources else ir.FALSE))
            ctx.env_safety(ir.Implies(ir.And((self.at(pair[0]), ir.Compare(
                "=", self.action, ir.Const(pair[1])))), ir.conj(upd)), self.span,
                f"{name} after {self.lay.robot} moves l{pair[0]} → l{r2}: the regions of the "
                "hidden cells one move from where a hidden obstacle may be (§3.4.1)")
