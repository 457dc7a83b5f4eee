"""PIPM analytic solution, switching and timing against numerical integration (thesis App. A)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from stride.runtime.locomotion.lateral import newton_raphson, plan_lateral, rotate_apex
from stride.runtime.locomotion.pipm import (
    CoMSurface,
    PIPMError,
    omega_from_h_apex,
    orbit_velocity,
    plan_sagittal,
    state_at,
    switch_position,
    switch_velocity,
    time_between,
)
from stride.runtime.locomotion.simulate import integrate, simulate_step

OMEGA = omega_from_h_apex(0.985)


def test_omega_table_3_2() -> None:
    assert OMEGA == pytest.approx(math.sqrt(9.81 / 0.985))
    with pytest.raises(PIPMError, match="h_apex must be positive"):
        omega_from_h_apex(0.0)


@given(p0=st.floats(-0.3, 0.3), v0=st.floats(-1.0, 1.0), t=st.floats(0.0, 0.8))
def test_analytic_solution_matches_rk4(p0: float, v0: float, t: float) -> None:
    p, v = state_at(p0, v0, 0.05, OMEGA, t)
    _, ps, vs = integrate(p0, v0, 0.05, OMEGA, t)
    assert float(p) == pytest.approx(ps[-1], abs=1e-7)
    assert float(v) == pytest.approx(vs[-1], abs=1e-7)


@given(p0=st.floats(-0.2, 0.2), v0=st.floats(0.1, 1.0), t=st.floats(0.01, 0.6))
def test_orbit_and_time_inverse(p0: float, v0: float, t: float) -> None:
    assume(p0 + v0 / OMEGA > 0.0)  # the forward branch of A.4
    p, v = state_at(p0, v0, 0.0, OMEGA, t)
    assume(float(v) > 0.0)
    assert float(orbit_velocity(p, p0, v0, 0.0, OMEGA)) == pytest.approx(float(v), rel=1e-9)
    assert float(time_between(p0, v0, p, v, 0.0, OMEGA)) == pytest.approx(t, abs=1e-9)


def test_switch_equal_velocities_is_midpoint() -> None:
    x = switch_position(0.0, 0.0, 0.45, 0.4, 0.4, 0.45, OMEGA)
    assert float(x) == pytest.approx(0.2)
    v = switch_velocity(0.45, 0.45, 0.4, OMEGA)
    assert float(v) == pytest.approx(math.hypot(OMEGA * 0.2, 0.45))


@given(d=st.floats(0.2, 0.55), vc=st.floats(0.2, 0.7), vn=st.floats(0.2, 0.7))
def test_sagittal_plan_matches_integration(d: float, vc: float, vn: float) -> None:
    assume(abs(vn**2 - vc**2) < 0.9 * OMEGA**2 * d**2)
    plan = plan_sagittal(d, vc, vn, OMEGA)
    sim = simulate_step(d, vc, vn, OMEGA)
    assert sim.success
    assert float(plan.x_switch) == pytest.approx(sim.x_switch, abs=2e-4)
    assert float(plan.v_switch) == pytest.approx(sim.v_switch, abs=2e-4)
    assert float(plan.t_fhws) == pytest.approx(sim.t_switch, abs=2e-4)
    assert float(plan.duration) == pytest.approx(sim.t_apex_n, abs=2e-4)
    assert vn == pytest.approx(sim.v_at_apex_n, abs=1e-4)


def test_plan_is_nan_outside_apexes() -> None:
    d = 0.21
    plan = plan_sagittal(d, 0.2, 0.7, OMEGA)  # 0.45 m²/s² > ω²d² ≈ 0.44
    assert math.isnan(float(plan.x_switch))


@given(d=st.floats(0.2, 0.55), vc=st.floats(0.2, 0.7), vn=st.floats(0.2, 0.7),
       dy2=st.floats(0.05, 0.2), th=st.sampled_from([0.0, 0.3927, -0.3927]))
def test_lateral_plan_zero_velocity_at_next_apex(d: float, vc: float, vn: float, dy2: float,
                                                 th: float) -> None:
    rot = rotate_apex(vc, 0.1, dy2, th)
    plan = plan_sagittal(d, float(rot.v_x), vn, OMEGA, float(rot.delta_x))
    assume(np.isfinite(plan.t_fhws) and np.isfinite(plan.t_shws))
    lat = plan_lateral(plan, rot)
    # integrate the lateral dynamics with the sagittal timing and the found foot placements
    _, ys, vs = integrate(0.0, float(rot.v_y), float(lat.y_foot_c), OMEGA, float(plan.t_fhws))
    _, ys2, vs2 = integrate(ys[-1], vs[-1], float(lat.y_foot_n), OMEGA, float(plan.t_shws))
    assert abs(vs2[-1]) < 2e-4
    assert float(lat.y_apex_n) == pytest.approx(ys2[-1], abs=1e-5)
    # closed form of the affine residual's root
    t2 = float(plan.t_shws)
    y_fn = float(lat.y_switch) + float(lat.v_y_switch) / (OMEGA * math.tanh(OMEGA * t2))
    assert float(lat.y_foot_n) == pytest.approx(y_fn, abs=1e-6)


def test_symmetric_step_mirrors_lateral_apex() -> None:
    rot = rotate_apex(0.45, 0.1, 0.14, 0.0)
    lat = plan_lateral(plan_sagittal(0.4, 0.45, 0.45, OMEGA), rot)
    assert float(lat.delta_y2_n) == pytest.approx(-0.14, abs=1e-6)


def test_newton_raphson_nonlinear_and_failure() -> None:
    x, it = newton_raphson(lambda x: x**3 - 2.0, np.array([1.0]))
    assert float(x[0]) == pytest.approx(2 ** (1 / 3), abs=1e-4) and it > 1
    with pytest.raises(PIPMError, match="did not converge"):
        newton_raphson(lambda x: x**2 + 1.0, np.array([0.5]), max_iter=5)


def test_com_surface_step_up() -> None:
    s = CoMSurface(d=0.4, delta_z_foot=0.1, h_apex=0.985)
    assert s.a == pytest.approx(0.25)
    assert float(s.height(0.0)) == pytest.approx(0.985)
    assert float(s.height(0.4, x_foot=0.4)) == pytest.approx(0.985)
    assert float(s.z(0.4)) == pytest.approx(0.985 + 0.1)
    # at apex n the height above the *current* foot is h_apex + Δz
    assert float(s.height(0.4)) == pytest.approx(1.085)
    with pytest.raises(PIPMError, match="positive step length"):
        _ = CoMSurface(d=0.0, delta_z_foot=0.1, h_apex=0.985).a
