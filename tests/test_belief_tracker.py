"""The runtime belief tracker against the belief abstraction's transition rule (thesis §3.4.1)
and the "no belief" baseline (§3.6.4)."""

from __future__ import annotations

from functools import cache

import pytest
from hypothesis import given
from hypothesis import strategies as st
from stride.runtime.belief import (
    AssumptionViolation,
    Belief,
    BeliefTracker,
    BeliefWorld,
    Hidden,
    JointBeliefTracker,
    NoBeliefTracker,
    Visible,
    allowed_successors,
    no_belief_successors,
)
from stride.runtime.belief.tracker import possible_cells

MAPS = {
    "cdc": [
        "#############",
        "#.#....##...#",
        "#......##...#",
        "#...#.......#",
        "#......##...#",
        "#...#..##...#",
        "#############",
    ],
    "jrnl": [
        "###########",
        "###....#..#",
        "#....#.#..#",
        "#.#..#.#..#",
        "#......#..#",
        "#..##.....#",
        "###########",
    ],
}
AUTHORS_CDC_REGIONS = [[55], [44, 56, 57, 58, 70, 71]]


def at(col: int, row: int, cols: int = 13) -> int:
    return row * cols + col


@cache
def world(name: str, regions: int | str) -> BeliefWorld:
    if regions == "authors":
        from stride.compiler.abstractions.regions import with_rest

        return BeliefWorld.build(MAPS[name], with_rest(MAPS[name], AUTHORS_CDC_REGIONS))
    assert isinstance(regions, int)
    return BeliefWorld.build(MAPS[name], regions)


def walk(w: BeliefWorld, start: int, choices: list[int]) -> list[int]:
    """A path under the motion assumption: each step stays or moves to a free 4-neighbour."""
    path = [start]
    for k in choices:
        options = sorted(w.moves(path[-1]))
        path.append(options[k % len(options)])
    return path


@st.composite
def runs(draw: st.DrawFn) -> tuple[BeliefWorld, list[int], list[int]]:
    name = draw(st.sampled_from(sorted(MAPS)))
    regions = draw(st.sampled_from([1, 2, 4, 6, 9] + (["authors"] if name == "cdc" else [])))
    w = world(name, regions)
    free = sorted(w.free())
    n = draw(st.integers(1, 40))
    robot = walk(w, draw(st.sampled_from(free)), draw(st.lists(st.integers(0, 4),
                                                               min_size=n, max_size=n)))
    obstacle = walk(w, draw(st.sampled_from(free)), draw(st.lists(st.integers(0, 4),
                                                                  min_size=n, max_size=n)))
    return w, robot, obstacle


@given(runs())
def test_belief_holds_the_obstacle_and_follows_the_abstraction(
        run: tuple[BeliefWorld, list[int], list[int]]) -> None:
    w, robot, obstacle = run
    tracker = BeliefTracker(w, robot[0], obstacle[0])
    baseline = NoBeliefTracker(w, robot[0], obstacle[0])
    for t in range(1, len(robot)):
        before, base_before = tracker.state, baseline.state
        seen = w.observe(robot[t], obstacle[t])
        state = tracker.step(robot[t], seen)
        base = baseline.step(robot[t], seen)
        # the true cell is the visible cell, or inside a non-empty belief
        if seen is not None:
            assert state == Visible(obstacle[t]) == base
        else:
            assert isinstance(state, Belief) and state.regions
            assert w.region_of[obstacle[t]] in state.regions
            assert obstacle[t] in tracker.possible_cells()
            assert base == Hidden() and obstacle[t] in baseline.possible_cells()
        # the tracker only takes transitions the abstraction allows
        assert state in allowed_successors(w, before, robot[t - 1], robot[t])
        assert base in no_belief_successors(w, base_before, robot[t - 1], robot[t])
        # the belief is never coarser than "anywhere hidden"
        assert tracker.possible_cells() <= baseline.possible_cells()


@given(runs())
def test_every_allowed_successor_is_possible(run: tuple[BeliefWorld, list[int], list[int]]
                                             ) -> None:
    """Completeness of the rule: every visible successor the rule allows is one move from a
    cell the obstacle may occupy, and the rule's belief covers every hidden such cell."""
    w, robot, obstacle = run
    tracker = BeliefTracker(w, robot[0], obstacle[0])
    for t in range(1, len(robot)):
        cells = tracker.possible_cells()
        succ = allowed_successors(w, tracker.state, robot[t - 1], robot[t])
        reach = set().union(*(w.moves(c) for c in cells))
        shown = {s.cell for s in succ if isinstance(s, Visible)}
        assert shown == {c for c in reach if w.vis[robot[t], c]}
        beliefs = [s for s in succ if isinstance(s, Belief)]
        assert len(beliefs) <= 1
        hidden = {c for c in reach if not w.vis[robot[t], c]}
        assert bool(beliefs) == bool(hidden)
        if beliefs:
            assert hidden <= w.cells(beliefs[0].regions)
        tracker.step(robot[t], w.observe(robot[t], obstacle[t]))


@given(runs(), st.lists(st.integers(0, 4), min_size=40, max_size=40), st.integers(0, 50))
def test_joint_belief_holds_every_hidden_obstacle(
        run: tuple[BeliefWorld, list[int], list[int]], choices: list[int], start: int) -> None:
    """§3.5: one joint belief for two obstacles; it is empty exactly when both are visible and
    always holds every hidden one.  With one obstacle it is the single belief."""
    w, robot, first = run
    free = sorted(w.free())
    second = walk(w, free[start % len(free)], choices[:len(robot) - 1])
    joint = JointBeliefTracker(w, robot[0], [first[0], second[0]])
    alone = JointBeliefTracker(w, robot[0], [first[0]])
    single = BeliefTracker(w, robot[0], first[0])
    for t in range(1, len(robot)):
        seen = [w.observe(robot[t], o[t]) for o in (first, second)]
        belief = joint.step(robot[t], seen)
        assert (belief == frozenset()) == all(c is not None for c in seen)
        for o, c in zip((first, second), seen, strict=True):
            if c is None:
                assert o[t] in joint.possible_cells()
        state = single.step(robot[t], seen[0])
        mine = alone.step(robot[t], seen[:1])
        assert mine == (state.regions if isinstance(state, Belief) else frozenset())
        assert alone.belief <= joint.belief  # a second obstacle only adds regions


def test_joint_belief_by_hand() -> None:
    w = world("cdc", "authors")
    robot = at(10, 3)
    joint = JointBeliefTracker(w, robot, [at(6, 3), at(10, 1)])
    assert joint.belief == frozenset()
    assert joint.step(robot, [None, at(10, 1)]) == frozenset({1, 2})  # as the single case
    # obstacle 1 cannot hide: every cell one move from l23 is visible from l49
    with pytest.raises(AssumptionViolation, match="obstacle 1 vanished"):
        joint.step(robot, [at(6, 3), None])
    with pytest.raises(AssumptionViolation, match="obstacle 0 appeared in l49"):
        joint.step(robot, [at(10, 3), at(10, 1)])
    assert joint.step(robot, [None, at(11, 1)]) == frozenset({0, 1, 2})  # grows round l44
    assert joint.step(robot, [at(6, 3), at(11, 1)]) == frozenset()
def test_visible_to_belief_by_hand() -> None:
    """The robot at l49 sees the obstacle at l47 (4 cells west); the obstacle steps to l44, out
    of range.  Its possible moves from l47 hidden from l49 are l44 (region 1), l32 and l58
    (17 > 16): b′ = {1 (l44, l58), 2 (l32, the rest)}."""
    w = world("cdc", "authors")
    tracker = BeliefTracker(w, at(10, 3), at(6, 3))
    assert tracker.state == Visible(at(6, 3))
    assert tracker.step(at(10, 3), w.observe(at(10, 3), at(5, 3))) == Belief(frozenset({1, 2}))
    assert tracker.possible_cells() == w.cells({1, 2}) - w.visible(at(10, 3))
    # belief → visible: it reappears at l45, one move from the hidden l44
    assert tracker.step(at(10, 3), at(6, 3)) == Visible(at(6, 3))


def test_a_region_drops_out_when_its_cells_are_seen() -> None:
    """Belief {region 0 = {l55}}: the obstacle hides in l55, which l49 does not see.  From l56
    the robot sees l55 and all its neighbours, so the obstacle must be visible there: staying
    hidden is impossible, and so is reappearing two moves away.  (The rule takes any two robot
    cells; the robot's own motion is the game's business.)"""
    w = world("cdc", "authors")
    before, after = at(10, 3), at(4, 4)
    assert not w.vis[before, at(3, 4)]
    assert all(w.vis[after, c] for c in w.moves(at(3, 4)))
    state = Belief(frozenset({0}))
    assert allowed_successors(w, state, before, after) == {
        Visible(c) for c in (at(3, 4), at(3, 3), at(3, 5), at(2, 4), at(4, 4))}
    tracker = BeliefTracker(w, before, at(3, 4))
    assert tracker.state == state
    with pytest.raises(AssumptionViolation, match="vanished"):
        tracker.step(after, None)
    tracker = BeliefTracker(w, before, at(3, 4))
    with pytest.raises(AssumptionViolation, match="more than one move"):
        tracker.step(after, at(1, 4))
    assert tracker.step(after, at(2, 4)) == Visible(at(2, 4))


def test_belief_rules_out_what_the_baseline_cannot() -> None:
    """§3.6.4: without a belief the obstacle may reappear next to any hidden cell, e.g. at l45
    beside the hidden l32; the belief that it is in the far west rules that out."""
    w = world("cdc", 6)
    robot = at(10, 3)
    west = at(1, 5)
    tracker = BeliefTracker(w, robot, west)
    assert isinstance(tracker.state, Belief)
    ours = {s for s in allowed_successors(w, tracker.state, robot, robot)
            if isinstance(s, Visible)}
    theirs = {s for s in no_belief_successors(w, Hidden(), robot, robot)
              if isinstance(s, Visible)}
    assert ours == set() and Visible(at(6, 3)) in theirs
    assert possible_cells(w, tracker.state, robot) < possible_cells(w, Hidden(), robot)


def test_sensor_and_state_errors() -> None:
    w = world("cdc", 6)
    tracker = BeliefTracker(w, at(10, 3), at(6, 3))
    with pytest.raises(ValueError, match="cannot see"):
        tracker.step(at(10, 3), at(1, 1))
    with pytest.raises(AssumptionViolation, match="more than one move"):
        tracker.step(at(10, 3), at(9, 3))
    with pytest.raises(ValueError, match="not a free cell"):
        BeliefTracker(w, at(10, 3), at(2, 1))
    with pytest.raises(ValueError, match="non-empty"):
        Belief(frozenset())
    with pytest.raises(ValueError, match="no_belief_successors"):
        allowed_successors(w, Hidden(), at(10, 3), at(10, 3))
    with pytest.raises(ValueError, match="no belief regions"):
        no_belief_successors(w, Belief(frozenset({0})), at(10, 3), at(10, 3))
