"""The middle level of the hierarchy: one action-planner action → one keyframe for the
phase-space planner (Algorithm 1), executed in the world frame (thesis §2.1.4, §3.6.2–3.6.3).

Each step the keyframe decision maker picks the next apex velocity for the keyframe
(d, Δθ, Δz_foot) — planned over the keyframes the action planner will command next
(:mod:`stride.runtime.locomotion.horizon`, the preview of :mod:`.preview`), so that the robot
is fast enough before a turn and slow enough in it — and yields the sagittal and lateral
phase-space plans; they are sampled analytically (PIPM, A.1–A.2) into a CoM trajectory, and
the next foot lands at (d, y_foot,n) in the step's frame.  The step's apex is anchored at the
action planner's waypoint (the fine cell's centre), so the CoM follows the high-level plan; the
lateral offset Δy1 between waypoint and apex comes from the lateral plan.  Every step is checked
against the safety criteria (Theorems 2.1.1–2.1.2, v_switch, Definition 2.1.3 b_safety).

A waypoint correction (§3.6.2) is reported when Algorithm 1 cannot keep lateral tracking
(Proposition 2.1.3) on the last step of a turn; a sagittal push runs the recovery of eq. 3.3,
whose foot re-placement shifts the waypoint forward or backward (t_nd).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from stride.runtime.hierarchy.choice import Choice, choice_at, choose
from stride.runtime.locomotion import horizon, restart
from stride.runtime.locomotion.keyframes import KeyframeParams
from stride.runtime.locomotion.pipm import state_at
from stride.runtime.locomotion.recovery import RecoveryError, recover
from stride.runtime.locomotion.safety import check_transition, proposition_2_1_3


def _f(x: object) -> float:
    """A scalar from a plan field (plans computed for one candidate hold 1-element arrays)."""
    return float(np.asarray(x, dtype=float).reshape(-1)[0])


SAMPLES = 8
"""CoM samples per half step kept for the trajectory (figures, playback)."""
HORIZON = 8
"""Keyframes (this one and the previewed ones) the apex velocities are planned over."""
WEIGHT_SHIFTS = restart.WEIGHT_SHIFTS
"""|Δy2| (m) a standing keyframe may leave the CoM at beside the stance foot."""
_SHIFTS: dict[object, float | None] = {}
"""Memo of :meth:`Walker.shift_weight`'s choices (the same stand is met again and again: every
standing keyframe while the navigation planner says stop)."""
_PLANS: dict[object, horizon.HorizonPlan] = {}
"""Memo of the horizon plans :meth:`Walker.decide` asks for: a plan is a function of the model,
the keyframes, the apex and the futures it settles for, and the same walks recur path after
path (floats keyed by value and sign: −0.0 and 0.0 are not merged).  Emptied when it reaches
``PLAN_MEMO_LIMIT`` entries (about 150 a path), so a long campaign's memory stays bounded."""
PLAN_MEMO_LIMIT = 20_000
NEAR_FOOT_SHIFTS = (0.02,)
"""Weight shifts nearer the stance foot, used only when the plan they start leaves the robot
where it can restart after the next stand (``restarts`` of :meth:`Walker.shift_weight`)."""


def _exact(x: float) -> tuple[float, float]:
    """A float as a memo key: its value and its sign (0.0 == −0.0, but they may compute
    differently)."""
    return float(x), math.copysign(1.0, x)


def plan(p: KeyframeParams, ahead: Sequence[horizon.Keyframe], v: float, dy1: float,
         dy2: float, settle_at: int | None = None,
         futures: tuple[tuple[horizon.Keyframe, ...], ...] = ()) -> horizon.HorizonPlan:
    """:func:`.horizon.plan` from the apex (v, Δy1, Δy2), settling after keyframe
    ``settle_at`` for ``futures`` (:func:`.restart.restartable`) when given; memoised
    (:data:`_PLANS`)."""
    key = (p, tuple((_exact(d), _exact(t)) for d, t in ahead), _exact(v), _exact(dy1),
           _exact(dy2), settle_at, futures)
    got = _PLANS.get(key)
    if got is None:
        settle: horizon.Settle | None = None
        if settle_at is not None:
            settle = (settle_at, lambda y1, y2, sep: restart.restartable(p, futures, y1, y2, sep))
        if len(_PLANS) >= PLAN_MEMO_LIMIT:
            _PLANS.clear()
        got = _PLANS[key] = horizon.plan(p, ahead, v, dy1, dy2, settle=settle)
    return got


def padded(keyframes: Sequence[horizon.Keyframe], n: int, d: float) -> list[horizon.Keyframe]:
    """The first ``n`` keyframes, padded with straight steps: beyond the preview (a crossing
    or a stand ends it) the walk is assumed to go on straight with the last step length
    (``d`` if there is none), so no velocity is chosen that only survives the steps the
    preview happens to show."""
    out = list(keyframes)[:n]
    pad = (out[-1][0] if out else d, 0.0)
    return out + [pad] * (n - len(out))


@dataclass(frozen=True)
class Push:
    """A sagittal perturbation during a step: the CoM is moved to x = fraction·x_switch with
    its velocity scaled by ``gain`` (>1 pushed forward, <1 held back) — Figure 3.7's setting."""

    fraction: float
    gain: float


@dataclass
class StepResult:
    t0: float
    duration: float
    v_apex_c: float
    v_apex_n: float
    d: float
    delta_theta: float
    delta_z: float
    foot: tuple[float, float, float]
    """Where the swing foot landed (world)."""
    stance_side: str
    """The foot that lands ("left"/"right")."""
    com: np.ndarray = field(repr=False)
    """(k, 4) samples: t, x, y, z."""
    violations: list[str] = field(default_factory=list)
    tracking_ok: bool = True
    lateral_side: int = 0
    """Which way lateral tracking drifted (+1 left, −1 right, 0 fine)."""
    recovery_shift: int | None = None
    """Fine cells eq. 3.3 moved the foot (None: no push)."""
    reach: float = 0.0
    """Foot-to-waypoint distance |Δy1,n + Δy2,n| (Definition 2.1.3; kept ≤ b_safety when
    the constrained choice found a velocity that does)."""


@dataclass
class Walker:
    """The robot's continuous state between keyframes (apex of the current step)."""

    params: KeyframeParams
    heights: tuple[float, ...]
    """The library's step heights (m): Δz_foot must be one of them."""
    fine_cell: float
    apex: tuple[float, float, float]
    yaw: float
    v_apex: float
    dy1: float = 0.0
    dy2: float = 0.14
    """Signed Δy1, Δy2 of the current apex (lateral.py conventions, y to the left)."""
    stance: str = "left"
    t: float = 0.0
    feet: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    _dtheta: float = 0.0
    planned: horizon.HorizonPlan | None = None
    """The last horizon plan (None when the step fell back to the one-step choice)."""
    settled: bool = False
    """Whether the last plan leaves the robot where it can restart after a stand."""
    _unsettled: tuple[tuple[horizon.Keyframe, ...], ...] = ()
    """The futures the last step could not settle for."""

    def stand(self, seconds: float) -> StepResult:
        """A standing keyframe: the CoM stays over the stance foot, velocity back to v_min."""
        x, y, z = self.apex
        com = np.array([[self.t, x, y, z], [self.t + seconds, x, y, z]])
        res = StepResult(self.t, seconds, self.v_apex, self.params.v_apex_min, 0.0, 0.0, 0.0,
                         self.feet.get(self.stance, (x, y, z - self.params.h_apex)),
                         self.stance, com)
        self.t += seconds
        self.v_apex = self.params.v_apex_min
        return res

    def _settle(self) -> None:
        """The periodic lateral state of the stance side: apex Δy1,d inside the waypoint line,
        the stance foot Δy2,d outside the apex."""
        s = -1.0 if self.stance == "left" else 1.0
        self.dy1, self.dy2 = s * self.params.delta_y1_d, s * self.params.delta_y2_d

    def separation(self) -> float:
        """The stance separation: the lateral distance (across the heading) between the stance
        foot and the other foot (inf before both have landed)."""
        other = [f for k, f in self.feet.items() if k != self.stance]
        if not other or self.stance not in self.feet:
            return math.inf
        nrm = np.array([-math.sin(self.yaw), math.cos(self.yaw)])
        return abs(float(np.dot(np.subtract(self.feet[self.stance][:2], other[0][:2]), nrm)))

    def _futures(self, restarts: Sequence[tuple[horizon.Keyframe, ...]]
                 ) -> tuple[tuple[horizon.Keyframe, ...], ...]:
        """The walks after a stand as the walker plans them there: padded to ``HORIZON``."""
        mid = self.params.middle_step_length
        return tuple(tuple(padded(f, HORIZON, mid)) for f in restarts)

    def shift_weight(self, res: StepResult, preview: Sequence[horizon.Keyframe],
                     restarts: Sequence[tuple[horizon.Keyframe, ...]] = ()) -> None:
        """End a standing keyframe with the CoM moved, in double support, to the |Δy2| beside
        the stance foot (at most the stance separation; the feet stay put, so Δy1 + Δy2 is
        kept) from which the previewed keyframes have the best safe velocity plan; the CoM
        samples of ``res`` end there.  ``restarts``: the robot may stand again after the last
        previewed keyframe and then walk one of these — the shift then prefers a plan that
        leaves the stance foot where each of them can be walked from (as :meth:`decide`)."""
        p = self.params
        s = -1.0 if self.dy2 < 0 else 1.0
        reach = self.dy1 + self.dy2
        ahead = padded(preview, HORIZON, p.middle_step_length)
        sep = self.separation()
        futures = self._futures(restarts)
        key = (p, tuple(ahead), reach, s, restart.allowed(sep),
               sum(1 for m in NEAR_FOOT_SHIFTS if m <= sep + 1e-9), futures,
               len(preview) if futures else None)  # _best_shift settles after the preview
        if key not in _SHIFTS:
            _SHIFTS[key] = self._best_shift(ahead, reach, s, sep, futures, len(preview))
        dy2 = _SHIFTS[key]
        if dy2 is None:
            return
        nrm = np.array([-math.sin(self.yaw), math.cos(self.yaw)])
        shift = (dy2 - self.dy2) * nrm
        x, y, z = self.apex
        self.apex = (x + float(shift[0]), y + float(shift[1]), z)
        self.dy1, self.dy2 = reach - dy2, dy2
        res.com[-1, 1:3] = self.apex[:2]

    def _best_shift(self, ahead: list[horizon.Keyframe], reach: float, s: float, sep: float,
                    futures: tuple[tuple[horizon.Keyframe, ...], ...], shown: int
                    ) -> float | None:
        """:meth:`shift_weight`'s choice: the signed Δy2 to shift to (None: no shift fits)."""
        p = self.params
        choice: tuple[list[float], np.ndarray, np.ndarray] | None = None
        if futures and shown < HORIZON:
            # the near-foot shifts too, but only for a plan that settles for the next stand
            cand = sorted([m for m in NEAR_FOOT_SHIFTS if m <= sep + 1e-9]
                          + list(WEIGHT_SHIFTS[:restart.allowed(sep)]))
            if cand:
                mm = np.asarray(cand)
                depth, cost = restart.search(
                    p, ahead, np.full(len(mm), p.v_apex_min), reach - s * mm, s * mm,
                    settle=(shown - 1, lambda y1, y2, sp: restart.restartable(
                        p, futures, y1, y2, sp)))
                if (depth == len(ahead)).any():
                    choice = (cand, depth, cost)
        if choice is None:
            shifts = list(WEIGHT_SHIFTS[:restart.allowed(sep)])
            if not shifts:
                return None
            mm = np.asarray(shifts)
            # every weight shift's plan at once (restart.search: horizon.plan from each start)
            depth, cost = restart.search(p, ahead, np.full(len(mm), p.v_apex_min),
                                         reach - s * mm, s * mm)
            choice = (shifts, depth, cost)
        shifts, depth, cost = choice
        k = min(range(len(shifts)), key=lambda i: (-int(depth[i]), float(cost[i]),
                                                   abs(shifts[i] - p.delta_y2_d)))
        return s * shifts[k]

    def decide(self, d: float, delta_theta: float, preview: Sequence[horizon.Keyframe],
               restarts: Sequence[tuple[horizon.Keyframe, ...]] = ()) -> Choice | None:
        """The next apex velocity of keyframe (d, Δθ): the first velocity of the least-λ safe
        velocity plan over it and the previewed keyframes (padded with straight steps to
        ``HORIZON``); the one-step choice when no velocity keeps b_safety even for this
        keyframe.  ``restarts``: the robot may stand after the last previewed keyframe and
        then walk one of these sequences — the plan then prefers to leave the stance foot
        where each of them can be walked from standing (:mod:`..locomotion.restart`); when
        no plan does, the deepest plan without that preference is taken."""
        p = self.params
        ahead = padded([(d, delta_theta), *preview], HORIZON, d)
        self.planned = None
        futures = self._futures(restarts)
        if futures and len(preview) + 1 < HORIZON and futures != self._unsettled:
            self.planned = plan(p, ahead, self.v_apex, self.dy1, self.dy2, len(preview),
                                futures)
            self.settled = self.planned.complete
            # a walk that cannot settle for these futures is not asked again while they
            # stay the same (it is one step further on and had the whole horizon to do it)
            self._unsettled = () if self.settled else futures
        if self.planned is None or not self.planned.complete:
            free = plan(p, ahead, self.v_apex, self.dy1, self.dy2)
            if self.planned is None or free.depth > self.planned.depth:
                self.planned = free
                self.settled = False
        v = self.planned.best()
        if v is not None:
            c = choice_at(p, d, self.v_apex, self.dy1, self.dy2, delta_theta, v)
            if c is not None:
                return c
        self.planned = None
        return choose(p, d, self.v_apex, self.dy1, self.dy2, delta_theta)

    def step(self, d: float, delta_theta: float, delta_z: float,
             waypoint: tuple[float, float], ground: float, push: Push | None = None,
             preview: Sequence[horizon.Keyframe] = (),
             restarts: Sequence[tuple[horizon.Keyframe, ...]] = ()) -> StepResult:
        """Execute one keyframe toward ``waypoint`` (world x, y of the fine cell's centre);
        ``ground`` is the terrain height where the foot lands; ``preview`` the keyframes the
        action planner will command next (nominal outcomes)."""
        p = self.params
        violations: list[str] = []
        if not any(abs(delta_z - h) < 1e-6 for h in self.heights):
            violations.append(f"step height {delta_z:+.3f} m is not in the keyframe library")
        dec = self.decide(d, delta_theta, preview, restarts)
        if dec is None:
            chk = check_transition(self.v_apex, p.v_apex_min, d, p.omega, delta_theta,
                                   self.dy2, p.v_switch_max)
            violations.append(
                f"no next apex velocity in [{p.v_apex_min}, {p.v_apex_max}] m/s is safe for "
                f"d = {d} m, Δθ = {math.degrees(delta_theta):.1f}°, v_apex,c = "
                f"{self.v_apex:.2f} m/s: " + "; ".join(
                    f"{v.criterion}: {v.message}" for v in chk.violations))
            return self._fallback(d, delta_theta, delta_z, waypoint, ground, violations)
        v_n = dec.v_apex_n
        final = check_transition(self.v_apex, v_n, d, p.omega, delta_theta, self.dy2,
                                 p.v_switch_max)
        violations += [f"{v.criterion}: {v.message}" for v in final.violations]
        reach = abs(dec.delta_y1_n + dec.delta_y2_n)
        tracking = bool(proposition_2_1_3(self.dy1, self.dy2, dec.delta_y1_n, dec.delta_y2_n,
                                          p.b_safety, p.v_apex_min, p.v_apex_max, 0.0, p.omega))
        shift: int | None = None
        sag = dec.sagittal
        t1, t2 = _f(sag.t_fhws), _f(sag.t_shws)
        if push is not None:
            x_sw = _f(sag.x_switch)
            x_p = push.fraction * x_sw
            v_p = _f(sag.v_apex_c) * push.gain
            try:
                plan = recover(d, self.v_apex, v_n, p.omega, x_p, max(v_p, 1e-3), self.fine_cell)
                shift = plan.waypoint_shift
                v_n = plan.v_apex_n_achieved if plan.maintains_v_apex else max(
                    plan.v_apex_n_achieved, 1e-3)
            except RecoveryError as err:
                violations.append(f"recovery (eq. 3.3) failed: {err}")
        yaw_n = self.yaw + delta_theta
        u = np.array([math.cos(yaw_n), math.sin(yaw_n)])
        nrm = np.array([-u[1], u[0]])
        wp = np.asarray(waypoint, dtype=float)
        y_apex_n = _f(dec.lateral.y_apex_n)
        apex_n = wp - dec.delta_y1_n * nrm
        start = np.asarray(self.apex[:2])
        foot_xy = apex_n - dec.delta_y2_n * nrm
        z_c = self.apex[2]
        z_n = ground + p.h_apex
        self._dtheta = delta_theta
        com = self._samples(dec, start, apex_n, u, nrm, y_apex_n, z_c, z_n, t1, t2)
        lands = "right" if self.stance == "left" else "left"
        foot = (float(foot_xy[0]), float(foot_xy[1]), ground)
        res = StepResult(self.t, t1 + t2, self.v_apex, v_n, d, delta_theta, delta_z, foot, lands,
                         com, violations, tracking,
                         int(np.sign(dec.delta_y1_n)) if not tracking else 0, shift, reach)
        self.t += t1 + t2
        self.apex = (float(apex_n[0]), float(apex_n[1]), z_n)
        self.yaw, self.v_apex = yaw_n, v_n
        self.dy1, self.dy2 = dec.delta_y1_n, dec.delta_y2_n
        self.stance = lands
        self.feet[lands] = foot
        return res

    def _samples(self, dec: object, start: np.ndarray, end: np.ndarray, u: np.ndarray,
                 nrm: np.ndarray, y_apex_n: float, z_c: float, z_n: float, t1: float,
                 t2: float) -> np.ndarray:
        """CoM samples: the sagittal/lateral PIPM solution of each half step, mapped onto the
        segment start → end (so the samples end exactly on the anchored apex)."""
        assert isinstance(dec, Choice)
        sag, lat = dec.sagittal, dec.lateral
        w = self.params.omega
        ta = np.linspace(0.0, t1, SAMPLES, endpoint=False)
        tb = np.linspace(0.0, t2, SAMPLES + 1)
        x_fc = _f(sag.x_foot_c)
        xa, _ = state_at(0.0, _f(sag.v_apex_c), x_fc, w, ta)
        x_sw, v_sw = _f(sag.x_switch), _f(sag.v_switch)
        xb, _ = state_at(x_sw, v_sw, _f(sag.d), w, tb)
        v_y0 = -_f(sag.v_apex_c) * math.tan(self._dtheta)
        ya, _ = state_at(0.0, v_y0, _f(lat.y_foot_c), w, ta)
        yb, _ = state_at(_f(lat.y_switch), _f(lat.v_y_switch),
                         _f(lat.y_foot_n), w, tb)
        xs = np.concatenate([np.asarray(xa), np.asarray(xb)])
        ys = np.concatenate([np.asarray(ya), np.asarray(yb)])
        ts = np.concatenate([ta, t1 + tb])
        d = _f(sag.d)
        s = np.clip(xs / d, 0.0, 1.0) if d > 0 else np.zeros_like(xs)
        # local lateral deviation from the straight apex-to-apex line
        dev = ys - s * y_apex_n
        pts = start[None, :] + s[:, None] * (end - start)[None, :] + dev[:, None] * nrm[None, :]
        zs = z_c + s * (z_n - z_c)
        return np.column_stack([self.t + ts, pts[:, 0], pts[:, 1], zs])

    def _fallback(self, d: float, delta_theta: float, delta_z: float,
                  waypoint: tuple[float, float], ground: float,
                  violations: list[str]) -> StepResult:
        """No safe keyframe: record the violation and place the robot on the waypoint so the
        run can go on and report every violation (never silently)."""
        x, y, _ = self.apex
        z_n = ground + self.params.h_apex
        com = np.array([[self.t, x, y, self.apex[2]],
                        [self.t + 0.5, waypoint[0], waypoint[1], z_n]])
        lands = "right" if self.stance == "left" else "left"
        foot = (waypoint[0], waypoint[1], ground)
        res = StepResult(self.t, 0.5, self.v_apex, self.v_apex, d, delta_theta, delta_z, foot,
                         lands, com, violations)
        self.t += 0.5
        self.apex = (waypoint[0], waypoint[1], z_n)
        self.yaw += delta_theta
        self.stance = lands
        self.feet[lands] = foot
        self.v_apex = self.params.v_apex_min
        self._settle()
        return res
