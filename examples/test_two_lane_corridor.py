"""An example of a user's own property-based tests on a generated controller (stride.testing).

Run with ``.venv/bin/pytest examples/test_two_lane_corridor.py`` after ``make generated``.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from stride.runtime.controller import load

from stride import testing

HERE = Path(__file__).resolve().parent
CONTROLLER = HERE.parent / "generated" / "two_lane_corridor" / "two_lane_corridor.json"
SPEC = HERE / "two_lane_corridor.structuredslugs"

if not CONTROLLER.exists():
    pytest.skip("run `make generated` first", allow_module_level=True)

GAME = testing.game_of(SPEC)
INFO = load(CONTROLLER).info


@settings(max_examples=50, deadline=None)
@given(testing.runs(INFO, max_steps=40))
def test_every_allowed_run_is_safe(run: list[dict[str, object]]) -> None:
    testing.assert_safe(load(CONTROLLER), GAME, run)  # type: ignore[arg-type]


@settings(max_examples=50, deadline=None)
@given(testing.choices(max_len=6))
def test_fair_periodic_environments_meet_the_goals(pattern: list[int]) -> None:
    testing.assert_live(load(CONTROLLER), GAME, pattern)


@settings(max_examples=30, deadline=None)
@given(testing.runs(INFO, max_steps=40, violations=True))
def test_c_and_python_agree(run: list[dict[str, object]]) -> None:
    testing.assert_same_behaviour(load(CONTROLLER, "c"), load(CONTROLLER, "python"), run)
