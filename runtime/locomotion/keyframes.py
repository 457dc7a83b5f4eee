"""Keyframe parameters (Table 3.2) and the keyframe decision maker (Algorithm 1, thesis §2.1.4).

A locomotion keyframe (Definition 2.1.1) is k = (d, Δθ, Δz_foot, v_apex, z_apex): the high-level
action a_HL = (d, Δθ, Δz_foot) comes from the action planner, the low-level action
a_LL = (v_apex, z_apex) is chosen here. Algorithm 1 samples v_apex,n ∈ [v_apex,min, v_apex,max] in
steps of v_inc, plans each step (sagittal PSP for t_FHWS, t_SHWS; Newton–Raphson lateral search for
Δy1,n, Δy2,n) and keeps the velocity of least cost

    λ = c1·|Δy1,d − Δy1,n| + c2·|Δy2,d − Δy2,n|.

(The thesis writes λ without the absolute values; a signed sum is unbounded below, so the penalty
of *deviation* it describes is the absolute one.) The desired values are signed for the next
stance side: sign(Δy_d,n) = −sign(Δy1,c + Δy2,c) (Proposition 2.1.3 (ii)). Only candidates that
pass the safety criteria of :mod:`stride.runtime.locomotion.safety` are considered.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from stride.runtime.locomotion.lateral import LateralPlan, plan_lateral, rotate_apex
from stride.runtime.locomotion.pipm import G, SagittalPlan, omega_from_h_apex, plan_sagittal
from stride.runtime.locomotion.safety import check_transition, proposition_2_1_3, transition_safe


@dataclass(frozen=True)
class KeyframeParams:
    """Phase-space planner parameters; the defaults are the thesis' Table 3.2 (SI units, rad)."""

    v_apex_min: float = 0.20
    v_apex_max: float = 0.70
    v_inc: float = 0.01
    h_apex: float = 0.985
    delta_y1_d: float = 0.10
    delta_y1_d_steering: float = 0.0
    delta_y2_d: float = 0.14
    c1: float = 1.0
    c2: float = 1.0
    c1_steering: float = 7.0
    c2_steering: float = 4.0
    b_safety: float = 0.52
    step_lengths: tuple[float, ...] = (0.21, 0.28, 0.31, 0.38, 0.42, 0.43, 0.47, 0.52)
    headings: tuple[float, ...] = (0.0, math.radians(22.5), -math.radians(22.5))
    step_heights: tuple[float, ...] = (0.0, 0.1, -0.1, 0.2, -0.2)
    v_switch_max: float | None = None
    g: float = G

    @property
    def middle_step_length(self) -> float:
        """The library's middle step length (by length, the upper middle of an even count):
        the one its turning sequences are checked with and walks are padded with."""
        return sorted(self.step_lengths)[len(self.step_lengths) // 2]

    @property
    def omega(self) -> float:
        """ω = √(g / h_apex) (eq. 2.2); 3.156 rad/s for Table 3.2."""
        return omega_from_h_apex(self.h_apex, self.g)

    def velocity_samples(self) -> np.ndarray:
        """v_apex,n = v_apex,min, v_apex,min + v_inc, … ≤ v_apex,max (Algorithm 1's loop)."""
        if self.v_inc <= 0.0 or self.v_apex_max < self.v_apex_min:
            raise UnsafeKeyframeError(
                f"velocity sampling needs v_inc > 0 and v_apex,max ≥ v_apex,min; got v_inc = "
                f"{self.v_inc} m/s, range [{self.v_apex_min}, {self.v_apex_max}] m/s")
        n = int(math.floor((self.v_apex_max - self.v_apex_min) / self.v_inc + 1e-9)) + 1
        return self.v_apex_min + self.v_inc * np.arange(n, dtype=float)


TABLE_3_2 = KeyframeParams()
"""The nominal PSP parameter values of Table 3.2."""


class UnsafeKeyframeError(ValueError):
    """A keyframe (transition) that no safe low-level action can execute, with the reasons."""


@dataclass(frozen=True)
class KeyframeDecision:
    """Algorithm 1's output and everything it computed on the way.

    ``v_apex_opt`` is the chosen next apex velocity, ``sagittal``/``lateral`` the plan for it,
    ``tracking_ok`` whether Proposition 2.1.3 holds for it (if not, the action planner must take a
    lateral waypoint-correction transition, §3.6.2). ``candidates``, ``safe`` and ``costs`` are the
    sampled velocities, the safety mask and λ (∞ where unsafe).
    """

    v_apex_opt: float
    cost: float
    sagittal: SagittalPlan
    lateral: LateralPlan
    delta_y1_n: float
    delta_y2_n: float
    y_foot_n: float
    tracking_ok: bool
    candidates: np.ndarray = field(repr=False)
    safe: np.ndarray = field(repr=False)
    costs: np.ndarray = field(repr=False)


def _plans(d: float, v_apex_c: float, v_n: np.ndarray, delta_y1_c: float, delta_y2_c: float,
           delta_theta: float, omega: float) -> tuple[SagittalPlan, LateralPlan]:
    rot = rotate_apex(v_apex_c, delta_y1_c, delta_y2_c, delta_theta)
    sag = plan_sagittal(d, float(rot.v_x), v_n, omega, float(rot.delta_x))
    lat = plan_lateral(sag, rot)
    return sag, lat


def decide_next_apex_velocity(d: float, v_apex_c: float, delta_y1_c: float, delta_y2_c: float,
                              params: KeyframeParams = TABLE_3_2,
                              delta_theta: float = 0.0) -> KeyframeDecision:
    """Algorithm 1: the optimal next apex velocity for waypoint tracking (vectorised).

    Inputs d, v_apex,c, Δy1,c, Δy2,c (signed, see :mod:`~stride.runtime.locomotion.lateral`)
    and the heading change Δθ of the step. Raises :class:`UnsafeKeyframeError` when no sampled
    v_apex,n passes the safety criteria, saying which criterion fails.
    """
    omega = params.omega
    steering = abs(delta_theta) > 1e-12
    v_n = params.velocity_samples()
    safe = transition_safe(v_apex_c, v_n, d, delta_theta, delta_y2_c, omega,
                           params.v_switch_max)
    if not np.any(safe):
        reasons = []
        for v in (v_n[0], v_n[-1]):
            chk = check_transition(v_apex_c, float(v), d, omega, delta_theta, delta_y2_c,
                                   params.v_switch_max)
            reasons += [f"{x.criterion}: {x.message}" for x in chk.violations]
        raise UnsafeKeyframeError(
            f"no next apex velocity in [{params.v_apex_min}, {params.v_apex_max}] m/s is safe "
            f"for d = {d} m, Δθ = {math.degrees(delta_theta):.2f}°, v_apex,c = {v_apex_c} m/s; "
            + "; ".join(dict.fromkeys(reasons)))
    cand = v_n[safe]
    sag, lat = _plans(d, v_apex_c, cand, delta_y1_c, delta_y2_c, delta_theta, omega)
    side = -np.sign(delta_y1_c + delta_y2_c) or -1.0
    dy1_d = side * (params.delta_y1_d_steering if steering else params.delta_y1_d)
    dy2_d = side * params.delta_y2_d
    c1, c2 = (params.c1_steering, params.c2_steering) if steering else (params.c1, params.c2)
    lam = (c1 * np.abs(dy1_d - np.asarray(lat.delta_y1_n))
           + c2 * np.abs(dy2_d - np.asarray(lat.delta_y2_n)))
    lam = np.where(np.isfinite(lam), lam, np.inf)
    k = int(np.argmin(lam))  # first minimum, as the strict "<" of Algorithm 1
    costs = np.full(v_n.shape, np.inf)
    costs[safe] = lam
    v_opt = float(cand[k])
    sag_k, lat_k = _plans(d, v_apex_c, np.array([v_opt]), delta_y1_c, delta_y2_c, delta_theta,
                          omega)
    dy1_n = float(np.asarray(lat.delta_y1_n)[k])
    dy2_n = float(np.asarray(lat.delta_y2_n)[k])
    tracking = bool(proposition_2_1_3(delta_y1_c, delta_y2_c, dy1_n, dy2_n, params.b_safety,
                                      params.v_apex_min, params.v_apex_max, 0.0, omega))
    return KeyframeDecision(
        v_apex_opt=v_opt, cost=float(lam[k]), sagittal=sag_k, lateral=lat_k,
        delta_y1_n=dy1_n, delta_y2_n=dy2_n, y_foot_n=float(np.asarray(lat.y_foot_n)[k]),
        tracking_ok=tracking, candidates=v_n, safe=safe, costs=costs,
    )
