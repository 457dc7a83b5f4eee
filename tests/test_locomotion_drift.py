"""Sideways drift on straight runs (what runtime/hierarchy/analysis.py found in the chapter 3
runs: the steps beyond b_safety are straight steps at cardinal headings after the action
planner mixed step lengths, not the rounding of diagonal waypoints).

The receding-horizon decision maker (stride.runtime.locomotion.horizon) is rolled out step by
step over a straight run with Table 3.2's values: one step length walked on keeps the foot
well inside b_safety; step lengths alternating (0.38 / 0.28 m, as the action planner commands)
push the foot-to-waypoint distance to the edge of b_safety, and the terminal cost keeps it
further inside than λ alone."""

from __future__ import annotations

import pytest
from stride.runtime.hierarchy.choice import choice_at
from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import TABLE_3_2

P = TABLE_3_2
STANDING = (P.v_apex_min, 0.09, 0.05)  # standing on the right foot, CoM 0.05 m beside it


def rollout(seq: list[horizon.Keyframe]) -> list[float]:
    """|Δy1 + Δy2| after every step executed by the receding horizon (HORIZON 8, padded with
    the run's last keyframe); stops where no velocity keeps b_safety."""
    v, y1, y2 = STANDING
    out: list[float] = []
    for i, (d, th) in enumerate(seq):
        ahead = (seq[i:] + [seq[-1]] * 8)[:8]
        best = horizon.plan(P, ahead, v, y1, y2).best()
        if best is None:
            break
        c = choice_at(P, d, v, y1, y2, th, best)
        assert c is not None
        v, y1, y2 = c.v_apex_n, c.delta_y1_n, c.delta_y2_n
        out.append(abs(y1 + y2))
    return out


def test_one_step_length_keeps_the_foot_well_inside_b_safety() -> None:
    reach = rollout([(0.38, 0.0)] * 12)
    assert len(reach) == 12
    assert max(reach) < 0.6 * P.b_safety


@pytest.mark.parametrize("weight", [0.0, horizon.TERMINAL_WEIGHT])
def test_alternating_step_lengths_drift_to_the_edge_of_b_safety(
        weight: float, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(horizon, "TERMINAL_WEIGHT", weight)
    reach = rollout([(0.38, 0.0), (0.28, 0.0)] * 6)
    assert len(reach) == 12 and max(reach) <= P.b_safety
    assert max(reach) > 0.85 * P.b_safety


def test_terminal_cost_keeps_an_alternating_run_further_inside(
        monkeypatch: pytest.MonkeyPatch) -> None:
    seq = [(0.38, 0.0), (0.28, 0.0)] * 6
    with_terminal = max(rollout(seq))
    monkeypatch.setattr(horizon, "TERMINAL_WEIGHT", 0.0)
    lam_only = max(rollout(seq))
    assert with_terminal < lam_only - 0.03
