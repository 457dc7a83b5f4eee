"""``turn_start away|both`` in a keyframes block (thesis §3.3, eqs. 3.1–3.2): parsed and checked
by the DSL, honoured by the action planner's lowering (a turn at a cardinal heading never starts
toward the stance foot), and suggested by a warning when the library's own turning-sequence
check (``LibraryReport.turns``) finds turns toward the stance foot unwalkable."""

from __future__ import annotations

import warnings
from pathlib import Path

import pytest
from stride.compiler.abstractions.action import lower_action_mission
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError, StrideWarning
from test_action_game import MISSION as SMALL
from test_action_game import rho

ROOT = Path(__file__).resolve().parent.parent
CH3 = (ROOT / "examples" / "ch3_pick_and_place.stride").read_text()


def small(extra: str = "") -> str:
    text = SMALL.format(n=12, cell=1.2, uturns="no uturns")
    return text.replace("  b_safety 0.2 m\n", f"  b_safety 0.2 m\n{extra}")


def stride_warnings(text: str, path: str = "m.stride") -> list[StrideWarning]:
    with warnings.catch_warnings(record=True) as got:
        warnings.simplefilter("always")
        parse_mission(text, path)
    return [w.message for w in got if isinstance(w.message, StrideWarning)]


def test_turn_start_parses_and_defaults_to_both() -> None:
    assert parse_mission(small(), "m.stride").keyframes["kf"].library.turn_start == "both"
    m = parse_mission(small("  turn_start away\n"), "m.stride")
    assert m.keyframes["kf"].library.turn_start == "away"
    m = parse_mission(small("  turn_start both\n"), "m.stride")
    assert m.keyframes["kf"].library.turn_start == "both"


def test_bad_turn_start_is_diagnosed_where_it_is_written() -> None:
    with pytest.raises(StrideError) as err:
        parse_mission(small("  turn_start sideways\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "'away' or 'both'" in d.message
    assert d.span is not None and d.span.line == 16
    with pytest.raises(StrideError) as err:
        parse_mission(small("  turn_start away\n  turn_start both\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "turn_start is given twice" in d.message and d.span is not None
    assert d.span.line == 17 and d.notes and d.notes[0].span.line == 16


# a transition of the small world's action game: east (heading 4) at a cardinal heading, the
# next stance foot and the first step of a turn chosen by the cases below
BASE = {"x": 6, "y": 6, "heading": 4, "stance": "left", "t_nd": "nominal", "lateral": "none",
        "req": "east", "prev": "east", "step": "s1", "turn": "none", "dz": "flat",
        "wrap_x": "none", "wrap_y": "none"}


def first_steps(text: str) -> dict[tuple[str, str], set[str]]:
    """(turn, stance′) → the step lengths a turn may start with from BASE."""
    game, spec = lower_action_mission(parse_mission(text, "m.stride"))
    out: dict[tuple[str, str], set[str]] = {}
    for turn in ("left", "right"):
        for stance in ("left", "right"):
            out[(turn, stance)] = {
                s for s, _ in spec.steps
                if rho(game.sys_safety, BASE, dict(BASE, x=8, turn=turn, stance=stance, step=s))}
    return out


def test_lowering_forbids_the_toward_start_only_with_turn_start_away() -> None:
    both = first_steps(small())
    # eq. 3.1 (away from the stance foot: a right turn standing on the left foot) -> m2 (4th);
    # eq. 3.2 (toward it: a left turn on the left foot) -> s2 (2nd shortest)
    assert both == {("right", "left"): {"m2"}, ("left", "right"): {"m2"},
                    ("left", "left"): {"s2"}, ("right", "right"): {"s2"}}
    away = first_steps(small("  turn_start away\n"))
    assert away == {("right", "left"): {"m2"}, ("left", "right"): {"m2"},
                    ("left", "left"): set(), ("right", "right"): set()}
    # straight steps are untouched
    game, _ = lower_action_mission(parse_mission(small("  turn_start away\n"), "m.stride"))
    assert rho(game.sys_safety, BASE, dict(BASE, x=8, stance="left", step="m1"))


def test_warning_when_turns_toward_the_stance_foot_cannot_be_walked() -> None:
    without = CH3.replace("  turn_start away", "")
    assert "turn_start" not in without
    got = stride_warnings(without, "ch3.stride")
    toward = [w for w in got if "toward the stance foot" in str(w)]
    assert len(toward) == 1
    d = toward[0].diagnostic
    assert d.span is not None and d.span.line == CH3.splitlines().index(
        "keyframes table_3_2 {") + 1
    assert d.hint is not None and "turn_start away" in d.hint
    assert not [w for w in stride_warnings(CH3, "ch3.stride") if "stance foot" in str(w)]
    # said explicitly, 'both' keeps the warning, now at the statement
    both = stride_warnings(CH3.replace("turn_start away", "turn_start both"), "ch3.stride")
    assert [w.diagnostic.span.column for w in both
            if "toward" in str(w) and w.diagnostic.span is not None] == [14]
