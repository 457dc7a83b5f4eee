"""Restarting a walk from a standing keyframe (runtime/locomotion/restart.py): whether the
keyframes after a stand can be walked depends on the stance foot's distance R to the waypoint
line, decided by the keyframe decision maker's own search, and the horizon's ``settle`` keeps
only states a walk can restart from.  Table 3.2's values, as in the chapter 3 example."""

from __future__ import annotations

import math

import numpy as np
import pytest
from stride.runtime.locomotion import horizon, restart
from stride.runtime.locomotion.keyframes import TABLE_3_2

P = TABLE_3_2
RIGHT = -math.radians(22.5)
# a right turn two straight steps after a stand, its last turning step the longest step
TURN = ((0.38, 0.0), (0.38, 0.0), (0.38, RIGHT), (0.38, RIGHT), (0.38, RIGHT), (0.47, RIGHT),
        (0.47, 0.0), (0.38, 0.0))


def k_of(r: float) -> int:
    return int(np.argmin(np.abs(restart.reach_grid(P) - r)))


@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("r", [-0.3, -0.1, 0.0, 0.1, 0.25])
def test_the_batched_search_answers_as_the_decision_makers_own(side: int, r: float) -> None:
    """restarts_from(R) is True exactly when horizon.plan, from standing at R with some weight
    shift, finds a complete plan (so a state it accepts is one the walk restarts from)."""
    rr = float(restart.reach_grid(P)[k_of(r)])
    expect = any(horizon.plan(P, list(TURN), P.v_apex_min, rr - side * m, side * m).complete
                 for m in restart.WEIGHT_SHIFTS)
    assert bool(restart.restarts_from(P, TURN, side, [k_of(r)])[0]) is expect


def test_a_turn_after_a_stand_needs_the_foot_near_the_waypoint_line() -> None:
    """The right turn two steps after standing on the left foot (Δy2 < 0) can be walked from
    R = 0 but not from the periodic foot-to-waypoint distance of straight walking (≈ 0.27 m,
    where the chapter 3 runs stood before it); straight walking restarts from both."""
    assert restart.restarts_from(P, TURN, -1, [k_of(0.0)])[0]
    assert not restart.restarts_from(P, TURN, -1, [k_of(-0.27)])[0]
    straight = ((0.38, 0.0),) * 8
    assert restart.restarts_from(P, straight, -1, [k_of(0.0), k_of(-0.27)]).all()


def test_restartable_checks_every_future_and_the_stance_side() -> None:
    r = np.array([0.0, -0.27, 0.13])
    y2 = np.array([-0.14, -0.14, 0.14])
    y1 = r - y2
    both = restart.restartable(P, [TURN, ((0.38, 0.0),) * 8], y1, y2)
    for i in range(3):
        side = 1 if y2[i] > 0 else -1
        alone = restart.restarts_from(P, TURN, side, [k_of(float(r[i]))])[0]
        assert bool(both[i]) is bool(alone)
    assert restart.restartable(P, [], y1, y2).all()


def test_settle_keeps_only_the_states_it_is_given() -> None:
    """A settle that accepts nothing ends the plan at its layer; one that accepts everything
    changes nothing; one that accepts |R| ≤ 0.25 (about half of them) yields a complete plan
    through states that satisfy it."""
    seq = [(0.38, 0.0)] * 8
    free = horizon.plan(P, seq, 0.3, 0.1, 0.14)
    assert free.complete
    none = horizon.plan(P, seq, 0.3, 0.1, 0.14,
                        settle=(2, lambda y1, y2: np.zeros(len(y1), dtype=bool)))
    assert none.depth == 2 and not none.complete
    every = horizon.plan(P, seq, 0.3, 0.1, 0.14,
                         settle=(2, lambda y1, y2: np.ones(len(y1), dtype=bool)))
    assert every == free
    seen: list[np.ndarray] = []

    def near(y1: np.ndarray, y2: np.ndarray) -> np.ndarray:
        keep = np.abs(y1 + y2) <= 0.25
        seen.append(keep)
        return keep

    some = horizon.plan(P, seq, 0.3, 0.1, 0.14, settle=(3, near))
    assert some.complete and len(seen) == 1 and 0 < seen[0].sum() < len(seen[0])


def test_the_table_is_kept_beside_the_planners(tmp_path, monkeypatch) -> None:
    """save/load: a process that loads the table answers the decided states without searching
    again (and the same way); a table written by other code, or a broken one, is not read."""
    ks = [k_of(0.0), k_of(-0.27)]
    want = restart.restarts_from(P, TURN, -1, ks)
    path = restart.save(tmp_path)
    first = path.read_bytes()
    assert restart.save(tmp_path).read_bytes() == first  # same decisions, same bytes
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "walkable_from", lambda *a, **k: pytest.fail("searched"))
    assert restart.load(tmp_path) >= len(ks)
    assert (restart.restarts_from(P, TURN, -1, ks) == want).all()
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "code_digest", lambda: "other code")
    assert restart.load(tmp_path) == 0 and not restart._MEMO
    path.write_text("{not json", encoding="utf-8")
    assert restart.load(tmp_path) == 0
