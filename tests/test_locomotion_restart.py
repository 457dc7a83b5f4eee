"""Restarting a walk from a standing keyframe (runtime/locomotion/restart.py): whether the
keyframes after a stand can be walked depends on the stance foot's distance R to the waypoint
line, decided by the keyframe decision maker's own search, and the horizon's ``settle`` keeps
only states a walk can restart from.  Table 3.2's values, as in the chapter 3 example."""

from __future__ import annotations

import math

import numpy as np
import pytest
from stride.runtime.hierarchy.walker import HORIZON, StepResult, Walker, padded
from stride.runtime.locomotion import horizon, restart
from stride.runtime.locomotion.keyframes import TABLE_3_2

P = TABLE_3_2
RIGHT = -math.radians(22.5)
# a right turn two straight steps after a stand, its last turning step the longest step
TURN = ((0.38, 0.0), (0.38, 0.0), (0.38, RIGHT), (0.38, RIGHT), (0.38, RIGHT), (0.47, RIGHT),
        (0.47, 0.0), (0.38, 0.0))


def k_of(r: float) -> int:
    return int(np.argmin(np.abs(restart.reach_grid(P) - r)))


@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("r", [-0.3, -0.1, 0.0, 0.1, 0.25])
def test_the_batched_search_answers_as_the_decision_makers_own(side: int, r: float) -> None:
    """restarts_from(R) is True exactly when horizon.plan, from standing at R with some weight
    shift, finds a complete plan (so a state it accepts is one the walk restarts from)."""
    rr = float(restart.reach_grid(P)[k_of(r)])
    expect = any(horizon.plan(P, list(TURN), P.v_apex_min, rr - side * m, side * m).complete
                 for m in restart.WEIGHT_SHIFTS)
    assert bool(restart.restarts_from(P, TURN, side, [k_of(r)])[0]) is expect


def test_a_turn_after_a_stand_needs_the_foot_near_the_waypoint_line() -> None:
    """The right turn two steps after standing on the left foot (Δy2 < 0) can be walked from
    R = 0 but not from the periodic foot-to-waypoint distance of straight walking (≈ 0.27 m,
    where the chapter 3 runs stood before it); straight walking restarts from both."""
    assert restart.restarts_from(P, TURN, -1, [k_of(0.0)])[0]
    assert not restart.restarts_from(P, TURN, -1, [k_of(-0.27)])[0]
    straight = ((0.38, 0.0),) * 8
    assert restart.restarts_from(P, straight, -1, [k_of(0.0), k_of(-0.27)]).all()


def test_restartable_checks_every_future_and_the_stance_side() -> None:
    r = np.array([0.0, -0.27, 0.13])
    y2 = np.array([-0.14, -0.14, 0.14])
    y1 = r - y2
    both = restart.restartable(P, [TURN, ((0.38, 0.0),) * 8], y1, y2)
    for i in range(3):
        side = 1 if y2[i] > 0 else -1
        alone = restart.restarts_from(P, TURN, side, [k_of(float(r[i]))])[0]
        assert bool(both[i]) is bool(alone)
    assert restart.restartable(P, [], y1, y2).all()


def test_settle_keeps_only_the_states_it_is_given() -> None:
    """A settle that accepts nothing ends the plan at its layer; one that accepts everything
    changes nothing; one that accepts |R| ≤ 0.25 (about half of them) yields a complete plan
    through states that satisfy it."""
    seq = [(0.38, 0.0)] * 8
    free = horizon.plan(P, seq, 0.3, 0.1, 0.14)
    assert free.complete
    none = horizon.plan(P, seq, 0.3, 0.1, 0.14,
                        settle=(2, lambda y1, y2, sep: np.zeros(len(y1), dtype=bool)))
    assert none.depth == 2 and not none.complete
    every = horizon.plan(P, seq, 0.3, 0.1, 0.14,
                         settle=(2, lambda y1, y2, sep: np.ones(len(y1), dtype=bool)))
    assert every == free
    seen: list[np.ndarray] = []

    def near(y1: np.ndarray, y2: np.ndarray, sep: np.ndarray) -> np.ndarray:
        keep = np.abs(y1 + y2) <= 0.25
        seen.append(keep)
        return keep

    some = horizon.plan(P, seq, 0.3, 0.1, 0.14, settle=(3, near))
    assert some.complete and len(seen) == 1 and 0 < seen[0].sum() < len(seen[0])


def test_the_table_is_kept_beside_the_planners(tmp_path, monkeypatch) -> None:
    """save/load: a process that loads the table answers the decided states without searching
    again (and the same way); a table written by other code, or a broken one, is not read."""
    ks = [k_of(0.0), k_of(-0.27)]
    want = restart.restarts_from(P, TURN, -1, ks)
    path = restart.save(tmp_path)
    first = path.read_bytes()
    assert restart.save(tmp_path).read_bytes() == first  # same decisions, same bytes
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "walkable_from", lambda *a, **k: pytest.fail("searched"))
    assert restart.load(tmp_path) >= len(ks)
    assert (restart.restarts_from(P, TURN, -1, ks) == want).all()
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "code_digest", lambda: "other code")
    assert restart.load(tmp_path) == 0 and not restart._MEMO
    path.write_text("{not json", encoding="utf-8")
    assert restart.load(tmp_path) == 0


def _standing(r: float, side: int, sep: float) -> Walker:
    """A walker standing heading +x on the stance foot of ``side`` (−1: left, Δy2 < 0) with
    the stance foot R = ``r`` from the waypoint line and the other foot ``sep`` across."""
    stance = "left" if side < 0 else "right"
    w = Walker(P, (0.0,), 0.1, (0.0, 0.0, P.h_apex), 0.0, P.v_apex_min,
               r - side * P.delta_y2_d, side * P.delta_y2_d, stance)
    foot_y = -side * P.delta_y2_d  # y to the left: the left foot (side −1) is at +Δy2,d
    other = "right" if stance == "left" else "left"
    w.feet = {stance: (0.0, foot_y, 0.0), other: (0.0, foot_y + side * sep, 0.0)}
    return w


SHORT = ((0.38, 0.0), (0.38, 0.0), (0.38, RIGHT), (0.38, RIGHT))  # a preview a crossing ends
SHARP = ((0.47, RIGHT), (0.47, RIGHT))  # walkable from standing with a wide stance only


@pytest.mark.parametrize("future", [TURN, SHORT, SHARP])
@pytest.mark.parametrize(("side", "sep"), [(-1, 0.47), (-1, 0.06), (1, 0.47), (1, 0.13)])
def test_the_table_asks_the_walkers_question(future: tuple[horizon.Keyframe, ...], side: int,
                                             sep: float) -> None:
    """restartable(R, side, separation) is True exactly when the walker, standing there with
    its feet that far apart, finds a weight shift with a complete plan over the keyframes after
    the stand as it plans them (padded to its horizon, shifts within the stance separation):
    Walker.shift_weight's own choice, then horizon.plan from the state it leaves."""
    fut = tuple(padded(future, HORIZON, P.middle_step_length))
    for r in (-0.3, -0.2, -0.1, 0.0, 0.1, 0.2, 0.3):
        rr = float(restart.reach_grid(P)[k_of(r)])
        w = _standing(rr, side, sep)
        assert math.isclose(w.separation(), sep)
        res = w.stand(0.5)
        assert isinstance(res, StepResult)
        w.shift_weight(res, list(future))
        walks = horizon.plan(P, list(fut), w.v_apex, w.dy1, w.dy2).complete
        said = restart.restartable(P, [fut], np.array([rr - side * 0.14]),
                                   np.array([side * 0.14]), np.array([sep]))[0]
        assert bool(said) is walks, (r, side, sep)


def test_a_narrow_stance_allows_fewer_weight_shifts() -> None:
    """Standing on the left foot at R = 0, two long right-turning steps can be walked after a
    weight shift of 0.08 m or more but not after 0.05 m; with the feet 0.06 m apart only 0.05
    m is possible, so the table (and the walker) say no there and yes with a wide stance."""
    fut = tuple(padded(SHARP, HORIZON, P.middle_step_length))
    k = k_of(0.0)
    assert restart.allowed(0.06) == 1 and restart.allowed(math.inf) == len(restart.WEIGHT_SHIFTS)
    assert not restart.restarts_from(P, fut, -1, [k], [0.06])[0]
    assert restart.restarts_from(P, fut, -1, [k], [0.47])[0]
    assert restart.restarts_from(P, fut, -1, [k])[0]  # no separation given: every shift


def test_separation_is_the_walkers_foot_distance() -> None:
    """horizon.separation (|R_c cos Δθ − R_n|) is the lateral distance between the feet the
    walker measures after executing the step on a waypoint line through its waypoint."""
    for dtheta in (0.0, RIGHT):
        w = _standing(-0.2, -1, 0.3)
        w.dy1, w.dy2 = -0.06, -0.14
        wp = np.array([0.0, w.dy1])  # the waypoint: Δy1 to the left of the apex (at y = 0)
        c = w.decide(0.38, dtheta, [(0.38, 0.0)] * 3)
        assert c is not None
        layer = horizon.Layer(np.array([w.v_apex]), np.array([w.dy1]), np.array([w.dy2]),
                              np.zeros(1), np.zeros(1, dtype=np.int64))
        grown = horizon.Layer(np.array([c.v_apex_n]), np.array([c.delta_y1_n]),
                              np.array([c.delta_y2_n]), np.zeros(1), np.zeros(1, dtype=np.int64),
                              np.zeros(1, dtype=np.int64))
        model = float(horizon.separation(layer, grown, dtheta)[0])
        nxt = wp + 0.38 * np.array([math.cos(dtheta), math.sin(dtheta)])
        w.step(0.38, dtheta, 0.0, (float(nxt[0]), float(nxt[1])), 0.0)
        assert abs(w.separation() - model) < 0.03, (dtheta, w.separation(), model)


def _save_entries(directory: str, side: int, rounds: int) -> None:
    for i in range(rounds):
        restart._MEMO.clear()
        restart._MEMO[(P, TURN, side)] = {i: {50: bool(i % 2)}}
        restart.save(directory)


def test_concurrent_saves_keep_every_decision(tmp_path) -> None:
    """Two processes saving different decisions into one table at the same time: every
    decision of both is in the file afterwards (the merge runs under the lock)."""
    import multiprocessing

    ctx = multiprocessing.get_context("fork")
    procs = [ctx.Process(target=_save_entries, args=(str(tmp_path), s, 25)) for s in (1, -1)]
    for pr in procs:
        pr.start()
    for pr in procs:
        pr.join(60)
        assert pr.exitcode == 0
    saved = dict(restart._MEMO)
    try:
        restart._MEMO.clear()
        assert restart.load(tmp_path) == 50
        for s in (1, -1):
            assert restart._MEMO[(P, TURN, s)] == {i: {50: bool(i % 2)} for i in range(25)}
    finally:
        restart._MEMO.clear()
        restart._MEMO.update(saved)


def test_a_stand_can_shift_its_weight_for_the_next_restart() -> None:
    """Standing on the right foot 0.125 m from the waypoint line before seven straight steps
    to a crossing where the walk may stand and then turn right two steps on (TURN): no weight
    shift of WEIGHT_SHIFTS leaves the left foot near enough the line for that turn, the
    near-foot shift does, and shift_weight takes it only when it is told of that restart."""
    from stride.runtime.hierarchy.walker import NEAR_FOOT_SHIFTS

    ahead = [(0.38, 0.0)] * 7
    told = _standing(0.125, 1, 0.4)
    told.shift_weight(told.stand(0.5), ahead, [TURN[:7]])
    assert math.isclose(abs(told.dy2), NEAR_FOOT_SHIFTS[0])
    assert math.isclose(told.dy1 + told.dy2, 0.125)
    fut = tuple(padded(TURN[:7], HORIZON, P.middle_step_length))
    settled = horizon.plan(P, ahead + [(0.38, 0.0)], told.v_apex, told.dy1, told.dy2, settle=(
        6, lambda y1, y2, sep: restart.restartable(P, [fut], y1, y2, sep)))
    assert settled.complete
    for m in restart.WEIGHT_SHIFTS:
        assert not horizon.plan(P, ahead + [(0.38, 0.0)], P.v_apex_min, 0.125 - m, m,
                                settle=(6, lambda y1, y2, sep: restart.restartable(
                                    P, [fut], y1, y2, sep))).complete, m
    plain = _standing(0.125, 1, 0.4)
    plain.shift_weight(plain.stand(0.5), ahead)
    assert abs(plain.dy2) in restart.WEIGHT_SHIFTS


def test_build_decides_every_distance_and_is_remembered(tmp_path, monkeypatch) -> None:
    """build() decides every R of the grid for each walk and tags the table; the tag is saved
    and loaded with it, so another process knows the table is complete for that controller."""
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "_BUILT", set())
    short = tuple(padded(SHARP, HORIZON, P.middle_step_length))
    added = restart.build(P, [(short, -1)], "controller-digest")
    assert restart.built("controller-digest") and not restart.built("other")
    assert set(restart._MEMO[(P, short, -1)]) == set(range(len(restart.reach_grid(P))))
    assert added == restart.decided()
    restart.save(tmp_path)
    monkeypatch.setattr(restart, "_MEMO", {})
    monkeypatch.setattr(restart, "_BUILT", set())
    assert restart.load(tmp_path) == added and restart.built("controller-digest")
