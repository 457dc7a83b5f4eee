"""The library of permissible turning sequences (thesis §3.3), checked from discrete states.

"These constraints ... are captured by generating a library of permissible turning sequences
based on discrete robot states that are known to meet the above constraints."  The action
planner starts a 90° turn at a cardinal heading with the second-shortest step when the turn
goes toward the stance foot (eq. 3.2) and with the fourth-shortest when it goes away from it
(eq. 3.1), then turns three more steps and walks on.  Whether such a sequence can be walked
is decided here by the keyframe decision maker planned over the whole sequence
(:func:`stride.runtime.locomotion.horizon.plan`: every transition passes Theorems
2.1.1–2.1.2, every foot lands within b_safety of its waypoint, Definition 2.1.3) from the
discrete states a walk starts in: standing on either foot, feet Δy2,d either side of the
waypoint, the CoM shifted to one of ``WEIGHT_SHIFTS`` beside the stance foot, then one to four
straight steps.

For Table 3.2's values the turn away from the stance foot can be walked and the turn toward it
cannot (the CoM enters the new frame behind the stance foot moving away from it laterally and
the lateral motion diverges before the next foot lands) — which is why the authors' action
specification forbids a turn toward the stance foot at a cardinal heading.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

from stride.runtime.locomotion import horizon
from stride.runtime.locomotion.keyframes import KeyframeParams

WEIGHT_SHIFTS = (0.05, 0.08, 0.11, 0.14, 0.17, 0.2)
"""|Δy2| (m) a standing keyframe may leave the CoM at beside the stance foot."""


@dataclass(frozen=True)
class TurnStarts:
    """Whether a 90° turn of ``delta_theta`` can be walked when it starts toward / away from
    the stance foot (eqs. 3.2 / 3.1), and with which first step lengths (m)."""

    delta_theta: float
    toward: bool
    away: bool
    inward: float
    outward: float


def sequence(p: KeyframeParams, straight: int, first: float, rest: float,
             delta_theta: float) -> list[horizon.Keyframe]:
    """``straight`` straight steps of ``rest``, the turn (``first``, then three ``rest``
    steps of ``delta_theta``) and two straight steps."""
    return ([(rest, 0.0)] * straight + [(first, delta_theta)] + [(rest, delta_theta)] * 3
            + [(rest, 0.0)] * 2)


def walkable(p: KeyframeParams, straight: int, first: float, rest: float,
             delta_theta: float, side: float) -> bool:
    """True when some standing weight shift has a safe velocity plan through
    :func:`sequence`; ``side`` −1 starts on the left stance foot, +1 on the right."""
    seq = sequence(p, straight, first, rest, delta_theta)
    f = p.delta_y2_d
    for m in WEIGHT_SHIFTS:
        if horizon.plan(p, seq, p.v_apex_min, side * (f - m), side * m).complete:
            return True
    return False


@lru_cache(maxsize=64)
def turn_starts(p: KeyframeParams, delta_theta: float) -> TurnStarts:
    """Check both turn starts of a left (Δθ > 0) or right turn after one to four straight
    steps from either stance foot (the turn goes toward the foot the robot then stands on, or
    away from it); the straight and the later turning steps use the library's middle step
    length."""
    steps = sorted(p.step_lengths)
    inward, outward = steps[1], steps[min(3, len(steps) - 1)]
    rest = p.middle_step_length
    toward = away = False
    for k in (1, 2, 3, 4):
        for side in (-1.0, 1.0):
            # the stance foot after k steps: the starting one when k is even
            stance_left = (side < 0) == (k % 2 == 0)
            is_toward = stance_left == (delta_theta > 0.0)
            if is_toward and not toward:
                toward = walkable(p, k, inward, rest, delta_theta, side)
            elif not is_toward and not away:
                away = walkable(p, k, outward, rest, delta_theta, side)
    return TurnStarts(delta_theta, toward, away, inward, outward)


def inward_turning_forbidden(p: KeyframeParams) -> bool:
    """True when, for some heading change of the library, the turn toward the stance foot
    cannot be walked while the one away from it can: the transition table then permits no
    turning step of the inward step length, so eq. 3.2 can never start a turn and every turn
    starts away from the stance foot (as the authors' action specification demands)."""
    for th in p.headings:
        if abs(th) < 1e-12 or not math.isfinite(th):
            continue
        ts = turn_starts(p, th)
        if ts.away and not ts.toward:
            return True
    return False
