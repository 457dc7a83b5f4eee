"""Every mission in examples/ parses, checks and lowers; their verdicts are pinned."""

from __future__ import annotations

from pathlib import Path

import pytest
from stride.compiler.pipeline import check, load

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MISSIONS = sorted(EXAMPLES.glob("*.stride"))
VERDICTS = {"cdc_pickup.stride": True, "cdc_blocking_obstacle.stride": False,
            "counter.stride": True, "first.stride": True}


def test_examples_exist() -> None:
    assert {p.name for p in MISSIONS} >= set(VERDICTS)


@pytest.mark.parametrize("path", MISSIONS, ids=lambda p: p.name)
def test_example_lowers(path: Path) -> None:
    game = load(path)
    for _, _, c in game.conjuncts():
        assert c.span is not None and c.span.file == str(path) and c.label


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(VERDICTS))
def test_example_verdict(name: str) -> None:
    assert check(load(EXAMPLES / name), strategy=False).realizable is VERDICTS[name]


def test_first_mission_is_small_and_quick() -> None:
    """The first example a reader tries: a handful of lines, solved in well under a second."""
    text = (EXAMPLES / "first.stride").read_text(encoding="utf-8")
    assert len([ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]) <= 20
    result = check(load(EXAMPLES / "first.stride"), strategy=False)
    assert result.realizable
    assert sum(result.timings.values()) < 0.5, result.timings
