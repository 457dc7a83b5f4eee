"""The action-planner game of thesis §3.2–3.3: one coarse cell as a fine grid → Game IR.

Players (the thesis' naming: e_HL is the *environment*, the robot's state):

    e_HL  x ∈ 0..C−1, y ∈ 0..R−1    fine waypoint l_r,f (torus)                      env
          heading ∈ 0..15             h_r,f, 22.5° steps clockwise from north         env
          stance ∈ {left, right}      i_st                                             env
          t_nd ∈ {nominal, forward, backward}, lateral ∈ {none, left, right}
                                      nondeterministic transition flags (§3.2, Fig 3.7) env
          wrap_x ∈ {none, east, west}, wrap_y ∈ {none, north, south}
                                      the edge the last step wrapped through: the crossing
                                      into a neighbouring coarse cell (:mod:`.motion`)  env
          req ∈ {stop, north, east, south, west}   the navigation action: the exit     env
          prev ∈ {north, east, south, west}        the previous exit (entry = its opposite)
          terrain                     fine-terrain profile of this cell, revealed at the
                                      crossing (only when the world has stairs)        env
    a_HL  step ∈ {stand, d…}, turn ∈ {Δθ…}, dz ∈ {Δz_foot…}  from the keyframe library sys

Step order (Mealy): the action a_HL chosen in the previous step is executed while the
environment picks the outcome, then the system picks the next action knowing it:

    ρe  heading′ = heading + Δh(turn) (mod 16); stance alternates; (x′, y′) = (x, y) +
        Δ(heading′, step) + shift(t_nd′, lateral′) on the torus — the per-heading table of
        :mod:`.geometry`, written per axis and delta value (:mod:`.motion`), which also sets
        the wrap flags; t_nd ≠ nominal only on straight steps (sagittal perturbation, eq.
        3.3), lateral ≠ none only on the step that completes a turn (§3.6.2: "waypoint
        correction only occurs in the last step of a turning sequence") — with the keyframes
        block's ``corrections straight`` also on a straight step at a cardinal heading whose
        previous step was nominal (a one-step cooldown: without it the environment could shift
        every step; on flat ground when the world has stairs) — never both; standing
        changes nothing.  req changes only once the robot crossed into the requested cell (or
        while it is stopped) and never reverses (the navigation game's ``no uturns``).
    ρs  keep-out: (x′, y′) outside the b_safety band of every side but the entry and the exit,
        and outside every corner; the only crossing is into the requested neighbour, at a
        cardinal heading; a turn, once begun, goes on in the same direction until the heading
        is cardinal; the first step of a turn is the inward or outward step length (eqs.
        3.1–3.2); consecutive actions are permitted by the verified library's transition table
        (§3.3); the step height chosen with an action equals the terrain height difference of
        every landing of that step, whatever the outcome (:mod:`.heights`: no foot lands on a
        tread edge); req = stop ⇒ stand.
    G   □◇ (req = stop ∨ the robot crossed into the requested neighbour).

Crossings are read from the wrap flags, never by comparing x with x′, and the step height is
decided with the action rather than checked on its execution, so that only ρe relates the
current waypoint to the next (measured on the 26 × 26 chapter 3 game: solving 117 s → 7 s
flat, 891 s → 54 s with the stairs; see benchmarks/reports/action_planner.md).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from stride.compiler import ir
from stride.compiler.abstractions.action.geometry import (
    CARDINAL,
    HEADINGS,
    OPPOSITE,
    SIDES,
    STEP_DEG,
    FineGrid,
    unit,
)
from stride.compiler.abstractions.action.heights import (
    height_table,
    inside_rows,
    landing_offsets,
)
from stride.compiler.abstractions.action.motion import (
    AXES,
    LATERAL,
    T_ND,
    WRAP_X,
    WRAP_Y,
    delta_table,
    entries_formula,
    torus_move,
)
from stride.compiler.abstractions.action.terrain import FLAT, Terrain
from stride.compiler.abstractions.common import LoweringContext
from stride.dsl.diagnostics import Span

REQUESTS = ("stop", *SIDES)
STANCE = ("left", "right")
ORDERING = "declaration"
"""The BDD variable order to compile the action game with: its declaration order (chosen by
measurement; the ``auto`` heuristics' sifting and order race cost seconds and found slower
orders here)."""


@dataclass(frozen=True)
class ActionSpec:
    """Everything the lowering and the runtime share: names, the library's numbers, tables."""

    fine: FineGrid
    steps: tuple[tuple[str, float], ...]
    """Step lengths (name, metres), shortest first."""
    turns: tuple[tuple[str, int, float], ...]
    """Heading changes (name, Δh in headings (+1 = 22.5° clockwise = right), Δθ rad)."""
    heights: tuple[tuple[str, int], ...]
    """Step heights (name, millimetres)."""
    allowed: dict[tuple[str, str], frozenset[tuple[str, str]]]
    """(step, turn) → the (step′, turn′) the library's transition table permits next."""
    inward: str
    outward: str
    """Step lengths of the first step of a turn toward / away from the stance side."""
    terrain: Terrain
    start: tuple[int, int, int]
    """Initial (x, y, heading)."""
    start_side: str
    start_terrain: str
    turn_start: str = "both"
    """``away``: a turn at a cardinal heading never starts toward the stance foot (the
    keyframes block's ``turn_start away``); ``both``: eqs. 3.1–3.2 as written."""
    corrections: str = "turns"
    """``turns``: a lateral waypoint correction only on the step that completes a turn;
    ``straight`` (the keyframes block's ``corrections straight``): also on a straight step at a
    cardinal heading right after a nominal step (on flat ground when the world has stairs)."""
    turn_parity: bool = False
    """The keyframes block's ``first_turn odd`` (opt-in): the first turn after a stand starts
    after an odd number of straight steps (a sys counter ``since_stand``; :func:`_turn_parity`:
    on the chapter 3 world the turns that started two steps after a stand were the ones the
    keyframe decision maker could not keep within b_safety)."""
    gait: str = "middle"
    """Which step length the extracted controller prefers among its winning moves: ``middle``
    (the library's middle one, then by distance from it: :func:`gait_order`) or
    ``shortest``; the game is the same either way."""

    @property
    def none_turn(self) -> str:
        return next(n for n, dh, _ in self.turns if dh == 0)

    @property
    def flat_height(self) -> str:
        return next(n for n, mm in self.heights if mm == 0)

    def delta(self, h: int, step: str) -> tuple[int, int]:
        return self.fine.delta(h, dict(self.steps)[step])

    def move(self, h: int, step: str, t_nd: str, lateral: str) -> tuple[int, int]:
        """The waypoint's move of a step at (final) heading ``h`` with the given outcome."""
        dx, dy = self.delta(h, step)
        sx, sy = self.shift(h, t_nd, lateral)
        return dx + sx, dy + sy

    def shift(self, h: int, t_nd: str, lateral: str) -> tuple[int, int]:
        if t_nd != "nominal":
            ux, uy = unit(h)
            return (ux, uy) if t_nd == "forward" else (-ux, -uy)
        if lateral != "none":
            ux, uy = unit(h + (4 if lateral == "right" else -4))
            return ux, uy
        return 0, 0

    def with_crossings(self, last: Mapping[str, object] | None,
                       inputs: Mapping[str, object]) -> dict[str, object]:
        """The controller's inputs with its crossing flags (``wrap_x``, ``wrap_y``: the sides
        the waypoint wrapped through since ``last``, the previous inputs; none at the start)
        added when the caller gave only the waypoint.  A wrap is a jump of more than half the
        grid, which no step makes otherwise (:func:`~.action_spec` checks)."""
        out = dict(inputs)
        if "wrap_x" in out and "wrap_y" in out:
            return out
        wx = wy = None
        if last is not None:
            x0, y0, x1, y1 = (int(str(v)) for v in (last["x"], last["y"], out["x"], out["y"]))
            wx, wy = self.fine.crossing(x0, 0, x1, 0), self.fine.crossing(0, y0, 0, y1)
        out.setdefault("wrap_x", wx or "none")
        out.setdefault("wrap_y", wy or "none")
        return out


def _v(name: str, primed: bool = False) -> ir.Var:
    return ir.Var(name, primed)


def _c(value: ir.Value) -> ir.Const:
    return ir.Const(value)


def _in(name: str, values: list[str] | tuple[str, ...], primed: bool = False) -> ir.Expr:
    return ir.disj([ir.eq(name, v, primed) for v in values])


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


def band(side: str, fine: FineGrid, primed: bool) -> ir.Expr:
    x, y = _v("x", primed), _v("y", primed)
    if side == "west":
        return ir.Compare("<", x, _c(fine.band_x))
    if side == "east":
        return ir.Compare(">", x, _c(fine.cols - 1 - fine.band_x))
    if side == "north":
        return ir.Compare("<", y, _c(fine.band_y))
    return ir.Compare(">", y, _c(fine.rows - 1 - fine.band_y))


def lower_action(spec: ActionSpec, ctx: LoweringContext, name: str, span: Span | None,
                 source: str | None) -> ir.Game:
    fine = spec.fine
    staired = len(spec.terrain.profiles) > 1
    # symbol order is code order, and strategy extraction answers with the least code: among
    # the moves the strategy allows, no turn before a turn, standing, then (gait middle, the
    # default) the library's middle step length and the others by their distance from it —
    # a walk that keeps one step length is periodic, where shortest-first mixed 0.21/0.38 m
    # runs the keyframe decision maker could not keep within b_safety (measured:
    # benchmarks/reports/action_planner.md) — or (gait shortest) the shortest first
    step_names = ("stand", *(gait_order(spec.steps) if spec.gait == "middle"
                             else tuple(n for n, _ in spec.steps)))
    turn_names = (spec.none_turn, *(n for n, dh, _ in spec.turns if dh != 0))
    height_names = tuple(n for n, _ in spec.heights)
    env: ir.Owner = "env"
    sys: ir.Owner = "sys"
    # declaration order is the BDD order (compiled with ORDERING, each bit above its next
    # copy): the crossing flags and the request on top, the discrete robot state and action
    # below, the waypoint at the bottom, so every set is, per (request, entry, heading,
    # action), a region of the fine grid (measured: with the waypoint on top the fixpoint's
    # sets grew past 200k nodes; this order solves the flat 26 × 26 game in 5–6 CPU s where
    # the sifted order takes 8.7 s, the stairs game in 14 s where it takes 28 s)
    profiles = tuple(p.name for p in spec.terrain.profiles)
    ctx.var("wrap_x", ir.EnumDomain(WRAP_X), env, span)
    ctx.var("wrap_y", ir.EnumDomain(WRAP_Y), env, span)
    ctx.var("req", ir.EnumDomain(REQUESTS), env, span)
    ctx.var("prev", ir.EnumDomain(SIDES), env, span)
    if staired:
        ctx.var("terrain", ir.EnumDomain(profiles), env, span)
    ctx.var("stance", ir.EnumDomain(STANCE), env, span)
    ctx.var("dz", ir.EnumDomain(height_names), sys, span)
    ctx.var("heading", ir.IntDomain(0, HEADINGS - 1), env, span)
    ctx.var("turn", ir.EnumDomain(turn_names), sys, span)
    ctx.var("step", ir.EnumDomain(step_names), sys, span)
    ctx.var("t_nd", ir.EnumDomain(T_ND), env, span)
    ctx.var("lateral", ir.EnumDomain(LATERAL), env, span)
    if spec.turn_parity:  # measured: solves faster here than beside step
        ctx.var("since_stand", ir.EnumDomain(SINCE_STAND), sys, span)
    ctx.var("x", ir.IntDomain(0, fine.cols - 1), env, span)
    ctx.var("y", ir.IntDomain(0, fine.rows - 1), env, span)

    x0, y0, h0 = spec.start
    for f, label in ((ir.Compare("=", _v("x"), _c(x0)), "x"),
                     (ir.Compare("=", _v("y"), _c(y0)), "y"),
                     (ir.Compare("=", _v("heading"), _c(h0)), "heading"),
                     (ir.eq("stance", "left"), "stance"), (ir.eq("t_nd", "nominal"), "t_nd"),
                     (ir.eq("lateral", "none"), "lateral"), (ir.eq("req", "stop"), "req"),
                     (ir.eq("prev", spec.start_side), "prev"),
                     (ir.eq("wrap_x", "none"), "wrap_x"), (ir.eq("wrap_y", "none"), "wrap_y")):
        ctx.env_init(f, span, f"the waypoint starts with {label} as in the mission")
    if staired:
        ctx.env_init(ir.eq("terrain", spec.start_terrain), span, "the start cell's terrain")
    ctx.sys_init(ir.eq("step", "stand"), span, "the robot starts standing")
    ctx.sys_init(ir.eq("turn", spec.none_turn), span, "no turn at the start")
    ctx.sys_init(ir.eq("dz", spec.flat_height), span, "no step height at the start")

    stand = ir.eq("step", "stand")
    moving = ir.Not(stand)
    cardinal_next = _cardinal(True)
    any_cross = ir.Or((ir.Not(ir.eq("wrap_x", "none", True)),
                       ir.Not(ir.eq("wrap_y", "none", True))))

    # -- ρe: executing the action ---------------------------------------------------------
    ctx.env_safety(ir.Implies(stand, ir.conj([
        ir.Compare("=", _v("x", True), _v("x")), ir.Compare("=", _v("y", True), _v("y")),
        ir.eq("wrap_x", "none", True), ir.eq("wrap_y", "none", True),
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
                                  ir.conj(cooldown)),
                       span, "corrections straight: a lateral correction on a straight step "
                             "follows a nominal step (the cooldown that keeps the game "
                             "realizable)" + (", on flat ground" if staired else ""))
    else:
        ctx.env_safety(ir.Implies(ir.Not(ir.eq("lateral", "none", True)), ir.conj([
            moving, ir.Not(straight), cardinal_next, ir.eq("t_nd", "nominal", True)])), span,
            "lateral waypoint corrections on the last step of a turn only (§3.6.2)")
    table = delta_table(tuple(n for n, _ in spec.steps), spec.move)
    for (coord, flag, pos, neg), size, per_delta in zip(AXES, (fine.cols, fine.rows), table,
                                                        strict=True):
        for d, entries in per_delta.items():
            ctx.env_safety(ir.Implies(entries_formula(entries),
                                      torus_move(coord, flag, d, size, pos, neg)), span,
                           f"the steps whose table entry (step, heading′, outcome) moves the "
                           f"waypoint by {d:+d} in {coord} (torus; {flag} records a wrap)")
    # -- ρe: the navigation planner's requests ---------------------------------------------
    for side in SIDES:
        here = ir.eq("req", side)
        ctx.env_safety(ir.Implies(ir.And((here, ir.Not(_crossed(side)))),
                                  ir.eq("req", side, True)), span,
                       f"the request {side} stands until the robot crossed {side}")
        ctx.env_safety(ir.Implies(here, ir.Not(ir.eq("req", OPPOSITE[side], True))), span,
                       "the navigation planner makes no U-turn")
        ctx.env_safety(ir.Implies(ir.And((ir.eq("req", "stop"), ir.eq("prev", side))),
                                  ir.Not(ir.eq("req", OPPOSITE[side], True))), span,
                       "no U-turn after a stop either")
        ctx.env_safety(ir.Implies(ir.And((here, _crossed(side))), ir.eq("prev", side, True)),
                       span, f"after crossing {side} the entry side is {OPPOSITE[side]}")
    ctx.env_safety(ir.Implies(ir.Not(any_cross), ir.Compare("=", _v("prev", True), _v("prev"))),
                   span, "the entry side changes only at a crossing")
    if staired:
        ctx.env_safety(ir.Implies(ir.Not(any_cross),
                                  ir.Compare("=", _v("terrain", True), _v("terrain"))), span,
                       "the terrain changes only at a crossing")
        ctx.env_safety(ir.Implies(ir.Not(ir.eq("wrap_y", "none", True)),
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
        ctx.sys_safety(ir.Implies(_crossed(side), ir.And((ir.eq("req", side), cardinal_next))),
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
        if spec.turn_start == "away":
            ctx.sys_safety(ir.Not(ir.And((first, ir.eq("stance", inward_stance, True)))), span,
                           f"turn_start away: a turn {tname} never starts toward the stance "
                           "foot")
        else:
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
    _step_heights(ctx, spec, span, staired)
    if spec.turn_parity:
        _turn_parity(ctx, spec, span)

    # -- goal ---------------------------------------------------------------------------------
    ctx.sys_liveness(ir.disj([ir.eq("req", "stop")] + [
        ir.And((ir.eq("req", s), _crossed(s))) for s in SIDES]), span,
        "the robot leaves the cell into the neighbour the navigation planner commanded")
    ctx.bag.raise_if_errors()
    return ctx.game(name, source)


SINCE_STAND = ("even", "odd", "free")
"""Straight steps since the last stand, by parity, until the first turn after it (then
``free``)."""


def _turn_parity(ctx: LoweringContext, spec: ActionSpec, span: Span | None) -> None:
    """The first turn after a stand starts after an odd number of straight steps."""
    ctx.sys_init(ir.eq("since_stand", "even"), span, "the robot starts standing")
    stand_n = ir.eq("step", "stand", True)
    straight_n = ir.And((ir.Not(stand_n), ir.eq("turn", spec.none_turn, True)))
    turning_n = ir.And((ir.Not(stand_n), ir.Not(ir.eq("turn", spec.none_turn, True))))
    ctx.sys_safety(ir.Implies(stand_n, ir.eq("since_stand", "even", True)), span,
                   "a stand restarts the count of straight steps")
    for cur, nxt in (("odd", "even"), ("even", "odd"), ("free", "free")):
        ctx.sys_safety(ir.Implies(ir.And((straight_n, ir.eq("since_stand", cur))),
                                  ir.eq("since_stand", nxt, True)), span,
                       f"a straight step after {cur} straight steps since the stand")
    ctx.sys_safety(ir.Implies(turning_n, ir.eq("since_stand", "free", True)), span,
                   "after the first turn the count no longer matters")
    ctx.sys_safety(ir.Not(ir.conj([turning_n, ir.eq("turn", spec.none_turn),
                                   ir.eq("since_stand", "even")])), span,
                   "first_turn odd: the first turn after a stand starts after an odd number "
                   "of straight steps")


def _crossed(side: str) -> ir.Expr:
    """The environment's move wrapped through ``side`` (its crossing flag)."""
    return ir.eq("wrap_x" if side in ("east", "west") else "wrap_y", side, True)


def _cardinal(primed: bool) -> ir.Expr:
    return ir.disj([ir.Compare("=", _v("heading", primed), _c(h)) for h in CARDINAL.values()])


def _step_heights(ctx: LoweringContext, spec: ActionSpec, span: Span | None,
                  staired: bool) -> None:
    """dz′ is the terrain height difference of the chosen step, whatever its outcome, and a
    step that may cross the north or south edge is flat (:mod:`.heights`)."""
    actions: dict[tuple[int, ...], list[tuple[str, str, int]]] = {}
    rows: dict[tuple[int, ...], list[tuple[str, str, int]]] = {}
    straight = spec.corrections == "straight"
    for sname, _ in spec.steps:
        for tname, dh, _ in spec.turns:
            for h in range(HEADINGS):
                offs = landing_offsets(spec.delta, spec.shift, sname, dh, h, straight=straight)
                actions.setdefault(offs, []).append((sname, tname, h))
                offs = landing_offsets(spec.delta, spec.shift, sname, dh, h, axis=1,
                                       straight=straight)
                rows.setdefault(offs, []).append((sname, tname, h))
    rules = height_table(spec.terrain.profiles, spec.heights, dict(sorted(actions.items())),
                         staired)
    if staired:
        rules += inside_rows(spec.fine.rows, spec.flat_height, dict(sorted(rows.items())))
    for formula, label in rules:
        ctx.sys_safety(formula, span, label)


def gait_order(steps: tuple[tuple[str, float], ...]) -> tuple[str, ...]:
    """The step lengths in the order strategy extraction prefers them (``gait middle``): the
    library's middle one (the one its turning sequences are checked with,
    ``stride.runtime.locomotion.turning``), then by distance from it, the shorter on ties."""
    by_length = sorted(steps, key=lambda s: (s[1], s[0]))
    mid = by_length[len(by_length) // 2][1]
    return tuple(n for n, _ in sorted(by_length, key=lambda s: (abs(s[1] - mid), s[1], s[0])))


def heading_steps(delta_theta: float) -> int | None:
    """Δh of a heading change (rad, left positive): −1 per 22.5° to the left; None when the
    angle is not a multiple of 22.5°."""
    k = delta_theta / math.radians(STEP_DEG)
    if abs(k - round(k)) > 1e-6:
        return None
    return -round(k)
