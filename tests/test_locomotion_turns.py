"""Turning steps of the phase-space planner (thesis §2.1.3 Theorem 2.1.2, §2.1.4, Appendix C).

What ``stride simulate examples/ch3_pick_and_place.stride`` showed (Δy2,n ≈ 2 m, then no velocity
passes Theorem 2.1.2) is a turn *toward the stance foot* taken at v_apex,c ≈ 0.2 m/s:

* the rotation into the new frame is right (it reproduces Appendix C's (C.2)–(C.3)), the lateral
  offset of the stance foot has the right sign, and Newton–Raphson converges (the residual is
  affine in y_foot,n);
* in the new frame the CoM is |Δy2|·sin Δθ *behind* that foot and moves laterally *away* from
  it; at 0.2 m/s — just above Theorem 2.1.2's lower bound |Δy2|·ω·tan Δθ = 0.183 m/s — the CoM
  crawls over the foot for over a second while the lateral motion diverges, so the exact foot
  placement lands metres away.  Theorem 2.1.2 admits the step; Definition 2.1.3 (b_safety) does
  not, and nothing the next step chooses can repair it.
* the same turn *away from* the stance foot at 0.2 m/s stays well within b_safety, and the turn
  toward it does too once the apex velocity is ≳ 0.45 m/s: such a turn needs speed *before* it.
"""

from __future__ import annotations

import math

import numpy as np
from stride.runtime.hierarchy.choice import choose
from stride.runtime.locomotion.keyframes import TABLE_3_2
from stride.runtime.locomotion.lateral import LateralPlan, RotatedApex, plan_lateral, rotate_apex
from stride.runtime.locomotion.pipm import SagittalPlan, plan_sagittal
from stride.runtime.locomotion.safety import steering_velocity_range, transition_safe

TURN = math.radians(22.5)
P = TABLE_3_2
W = P.omega


def _step(v_c: float, dy1_c: float, dy2_c: float, d: float, v_n: np.ndarray
          ) -> tuple[RotatedApex, SagittalPlan, LateralPlan]:
    rot = rotate_apex(v_c, dy1_c, dy2_c, TURN)
    sag = plan_sagittal(d, float(rot.v_x), v_n, W, float(rot.delta_x))
    return rot, sag, plan_lateral(sag, rot)


def test_rotation_matches_appendix_c() -> None:
    """(C.2): the sagittal CoM clears the foot iff v cos Δθ ≥ ω Δy2 sin Δθ (foot ahead: turning
    toward the stance foot); (C.3): the lateral CoM stays below its asymptote iff
    v sin Δθ ≤ ω Δy2 cos Δθ (velocity toward the foot: turning away from it)."""
    for dy2 in (-0.14, 0.14):  # left stance foot (inside of a left turn), right (outside)
        rot = rotate_apex(0.3, 0.0, dy2, TURN)
        toward = dy2 < 0.0
        assert (float(rot.delta_x) < 0.0) == toward          # CoM behind the stance foot
        assert (float(rot.v_y) * -float(rot.delta_y) > 0.0) == (not toward)  # toward the foot
        assert math.isclose(abs(float(rot.delta_x)), 0.14 * math.sin(TURN))
        assert math.isclose(float(rot.v_x), 0.3 * math.cos(TURN))
    lo, hi = steering_velocity_range(0.14, TURN, W)
    assert math.isclose(float(lo), 0.14 * W * math.tan(TURN))
    assert 0.18 < float(lo) < 0.2 < float(hi)


def test_turn_toward_stance_foot_at_0_2_diverges_though_theorem_2_1_2_admits_it() -> None:
    v_n = P.velocity_samples()
    safe = transition_safe(0.2, v_n, 0.28, TURN, -0.14, W)
    assert safe.any()                                 # Theorem 2.1.2 / Corollary 2 pass
    _, sag, lat = _step(0.2, -0.10, -0.14, 0.28, v_n[safe])
    assert lat.iterations <= 2                        # Newton converged, not the culprit
    assert np.all(np.abs(np.asarray(lat.v_y_apex_n)) < 1e-4)
    assert np.all(np.asarray(sag.t_fhws) > 1.0)       # the CoM crawls over the foot
    reach = np.abs(np.asarray(lat.delta_y1_n) + np.asarray(lat.delta_y2_n))
    assert reach.min() > 5 * P.b_safety               # every velocity: metres off the waypoint


def test_turn_away_from_stance_foot_and_fast_turn_toward_it_keep_b_safety() -> None:
    v_n = P.velocity_samples()
    _, _, away = _step(0.2, 0.10, 0.14, 0.38, v_n)
    assert np.abs(np.asarray(away.delta_y1_n) + np.asarray(away.delta_y2_n)).min() < 0.25
    safe = transition_safe(0.45, v_n, 0.28, TURN, -0.14, W)
    _, _, fast = _step(0.45, -0.10, -0.14, 0.28, v_n[safe])
    assert np.abs(np.asarray(fast.delta_y1_n) + np.asarray(fast.delta_y2_n)).min() < P.b_safety


def test_first_turn_step_toward_stance_foot_after_straight_walking_leaves_b_safety() -> None:
    """Was a strict xfail ("keeps b_safety"); the property itself, asserted: no velocity plan
    over the turn keeps b_safety when its first step goes toward the stance foot (horizon.plan
    from every state straight walking reaches, see test_locomotion_horizon), which is why a
    mission with Table 3.2's values says ``turn_start away`` (the action game then never
    commands this start; tests/test_locomotion_turn_start.py)."""
    # the walker's start: standing, left stance foot, then straight medium steps, then a left
    # turn whose first step (eq. 3.2: toward the stance foot) is small2
    v, dy1, dy2 = P.v_apex_min, -P.delta_y1_d, -P.delta_y2_d
    for d, th in [(0.31, 0.0)] * 6:
        c = choose(P, d, v, dy1, dy2, th)
        assert c is not None
        v, dy1, dy2 = c.v_apex_n, c.delta_y1_n, c.delta_y2_n
    assert dy2 < 0.0  # on the left foot again
    c = choose(P, 0.28, v, dy1, dy2, TURN)
    assert c is None or abs(c.delta_y1_n + c.delta_y2_n) > P.b_safety
