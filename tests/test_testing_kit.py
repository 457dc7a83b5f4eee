"""stride.testing: its strategies draw allowed runs, its assertions catch broken controllers."""

from __future__ import annotations

from pathlib import Path

import pytest
from emit_helpers import compiled, written
from hypothesis import given, settings
from stride.runtime.controller import load

from stride import testing


@pytest.fixture(scope="module")
def mixed(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return written("mixed", tmp_path_factory.mktemp("kit"))


def test_runs_are_allowed_and_controllers_pass(mixed: Path) -> None:
    game = compiled("mixed").game
    info = load(mixed).info

    @settings(max_examples=30, deadline=None)
    @given(testing.runs(info, max_steps=20), testing.choices())
    def prop(run, pattern):  # type: ignore[no-untyped-def]
        testing.assert_safe(load(mixed), game, run)
        testing.assert_live(load(mixed), game, pattern)

    prop()


def test_assert_safe_catches_a_wrong_answer(mixed: Path) -> None:
    game = compiled("mixed").game
    ctrl = load(mixed)
    module = ctrl.backend.module  # type: ignore[attr-defined]
    # corrupt the Python tables: every node answers with output code 0 (heading north, trim -2)
    module.NODE_OUTPUT = (0,) * module.NUM_NODES
    module._OUTPUT_CACHE.clear()
    run = [{"wind": "east", "gust": False}, {"wind": "east", "gust": False}]
    with pytest.raises(AssertionError, match="face the wind"):
        testing.assert_safe(ctrl, game, run)


def test_assert_live_catches_a_lazy_controller(mixed: Path) -> None:
    game = compiled("mixed").game
    ctrl = load(mixed)
    module = ctrl.backend.module  # type: ignore[attr-defined]
    info = ctrl.info
    # trim never reaches 2: answer with the outputs whose trim is -2
    module.NODE_OUTPUT = tuple(code - (code % 5) for code in module.NODE_OUTPUT)
    module._OUTPUT_CACHE.clear()
    del info
    with pytest.raises(AssertionError, match="never SYS_LIVENESS #0 'trim up'"):
        testing.assert_live(ctrl, game, [0])


def test_assert_same_behaviour_reports_the_step(mixed: Path) -> None:
    a, b = load(mixed), load(mixed)
    b.backend.module.NODE_OUTPUT = (0,) * b.backend.module.NUM_NODES  # type: ignore[attr-defined]
    b.backend.module._OUTPUT_CACHE.clear()  # type: ignore[attr-defined]
    run = [{"wind": "east", "gust": False}, {"wind": "east", "gust": False}]
    with pytest.raises(AssertionError, match="step"):
        testing.assert_same_behaviour(a, b, run)
