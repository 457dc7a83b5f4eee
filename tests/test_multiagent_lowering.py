"""The per-agent games of ch. 4 (compiler/abstractions/multiagent.py) and their diagnostics."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from stride.compiler.abstractions import lower
from stride.compiler.abstractions.multiagent import (
    AgentState,
    Assignable,
    Patrol,
    Team,
    agent_game,
    team_game,
    team_of,
)
from stride.compiler.emit import Provenance
from stride.compiler.emit.build import compile_game
from stride.compiler.pipeline import check, load
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError, render_all
from stride.runtime.controller import AssumptionViolation, Controller
from stride.runtime.controller.backends import PythonBackend

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def team(name: str) -> Team:
    path = EXAMPLES / f"{name}.stride"
    return team_of(parse_mission(path.read_text(encoding="utf-8"), str(path)))


def cell(t: Team, index: int) -> tuple[int, int]:
    return t.grid.cell_of(index)


def test_per_agent_variables_and_capabilities() -> None:
    t = team("coop_case1")
    assert [a.name for a in t.agents] == ["cassie", "quad"]
    assert t.agent("cassie").capabilities == {"push", "grab"}
    cassie = agent_game(t, "cassie")
    quad = agent_game(t, "quad")
    assert [v.name for v in cassie.variables] == [
        "cassie.x", "cassie.y", "cassie.heading", "cassie.action", "cassie.scout"]
    assert [v.name for v in quad.variables] == ["quad.x", "quad.y", "quad.action", "quad.scout"]
    assert not cassie.env_vars and not quad.env_vars
    others = agent_game(t, "cassie", others=True)
    assert [v.name for v in others.env_vars] == ["quad.x", "quad.y"]
    joint = team_game(t)
    assert {v.name for v in joint.variables} == {v.name for v in cassie.variables} | {
        v.name for v in quad.variables}


def test_resolvables_of_the_map_and_statements() -> None:
    t1, t2, t3 = team("coop_case1"), team("coop_case2"), team("coop_case3")
    (door,) = t1.resolvables
    assert (door.name, door.cell, door.capability, door.cells) == (
        "door_8_3", cell(t1, 47), "push", (cell(t1, 47),))  # eq. 4.4
    ledge, gap = t2.resolvables
    assert ledge.name == "ledge" and ledge.actually == "wall" and gap.actually == "free"
    assert set(ledge.cells) == {cell(t2, 33), cell(t2, 35)}  # eq. 4.5: free 4-neighbours
    assert [r.cell for r in t3.resolvables] == [cell(t3, 43), cell(t3, 47)]


def test_augmented_specification_eq_4_3() -> None:
    t1, t2, t3 = team("coop_case1"), team("coop_case2"), team("coop_case3")
    assert t1.augmented(t1.agent("quad")) == {cell(t1, 47)}
    assert t1.augmented(t1.agent("cassie")) == set()
    assert t2.augmented(t2.agent("cassie")) == {cell(t2, 34), cell(t2, 60)}
    assert t3.augmented(t3.agent("cassie")) == {cell(t3, 43)}
    assert t3.augmented(t3.agent("quad")) == {cell(t3, 47)}


@pytest.mark.parametrize("name, blocked", [("coop_case1", "quad"), ("coop_case2", "cassie"),
                                           ("coop_case3", "cassie")])
def test_problem_statement_holds_for_the_case_studies(name: str, blocked: str) -> None:
    """§4.1: the original objective is realizable under φ_s and unrealizable under φ_a."""
    t = team(name)
    assumed = agent_game(t, blocked)
    actual = agent_game(t, blocked, avoid=t.augmented(t.agent(blocked)))
    assert check(assumed, strategy=False).realizable
    assert not check(actual, strategy=False).realizable


def test_chain_helper_objective_meets_the_door() -> None:
    """Case study 3: the quadcopter's own patrol does not need the door, its errand to sense
    l43 from l44 (eq. 4.12) does — the second link of the chain."""
    t = team("coop_case3")
    quad = t.agent("quad")
    errand = Patrol(cell(t, 44), quad.patrol.a)
    assert check(agent_game(t, "quad", avoid=t.augmented(quad)), strategy=False).realizable
    assert check(agent_game(t, "quad", patrol=errand), strategy=False).realizable
    assert not check(agent_game(t, "quad", patrol=errand, avoid=t.augmented(quad)),
                     strategy=False).realizable


def controller_of(game_name: str, t: Team, tmp: Path, **kw: object) -> Controller:
    from stride.compiler.emit import write
    from stride.runtime.controller import load as load_controller

    compiled = compile_game(agent_game(t, game_name, **kw),  # type: ignore[arg-type]
                            game_name, Provenance("test", ""))
    paths = write(compiled.files, tmp)
    ctrl = load_controller(next(p for p in paths if p.suffix == ".json"), "python")
    assert isinstance(ctrl.backend, PythonBackend)
    return ctrl


def test_patrol_scout_toggles_at_its_targets(tmp_path: Path) -> None:
    """Eq. 4.6 on the certified controller: scout flips exactly when lA (¬scout) or lB (scout)
    is reached, and both are visited within a bounded horizon."""
    t = team("coop_case1")
    a, b = t.agent("quad").patrol.a, t.agent("quad").patrol.b
    ctrl = controller_of("quad", t, tmp_path)
    out = ctrl.init({})
    visits = {a: 0, b: 0}
    for _ in range(60):
        here, scout = (out["quad.x"], out["quad.y"]), out["quad.scout"]
        nxt = ctrl.step({})
        if here == a and not scout:
            visits[a] += 1
            assert nxt["quad.scout"] is True
        elif here == b and scout:
            visits[b] += 1
            assert nxt["quad.scout"] is False
        else:
            assert nxt["quad.scout"] == scout
        out = nxt
    assert visits[a] >= 2 and visits[b] >= 2, visits


def test_resynthesised_game_starts_where_the_agent_is(tmp_path: Path) -> None:
    t = team("coop_case1")
    here = cell(t, 46)
    ctrl = controller_of("quad", t, tmp_path, patrol=Patrol(here, here),
                         state=AgentState(here), avoid={cell(t, 47)})
    out = ctrl.init({})
    for _ in range(5):
        assert (out["quad.x"], out["quad.y"]) == here
        out = ctrl.step({})


def test_runtime_assignable_inputs(tmp_path: Path) -> None:
    """Algorithm 3's inputs: a request is served, a hold stops the agent."""
    t = team("coop_case1")
    door = cell(t, 47)
    assert t.assignable(t.agent("cassie")) == Assignable((door,), False)
    assert t.assignable(t.agent("quad")) == Assignable((), True)
    cassie = controller_of("cassie", t, tmp_path / "c", assignable=t.assignable(t.agent("cassie")))
    out = cassie.init({"cassie.assist": "none"})
    steps = 0
    while (out["cassie.x"], out["cassie.y"]) != door:
        out = cassie.step({"cassie.assist": "l47"})
        steps += 1
        assert steps < 60, "cassie never served the request for l47"
    with pytest.raises(AssumptionViolation):  # a served request must return to none
        cassie.step({"cassie.assist": "l47"})
    cassie.step({"cassie.assist": "none"})
    quad = controller_of("quad", t, tmp_path / "q", assignable=t.assignable(t.agent("quad")))
    quad.init({"quad.hold": False})
    for _ in range(5):
        assert quad.step({"quad.hold": True})["quad.action"] == "stop"


def test_team_mission_lowers_through_the_pipeline() -> None:
    game = load(EXAMPLES / "coop_case2.stride")
    assert game.has_var("cassie.scout") and game.has_var("quad.scout")
    assert check(game, strategy=False).realizable
    for _, _, c in game.conjuncts():
        assert c.span is not None and c.label


MAP = '''world w {
  cell 2.7 m
  map """
    #######
    #..#..#
    #.....#
    #######
  """
}
'''
TWO = ("agent a : biped {\n  start (1, 1)\n  capabilities push\n  task patrol (1, 1), (2, 2)\n}\n"
       "agent q : quadcopter {\n  start (5, 1)\n  capabilities sense\n"
       "  task patrol (5, 1), (4, 2)\n}\n")


def errors(body: str) -> list[str]:
    text = "mission t\n" + MAP + body
    with pytest.raises(StrideError) as info:
        lower(parse_mission(text, "m.stride"))
    return [ln for ln in render_all(info.value.diagnostics).splitlines()
            if re.match(r"^m\.stride:\d+:\d+: error", ln)]


GOLDEN = [
    ("resolvable on a wall", "resolvable r at (3, 1) {\n  resolved by push at (2, 1)\n}\n" + TWO,
     [r"^m\.stride:11:1: error: resolvable 'r' is in \(3, 1\) = l10, a wall cell: a resolvable "
      r"obstacle stands where synthesis assumes a free cell$"]),
    ("resolvable without an action", "resolvable r at (4, 1) {\n  blocks biped\n}\n" + TWO,
     [r"^m\.stride:11:1: error: resolvable 'r' does not say how it is resolved$"]),
    ("no agent has c_r", "resolvable r at (4, 1) {\n  resolved by grab at (4, 2)\n}\n" + TWO,
     [r"^m\.stride:11:1: error: no agent can resolve 'r': none has the capability 'grab' "
      r"\(eq\. 4\.2: c_r is some agent's capability\)$"]),
    ("resolved from a wall", "resolvable r at (4, 1) {\n  resolved by push at (3, 1), (5, 2)\n}\n"
     + TWO, [r"^m\.stride:11:1: error: resolvable 'r' would be resolved from \(3, 1\) = l10, a "
             r"wall \(eq\. 4\.2: L_r avoids O\)$"]),
    ("visit task", TWO.replace("task patrol (1, 1), (2, 2)", "task visit (1, 1) then (2, 2) "
                               "forever"),
     [r"^m\.stride:14:3: error: a team agent's objective is Patrol\(lA, lB\) \(eq\. 4\.6\), not "
      r"'visit'$"]),
    ("three patrol places", TWO.replace("(1, 1), (2, 2)", "(1, 1), (2, 2), (4, 2)"),
     [r"^m\.stride:14:3: error: Patrol\(lA, lB\) takes two places, not 3$"]),
    ("dynamic obstacle", "obstacle o {\n  start (4, 2)\n}\n" + TWO,
     [r"^m\.stride:11:1: error: dynamic obstacles in a team mission are not lowered yet"]),
    ("no objective", TWO.replace("  task patrol (1, 1), (2, 2)\n", ""),
     [r"^m\.stride:11:1: error: agent 'a' has no objective$"]),
]


@pytest.mark.parametrize("body, expected", [(b, e) for _, b, e in GOLDEN],
                         ids=[n for n, _, _ in GOLDEN])
def test_golden_team_diagnostics(body: str, expected: list[str]) -> None:
    got = errors(body)
    assert len(got) == len(expected), got
    for pattern, line in zip(expected, got, strict=True):
        assert re.search(pattern, line), line


def test_actually_takes_wall_or_free() -> None:
    text = ("mission t\n" + MAP + "resolvable r at (4, 1) {\n  resolved by sense at (4, 2)\n"
            "  actually maybe\n}\n" + TWO)
    with pytest.raises(StrideError) as info:
        parse_mission(text, "m.stride")
    assert re.search(r"^m\.stride:13:12: error: expected 'wall' or 'free', found 'maybe'$",
                     render_all(info.value.diagnostics), re.M)


def test_resolved_by_several_cells() -> None:
    text = ("mission t\n" + MAP + "resolvable r at (4, 1) {\n  resolved by sense at (4, 2), "
            "(5, 1)\n  actually wall\n}\n" + TWO)
    t = team_of(parse_mission(text, "m.stride"))
    (r,) = t.resolvables
    assert r.cells == ((4, 2), (5, 1)) and r.actually == "wall" and r.capability == "sense"
    assert t.augmented(t.agent("a")) == {(4, 1)}


def test_a_door_nobody_can_push_points_at_its_map_character() -> None:
    text = ('mission t\nworld w {\n  map """\n    #####\n    #.D.#\n    #####\n  """\n'
            "  legend { 'D': door }\n}\n"
            "agent a : quadcopter {\n  start (1, 1)\n  task patrol (1, 1), (3, 1)\n}\n"
            "agent b : biped {\n  start (3, 1)\n  task patrol (3, 1), (1, 1)\n}\n")
    with pytest.raises(StrideError) as info:
        lower(parse_mission(text, "m.stride"))
    out = render_all(info.value.diagnostics)
    assert re.search(r"^m\.stride:5:7: error: no agent can resolve 'door_2_1': none has the "
                     r"capability 'push'", out, re.M), out
    assert "hint: add 'capabilities push' to the agent that should resolve it" in out


def test_the_other_agent_as_environment_keeps_the_verdict() -> None:
    t = team("coop_case1")
    quad = t.agent("quad")
    for avoid, verdict in ((frozenset(), True), (t.augmented(quad), False)):
        game = agent_game(t, "quad", avoid=avoid, others=True)
        assert [v.name for v in game.env_vars] == ["cassie.x", "cassie.y"]
        assert check(game, strategy=False).realizable is verdict
