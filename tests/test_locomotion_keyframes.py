"""Algorithm 1 (keyframe decision maker) and keyframe-library verification (thesis §2.1.4, §3.3)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from stride.runtime.locomotion.keyframes import (
    TABLE_3_2,
    KeyframeParams,
    UnsafeKeyframeError,
    decide_next_apex_velocity,
)
from stride.runtime.locomotion.library import KeyframeLibrary, verify_library
from stride.runtime.locomotion.safety import transition_safe


def test_samples_follow_table_3_2() -> None:
    v = TABLE_3_2.velocity_samples()
    assert v[0] == pytest.approx(0.2) and v[-1] == pytest.approx(0.7) and len(v) == 51


def test_decision_is_brute_force_minimum_and_tracks() -> None:
    dec = decide_next_apex_velocity(0.42, 0.45, 0.10, 0.14)
    finite = np.isfinite(dec.costs)
    assert finite.any()
    assert dec.cost == pytest.approx(float(dec.costs[finite].min()))
    k = int(np.argmin(dec.costs))
    assert dec.v_apex_opt == pytest.approx(float(dec.candidates[k]))
    assert dec.tracking_ok
    assert np.sign(dec.delta_y1_n + dec.delta_y2_n) == -1.0  # waypoint now on the other side
    assert abs(float(dec.lateral.v_y_apex_n[0])) < 1e-4
    # a symmetric current state is tracked exactly by keeping the step symmetric
    assert dec.delta_y2_n == pytest.approx(-0.14, abs=0.01)


def test_decision_respects_safety_mask() -> None:
    dec = decide_next_apex_velocity(0.21, 0.2, 0.1, 0.14)
    expect = transition_safe(0.2, dec.candidates, 0.21, 0.0, 0.14, TABLE_3_2.omega)
    assert np.array_equal(dec.safe, expect)
    assert not dec.safe.all()  # 0.7 m/s is out of reach of a 0.21 m step from 0.2 m/s
    assert np.isinf(dec.costs[~dec.safe]).all()


def test_steering_uses_steering_weights() -> None:
    dec = decide_next_apex_velocity(0.31, 0.45, 0.10, 0.14, delta_theta=math.radians(22.5))
    assert np.isfinite(dec.cost)
    assert dec.delta_y1_n != pytest.approx(-0.10)  # desired steering Δy1 is 0


def test_unsafe_keyframe_error_says_why() -> None:
    with pytest.raises(UnsafeKeyframeError, match=r"Theorem 2\.1\.2: v_apex,c = 0\.200 m/s"):
        decide_next_apex_velocity(0.42, 0.2, 0.1, 0.31, delta_theta=math.radians(22.5))
    with pytest.raises(UnsafeKeyframeError, match="v_inc > 0"):
        KeyframeParams(v_inc=0.0).velocity_samples()


def test_deterministic() -> None:
    a = decide_next_apex_velocity(0.38, 0.5, 0.1, 0.14)
    b = decide_next_apex_velocity(0.38, 0.5, 0.1, 0.14)
    assert a.v_apex_opt == b.v_apex_opt and a.costs.tobytes() == b.costs.tobytes()


def test_library_section_3_3_passes_22_5() -> None:
    rep = verify_library(KeyframeLibrary(omega=3.15))
    assert rep.ok, rep.issues
    assert math.degrees(rep.delta_theta_max) == pytest.approx(24.39, abs=0.01)
    assert rep.table is not None
    n = len(rep.table.actions)
    assert n == 8 * 3 * 5 and rep.table.permitted.shape == (n, n)
    assert rep.table.permitted.all()
    # the turning sequences (§3.3): a turn toward the stance foot cannot be walked within
    # b_safety, one away from it can (both directions)
    assert [(t.toward, t.away) for t in rep.turns] == [(False, True), (False, True)]


def test_library_30_degrees_is_an_error_with_the_bound() -> None:
    lib = KeyframeLibrary(omega=3.15, headings=(("none", 0.0), ("left", math.radians(30)),
                                                ("right", -math.radians(22.5))))
    rep = verify_library(lib)
    assert not rep.ok and rep.table is None
    (issue,) = rep.issues
    assert (issue.field, issue.index, issue.name) == ("headings", 1, "left")
    assert issue.bound == pytest.approx(rep.delta_theta_max)
    assert issue.message.startswith(
        "heading change left = 30° exceeds the bound Δθ ≤ 24.39° given ω = 3.15 rad/s, "
        "Δy = 0.14 m, v_apex ∈ [0.2, 0.7] m/s")


def test_library_scalar_and_entry_errors() -> None:
    rep = verify_library(KeyframeLibrary(v_apex_min=0.8, b_safety=0.2,
                                         step_lengths=(("a", 0.3), ("b", -0.1))))
    fields = {(i.field, i.index) for i in rep.issues}
    assert ("v_apex_max", None) in fields and ("delta_y1_d", None) in fields
    rep = verify_library(KeyframeLibrary(step_lengths=(("a", 0.3), ("b", -0.1))))
    assert [(i.field, i.index, i.name) for i in rep.issues] == [("step_lengths", 1, "b")]
    rep = verify_library(KeyframeLibrary(h_apex=-1.0))
    assert not rep.ok and rep.issues[0].field == "h_apex"


def test_transition_table_with_switch_velocity_bound() -> None:
    """With v_switch ≤ v_max, long steps are only permitted after actions ending slow enough."""
    lib = KeyframeLibrary(step_lengths=(("short", 0.21), ("long", 0.52)),
                          headings=(("none", 0.0),), step_heights=(("flat", 0.0),),
                          v_switch_max=0.9)
    rep = verify_library(lib)
    assert rep.ok, rep.issues
    t = rep.table
    assert t is not None
    names = [a.step_length for a in t.actions]
    short, long_ = names.index("short"), names.index("long")
    # a short step may end at 0.7 m/s, from which a 0.52 m step would switch faster than 0.9 m/s
    assert not t.allowed(short, long_)
    assert t.allowed(short, short) and t.allowed(long_, short) and t.allowed(long_, long_)
    assert [(a.index, b.index) for a, b in t.rows()] == [(0, 0), (1, 0), (1, 1)]
    assert t.v_apex_n[long_] == pytest.approx((0.2, 0.47))
    assert t.successors(short) == (short,)
    bad = verify_library(KeyframeLibrary(step_lengths=(("x", 0.52),), v_switch_max=0.5))
    assert [(i.field, i.index) for i in bad.issues] == [("step_lengths", 0)]
    assert "no safe transition" in bad.issues[0].message
