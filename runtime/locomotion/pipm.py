"""The prismatic inverted pendulum model (PIPM): analytic solution and sagittal switching.

Thesis §2.1.1 and Appendix A. For one stance phase with the foot at ``p_foot`` the CoM obeys
(eq. 2.2)

    p̈ = ω² (p − p_foot),        ω = √(g / h_apex),

in the sagittal (x) and lateral (y) directions, and z̈ = a·ẍ vertically. The vertical motion is
constrained to the piecewise-linear CoM surface h = a(x − x_foot) + h_apex: substituting
z − z_foot = h into the moment balance (2.1) gives ẍ·h = (g + a·ẍ)(x − x_foot), i.e.
ẍ·h_apex = g·(x − x_foot), so the model is linear with the same ω for any slope ``a``.

Every function here accepts numpy arrays (broadcasting) as well as floats, so the keyframe decision
maker and the Monte Carlo evaluation can evaluate many candidates at once. Units are SI.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TypeAlias

import numpy as np
from numpy.typing import NDArray

G = 9.81
"""Gravitational acceleration (m/s²)."""

FloatArray: TypeAlias = NDArray[np.float64]
ArrayLike: TypeAlias = float | FloatArray


class PIPMError(ValueError):
    """A PIPM computation was asked for a state that the model cannot reach (e.g. a fall)."""


def omega_from_h_apex(h_apex: float, g: float = G) -> float:
    """ω = √(g / h_apex), the asymptote slope of the phase portrait (eq. 2.2)."""
    if not h_apex > 0.0:
        raise PIPMError(f"h_apex must be positive to define ω = √(g/h_apex); got {h_apex} m")
    return float(np.sqrt(g / h_apex))


def coefficients(p0: ArrayLike, v0: ArrayLike, p_foot: ArrayLike, omega: ArrayLike
                 ) -> tuple[ArrayLike, ArrayLike]:
    """A = ½((p0 − p_foot) + ṗ0/ω),  B = ½((p0 − p_foot) − ṗ0/ω)   (Appendix A)."""
    rel = np.subtract(p0, p_foot)
    return 0.5 * (rel + np.divide(v0, omega)), 0.5 * (rel - np.divide(v0, omega))


def state_at(p0: ArrayLike, v0: ArrayLike, p_foot: ArrayLike, omega: ArrayLike,
             t: ArrayLike) -> tuple[ArrayLike, ArrayLike]:
    """The analytic solution (A.1–A.2) from (p0, ṗ0) after time ``t``.

    p(t) = A e^{ωt} + B e^{−ωt} + p_foot,   ṗ(t) = ω (A e^{ωt} − B e^{−ωt}).
    """
    a, b = coefficients(p0, v0, p_foot, omega)
    ep = np.exp(np.multiply(omega, t))
    em = 1.0 / ep
    return a * ep + b * em + np.asarray(p_foot), np.multiply(omega, a * ep - b * em)


def time_between(p0: ArrayLike, v0: ArrayLike, p1: ArrayLike, v1: ArrayLike,
                 p_foot: ArrayLike, omega: ArrayLike) -> ArrayLike:
    """Time from (p0, ṗ0) to (p1, ṗ1) on one orbit (A.3–A.4).

    p + ṗ/ω − p_foot = 2A e^{ωt}, hence
    t = (1/ω) · log((p1 + ṗ1/ω − p_foot) / (p0 + ṗ0/ω − p_foot)).
    Both states must lie on the same orbit and on the branch where p + ṗ/ω − p_foot > 0
    (moving forward past or towards the foot).
    """
    num = np.subtract(p1, p_foot) + np.divide(v1, omega)
    den = np.subtract(p0, p_foot) + np.divide(v0, omega)
    if np.any(np.asarray(num) <= 0.0) or np.any(np.asarray(den) <= 0.0):
        raise PIPMError("time_between: states are not on the forward branch of the orbit "
                        "(p + ṗ/ω − p_foot must be positive, eq. A.4)")
    return np.asarray(np.log(num / den) / np.asarray(omega), dtype=float)


def orbital_energy(p: ArrayLike, v: ArrayLike, p_foot: ArrayLike, omega: ArrayLike) -> ArrayLike:
    """The conserved quantity of (A.6), written as ṗ² − ω²(p − p_foot)² = −4ABω²."""
    return np.asarray(np.square(v) - np.square(omega) * np.square(np.subtract(p, p_foot)),
                      dtype=float)


def orbit_velocity(p: ArrayLike, p0: ArrayLike, v0: ArrayLike, p_foot: ArrayLike,
                   omega: ArrayLike) -> ArrayLike:
    """ṗ = +√(ω²((p − p_foot)² − (p0 − p_foot)²) + ṗ0²), the forward branch of (A.7).

    Returns NaN where the radicand is negative (the orbit does not reach ``p``).
    """
    sq = np.square(omega) * (np.square(np.subtract(p, p_foot)) - np.square(np.subtract(p0, p_foot)))
    rad = sq + np.square(v0)
    with np.errstate(invalid="ignore"):
        return np.where(rad >= 0.0, np.sqrt(np.maximum(rad, 0.0)), np.nan)


def switch_position(x_apex_c: ArrayLike, x_foot_c: ArrayLike, v_apex_c: ArrayLike,
                    x_apex_n: ArrayLike, x_foot_n: ArrayLike, v_apex_n: ArrayLike,
                    omega: ArrayLike) -> ArrayLike:
    """Sagittal switching position, where the two stance orbits meet (A.8–A.9).

    x_switch = ½ (C / (x_foot,n − x_foot,c) + (x_foot,c + x_foot,n)),
    C = (x_apex,c − x_foot,c)² − (x_apex,n − x_foot,n)² + (v_apex,n² − v_apex,c²)/ω².

    ``v_apex_c`` is the sagittal velocity at ``x_apex_c`` (a true apex in straight walking; the
    rotated current state in steering walking, where x_apex,c ≠ x_foot,c).
    """
    step = np.subtract(x_foot_n, x_foot_c)
    if np.any(np.asarray(step) == 0.0):
        raise PIPMError("switch_position: x_foot,n = x_foot,c, the orbits never switch (A.8)")
    c = (np.square(np.subtract(x_apex_c, x_foot_c)) - np.square(np.subtract(x_apex_n, x_foot_n))
         + (np.square(v_apex_n) - np.square(v_apex_c)) / np.square(omega))
    return 0.5 * (c / step + np.add(x_foot_c, x_foot_n))


def switch_velocity(v_apex_c: ArrayLike, v_apex_n: ArrayLike, d: ArrayLike, omega: ArrayLike,
                    delta_c: ArrayLike = 0.0) -> ArrayLike:
    """v_switch = Ψ(v_apex,c, v_apex,n, d), the sagittal CoM velocity at the foot switch (§2.1.3).

    With x_apex,c = 0, x_foot,c = −delta_c, x_apex,n = x_foot,n = d (delta_c = 0 in straight
    walking), x_switch follows from (A.8) and Ψ is the forward branch of (A.7) on the current
    orbit: Ψ = √(ω²((x_switch − x_foot,c)² − delta_c²) + v_apex,c²).
    """
    x_sw = switch_position(0.0, np.negative(delta_c), v_apex_c, d, d, v_apex_n, omega)
    return orbit_velocity(x_sw, 0.0, v_apex_c, np.negative(delta_c), omega)


@dataclass(frozen=True)
class SagittalPlan:
    """One walking step in the sagittal phase space (apex c → switch → apex n), local frame.

    Positions are relative to the current CoM apex (x_apex,c = 0): the current foot is at
    ``x_foot_c`` and the next apex and foot at ``d``. ``t_fhws`` and ``t_shws`` are the first and
    second half walking step durations (Algorithm 1's t_FHWS, t_SHWS). Fields are arrays when the
    plan was computed for arrays of inputs.
    """

    d: ArrayLike
    v_apex_c: ArrayLike
    v_apex_n: ArrayLike
    omega: float
    x_foot_c: ArrayLike
    x_switch: ArrayLike
    v_switch: ArrayLike
    t_fhws: ArrayLike
    t_shws: ArrayLike

    @property
    def duration(self) -> ArrayLike:
        """Apex-to-apex time t_FHWS + t_SHWS."""
        return np.add(self.t_fhws, self.t_shws)


def plan_sagittal(d: ArrayLike, v_apex_c: ArrayLike, v_apex_n: ArrayLike, omega: float,
                  delta_c: ArrayLike = 0.0) -> SagittalPlan:
    """The sagittal phase-space plan of one step and its apex-to-apex timing (A.4, A.8).

    ``delta_c`` = x_apex,c − x_foot,c (0 for straight walking; Δy2,c·sin Δθ after a turn, see
    :func:`stride.runtime.locomotion.lateral.rotate_apex`). The switch must lie between the apexes
    (B.2): entries where it does not, or where the current orbit does not reach the switch, are
    NaN; callers screen candidates with :mod:`stride.runtime.locomotion.safety` first.
    """
    x_foot_c = np.negative(delta_c)
    x_sw = switch_position(0.0, x_foot_c, v_apex_c, d, d, v_apex_n, omega)
    v_sw = orbit_velocity(x_sw, 0.0, v_apex_c, x_foot_c, omega)
    ok = (x_sw >= 0.0) & (x_sw <= np.asarray(d)) & np.isfinite(v_sw) & (v_sw > 0.0)
    ok = ok & (np.asarray(v_apex_c) > 0.0) & (np.asarray(v_apex_n) > 0.0)
    w = float(omega)
    with np.errstate(invalid="ignore", divide="ignore"):
        num1 = x_sw - x_foot_c + v_sw / w
        den1 = -x_foot_c + np.asarray(v_apex_c) / w
        t1 = np.log(num1 / den1) / w
        num2 = np.asarray(v_apex_n) / w
        den2 = x_sw - np.asarray(d) + v_sw / w
        t2 = np.log(num2 / den2) / w
    nan = np.nan
    return SagittalPlan(
        d=d, v_apex_c=v_apex_c, v_apex_n=v_apex_n, omega=w, x_foot_c=x_foot_c,
        x_switch=np.where(ok, x_sw, nan), v_switch=np.where(ok, v_sw, nan),
        t_fhws=np.where(ok, t1, nan), t_shws=np.where(ok, t2, nan),
    )


@dataclass(frozen=True)
class CoMSurface:
    """The piecewise-linear CoM surface through two consecutive apexes (§2.1.1, Appendix A).

    The CoM height above the stance foot is h = a(x − x_foot) + h_apex with slope
    a = Δz_foot / d, so the CoM climbs (or descends) on a straight line from z_apex,c to
    z_apex,n = z_apex,c + Δz_foot while each stance phase keeps its apex height h_apex above its
    own foot. Positions relative to the current apex/foot (x_foot,c = 0).
    """

    d: float
    delta_z_foot: float
    h_apex: float
    z_foot_c: float = 0.0

    @property
    def a(self) -> float:
        """Slope a = Δz_foot / d of h = a(x − x_foot) + h_apex."""
        if self.d <= 0.0:
            raise PIPMError(f"CoM surface needs a positive step length d; got {self.d} m")
        return self.delta_z_foot / self.d

    def height(self, x: ArrayLike, x_foot: float = 0.0) -> ArrayLike:
        """h = a(x − x_foot) + h_apex above the foot at ``x_foot`` of the same stance phase."""
        return self.a * np.subtract(x, x_foot) + self.h_apex

    def z(self, x: ArrayLike) -> ArrayLike:
        """Global CoM height z(x) = z_foot,c + h_apex + a·x along the step."""
        return self.z_foot_c + self.h_apex + self.a * np.asarray(x)

    def z_dot(self, x_dot: ArrayLike) -> ArrayLike:
        """ż = a·ẋ on the surface (the third row of eq. 2.2 integrated once)."""
        return self.a * np.asarray(x_dot)
