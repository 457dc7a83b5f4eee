"""The extractor's caches (cofactors keyed by the bits a function mentions, memoised input walks
and picks) change nothing: it builds, node for node, the machine of a plain extraction written
from the documented rule, on random games and on the belief example, on both back ends and
under both initial-state semantics."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from reference.extract_naive import extract_naive
from strategies.games import games
from stride.compiler.ir import InitSemantics
from stride.compiler.pipeline import check, load
from stride.compiler.strategy import extract

ROOT = Path(__file__).resolve().parent.parent


@settings(max_examples=40, deadline=None)
@given(games(max_bits=7), st.sampled_from(["oxidd", "cudd"]),
       st.sampled_from([InitSemantics.FORALL_EXISTS, InitSemantics.ROBOTICS]))
def test_extract_equals_plain_extraction(game, backend, init) -> None:  # type: ignore[no-untyped-def]
    res = check(game, backend=backend, init=init)
    if not res.realizable:
        return
    machine, _ = extract(res.solution)
    assert machine == extract_naive(res.solution)


@pytest.mark.parametrize("backend", ["oxidd", "cudd"])
def test_belief_example_extracts_like_plain_extraction(backend: str) -> None:
    res = check(load(ROOT / "examples" / "fig38_belief.stride"), backend=backend)
    assert res.realizable
    machine, _ = extract(res.solution)
    assert machine.num_nodes > 100
    assert machine == extract_naive(res.solution)
