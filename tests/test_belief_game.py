"""The symbolic belief game (compiler/abstractions/belief.py) against its twin, the runtime
tracker (runtime/belief/tracker.py): the game's ENV_TRANS, evaluated on concrete valuations,
allows exactly the successors ``allowed_successors`` allows (one obstacle), accepts every step
the joint tracker takes and nothing else (two obstacles), and the no-belief baseline matches
``no_belief_successors``.  Obstacle paths are drawn by hypothesis under the motion assumption."""

from __future__ import annotations

import itertools
from functools import cache
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference.evaluate import Evaluator
from stride.compiler import ir
from stride.compiler.abstractions import lower
from stride.compiler.abstractions.belief import HIDDEN_CELL, BeliefLayout, layout
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError
from stride.runtime.belief import (
    Belief,
    BeliefTracker,
    Hidden,
    JointBeliefTracker,
    NoBeliefTracker,
    Visible,
    allowed_successors,
    no_belief_successors,
)
from stride.runtime.belief.tracker import ObstacleState, possible_cells

MAPS = {
    "room": ["#######", "#.....#", "#.##..#", "#.....#", "#######"],
    "ell": ["######", "#....#", "#.##.#", "#.#..#", "######"],
}


def _free(name: str) -> list[int]:
    rows = MAPS[name]
    return [r * len(rows[0]) + c for r, row in enumerate(rows) for c, ch in enumerate(row)
            if ch == "."]


START = {name: _free(name)[-2] for name in MAPS}
"""An obstacle start away from the robot's (the first free cell)."""


def mission_text(rows: list[str], obstacles: list[int], mode: str = "joint",
                 regions: str = "regions auto 3", sees: int = 2) -> str:
    cols = len(rows[0])
    free = [r * cols + c for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == "."]
    body = "\n".join(f"    {r}" for r in rows)
    obs = "\n".join(f"obstacle o{i} {{\n  start l{c}\n  moves 1\n}}"
                    for i, c in enumerate(obstacles))
    belief = f"belief {mode}\n" if mode else ""
    regions = "" if mode == "none" else regions + "\n"
    return (f'mission t\nworld w {{\n  map """\n{body}\n  """\n}}\n{regions}{belief}{obs}\n'
            f"agent bot : biped {{\n  start l{free[0]} heading east\n  sees {sees} cells, "
            f"blocked by wall\n  task patrol l{free[0]}, l{free[-1]}\n}}\n")


@cache
def built(name: str, obstacles: tuple[int, ...], mode: str) -> tuple[ir.Game, BeliefLayout,
                                                                      Evaluator, list[str]]:
    m = parse_mission(mission_text(MAPS[name], list(obstacles), mode), "t.stride")
    game = lower(m)
    lay = layout(m)
    names = [v.name for v in game.variables]
    env = Evaluator(ir.conj([c.formula for c in game.env_safety]), names)
    return game, lay, env, names


def _valuation(lay: BeliefLayout, robot: int, action: str,
               cells: list[int | None], beliefs: list[frozenset[int]]) -> dict[str, ir.Value]:
    cols = lay.world.cols
    val: dict[str, ir.Value] = {"bot.x": robot % cols, "bot.y": robot // cols,
                                "bot.heading": "east", "bot.action": action}
    for name, cell in zip(lay.obstacles, cells, strict=True):
        x, y = (cell % cols, cell // cols) if cell is not None else HIDDEN_CELL
        val.update({f"{name}.x": x, f"{name}.y": y, f"{name}.seen": cell is not None})
    for g, b in zip(lay.groups, beliefs, strict=True):
        val.update({bit: i in b for i, bit in enumerate(g.bits)})
    return val


def _holds(built_game: tuple[ir.Game, BeliefLayout, Evaluator, list[str]],
           now: dict[str, ir.Value], nxt: dict[str, ir.Value]) -> bool:
    _, _, env, names = built_game
    return env.holds(tuple(now.get(n) for n in names), tuple(nxt.get(n) for n in names))


def _next_cell(lay: BeliefLayout, robot: int, action: str) -> int | None:
    cols = lay.world.cols
    dx, dy = {"stop": (0, 0), "north": (0, -1), "east": (1, 0), "south": (0, 1),
              "west": (-1, 0)}[action]
    x, y = robot % cols + dx, robot // cols + dy
    if not (0 <= x < cols and 0 <= y < lay.world.walls.shape[0]) or lay.world.walls[y, x]:
        return None
    return y * cols + x


def _as_game_state(state: ObstacleState) -> tuple[int | None, frozenset[int]]:
    if isinstance(state, Visible):
        return state.cell, frozenset()
    if isinstance(state, Belief):
        return None, state.regions
    return None, frozenset([0])  # Hidden: the baseline's single region "anywhere"


def _candidates(lay: BeliefLayout) -> list[ObstacleState]:
    n = len(lay.world.regions)
    out: list[ObstacleState] = [Visible(c) for c in sorted(lay.world.free())]
    for k in range(1, n + 1):
        out += [Belief(frozenset(s)) for s in itertools.combinations(range(n), k)]
    return out


@st.composite
def single_step(draw: st.DrawFn, name: str) -> tuple[int, str, ObstacleState]:
    _, lay, _, _ = built(name, (START[name],), "joint")
    free = sorted(lay.world.free())
    robot = draw(st.sampled_from(free))
    action = draw(st.sampled_from([a for a in ("stop", "north", "east", "south", "west")
                                   if _next_cell(lay, robot, a) is not None]))
    state = draw(st.sampled_from(_candidates(lay)))
    if isinstance(state, Visible) and not lay.world.vis[robot, state.cell]:
        state = Belief(frozenset([lay.world.region_of[state.cell]]))
    return robot, action, state


@pytest.mark.parametrize("name", sorted(MAPS))
@settings(max_examples=12)
@given(data=st.data())
def test_env_trans_is_allowed_successors(name: str, data: st.DataObject) -> None:
    """Every candidate next obstacle state satisfies ENV_TRANS iff allowed_successors has it."""
    robot, action, state = data.draw(single_step(name))
    g = built(name, (START[name],), "joint")
    lay = g[1]
    r2 = _next_cell(lay, robot, action)
    assert r2 is not None
    allowed = allowed_successors(lay.world, state, robot, r2)
    cell, bel = _as_game_state(state)
    now = _valuation(lay, robot, action, [cell], [bel])
    for cand in _candidates(lay):
        c2, b2 = _as_game_state(cand)
        nxt = _valuation(lay, r2, "stop", [c2], [b2])
        assert _holds(g, now, nxt) == (cand in allowed), (robot, action, state, cand)


@settings(max_examples=12)
@given(data=st.data())
def test_no_belief_baseline_is_no_belief_successors(data: st.DataObject) -> None:
    g = built("room", (12,), "none")
    lay = g[1]
    assert lay.region_names == ("anywhere",) and len(lay.world.regions) == 1
    free = sorted(lay.world.free())
    robot = data.draw(st.sampled_from(free))
    action = data.draw(st.sampled_from([a for a in ("stop", "north", "east", "south", "west")
                                        if _next_cell(lay, robot, a) is not None]))
    r2 = _next_cell(lay, robot, action)
    assert r2 is not None
    visible_now = sorted(lay.world.visible(robot))
    state: ObstacleState = data.draw(st.sampled_from(
        [Hidden(), *[Visible(c) for c in visible_now]]))
    allowed = no_belief_successors(lay.world, state, robot, r2)
    cell, bel = _as_game_state(state)
    now = _valuation(lay, robot, action, [cell], [bel])
    cands: list[ObstacleState] = [Hidden(), *[Visible(c) for c in free]]
    for cand in cands:
        c2, b2 = _as_game_state(cand)
        nxt = _valuation(lay, r2, "stop", [c2], [b2])
        assert _holds(g, now, nxt) == (cand in allowed), (robot, action, state, cand)


@st.composite
def walk(draw: st.DrawFn, lay: BeliefLayout, starts: tuple[int, ...], steps: int
         ) -> list[tuple[int, str, list[int]]]:
    """A robot walk and obstacle paths obeying the motion assumption (stay or one step)."""
    robot = min(lay.world.free())
    cells = list(starts)
    out = []
    for _ in range(steps):
        action = draw(st.sampled_from([a for a in ("stop", "north", "east", "south", "west")
                                       if _next_cell(lay, robot, a) is not None]))
        robot2 = _next_cell(lay, robot, action)
        assert robot2 is not None
        cells = [draw(st.sampled_from(sorted(lay.world.moves(c)))) for c in cells]
        out.append((robot, action, list(cells)))
        robot = robot2
    return out


@settings(max_examples=15)
@given(data=st.data())
def test_tracker_runs_are_game_runs(data: st.DataObject) -> None:
    """Along any obstacle path under the assumptions the true obstacle stays inside the
    tracker's belief, and each of the tracker's steps is a transition ENV_TRANS allows."""
    g = built("room", (12,), "joint")
    lay = g[1]
    world = lay.world
    steps = data.draw(walk(lay, (12,), 12))
    tracker = BeliefTracker(world, steps[0][0], 12)
    for robot, action, (true_cell,) in steps:
        r2 = _next_cell(lay, robot, action)
        assert r2 is not None
        before = tracker.state
        cell, bel = _as_game_state(before)
        now = _valuation(lay, robot, action, [cell], [bel])
        after = tracker.step(r2, world.observe(r2, true_cell))
        assert true_cell in possible_cells(world, after, r2)
        assert after in allowed_successors(world, before, robot, r2)
        c2, b2 = _as_game_state(after)
        assert _holds(g, now, _valuation(lay, r2, "stop", [c2], [b2]))


@settings(max_examples=15)
@given(data=st.data())
def test_joint_tracker_runs_are_joint_game_runs(data: st.DataObject) -> None:
    """Two obstacles, one joint belief: the joint tracker's step satisfies ENV_TRANS, and a
    belief differing from it in any one region does not (the belief update is exact)."""
    starts = (12, 19)
    g = built("room", starts, "joint")
    lay = g[1]
    world = lay.world
    steps = data.draw(walk(lay, starts, 6))
    tracker = JointBeliefTracker(world, steps[0][0], list(starts))
    for robot, action, true_cells in steps:
        r2 = _next_cell(lay, robot, action)
        assert r2 is not None
        now = _valuation(lay, robot, action, list(tracker.cells), [tracker.belief])
        observed = [world.observe(r2, c) for c in true_cells]
        belief = tracker.step(r2, observed)
        hidden = [c for c, o in zip(true_cells, observed, strict=True) if o is None]
        assert all(c in world.cells(belief) for c in hidden)
        assert _holds(g, now, _valuation(lay, r2, "stop", observed, [belief]))
        for flip in range(len(world.regions)):
            wrong = belief ^ {flip}
            assert not _holds(g, now, _valuation(lay, r2, "stop", observed, [wrong]))


def test_individual_mode_has_one_belief_per_obstacle() -> None:
    _, lay, _, names = built("room", (12, 19), "individual")
    assert [g.obstacles for g in lay.groups] == [("o0",), ("o1",)]
    assert {"o0.belief.r0", "o1.belief.r2", "o0.seen", "o1.seen"} <= set(names)
    _, joint, _, jnames = built("room", (12, 19), "joint")
    assert len(joint.groups) == 1 and "belief.r0" in jnames and "o0.belief.r0" not in jnames


def test_baseline_tracker_agrees_with_game() -> None:
    """NoBeliefTracker steps along a fixed path are transitions of the 'none' game."""
    g = built("ell", (22,), "none")
    lay = g[1]
    world = lay.world
    path = [(7, "east", 22), (8, "east", 21), (9, "east", 21), (10, "south", 22),
            (16, "stop", 22)]
    tracker = NoBeliefTracker(world, 7, 22)
    for robot, action, true_cell in path:
        r2 = _next_cell(lay, robot, action)
        assert r2 is not None
        cell, bel = _as_game_state(tracker.state)
        now = _valuation(lay, robot, action, [cell], [bel])
        after = tracker.step(r2, world.observe(r2, true_cell))
        c2, b2 = _as_game_state(after)
        assert _holds(g, now, _valuation(lay, r2, "stop", [c2], [b2]))


@pytest.mark.parametrize(("edit", "message"), [
    (lambda t: t.replace("belief joint\n", "belief joint\nbelief none\n"),
     "a mission has one belief statement"),
    (lambda t: t.replace("belief joint", "belief sometimes"),
     "expected one of 'joint', 'individual', 'none'"),
    (lambda t: t.replace("regions auto 3", "regions {\n  a = (1, 1)..(2, 1)\n}"),
     "the belief regions miss"),
    (lambda t: t.replace("regions auto 3\n", ""), "needs belief regions"),
    (lambda t: t.replace("    sees 2 cells, blocked by wall\n", "").replace(
        "  sees 2 cells, blocked by wall\n", ""), "belief regions need partial observability"),
    (lambda t: t.replace("moves 1", "moves 2"), "obstacles moving 1 cell per turn"),
])
def test_diagnostics(edit: object, message: str) -> None:
    text = edit(mission_text(MAPS["room"], [12], "joint"))  # type: ignore[operator]
    with pytest.raises(StrideError) as err:
        lower(parse_mission(text, "t.stride"))
    d = next(d for d in err.value.diagnostics if message in d.message)
    assert d.span is not None and d.span.file == "t.stride"
    assert d.hint or message.startswith("expected")


EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def test_figure_38_claim_belief_wins_where_no_belief_loses() -> None:
    """§3.6.4: the patrol is realizable only with belief tracking (6 regions, 64 beliefs)."""
    from stride.compiler.pipeline import check, load

    with_belief = load(EXAMPLES / "fig38_belief.stride")
    assert sum(v.name.startswith("belief.") for v in with_belief.variables) == 6
    assert check(with_belief, strategy=False).realizable
    assert not check(load(EXAMPLES / "fig38_no_belief.stride"), strategy=False).realizable
