"""The action-planner game (compiler/abstractions/action) against an explicit enumeration of
its moves written from the thesis' description (§3.2–3.3), on a small fine grid; and the
mission-side diagnostics."""

from __future__ import annotations

import math
import random

import pytest
from reference import action_game_direct
from stride.compiler import ir, pipeline
from stride.compiler.abstractions.action import ORDERING, action_spec, lower_action_mission
from stride.compiler.abstractions.common import LoweringContext
from stride.compiler.certify import CertificationError, certify
from stride.compiler.emit import Provenance
from stride.compiler.emit.build import compile_game
from stride.compiler.machine import Machine
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError

MISSION = """mission small
world w {{
  cell {cell} m
  fine {n} x {n}
  map \"\"\"
    ...
    ...
  \"\"\"
}}
keyframes kf {{
  step_length s1 0.21 m, s2 0.24 m, m1 0.28 m, m2 0.31 m
  heading left 22.5 deg, none 0 deg, right -22.5 deg
  step_height flat 0 m
  lateral dy1 0.05 m, dy2 0.14 m
  b_safety 0.2 m
}}
agent cassie : biped {{
  start (0, 0) heading east
  {uturns}
  keyframes kf
  task visit (2, 0) then (0, 1) forever
}}
"""


def mission(n: int = 12, uturns: str = "no uturns", corrections: str = ""):
    text = MISSION.format(n=n, cell=n / 10, uturns=uturns)
    if corrections:
        text = text.replace("  b_safety 0.2 m\n",
                            f"  b_safety 0.2 m\n  corrections {corrections}\n")
    return parse_mission(text, "small.stride")


# -- an evaluator of IR expressions on one concrete transition (no BDDs, no encoder) ---------
def ev(e: ir.Expr, cur: dict, nxt: dict):
    match e:
        case ir.Const(value):
            return value
        case ir.Var(name, primed):
            return (nxt if primed else cur)[name]
        case ir.Not(a):
            return not ev(a, cur, nxt)
        case ir.And(items):
            return all(ev(a, cur, nxt) for a in items)
        case ir.Or(items):
            return any(ev(a, cur, nxt) for a in items)
        case ir.Implies(a, b):
            return (not ev(a, cur, nxt)) or ev(b, cur, nxt)
        case ir.Iff(a, b):
            return ev(a, cur, nxt) == ev(b, cur, nxt)
        case ir.Add(a, b):
            return ev(a, cur, nxt) + ev(b, cur, nxt)
        case ir.Sub(a, b):
            return ev(a, cur, nxt) - ev(b, cur, nxt)
        case ir.Compare(op, a, b):
            x, y = ev(a, cur, nxt), ev(b, cur, nxt)
            return {"=": x == y, "!=": x != y, "<": x < y, "<=": x <= y, ">": x > y,
                    ">=": x >= y}[op]
    raise AssertionError(f"unexpected expression {e!r}")


def rho(conjuncts, cur, nxt) -> bool:
    return all(ev(c.formula, cur, nxt) for c in conjuncts)


# -- the explicit model, from the thesis' description --------------------------------------
def explicit_moves(cur: dict, n: int, f: float, steps: dict[str, float],
                   straight: bool = False) -> set[tuple]:
    """(x′, y′, heading′, stance′, t_nd′, lateral′, wrap_x′, wrap_y′) the robot's state may take
    after executing the current action: heading changes by the turn (22.5° steps, clockwise =
    right), the waypoint moves by round(d/f·(sin θ, −cos θ)) on the torus, ±1 cell along the
    heading on a straight step (t_nd), ±1 cell across it on the step that completes a turn
    (lateral) — and, with ``straight`` (``corrections straight``), on a straight step at a
    cardinal heading after a nominal step (the cooldown of lateral corrections); the wrap flags
    name the edge the unwrapped move left the n × n grid by."""
    if cur["step"] == "stand":
        return {(cur["x"], cur["y"], cur["heading"], cur["stance"], "nominal", "none", "none",
                 "none")}
    dh = {"left": -1, "none": 0, "right": 1}[cur["turn"]]
    h = (cur["heading"] + dh) % 16
    th = math.radians(22.5 * h)

    def rnd(v: float) -> int:
        return int(math.copysign(math.floor(abs(v) + 0.5), v))

    d = steps[cur["step"]] / f
    dx, dy = rnd(d * math.sin(th)), rnd(-d * math.cos(th))
    fwd = (rnd(math.sin(th)), rnd(-math.cos(th)))
    right = (rnd(math.sin(th + math.pi / 2)), rnd(-math.cos(th + math.pi / 2)))
    outs = [("nominal", "none", 0, 0)]
    if dh == 0:
        outs += [("forward", "none", *fwd), ("backward", "none", -fwd[0], -fwd[1])]
    # a lateral correction at a cardinal heading: on the step that completes a turn, and on a
    # straight step right after a nominal one (the cooldown, §3.6)
    cooled = (cur["t_nd"], cur["lateral"]) == ("nominal", "none")
    if h % 4 == 0 and (dh != 0 or (straight and cooled)):
        outs += [("nominal", "right", *right), ("nominal", "left", -right[0], -right[1])]
    stance = "right" if cur["stance"] == "left" else "left"
    moves = set()
    for t, lat, ox, oy in outs:
        x2, y2 = cur["x"] + dx + ox, cur["y"] + dy + oy
        wx = "east" if x2 >= n else "west" if x2 < 0 else "none"
        wy = "south" if y2 >= n else "north" if y2 < 0 else "none"
        moves.add((x2 % n, y2 % n, h, stance, t, lat, wx, wy))
    return moves


FIELDS = ("x", "y", "heading", "stance", "t_nd", "lateral", "wrap_x", "wrap_y")


@pytest.mark.parametrize("corrections", ["turns", "straight"])
def test_moves_match_an_explicit_enumeration(corrections: str) -> None:
    n = 12
    game, spec = lower_action_mission(mission(n, corrections=corrections))
    assert spec.corrections == corrections
    straight = corrections == "straight"
    steps = dict(spec.steps)
    motion = [c for c in game.env_safety if not c.label.startswith(("the request", "the navi",
                                                                      "no U-turn", "after cro",
                                                                      "the entry"))]
    rng = random.Random(7)
    checked = wraps = shifts = refused = 0
    for k in range(80):
        cur = {"x": rng.randrange(n), "y": rng.randrange(n), "heading": rng.randrange(16),
               "stance": rng.choice(["left", "right"]), "t_nd": "nominal", "lateral": "none",
               "wrap_x": "none", "wrap_y": "none", "req": "stop", "prev": "east",
               "step": rng.choice(["stand", *steps]),
               "turn": rng.choice(["left", "none", "right"]), "dz": "flat"}
        if k % 4 == 0:  # near an edge, so that the moves wrap
            cur[rng.choice(["x", "y"])] = rng.choice([0, 1, n - 2, n - 1])
        if k % 3 == 0 or k % 5 == 1:  # a cardinal heading: straight steps may shift laterally
            cur["heading"] = rng.choice([0, 4, 8, 12])
        if k % 5 == 1:  # the step before was a correction: no lateral shift on a straight step
            cur["t_nd"], cur["lateral"] = rng.choice([("forward", "none"), ("nominal", "left"),
                                                      ("backward", "none")])
        want = explicit_moves(cur, n, spec.fine.fx, steps, straight)
        wraps += sum(1 for m in want if m[6:] != ("none", "none"))
        if cur["turn"] == "none":
            shifts += sum(1 for m in want if m[5] != "none")
            refused += int(cur["step"] != "stand" and cur["heading"] % 4 == 0
                           and cur["lateral"] != "none")
        # every explicit move is allowed, and the game allows no other (over a neighbourhood
        # that holds every move a step can make)
        cands = set(want)
        for (x2, y2, h2, s2, t, lat, wx, wy) in list(want):
            for ddx in (-1, 0, 1):
                for ddy in (-1, 0, 1):
                    for tt, ll in (("nominal", "none"), ("forward", "none"), ("nominal", "left"),
                                   ("nominal", "right")):
                        cands.add(((x2 + ddx) % n, (y2 + ddy) % n, h2, s2, tt, ll, wx, wy))
            cands.add((x2, y2, (h2 + 1) % 16, s2, t, lat, wx, wy))
            cands.add((x2, y2, h2, "left" if s2 == "right" else "right", t, lat, wx, wy))
            for flags in (("none", "none"), ("east", "none"), ("west", "none"),
                          ("none", "north"), ("none", "south")):
                cands.add((x2, y2, h2, s2, t, lat, *flags))
        for cand in cands:
            nxt = dict(cur, **dict(zip(FIELDS, cand, strict=True)))
            allowed = rho(motion, cur, nxt)
            assert allowed == (cand in want), (cur, nxt)
            checked += 1
            if allowed:  # the runtime derives the same flags from the two waypoints
                derived = spec.with_crossings({"x": cur["x"], "y": cur["y"]},
                                              {"x": nxt["x"], "y": nxt["y"]})
                assert (derived["wrap_x"], derived["wrap_y"]) == (nxt["wrap_x"], nxt["wrap_y"])
    assert checked > 1000 and wraps > 10 and refused >= 1
    assert shifts >= 4 if straight else shifts == 0


def test_crossing_is_the_wrap_into_the_requested_cell() -> None:
    game, spec = lower_action_mission(mission())
    n = spec.fine.cols
    cur = {"x": n - 2, "y": 6, "heading": 4, "stance": "left", "t_nd": "nominal",
           "lateral": "none", "req": "east", "prev": "east", "step": "m1", "turn": "none",
           "dz": "flat", "wrap_x": "none", "wrap_y": "none"}
    dx = spec.delta(4, "m1")[0]
    nxt = dict(cur, x=(n - 2 + dx) % n, stance="right", req="north", prev="east",
               step="s1", turn="none", wrap_x="east")
    assert rho(game.env_safety, cur, nxt)           # the request may change after crossing
    assert not rho(game.env_safety, cur, dict(nxt, prev="north"))  # entry side is the west
    assert rho(game.sys_safety, cur, nxt)
    live = game.sys_liveness[0].formula
    assert ev(live, cur, nxt)
    assert not ev(live, cur, dict(nxt, x=cur["x"], wrap_x="none"))
    # crossing north while asked for east breaks the system's guarantee
    cur_n = dict(cur, x=6, y=1, heading=0, req="east", prev="north")
    nxt_n = dict(cur_n, y=(1 - spec.delta(0, "m1")[1] * -1) % n, stance="right", step="s1")
    nxt_n["y"] = (1 + spec.delta(0, "m1")[1]) % n
    nxt_n["wrap_y"] = "north"
    assert not rho(game.sys_safety, cur_n, nxt_n)


def test_keep_out_bands_and_eq_3_1_3_2() -> None:
    game, spec = lower_action_mission(mission())
    k = spec.fine.band_x
    assert k == 2  # b_safety 0.2 m on 0.1 m fine cells: centres closer than 0.2 m
    base = {"x": 6, "y": 6, "heading": 4, "stance": "left", "t_nd": "nominal",
            "lateral": "none", "req": "east", "prev": "east", "step": "s1", "turn": "none",
            "dz": "flat", "wrap_x": "none", "wrap_y": "none"}
    ok = dict(base, x=8, stance="right")
    assert rho(game.sys_safety, base, ok)
    assert not rho(game.sys_safety, base, dict(ok, y=0))      # north band: neither entry nor exit
    assert rho(game.sys_safety, base, dict(ok, y=0, req="north"))  # ... unless it is the exit
    assert not rho(game.sys_safety, base, dict(ok, y=0, x=11, req="north"))  # corner
    # eqs. 3.1-3.2: a turn starting at a cardinal heading: outward → medium2 (4th), inward →
    # small2 (2nd shortest)
    assert (spec.inward, spec.outward) == ("s2", "m2")
    right_from_left_stance = dict(ok, stance="left", turn="right")
    assert rho(game.sys_safety, base, dict(right_from_left_stance, step="m2"))
    assert not rho(game.sys_safety, base, dict(right_from_left_stance, step="s1"))
    assert rho(game.sys_safety, base, dict(ok, stance="left", turn="left", step="s2"))
    # a turn once begun goes on in the same direction
    mid = dict(base, heading=5, turn="right", step="m2")
    assert not rho(game.sys_safety, mid, dict(mid, x=8, stance="right", heading=6, turn="none"))
    assert rho(game.sys_safety, mid, dict(mid, x=8, stance="right", heading=6, turn="right",
                                          step="s1"))


def test_the_action_planner_needs_no_uturns_and_a_library() -> None:
    with pytest.raises(StrideError) as err:
        action_spec(mission(uturns=""))
    assert "no uturns" in str(err.value.diagnostics[0].hint)
    text = MISSION.format(n=12, cell=1.2, uturns="no uturns").replace("  keyframes kf\n", "")
    with pytest.raises(StrideError) as err2:
        action_spec(parse_mission(text, "m.stride"))
    assert "keyframe library" in err2.value.diagnostics[0].message
    bad = MISSION.format(n=12, cell=1.2, uturns="no uturns").replace(
        "heading left 22.5 deg, none 0 deg, right -22.5 deg", "heading left 20 deg, none 0 deg")
    with pytest.raises(StrideError) as err3:
        action_spec(parse_mission(bad, "m.stride"))
    assert "22.5" in err3.value.diagnostics[0].message


def test_stairs_terrain_profiles() -> None:
    from stride.compiler.abstractions.action.terrain import terrain_of
    from stride.dsl.diagnostics import DiagnosticBag

    m = parse_mission(open("examples/ch3_pick_and_place.stride").read(), "ch3.stride")
    assert m.grid is not None
    bag = DiagnosticBag()
    t = terrain_of(m.grid, 26, bag)
    assert not bag.has_errors
    stairs = t.profile(t.by_cell[(4, 2)])
    assert stairs.east == 600 and stairs.heights[0] == 0       # 0 m floor → 0.6 m floor
    assert sorted(set(stairs.heights)) == [0, 200, 400, 600]  # three 0.2 m risers
    assert t.height(m.grid, (5, 2), 3) == pytest.approx(0.6)
    assert m.grid.ground((4, 2)) == pytest.approx(0.3)


STAIRS = """mission steps
world w {
  cell 1.2 m
  fine 12 x 12
  legend { 'u': free(height 0.4 m)  's': stairs(up 0.2 m) }
  map \"\"\"
    #####
    ..ssu
    #####
  \"\"\"
}
keyframes kf {
  step_length s1 0.21 m, s2 0.24 m, m1 0.28 m, m2 0.31 m
  heading left 22.5 deg, none 0 deg, right -22.5 deg
  step_height flat 0 m, up1 0.1 m, down1 -0.1 m, up2 0.2 m, down2 -0.2 m
  lateral dy1 0.05 m, dy2 0.14 m
  b_safety 0.2 m
}
agent cassie : biped {
  start (0, 1) heading east
  no uturns
  keyframes kf
  task visit (4, 1) then (0, 1) forever
}
"""


def test_step_heights_match_an_explicit_enumeration() -> None:
    """The step height chosen with an action is the terrain rise of every landing of that step
    (every outcome; across the east/west edge in any profile the next cell may have), and a
    step that may land across the north or south edge is flat."""
    game, spec = lower_action_mission(parse_mission(STAIRS, "steps.stride"))
    n = spec.fine.cols
    profiles = spec.terrain.profiles
    assert len(profiles) > 1
    steps = dict(spec.steps)
    mm = dict(spec.heights)
    table = [c for c in game.sys_safety if c.label.startswith(("on ", "a step landing"))]
    assert any(c.label.startswith("a step landing") for c in table)
    rng = random.Random(3)
    allowed_some = refused_some = 0
    for _ in range(400):
        p = rng.choice(profiles)
        step, turn = rng.choice(list(steps)), rng.choice(["left", "none", "right"])
        at = {"x": rng.randrange(n), "y": rng.choice([0, 1, 6, n - 1]),
              "heading": rng.randrange(16), "stance": "left",
              "t_nd": "nominal", "lateral": "none", "req": "east", "prev": "east",
              "wrap_x": "none", "wrap_y": "none", "terrain": p.name, "step": step,
              "turn": turn}
        # the explicit landings of this action: every outcome of the step it starts
        landings = explicit_moves(at, n, spec.fine.fx, steps)
        rises = set()
        north_south = any(m[7] != "none" for m in landings)
        for x2, _y2, _h, _s, _t, _l, wx, _wy in landings:
            base = p.heights[at["x"]]
            if wx == "none":
                rises.add(p.heights[x2] - base)
            elif wx == "east":
                rises |= {q.heights[x2] + p.east - base for q in profiles}
            else:
                rises |= {q.heights[x2] - q.east - base for q in profiles}
        for dz, h in mm.items():
            chosen = dict(at, dz=dz)
            ok = rho(table, {}, chosen)  # the table reads only the chosen (next) state
            assert ok == (rises == {h} and (h == 0 or not north_south)), (chosen, rises)
            allowed_some += ok
            refused_some += not ok
    assert allowed_some > 50 and refused_some > 50


def test_a_step_longer_than_half_the_fine_grid_is_diagnosed() -> None:
    text = MISSION.format(n=6, cell=0.6, uturns="no uturns")
    with pytest.raises(StrideError) as err:
        action_spec(parse_mission(text, "m.stride"))
    assert "half the 6 x 6 fine grid" in err.value.diagnostics[0].message


CERTIFIED = (MISSION.format(n=12, cell=1.2, uturns="no uturns")
             .replace("s1 0.21 m, s2 0.24 m, m1 0.28 m, m2 0.31 m",
                      "s1 0.1 m, s2 0.12 m, m1 0.15 m, m2 0.18 m")
             .replace("step_height flat 0 m", "step_height flat 0 m, up1 0.1 m"))
"""A realizable game of the small world (shorter steps)."""


def test_controllers_certify_against_the_direct_encoding() -> None:
    """The compiled controller is a certified controller of the game written the direct way
    (crossings compared x with x′, the step height checked on execution): same rules.  (The
    chapter 3 world's, stairs and all, certifies too: see benchmarks/action_planner.py.)"""
    m = parse_mission(CERTIFIED, "m.stride")
    game, spec = lower_action_mission(m)
    comp = compile_game(game, "act", Provenance(source="m.stride"), ordering=ORDERING)
    direct = action_game_direct.lower_action(spec, LoweringContext(), "direct", None, None)
    machine = action_game_direct.projected(comp.machine, direct)
    report = certify(direct, machine)
    assert report.reachable == comp.machine.num_nodes > 100
    # and the cross-check can fail: one step with a step height on flat ground
    dz = [v.name for v in direct.variables].index("dz")
    step = [v.name for v in direct.variables].index("step")
    n = next(k for k, vals in enumerate(machine.values) if vals[step] != "stand")
    values = list(machine.values)
    values[n] = tuple("up1" if i == dz else v for i, v in enumerate(values[n]))
    with pytest.raises(CertificationError):
        certify(direct, Machine(machine.variables, machine.inputs, machine.outputs,
                                tuple(values), machine.goal, machine.edges, machine.initial))


def test_corrections_statement_and_its_diagnostics() -> None:
    assert action_spec(mission()).corrections == "turns"
    assert action_spec(mission(corrections="straight")).corrections == "straight"
    for bad, what in (("sideways", "straight"), ("straight\n  corrections turns", "twice")):
        with pytest.raises(StrideError) as err:
            mission(corrections=bad)
        assert any(what in d.message or what in (d.hint or "")
                   for d in err.value.diagnostics), err.value.diagnostics


def test_straight_corrections_ask_more_of_the_controller() -> None:
    """The small world's game is realizable with corrections on turns only and unrealizable
    when the environment may also shift the waypoint on straight steps (a cooldown of one step
    is not enough in a 1.2 m cell): the option changes the game, not only its labels."""
    verdicts = {}
    for corrections in ("turns", "straight"):
        text = CERTIFIED.replace("  b_safety 0.2 m\n",
                                 f"  b_safety 0.2 m\n  corrections {corrections}\n")
        game, _ = lower_action_mission(parse_mission(text, "m.stride"))
        verdicts[corrections] = pipeline.check(game, ordering=ORDERING,
                                               verdict_only=True).realizable
    assert verdicts == {"turns": True, "straight": False}
