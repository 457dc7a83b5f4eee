"""``gait middle|shortest`` in a keyframes block: which step length the action planner's
extracted controller prefers among its winning moves.  Parsed and checked by the DSL; the game
is the same either way (only the step variable's code order changes), and ``middle`` — the
default — makes the chapter 3 walks keep one step length on straight runs."""

from __future__ import annotations

import pytest
from stride.compiler.abstractions.action import action_spec, lower_action_mission
from stride.compiler.abstractions.action.lower import gait_order
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError
from test_locomotion_turn_start import small


def test_gait_parses_and_defaults_to_middle() -> None:
    assert parse_mission(small(), "m.stride").keyframes["kf"].library.gait == "middle"
    m = parse_mission(small("  gait shortest\n"), "m.stride")
    assert m.keyframes["kf"].library.gait == "shortest"
    assert action_spec(m).gait == "shortest"


def test_bad_or_repeated_gait_is_diagnosed_where_it_is_written() -> None:
    with pytest.raises(StrideError) as err:
        parse_mission(small("  gait fastest\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "'middle' or 'shortest'" in d.message
    assert d.span is not None and d.span.line == 16
    with pytest.raises(StrideError) as err:
        parse_mission(small("  gait middle\n  gait shortest\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "gait is given twice" in d.message and d.span is not None
    assert d.span.line == 17 and d.notes and d.notes[0].span.line == 16


def test_gait_order_starts_with_the_middle_step_length() -> None:
    steps = (("small1", 0.21), ("small2", 0.28), ("medium1", 0.31), ("medium2", 0.38),
             ("large1", 0.42), ("large2", 0.47))
    assert gait_order(steps) == ("medium2", "large1", "medium1", "large2", "small2", "small1")
    assert sorted(gait_order(steps)) == sorted(n for n, _ in steps)


def test_the_gait_changes_the_code_order_only() -> None:
    """Both gaits lower to games with the same conjuncts over the same variables; only the
    step variable's values are listed in another order."""
    a, _ = lower_action_mission(parse_mission(small(), "m.stride"))
    b, _ = lower_action_mission(parse_mission(small("  gait shortest\n"), "m.stride"))
    step_a = next(v for v in a.variables if v.name == "step")
    step_b = next(v for v in b.variables if v.name == "step")
    assert step_a.domain != step_b.domain
    assert sorted(step_a.domain.values()) == sorted(step_b.domain.values())
    assert [v.name for v in a.variables] == [v.name for v in b.variables]
    assert [(s, c.label) for s, _, c in a.conjuncts()] == [(s, c.label)
                                                           for s, _, c in b.conjuncts()]
    # the formulas themselves, value names and all (an IR dataclass' repr is its structure)
    assert [repr(c.formula) for _, _, c in a.conjuncts()] == [repr(c.formula)
                                                              for _, _, c in b.conjuncts()]
