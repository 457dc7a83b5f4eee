"""The walker's memo of horizon plans (stride.runtime.hierarchy.walker.plan): a memoised plan
is the plan itself, keyed so that no two different questions share an answer."""

from __future__ import annotations

import math

from stride.runtime.hierarchy import walker
from stride.runtime.locomotion import horizon, restart
from stride.runtime.locomotion.keyframes import TABLE_3_2

P = TABLE_3_2
TURN = math.radians(22.5)
AHEAD = [(0.31, 0.0), (0.31, 0.0), (0.38, TURN), (0.31, TURN), (0.31, TURN), (0.31, TURN),
         (0.31, 0.0), (0.31, 0.0)]


def test_memoised_plan_is_the_plan() -> None:
    walker._PLANS.clear()
    start = (P.v_apex_min, -0.2, -0.08)
    want = horizon.plan(P, AHEAD, *start)
    got = walker.plan(P, AHEAD, *start)
    assert got == want and got.first
    assert walker.plan(P, AHEAD, *start) is got  # asked again: the memo's answer
    other = walker.plan(P, AHEAD, start[0] + 0.05, start[1], start[2])
    assert other == horizon.plan(P, AHEAD, start[0] + 0.05, start[1], start[2])
    assert len(walker._PLANS) == 2


def test_settled_plan_is_keyed_by_its_futures() -> None:
    walker._PLANS.clear()
    start = (P.v_apex_min, -0.2, -0.08)
    futures = ((((0.31, 0.0),) * 8),)
    settle = (2, lambda y1, y2, sep: restart.restartable(P, futures, y1, y2, sep))
    want = horizon.plan(P, AHEAD, *start, settle=settle)
    assert walker.plan(P, AHEAD, *start, 2, futures) == want
    assert walker.plan(P, AHEAD, *start) == horizon.plan(P, AHEAD, *start)
    assert len(walker._PLANS) == 2


def test_signed_zero_is_its_own_key() -> None:
    assert walker._exact(0.0) != walker._exact(-0.0)
    assert walker._exact(0.25) == walker._exact(0.25)


def test_memo_stays_bounded(monkeypatch: object) -> None:
    walker._PLANS.clear()
    monkeypatch.setattr(walker, "PLAN_MEMO_LIMIT", 2)  # type: ignore[attr-defined]
    start = (P.v_apex_min, -0.2, -0.08)
    for dv in (0.0, 0.01, 0.02):
        got = walker.plan(P, AHEAD, start[0] + dv, start[1], start[2])
        assert got == horizon.plan(P, AHEAD, start[0] + dv, start[1], start[2])
        assert len(walker._PLANS) <= 2
