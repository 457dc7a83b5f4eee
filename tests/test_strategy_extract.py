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
from stride.compiler.strategy import Extractor, extract
from stride.dsl.diagnostics import StrideError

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


def test_entry_search_finds_the_first_covering_entry_whatever_the_hint() -> None:
    """The entry search (bisection, galloping down from a hint's predecessor) answers, for any
    hint, the least entry whose prefix union holds at the state — computed here plainly, by
    restricting each union to the whole state — and refuses a state outside every entry."""
    res = check(load(ROOT / "examples" / "fig38_belief.stride"))
    x = Extractor(res.solution)
    mgr = x.mgr
    bits = x.env_cur_bits + x.sys_cur_bits
    states = mgr.assignments(res.solution.winning, bits)
    outside, rest = [], ~res.solution.winning
    while len(outside) < 20:  # the least 20 states outside the winning region
        picked = mgr.pick(rest, bits)
        outside.append(tuple(picked[b] for b in bits))
        cube = mgr.true
        for b in bits:
            cube = cube & (mgr.var(b) if picked[b] else ~mgr.var(b))
        rest = rest & ~cube
    assert len(states) > 1000
    n_env = len(x.env_cur_bits)
    checked = 0
    for state in [*states[::7], *outside[:20]]:
        chi_env = x._state_cube(x.env_cur_bits, state[:n_env])
        assignment = dict(zip(bits, state, strict=True))
        for goal, covers in enumerate(x.covers):
            holding = [i for i, c in enumerate(covers) if mgr.restrict(c, assignment) != mgr.false]
            last = len(covers) - 1
            hints: list[int | None] = [None, -1, 0, 1, last // 2, last - 1, last, last + 1]
            if holding:
                hints += [holding[0] + d for d in (-3, -2, -1, 0, 1, 2)]
            for hint in hints:
                if holding:
                    assert x._entry(goal, state, chi_env, hint) == holding[0], (state, hint)
                    checked += 1
                else:
                    with pytest.raises(StrideError, match="no answer in a winning state"):
                        x._entry(goal, state, chi_env, hint)
    assert checked > 1000
