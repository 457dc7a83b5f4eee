"""The PIPM in MuJoCo against its closed form."""

from __future__ import annotations

import numpy as np
import pytest
from stride.runtime.robots.pipm_mujoco import GRAVITY, simulate_pipm

H = 0.985
W = np.sqrt(GRAVITY / H)


def closed_form(x0: float, v0: float, xf: float, t: np.ndarray) -> np.ndarray:
    return xf + (x0 - xf) * np.cosh(W * t) + v0 / W * np.sinh(W * t)


def test_single_step_trajectory_matches_closed_form() -> None:
    # starts behind the foot, moving forward: one stance, apex over the foot
    run = simulate_pipm([(0.3, 0.0)], (0.1, 0.02, 0.8, 0.0), h_apex=H, heading=(1.0, 0.0))
    t = run.times
    assert run.positions[:, 0] == pytest.approx(closed_form(0.1, 0.8, 0.3, t), abs=1e-9)
    assert run.positions[:, 1] == pytest.approx(closed_form(0.02, 0.0, 0.0, t), abs=1e-9)
    assert np.abs(run.positions[:, 2] - H).max() < 1e-9  # the leg holds the CoM height
    apex = run.apexes[-1]
    # orbital energy v^2 - w^2 (x - xf)^2 is conserved: apex speed sqrt(v0^2 - w^2 (x0 - xf)^2)
    assert apex.vx == pytest.approx(np.sqrt(0.8**2 - W**2 * 0.2**2), abs=1e-9)
    assert apex.time == pytest.approx(np.arctanh(0.2 * W / 0.8) / W, abs=1e-9)


def test_periodic_gait_apex_states() -> None:
    v, step, d = 0.5, 0.4, 0.05
    t_switch = np.arcsinh(W * step / 2 / v) / W
    width = 2 * d * np.cosh(W * t_switch)  # lateral foot spacing of a symmetric gait
    feet = [(k * step, (k % 2) * width) for k in range(5)]
    run = simulate_pipm(feet, (0.0, d, v, 0.0), omega=W)
    assert [a.step for a in run.apexes] == [0, 1, 2, 3, 4]
    for k, apex in enumerate(run.apexes):
        assert apex.time == pytest.approx(2 * t_switch * k, abs=1e-9)
        assert apex.x == pytest.approx(feet[k][0], abs=1e-12)
        assert apex.vx == pytest.approx(v, abs=1e-9)
        assert apex.y - feet[k][1] == pytest.approx(d if k % 2 == 0 else -d, abs=1e-7)
        assert apex.vy == pytest.approx(0.0, abs=1e-7)
    for k, sw in enumerate(run.switches):
        assert sw.x == pytest.approx(step * (k + 0.5), abs=1e-12)
        assert sw.vx == pytest.approx(np.hypot(v, W * step / 2), abs=1e-9)


def test_perturbation_recovery_matches_orbital_energy() -> None:
    v, step = 0.5, 0.4
    feet = [(k * step, 0.0) for k in range(4)]
    kick_time, kick = 0.2, 0.15
    run = simulate_pipm(feet, (0.0, 0.0, v, 0.0), h_apex=H, perturbations=[(kick_time, kick, 0.0)])
    # state at the kick, from the closed form; then energy bookkeeping across the switches
    x = closed_form(0.0, v, 0.0, np.array([kick_time]))[0]
    vx = v * np.cosh(W * kick_time) + kick
    energy = vx**2 - W**2 * x**2  # orbital energy about foot 0 after the push
    # midpoint switching keeps the orbital energy: every later apex speed is sqrt(energy)
    for apex in run.apexes[1:]:
        assert apex.vx == pytest.approx(np.sqrt(energy), abs=1e-8)
    assert run.apexes[1].vx > v  # the push sped the walker up


def test_bad_arguments() -> None:
    with pytest.raises(ValueError, match="give exactly one of omega and h_apex"):
        simulate_pipm([(0, 0)], (0, 0, 1, 0))
    with pytest.raises(ValueError, match="3 feet need 2 switch points, got 1"):
        simulate_pipm([(0, 0), (1, 0), (2, 0)], (0, 0, 1, 0), omega=W, switch_points=[(0.5, 0)])
    with pytest.raises(RuntimeError, match="did not reach foot 1"):
        simulate_pipm([(0, 0), (1.0, 0)], (0, 0, 0.05, 0), omega=W, max_time=2.0)
    with pytest.raises(RuntimeError, match=r"the CoM turned back at t = .* over foot 0"):
        simulate_pipm([(0.3, 0.0)], (0.1, 0.0, 0.5, 0.0), omega=W)
