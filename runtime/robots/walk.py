"""A walk planned by the phase-space planner, as scene frames (Cassie's CoM, feet, heading).

:func:`walk_frames` chains Algorithm 1 (:func:`~stride.runtime.locomotion.keyframes.
decide_next_apex_velocity`) over steps ``(d, Δθ)`` as :func:`~stride.runtime.locomotion.
plots.plan_walk` does, but keeps time and places every step in the world: step ``k`` is planned
in its own frame (x along the new heading ``θ_k + Δθ_k``, origin at the current apex, thesis
Figure 2.2), and the closed-form PIPM states (:func:`~stride.runtime.locomotion.pipm.state_at`)
are sampled at ``fps`` and rotated into the world.

The PIPM's feet are points and its contact switch instantaneous; for a robot the swing foot
lifts at one switch and lands, at the next foot placement, at the next, on a half-sine of
:data:`SWING_LIFT`; after the last switch the trailing foot comes alongside the last one by
the final apex, where the walk ends. The CoM runs :data:`COM_HEIGHT` above the ground of the
stance foot (Cassie's CoM when standing; the PIPM's ``h_apex`` of 0.985 m is the template's
apex height, which Cassie's legs cannot reach with the feet a step apart), blended linearly
from one foothold's ground to the next over each step (the CoM surface of §2.1.1). The
heading turns smoothly from the old to the new heading over each step's first half.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from stride.runtime.locomotion.keyframes import (
    TABLE_3_2,
    KeyframeDecision,
    KeyframeParams,
    UnsafeKeyframeError,
    decide_next_apex_velocity,
)
from stride.runtime.locomotion.pipm import state_at
from stride.runtime.robots.playback import SceneFrame

COM_HEIGHT = 0.861
"""Cassie's CoM above the ground when standing with the pelvis at 0.985 m (measured from
:func:`stride.runtime.robots.cassie.standing_pose`)."""
SWING_LIFT = 0.07
"""Peak height of a swing foot above the higher of its two footholds (m)."""

MAX_FOOT_SPREAD = 0.45
"""Path following: the lateral distance (m) between consecutive footholds beyond which a step
is penalised (Cassie's hips are 0.27 m apart; the planner's nominal gait spreads 0.4 m)."""
LOOKAHEAD = 0.6
"""Path following: how far ahead along the path (m) the walk steers for."""
NOMINAL_V_APEX = 0.45
"""Path following: the apex velocity (m/s) the walk starts at and keeps near."""
FOLLOW_LENGTHS = (0.21, 0.31, 0.38, 0.47)
"""Path following: the step lengths (of Table 3.2's) tried at each step."""

Ground = Callable[[float, float], float]
Obstacles = Callable[[float], dict[str, tuple[float, float]]]


@dataclass(frozen=True)
class _Step:
    t0: float  # time of apex c
    t1: float  # apex c → switch
    t2: float  # switch → apex n
    origin: np.ndarray  # apex c (world x, y)
    theta_old: float
    theta: float  # this step's frame heading
    x_foot_c: float
    y_foot_c: float
    v_x: float
    v_y: float
    x_switch: float
    y_switch: float
    v_switch: float
    v_y_switch: float
    d: float
    y_foot_n: float
    stance_c: str


def _rot(theta: float) -> np.ndarray:
    c, s = math.cos(theta), math.sin(theta)
    return np.array([[c, -s], [s, c]])


Chooser = Callable[[int, np.ndarray, float], Sequence[tuple[float, float]]]
"""Step ``k``'s candidates ``(d, Δθ)`` given the apex position and heading it starts from, in
order of preference; no candidates end the walk."""
Scorer = Callable[[np.ndarray, "_Step", KeyframeDecision], float]
"""The cost of a candidate step by the apex position it leads to, the step and Algorithm 1's
decision for it."""


def _step(d: float, dth: float, t0: float, origin: np.ndarray, theta: float, stance: str,
          v_apex: float, delta_y1: float, delta_y2: float,
          params: KeyframeParams) -> tuple[_Step, KeyframeDecision, np.ndarray]:
    """One planned step and the apex it ends at (raises UnsafeKeyframeError)."""
    dec = decide_next_apex_velocity(d, v_apex, delta_y1, delta_y2, params, dth)
    sag, lat = dec.sagittal, dec.lateral
    step = _Step(
        t0=t0,
        t1=float(np.asarray(sag.t_fhws).ravel()[0]),
        t2=float(np.asarray(sag.t_shws).ravel()[0]),
        origin=origin.copy(),
        theta_old=theta,
        theta=theta + dth,
        x_foot_c=float(np.asarray(sag.x_foot_c)),
        y_foot_c=float(np.asarray(lat.y_foot_c)),
        v_x=v_apex * math.cos(dth),
        v_y=-v_apex * math.sin(dth),
        x_switch=float(np.asarray(sag.x_switch).ravel()[0]),
        y_switch=float(np.asarray(lat.y_switch).ravel()[0]),
        v_switch=float(np.asarray(sag.v_switch).ravel()[0]),
        v_y_switch=float(np.asarray(lat.v_y_switch).ravel()[0]),
        d=float(d),
        y_foot_n=float(np.asarray(lat.y_foot_n).ravel()[0]),
        stance_c=stance,
    )
    y_apex_n = float(state_at(step.y_switch, step.v_y_switch, step.y_foot_n,
                              params.omega, step.t2)[0])
    return step, dec, origin + _rot(step.theta) @ np.array([step.d, y_apex_n])


def _plan(
    choose: Chooser,
    start: tuple[float, float],
    heading: float,
    v_apex: float,
    delta_y1: float,
    delta_y2: float,
    params: KeyframeParams,
    score: Scorer | None = None,
    waypoint_offset: float | None = None,
) -> list[_Step]:
    """Chain Algorithm 1 over the chosen steps: the first safe candidate, or with ``score``
    the safe candidate of least cost. An unsafe-only choice raises UnsafeKeyframeError.
    With ``waypoint_offset`` each step's lateral waypoint Δy1 is reset to that distance on
    the side of Δy2 (for a walk steered by its chooser, not by a lateral waypoint line)."""
    out: list[_Step] = []
    origin, theta, t0 = np.array(start, dtype=float), heading, 0.0
    stance = "right" if delta_y2 > 0 else "left"  # Δy2 = y_apex − y_foot
    while True:
        candidates = list(choose(len(out), origin, theta))
        if not candidates:
            return out
        best: tuple[float, _Step, KeyframeDecision, np.ndarray] | None = None
        error: UnsafeKeyframeError | None = None
        for d, dth in candidates:
            try:
                step, dec, nxt = _step(d, dth, t0, origin, theta, stance, v_apex, delta_y1,
                                       delta_y2, params)
            except UnsafeKeyframeError as exc:
                error = exc
                continue
            cost = score(nxt, step, dec) if score is not None else 0.0
            if best is None or cost < best[0]:
                best = (cost, step, dec, nxt)
            if score is None:
                break
        if best is None:
            assert error is not None
            raise error
        _, step, dec, origin = best
        out.append(step)
        theta, t0 = step.theta, t0 + step.t1 + step.t2
        stance = "left" if stance == "right" else "right"
        v_apex, delta_y1, delta_y2 = dec.v_apex_opt, dec.delta_y1_n, dec.delta_y2_n
        if waypoint_offset is not None:
            delta_y1 = math.copysign(waypoint_offset, delta_y2)


def _smooth(s: float) -> float:
    s = min(max(s, 0.0), 1.0)
    return 0.5 - 0.5 * math.cos(math.pi * s)


def walk_frames(
    steps: Sequence[tuple[float, float]],
    *,
    start: tuple[float, float] = (0.0, 0.0),
    heading: float = 0.0,
    v_apex: float = 0.45,
    delta_y1: float = 0.10,
    delta_y2: float = 0.14,
    fps: float = 30.0,
    ground: Ground | None = None,
    obstacles: Obstacles | None = None,
    params: KeyframeParams = TABLE_3_2,
) -> list[SceneFrame]:
    """Scene frames of the walk ``steps`` = [(d, Δθ), …] from the apex at ``start`` (world
    x, y) heading ``heading``, sampled at ``fps`` (see the module docstring). ``ground(x, y)``
    gives the ground height (default flat at 0); ``obstacles(t)`` the obstacles' positions.
    Raises :class:`~stride.runtime.locomotion.keyframes.UnsafeKeyframeError` for an unsafe
    step, as the planner does."""
    def choose(k: int, origin: np.ndarray, theta: float) -> list[tuple[float, float]]:
        return [(steps[k][0], steps[k][1])] if k < len(steps) else []

    plan = _plan(choose, start, heading, v_apex, delta_y1, delta_y2, params)
    return _sample(plan, fps, ground, obstacles, params)


def _sample(plan: list[_Step], fps: float, ground: Ground | None, obstacles: Obstacles | None,
            params: KeyframeParams) -> list[SceneFrame]:
    """Frames of a planned walk at ``fps``, from its first apex to its last."""
    if fps <= 0:
        raise ValueError(f"fps must be positive, got {fps}")
    if not plan:
        return []
    floor = ground or (lambda x, y: 0.0)
    w = params.omega

    def world(step: _Step, x: float, y: float) -> np.ndarray:
        return np.asarray(step.origin + _rot(step.theta) @ np.array([x, y]), dtype=float)

    # footholds: the stance foot of each step, then the last step's next foot
    holds = [world(s, s.x_foot_c, s.y_foot_c) for s in plan]
    holds.append(world(plan[-1], plan[-1].d, plan[-1].y_foot_n))
    first = plan[0]
    side = np.array([-math.sin(first.theta_old), math.cos(first.theta_old)])
    com0 = first.origin
    # the foot before the first: the stance foot mirrored across the CoM's line of travel
    before = holds[0] + 2 * side * float(side @ (com0 - holds[0]))
    holds.insert(0, before)  # holds[k] is the foot that lands at switch k-1 (k ≥ 1)
    last = plan[-1]
    end = last.t0 + last.t1 + last.t2
    # after the last switch the trailing foot comes alongside: the last foothold mirrored
    # across the line of travel through the final apex
    y_end = float(state_at(last.y_switch, last.v_y_switch, last.y_foot_n, w, last.t2)[0])
    com_end = world(last, last.d, y_end)
    side = np.array([-math.sin(last.theta), math.cos(last.theta)])
    holds.append(holds[-1] + 2 * side * float(side @ (com_end - holds[-1])))
    switch_times = [s.t0 + s.t1 for s in plan] + [end]
    n = int(math.floor(end * fps + 1e-9)) + 1
    frames = []
    k = 0
    for i in range(n):
        t = i / fps
        while k + 1 < len(plan) and t >= plan[k + 1].t0:
            k += 1
        s = plan[k]
        tau = t - s.t0
        if tau <= s.t1:
            x, _ = state_at(0.0, s.v_x, s.x_foot_c, w, tau)
            y, _ = state_at(0.0, s.v_y, s.y_foot_c, w, tau)
            stance_idx, swing_from, swing_to = k + 1, k, k + 2
            t_lift = switch_times[k - 1] if k else 0.0
            t_land = switch_times[k]
            stance = s.stance_c
        else:
            x, _ = state_at(s.x_switch, s.v_switch, s.d, w, tau - s.t1)
            y, _ = state_at(s.y_switch, s.v_y_switch, s.y_foot_n, w, tau - s.t1)
            stance_idx, swing_from, swing_to = k + 2, k + 1, k + 3
            t_lift, t_land = switch_times[k], switch_times[k + 1]
            stance = "left" if s.stance_c == "right" else "right"
        com_xy = world(s, float(x), float(y))
        stance_xy = holds[stance_idx]
        a, b = holds[swing_from], holds[swing_to]
        frac = (t - t_lift) / (t_land - t_lift) if t_land > t_lift else 1.0
        xy = a + (b - a) * _smooth(frac)
        za, zb = floor(*a), floor(*b)
        lift = SWING_LIFT * math.sin(math.pi * min(max(frac, 0.0), 1.0))
        z = za + (zb - za) * _smooth(frac) + lift
        swing = (float(xy[0]), float(xy[1]), z)
        stance_pos = (float(stance_xy[0]), float(stance_xy[1]), floor(*stance_xy))
        # the CoM rides COM_HEIGHT above the ground, blended from foothold c to foothold n
        z_c = floor(*holds[k + 1]) + COM_HEIGHT
        z_n = floor(*holds[k + 2]) + COM_HEIGHT
        blend = min(max(float(x) / s.d, 0.0), 1.0) if s.d > 0 else 1.0
        com = (float(com_xy[0]), float(com_xy[1]), z_c + (z_n - z_c) * blend)
        yaw = s.theta_old + (s.theta - s.theta_old) * _smooth(tau / s.t1 if s.t1 > 0 else 1.0)
        other = "left" if stance == "right" else "right"
        frames.append(
            SceneFrame(
                t=t,
                com=com,
                heading=yaw,
                stance=stance,
                feet={stance: stance_pos, other: swing},
                obstacles=dict(obstacles(t)) if obstacles else {},
            )
        )
    return frames


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


class _Polyline:
    """A path through points, by arc length."""

    def __init__(self, points: Sequence[tuple[float, float]]) -> None:
        self.p = np.array(points, dtype=float).reshape(-1, 2)
        seg = np.diff(self.p, axis=0)
        self.len = np.linalg.norm(seg, axis=1)
        self.s = np.concatenate([[0.0], np.cumsum(self.len)])

    @property
    def total(self) -> float:
        return float(self.s[-1])

    def at(self, s: float) -> np.ndarray:
        s = min(max(s, 0.0), self.total)
        k = min(int(np.searchsorted(self.s, s, side="right")) - 1, len(self.len) - 1)
        if k < 0 or self.len[k] == 0:
            return np.asarray(self.p[max(k, 0)], dtype=float)
        u = (s - self.s[k]) / self.len[k]
        return np.asarray(self.p[k] + u * (self.p[k + 1] - self.p[k]), dtype=float)

    def project(self, x: np.ndarray, s_min: float, window: float) -> float:
        """Arc length of the point of the path nearest ``x`` within ``[s_min, s_min + window]``."""
        best, best_d = s_min, math.inf
        for k in range(len(self.len)):
            lo, hi = self.s[k], self.s[k + 1]
            if hi < s_min or lo > s_min + window or self.len[k] == 0:
                continue
            d = self.p[k + 1] - self.p[k]
            u = float(np.clip((x - self.p[k]) @ d / (self.len[k] ** 2), 0.0, 1.0))
            s = float(np.clip(lo + u * self.len[k], s_min, s_min + window))
            dist = float(np.linalg.norm(self.at(s) - x))
            if dist < best_d:
                best, best_d = s, dist
        return best


def follow_path(
    waypoints: Sequence[tuple[float, float]],
    *,
    start: tuple[float, float],
    heading: float,
    fps: float = 30.0,
    ground: Ground | None = None,
    obstacles: Obstacles | None = None,
    lookahead: float = LOOKAHEAD,
    final_reach: float = 0.25,
    max_steps: int = 400,
    params: KeyframeParams = TABLE_3_2,
) -> tuple[list[SceneFrame], list[float]]:
    """Walk along the straight path from ``start`` through ``waypoints`` (world x, y), from the
    apex at ``start`` heading ``heading``, by pure pursuit: each step is the safe one
    (Algorithm 1's criteria) among Table 3.2's heading changes and :data:`FOLLOW_LENGTHS`
    whose next apex heads best for the path point ``lookahead`` metres beyond the CoM's
    projection on the path, with a regular gait (see the scoring). A waypoint is passed when
    the projection passes it; the walk ends within ``final_reach`` of the last. Returns the
    frames and the time each waypoint was passed."""
    lengths = sorted(set(FOLLOW_LENGTHS) & set(params.step_lengths)) or sorted(params.step_lengths)
    path = _Polyline([start, *waypoints])
    marks = path.s[1:]
    passed: list[int] = []
    progress_s = [0.0]

    def choose(k: int, origin: np.ndarray, theta: float) -> list[tuple[float, float]]:
        s = path.project(origin, progress_s[0], 2.0)
        progress_s[0] = s
        while len(passed) < len(marks) - 1 and s >= marks[len(passed)] - 1e-9:
            passed.append(k)
        near_end = s >= path.total - max(lookahead, final_reach)
        if (near_end and math.dist(origin, path.p[-1]) < final_reach) or k >= max_steps:
            while len(passed) < len(marks):
                passed.append(k)
            return []
        return [(d, h) for h in params.headings for d in lengths]

    def score(nxt: np.ndarray, step: _Step, dec: KeyframeDecision) -> float:
        mid = 0.5 * (step.origin + nxt)  # the sway-free path between two apexes
        s = path.project(mid, progress_s[0], 2.0)
        target = path.at(s + lookahead)
        off = float(np.linalg.norm(path.at(s) - mid))  # distance from the path
        err = abs(_wrap(math.atan2(target[1] - mid[1], target[0] - mid[0]) - step.theta))
        if s + lookahead >= path.total:  # the end in sight: head for it, no farther
            err = abs(_wrap(math.atan2(path.p[-1][1] - mid[1], path.p[-1][0] - mid[0])
                            - step.theta))
        # keep the gait regular: Δy2 near its nominal value (a foot under the CoM cannot
        # steer, Proposition 2.1.3) and the apex velocity mid-range
        sway = abs(abs(dec.delta_y2_n) - params.delta_y2_d)
        pace = abs(dec.v_apex_opt - NOMINAL_V_APEX)
        ahead = min(step.d, path.total - progress_s[0]) * math.cos(err)
        # footholds Cassie's legs can span: the new foot not too far beside the stance foot
        wide = max(0.0, abs(step.y_foot_n - step.y_foot_c) - MAX_FOOT_SPREAD)
        # and on alternate sides: the next stance foot on the other side of the CoM (else the
        # feet cross: Δy2 changes sign every step)
        crossed = 100.0 if (-step.y_foot_c) * dec.delta_y2_n >= 0 else 0.0
        return err + 2.0 * off + 5.0 * sway + 1.0 * pace - 0.5 * ahead + 20.0 * wide + crossed

    plan = _plan(choose, start, heading, NOMINAL_V_APEX, params.delta_y1_d, params.delta_y2_d,
                 params, score, waypoint_offset=params.delta_y1_d)
    while len(passed) < len(marks):
        passed.append(len(plan))
    frames = _sample(plan, fps, ground, obstacles, params)
    end = plan[-1].t0 + plan[-1].t1 + plan[-1].t2 if plan else 0.0
    times = [plan[k].t0 if k < len(plan) else end for k in passed]
    return frames, times
