"""``first_turn odd|any`` in a keyframes block (opt-in): the action planner starts the first
turn after a stand only after an odd number of straight steps.  Parsed and checked by the DSL;
with ``odd`` the game gains the counter ``since_stand`` and its rule, and every controller
extracted from it obeys the rule, checked here on the machine's own actions (an explicit count
along its edges, not the counter's values)."""

from __future__ import annotations

import pytest
from stride.compiler.abstractions.action import ORDERING, action_spec, lower_action_mission
from stride.compiler.emit import Provenance
from stride.compiler.emit.build import compile_game
from stride.compiler.machine import Machine
from stride.dsl.check import parse_mission
from stride.dsl.diagnostics import StrideError
from test_action_game import CERTIFIED
from test_locomotion_turn_start import small


def test_first_turn_parses_and_defaults_to_any() -> None:
    m = parse_mission(small(), "m.stride")
    assert m.keyframes["kf"].library.first_turn == "any"
    assert not action_spec(m).turn_parity
    m = parse_mission(small("  first_turn odd\n"), "m.stride")
    assert m.keyframes["kf"].library.first_turn == "odd" and action_spec(m).turn_parity
    game, _ = lower_action_mission(m)
    assert game.has_var("since_stand")
    assert not lower_action_mission(parse_mission(small(), "m.stride"))[0].has_var("since_stand")


def test_bad_or_repeated_first_turn_is_diagnosed_where_it_is_written() -> None:
    with pytest.raises(StrideError) as err:
        parse_mission(small("  first_turn even\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "'odd' or 'any'" in d.message and d.span is not None and d.span.line == 16
    with pytest.raises(StrideError) as err:
        parse_mission(small("  first_turn odd\n  first_turn any\n"), "m.stride")
    d = err.value.diagnostics[0]
    assert "first_turn is given twice" in d.message and d.span is not None
    assert d.span.line == 17 and d.notes and d.notes[0].span.line == 16


def first_turn_counts(machine: Machine) -> set[int]:
    """The numbers of straight steps (mod 2) after which the machine starts the first turn
    after a stand, over every reachable path (counted from its actions: the step and turn
    outputs of consecutive nodes)."""
    names = [v.name for v in machine.variables]
    step, turn = names.index("step"), names.index("turn")
    straight = machine.values[machine.initial[0]][turn]  # the robot starts with no turn

    def turning(n: int) -> bool:
        return machine.values[n][step] != "stand" and machine.values[n][turn] != straight

    seen: set[tuple[int, int | None]] = {(n, 0) for n in machine.initial}
    stack = list(seen)
    starts: set[int] = set()
    while stack:
        n, count = stack.pop()
        for _, m in machine.edges[n]:
            vals = machine.values[m]
            nxt: int | None
            if vals[step] == "stand":
                nxt = 0
            elif not turning(m):
                nxt = None if count is None else (count + 1) % 2
            else:
                if count is not None and not turning(n):
                    starts.add(count)
                nxt = None
            if (m, nxt) not in seen:
                seen.add((m, nxt))
                stack.append((m, nxt))
    return starts


def test_every_first_turn_after_a_stand_starts_after_an_odd_number_of_straight_steps() -> None:
    """The small world's controller with ``first_turn odd`` (certified against its game by
    compile_game) starts first turns only after an odd count; without the option the same
    world's controller starts some after an even one, so the rule changes the walks."""
    counts = {}
    for option in ("", "  first_turn odd\n"):
        text = CERTIFIED.replace("  b_safety 0.2 m\n", f"  b_safety 0.2 m\n{option}")
        game, _ = lower_action_mission(parse_mission(text, "m.stride"))
        comp = compile_game(game, "act", Provenance(source="m.stride"), ordering=ORDERING)
        assert comp.report.reachable == comp.machine.num_nodes
        counts[option] = first_turn_counts(comp.machine)
    assert counts["  first_turn odd\n"] == {1}
    assert 0 in counts[""]
