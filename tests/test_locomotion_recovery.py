"""Foot re-placement after large perturbations (thesis eq. 3.3) and the t_nd signal."""

from __future__ import annotations

import math

import pytest
from stride.runtime.locomotion.pipm import omega_from_h_apex, state_at
from stride.runtime.locomotion.recovery import (
    FINE_CELL,
    RecoveryError,
    TransitionFlag,
    recover,
)
from stride.runtime.locomotion.simulate import integrate

W = omega_from_h_apex(0.985)
D, VC, VN = 0.42, 0.45, 0.45


def _simulate(plan_x_sw: float, x_p: float, v_p: float, x_foot_n: float) -> tuple[float, float]:
    """Integrate from the perturbed state to the guard, then about the new foot until ẋ is
    minimal; return (x, ẋ) at the new apex (the lowest velocity)."""
    x, v = x_p, v_p
    while x < plan_x_sw:  # small steps: the switch happens within 1e-4 s of the guard
        _, xs, vs = integrate(x, v, 0.0, W, 1e-4, dt=1e-4)
        x, v = float(xs[-1]), float(vs[-1])
    _, xs, vs = integrate(x, v, x_foot_n, W, 1.0)
    k = int(vs.argmin())
    return float(xs[k]), float(vs[k])


def test_unperturbed_recovery_is_nominal() -> None:
    x, v = state_at(0.0, VC, 0.0, W, 0.1)
    plan = recover(D, VC, VN, W, float(x), float(v))
    assert plan.x_foot_n == pytest.approx(D, abs=1e-9)
    assert plan.t_nd is TransitionFlag.NOMINAL and plan.waypoint_shift == 0


@pytest.mark.parametrize("push", [0.25, 0.5, -0.35])
def test_replaced_foot_keeps_next_apex_velocity(push: float) -> None:
    x, v = state_at(0.0, VC, 0.0, W, 0.1)
    plan = recover(D, VC, VN, W, float(x), float(v) + push)
    assert plan.maintains_v_apex
    x_apex, v_apex = _simulate(plan.x_switch, float(x), float(v) + push, plan.x_foot_n)
    assert v_apex == pytest.approx(VN, abs=2e-3)
    assert x_apex == pytest.approx(plan.x_foot_n, abs=2e-3)
    expect = TransitionFlag.FORWARD if push > 0 else TransitionFlag.BACKWARD
    assert plan.t_nd is expect
    assert plan.waypoint_shift == math.floor(0.5 + (plan.x_foot_n - D) / FINE_CELL)
    assert plan.new_waypoint == plan.x_foot_n


def test_printed_sign_would_not_reach_the_apex() -> None:
    x, v = state_at(0.0, VC, 0.0, W, 0.1)
    plan = recover(D, VC, VN, W, float(x), float(v) + 0.3, printed_sign=True)
    # the CoM never passes the new foot: it stops before and falls back
    _, xs, vs = integrate(plan.x_switch, plan.v_switch_dist, plan.x_foot_n, W, 2.0)
    assert (vs < 0).any() and xs.max() < plan.x_foot_n


def test_slowed_below_v_apex_places_foot_at_guard() -> None:
    # a short step to a fast apex has its guard close to the foot (ω·x_switch < v_apex,n)
    plan = recover(0.3, VC, 0.7, W, -0.05, 0.2)
    assert not plan.maintains_v_apex and plan.x_foot_n == plan.x_switch
    assert plan.v_apex_n_achieved < 0.7 and plan.t_nd is TransitionFlag.BACKWARD


def test_unrecoverable_states_raise_clear_errors() -> None:
    with pytest.raises(RecoveryError, match="moves backwards"):
        recover(D, VC, VN, W, 0.01, -0.1)
    with pytest.raises(RecoveryError, match="below the asymptote"):
        recover(D, VC, VN, W, -0.2, 0.3)
    with pytest.raises(RecoveryError, match="Theorem 2.1.1"):
        recover(0.21, 0.2, 0.7, W, 0.0, 0.2)
