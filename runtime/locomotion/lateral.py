"""Steering frames and the lateral phase-space plan with the Newton–Raphson foot search.

Thesis §2.1.1 ("the lateral phase-space parameters are searched for to adhere to the sagittal
phase-space plan"), §2.1.3 (Figure 2.2: a heading change Δθ introduces a new local frame) and
§2.1.4 (the lateral foot placement makes the lateral velocity zero at the next apex).

Sign conventions (local frame of the current step, y to the left, Δθ > 0 turns left):
Δy2 := y_apex − y_foot (the thesis' definition), Δy1 := y_waypoint − y_apex, so that
Δy1 + Δy2 = y_waypoint − y_foot is the signed foot-to-waypoint distance of Definition 2.1.3 and
Proposition 2.1.3.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from stride.runtime.locomotion.pipm import ArrayLike, PIPMError, SagittalPlan, state_at

NEWTON_TOLERANCE = 1e-4
"""Residual tolerance on the next-apex lateral velocity (m/s), as in the authors' planner."""
NEWTON_MAX_ITERATIONS = 150


@dataclass(frozen=True)
class RotatedApex:
    """The current apex state expressed in the next step's frame, rotated by Δθ (Figure 2.2).

    In the old frame the CoM is at the origin with velocity (v_apex,c, 0), the foot at
    (0, −Δy2,c) and the waypoint at (0, Δy1,c). Rotating by Δθ, (x', y') = R(−Δθ)(x, y):

    - sagittal: delta_x = x'_com − x'_foot = Δy2,c sin Δθ,  v_x = v_apex,c cos Δθ,
    - lateral:  delta_y = y'_com − y'_foot = Δy2,c cos Δθ,  v_y = −v_apex,c sin Δθ,
    - the waypoint line: y'_w = Δy1,c cos Δθ (CoM at y' = 0).
    """

    delta_x: ArrayLike
    v_x: ArrayLike
    delta_y: ArrayLike
    v_y: ArrayLike
    y_waypoint: ArrayLike


def rotate_apex(v_apex_c: ArrayLike, delta_y1_c: ArrayLike, delta_y2_c: ArrayLike,
                delta_theta: ArrayLike) -> RotatedApex:
    """Express the current apex state in the frame rotated by ``delta_theta`` (rad)."""
    s, c = np.sin(delta_theta), np.cos(delta_theta)
    return RotatedApex(
        delta_x=np.multiply(delta_y2_c, s), v_x=np.multiply(v_apex_c, c),
        delta_y=np.multiply(delta_y2_c, c), v_y=-np.multiply(v_apex_c, s),
        y_waypoint=np.multiply(delta_y1_c, c),
    )


def newton_raphson(residual: Callable[[np.ndarray], np.ndarray], x0: np.ndarray,
                   derivative: Callable[[np.ndarray], np.ndarray] | None = None,
                   tol: float = NEWTON_TOLERANCE, max_iter: int = NEWTON_MAX_ITERATIONS,
                   fd_step: float = 1e-6) -> tuple[np.ndarray, int]:
    """Solve residual(x) = 0 elementwise by Newton–Raphson: x ← x − r(x)/r'(x).

    ``derivative`` defaults to a central finite difference. Stops when every |r| < ``tol``;
    returns (x, iterations). Raises :class:`PIPMError` if it has not converged after ``max_iter``
    iterations or the derivative vanishes (no lateral foot placement exists).
    """
    x = np.array(x0, dtype=float, copy=True)
    for it in range(max_iter + 1):
        r = residual(x)
        if np.all(np.abs(r) < tol):
            return x, it
        if it == max_iter:
            break
        if derivative is not None:
            dr = derivative(x)
        else:
            dr = (residual(x + fd_step) - residual(x - fd_step)) / (2.0 * fd_step)
        if np.any(dr == 0.0):
            raise PIPMError("Newton–Raphson: zero derivative, the residual does not depend on "
                            "the foot placement (zero-duration phase?)")
        x = x - np.where(np.abs(r) < tol, 0.0, r / dr)
    raise PIPMError(f"Newton–Raphson did not converge to |r| < {tol} in {max_iter} iterations "
                    f"(max |r| = {float(np.max(np.abs(r))):.3g})")


@dataclass(frozen=True)
class LateralPlan:
    """Lateral half of one step in the next step's frame (CoM at y' = 0 at the current state).

    ``y_foot_n`` is the lateral foot placement found by Newton–Raphson, ``delta_y1_n`` and
    ``delta_y2_n`` the next apex's Δy1 and Δy2, ``v_y_apex_n`` the residual lateral velocity at the
    next apex (|·| < tolerance), ``y_switch``/``v_y_switch`` the lateral state at the switch.
    """

    y_foot_c: ArrayLike
    y_switch: ArrayLike
    v_y_switch: ArrayLike
    y_foot_n: ArrayLike
    y_apex_n: ArrayLike
    v_y_apex_n: ArrayLike
    delta_y1_n: ArrayLike
    delta_y2_n: ArrayLike
    iterations: int


def plan_lateral(sagittal: SagittalPlan, rotated: RotatedApex, tol: float = NEWTON_TOLERANCE,
                 max_iter: int = NEWTON_MAX_ITERATIONS) -> LateralPlan:
    """Lateral plan obeying the sagittal timing (§2.1.4), with the Newton–Raphson foot search.

    Phase c: ÿ = ω²(y − y_foot,c) for t_FHWS from (delta_y, v_y); phase n: ÿ = ω²(y − y_foot,n)
    for t_SHWS. The residual r(y_foot,n) = ẏ(t_FHWS + t_SHWS) (A.2) is driven to zero by
    Newton–Raphson with the exact derivative ∂r/∂y_foot,n = −ω sinh(ω t_SHWS). (The residual is
    affine in y_foot,n, so the search converges in one iteration to
    y_foot,n = y_switch + ẏ_switch / (ω tanh(ω t_SHWS)).)
    """
    w = sagittal.omega
    t1 = np.asarray(sagittal.t_fhws, dtype=float)
    t2 = np.asarray(sagittal.t_shws, dtype=float)
    if np.any(~np.isfinite(t1)) or np.any(~np.isfinite(t2)) or np.any(t2 <= 0.0):
        raise PIPMError("plan_lateral: the sagittal plan has no valid switch (screen the "
                        "keyframe transition with the safety theorems first)")
    y_foot_c = -np.asarray(rotated.delta_y, dtype=float)
    y_sw, v_sw = state_at(0.0, rotated.v_y, y_foot_c, w, t1)
    y_sw = np.asarray(y_sw, dtype=float) * np.ones_like(t1)
    v_sw = np.asarray(v_sw, dtype=float) * np.ones_like(t1)

    def residual(y_fn: np.ndarray) -> np.ndarray:
        return np.asarray(state_at(y_sw, v_sw, y_fn, w, t2)[1], dtype=float)

    def derivative(_: np.ndarray) -> np.ndarray:
        return np.asarray(-w * np.sinh(w * t2), dtype=float)

    y_fn, iterations = newton_raphson(residual, y_sw.copy(), derivative, tol, max_iter)
    y_an, v_an = state_at(y_sw, v_sw, y_fn, w, t2)
    y_an = np.asarray(y_an, dtype=float)
    return LateralPlan(
        y_foot_c=y_foot_c, y_switch=y_sw, v_y_switch=v_sw, y_foot_n=y_fn, y_apex_n=y_an,
        v_y_apex_n=np.asarray(v_an, dtype=float),
        delta_y1_n=np.asarray(rotated.y_waypoint) - y_an, delta_y2_n=y_an - y_fn,
        iterations=iterations,
    )


def next_apex(t_fhws: np.ndarray, t_shws: np.ndarray, delta_y: np.ndarray, v_y: np.ndarray,
              y_waypoint: np.ndarray, omega: float, tol: float = NEWTON_TOLERANCE,
              max_iter: int = NEWTON_MAX_ITERATIONS, rows: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """(Δy1,n, Δy2,n) of :func:`plan_lateral` for valid sagittal timings (finite, t_SHWS > 0)
    and the rotated state (``delta_y``, ``v_y``, ``y_waypoint`` of :class:`RotatedApex`): the
    same arithmetic, element by element — the same Newton–Raphson iterations with the exact
    derivative — with each half step's exponential computed once and none of the plan's other
    fields (what the horizon search keeps of thousands of candidate steps).  With ``rows``
    the rotated states are per starting state and ``rows`` names each step's (what depends
    on the start alone is computed once per start)."""
    w = float(omega)
    y_foot_c = np.negative(delta_y)
    rel = np.subtract(0.0, y_foot_c)
    vw = np.divide(v_y, w)
    a, b = 0.5 * (rel + vw), 0.5 * (rel - vw)
    if rows is not None:
        a, b, y_foot_c, y_waypoint = a[rows], b[rows], y_foot_c[rows], np.asarray(y_waypoint)[rows]
    ep = np.exp(np.multiply(w, t_fhws))
    em = 1.0 / ep
    aep, bem = a * ep, b * em
    y_sw = aep + bem + y_foot_c              # the lateral state at the switch (A.1–A.2)
    v_sw = np.multiply(w, aep - bem)
    ep = np.exp(np.multiply(w, t_shws))
    em = 1.0 / ep
    vw = np.divide(v_sw, w)
    x = np.array(y_sw, dtype=float, copy=True)
    dr: np.ndarray | None = None
    for it in range(max_iter + 1):
        rel = np.subtract(y_sw, x)
        a, b = 0.5 * (rel + vw), 0.5 * (rel - vw)
        aep, bem = a * ep, b * em
        r = np.multiply(w, aep - bem)           # ẏ at the next apex: the residual
        done = np.abs(r) < tol
        if done.all():
            y_an = aep + bem + x
            return np.asarray(y_waypoint) - y_an, y_an - x
        if it == max_iter:
            break
        if dr is None:
            dr = np.asarray(-w * np.sinh(w * t_shws), dtype=float)
        if np.any(dr == 0.0):
            raise PIPMError("Newton–Raphson: zero derivative, the residual does not depend on "
                            "the foot placement (zero-duration phase?)")
        x = x - np.where(done, 0.0, r / dr)
    raise PIPMError(f"Newton–Raphson did not converge to |r| < {tol} in {max_iter} iterations "
                    f"(max |r| = {float(np.max(np.abs(r))):.3g})")
