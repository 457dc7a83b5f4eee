"""Safety theorems (thesis §2.1.3) as property tests against integration of ẍ = ω²(x − x_foot)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from stride.runtime.locomotion.lateral import rotate_apex
from stride.runtime.locomotion.pipm import omega_from_h_apex, switch_velocity
from stride.runtime.locomotion.safety import (
    apex_velocity_bounds,
    check_transition,
    corollary_1,
    corollary_2,
    max_heading_change,
    proposition_2_1_3,
    steering_velocity_range,
    switch_velocity_ok,
    theorem_2_1_1,
    theorem_2_1_2,
    transition_safe,
    viable_delta_y1,
    viable_delta_y2_range,
)
from stride.runtime.locomotion.simulate import lateral_turns_before_foot, simulate_step

OMEGA = omega_from_h_apex(0.985)
MARGIN = 0.01  # keep sampled cases away from the theorem boundaries (integration error)


@given(d=st.floats(0.1, 0.6), vc=st.floats(0.05, 1.0), vn=st.floats(0.05, 1.0))
def test_theorem_2_1_1_iff_dynamics_switch_between_apexes(d: float, vc: float, vn: float) -> None:
    bound = OMEGA**2 * d**2
    diff = vn**2 - vc**2
    assume(abs(abs(diff) - bound) > MARGIN)
    accepted = bool(theorem_2_1_1(vc, vn, d, OMEGA))
    sim = simulate_step(d, vc, vn, OMEGA)
    assert sim.success == accepted
    if accepted:
        assert 0.0 <= sim.x_switch <= d and sim.min_velocity > 0.0


@given(d=st.floats(0.15, 0.55), vc=st.floats(0.1, 0.9), vn=st.floats(0.1, 0.9),
       dy2=st.floats(0.05, 0.25), th=st.floats(-0.6, 0.6))
def test_steering_criteria_against_dynamics(d: float, vc: float, vn: float, dy2: float,
                                            th: float) -> None:
    """Theorem 2.1.2's lower bound (C.2) and the matching corollary ⇔ the rotated sagittal state
    switches between the apexes; its upper bound (C.3) ⇒ lateral velocity turns before the foot."""
    assume(abs(th) > 0.02)
    rot = rotate_apex(vc, 0.1, dy2, th)
    dx, vx = float(rot.delta_x), float(rot.v_x)
    # exact (B.3) bounds for the rotated start, which the corollaries state in keyframe terms
    lo, hi = apex_velocity_bounds(0.0, -dx, d, d, OMEGA)
    diff = vn**2 - vx**2
    assume(abs(diff - float(lo)) > MARGIN and abs(diff - float(hi)) > MARGIN)
    assume(abs(vx**2 - OMEGA**2 * dx**2) > MARGIN)
    cor = corollary_1 if dx > 0 else corollary_2
    accepted = bool(cor(vc, vn, d, th, dy2, OMEGA)) and (dx >= 0 or vx > -OMEGA * dx)
    sim = simulate_step(d, vx, vn, OMEGA, delta_c=dx)
    assert sim.success == accepted
    lo_v, hi_v = steering_velocity_range(dy2, th, OMEGA)
    assume(abs(vc - float(hi_v)) > MARGIN)
    if vc <= float(hi_v):
        assert lateral_turns_before_foot(float(rot.delta_y), float(rot.v_y), OMEGA)
    if dx < 0 and vc < float(lo_v) - MARGIN:
        assert not sim.success  # C.2 violated: the CoM falls back before passing its foot


def test_lateral_crossing_when_c3_violated() -> None:
    th, dy2 = math.radians(22.5), 0.14
    _, hi = steering_velocity_range(dy2, th, OMEGA)
    rot = rotate_apex(float(hi) + 0.1, 0.1, dy2, th)
    assert not lateral_turns_before_foot(float(rot.delta_y), float(rot.v_y), OMEGA)


def test_corollaries_reduce_to_theorem_when_straight() -> None:
    v = np.linspace(0.1, 1.0, 19)
    vc, vn = v[:, None], v[None, :]
    t1 = theorem_2_1_1(vc, vn, 0.2, OMEGA)
    assert np.array_equal(t1, corollary_1(vc, vn, 0.2, 0.0, 0.14, OMEGA))
    assert np.array_equal(t1, corollary_2(vc, vn, 0.2, 0.0, 0.14, OMEGA))
    assert not t1.all() and t1.any()


def test_section_3_3_heading_bound() -> None:
    bound = max_heading_change(3.15, 0.14, 0.2, 0.7)
    assert math.degrees(bound) == pytest.approx(math.degrees(math.atan(0.2 / (3.15 * 0.14))))
    assert abs(math.degrees(bound) - 24.40) < 0.01  # thesis §3.3 rounds to 24.40°
    assert math.radians(22.5) <= bound < math.radians(30.0)
    # at the bound the whole velocity range satisfies Theorem 2.1.2, beyond it does not
    v = np.linspace(0.2, 0.7, 51)
    assert theorem_2_1_2(v, 0.14, bound, 3.15).all()
    assert not theorem_2_1_2(v, 0.14, bound + 1e-3, 3.15).all()


def test_switch_velocity_bound() -> None:
    v_sw = float(switch_velocity(0.5, 0.5, 0.4, OMEGA))
    assert bool(switch_velocity_ok(0.5, 0.5, 0.4, OMEGA, v_sw + 1e-6))
    assert not bool(switch_velocity_ok(0.5, 0.5, 0.4, OMEGA, v_sw - 1e-3))
    assert bool(switch_velocity_ok(0.5, 0.5, 0.4, OMEGA, None))
    assert not bool(transition_safe(0.5, 0.5, 0.4, 0.0, 0.14, OMEGA, v_sw - 1e-3))


def test_definitions_and_proposition() -> None:
    assert bool(viable_delta_y1(0.10, 0.14, 0.52)) and not bool(viable_delta_y1(0.4, 0.14, 0.52))
    lo, hi = viable_delta_y2_range(0.2, 0.7, math.radians(22.5), OMEGA)
    assert lo == pytest.approx(0.7 * math.tan(math.radians(22.5)) / OMEGA)
    assert hi == pytest.approx(0.2 / (OMEGA * math.tan(math.radians(22.5))))
    assert viable_delta_y2_range(0.2, 0.7, 0.0, OMEGA) == (0.0, math.inf)
    args = (0.52, 0.2, 0.7, 0.0, OMEGA)
    assert bool(proposition_2_1_3(0.1, 0.14, -0.1, -0.14, *args))
    assert not bool(proposition_2_1_3(0.1, 0.14, 0.1, 0.14, *args))      # no alternation
    assert not bool(proposition_2_1_3(0.1, 0.14, -0.5, -0.14, *args))    # beyond b_safety


def test_check_transition_messages() -> None:
    chk = check_transition(0.2, 0.7, 0.21, OMEGA)
    assert not chk.ok and chk.violations[0].criterion == "Theorem 2.1.1"
    assert "outside ±ω²d²" in chk.violations[0].message
    chk = check_transition(0.9, 0.5, 0.3, OMEGA, math.radians(30), 0.14)
    assert [v.criterion for v in chk.violations][0] == "Theorem 2.1.2"
    assert check_transition(0.45, 0.45, 0.4, OMEGA).ok
    assert not check_transition(-0.1, 0.45, 0.4, OMEGA).ok
