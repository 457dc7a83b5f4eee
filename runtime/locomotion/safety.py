"""Locomotion safety criteria: Theorems 2.1.1–2.1.2, Corollaries 1–2, v_switch ≤ v_max,
Definitions 2.1.3–2.1.4 and Proposition 2.1.3 (thesis §2.1.3–2.1.4, Appendices B–C).

All predicates are vectorised (numpy broadcasting) and return boolean arrays (or numpy bools).
Conventions follow :mod:`stride.runtime.locomotion.lateral`: Δy2 = y_apex − y_foot,
Δy1 = y_waypoint − y_apex, Δθ > 0 turns left; the theorems use magnitudes where the thesis
states them for magnitudes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.pipm import (
    ArrayLike,
    orbit_velocity,
    switch_position,
    switch_velocity,
)

_EPS = 1e-12


def apex_velocity_bounds(x_apex_c: ArrayLike, x_foot_c: ArrayLike, x_apex_n: ArrayLike,
                         x_foot_n: ArrayLike, omega: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """Bounds on v_apex,n² − v_apex,c² that keep x_apex,c ≤ x_switch ≤ x_apex,n (B.2–B.3).

    lower = ω²(x_apex,n − x_apex,c)(x_apex,c + x_apex,n − 2 x_foot,n),
    upper = ω²(x_apex,n − x_apex,c)(x_apex,c + x_apex,n − 2 x_foot,c).
    """
    w2 = np.square(omega)
    span = np.subtract(x_apex_n, x_apex_c)
    total = np.add(x_apex_c, x_apex_n)
    return (w2 * span * (total - 2.0 * np.asarray(x_foot_n)),
            w2 * span * (total - 2.0 * np.asarray(x_foot_c)))


def theorem_2_1_1(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike,
                  omega: ArrayLike) -> np.ndarray:
    """Straight walking (2.3): −ω²d² ≤ v_apex,n² − v_apex,c² ≤ ω²d²."""
    diff = np.square(v_apex_n) - np.square(v_apex_c)
    bound = np.square(omega) * np.square(d)
    return np.asarray((diff >= -bound - _EPS) & (diff <= bound + _EPS))


def steering_velocity_range(delta_y2_c: ArrayLike, delta_theta: ArrayLike,
                            omega: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """Theorem 2.1.2 (2.4): Δy2,c·ω·tan Δθ ≤ v_apex,c ≤ Δy2,c·ω / tan Δθ.

    The lower bound is (C.2), the sagittal CoM staying above its asymptote in the new frame; the
    upper bound is (C.3), the lateral CoM staying below its asymptote. Magnitudes |Δy2,c|, |Δθ| are
    used; for Δθ = 0 the range is [0, ∞).
    """
    t = np.tan(np.abs(delta_theta))
    k = np.abs(delta_y2_c) * np.asarray(omega)
    with np.errstate(divide="ignore"):
        upper = np.where(t > 0.0, k / np.where(t > 0.0, t, 1.0), np.inf)
    return k * t, upper


def theorem_2_1_2(v_apex_c: ArrayLike, delta_y2_c: ArrayLike, delta_theta: ArrayLike,
                  omega: ArrayLike) -> np.ndarray:
    """Steering walking (2.4): the current apex velocity lies within the steering range."""
    lo, hi = steering_velocity_range(delta_y2_c, delta_theta, omega)
    v = np.asarray(v_apex_c)
    return np.asarray((v >= np.asarray(lo) - _EPS) & (v <= np.asarray(hi) + _EPS))


def _steering_difference(v_apex_c: ArrayLike, v_apex_n: ArrayLike,
                         delta_theta: ArrayLike) -> ArrayLike:
    return np.square(v_apex_n) - np.square(np.multiply(v_apex_c, np.cos(delta_theta)))


def corollary_1(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike, delta_theta: ArrayLike,
                delta_y2_c: ArrayLike, omega: ArrayLike) -> np.ndarray:
    """(2.5): −ω²d² ≤ v_apex,n² − (v_apex,c cos Δθ)² ≤ ω²d₊², d₊² = d² + 2|Δy2,c| d sin|Δθ|.

    Applies when the rotated CoM is ahead of its foot (Δy2,c·sin Δθ > 0); it is (B.3) with
    x_apex,c − x_foot,c = |Δy2,c| sin|Δθ|.
    """
    diff = _steering_difference(v_apex_c, v_apex_n, delta_theta)
    w2 = np.square(omega)
    d2 = np.square(d)
    dp2 = d2 + 2.0 * np.abs(delta_y2_c) * np.asarray(d) * np.sin(np.abs(delta_theta))
    return np.asarray((diff >= -w2 * d2 - _EPS) & (diff <= w2 * dp2 + _EPS))


def corollary_2(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike, delta_theta: ArrayLike,
                delta_y2_c: ArrayLike, omega: ArrayLike) -> np.ndarray:
    """(2.6): −ω²d² ≤ v_apex,n² − (v_apex,c cos Δθ)² ≤ ω²d₋², d₋² = d² − 2|Δy2,c| d sin|Δθ|.

    Applies when the rotated CoM is behind its foot (Δy2,c·sin Δθ < 0). It is the stricter of the
    two corollaries and is the one to use when the stance side is not known.
    """
    diff = _steering_difference(v_apex_c, v_apex_n, delta_theta)
    w2 = np.square(omega)
    d2 = np.square(d)
    dm2 = d2 - 2.0 * np.abs(delta_y2_c) * np.asarray(d) * np.sin(np.abs(delta_theta))
    return np.asarray((diff >= -w2 * d2 - _EPS) & (diff <= w2 * dm2 + _EPS))


def switch_velocity_ok(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike, omega: ArrayLike,
                       v_max: float | None, delta_c: ArrayLike = 0.0) -> np.ndarray:
    """v_switch = Ψ(v_apex,c, v_apex,n, d) ≤ v_max (§2.1.3); always true when v_max is None."""
    if v_max is None:
        return np.ones(np.broadcast(v_apex_c, v_apex_n, d).shape, dtype=bool)
    v_sw = np.asarray(switch_velocity(v_apex_c, v_apex_n, d, omega, delta_c))
    return np.asarray(np.isfinite(v_sw) & (v_sw <= v_max + _EPS))


def transition_safe(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike,
                    delta_theta: ArrayLike, delta_y2_c: ArrayLike, omega: float,
                    v_max: float | None = None, stance_known: bool = True) -> np.ndarray:
    """All sagittal criteria of one keyframe transition, vectorised.

    Positive apex velocities and d > 0; for Δθ = 0 Theorem 2.1.1; for Δθ ≠ 0 Theorem 2.1.2 and the
    corollary matching the stance side (Corollary 1 if Δy2,c·sin Δθ > 0, else Corollary 2; with
    ``stance_known=False`` Corollary 2 for both); and v_switch ≤ v_max.
    """
    straight = np.abs(delta_theta) < _EPS
    ahead = np.multiply(delta_y2_c, np.sin(delta_theta)) > 0.0
    cor = np.where(ahead & stance_known,
                   corollary_1(v_apex_c, v_apex_n, d, delta_theta, delta_y2_c, omega),
                   corollary_2(v_apex_c, v_apex_n, d, delta_theta, delta_y2_c, omega))
    steer_ok = theorem_2_1_2(v_apex_c, delta_y2_c, delta_theta, omega) & cor
    ok = np.where(straight, theorem_2_1_1(v_apex_c, v_apex_n, d, omega), steer_ok)
    delta_c = np.multiply(delta_y2_c, np.sin(delta_theta))
    v_c_rot = np.multiply(v_apex_c, np.cos(delta_theta))
    ok = ok & switch_velocity_ok(v_c_rot, v_apex_n, d, omega, v_max, delta_c)
    positive = (np.asarray(v_apex_c) > 0.0) & (np.asarray(v_apex_n) > 0.0) & (np.asarray(d) > 0.0)
    return np.asarray(ok & positive)


def screen(v_apex_c: np.ndarray, v_apex_n: np.ndarray, d: float, delta_theta: float,
           delta_y2_c: np.ndarray, omega: float, v_max: float | None
           ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
    """:func:`transition_safe` (stance known) of one keyframe (scalar d, Δθ) over a grid of
    transitions, with the switch it computed kept: (safe, x_switch, v_switch), the switch of
    the rotated state (None without ``v_max``), so the sagittal plans of the safe transitions
    need not solve A.8 again.  Only the criteria that apply are evaluated (Theorem 2.1.1 when
    straight; else Theorem 2.1.2 and the corollary of the stance side), each with the same
    arithmetic as :func:`transition_safe`, so ``safe`` equals it element by element."""
    if abs(delta_theta) < _EPS:
        ok = theorem_2_1_1(v_apex_c, v_apex_n, d, omega)
    else:
        ahead = np.multiply(delta_y2_c, np.sin(delta_theta)) > 0.0
        diff = _steering_difference(v_apex_c, v_apex_n, delta_theta)
        w2 = np.square(omega)
        d2 = np.square(d)
        spread = 2.0 * np.abs(delta_y2_c) * np.asarray(d) * np.sin(np.abs(delta_theta))
        # Corollary 1 ahead of the foot (d₊²), Corollary 2 behind it (d₋²)
        upper = np.where(ahead, w2 * (d2 + spread), w2 * (d2 - spread))
        ok = theorem_2_1_2(v_apex_c, delta_y2_c, delta_theta, omega) & (
            (diff >= -w2 * d2 - _EPS) & (diff <= upper + _EPS))
    x_sw: np.ndarray | None = None
    v_sw: np.ndarray | None = None
    if v_max is not None:
        delta_c = np.multiply(delta_y2_c, np.sin(delta_theta))
        v_c_rot = np.multiply(v_apex_c, np.cos(delta_theta))
        x_sw = np.asarray(switch_position(0.0, np.negative(delta_c), v_c_rot, d, d, v_apex_n,
                                          omega))
        v_sw = np.asarray(orbit_velocity(x_sw, 0.0, v_c_rot, np.negative(delta_c), omega))
        ok = ok & (np.isfinite(v_sw) & (v_sw <= v_max + _EPS))
    positive = (np.asarray(v_apex_c) > 0.0) & (np.asarray(v_apex_n) > 0.0) & (np.asarray(d) > 0.0)
    return np.asarray(ok & positive), x_sw, v_sw


def max_heading_change(omega: float, delta_y2: float, v_apex_min: float,
                       v_apex_max: float) -> float:
    """Largest |Δθ| (rad) for which Theorem 2.1.2 holds for every v_apex,c ∈ [v_min, v_max].

    From (2.4): tan Δθ ≤ v_min / (ω Δy2) and tan Δθ ≤ ω Δy2 / v_max, so
    Δθ_max = min(atan(v_min/(ω Δy2)), atan(ω Δy2 / v_max)) (§3.3's bound).
    """
    k = abs(delta_y2) * omega
    if k <= 0.0 or v_apex_min <= 0.0 or v_apex_max < v_apex_min:
        return 0.0
    return min(math.atan(v_apex_min / k), math.atan(k / v_apex_max))


def viable_delta_y1(delta_y1: ArrayLike, delta_y2: ArrayLike, b_safety: float) -> np.ndarray:
    """Definition 2.1.3: Δy1 ∈ R_Δy1 ⇔ |Δy1 + Δy2| ≤ b_safety (foot-to-waypoint distance)."""
    return np.asarray(np.abs(np.add(delta_y1, delta_y2)) <= b_safety + _EPS)


def viable_delta_y2_range(v_apex_min: float, v_apex_max: float, delta_theta: float,
                          omega: float) -> tuple[float, float]:
    """Definition 2.1.4: v_max·tan Δθ/ω ≤ |Δy2| ≤ v_min/(ω·tan Δθ); [0, ∞) when Δθ = 0."""
    t = math.tan(abs(delta_theta))
    if t == 0.0:
        return 0.0, math.inf
    return v_apex_max * t / omega, v_apex_min / (omega * t)


def viable_delta_y2(delta_y2: ArrayLike, v_apex_min: float, v_apex_max: float,
                    delta_theta: float, omega: float) -> np.ndarray:
    """Δy2 ∈ R_Δy2 (Definition 2.1.4)."""
    lo, hi = viable_delta_y2_range(v_apex_min, v_apex_max, delta_theta, omega)
    m = np.abs(delta_y2)
    return np.asarray((m >= lo - _EPS) & (m <= hi + _EPS))


def proposition_2_1_3(delta_y1_c: ArrayLike, delta_y2_c: ArrayLike, delta_y1_n: ArrayLike,
                      delta_y2_n: ArrayLike, b_safety: float, v_apex_min: float,
                      v_apex_max: float, delta_theta: float, omega: float) -> np.ndarray:
    """Proposition 2.1.3: viable lateral waypoint tracking for one walking step.

    (i) Δy1,n ∈ R_Δy1 and Δy2,n ∈ R_Δy2; (ii) sign(Δy1,n + Δy2,n) = −sign(Δy1,c + Δy2,c), so the
    waypoint stays between consecutive lateral foot placements.
    """
    inside = viable_delta_y1(delta_y1_n, delta_y2_n, b_safety) & viable_delta_y2(
        delta_y2_n, v_apex_min, v_apex_max, delta_theta, omega)
    alternates = np.sign(np.add(delta_y1_n, delta_y2_n)) == -np.sign(np.add(delta_y1_c, delta_y2_c))
    return np.asarray(inside & alternates & (np.sign(np.add(delta_y1_c, delta_y2_c)) != 0))


@dataclass(frozen=True)
class Violation:
    """One failed criterion: which one (e.g. "Theorem 2.1.1") and why, with the numbers."""

    criterion: str
    message: str


@dataclass(frozen=True)
class TransitionCheck:
    """The verdict on one keyframe transition with every violated criterion."""

    violations: tuple[Violation, ...] = field(default_factory=tuple)

    @property
    def ok(self) -> bool:
        return not self.violations


def check_transition(v_apex_c: float, v_apex_n: float, d: float, omega: float,
                     delta_theta: float = 0.0, delta_y2_c: float = 0.0,
                     v_max: float | None = None) -> TransitionCheck:
    """Explain a single transition: every criterion it fails, with the computed bounds."""
    out: list[Violation] = []
    if v_apex_c <= 0.0 or v_apex_n <= 0.0 or d <= 0.0:
        out.append(Violation("domain", f"apex velocities and d must be positive (v_apex,c = "
                             f"{v_apex_c} m/s, v_apex,n = {v_apex_n} m/s, d = {d} m)"))
        return TransitionCheck(tuple(out))
    w2d2 = omega ** 2 * d ** 2
    if abs(delta_theta) < _EPS:
        diff = v_apex_n ** 2 - v_apex_c ** 2
        if not bool(theorem_2_1_1(v_apex_c, v_apex_n, d, omega)):
            out.append(Violation("Theorem 2.1.1", (
                f"v_apex,n² − v_apex,c² = {diff:.4f} m²/s² is outside ±ω²d² = ±{w2d2:.4f} m²/s² "
                f"(ω = {omega:.3f} rad/s, d = {d:.3f} m): the switch would not lie between the "
                "two apexes")))
    else:
        lo, hi = steering_velocity_range(delta_y2_c, delta_theta, omega)
        if not bool(theorem_2_1_2(v_apex_c, delta_y2_c, delta_theta, omega)):
            out.append(Violation("Theorem 2.1.2", (
                f"v_apex,c = {v_apex_c:.3f} m/s is outside [{float(lo):.3f}, {float(hi):.3f}] m/s "
                f"= [Δy2·ω·tanΔθ, Δy2·ω/tanΔθ] for Δθ = {math.degrees(delta_theta):.2f}°, "
                f"Δy2 = {delta_y2_c:.3f} m, ω = {omega:.3f} rad/s")))
        ahead = delta_y2_c * math.sin(delta_theta) > 0.0
        cor_ok = (corollary_1 if ahead else corollary_2)(
            v_apex_c, v_apex_n, d, delta_theta, delta_y2_c, omega)
        if not bool(cor_ok):
            name = "Corollary 1" if ahead else "Corollary 2"
            out.append(Violation(name, (
                f"v_apex,n² − (v_apex,c cosΔθ)² = "
                f"{v_apex_n ** 2 - (v_apex_c * math.cos(delta_theta)) ** 2:.4f} m²/s² is outside "
                f"the steering bounds for d = {d:.3f} m, Δθ = {math.degrees(delta_theta):.2f}°")))
    if v_max is not None:
        delta_c = delta_y2_c * math.sin(delta_theta)
        v_sw = float(switch_velocity(v_apex_c * math.cos(delta_theta), v_apex_n, d, omega,
                                     delta_c))
        if not (math.isfinite(v_sw) and v_sw <= v_max + _EPS):
            out.append(Violation("v_switch ≤ v_max", (
                f"v_switch = Ψ(v_apex,c, v_apex,n, d) = {v_sw:.3f} m/s exceeds "
                f"v_max = {v_max:.3f} m/s")))
    return TransitionCheck(tuple(out))
