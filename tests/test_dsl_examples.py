"""Every mission in examples/ parses, checks and lowers; their verdicts are pinned."""

from __future__ import annotations

from pathlib import Path

import pytest
from stride.compiler.pipeline import check, load

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
MISSIONS = sorted(EXAMPLES.glob("*.stride"))
VERDICTS = {"cdc_pickup.stride": True, "cdc_blocking_obstacle.stride": False,
            "counter.stride": True}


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
