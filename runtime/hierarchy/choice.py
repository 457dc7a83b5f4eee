"""The next apex velocity of a keyframe, Algorithm 1 with the two constraints the hierarchy
relies on (thesis §2.1.4, §3.3):

* Definition 2.1.3: the foot-to-waypoint distance |Δy1,n + Δy2,n| stays within b_safety —
  the action planner's keep-out bands assume it ("algorithm 1 ensures that the distance
  between l_r,f and the robot's desired foot placement does not exceed b_safety");
* viability: from the chosen next apex the same keyframe again has a safe next apex velocity
  (a one-step lookahead: during a turning sequence the next keyframe is the same turn).

Among the sampled v_apex,n that pass the safety criteria (Theorems 2.1.1–2.1.2, v_switch) and
both constraints, the least λ = c1|Δy1,d − Δy1,n| + c2|Δy2,d − Δy2,n| is taken, as in
Algorithm 1 (:func:`stride.runtime.locomotion.keyframes.decide_next_apex_velocity`, which
the hierarchy falls back to — and reports — when no candidate meets the constraints).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from stride.runtime.locomotion.keyframes import KeyframeParams
from stride.runtime.locomotion.lateral import LateralPlan, plan_lateral, rotate_apex
from stride.runtime.locomotion.pipm import SagittalPlan, plan_sagittal
from stride.runtime.locomotion.safety import transition_safe


@dataclass(frozen=True)
class Choice:
    v_apex_n: float
    delta_y1_n: float
    delta_y2_n: float
    cost: float
    sagittal: SagittalPlan
    lateral: LateralPlan
    constrained: bool
    """False when no candidate met b_safety and viability (the least-λ safe one is returned)."""


def _plans(d: float, v_c: float, v_n: np.ndarray, dy1: np.ndarray | float,
           dy2: np.ndarray | float, dtheta: float, omega: float
           ) -> tuple[SagittalPlan, LateralPlan]:
    rot = rotate_apex(v_c, dy1, dy2, dtheta)
    sag = plan_sagittal(d, np.asarray(rot.v_x, dtype=float) * np.ones_like(v_n), v_n, omega,
                        np.asarray(rot.delta_x, dtype=float) * np.ones_like(v_n))
    return sag, plan_lateral(sag, rot)


def _cost(p: KeyframeParams, dtheta: float, dy1_c: float, dy2_c: float, y1: np.ndarray,
          y2: np.ndarray) -> np.ndarray:
    steering = abs(dtheta) > 1e-12
    side = -np.sign(dy1_c + dy2_c) or -1.0
    dy1_d = side * (p.delta_y1_d_steering if steering else p.delta_y1_d)
    dy2_d = side * p.delta_y2_d
    c1, c2 = (p.c1_steering, p.c2_steering) if steering else (p.c1, p.c2)
    return np.asarray(c1 * np.abs(dy1_d - y1) + c2 * np.abs(dy2_d - y2))


def choose(p: KeyframeParams, d: float, v_c: float, dy1_c: float, dy2_c: float,
           dtheta: float) -> Choice | None:
    """The constrained Algorithm 1 choice, or None when no sampled velocity is safe."""
    w = p.omega
    v = p.velocity_samples()
    safe = np.asarray(transition_safe(v_c, v, d, dtheta, dy2_c, w, p.v_switch_max))
    if not safe.any():
        return None
    cand = v[safe]
    sag, lat = _plans(d, v_c, cand, dy1_c, dy2_c, dtheta, w)
    y1 = np.asarray(lat.delta_y1_n, dtype=float)
    y2 = np.asarray(lat.delta_y2_n, dtype=float)
    lam = _cost(p, dtheta, dy1_c, dy2_c, y1, y2)
    lam = np.where(np.isfinite(lam), lam, np.inf)
    ok = np.abs(y1 + y2) <= p.b_safety
    # viability: the same keyframe from each candidate's next apex has a safe continuation
    # (kept_next: one that also keeps b_safety)
    # (all candidates at once: rows = this step's candidate, columns = the next step's)
    nxt = np.asarray(transition_safe(cand[:, None], v[None, :], d, dtheta, y2[:, None], w,
                                     p.v_switch_max))
    viable = nxt.any(axis=1)
    kept_next = np.zeros_like(ok)
    rows, cols = np.nonzero(nxt & ok[:, None])
    if len(rows):
        vc = cand[rows]
        rot = rotate_apex(vc, y1[rows], y2[rows], dtheta)
        sag2 = plan_sagittal(d, np.asarray(rot.v_x, dtype=float), v[cols], w,
                             np.asarray(rot.delta_x, dtype=float))
        fine = np.isfinite(np.asarray(sag2.t_fhws)) & np.isfinite(np.asarray(sag2.t_shws))
        if fine.any():
            sub = np.nonzero(fine)[0]
            rot_s = rotate_apex(vc[sub], y1[rows][sub], y2[rows][sub], dtheta)
            sag_s = plan_sagittal(d, np.asarray(rot_s.v_x, dtype=float), v[cols][sub], w,
                                  np.asarray(rot_s.delta_x, dtype=float))
            lat2 = plan_lateral(sag_s, rot_s)
            reach2 = np.abs(np.asarray(lat2.delta_y1_n) + np.asarray(lat2.delta_y2_n))
            good_rows = rows[sub][reach2 <= p.b_safety]
            kept_next[np.unique(good_rows)] = True
    constrained = bool((ok & viable).any())
    reach = np.abs(y1 + y2)
    for tier in (ok & kept_next, ok & viable):
        if tier.any():
            k = int(np.argmin(np.where(tier, lam, np.inf)))
            break
    else:
        # nothing keeps b_safety: the viable velocity with the smallest foot-to-waypoint
        # distance (never a diverging lateral plan for the sake of λ)
        k = int(np.argmin(np.where(viable, reach, np.inf) if viable.any() else reach))
    one = np.array([cand[k]])
    sag_k, lat_k = _plans(d, v_c, one, dy1_c, dy2_c, dtheta, w)
    return Choice(float(cand[k]), float(y1[k]), float(y2[k]), float(lam[k]), sag_k, lat_k,
                  constrained)


def turning_viable(p: KeyframeParams, first: float, rest: float, dtheta: float,
                   pre: tuple[float, ...]) -> bool:
    """A 90° turn — ``first``, then three ``rest`` steps of ``dtheta`` each, then two straight
    ``rest`` steps — walked from standing after the straight steps ``pre``, with a safe next
    apex velocity at every step (the §3.3 "library of permissible turning sequences", checked
    from these discrete starting states)."""
    v, dy1, dy2 = p.v_apex_min, -p.delta_y1_d, -p.delta_y2_d
    plan = [(d, 0.0) for d in pre] + [(first, dtheta)] + [(rest, dtheta)] * 3 + [(rest, 0.0)] * 2
    for d, th in plan:
        c = choose(p, d, v, dy1, dy2, th)
        if c is None:
            return False
        v, dy1, dy2 = c.v_apex_n, c.delta_y1_n, c.delta_y2_n
    return True


def choice_at(p: KeyframeParams, d: float, v_c: float, dy1_c: float, dy2_c: float,
              dtheta: float, v_n: float) -> Choice | None:
    """The plans of one keyframe for a given next apex velocity ``v_n`` (chosen by the
    horizon planner, :mod:`stride.runtime.locomotion.horizon`); None when the transition is
    not safe (Theorems 2.1.1–2.1.2) or its sagittal plan has no switch."""
    w = p.omega
    one = np.array([v_n])
    if not bool(np.asarray(transition_safe(v_c, one, d, dtheta, dy2_c, w, p.v_switch_max))[0]):
        return None
    rot = rotate_apex(v_c, dy1_c, dy2_c, dtheta)
    sag = plan_sagittal(d, np.asarray(rot.v_x, dtype=float) * np.ones(1), one, w,
                        np.asarray(rot.delta_x, dtype=float) * np.ones(1))
    t1, t2 = np.asarray(sag.t_fhws), np.asarray(sag.t_shws)
    if not (np.isfinite(t1).all() and np.isfinite(t2).all() and (t2 > 0).all()):
        return None
    lat = plan_lateral(sag, rot)
    y1 = float(np.asarray(lat.delta_y1_n).reshape(-1)[0])
    y2 = float(np.asarray(lat.delta_y2_n).reshape(-1)[0])
    lam = float(_cost(p, dtheta, dy1_c, dy2_c, np.array([y1]), np.array([y2]))[0])
    return Choice(float(v_n), y1, y2, lam, sag, lat, abs(y1 + y2) <= p.b_safety)
