"""Recovery from large sagittal perturbations by foot re-placement (thesis §3.6.3, eq. 3.3).

After a push during the current stance the CoM leaves its planned orbit. A position guard
x = x_switch (the nominal switching position, A.8) fixes the switch instant; the post-disturbance
velocity there, ẋ_switch,dist, follows from the perturbed orbit (A.7). The next foot is then
placed so that the next apex keeps the desired v_apex,n:

    x_foot,n = x_switch + (1/ω) · (ẋ_switch,dist² − v_apex,n²)^{1/2}.

(The thesis prints a "+" inside the root. With it, the orbit through (x_switch, ẋ_switch,dist)
about that foot has apex energy ẋ² − ω²(x_foot,n − x_switch)² = −v_apex,n² < 0: the CoM would
never reach the next apex. The "−" form is the one that satisfies (A.6) with apex velocity
v_apex,n; :func:`recover` can evaluate the printed form for comparison.)

If the foot lands in another fine cell than planned, the action planner is told so through the
nondeterministic transition flag t_nd ∈ {nominal, forward, backward} and the new waypoint (§3.2).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from stride.runtime.locomotion.pipm import PIPMError, orbit_velocity, switch_position

FINE_CELL = 2.70351 / 26.0
"""Fine grid cell size (m): the 2.70351 m coarse cell split 26 × 26 (thesis §3.2)."""


class TransitionFlag(enum.Enum):
    """The nondeterministic transition flag t_nd of the action planner (§3.2, Figure 3.7)."""

    NOMINAL = "nominal"
    FORWARD = "forward"
    BACKWARD = "backward"


class RecoveryError(PIPMError):
    """The perturbed CoM cannot be recovered by re-placing the next foot."""


@dataclass(frozen=True)
class RecoveryPlan:
    """The re-planned next foot and the signal for the action planner.

    Positions are relative to the current apex (x_apex,c = x_foot,c = 0). ``waypoint_shift`` is
    the number of fine cells the next waypoint moved (positive forward) and ``new_waypoint`` its
    sagittal position (= the new foot, since the next apex lies over it). ``maintains_v_apex`` is
    False when the CoM reaches the guard slower than v_apex,n: then the foot is placed at the
    guard and the next apex velocity drops to ``v_apex_n_achieved``.
    """

    x_switch: float
    v_switch_dist: float
    x_foot_n: float
    x_foot_n_nominal: float
    v_apex_n_achieved: float
    maintains_v_apex: bool
    t_nd: TransitionFlag
    waypoint_shift: int
    new_waypoint: float


def post_disturbance_switch_velocity(x_switch: float, x_p: float, v_p: float, x_foot_c: float,
                                     omega: float) -> float:
    """ẋ_switch,dist: the velocity at the position guard x = x_switch on the perturbed orbit
    through (x_p, v_p) about the current foot (A.7). Raises :class:`RecoveryError` if the
    perturbed CoM falls back before reaching the guard."""
    if v_p <= 0.0:
        raise RecoveryError(f"the perturbed CoM moves backwards (ẋ = {v_p:.3f} m/s): it cannot "
                            "reach the position guard x = x_switch")
    if x_p >= x_switch:
        return v_p  # already past the guard: switch now
    v = float(orbit_velocity(x_switch, x_p, v_p, x_foot_c, omega))
    if not math.isfinite(v) or (x_p < x_foot_c and v_p <= omega * (x_foot_c - x_p)):
        raise RecoveryError(
            f"the perturbed CoM (x = {x_p:.3f} m, ẋ = {v_p:.3f} m/s) is below the asymptote "
            f"ẋ = ω(x_foot − x) (ω = {omega:.3f} rad/s) and falls back before the position guard "
            f"x_switch = {x_switch:.3f} m")
    return v


def recover(d: float, v_apex_c: float, v_apex_n: float, omega: float, x_p: float, v_p: float,
            fine_cell: float = FINE_CELL, waypoint_offset: float = 0.5,
            printed_sign: bool = False) -> RecoveryPlan:
    """Re-place the next foot after a perturbation to (x_p, v_p) in the current stance (eq. 3.3).

    ``waypoint_offset`` ∈ [0, 1) is where the nominal waypoint sits inside its fine cell (0.5:
    the centroid). ``printed_sign`` evaluates the thesis' printed "+" form instead (see module).
    """
    if not 0.0 <= waypoint_offset < 1.0:
        raise ValueError(f"waypoint_offset must lie in [0, 1); got {waypoint_offset}")
    x_sw = float(switch_position(0.0, 0.0, v_apex_c, d, d, v_apex_n, omega))
    if not 0.0 <= x_sw <= d:
        raise RecoveryError(f"the nominal transition (d = {d} m, v_apex,c = {v_apex_c} m/s, "
                            f"v_apex,n = {v_apex_n} m/s) has no switch between its apexes "
                            "(Theorem 2.1.1); there is no position guard to recover with")
    v_dist = post_disturbance_switch_velocity(x_sw, x_p, v_p, 0.0, omega)
    if printed_sign:
        x_fn, v_ach, keeps = x_sw + math.sqrt(v_dist ** 2 + v_apex_n ** 2) / omega, math.nan, False
    elif v_dist >= v_apex_n:
        x_fn, v_ach, keeps = x_sw + math.sqrt(v_dist ** 2 - v_apex_n ** 2) / omega, v_apex_n, True
    else:
        x_fn, v_ach, keeps = x_sw, v_dist, False
    dx = x_fn - d
    shift = math.floor(waypoint_offset + dx / fine_cell)
    flag = (TransitionFlag.NOMINAL if shift == 0
            else TransitionFlag.FORWARD if shift > 0 else TransitionFlag.BACKWARD)
    return RecoveryPlan(x_switch=x_sw, v_switch_dist=v_dist, x_foot_n=x_fn, x_foot_n_nominal=d,
                        v_apex_n_achieved=v_ach, maintains_v_apex=keeps, t_nd=flag,
                        waypoint_shift=shift, new_waypoint=x_fn)
