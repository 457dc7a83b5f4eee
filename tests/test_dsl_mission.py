"""Mission language: parsing, checking, diagnostics (text pinned with anchored regexes)."""

from __future__ import annotations

import random
import re

import pytest
from stride.compiler.abstractions import lower
from stride.compiler.ir import Section
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError, render_all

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


def mission(body: str, name: str = "t") -> str:
    return f"mission {name}\n{MAP}{body}"


def errors(text: str, file: str = "m.stride") -> str:
    with pytest.raises(StrideError) as info:
        lower(parse_mission(text, file))
    return render_all(info.value.diagnostics)


GOOD = mission("""place a = (1, 1)
place b = l12
obstacle o {
  start (5, 2)
  moves 1
  avoids stopped robot
  eventually leaves beyond 1 cells
}
agent r : biped {
  start a heading east
  task visit a then b forever
  guarantee always r.cell' != (3, 2)
}
""")


def test_good_mission_lowers_with_spans_and_labels() -> None:
    game = lower(parse_mission(GOOD, "good.stride"))
    names = {v.name: v.owner for v in game.variables}
    assert names == {"r.x": "sys", "r.y": "sys", "r.heading": "sys", "r.action": "sys",
                     "o.x": "env", "o.y": "env", "r.visit0": "sys"}
    for section, _, c in game.conjuncts():
        assert c.span is not None and c.span.file == "good.stride", (section, c.label)
        assert c.label
    live = game.section(Section.SYS_LIVENESS)
    assert [c.label for c in live] == ["r visits a then b in order, infinitely often"]
    assert live[0].span.line == 21
    user = [c for c in game.sys_safety if c.label.startswith("guarantee always")]
    assert len(user) == 1 and user[0].span.line == 22


def test_cell_index_in_reading_order() -> None:
    m = parse_mission(GOOD, "good.stride")
    assert m.places["b"].cell == (5, 1)
    assert m.grid is not None and m.grid.index((5, 1)) == 12


def test_wall_cell_is_rejected_with_map_excerpt() -> None:
    text = errors(mission("place a = (3, 1)\nagent r : biped {\n  start a\n}\n"))
    assert re.search(r"^m\.stride:11:11: error: place 'a' \(3, 1\) = l10 is a wall$", text,
                     re.M), text
    assert "@" in text and "hint: choose a free cell" in text


def test_out_of_range_and_unknown_place_reported_together_in_order() -> None:
    text = errors(mission("place a = l99\nagent r : biped {\n  start nowhere\n"
                          "  task reach (9, 9)\n}\n"))
    lines = [ln for ln in text.splitlines() if ": error: " in ln]
    assert re.match(r"^m\.stride:11:11: error: cell l99 is outside the 7×4 map$", lines[0])
    assert re.match(r"^m\.stride:13:9: error: unknown place 'nowhere'$", lines[1])
    assert re.match(r"^m\.stride:14:14: error: cell \(9, 9\) is outside the 7×4 map$", lines[2])
    assert text.endswith("3 errors")


def test_unit_of_wrong_dimension() -> None:
    text = errors("mission t\nworld w {\n  cell 2.7 m/s\n  map \"\"\"\n  #.#\n  \"\"\"\n}\n"
                  "game g {\n  output y : bool\n  guarantee always eventually y\n}\n")
    assert re.search(r"^m\.stride:3:8: error: the cell size is a length, but 'm/s' is a unit "
                     r"of speed$", text, re.M), text
    assert "use one of m, cm, mm" in text


def test_syntax_errors_several_per_run() -> None:
    text = errors("mission t\nplace a = (1, 1) $\nplace b = (1, 1) @\n")
    assert re.search(r"^m\.stride:2:18: error: unexpected character '\$'$", text, re.M), text
    assert re.search(r"^m\.stride:3:18: error: unexpected character '@'$", text, re.M), text


def test_unknown_statement_names_valid_ones() -> None:
    text = errors(mission("agent r : biped {\n  start (1, 1)\n  fly high\n}\n"))
    assert re.search(r"^m\.stride:13:3: error: unknown statement 'fly' in an agent$", text, re.M)
    assert "valid here: start, sees, capabilities" in text


def test_belief_constructs_are_lowered_to_the_belief_game() -> None:
    text = mission("regions auto 6\nobstacle o {\n  start (5, 2)\n}\nagent r : biped {\n"
                   "  start (1, 1)\n  sees 2 cells, blocked by wall\n"
                   "  task patrol (1, 1), (5, 2)\n}\n")
    names = {v.name for v in lower(parse_mission(text, "m.stride")).variables}
    assert {"o.seen", "belief.r0", "belief.r5"} <= names
    text = errors(mission("regions auto 6\nagent r : biped {\n  start (1, 1)\n"
                          "  task patrol (1, 1), (5, 2)\n}\n"))
    assert re.search(r"^m\.stride:11:1: error: belief regions need partial observability",
                     text, re.M), text


def test_keyframe_heading_beyond_theorem_bound() -> None:
    text = errors(mission("keyframes k {\n  heading left 30 deg, none 0 deg\n}\n"
                          "agent r : biped {\n  start (1, 1)\n  keyframes k\n}\n"))
    assert re.search(r"^m\.stride:12:11: error: heading change left = 30° exceeds the bound "
                     r"Δθ ≤ 24\.\d\d° of Theorem 2\.1\.2$", text, re.M), text
    assert re.search(r"^  hint: the bound holds for ω = 3\.16 rad/s, Δy = 0\.14 m", text, re.M)


def test_formula_type_errors() -> None:
    text = errors(mission("agent r : biped {\n  start (1, 1)\n"
                          "  guarantee always r.heading = up\n"
                          "  assume always r.action' = stop\n}\n"))
    assert re.search(r"^m\.stride:13:32: error: 'up' is not a value of this variable$", text,
                     re.M), text
    assert "its values: north, east, south, west" in text
    assert re.search(r"^m\.stride:14:3: error: an assumption cannot constrain the next value "
                     r"of the system's r\.action$", text, re.M), text


def test_raw_game_sections() -> None:
    text = ("game counter {\n  input x : 0..5\n  output y : bool\n  assume init x = 0\n"
            "  assume always (x' = x | x' = x + 1 | x' = 0)\n  assume always eventually x = 5\n"
            "  guarantee init !y\n  guarantee always (y' <-> x' = 5)\n"
            "  guarantee always eventually y\n}\n")
    game = lower(parse_mission(text, "g.stride"))
    assert [len(game.section(s)) for s in Section] == [1, 1, 1, 1, 1, 1]
    assert game.var("x").owner == "env" and game.var("y").owner == "sys"


@pytest.mark.parametrize("seed", range(30))
def test_mutated_text_never_crashes(seed: int) -> None:
    rng = random.Random(seed)
    chars = list(GOOD)
    for _ in range(rng.randint(1, 6)):
        i = rng.randrange(len(chars))
        op = rng.random()
        if op < 0.4:
            del chars[i]
        elif op < 0.8:
            chars.insert(i, rng.choice("(){}=,.'\"#:;x1 \n-!&|"))
        else:
            chars[i] = rng.choice("abc0)( \n")
    text = "".join(chars)
    try:
        lower(parse_mission(text, "mut.stride"))
    except StrideError as err:
        rendered = render_all(err.diagnostics)
        assert "error" in rendered
        for d in err.diagnostics:
            assert d.span is not None and d.span.file == "mut.stride"


def test_thousand_line_mission_parses_and_checks() -> None:
    """A 1,000-line mission parses and checks completely (its speed, < 0.5 s, is measured by
    benchmarks/mission_language.py, not here: timed tests fail on a busy machine)."""
    free = [i for i in range(7 * 4) if MAP.split('"""')[1].split()[i // 7][i % 7] == "."]
    places = [f"place q{k} = l{free[k % len(free)]}" for k in range(400)]
    guarantees = [f"  guarantee always r.cell' != q{k} | o.x + {k % 3} > 1" for k in range(577)]
    text = (GOOD.replace("agent r : biped {\n", "agent r : biped {\n" + "\n".join(guarantees)
                         + "\n") + "\n".join(places) + "\n")
    assert 1000 <= text.count("\n") < 1010
    m = parse_mission(text, "big.stride")
    assert len(m.places) == 402 and len(m.agents[0].formulas) == 578


def test_cell_index_in_formulas_and_gravity_unit() -> None:
    body = ("keyframes k {\n  g 9.81 m/s2\n}\n"
            "agent r : wheeled {\n  start (1, 1)\n  keyframes k\n"
            "  guarantee always r.cell' != l12\n}\n")
    game = lower(parse_mission(mission(body), "f.stride"))
    user = [c for c in game.sys_safety if c.label.startswith("guarantee always")]
    assert len(user) == 1 and user[0].span.line == 17
    text = errors(mission(body.replace("l12", "l28")))
    assert re.search(r"^m\.stride:17:31: error: cell l28 is outside the 7×4 map$", text, re.M), text


def test_ground_is_read_as_wheeled_for_agents_and_blocks() -> None:
    """``ground`` is the older name of ``wheeled``: an agent written either way is blocked by
    a resolvable that lists either name (eq. 4.3 looks at one kind, not two spellings)."""
    m = parse_mission(GOOD.replace("agent r : biped", "agent r : ground"), "g.stride")
    assert m.agents[0].kind == "wheeled"
    text = GOOD.replace("agent r : biped", "agent r : wheeled") + (
        "resolvable box at (1, 2) {\n  blocks ground\n  resolved by push at (1, 1)\n}\n")
    m = parse_mission(text, "g.stride")
    assert [r.blocks for r in m.resolvables] == [("wheeled",)]
