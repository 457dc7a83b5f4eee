"""The coordination layer (runtime/coordination) on the three case studies of thesis §4.4."""

from __future__ import annotations

import functools
import json
import re
from pathlib import Path

import pytest
from PIL import Image
from stride.compiler.abstractions.multiagent import (
    AgentState,
    Assignable,
    Patrol,
    Team,
    team_of,
)
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError
from stride.runtime.coordination import CoordinationError, Environment, Run, coordinate
from stride.runtime.coordination.characterisation import characterise, observed
from stride.runtime.coordination.replanning import AgentView, NavigationPlanner
from stride.runtime.coordination.resolution import NoResolver, find_helper
from stride.runtime.coordination.synthesis import synthesise

from stride.cli import main as cli

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
HORIZON = 90


@functools.cache
def team(name: str) -> Team:
    path = EXAMPLES / f"{name}.stride"
    return team_of(parse_mission(path.read_text(encoding="utf-8"), str(path)))


@functools.cache
def run(name: str, method: str = "resynthesis") -> Run:
    return coordinate(team(name), HORIZON, method)


def cell_l(t: Team, index: int) -> tuple[int, int]:
    return t.grid.cell_of(index)


def events(r: Run, kind: str) -> list[tuple[str, str | None, int | None, str | None]]:
    """(agent, obstacle, cell index, text) of every event of ``kind``."""
    return [(e.agent, e.obstacle, None if e.cell is None else r.team.grid.index(e.cell), e.text)
            for e in r.events if e.kind == kind]


def fulfils_patrol(r: Run, agent: str, after: int) -> bool:
    """After step ``after`` the agent visits its original lA and then lB (eq. 4.6's order:
    scout false at lA, true at lB) at least twice."""
    a = r.team.agent(agent)
    seen = []
    for s in r.steps[after:]:
        st = s.agents[agent]
        if st.objective != a.patrol:
            return False
        if st.cell == a.patrol.a and not st.scout:
            seen.append("A")
        elif st.cell == a.patrol.b and st.scout:
            seen.append("B")
    alternations = sum(1 for x, y in zip(seen, seen[1:], strict=False) if x != y)
    return seen.count("A") >= 2 and seen.count("B") >= 2 and alternations >= 3


def last_step(r: Run, kind: str) -> int:
    return max(e.step for e in r.events if e.kind == kind)


def test_case1_door_opened_by_cassie() -> None:
    r, t = run("coop_case1"), team("coop_case1")
    assert [(a, o, c) for a, o, c, _ in events(r, "violation")] == [("quad", "door_8_3", 47)]
    v = next(e for e in r.events if e.kind == "violation")
    assert r.steps[v.step].agents["quad"].cell == cell_l(t, 46)  # found from l46
    assert [(a, o, c) for a, o, c, _ in events(r, "request")] == [("cassie", "door_8_3", 47)]
    assert [(a, o) for a, o, _, _ in events(r, "resolved")] == [("cassie", "door_8_3")]
    # eq. 4.8: the quadcopter hovers at l_safe, Cassie visits the door
    during = r.steps[v.step + 1].agents
    assert during["quad"].objective == Patrol(cell_l(t, 46), cell_l(t, 46))
    assert cell_l(t, 47) in (during["cassie"].objective.a, during["cassie"].objective.b)
    assert len(events(r, "resynthesis")) == 3  # initial, on the violation, after the door
    done = last_step(r, "restored")
    assert "door_8_3" in r.steps[done].doors_open and not r.steps[v.step].doors_open
    assert fulfils_patrol(r, "quad", done + 1) and fulfils_patrol(r, "cassie", done + 1)
    assert cell_l(t, 50) in r.cells("quad")[done:]  # the quadcopter reaches the right room


def test_case1_without_resynthesis() -> None:
    """Algorithm 3: one synthesis only; the door is still opened and both patrols go on."""
    r, t = run("coop_case1", "assignable"), team("coop_case1")
    assert len(events(r, "resynthesis")) == 1
    assert [(a, o, c) for a, o, c, _ in events(r, "violation")] == [("quad", "door_8_3", 47)]
    assert [(a, c) for a, _, c, _ in events(r, "assign")] == [("cassie", 47)]
    assert [(a, o) for a, o, _, _ in events(r, "resolved")] == [("cassie", "door_8_3")]
    v, done = last_step(r, "violation"), last_step(r, "resolved")
    asked = [s.t for s in r.steps if s.agents["cassie"].request == cell_l(t, 47)]
    assert asked and asked[0] == v  # the request stands from the violation …
    assert r.steps[asked[-1]].agents["cassie"].cell == cell_l(t, 47)  # … until she is there
    held = [s for s in r.steps if s.agents["quad"].held]
    assert held and all(s.agents["quad"].cell == cell_l(t, 46) for s in held)
    assert all(s.agents["quad"].action == "stop" for s in held)
    assert held[0].t == v and held[-1].t == done - 1  # released as the door opens
    # no pause: Cassie never stands still because of the request (only at her patrol ends)
    cassie = r.team.agent("cassie")
    for s in r.steps[v:done]:
        st = s.agents["cassie"]
        if st.action == "stop":
            assert st.cell in (cassie.patrol.a, cassie.patrol.b, cell_l(t, 47)), s.t
    assert fulfils_patrol(r, "quad", done + 1) and fulfils_patrol(r, "cassie", done + 1)


def test_case2_scouting_ahead() -> None:
    r, t = run("coop_case2"), team("coop_case2")
    assert [(a, o, c) for a, o, c, _ in events(r, "violation")] == [
        ("cassie", "ledge", 34), ("cassie", "uncertain_8_4", 60)]
    starts = [r.steps[e.step].agents["cassie"].cell for e in r.events if e.kind == "violation"]
    assert starts == [cell_l(t, 33), cell_l(t, 59)]
    assert [(a, c) for a, _, c, _ in events(r, "request")] == [("quad", 33), ("quad", 59)]
    resolved = events(r, "resolved")
    assert [(a, o) for a, o, _, _ in resolved] == [("quad", "ledge"), ("quad", "uncertain_8_4")]
    assert "untraversable" in resolved[0][3] and "traversable" in resolved[1][3]
    assert cell_l(t, 34) not in r.cells("cassie")
    done = last_step(r, "restored")
    assert cell_l(t, 60) in r.cells("cassie")[done:]
    assert fulfils_patrol(r, "quad", done + 1) and fulfils_patrol(r, "cassie", done + 1)


def test_case3_chain_of_conflicts() -> None:
    r, t = run("coop_case3"), team("coop_case3")
    assert [(a, o, c) for a, o, c, _ in events(r, "violation")] == [
        ("cassie", "uncertain_4_3", 43), ("quad", "door_8_3", 47)]
    starts = [r.steps[e.step].agents[e.agent].cell for e in r.events if e.kind == "violation"]
    assert starts == [cell_l(t, 44), cell_l(t, 48)]
    assert [(a, c) for a, _, c, _ in events(r, "request")] == [("quad", 44), ("cassie", 47)]
    # the door (met second) is resolved first, then the uncertain region: the stack unwinds
    assert [(a, o) for a, o, _, _ in events(r, "resolved")] == [
        ("cassie", "door_8_3"), ("quad", "uncertain_4_3")]
    first, second = sorted({e.step for e in r.events if e.kind == "violation"})
    door = last_step(r, "resolved") - 1
    assert r.steps[second + 1].agents["quad"].objective == Patrol(cell_l(t, 48), cell_l(t, 48))
    restored = [e for e in r.events if e.kind == "restored"]
    assert r.steps[restored[0].step].agents["quad"].objective.a == cell_l(t, 44)  # eq. 4.12 back
    assert first < second < door
    done = restored[-1].step
    assert fulfils_patrol(r, "quad", done + 1) and fulfils_patrol(r, "cassie", done + 1)


@pytest.mark.parametrize("name, method", [("coop_case1", "resynthesis"),
                                          ("coop_case1", "assignable"),
                                          ("coop_case2", "resynthesis"),
                                          ("coop_case3", "resynthesis")])
def test_no_unsafe_action_and_violations_flagged_before(name: str, method: str) -> None:
    """No agent ever stands where a standing obstacle blocks it; every violation is flagged
    while the agent is still in front of the obstacle, and the move is not made."""
    r = run(name, method)
    for s in r.steps:
        for agent in r.team.agents:
            cell = s.agents[agent.name].cell
            for res in r.team.resolvables:
                if res.cell == cell and res.blocks(agent):
                    assert s.resolved.get(res.name) == "free", (s.t, agent.name, res.name)
    for e in r.events:
        if e.kind == "violation":
            before = r.steps[e.step].agents[e.agent]
            assert before.cell != e.cell and r.steps[e.step + 1].agents[e.agent].cell != e.cell


def test_assignable_method_refuses_what_needs_resynthesis() -> None:
    with pytest.raises(CoordinationError, match="untraversable.*Algorithm 3"):
        coordinate(team("coop_case2"), HORIZON, "assignable")
    with pytest.raises(CoordinationError, match="chain of conflicts needs Algorithm 2"):
        coordinate(team("coop_case3"), HORIZON, "assignable")


def test_characterisation_only_in_the_actual_environment() -> None:
    t = team("coop_case1")
    quad, cassie = t.agent("quad"), t.agent("cassie")
    actual, assumed = Environment.actual_of(t), Environment.assumed(t)
    v = characterise(actual, quad, cell_l(t, 46), "east", 3)
    assert v is not None and v.obstacle.name == "door_8_3" and v.target == cell_l(t, 47)
    assert characterise(assumed, quad, cell_l(t, 46), "east", 3) is None
    assert characterise(actual, quad, cell_l(t, 46), "north", 3) is None
    assert characterise(actual, cassie, cell_l(t, 46), "east", 3) is None  # Cassie can push
    assert set(observed(actual, quad, cell_l(t, 46))) == {cell_l(t, 47)}
    actual.resolve(t.resolvables[0])
    assert characterise(actual, quad, cell_l(t, 46), "east", 4) is None
    assert actual.doors_open() == {"door_8_3"}


def test_blocks_line_narrows_eq_4_3() -> None:
    path = EXAMPLES / "coop_case2.stride"
    text = path.read_text(encoding="utf-8").replace(
        "  actually wall", "  blocks quadcopter\n  actually wall")
    t = team_of(parse_mission(text, "narrow.stride"))
    ledge = t.resolvables[0]
    assert not ledge.blocks(t.agent("cassie"))  # a biped, not a listed kind
    assert not ledge.blocks(t.agent("quad"))  # it can sense
    assert t.augmented(t.agent("cassie")) == {cell_l(t, 60)}


def test_violation_resolution_by_capability() -> None:
    t = team("coop_case2")
    ledge = t.resolvables[0]
    positions = {"cassie": cell_l(t, 33), "quad": cell_l(t, 66)}
    env = Environment.assumed(t)
    req = find_helper(t, ledge, "cassie", positions, env.passable)
    assert (req.helper, req.cell) == ("quad", cell_l(t, 33))  # the nearer of l33, l35
    with pytest.raises(NoResolver, match="no agent with 'sense' can reach"):
        find_helper(t, ledge, "cassie", positions, lambda a, c: c == positions[a.name])


def test_backtracking_never_takes_an_unsafe_action(tmp_path: Path) -> None:
    t = team("coop_case1")
    quad = t.agent("quad")
    made = synthesise(t, "quad", tmp_path, "quad_bt", patrol=quad.patrol,
                      state=AgentState(quad.start), assignable=Assignable((), True))
    planner = NavigationPlanner("quad", made.controller, {"quad.hold": False})
    for _ in range(4):
        view = planner.step()
    forbidden = view.action

    def is_safe(alt: AgentView) -> bool:
        return alt.action != forbidden

    new = planner.replan(is_safe, {"quad.hold": True})
    assert new is not None and new.action == "stop" and new.cell == view.cell
    plain = synthesise(t, "quad", tmp_path, "quad_plain", patrol=quad.patrol,
                       state=AgentState(quad.start))
    p2 = NavigationPlanner("quad", plain.controller, {})
    for _ in range(4):
        v2 = p2.step()
    assert p2.replan(lambda alt: False) is None and p2.halted  # nothing accepted: halt
    with pytest.raises(RuntimeError, match="out of step"):
        p2.step()
    assert v2.cell == view.cell


def test_cassie_keeps_a_belief_of_the_quadcopter() -> None:
    r = run("coop_case1")
    beliefs = [b for s in r.steps for b in s.beliefs]
    assert beliefs and all((b.viewer, b.other) == ("cassie", "quad") for b in beliefs)
    for s in r.steps:
        (b,) = s.beliefs
        assert s.agents["quad"].cell in b.cells  # the truth is always inside the belief
    assert any(not b.visible for b in beliefs) and any(b.visible for b in beliefs)


def test_runs_are_deterministic() -> None:
    a = coordinate(team("coop_case1"), 30)
    b = run("coop_case1")
    assert [s.agents for s in a.steps] == [s.agents for s in b.steps[:30]]


def test_cli_writes_log_and_pictures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "case1"
    assert cli(["coordinate", str(EXAMPLES / "coop_case1.stride"), "--out", str(out),
                "--steps", "24", "-q"]) == 0
    log = (out / "events.txt").read_text(encoding="utf-8")
    assert "quad in l46 finds door_8_3 at l47" in log and "cassie resolves door_8_3" in log
    data = json.loads((out / "run.json").read_text(encoding="utf-8"))
    assert len(data["steps"]) == 24 and data["agents"] == ["cassie", "quad"]
    assert len(list(out.glob("coop_case1_0*.png"))) == 24
    with Image.open(out / "coop_case1.gif") as gif:
        assert gif.n_frames == 24
    with Image.open(out / "coop_case1_story.png") as story:
        assert story.width > 3 * 13 * 40


def test_cli_refuses_a_lone_agent(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert cli(["coordinate", str(EXAMPLES / "first.stride"), "--out", str(tmp_path)]) == 2
    assert "coordination needs a team" in capsys.readouterr().err


def test_team_of_reports_with_diagnostics() -> None:
    with pytest.raises(StrideError, match="no world map|needs a world map"):
        team_of(parse_mission("mission m\nagent a : biped {\n  start (0, 0)\n}\n", "m.stride"))


def test_a_patrol_cut_off_by_what_sensing_finds_is_diagnosed() -> None:
    """Case study 3 with l43 found untraversable: Cassie's home is cut off, so restoring her
    patrol is unrealizable — said at her task line, not as a traceback."""
    path = EXAMPLES / "coop_case3.stride"
    text = path.read_text(encoding="utf-8").replace(
        "place homeC = l14\n", "place homeC = l14\nresolvable pit at l43 {\n  actually wall\n}\n")
    t = team_of(parse_mission(text, "cut.stride"))
    with pytest.raises(CoordinationError) as info:
        coordinate(t, HORIZON)
    (d,) = info.value.diagnostics
    assert re.match(r"cassie cannot be given Patrol\(l14, l70\) from l\d+: its game is "
                    r"unrealizable \(cells it must avoid now: l43\)$", d.message), d.message
    assert "l43" in d.message and d.span is not None and d.span.file == "cut.stride"
    assert d.span.line == next(i for i, ln in enumerate(text.splitlines(), 1)
                               if "task patrol homeC" in ln)


def test_cli_output_is_byte_identical(tmp_path: Path) -> None:
    outs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        assert cli(["coordinate", str(EXAMPLES / "coop_case1.stride"), "--out", str(out),
                    "--steps", "14", "-q"]) == 0
        outs.append(out)
    for name in ("events.txt", "run.json", "coop_case1.gif", "coop_case1_story.png",
                 "coop_case1_011.png"):
        assert (outs[0] / name).read_bytes() == (outs[1] / name).read_bytes(), name
    assert "nodes" in (outs[0] / "timings.txt").read_text(encoding="utf-8")


OTHER_MAPS = {
    # the authors' other Cooperation maps (benchmarks/thesis-specs/maps): a door between the
    # left room and the rest, met by the quadcopter; an uncertain doorway met by Cassie
    "flipped": ("#############\n    #...#.......#\n    #...#.......#\n    #...D...#...#\n"
                "    #...#.......#\n    #...#.......#\n    #############", "'D': door",
                "l66", "l70", "l14", "l24", "quad", 43),
    "q": ("#############\n    #.......#...#\n    #.......#...#\n    #...#...S...#\n"
          "    #.......#...#\n    #.......#...#\n    #############", "'S': uncertain",
          "l14", "l24", "l66", "l72", "cassie", 47),
}


@pytest.mark.parametrize("name", sorted(OTHER_MAPS))
def test_other_maps_of_the_authors(name: str) -> None:
    """Nothing above is specific to the three example files: on two more maps the obstacle is
    met, resolved by the agent with c_r, and both patrols go on."""
    rows, legend, home_c, away_c, home_q, away_q, blocked, at = OTHER_MAPS[name]
    text = (f'mission other_{name}\nworld w {{\n  map """\n    {rows}\n  """\n'
            f"  legend {{ {legend} }}\n}}\n"
            f"agent cassie : biped {{\n  start {home_c} heading east\n  no uturns\n"
            f"  capabilities push\n  task patrol {home_c}, {away_c}\n}}\n"
            f"agent quad : quadcopter {{\n  start {home_q}\n  capabilities fly, sense\n"
            f"  task patrol {home_q}, {away_q}\n}}\n")
    t = team_of(parse_mission(text, f"{name}.stride"))
    r = coordinate(t, HORIZON)
    ((agent, _, cell, _),) = events(r, "violation")
    assert (agent, cell) == (blocked, at)
    helper = "cassie" if blocked == "quad" else "quad"
    assert [a for a, _, _, _ in events(r, "resolved")] == [helper]
    done = last_step(r, "restored")
    assert fulfils_patrol(r, "quad", done + 1) and fulfils_patrol(r, "cassie", done + 1)
    assert cell_l(t, at) in r.cells(blocked)[done:]


def test_a_door_pushed_open_on_the_way_asks_nothing() -> None:
    """Cassie's own patrol crosses the door: she opens it in passing, so the quadcopter later
    flies through without a violation and nothing is resynthesised."""
    path = EXAMPLES / "coop_case1.stride"
    text = path.read_text(encoding="utf-8").replace("place awayC = l72", "place awayC = l50")
    text = text.replace("place homeC = l14", "place homeC = l33")  # Cassie gets there first
    r = coordinate(team_of(parse_mission(text, "passing.stride")), 40)
    assert not events(r, "violation") and len(events(r, "resynthesis")) == 1
    ((agent, obstacle, cell, text_),) = events(r, "resolved")
    assert (agent, obstacle, cell) == ("cassie", "door_8_3", 47) and "on its way" in text_
    t = r.team
    assert t.grid.cell_of(47) in r.cells("quad")  # the quadcopter flew through it later


def test_objective_stack_resolutions_out_of_order() -> None:
    """Algorithm 2's stack restores by obstacle: resolving the outer obstacle of a chain first
    keeps the current objectives, and the inner one's later pop restores those from before
    both violations."""
    from stride.compiler.abstractions.multiagent import Patrol
    from stride.runtime.coordination.tasks import Objective, ObjectiveStack

    def objectives(k: int) -> dict[str, Objective]:
        return {"a": Objective(Patrol((k, 0), (k, 1)))}

    stack = ObjectiveStack()
    stack.push(objectives(0), "outer")
    stack.push(objectives(1), "inner")
    assert stack.resolve("outer", objectives(2)) == objectives(2)
    assert len(stack) == 1
    assert stack.resolve("inner", objectives(2)) == objectives(0)
    assert len(stack) == 0
    stack.push(objectives(0), "outer")
    stack.push(objectives(1), "inner")
    assert stack.resolve("inner", objectives(2)) == objectives(1)
    assert stack.resolve("outer", objectives(1)) == objectives(0)
