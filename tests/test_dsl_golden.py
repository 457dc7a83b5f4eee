"""Golden diagnostics: one mistake per snippet → the exact error lines (file:line:col and
message), and the notes and hints that say where the first site is or what was expected.

Error text is API (docs/language.md, "Diagnostics"): a change to a message must change this table.
Every case is parsed, checked and lowered, as ``stride check`` would; the count of error lines must
match too, so a mistake that starts a cascade of follow-up errors fails here.
"""

from __future__ import annotations

import re

import pytest
from stride.compiler.abstractions import lower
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
AGENT = "agent r : biped {\n  start (1, 1)\n  task reach (2, 2)\n}\n"


def m(body: str) -> str:
    """A mission whose body starts on line 11 (after the 7×4 map)."""
    return "mission t\n" + MAP + body


def world(lines: str) -> str:
    """A mission with its own world block (lines from line 3) and a valid agent after it."""
    return "mission t\nworld w {\n" + lines + "}\n" + AGENT


def agent(line: str) -> str:
    """A mission with one agent starting at (1, 1) whose third line (line 13) is ``line``."""
    return m("agent r : biped {\n  start (1, 1)\n  " + line + "\n}\n")


SMALL = '  map """\n  ####\n  #..#\n  #..#\n  ####\n  """\n'

CASES: list[tuple[str, str]] = [
    # ---- syntax (lark errors, converted in dsl/syntax.py) ----
    ("stray-character", m("place a = (1, 1) $\n" + AGENT)),
    ("stray-character-in-block", agent("start (1, 1) @")),
    ("stray-character-in-parentheses", m("place a = (1, ?\n" + AGENT)),
    ("unterminated-string", m('place a = "oops\n' + AGENT)),
    ("unclosed-brace", m("agent r : biped {\n  start (1, 1)\n")),
    ("stray-closing-brace", m(AGENT + "}\n")),
    ("unclosed-parenthesis", m("place a = (1, 1\n" + AGENT)),
    ("formula-missing-operand", agent("guarantee always r.x =")),
    ("formula-doubled-operator", agent("guarantee always r.x = = 1")),
    ("formula-unclosed-parenthesis", agent("guarantee always (r.x = 1")),
    ("formula-decimal", agent("guarantee always r.x = 1.5")),
    # ---- statement shapes (dsl/reader.py) ----
    ("unknown-top-level-statement", m("robot r {\n}\n" + AGENT)),
    ("unknown-agent-statement", agent("fly high")),
    ("formula-at-top-level", "mission t\nguarantee always eventually x\n" + MAP + AGENT),
    ("mission-without-name", "mission\n" + MAP + AGENT),
    ("trailing-word", "mission t u\n" + MAP + AGENT),
    ("agent-without-block", m("agent r : biped\n")),
    ("world-without-block", "mission t\nworld w\n" + "game g {\n  output y : bool\n}\n"),
    ("place-with-block", m("place a = (1, 1) {\n}\n" + AGENT)),
    ("place-without-equals", m("place a (1, 1)\n" + AGENT)),
    ("cell-with-decimal", m("place a = (1.5, 1)\n" + AGENT)),
    ("legend-char-unquoted", world(SMALL + "  legend { D: door }\n")),
    ("fine-grid-without-x", world(SMALL + "  fine 26 26\n")),
    ("unknown-task", agent("task fetch (2, 2)")),
    ("visit-without-forever", agent("task visit (1, 1) then (2, 2)")),
    ("patrol-one-place", agent("task patrol (1, 1)")),
    ("reach-two-places", agent("task reach (1, 1), (2, 2)")),
    ("obstacle-assumption-misspelt",
     m("obstacle o {\n  start (5, 2)\n  avoids moving robot\n}\n" + AGENT)),
    ("game-unknown-domain", "game g {\n  output y : int\n  guarantee always eventually y\n}\n"),
    ("game-unknown-statement", "game g {\n  output y : bool\n  var z\n}\n"),
    # ---- world, cells and names (dsl/check.py) ----
    ("wall-cell", m("place a = (3, 1)\n" + AGENT)),
    ("index-out-of-range", m("place a = l99\n" + AGENT)),
    ("coordinate-out-of-range", agent("task reach (9, 9)")),
    ("task-unknown-place", agent("task visit home then (2, 2) forever")),
    ("duplicate-place", m("place a = (1, 1)\nplace a = (2, 2)\n" + AGENT)),
    ("duplicate-name-across-kinds", m("obstacle r {\n  start (5, 2)\n}\n" + AGENT)),
    ("duplicate-mission-line", "mission t\nmission u\n" + MAP + AGENT),
    ("two-worlds", "mission t\n" + MAP + MAP + AGENT),
    ("unknown-legend-kind", world(SMALL + "  legend { 'D': portal }\n")),
    ("map-char-not-in-legend", world('  map """\n  ####\n  #.X#\n  #..#\n  ####\n  """\n')),
    ("ragged-map", world('  map """\n  ####\n  #..#\n  #.#\n  ####\n  """\n')),
    ("world-without-map",
     "mission t\nworld w {\n  cell 2.7 m\n}\ngame g {\n  output y : bool\n}\n"),
    ("cell-size-without-unit", world("  cell 2.7\n" + SMALL)),
    ("unknown-unit", world("  cell 2.7 furlong\n" + SMALL)),
    ("wrong-dimension", world("  cell 2.7 m/s\n" + SMALL)),
    ("stairs-height-wrong-dimension", world(SMALL + "  legend { 'S': stairs(up 0.2 deg) }\n")),
    ("fine-grid-empty", world(SMALL + "  fine 0 x 26\n")),
    ("place-named-by-place", m("place a = (1, 1)\nplace b = a\n" + AGENT)),
    ("unknown-agent-kind", m("agent r : tank {\n  start (1, 1)\n}\n")),
    ("unknown-heading", m("agent r : biped {\n  start (1, 1) heading up\n}\n")),
    ("unknown-capability", agent("capabilities push, teleport")),
    ("unknown-keyframes", agent("keyframes nope")),
    ("agent-without-start", m("agent r : biped {\n  task reach (2, 2)\n}\n")),
    ("avoid-start-cell", agent("task avoid (1, 1)")),
    ("agent-starts-on-obstacle", m("obstacle o {\n  start (1, 1)\n}\n" + AGENT)),
    ("obstacle-without-start", m("obstacle o {\n  moves 1\n}\n" + AGENT)),
    ("obstacle-on-wall", m("obstacle o {\n  start l0\n}\n" + AGENT)),
    ("obstacle-negative-moves", m("obstacle o {\n  start (5, 2)\n  moves -1\n}\n" + AGENT)),
    ("visible-range-zero", agent("sees 0 cells")),
    ("regions-overlap", m("regions {\n  r1 = (1, 1)..(3, 2)\n  r2 = (2, 2)..(5, 2)\n}\n" + AGENT)),
    ("regions-auto-zero", m("regions auto 0\n" + AGENT)),
    ("regions-miss-cells", m("regions {\n  r1 = (1, 1)..(3, 2)\n}\n" + AGENT)),
    ("resolvable-unknown-kind",
     m("resolvable d at (3, 1) {\n  blocks tank\n  resolved by push at (2, 1)\n}\n" + AGENT)),
    ("resolvable-unknown-capability",
     m("resolvable d at (3, 1) {\n  blocks biped\n  resolved by kick at (2, 1)\n}\n" + AGENT)),
    # ---- keyframe libraries ----
    ("keyframe-heading-bound", m("keyframes k {\n  heading left 30 deg, none 0 deg\n}\n" + AGENT)),
    ("keyframe-step-height-bound", m("keyframes k {\n  step_height up 2 m\n}\n" + AGENT)),
    ("keyframe-b-safety-bound", m("keyframes k {\n  b_safety 0.01 m\n}\n" + AGENT)),
    ("keyframe-empty-velocity-range", m("keyframes k {\n  v_apex 0.7 m/s .. 0.2 m/s\n}\n" + AGENT)),
    ("keyframe-wrong-unit", m("keyframes k {\n  h_apex 0.985 m/s\n}\n" + AGENT)),
    ("keyframe-missing-unit", m("keyframes k {\n  v_apex 0.2 .. 0.7 m/s\n}\n" + AGENT)),
    ("keyframe-unknown-parameter", m("keyframes k {\n  jump 1 m\n}\n" + AGENT)),
    ("keyframe-value-twice", m("keyframes k {\n  h_apex 1 m\n  h_apex 0.9 m\n}\n" + AGENT)),
    ("keyframe-library-twice",
     m("keyframes k {\n  h_apex 1 m\n}\nkeyframes k {\n  h_apex 1 m\n}\n" + AGENT)),
    ("keyframe-lateral-name", m("keyframes k {\n  lateral dy3 0.1 m\n}\n" + AGENT)),
    # ---- raw games and formulas ----
    ("game-duplicate-variable", "game g {\n  input x : bool\n  output x : bool\n}\n"),
    ("game-empty-range", "game g {\n  input x : 5..0\n  output y : bool\n}\n"),
    ("game-repeated-enum-literal", "game g {\n  output y : enum a, b, a\n}\n"),
    ("formula-unknown-name", "game g {\n  output y : bool\n  guarantee always eventually z\n}\n"),
    ("formula-type-mismatch",
     "game g {\n  input x : 0..3\n  output y : bool\n  guarantee always y = x + 1\n}\n"),
    ("formula-init-primed", "game g {\n  output y : bool\n  guarantee init y'\n}\n"),
    ("formula-assumption-on-output", agent("assume always r.action' = stop")),
    ("formula-without-temporal-word", agent("guarantee r.x = 1")),
    ("formula-not-an-enum-value", agent("guarantee always r.heading = up")),
    ("game-beside-agent", m(AGENT + "game g {\n  output y : bool\n}\n")),
    ("nothing-to-compile", "mission t\n" + MAP),
]


EXPECTED: dict[str, list[str]] = {
    "stray-character": [
        r"^m\.stride:11:18: error: unexpected character '\$'$",
        r"^  hint: expected one of: more of the statement \(a word, number, cell, string, ':',"
         r" '=' …\), '\{', end of line$",
    ],
    "stray-character-in-block": [
        r"^m\.stride:13:16: error: unexpected character '@'$",
        r"^  hint: expected one of: more of the statement \(a word, number, cell, string, ':',"
         r" '=' …\), '\{', '\}', end of line$",
    ],
    "stray-character-in-parentheses": [
        r"^m\.stride:11:15: error: unexpected character '\?'$",
        r"^  hint: expected one of: more of the statement \(a word, number, cell, string, ':',"
         r" '=' …\), '\)'$",
    ],
    "unterminated-string": [
        r"^m\.stride:11:11: error: unexpected character '\"'$",
        r"^  hint: strings are \"…\" on one line; a map is written \"\"\" … \"\"\"$",
    ],
    "unclosed-brace": [
        r"^m\.stride:12:14: error: unexpected end of file: the '\{' on line 11 is never closed$",
        r"^  note: m\.stride:11:17: the block opens here$",
        r"^  hint: add a '\}' where the block ends$",
    ],
    "stray-closing-brace": [
        r"^m\.stride:15:1: error: unexpected '\}': no block is open here$",
        r"^  hint: remove it, or look for a '\{' missing above$",
    ],
    "unclosed-parenthesis": [
        r"^m\.stride:11:16: error: unexpected end of line: the '\(' at column 11 is never closed$",
        r"^  note: m\.stride:11:11: the '\(' is here$",
        r"^  hint: add a '\)'; a statement and its parentheses end on one line$",
    ],
    "formula-missing-operand": [
        r"^m\.stride:13:25: error: unexpected end of line$",
        r"^  hint: expected an operand: a name, a number, true, false, next\(x\) or '\('$",
    ],
    "formula-doubled-operator": [
        r"^m\.stride:13:26: error: unexpected '='$",
        r"^  hint: expected an operand: a name, a number, true, false, next\(x\) or '\('$",
    ],
    "formula-unclosed-parenthesis": [
        r"^m\.stride:13:28: error: unexpected end of line: the '\(' at column 20 is never closed$",
        r"^  note: m\.stride:13:20: the '\(' is here$",
        r"^  hint: add a '\)'; a statement and its parentheses end on one line$",
    ],
    "formula-decimal": [
        r"^m\.stride:13:26: error: '1\.5' is not an integer; formulas use integers only$",
    ],
    "unknown-top-level-statement": [
        r"^m\.stride:11:1: error: unknown statement 'robot' in a mission$",
    ],
    "unknown-agent-statement": [
        r"^m\.stride:13:3: error: unknown statement 'fly' in an agent$",
    ],
    "formula-at-top-level": [
        r"^m\.stride:2:1: error: 'guarantee' formulas are not allowed in the mission's top level$",
    ],
    "mission-without-name": [
        r"^m\.stride:1:8: error: expected the mission's name at the end of the statement$",
    ],
    "trailing-word": [
        r"^m\.stride:1:11: error: unexpected 'u' at the end of the statement$",
    ],
    "agent-without-block": [
        r"^m\.stride:11:1: error: 'agent' needs a \{ … \} block with start, task, … lines$",
    ],
    "world-without-block": [
        r"^m\.stride:2:1: error: 'world' needs a \{ … \} block with cell, map, legend and fine"
         r" lines$",
    ],
    "place-with-block": [
        r"^m\.stride:11:1: error: 'place' takes no \{ … \} block$",
    ],
    "place-without-equals": [
        r"^m\.stride:11:9: error: expected '=', found '\(1, 1\)'$",
    ],
    "cell-with-decimal": [
        r"^m\.stride:11:11: error: expected a cell: l<index>, \(col, row\) or a place name, found"
         r" '\(1\.5, 1\)'$",
    ],
    "legend-char-unquoted": [
        r"^m\.stride:9:12: error: expected a map character in quotes, such as '#', found 'D'$",
    ],
    "fine-grid-without-x": [
        r"^m\.stride:9:11: error: expected 'x', found '26'$",
    ],
    "unknown-task": [
        r"^m\.stride:13:8: error: expected one of 'visit', 'patrol', 'reach', 'avoid', found"
         r" 'fetch'$",
    ],
    "visit-without-forever": [
        r"^m\.stride:13:32: error: expected 'forever' at the end of the statement$",
    ],
    "patrol-one-place": [
        r"^m\.stride:13:3: error: 'patrol' needs at least two places$",
    ],
    "reach-two-places": [
        r"^m\.stride:13:22: error: 'reach' takes one place$",
    ],
    "obstacle-assumption-misspelt": [
        r"^m\.stride:13:10: error: expected 'stopped', found 'moving'$",
    ],
    "game-unknown-domain": [
        r"^m\.stride:2:14: error: expected a domain: bool, lo\.\.hi or enum a, b, c, found 'int'$",
    ],
    "game-unknown-statement": [
        r"^m\.stride:3:3: error: unknown statement 'var' in a game$",
    ],
    "wall-cell": [
        r"^m\.stride:11:11: error: place 'a' \(3, 1\) = l10 is a wall$",
        r"^  note: m\.stride:6:5: map around it \(@ marks the cell\): row 0: ####### \| row 1:"
         r" #\.\.@\.\.# \| row 2: #\.\.\.\.\.# \| row 3: #######$",
    ],
    "index-out-of-range": [
        r"^m\.stride:11:11: error: cell l99 is outside the 7×4 map$",
    ],
    "coordinate-out-of-range": [
        r"^m\.stride:13:14: error: cell \(9, 9\) is outside the 7×4 map$",
    ],
    "task-unknown-place": [
        r"^m\.stride:13:14: error: unknown place 'home'$",
    ],
    "duplicate-place": [
        r"^m\.stride:12:7: error: place 'a' is declared twice$",
        r"^  note: m\.stride:11:1: first declared here$",
    ],
    "duplicate-name-across-kinds": [
        r"^m\.stride:14:7: error: 'r' is declared twice$",
        r"^  note: m\.stride:11:10: first declared here as obstacle$",
    ],
    "duplicate-mission-line": [
        r"^m\.stride:2:1: error: a file holds one 'mission' line$",
        r"^  note: m\.stride:1:1: the first is here$",
    ],
    "two-worlds": [
        r"^m\.stride:11:1: error: a mission has one world$",
        r"^  note: m\.stride:2:1: the first world is here$",
    ],
    "unknown-legend-kind": [
        r"^m\.stride:9:17: error: unknown cell kind 'portal'$",
    ],
    "map-char-not-in-legend": [
        r"^m\.stride:5:5: error: map character 'X' is not in the legend$",
    ],
    "ragged-map": [
        r"^m\.stride:6:3: error: map row 2 has 3 cells, row 0 has 4$",
    ],
    "world-without-map": [
        r"^m\.stride:2:1: error: world 'w' has no map$",
    ],
    "cell-size-without-unit": [
        r"^m\.stride:3:8: error: the cell size needs a unit$",
    ],
    "unknown-unit": [
        r"^m\.stride:3:8: error: unknown unit 'furlong'$",
    ],
    "wrong-dimension": [
        r"^m\.stride:3:8: error: the cell size is a length, but 'm/s' is a unit of speed$",
    ],
    "stairs-height-wrong-dimension": [
        r"^m\.stride:9:27: error: a stairs height is a length, but 'deg' is a unit of angle$",
    ],
    "fine-grid-empty": [
        r"^m\.stride:9:8: error: the fine grid needs a positive size, not 0 x 26$",
    ],
    "place-named-by-place": [
        r"^m\.stride:12:11: error: a place is a cell: l<index> or \(col, row\)$",
    ],
    "unknown-agent-kind": [
        r"^m\.stride:11:11: error: unknown agent kind 'tank'$",
    ],
    "unknown-heading": [
        r"^m\.stride:12:24: error: unknown heading 'up'$",
    ],
    "unknown-capability": [
        r"^m\.stride:13:22: error: unknown capability 'teleport'$",
    ],
    "unknown-keyframes": [
        r"^m\.stride:13:13: error: unknown keyframes 'nope'$",
    ],
    "agent-without-start": [
        r"^m\.stride:11:1: error: agent 'r' has no start cell$",
    ],
    "avoid-start-cell": [
        r"^m\.stride:13:3: error: agent 'r' starts in a cell it must avoid$",
        r"^  note: m\.stride:12:9: the start is here$",
    ],
    "agent-starts-on-obstacle": [
        r"^m\.stride:15:9: error: agent 'r' starts on obstacle 'o'$",
        r"^  note: m\.stride:11:1: the obstacle starts here$",
    ],
    "obstacle-without-start": [
        r"^m\.stride:11:1: error: obstacle 'o' has no start cell$",
    ],
    "obstacle-on-wall": [
        r"^m\.stride:12:9: error: the start of obstacle 'o' \(0, 0\) = l0 is a wall$",
        r"^  note: m\.stride:5:5: map around it \(@ marks the cell\): row 0: @#### \| row 1:"
         r" #\.\.#\. \| row 2: #\.\.\.\.$",
    ],
    "obstacle-negative-moves": [
        r"^m\.stride:13:3: error: an obstacle moves 0 or more cells per turn, not -1$",
    ],
    "visible-range-zero": [
        r"^m\.stride:13:3: error: the visible range is at least 1 cell, not 0$",
    ],
    "regions-overlap": [
        r"^m\.stride:13:3: error: region 'r2' overlaps region 'r1' at \(3, 2\) = l17$",
    ],
    "regions-auto-zero": [
        r"^m\.stride:11:1: error: 'regions auto' needs at least one region, not 0$",
    ],
    "regions-miss-cells": [
        r"^m\.stride:11:1: error: the belief regions miss \d+ free cells: \(4, 1\) = l11, ",
    ],
    "resolvable-unknown-kind": [
        r"^m\.stride:12:10: error: unknown agent kind 'tank'$",
    ],
    "resolvable-unknown-capability": [
        r"^m\.stride:13:15: error: unknown capability 'kick'$",
    ],
    "keyframe-heading-bound": [
        r"^m\.stride:12:11: error: heading change left = 30° exceeds the bound Δθ ≤ 24\.36° of"
         r" Theorem 2\.1\.2$",
    ],
    "keyframe-step-height-bound": [
        r"^m\.stride:12:15: error: step height up = 2\.0 m must be finite and smaller in"
         r" magnitude than h_apex = 0\.985 m$",
    ],
    "keyframe-b-safety-bound": [
        r"^m\.stride:12:12: error: desired foot-to-waypoint distance \|Δy1,d\| \+ \|Δy2,d\| ="
         r" 0\.140 m exceeds b_safety = 0\.010 m \(Definition 2\.1\.3\)$",
        r"^m\.stride:12:12: error: desired foot-to-waypoint distance \|Δy1,d\| \+ \|Δy2,d\| ="
         r" 0\.240 m exceeds b_safety = 0\.010 m \(Definition 2\.1\.3\)$",
    ],
    "keyframe-empty-velocity-range": [
        r"^m\.stride:12:21: error: v_apex range is empty: v_apex,max = 0\.2 m/s < v_apex,min ="
         r" 0\.7 m/s$",
    ],
    "keyframe-wrong-unit": [
        r"^m\.stride:12:10: error: h_apex is a length, but 'm/s' is a unit of speed$",
    ],
    "keyframe-missing-unit": [
        r"^m\.stride:12:10: error: the lowest v_apex needs a unit$",
    ],
    "keyframe-unknown-parameter": [
        r"^m\.stride:12:3: error: unknown statement 'jump' in a keyframes block$",
    ],
    "keyframe-value-twice": [
        r"^m\.stride:13:10: error: h_apex is given twice$",
        r"^  note: m\.stride:12:10: first given here$",
    ],
    "keyframe-library-twice": [
        r"^m\.stride:14:11: error: keyframes 'k' is declared twice$",
        r"^  note: m\.stride:11:11: first declared here$",
    ],
    "keyframe-lateral-name": [
        r"^m\.stride:12:11: error: expected 'dy1' or 'dy2', found 'dy3'$",
    ],
    "game-duplicate-variable": [
        r"^m\.stride:3:10: error: variable 'x' is declared twice$",
        r"^  note: m\.stride:2:3: first declared here$",
    ],
    "game-empty-range": [
        r"^m\.stride:2:13: error: empty range 5\.\.0$",
    ],
    "game-repeated-enum-literal": [
        r"^m\.stride:2:14: error: enumeration literal 'a' is repeated$",
    ],
    "formula-unknown-name": [
        r"^m\.stride:3:31: error: unknown name 'z'$",
    ],
    "formula-type-mismatch": [
        r"^m\.stride:4:20: error: cannot compare a condition with a number$",
    ],
    "formula-init-primed": [
        r"^m\.stride:3:3: error: an init formula cannot mention next values$",
    ],
    "formula-assumption-on-output": [
        r"^m\.stride:13:3: error: an assumption cannot constrain the next value of the system's"
         r" r\.action$",
    ],
    "formula-without-temporal-word": [
        r"^m\.stride:13:3: error: 'guarantee' needs 'init', 'always' or 'always eventually'$",
    ],
    "formula-not-an-enum-value": [
        r"^m\.stride:13:32: error: 'up' is not a value of this variable$",
    ],
    "game-beside-agent": [
        r"^m\.stride:15:1: error: a mission with an agent cannot also hold a game block yet$",
        r"^  note: m\.stride:11:1: the agent is here$",
    ],
    "nothing-to-compile": [
        r"^m\.stride:1:1: error: the mission has no agent and no game$",
    ],
}


ERROR_LINE = re.compile(r"^m\.stride:\d+:\d+: error: (.*)$")


def rendered(source: str) -> str:
    with pytest.raises(StrideError) as info:
        lower(parse_mission(source, "m.stride"))
    for d in info.value.diagnostics:
        assert d.span is not None and d.span.file == "m.stride"
        assert 1 <= d.span.line <= source.count("\n") + 1
    return render_all(info.value.diagnostics)


@pytest.mark.parametrize(("name", "source"), CASES, ids=[c[0] for c in CASES])
def test_golden_diagnostic(name: str, source: str) -> None:
    text = rendered(source)
    found = [ln for ln in text.splitlines() if ERROR_LINE.match(ln)]
    wanted = [p for p in EXPECTED[name] if p.startswith("^m")]
    assert len(found) == len(wanted), text
    for pattern, line in zip(wanted, found, strict=True):
        assert re.match(pattern, line), f"{pattern}\n{text}"
    for pattern in EXPECTED[name]:
        if not pattern.startswith("^m"):
            assert re.search(pattern, text, re.M), f"{pattern}\n{text}"
    plural = "s" if len(wanted) != 1 else ""
    assert text.endswith(f"\n{len(wanted)} error{plural}")


def test_golden_set_covers_many_distinct_mistakes() -> None:
    assert [c[0] for c in CASES] == list(EXPECTED)
    messages = set()
    for patterns in EXPECTED.values():
        m = re.match(r"\^m\\\.stride:\d+:\d+: error: (.*)", patterns[0])
        assert m is not None
        messages.add(re.sub(r"'[^']*'|\d+", "_", m.group(1)))
    assert len(messages) >= 60, sorted(messages)


def test_several_mistakes_reported_in_one_run_sorted_by_position() -> None:
    source = m("keyframes k {\n  h_apex 1 m/s\n}\n"           # 11–13: wrong dimension (12)
               "agent r : biped {\n"                          # 14
               "  start (1, 1) heading up\n"                  # 15: unknown heading
               "  capabilities teleport\n"                    # 16: unknown capability
               "  task fetch a\n"                             # 17: malformed task (reader)
               "}\n"
               "place a = (1, 1)\nplace a = (3, 1)\n")        # 19–20: duplicate (20)
    found = [ln for ln in rendered(source).splitlines() if ERROR_LINE.match(ln)]
    assert [re.sub(r": error: .*", "", ln) for ln in found] == [
        "m.stride:12:10", "m.stride:15:24", "m.stride:16:16", "m.stride:17:8", "m.stride:20:7"]
    assert re.match(r"^m\.stride:12:10: error: h_apex is a length, but 'm/s'", found[0])
    assert re.match(r"^m\.stride:15:24: error: unknown heading 'up'$", found[1])
    assert re.match(r"^m\.stride:16:16: error: unknown capability 'teleport'$", found[2])
    assert re.match(r"^m\.stride:17:8: error: expected one of 'visit', 'patrol'", found[3])
    assert re.match(r"^m\.stride:20:7: error: place 'a' is declared twice$", found[4])


def test_several_syntax_errors_reported_in_one_run_sorted_by_position() -> None:
    source = ("mission t\n"
              "place a = (1, 1) $\n"
              "agent r : biped {\n"
              "  start (1 1\n"
              "  guarantee always r.x = = 1\n"
              "}\n"
              "place c = l3 }\n")
    text = rendered(source)
    found = [ln for ln in text.splitlines() if ERROR_LINE.match(ln)]
    assert found == [
        "m.stride:2:18: error: unexpected character '$'",
        "m.stride:4:13: error: unexpected end of line: the '(' at column 9 is never closed",
        "m.stride:5:26: error: unexpected '='",
        "m.stride:7:14: error: unexpected '}': no block is open here",
    ], text
