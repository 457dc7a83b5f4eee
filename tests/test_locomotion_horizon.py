"""The keyframe decision maker planned over a horizon of keyframes
(stride.runtime.locomotion.horizon): straight walking from standing, then a 90° turn.

Greedy Algorithm 1 keeps v_apex at its minimum on straight runs; the horizon planner speeds up
before a turn and every step it executes keeps the foot within b_safety of the waypoint
(Definition 2.1.3) and passes Theorems 2.1.1-2.1.2.  A turn whose first step goes toward the
stance foot (eq. 3.2) has no safe velocity plan from the same states — the measured reason
the authors' action spec forbids such turn starts at a cardinal heading."""

from __future__ import annotations

import math

import numpy as np
import pytest
from stride.runtime.hierarchy.choice import choice_at, choose
from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import TABLE_3_2
from stride.runtime.locomotion.safety import check_transition
from stride.runtime.locomotion.turning import WEIGHT_SHIFTS

P = TABLE_3_2
TURN = math.radians(22.5)
START = (P.v_apex_min, -0.2, -0.08)  # left stance after a standing weight shift


def _turn(straight: int, first: float, dtheta: float = TURN) -> list[horizon.Keyframe]:
    return ([(0.31, 0.0)] * straight + [(first, dtheta)] + [(0.31, dtheta)] * 3
            + [(0.31, 0.0)] * 6)


@pytest.mark.parametrize(("side", "dtheta"), [(-1.0, TURN), (-1.0, -TURN), (1.0, TURN),
                                              (1.0, -TURN)])
def test_receding_horizon_keeps_b_safety_through_turns_away_from_the_stance_foot(
        side: float, dtheta: float) -> None:
    # side -1: standing on the left foot (lateral.py signs); the turn starts after 3 straight
    # steps when that makes it a turn away from the stance foot, else after 2
    stance_left_after = {3: side > 0, 2: side < 0}
    k = next(n for n, left in stance_left_after.items() if left != (dtheta > 0))
    seq = _turn(k, 0.38, dtheta)
    # the standing weight shift (feet Δy2,d either side of the waypoint) with a safe plan
    f = P.delta_y2_d
    m = next(m for m in WEIGHT_SHIFTS
             if horizon.plan(P, seq, P.v_apex_min, side * (f - m), side * m).complete)
    v, y1, y2 = P.v_apex_min, side * (f - m), side * m
    speeds = []
    for i in range(len(seq) - 2):
        d, th = seq[i]
        pl = horizon.plan(P, seq[i:i + 8], v, y1, y2)
        assert pl.complete, f"step {i}: no safe plan over the horizon"
        vn = pl.best()
        assert vn is not None
        c = choice_at(P, d, v, y1, y2, th, vn)
        assert c is not None
        assert check_transition(v, vn, d, P.omega, th, y2).ok
        assert abs(c.delta_y1_n + c.delta_y2_n) <= P.b_safety
        speeds.append(vn)
        v, y1, y2 = vn, c.delta_y1_n, c.delta_y2_n
    assert max(speeds[:k]) > P.v_apex_min + 0.1  # it speeds up before the turn


def test_the_old_standing_state_traps_the_greedy_choice_at_v_min() -> None:
    """From the standing state Δy1 = Δy1,d, Δy2 = Δy2,d (apex 0.1 m off the waypoint line)
    greedy Algorithm 1 walks at v_apex,min with the foot 0.5 m from the waypoint every other
    step, and the same turn then leaves b_safety — why a standing keyframe now shifts the
    weight (Walker.shift_weight) instead."""
    v, y1, y2 = P.v_apex_min, -P.delta_y1_d, -P.delta_y2_d
    reach = []
    for d, th in _turn(3, 0.38):
        c = choose(P, d, v, y1, y2, th)
        if c is None:
            reach.append(math.inf)
            break
        reach.append(abs(c.delta_y1_n + c.delta_y2_n))
        v, y1, y2 = c.v_apex_n, c.delta_y1_n, c.delta_y2_n
    assert reach[0] > 0.45 and max(reach) > P.b_safety


def test_turn_starting_toward_the_stance_foot_has_no_safe_velocity_plan() -> None:
    for straight in (2, 4):  # an even count ends on the left foot: a left turn is toward it
        pl = horizon.plan(P, _turn(straight, 0.28), *START)
        assert not pl.complete
        assert pl.depth <= straight + 3


def test_intersect_keeps_the_velocities_every_future_admits() -> None:
    a = horizon.HorizonPlan(2, 2, {0.3: 1.0, 0.4: 2.0})
    b = horizon.HorizonPlan(2, 2, {0.4: 0.5, 0.5: 0.1})
    both = horizon.intersect([a, b])
    assert both is not None and both.first == {0.4: 2.5} and both.best() == 0.4
    assert horizon.intersect([a, horizon.HorizonPlan(2, 1, {0.4: 0.0})]) is None
    assert np.isinf(horizon.step_cost(P, 0.0, np.array([0.1]), np.array([0.1]),
                                      np.array([np.inf]), np.array([0.1]))[0])
