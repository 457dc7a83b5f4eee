"""The online hierarchy of thesis Figure 3.5, end to end.

    navigation planner (coarse cell, obstacles) ──action n_a──▶ action planner goal (req)
    action planner (fine waypoint, heading, stance) ──a_HL = (d, Δθ, Δz)──▶ keyframe
    phase-space planner (Algorithm 1, eq. 3.3) ──CoM, foot──▶ waypoint; corrections ──t_nd──▶

Each walking step executes the action planner's action as a keyframe (:mod:`.walker`); the
waypoint moves by the action's fine-cell delta plus the outcome the middle level reports
(t_nd forward/backward after a push and the recovery of eq. 3.3; a lateral shift when Algorithm
1 cannot keep lateral tracking on the last step of a turn).  When the waypoint wraps into the
next coarse cell the navigation planner takes its next step: the obstacles move (a random move
its assumptions allow), and its next action becomes the action planner's request.  While the
navigation planner says stop, every standing keyframe is one navigation step.

Both controllers are the emitted, certified tables (:mod:`stride.runtime.controller`); a move
the tables do not allow is an :class:`AssumptionViolation` and ends the run as a failure.
"""

from __future__ import annotations

import math
import random
from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass, field

import numpy as np
from stride.compiler.abstractions.action.geometry import CARDINAL, OPPOSITE, yaw_of
from stride.compiler.abstractions.action.terrain import FLAT
from stride.compiler.abstractions.navigation import DELTA
from stride.runtime.controller import AssumptionViolation, Controller
from stride.runtime.hierarchy import preview
from stride.runtime.hierarchy.controllers import Planners
from stride.runtime.hierarchy.walker import HORIZON, Push, StepResult, Walker
from stride.runtime.locomotion import restart

ROBOT_RADIUS = 0.35
"""Cassie's footprint radius about its CoM (m), for the continuous collision check."""
OBSTACLE_RADIUS = 0.40
"""A mobile obstacle's radius about its centre (m)."""


@dataclass(frozen=True)
class RunConfig:
    steps: int = 200
    """High-level actions to execute (walking and standing keyframes, as Table 3.1 counts)."""
    seed: int = 0
    push_rate: float = 0.05
    """Probability of a sagittal push on a straight step (recovery path of eq. 3.3)."""
    push_gain: tuple[float, float] = (0.6, 1.6)
    stand_seconds: float = 0.5
    plan_stands: bool = True
    """Plan each step for a stand the action planner may command after the preview's last
    keyframe (:mod:`stride.runtime.locomotion.restart`); False: as before issue #8's
    session 4, the preview padded with straight steps only (benchmarks compare both)."""
    settle_stands: bool = False
    """Also choose a standing keyframe's weight shift for a stand the action planner may command
    after the walk it starts (:meth:`.walker.Walker.shift_weight` with ``restarts``; the
    near-foot shift ``walker.NEAR_FOOT_SHIFTS`` only for a plan that settles so).  Off by
    default: measured on chapter 3 seeds 0–11 (issue #8, session 5) it removes the nine (8, 2)
    misses of the default options (steps beyond b_safety 1/0/1/1/1/0/1/1/0/1/1/4 →
    0/0/0/0/0/0/0/0/11/0/0/4, runs with no flagged step 3 → 8 of 12) but adds three push
    violations (seeds 6, 7: walks it allows reach v_apex,max, where eq. 3.3 moves the foot two
    fine cells) and seed 8 meets a turn two steps after a stand no line reaches; with
    ``first_turn odd`` it turns 0 and 0 into 3 steps and 1 violation."""


@dataclass
class StepRecord:
    index: int
    t: float
    kind: str
    action: dict[str, object]
    cell: tuple[int, int]
    fine: tuple[int, int, int, str]
    t_nd: str
    lateral: str
    req: str
    violations: list[str]
    reach: float = 0.0
    """Foot-to-waypoint distance |Δy1,n + Δy2,n| of a walking step (Definition 2.1.3)."""


@dataclass
class RunLog:
    seed: int
    records: list[StepRecord] = field(default_factory=list)
    com: list[np.ndarray] = field(default_factory=list)
    feet: list[tuple[float, str, float, float, float]] = field(default_factory=list)
    obstacles: dict[str, list[tuple[float, float, float]]] = field(default_factory=dict)
    """name → (t, x, y) at every navigation step."""
    robot_cells: list[tuple[float, tuple[int, int]]] = field(default_factory=list)
    turns: int = 0
    corrections: int = 0
    pushes: int = 0
    visits: int = 0
    navigation_steps: int = 0
    violations: list[str] = field(default_factory=list)
    collisions: list[str] = field(default_factory=list)
    coarse_collisions: list[str] = field(default_factory=list)
    """Navigation-level: the robot's cell equal to an obstacle's cell at a navigation step."""
    max_reach: float = 0.0
    """Largest foot-to-waypoint distance |Δy1 + Δy2| of any step (Definition 2.1.3)."""
    over_b_safety: int = 0
    """Steps whose foot-to-waypoint distance exceeded b_safety."""

    @property
    def steps(self) -> int:
        """Actions executed (walking steps and stands): the Table 3.1 "steps" column."""
        return len(self.records)

    @property
    def walking_steps(self) -> int:
        """Actions that moved a foot (stands excluded): what walking speed is counted in."""
        return sum(1 for r in self.records if r.kind == "walk")

    def com_array(self) -> np.ndarray:
        return np.concatenate(self.com) if self.com else np.zeros((0, 4))

    @property
    def ok(self) -> bool:
        """No collision, no violation, and every step within b_safety (Definition 2.1.3 is one
        of the safety criteria, so a step beyond it fails the run too)."""
        return (not self.violations and not self.collisions and not self.coarse_collisions
                and self.over_b_safety == 0)


class Hierarchy:
    """One run of the hierarchy on a mission's compiled planners."""

    def __init__(self, planners: Planners, config: RunConfig) -> None:
        self.p, self.cfg = planners, config
        m = planners.mission
        assert m.grid is not None and m.grid.cell_size is not None
        self.grid, self.cs = m.grid, m.grid.cell_size
        self.agent = m.agents[0]
        self.spec = planners.spec
        self.rng = random.Random(config.seed)
        self.log = RunLog(config.seed)
        self._request_cache: dict[object, list[str]] = {}

    # -- geometry ---------------------------------------------------------------------------
    def world(self, cell: tuple[int, int], col: float, row: float) -> tuple[float, float]:
        """World (x, y) of fine position (col, row) — may lie outside 0..C−1 — of ``cell``."""
        f = self.spec.fine
        x0 = cell[0] * self.cs
        y0 = (self.grid.rows - cell[1] - 1) * self.cs
        return x0 + (col + 0.5) * f.fx, y0 + (f.rows - row - 0.5) * f.fy

    def ground(self, cell: tuple[int, int], col: int) -> float:
        col = min(max(col, 0), self.spec.fine.cols - 1)
        return self.spec.terrain.height(self.grid, cell, col)

    def cell_centre(self, cell: tuple[int, int]) -> tuple[float, float]:
        return (cell[0] + 0.5) * self.cs, (self.grid.rows - cell[1] - 0.5) * self.cs

    # -- navigation -------------------------------------------------------------------------
    def _obstacle_moves(self, nav: Controller, obs: Mapping[str, tuple[int, int]],
                        shuffle: bool) -> Iterator[tuple[list[tuple[int, int]],
                                                         dict[str, object], int]]:
        """Every obstacle move the navigation planner's assumptions allow from ``obs`` — each
        obstacle stays or takes one step into a free cell — as (cells, inputs, successor node);
        with ``shuffle`` each obstacle's options come in a random order (``self.rng``)."""
        info = nav.info
        names = [o.name for o in self.p.mission.obstacles]
        combos: list[list[tuple[int, int]]] = [[]]
        for n in names:
            c = obs[n]
            cand = [c] + [(c[0] + dx, c[1] + dy) for dx, dy in DELTA.values()]
            cand = [q for q in cand if self.grid.contains(q) and self.grid.kind(q) != "wall"]
            if shuffle:
                self.rng.shuffle(cand)
            combos = [k + [q] for k in combos for q in cand]
        for combo in combos:
            inputs: dict[str, object] = {f"{n}.{a}": q[i] for n, q in zip(names, combo,
                                                                          strict=True)
                                         for i, a in enumerate("xy")}
            succ = info.successor(nav.node, info.input_code(inputs))
            # a move after which the environment has no legal move left breaks an assumption
            # one step later (e.g. 'assume always o.x <= 1' read on the current state)
            if succ is not None and info.trans[succ]:
                yield combo, inputs, succ

    def _nav_step(self, nav: Controller, obs: dict[str, tuple[int, int]], t: float
                  ) -> Mapping[str, object]:
        """Move the obstacles by a random move the navigation planner's assumptions allow, then
        step the navigation controller."""
        names = [o.name for o in self.p.mission.obstacles]
        for combo, inputs, _ in self._obstacle_moves(nav, obs, shuffle=True):
            out = nav.step(inputs)
            robot = (out[f"{self.agent.name}.x"], out[f"{self.agent.name}.y"])
            for n, q in zip(names, combo, strict=True):
                obs[n] = q
                self.log.obstacles[n].append((t, *self.cell_centre(q)))
                if q == robot:
                    self.log.coarse_collisions.append(
                        f"t = {t:.2f} s: {n} and the robot share the cell {q}")
            self.log.navigation_steps += 1
            return out
        raise AssumptionViolation("no obstacle move satisfies the navigation assumptions")

    def _requests(self, nav: Controller, obs: Mapping[str, tuple[int, int]]) -> list[str]:
        """Every request the navigation planner may make at its next step: its answer to each
        obstacle move its assumptions allow (what :meth:`_nav_step` picks one of at random)."""
        key = (nav.node, tuple(sorted(obs.items())))
        if key not in self._request_cache:
            out = {str(nav.info.outputs_of(succ)[f"{self.agent.name}.action"])
                   for _, _, succ in self._obstacle_moves(nav, obs, shuffle=False)}
            self._request_cache[key] = sorted(out)
        return self._request_cache[key]

    def _restarts(self, pv: preview.Preview, nav: Controller,
                  obs: Mapping[str, tuple[int, int]], cell: tuple[int, int], shown: int
                  ) -> list[tuple[preview.Keyframe, ...]]:
        """The walks the action planner may command after a stand where the preview ``pv``
        ends (at a crossing: for every request the navigation planner may make there);
        ``shown``: the keyframes planned before it (none when they already fill the horizon,
        where the decision maker does not settle)."""
        if (not self.cfg.plan_stands or pv.end not in ("crossing", "stand")
                or shown >= HORIZON):
            return []
        terrain = None
        reqs: list[str] = []
        if pv.end == "crossing" and pv.side is not None:
            dcx, dcy = DELTA[pv.side]
            nxt = (cell[0] + dcx, cell[1] + dcy)
            terrain = self.spec.terrain.by_cell.get(nxt, FLAT)
            reqs = self._requests(nav, obs)
        return preview.after_stand(self.p.action.info, pv, self.spec, reqs, terrain, HORIZON)

    # -- the run ----------------------------------------------------------------------------
    def run(self, progress: Callable[[int, int], None] | None = None) -> RunLog:
        p, spec, log, cfg = self.p, self.spec, self.log, self.cfg
        a = self.agent.name
        nav, act = p.navigation, p.action
        obs = {o.name: o.start for o in p.mission.obstacles}
        for n, c in obs.items():
            log.obstacles[n] = [(0.0, *self.cell_centre(c))]
        nav_out: Mapping[str, object] = nav.init(
            {f"{n}.{k}": c[i] for n, c in obs.items() for i, k in enumerate("xy")})
        cell = self.agent.start
        log.robot_cells.append((0.0, cell))
        x, y, h = spec.start
        stance, prev, terrain = "left", spec.start_side, spec.start_terrain
        staired = len(spec.terrain.profiles) > 1
        req = "stop"

        def act_inputs(t_nd: str, lateral: str) -> dict[str, object]:
            d: dict[str, object] = {"x": x, "y": y, "heading": h, "stance": stance,
                                    "t_nd": t_nd, "lateral": lateral, "req": req, "prev": prev}
            if staired:
                d["terrain"] = terrain
            # the crossing flags follow from the inputs last given
            return spec.with_crossings(given[-1] if given else None, d)

        # the inputs last given to the action planner (the state its current node is in)
        given: list[dict[str, object]] = []

        def told(d: dict[str, object]) -> dict[str, object]:
            given[:] = [d]
            return d

        act_out: Mapping[str, object] = act.init(told(act_inputs("nominal", "none")))
        wx, wy = self.world(cell, x, y)
        report = p.mission.keyframes[self.agent.keyframes or ""]
        params = report.library.to_params()  # type: ignore[attr-defined]
        walker = Walker(params, tuple(v / 1000 for _, v in spec.heights), spec.fine.fx,
                        (wx, wy, self.ground(cell, x) + params.h_apex), yaw_of(h),
                        params.v_apex_min, 0.0, -params.delta_y2_d, "left")
        side_off = 0.135
        walker.feet = {"left": (wx - side_off * math.sin(walker.yaw), wy + side_off *
                                math.cos(walker.yaw), self.ground(cell, x)),
                       "right": (wx + side_off * math.sin(walker.yaw), wy - side_off *
                                 math.cos(walker.yaw), self.ground(cell, x))}
        steps_d = dict(spec.steps)
        turns = {n: (dh, th) for n, dh, th in spec.turns}
        heights = dict(spec.heights)
        try:
            for k in range(cfg.steps):
                step, turn, dz = str(act_out["step"]), str(act_out["turn"]), str(act_out["dz"])
                t_nd, lateral = "nominal", "none"
                violations: list[str] = []
                if step == "stand":
                    res = walker.stand(cfg.stand_seconds)
                    kind = "stand"
                    if req == "stop":  # a stopped robot: every standing keyframe is a nav step
                        nav_out = self._nav_step(nav, obs, walker.t)
                        req = str(nav_out[f"{a}.action"])
                    ahead, apv = preview.after_walk(act.info, act.node, spec,
                                                    act_inputs(t_nd, lateral), HORIZON)
                    walker.shift_weight(res, ahead, [] if apv is None or not cfg.settle_stands
                                        else self._restarts(apv, nav, obs, cell, len(ahead)))
                else:
                    kind = "walk"
                    dh, dtheta = turns[turn]
                    h2 = (h + dh) % 16
                    dx, dy = spec.delta(h2, step)
                    nx, ny = x + dx, y + dy
                    straight = dh == 0
                    completes = dh != 0 and h2 in CARDINAL.values()
                    push = None
                    if straight and self.rng.random() < cfg.push_rate:
                        push = Push(self.rng.uniform(0.3, 0.8), self.rng.uniform(*cfg.push_gain))
                        log.pushes += 1
                    target = self.world(cell, nx, ny)
                    ground = self._ground_at(cell, nx, ny)
                    pv = preview.walk(act.info, act.node, spec, given[-1], HORIZON - 1)
                    restarts = self._restarts(pv, nav, obs, cell, len(pv.keyframes) + 1)
                    res = walker.step(steps_d[step], dtheta, heights[dz] / 1000.0, target, ground,
                                      push, pv.keyframes, restarts)
                    violations += res.violations
                    log.max_reach = max(log.max_reach, res.reach)
                    if res.recovery_shift:
                        t_nd = "forward" if res.recovery_shift > 0 else "backward"
                        if abs(res.recovery_shift) > 1:
                            violations.append(f"eq. 3.3 moved the foot {res.recovery_shift} fine "
                                              "cells; the action planner models ±1")
                    elif completes and not res.tracking_ok:
                        # the foot drifted to lateral_side (+1 = left of the heading)
                        # the waypoint moves one fine cell toward the CoM apex (lateral_side
                        # +1: the waypoint was left of the apex, so it moves right)
                        lateral = "right" if res.lateral_side > 0 else "left"
                    elif straight and self._may_correct(h2, given[-1], terrain):
                        lateral = self._straight_correction(walker, cell, nx, ny, h2,
                                                            params.b_safety)
                    if t_nd != "nominal" or lateral != "none":
                        sx, sy = spec.shift(h2, t_nd, lateral)
                        old = self.world(cell, nx, ny)
                        nx, ny = nx + sx, ny + sy
                        if t_nd != "nominal":
                            self._re_anchor(walker, res, self.world(cell, nx, ny))
                        else:
                            self._move_waypoint(walker, old, self.world(cell, nx, ny))
                            # Definition 2.1.3 against the waypoint the planner is told
                            res.reach = abs(walker.dy1 + walker.dy2)
                        log.corrections += 1
                    if res.reach > params.b_safety + 1e-9:
                        log.over_b_safety += 1
                    if dh != 0 and h in CARDINAL.values():
                        log.turns += 1
                    fine = spec.fine
                    side = fine.crossing(x, y, nx % fine.cols, ny % fine.rows) if (
                        nx, ny) != (nx % fine.cols, ny % fine.rows) else None
                    x, y, h, stance = nx % fine.cols, ny % fine.rows, h2, (
                        "right" if stance == "left" else "left")
                    if side is not None:
                        if side != req:
                            violations.append(f"crossed {side} while the request was {req}")
                        dcx, dcy = DELTA[side]
                        cell = (cell[0] + dcx, cell[1] + dcy)
                        log.robot_cells.append((walker.t, cell))
                        nav_out = self._nav_step(nav, obs, walker.t)
                        got = (nav_out[f"{a}.x"], nav_out[f"{a}.y"])
                        if got != cell:
                            violations.append(f"the navigation planner puts the robot at {got}, "
                                              f"the walk reached {cell}")
                        prev, terrain = side, self.spec.terrain.by_cell.get(cell, "flat")
                        req = str(nav_out[f"{a}.action"])
                log.com.append(res.com)
                log.feet.append((res.t0 + res.duration, res.stance_side, *res.foot))
                rec = StepRecord(k, walker.t, kind, dict(act_out), cell, (x, y, h, stance), t_nd,
                                 lateral, req, violations, res.reach)
                log.records.append(rec)
                log.violations += [f"step {k}: {v}" for v in violations]
                try:
                    act_out = act.step(told(act_inputs(t_nd, lateral)))
                except AssumptionViolation as err:
                    log.violations.append(f"step {k}: the action planner's assumptions were "
                                          f"broken: {err}")
                    break
                if progress:
                    progress(k + 1, cfg.steps)
        except AssumptionViolation as err:  # a navigation dead end: logged, not raised
            log.violations.append(f"t = {walker.t:.2f} s: the navigation planner's "
                                  f"assumptions were broken: {err}")
        log.visits = self._count_visits(log)
        self._collisions(log)
        return log

    def _ground_at(self, cell: tuple[int, int], nx: int, ny: int) -> float:
        f = self.spec.fine
        side = f.crossing(nx - (nx - (nx % f.cols)), ny, nx % f.cols, ny % f.rows)
        c = cell
        if nx >= f.cols:
            c = (cell[0] + 1, cell[1])
        elif nx < 0:
            c = (cell[0] - 1, cell[1])
        elif ny >= f.rows:
            c = (cell[0], cell[1] + 1)
        elif ny < 0:
            c = (cell[0], cell[1] - 1)
        del side
        if c not in self.spec.terrain.by_cell:
            return self.ground(cell, min(max(nx, 0), f.cols - 1))
        return self.ground(c, nx % f.cols)

    def _may_correct(self, h2: int, last: Mapping[str, object], terrain: str) -> bool:
        """The action game lets the environment shift the waypoint laterally on this straight
        step (``corrections straight``: a cardinal heading, the step before nominal, flat
        ground when the world has stairs)."""
        spec = self.spec
        return (spec.corrections == "straight" and h2 in CARDINAL.values()
                and last.get("t_nd") == "nominal" and last.get("lateral") == "none"
                and (len(spec.terrain.profiles) == 1 or terrain == FLAT))

    def _straight_correction(self, walker: Walker, cell: tuple[int, int], nx: int, ny: int,
                             h2: int, b_safety: float) -> str:
        """§3.6: when the step's foot-to-waypoint distance |Δy1 + Δy2| (Definition 2.1.3)
        comes within one fine cell of b_safety, the waypoint (fine cell ``nx``, ``ny``) moves
        one fine cell across the heading, to the side that shortens the distance (toward the
        foot and the CoM); ``"none"`` otherwise."""
        reach = abs(walker.dy1 + walker.dy2)
        size = self.spec.fine.fx if h2 % 8 == 0 else self.spec.fine.fy  # across the heading
        if reach <= b_safety - size + 1e-9:
            return "none"
        old = self.world(cell, nx, ny)
        nrm = (-math.sin(walker.yaw), math.cos(walker.yaw))
        best, side = reach, "none"
        for lat in ("left", "right"):
            sx, sy = self.spec.shift(h2, "nominal", lat)
            new = self.world(cell, nx + sx, ny + sy)
            dy1 = walker.dy1 + (new[0] - old[0]) * nrm[0] + (new[1] - old[1]) * nrm[1]
            if abs(dy1 + walker.dy2) < best - 1e-9:
                best, side = abs(dy1 + walker.dy2), lat
        return side

    @staticmethod
    def _move_waypoint(walker: Walker, old: tuple[float, float], new: tuple[float, float]
                       ) -> None:
        """A lateral waypoint correction (§3.6.2): the robot stays where the step put it and
        the waypoint moves one fine cell toward its CoM, so Δy1 = y_waypoint − y_apex (along
        the heading's left normal) changes by that move."""
        nrm = (-math.sin(walker.yaw), math.cos(walker.yaw))
        walker.dy1 += (new[0] - old[0]) * nrm[0] + (new[1] - old[1]) * nrm[1]

    @staticmethod
    def _re_anchor(walker: Walker, res: StepResult, target: tuple[float, float]) -> None:
        """The foot landed in another fine cell (the correction the action planner was told):
        move the next apex (and the foot) there, blending the second half step's samples."""
        ax, ay, az = walker.apex
        dx, dy = target[0] - ax, target[1] - ay
        # keep the lateral apex offset of the plan: shift by the cell difference only
        walker.apex = (ax + dx, ay + dy, az)
        side = res.stance_side
        fx, fy, fz = walker.feet[side]
        walker.feet[side] = (fx + dx, fy + dy, fz)
        res.foot = walker.feet[side]
        n = len(res.com)
        w = np.linspace(0.0, 1.0, n)
        res.com[:, 1] += w * dx
        res.com[:, 2] += w * dy

    def _count_visits(self, log: RunLog) -> int:
        places = [t.cell for task in self.agent.tasks for t in task.targets]
        if not places:
            return 0
        k, visits = 0, 0
        for _, c in log.robot_cells:
            if c == places[k % len(places)]:
                visits += 1
                k += 1
        return visits

    def _collisions(self, log: RunLog) -> None:
        com = log.com_array()
        if not len(com):
            return
        grid = self.grid
        for t, x, y, _ in com[:: max(1, len(com) // 4000)]:
            col, row = int(x // self.cs), grid.rows - 1 - int(y // self.cs)
            if not grid.contains((col, row)) or grid.kind((col, row)) == "wall":
                log.collisions.append(f"t = {t:.2f} s: the CoM ({x:.2f}, {y:.2f}) is in a wall "
                                      "cell or off the map")
                break
        limit = ROBOT_RADIUS + OBSTACLE_RADIUS
        for name, track in log.obstacles.items():
            tr = np.asarray(track)
            if len(tr) < 2:
                ox = np.full(len(com), tr[0, 1])
                oy = np.full(len(com), tr[0, 2])
            else:
                # the obstacle moves from one navigation cell to the next over the interval
                # ending at the navigation step that reported it
                ox = np.interp(com[:, 0], tr[:, 0], tr[:, 1])
                oy = np.interp(com[:, 0], tr[:, 0], tr[:, 2])
            dist = np.hypot(com[:, 1] - ox, com[:, 2] - oy)
            i = int(np.argmin(dist))
            if dist[i] < limit:
                log.collisions.append(f"t = {com[i, 0]:.2f} s: {name} comes within "
                                      f"{dist[i]:.2f} m of the CoM (limit {limit:.2f} m)")


def run(planners: Planners, config: RunConfig,
        progress: Callable[[int, int], None] | None = None) -> RunLog:
    """One walk of the mission; the standing states it decided are kept with the planners
    (:func:`.restart.save`) for the next process."""
    known = restart.decided()
    log = Hierarchy(planners, config).run(progress)
    if planners.directory is not None and restart.decided() > known:
        try:
            restart.save(planners.directory)
        except OSError:  # a read-only or shared directory: the table is only a cache
            pass
    return log


def opposite(side: str) -> str:
    return OPPOSITE[side]
