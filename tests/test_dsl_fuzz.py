"""Property tests of the mission language: generated valid missions compile; random and mutated
text never produces a traceback, only a mission or diagnostics inside the file."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st
from stride.compiler.abstractions import lower
from stride.compiler.pipeline import check
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import Span, StrideError, render_all

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
TEXTS = {p.name: p.read_text(encoding="utf-8") for p in sorted(EXAMPLES.glob("*.stride"))}

# --------------------------------------------------------------------------------------------
# Valid missions


@dataclass
class Generated:
    text: str
    cols: int
    rows: int
    free: list[tuple[int, int]]


@st.composite
def valid_missions(draw: st.DrawFn) -> Generated:
    """A tiny world (≤ 6×5) of walls and free cells, places on free cells, at most one obstacle
    and one agent with a task — every part valid, written in randomly chosen notations."""
    cols = draw(st.integers(2, 6))
    rows = draw(st.integers(2, 5))
    cells = [(c, r) for r in range(rows) for c in range(cols)]
    walls = draw(st.sets(st.sampled_from(cells), max_size=len(cells) - 3))
    free = [c for c in cells if c not in walls]

    def ref(cell: tuple[int, int]) -> str:
        if draw(st.booleans()):
            return f"l{cell[1] * cols + cell[0]}"
        return f"({cell[0]}, {cell[1]})"

    rows_text = ["".join("#" if (c, r) in walls else "." for c in range(cols))
                 for r in range(rows)]
    lines = ["# generated", "mission gen", "", "world w {",
             draw(st.sampled_from(["  cell 2.7 m", "  cell 50 cm", "  cell 900 mm"])),
             '  map """', *(f"    {t}" for t in rows_text), '  """', "}"]
    start, *others = draw(st.permutations(free))
    places = draw(st.lists(st.sampled_from(free), min_size=2, max_size=3))
    for k, cell in enumerate(places):
        lines.append(f"place p{k} = {ref(cell)}")
    if others and draw(st.booleans()):
        lines += ["obstacle o {", f"  start {ref(others[0])}"]
        lines.append(f"  moves {draw(st.integers(0, 2))}")
        if draw(st.booleans()):
            lines.append("  avoids stopped robot")
        if draw(st.booleans()):
            lines.append(f"  eventually leaves beyond {draw(st.integers(0, 2))} cells")
        lines.append("}")
    heading = draw(st.sampled_from(["", " heading north", " heading east", " heading south",
                                    " heading west"]))
    lines += [draw(st.sampled_from(["agent r : biped {", "agent r : wheeled {",
                                    "agent r : quadcopter {"])),
              f"  start {ref(start)}{heading}"]
    if draw(st.booleans()):
        lines.append("  no uturns")
    names = [f"p{k}" for k in range(len(places))]
    task = draw(st.sampled_from(["visit", "patrol", "reach", "avoid"]))
    if task == "visit":
        lines.append("  task visit " + " then ".join(names) + " forever")
    elif task == "patrol":
        lines.append("  task patrol " + ", ".join(names))
    elif task == "reach":
        lines.append(f"  task reach {names[-1]}")
    else:
        far = [n for n, c in zip(names, places, strict=True) if c != start]
        lines.append(f"  task avoid {far[0]}" if far else "  task reach p0")
    if draw(st.booleans()):
        lines.append(f"  guarantee always r.cell' != {ref(draw(st.sampled_from(free)))}")
    lines.append("}")
    return Generated("\n".join(lines) + "\n", cols, rows, free)


@given(valid_missions())
def test_generated_valid_missions_compile(gen: Generated) -> None:
    mission = parse_mission(gen.text, "gen.stride")  # valid: no diagnostic allowed
    assert mission.grid is not None and (mission.grid.cols, mission.grid.rows) == (gen.cols,
                                                                                   gen.rows)
    game = lower(mission)
    assert game.var("r.x").owner == "sys"
    for _, _, c in game.conjuncts():
        assert c.span is not None and c.span.file == "gen.stride" and c.label
    try:
        result = check(game, strategy=False)
    except StrideError as err:  # the pipeline may refuse a game, but only with diagnostics
        assert err.diagnostics
        return
    assert isinstance(result.realizable, bool)


# --------------------------------------------------------------------------------------------
# Random and mutated text


def assert_inside(span: Span | None, text: str, file: str) -> None:
    assert span is not None and span.file == file
    lines = text.split("\n")
    assert 1 <= span.line <= len(lines), span
    assert 1 <= span.column <= len(lines[span.line - 1]) + 1, span
    assert (span.end_line, span.end_column) >= (span.line, span.column), span


def parse_or_diagnose(text: str, file: str = "fuzz.stride") -> None:
    """``parse_mission`` (and lowering) succeeds or raises StrideError whose every diagnostic
    and note lies inside the file; any other exception fails the test."""
    try:
        lower(parse_mission(text, file))
    except StrideError as err:
        assert err.diagnostics
        for d in err.diagnostics:
            assert_inside(d.span, text, file)
            for note in d.notes:
                if note.span is not None:
                    assert_inside(note.span, text, file)
        assert render_all(err.diagnostics).endswith("error" if len(err.diagnostics) == 1
                                                    else "errors")


@st.composite
def mutated(draw: st.DrawFn) -> str:
    text = TEXTS[draw(st.sampled_from(sorted(TEXTS)))]
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "truncate", "delete", "duplicate", "insert"]))
        if not text:
            break
        if op == "flip":
            data = bytearray(text.encode("utf-8"))
            i = draw(st.integers(0, len(data) - 1))
            data[i] ^= 1 << draw(st.integers(0, 7))
            text = data.decode("utf-8", errors="replace")
        elif op == "truncate":
            text = text[:draw(st.integers(0, len(text)))]
        elif op in ("delete", "duplicate"):
            marks = [i for i, ch in enumerate(text) if ch in "{}()\"'"]
            if marks:
                i = draw(st.sampled_from(marks))
                text = text[:i] + (text[i] * 2 if op == "duplicate" else "") + text[i + 1:]
        else:
            i = draw(st.integers(0, len(text)))
            piece = draw(st.text(st.sampled_from("{}()\"'#:;=,.-!&|<>\n x1l_é"), max_size=6))
            text = text[:i] + piece + text[i:]
    return text


@given(mutated())
def test_mutated_examples_never_raise_tracebacks(text: str) -> None:
    parse_or_diagnose(text)


@given(st.text(max_size=200))
def test_random_text_never_raises_tracebacks(text: str) -> None:
    parse_or_diagnose(text)


@pytest.mark.parametrize("name", sorted(TEXTS))
def test_every_truncation_of_an_example_is_diagnosed(name: str) -> None:
    text = TEXTS[name]
    for end in range(0, len(text), 7):
        parse_or_diagnose(text[:end])


@pytest.mark.parametrize("text", [
    "mission t\x0b\nworld w {\n  cell 2 m\n", "mission t\x0c\n\x0c\nagent r : biped {\n",
    "mission t\r\nworld w {\r\n", "mission t\u2028\nplace a = (1,\n", "\n\n\n", "  \x0b",
])
def test_odd_line_breaks_keep_spans_inside_the_file(text: str) -> None:
    parse_or_diagnose(text)
