"""Damped-least-squares inverse kinematics for Cassie: standing, tracking, loops, limits."""

from __future__ import annotations

import numpy as np
import pytest
from stride.runtime.robots import cassie
from stride.runtime.robots.ik import IkResult, IkTargets, flat_pose
from stride.runtime.robots.pinocchio_model import PinocchioRobot, build_pinocchio


@pytest.fixture(scope="module")
def robot() -> PinocchioRobot:
    return build_pinocchio(cassie.cassie_tree())


def _check_limits(robot: PinocchioRobot, q: np.ndarray) -> None:
    for body in robot.tree.bodies:
        j = body.joint
        if j.limited:
            value = q[robot.idx_q[j.name]]
            assert j.lower - 1e-12 <= value <= j.upper + 1e-12, (j.name, value)  # type: ignore[operator]


def _flat(robot: PinocchioRobot, q: np.ndarray, side: str) -> np.ndarray:
    sole = robot.frame_transform(q, cassie.sole_frame(side))
    assert abs(sole[2, 0]) < 1e-8  # the contact line lies on the ground
    return sole


def test_standing_pose(robot: PinocchioRobot) -> None:
    result = cassie.standing_pose(robot)
    assert result.converged, result.summary()
    q = result.q
    pelvis = robot.frame_position(q, "pelvis")
    assert pelvis[2] == pytest.approx(0.985, abs=1e-9)
    assert np.abs(robot.loop_errors(q)).max() < 1e-6
    assert result.loop_error < 1e-6
    for side in cassie.SIDES:
        sole = _flat(robot, q, side)
        assert sole[2, 3] == pytest.approx(0.0, abs=1e-9)
        assert sole[2, 2] > 0.99  # sole facing down, foot nearly level across too
    com = robot.com(q)
    assert com[:2] == pytest.approx([0.0, 0.0], abs=1e-9)
    assert 0.8 < com[2] < 0.9
    _check_limits(robot, q)
    for spring in cassie.spring_joints():
        assert q[robot.idx_q[spring]] == 0.0


def test_tracks_com_and_foot_targets(robot: PinocchioRobot) -> None:
    start = cassie.standing_pose(robot).q
    com0 = robot.com(start)
    solver = cassie.cassie_ik(robot)
    frames = []
    for k in range(40):  # shift the CoM over the left foot and swing the right foot forward
        s = k / 39
        com = com0 + np.array([0.05 * s, 0.09 * s, -0.03 * s])
        feet = {
            "left-sole": flat_pose((0.0, 0.1305, 0.0)),
            "right-sole": flat_pose((0.15 * s, -0.1305, 0.06 * np.sin(np.pi * s)), 0.1 * s),
        }
        frames.append(IkTargets(feet=feet, com=com))
    results: list[IkResult] = solver.track(frames, start)
    for r in results:
        assert r.converged, r.summary()
        assert r.com_error < 1e-6 and r.foot_position_error < 1e-6
        assert r.foot_orientation_error < 1e-6 and r.loop_error < 1e-6
        assert r.limit_violation == 0.0
    last = results[-1].q
    assert robot.com(last) == pytest.approx(frames[-1].com, abs=1e-6)
    right = _flat(robot, last, "right")
    assert np.arctan2(right[1, 0], right[0, 0]) == pytest.approx(0.1, abs=1e-6)
    _check_limits(robot, last)
    assert np.mean([r.iterations for r in results]) < 10  # warm starts converge fast


def test_unreachable_target_is_reported_not_hidden(robot: PinocchioRobot) -> None:
    start = cassie.standing_pose(robot).q
    targets = cassie.standing_targets(height=1.3)  # beyond the legs' reach
    result = cassie.cassie_ik(robot, max_iterations=30).solve(targets, start)
    assert not result.converged
    assert result.root_height_error > 0.01 or result.foot_position_error > 0.01
    _check_limits(robot, result.q)  # limits hold even when the targets cannot
    assert "NOT converged" in result.summary()


def test_bad_input(robot: PinocchioRobot) -> None:
    solver = cassie.cassie_ik(robot)
    with pytest.raises(KeyError, match="IK target names frame 'left-toe'"):
        solver.solve(IkTargets(feet={"left-toe": np.eye(4)}), robot.q_ref)
    with pytest.raises(ValueError, match=r"q0 has shape \(3,\); robot 'cassie' needs \(41,\)"):
        solver.solve(IkTargets(), np.zeros(3))
