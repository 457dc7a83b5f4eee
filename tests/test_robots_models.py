"""Cassie and the quadrotor as Pinocchio models and MuJoCo specs built from one tree."""

from __future__ import annotations

import mujoco
import numpy as np
import pinocchio as pin
import pytest
from stride.runtime.robots import cassie, mujoco_model, quadrotor
from stride.runtime.robots.pinocchio_model import PinocchioRobot, build_pinocchio


@pytest.fixture(scope="module")
def robot() -> PinocchioRobot:
    return build_pinocchio(cassie.cassie_tree())


@pytest.fixture(scope="module")
def standing(robot: PinocchioRobot) -> np.ndarray:
    return cassie.standing_pose(robot).q


def test_cassie_structure_and_mass(robot: PinocchioRobot) -> None:
    tree = robot.tree
    assert len(tree.bodies) == 23 and robot.nq == 41 and robot.nv == 36
    assert robot.mass == pytest.approx(33.0, abs=0.5)
    assert robot.mass == pytest.approx(32.94, abs=1e-9)
    assert sorted(loop.name for loop in tree.loops) == sorted(
        f"{s}-{j}" for s in cassie.SIDES for j in ("pitch-rod-joint", "plantar-foot-joint")
    )
    model = mujoco_model.build_mjspec(tree).compile()
    assert model.neq == 4 and model.body_mass.sum() == pytest.approx(robot.mass, abs=1e-6)
    assert all(model.eq_type[i] == mujoco.mjtEq.mjEQ_CONNECT for i in range(model.neq))


def _compare_fk(robot: PinocchioRobot, model: mujoco.MjModel, q: np.ndarray) -> float:
    data = mujoco.MjData(model)
    data.qpos[:] = mujoco_model.qpos_from_pinocchio(robot.tree, q)
    mujoco.mj_kinematics(model, data)
    robot.forward(q)
    worst = 0.0
    names = [b.name for b in robot.tree.bodies] + [f.name for f in robot.tree.frames]
    for name in names:
        site = model.site(name).id
        placement = robot.data.oMf[robot.frame[name]]
        worst = max(
            worst,
            float(np.abs(data.site_xpos[site] - placement.translation).max()),
            float(np.abs(data.site_xmat[site].reshape(3, 3) - placement.rotation).max()),
        )
    return worst


def test_pinocchio_and_mujoco_kinematics_agree(robot: PinocchioRobot, standing: np.ndarray) -> None:
    model = mujoco_model.build_mjspec(robot.tree).compile()
    assert _compare_fk(robot, model, robot.q_ref) < 1e-9
    assert _compare_fk(robot, model, standing) < 1e-9
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = pin.integrate(robot.model, standing, rng.normal(scale=0.4, size=robot.nv))
        assert _compare_fk(robot, model, q) < 1e-9


def test_qpos_conversion_round_trip(robot: PinocchioRobot, standing: np.ndarray) -> None:
    qpos = mujoco_model.qpos_from_pinocchio(robot.tree, standing)
    assert qpos[3] == pytest.approx(standing[6])  # w first in MuJoCo
    back = mujoco_model.pinocchio_from_qpos(robot.tree, qpos)
    assert np.array_equal(back, standing)
    with pytest.raises(ValueError, match="configuration has 3 entries"):
        mujoco_model.qpos_from_pinocchio(robot.tree, np.zeros(3))


def test_mujoco_loops_hold_while_cassie_stands(robot: PinocchioRobot, standing: np.ndarray) -> None:
    spec = mujoco.MjSpec()
    floor = spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[2, 2, 0.1])
    floor.contype, floor.conaffinity = 1, 2
    mujoco_model.add_robot(spec, robot.tree)
    model = spec.compile()
    data = mujoco.MjData(model)
    data.qpos[:] = mujoco_model.qpos_from_pinocchio(robot.tree, standing)
    mujoco.mj_forward(model, data)
    worst = 0.0
    for _ in range(250):  # half a second of unactuated sagging
        mujoco.mj_step(model, data)
        for i in range(model.neq):
            a, b = model.site(f"{model.eq(i).name}/a").id, model.site(f"{model.eq(i).name}/b").id
            worst = max(worst, float(np.linalg.norm(data.site_xpos[a] - data.site_xpos[b])))
    assert np.all(np.isfinite(data.qpos))
    assert worst < 1e-2  # soft constraints, while the unactuated robot collapses


def test_quadrotor() -> None:
    tree = quadrotor.quadrotor_tree()
    robot = build_pinocchio(tree)
    assert robot.nq == 7 and robot.mass == pytest.approx(1.477)
    assert tree.bodies[0].visuals[0].geometry.mesh.endswith(".stl")  # type: ignore[union-attr]
    model = mujoco_model.build_mjspec(tree).compile()
    q = robot.set_root(
        robot.q_ref,
        pin.SE3(pin.utils.rpyToMatrix(0.1, -0.2, 0.3), np.array([1.0, 2.0, 3.0])).homogeneous,
    )
    assert _compare_fk(robot, model, q) < 1e-9
