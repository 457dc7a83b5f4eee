"""The action-planner game as it was encoded before issue #8's speed-up, kept as a reference
model: crossings are written as comparisons of x with x′ (a jump of more than half the fine
grid) wherever they matter, and the step height is checked when the step is executed, against
the landing the environment picked.  Slow to solve on 26 × 26 grids, but plain; the compiler's
encoding (``stride.compiler.abstractions.action``: crossing flags, the height decided with
the action) must give controllers this game certifies (``tests/test_action_game.py``).

Everything comes from the same :class:`ActionSpec` (library numbers, transition table,
terrain profiles) as the compiler's game."""

from __future__ import annotations

from stride.compiler import ir
from stride.compiler.abstractions.action.geometry import (
    CARDINAL,
    HEADINGS,
    OPPOSITE,
    SIDES,
    STEP_DEG,
    FineGrid,
)
from stride.compiler.abstractions.action.lower import REQUESTS, STANCE, ActionSpec
from stride.compiler.abstractions.action.motion import LATERAL, OUTCOMES, T_ND
from stride.compiler.abstractions.action.terrain import FLAT
from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.machine import Machine
from stride.dsl.diagnostics import Span
from stride.dsl.world import runs


def _v(name: str, primed: bool = False) -> ir.Var:
    return ir.Var(name, primed)


def _c(value: ir.Value) -> ir.Const:
    return ir.Const(value)


def _torus(cur: ir.Expr, nxt: ir.Expr, d: int, size: int) -> ir.Expr:
    """nxt = (cur + d) mod size, without negative constants."""
    if d == 0:
        return ir.Compare("=", nxt, cur)
    if d > 0:
        return ir.Or((
            ir.And((ir.Compare("<=", cur, _c(size - 1 - d)),
                    ir.Compare("=", nxt, ir.Add(cur, _c(d))))),
            ir.And((ir.Compare(">=", cur, _c(size - d)),
                    ir.Compare("=", ir.Add(nxt, _c(size - d)), cur)))))
    k = -d
    return ir.Or((
        ir.And((ir.Compare(">=", cur, _c(k)), ir.Compare("=", ir.Add(nxt, _c(k)), cur))),
        ir.And((ir.Compare("<", cur, _c(k)), ir.Compare("=", nxt, ir.Add(cur, _c(size - k)))))))


def crossed(side: str, fine: FineGrid) -> ir.Expr:
    """The move (x, y) → (x′, y′) wrapped through ``side`` (a jump over half the grid)."""
    x, y, x2, y2 = _v("x"), _v("y"), _v("x", True), _v("y", True)
    hx, hy = _c(fine.cols // 2), _c(fine.rows // 2)
    if side == "east":
        return ir.Compare("<", ir.Add(x2, hx), x)
    if side == "west":
        return ir.Compare("<", ir.Add(x, hx), x2)
    if side == "north":
        return ir.Compare("<", ir.Add(y, hy), y2)
    return ir.Compare("<", ir.Add(y2, hy), y)


def band(side: str, fine: FineGrid, primed: bool) -> ir.Expr:
    x, y = _v("x", primed), _v("y", primed)
    if side == "west":
        return ir.Compare("<", x, _c(fine.band_x))
    if side == "east":
        return ir.Compare(">", x, _c(fine.cols - 1 - fine.band_x))
    if side == "north":
        return ir.Compare("<", y, _c(fine.band_y))
    return ir.Compare(">", y, _c(fine.rows - 1 - fine.band_y))


def _cols_in(var: ir.Expr, cols: list[int]) -> ir.Expr:
    return ir.disj([ir.Compare("=", var, _c(a)) if a == b else
                    ir.And((ir.Compare(">=", var, _c(a)), ir.Compare("<=", var, _c(b))))
                    for a, b in runs(cols)])


def lower_action(spec: ActionSpec, ctx: LoweringContext, name: str, span: Span | None,
                 source: str | None) -> ir.Game:
    fine = spec.fine
    staired = len(spec.terrain.profiles) > 1
    step_names = ("stand", *(n for n, _ in spec.steps))
    turn_names = tuple(n for n, _, _ in spec.turns)
    height_names = tuple(n for n, _ in spec.heights)
    env: ir.Owner = "env"
    sys: ir.Owner = "sys"
    # declaration order is the BDD order: the discrete state above the waypoint, so every
    # set is, per (request, heading, action), a region of the fine grid (measured: with the
    # waypoint on top the fixpoint's sets grew past 200k nodes)
    profiles = tuple(p.name for p in spec.terrain.profiles)
    ctx.var("req", ir.EnumDomain(REQUESTS), env, span)
    ctx.var("prev", ir.EnumDomain(SIDES), env, span)
    if staired:
        ctx.var("terrain", ir.EnumDomain(profiles), env, span)
    ctx.var("heading", ir.IntDomain(0, HEADINGS - 1), env, span)
    ctx.var("stance", ir.EnumDomain(STANCE), env, span)
    ctx.var("step", ir.EnumDomain(step_names), sys, span)
    ctx.var("turn", ir.EnumDomain(turn_names), sys, span)
    ctx.var("dz", ir.EnumDomain(height_names), sys, span)
    ctx.var("t_nd", ir.EnumDomain(T_ND), env, span)
    ctx.var("lateral", ir.EnumDomain(LATERAL), env, span)
    ctx.var("x", ir.IntDomain(0, fine.cols - 1), env, span)
    ctx.var("y", ir.IntDomain(0, fine.rows - 1), env, span)

    x0, y0, h0 = spec.start
    for f, label in ((ir.Compare("=", _v("x"), _c(x0)), "x"),
                     (ir.Compare("=", _v("y"), _c(y0)), "y"),
                     (ir.Compare("=", _v("heading"), _c(h0)), "heading"),
                     (ir.eq("stance", "left"), "stance"), (ir.eq("t_nd", "nominal"), "t_nd"),
                     (ir.eq("lateral", "none"), "lateral"), (ir.eq("req", "stop"), "req"),
                     (ir.eq("prev", spec.start_side), "prev")):
        ctx.env_init(f, span, f"the waypoint starts with {label} as in the mission")
    if staired:
        ctx.env_init(ir.eq("terrain", spec.start_terrain), span, "the start cell's terrain")
    ctx.sys_init(ir.eq("step", "stand"), span, "the robot starts standing")
    ctx.sys_init(ir.eq("turn", spec.none_turn), span, "no turn at the start")
    ctx.sys_init(ir.eq("dz", spec.flat_height), span, "no step height at the start")

    stand = ir.eq("step", "stand")
    moving = ir.Not(stand)
    cardinal_next = _cardinal(True)
    any_cross = ir.disj([crossed(s, fine) for s in SIDES])

    # -- ρe: executing the action ---------------------------------------------------------
    ctx.env_safety(ir.Implies(stand, ir.conj([
        ir.Compare("=", _v("x", True), _v("x")), ir.Compare("=", _v("y", True), _v("y")),
        ir.Compare("=", _v("heading", True), _v("heading")),
        ir.Compare("=", _v("stance", True), _v("stance")),
        ir.eq("t_nd", "nominal", True), ir.eq("lateral", "none", True)])), span,
        "standing keeps the waypoint, heading and stance foot")
    for tname, dh, _ in spec.turns:
        ctx.env_safety(ir.Implies(ir.And((moving, ir.eq("turn", tname))),
                                  _torus(_v("heading"), _v("heading", True), dh, HEADINGS)),
                       span, f"heading changes by {tname} ({dh * STEP_DEG:+g}° per step)")
    ctx.env_safety(ir.Implies(moving, ir.Compare("!=", _v("stance", True), _v("stance"))), span,
                   "the stance foot alternates with every step")
    straight = ir.eq("turn", spec.none_turn)
    ctx.env_safety(ir.Implies(ir.Not(ir.eq("t_nd", "nominal", True)), ir.And((moving, straight))),
                   span, "sagittal perturbations (t_nd forward/backward) on straight steps only")
    if spec.corrections == "straight":
        ctx.env_safety(ir.Implies(ir.Not(ir.eq("lateral", "none", True)), ir.conj([
            moving, cardinal_next, ir.eq("t_nd", "nominal", True)])), span,
            "lateral waypoint corrections at cardinal headings only, with a nominal step length")
        cooldown = [ir.eq("t_nd", "nominal"), ir.eq("lateral", "none")]
        if staired:
            cooldown.append(ir.eq("terrain", FLAT))
        ctx.env_safety(ir.Implies(ir.And((ir.Not(ir.eq("lateral", "none", True)), straight)),
                                  ir.conj(cooldown)), span,
                       "a lateral correction on a straight step follows a nominal step")
    else:
        ctx.env_safety(ir.Implies(ir.Not(ir.eq("lateral", "none", True)), ir.conj([
            moving, ir.Not(straight), cardinal_next, ir.eq("t_nd", "nominal", True)])), span,
            "lateral waypoint corrections on the last step of a turn only (§3.6.2)")
    for h in range(HEADINGS):
        for sname, _ in spec.steps:
            outs = []
            for t, lat in OUTCOMES:
                dx, dy = spec.delta(h, sname)
                sx, sy = spec.shift(h, t, lat)
                outs.append(ir.conj([
                    ir.eq("t_nd", t, True), ir.eq("lateral", lat, True),
                    _torus(_v("x"), _v("x", True), dx + sx, fine.cols),
                    _torus(_v("y"), _v("y", True), dy + sy, fine.rows)]))
            ctx.env_safety(ir.Implies(ir.And((ir.eq("step", sname),
                                              ir.Compare("=", _v("heading", True), _c(h)))),
                                      ir.disj(outs)), span,
                           f"a {sname} step at heading {h} moves the waypoint by "
                           f"{spec.delta(h, sname)} fine cells, ±1 for t_nd and lateral")
    # -- ρe: the navigation planner's requests ---------------------------------------------
    for side in SIDES:
        here = ir.eq("req", side)
        ctx.env_safety(ir.Implies(ir.And((here, ir.Not(crossed(side, fine)))),
                                  ir.eq("req", side, True)), span,
                       f"the request {side} stands until the robot crossed {side}")
        ctx.env_safety(ir.Implies(here, ir.Not(ir.eq("req", OPPOSITE[side], True))), span,
                       "the navigation planner makes no U-turn")
        ctx.env_safety(ir.Implies(ir.And((ir.eq("req", "stop"), ir.eq("prev", side))),
                                  ir.Not(ir.eq("req", OPPOSITE[side], True))), span,
                       "no U-turn after a stop either")
        ctx.env_safety(ir.Implies(ir.And((here, crossed(side, fine))), ir.eq("prev", side, True)),
                       span, f"after crossing {side} the entry side is {OPPOSITE[side]}")
    ctx.env_safety(ir.Implies(ir.Not(any_cross), ir.Compare("=", _v("prev", True), _v("prev"))),
                   span, "the entry side changes only at a crossing")
    if staired:
        ctx.env_safety(ir.Implies(ir.Not(any_cross),
                                  ir.Compare("=", _v("terrain", True), _v("terrain"))), span,
                       "the terrain changes only at a crossing")
        ctx.env_safety(ir.Implies(ir.Or((crossed("north", fine), crossed("south", fine))),
                                  ir.eq("terrain", FLAT, True)), span,
                       "stairs run east–west: north and south neighbours are flat")

    # -- ρs ---------------------------------------------------------------------------------
    for side in SIDES:
        ok = ir.Or((ir.eq("req", side, True), ir.eq("prev", OPPOSITE[side], True)))
        ctx.sys_safety(ir.Implies(band(side, fine, True), ok), span,
                       f"the waypoint keeps b_safety = {fine.b_safety:g} m from the {side} "
                       "neighbour unless it is the entry or the exit (§3.3)")
    for a, b in (("north", "east"), ("east", "south"), ("south", "west"), ("west", "north")):
        ctx.sys_safety(ir.Not(ir.And((band(a, fine, True), band(b, fine, True)))), span,
                       f"the waypoint keeps b_safety from the {a}-{b} diagonal neighbour")
        del a, b
    for side in SIDES:
        ctx.sys_safety(ir.Implies(crossed(side, fine), ir.And((ir.eq("req", side),
                                                               cardinal_next))),
                       span, f"the robot crosses {side} only when asked to, at a cardinal "
                             "heading")
    ctx.sys_safety(ir.Implies(ir.eq("req", "stop", True), ir.eq("step", "stand", True)), span,
                   "the robot stands while the navigation planner says stop")
    ctx.sys_safety(ir.Implies(ir.eq("step", "stand", True), ir.And((
        ir.eq("turn", spec.none_turn, True), ir.eq("dz", spec.flat_height, True)))), span,
        "standing is no turn and no step height")
    # turning sequences (§3.3, eqs. 3.1-3.2)
    for tname, dh, _ in spec.turns:
        if dh == 0:
            continue
        ctx.sys_safety(ir.Implies(ir.And((ir.Not(cardinal_next), ir.eq("turn", tname))),
                                  ir.And((ir.eq("turn", tname, True),
                                          ir.Not(ir.eq("step", "stand", True))))), span,
                       f"a turn {tname}, once begun, goes on until the heading is cardinal")
        inward_stance = "left" if dh < 0 else "right"
        outward_stance = "right" if dh < 0 else "left"
        first = ir.And((cardinal_next, ir.eq("turn", tname, True)))
        ctx.sys_safety(ir.Implies(ir.And((first, ir.eq("stance", outward_stance, True))),
                                  ir.eq("step", spec.outward, True)), span,
                       f"eq. 3.1: a turn {tname} away from the stance foot starts with "
                       f"{spec.outward}")
        ctx.sys_safety(ir.Implies(ir.And((first, ir.eq("stance", inward_stance, True))),
                                  ir.eq("step", spec.inward, True)), span,
                       f"eq. 3.2: a turn {tname} toward the stance foot starts with "
                       f"{spec.inward}")
    ctx.sys_safety(ir.Implies(ir.Not(cardinal_next), ir.Not(ir.eq("turn", spec.none_turn))), span,
                   "a heading between the cardinal ones is only reached by turning")
    # the library's transition table (§3.3)
    for (s, t), nxt in sorted(spec.allowed.items()):
        opts: list[ir.Expr] = [ir.And((ir.eq("step", s2, True), ir.eq("turn", t2, True)))
                               for s2, t2 in sorted(nxt)]
        opts.append(ir.eq("step", "stand", True))
        ctx.sys_safety(ir.Implies(ir.And((ir.eq("step", s), ir.eq("turn", t))), ir.disj(opts)),
                       span, f"after ({s}, {t}) only actions the keyframe library's transition "
                             "table permits (Theorems 2.1.1-2.1.2)")
    ctx.sys_safety(ir.Implies(stand, ir.Or((ir.eq("step", "stand", True),
                                            ir.eq("turn", spec.none_turn, True)))), span,
                   "from standing the robot starts with a straight step")
    _step_heights(ctx, spec, span, moving, any_cross, staired)

    # -- goal ---------------------------------------------------------------------------------
    ctx.sys_liveness(ir.disj([ir.eq("req", "stop")] + [
        ir.And((ir.eq("req", s), crossed(s, fine))) for s in SIDES]), span,
        "the robot leaves the cell into the neighbour the navigation planner commanded")
    ctx.bag.raise_if_errors()
    return ctx.game(name, source)


def _cardinal(primed: bool) -> ir.Expr:
    return ir.disj([ir.Compare("=", _v("heading", primed), _c(h)) for h in CARDINAL.values()])


def _step_heights(ctx: LoweringContext, spec: ActionSpec, span: Span | None, moving: ir.Expr,
                  any_cross: ir.Expr, staired: bool) -> None:
    """dz = terrain(x′) − terrain(x) for the step just executed, whatever its outcome."""
    fine = spec.fine
    x, x2 = _v("x"), _v("x", True)
    if not staired:
        ctx.sys_safety(ir.Implies(moving, ir.eq("dz", spec.flat_height)), span,
                       "on flat ground every step height is zero")
        return
    profiles = spec.terrain.profiles
    for hname, mm in spec.heights:
        cases: list[ir.Expr] = []
        for p in profiles:
            lv = p.levels()
            inside = [ir.And((_cols_in(x, lv[a]), _cols_in(x2, lv[b])))
                      for a in lv for b in lv if b - a == mm]
            cases.append(ir.Implies(ir.And((ir.eq("terrain", p.name), ir.Not(any_cross))),
                                    ir.disj(inside)))
            for q in profiles:
                lq = q.levels()
                east = [ir.And((_cols_in(x, lv[a]), _cols_in(x2, lq[b])))
                        for a in lv for b in lq if b + p.east - a == mm]
                west = [ir.And((_cols_in(x, lv[a]), _cols_in(x2, lq[b])))
                        for a in lv for b in lq if b - q.east - a == mm]
                both = ir.And((ir.eq("terrain", p.name), ir.eq("terrain", q.name, True)))
                cases.append(ir.Implies(ir.And((both, crossed("east", fine))), ir.disj(east)))
                cases.append(ir.Implies(ir.And((both, crossed("west", fine))), ir.disj(west)))
        ns = ir.Or((crossed("north", fine), crossed("south", fine)))
        if mm != 0:
            cases.append(ir.Not(ns))
        ctx.sys_safety(ir.Implies(ir.And((moving, ir.eq("dz", hname))), ir.conj(cases)), span,
                       f"step height {hname} ({mm} mm) only where the fine terrain rises by it")


def projected(machine: Machine, game: ir.Game) -> Machine:
    """``machine`` over ``game``'s variables: the crossing flags dropped (a step's flags follow
    from its two waypoints, so no two edges of a node become alike)."""
    names = [v.name for v in machine.variables]
    pos = [names.index(v.name) for v in game.variables]
    inputs = tuple(v.name for v in game.env_vars)
    ipos = [machine.inputs.index(n) for n in inputs]
    edges = tuple(tuple((tuple(label[i] for i in ipos), succ) for label, succ in row)
                  for row in machine.edges)
    for row in edges:
        assert len({label for label, _ in row}) == len(row)
    return Machine(game.variables, inputs, tuple(v.name for v in game.sys_vars),
                   tuple(tuple(vals[i] for i in pos) for vals in machine.values), machine.goal,
                   edges, machine.initial, tuple(n for n in machine.transient if n in inputs))
