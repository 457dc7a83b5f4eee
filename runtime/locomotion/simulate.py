"""Numerical integration of the PIPM, independent of the analytic solution (thesis §2.1.1).

The authors' planner integrates p̈ = ω²(p − p_foot) with a 1e-3 s step, forward from apex 1 and
backward from apex 2, meeting at the switch. Here a classical RK4 step integrates the same ODE;
the step switch is detected as the first instant the state reaches the next stance orbit, i.e.
when ẋ² − ω²(x − x_foot,n)² crosses v_apex,n² (the orbit through the next apex, A.6). Used to
test the theorems and the analytic plans against the dynamics, and to draw phase portraits.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.pipm import ArrayLike

DT = 1e-3
"""Integration step (s), as in the authors' phase-space planner."""


def rk4_step(p: ArrayLike, v: ArrayLike, p_foot: ArrayLike, omega: ArrayLike,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """One classical Runge–Kutta step of ṗ = v, v̇ = ω²(p − p_foot) (eq. 2.2), vectorised."""
    w2 = np.square(omega)
    p = np.asarray(p, dtype=float)
    v = np.asarray(v, dtype=float)
    k1p, k1v = v, w2 * (p - p_foot)
    k2p, k2v = v + 0.5 * dt * k1v, w2 * (p + 0.5 * dt * k1p - p_foot)
    k3p, k3v = v + 0.5 * dt * k2v, w2 * (p + 0.5 * dt * k2p - p_foot)
    k4p, k4v = v + dt * k3v, w2 * (p + dt * k3p - p_foot)
    return (p + dt / 6.0 * (k1p + 2 * k2p + 2 * k3p + k4p),
            v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v))


def integrate(p0: float, v0: float, p_foot: float, omega: float, duration: float,
              dt: float = DT) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Integrate one stance phase for ``duration`` (negative: backward in time).

    Returns (t, p, ṗ) sampled every ``dt`` including both ends.
    """
    n = max(1, int(np.ceil(abs(duration) / dt - 1e-9)))
    h = duration / n
    ts = np.linspace(0.0, duration, n + 1)
    ps, vs = np.empty(n + 1), np.empty(n + 1)
    ps[0], vs[0] = p0, v0
    p, v = np.asarray(p0, dtype=float), np.asarray(v0, dtype=float)
    for i in range(n):
        p, v = rk4_step(p, v, p_foot, omega, h)
        ps[i + 1], vs[i + 1] = p, v
    return ts, ps, vs


@dataclass(frozen=True)
class SimulatedStep:
    """A numerically integrated sagittal step (positions relative to the current apex).

    ``switched``: the state met the next orbit at ``x_switch`` with 0 ≤ x_switch ≤ d.
    ``reached_apex``: after the switch the CoM crossed x = d moving forward, with velocity
    ``v_at_apex_n`` there. ``min_velocity``: the smallest sagittal velocity over the step.
    ``t_switch``/``t_apex_n``: times of the switch and of the next apex (NaN when not reached).
    """

    switched: bool
    reached_apex: bool
    x_switch: float
    v_switch: float
    t_switch: float
    t_apex_n: float
    v_at_apex_n: float
    min_velocity: float
    t: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    v: np.ndarray = field(repr=False)
    phase: np.ndarray = field(repr=False)

    @property
    def success(self) -> bool:
        """Switched between the two apexes and crossed apex n with positive velocity."""
        return self.switched and self.reached_apex and self.min_velocity > 0.0


def simulate_step(d: float, v_c: float, v_apex_n: float, omega: float, delta_c: float = 0.0,
                  dt: float = DT, t_max: float = 4.0) -> SimulatedStep:
    """Integrate one step from the current state (x = 0, ẋ = v_c; foot at −delta_c).

    Phase c runs until the state reaches the next orbit (event, linearly interpolated), the CoM
    passes x = d, the velocity drops to zero or ``t_max``. If it switched inside [0, d], phase n
    (foot at d) runs until x ≥ d or ẋ ≤ 0.
    """
    x_fc, x_fn = -delta_c, d
    target = v_apex_n ** 2

    def gap(x: float, v: float) -> float:
        return v * v - omega ** 2 * (x - x_fn) ** 2 - target

    ts, xs, vs, ph = [0.0], [0.0], [v_c], [0]

    def push(t: float, x: float, v: float, phase: int) -> None:
        ts.append(t)
        xs.append(x)
        vs.append(v)
        ph.append(phase)

    x, v, t = 0.0, v_c, 0.0
    switched = gap(x, v) <= 0.0 and v > 0.0
    g_prev = gap(x, v)
    x_sw = v_sw = t_sw = float("nan")
    if switched:
        switched = False
        while t < t_max and v > 0.0 and x <= d:
            xn, vn = rk4_step(x, v, x_fc, omega, dt)
            g = gap(float(xn), float(vn))
            if g_prev <= 0.0 < g:
                s = -g_prev / (g - g_prev)
                x_sw, v_sw, t_sw = x + s * (float(xn) - x), v + s * (float(vn) - v), t + s * dt
                switched = 0.0 <= x_sw <= d and v_sw > 0.0
                x, v, t = x_sw, v_sw, t_sw
                push(t, x, v, 0)
                break
            x, v, t, g_prev = float(xn), float(vn), t + dt, g
            push(t, x, v, 0)
    reached, t_an, v_an = False, float("nan"), float("nan")
    if switched:
        while t < t_max and v > 0.0:
            xn, vn = rk4_step(x, v, x_fn, omega, dt)
            if float(xn) >= d:
                s = (d - x) / (float(xn) - x)
                v_an, t_an = v + s * (float(vn) - v), t + s * dt
                reached = v_an > 0.0
                x, v, t = d, v_an, t_an
                push(t, x, v, 1)
                break
            x, v, t = float(xn), float(vn), t + dt
            push(t, x, v, 1)
    va = np.asarray(vs)
    return SimulatedStep(
        switched=bool(switched), reached_apex=bool(reached), x_switch=float(x_sw),
        v_switch=float(v_sw), t_switch=float(t_sw), t_apex_n=float(t_an),
        v_at_apex_n=float(v_an), min_velocity=float(va.min()), t=np.asarray(ts),
        x=np.asarray(xs), v=va, phase=np.asarray(ph))


def lateral_turns_before_foot(delta_y: float, v_y: float, omega: float, dt: float = DT,
                              t_max: float = 4.0) -> bool:
    """Integrate a lateral stance phase from (y − y_foot = delta_y, ẏ = v_y) and report whether
    the lateral velocity reaches zero before the CoM crosses the stance foot's line (or it moves
    away from the foot from the start): the lateral balance condition behind (C.3)."""
    y, v, t = delta_y, v_y, 0.0
    towards = np.sign(v) == -np.sign(y)
    if not towards or v == 0.0:
        return True
    while t < t_max:
        yn, vn = rk4_step(y, v, 0.0, omega, dt)
        if np.sign(yn) != np.sign(delta_y):
            return False
        if np.sign(vn) != np.sign(v_y):
            return True
        y, v, t = float(yn), float(vn), t + dt
    return False
