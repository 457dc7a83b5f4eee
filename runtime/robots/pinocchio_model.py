"""The Pinocchio model of a :class:`~stride.runtime.robots.tree.KinematicTree`.

Joints are added in the tree's depth-first order, so the configuration layout matches the
MuJoCo model built from the same tree (:mod:`stride.runtime.robots.mujoco_model`); only the
quaternion component order differs (Pinocchio ``x, y, z, w``, MuJoCo ``w, x, y, z``). Every
SDF link gets a BODY frame (its link frame) and every named tree frame an OP_FRAME; the loop
closures are kept as anchor points on joints for the inverse kinematics.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
from stride.runtime.robots.transforms import Matrix, quat_wxyz
from stride.runtime.robots.tree import KinematicTree

_AXES = {
    (1.0, 0.0, 0.0): pin.JointModelRX,
    (0.0, 1.0, 0.0): pin.JointModelRY,
    (0.0, 0.0, 1.0): pin.JointModelRZ,
}


@dataclass(frozen=True)
class LoopAnchor:
    """A loop closure in Pinocchio terms: two points, each fixed in a joint frame."""

    name: str
    joint_a: int
    point_a: Matrix
    joint_b: int
    point_b: Matrix


@dataclass
class PinocchioRobot:
    """A Pinocchio model with its data and the bookkeeping that ties it to the tree.

    ``idx_q[name]``/``idx_v[name]`` give the configuration and velocity index of each tree joint;
    ``frame[name]`` the frame id of each link or named frame; ``q_ref`` the reference
    configuration (the SDF poses: root at its SDF pose, every other joint at zero)."""

    tree: KinematicTree
    model: pin.Model
    data: pin.Data
    idx_q: dict[str, int]
    idx_v: dict[str, int]
    frame: dict[str, int]
    loops: tuple[LoopAnchor, ...]
    q_ref: Matrix = field(repr=False)

    @property
    def nq(self) -> int:
        return int(self.model.nq)

    @property
    def nv(self) -> int:
        return int(self.model.nv)

    @property
    def mass(self) -> float:
        return float(pin.computeTotalMass(self.model))

    def forward(self, q: Matrix) -> None:
        """Forward kinematics and frame placements for ``q`` (into ``self.data``)."""
        pin.framesForwardKinematics(self.model, self.data, q)

    def frame_position(self, q: Matrix, name: str) -> Matrix:
        self.forward(q)
        return np.array(self.data.oMf[self.frame[name]].translation)

    def frame_transform(self, q: Matrix, name: str) -> Matrix:
        """World transform (4x4) of a frame at ``q``."""
        self.forward(q)
        return np.array(self.data.oMf[self.frame[name]].homogeneous)

    def com(self, q: Matrix) -> Matrix:
        return np.array(pin.centerOfMass(self.model, self.data, q))

    def loop_errors(self, q: Matrix | None = None) -> Matrix:
        """``p_a - p_b`` of every loop closure (after :meth:`forward`, or at ``q``), shape
        ``(n_loops, 3)``."""
        if q is not None:
            self.forward(q)
        out = np.zeros((len(self.loops), 3))
        for i, loop in enumerate(self.loops):
            pa = self.data.oMi[loop.joint_a].act(loop.point_a)
            pb = self.data.oMi[loop.joint_b].act(loop.point_b)
            out[i] = pa - pb
        return out

    def set_root(self, q: Matrix, pose: Matrix) -> Matrix:
        """A copy of ``q`` with the free-flyer root at the world transform ``pose``."""
        if self.tree.bodies[0].joint.kind != "free":
            raise ValueError(f"robot {self.tree.name!r} has no free-flyer root")
        out = np.array(q, dtype=float)
        w, x, y, z = quat_wxyz(pose[:3, :3])
        out[:3] = pose[:3, 3]
        out[3:7] = (x, y, z, w)
        return out


def _joint_model(kind: str, axis: tuple[float, float, float] | None, name: str) -> object:
    if kind == "free":
        return pin.JointModelFreeFlyer()
    if kind == "ball":
        return pin.JointModelSpherical()
    if axis is None:
        raise ValueError(f"joint {name!r} ({kind}) has no axis")
    if kind == "revolute":
        aligned = _AXES.get(tuple(round(a, 12) for a in axis))  # type: ignore[arg-type]
        return (
            aligned()
            if aligned is not None
            else pin.JointModelRevoluteUnaligned(np.asarray(axis, dtype=float))
        )
    if kind == "prismatic":
        return pin.JointModelPrismaticUnaligned(np.asarray(axis, dtype=float))
    raise ValueError(f"joint {name!r}: unsupported kind {kind!r}")


def build_pinocchio(tree: KinematicTree) -> PinocchioRobot:
    """Build the Pinocchio model of ``tree`` (see the module docstring)."""
    model = pin.Model()
    model.name = tree.name
    joint_of: list[int] = []  # Pinocchio joint carrying each body
    body_in_joint: list[Matrix] = []
    limits: list[tuple[str, float | None, float | None]] = []
    root_pose = np.eye(4)
    for i, body in enumerate(tree.bodies):
        parent_joint = 0 if body.parent < 0 else joint_of[body.parent]
        parent_offset = np.eye(4) if body.parent < 0 else body_in_joint[body.parent]
        placement = parent_offset @ body.placement
        if body.joint.kind == "fixed":
            joint_id, offset = parent_joint, placement
        else:
            if body.joint.kind == "free":
                if body.parent >= 0:
                    raise ValueError(f"body {body.name!r}: a free joint must be at the root")
                root_pose, placement = placement, np.eye(4)
            jmodel = _joint_model(body.joint.kind, body.joint.axis, body.joint.name)
            joint_id = model.addJoint(parent_joint, jmodel, pin.SE3(placement), body.joint.name)
            offset = np.eye(4)
            limits.append((body.joint.name, body.joint.lower, body.joint.upper))
        joint_of.append(joint_id)
        body_in_joint.append(offset)
        if body.mass > 0:
            inertia = pin.Inertia(
                body.mass,
                offset[:3, :3] @ body.com + offset[:3, 3],
                offset[:3, :3] @ body.inertia @ offset[:3, :3].T,
            )
            model.appendBodyToJoint(joint_id, inertia, pin.SE3.Identity())
        del i
    frames: dict[str, int] = {}
    parent_frame = {jid: model.getFrameId(model.names[jid]) for jid in range(1, model.njoints)}
    for i, body in enumerate(tree.bodies):
        jid = joint_of[i]
        placement = pin.SE3(body_in_joint[i] @ body.link_in_body)
        frames[body.name] = model.addFrame(
            pin.Frame(body.name, jid, parent_frame.get(jid, 0), placement, pin.FrameType.BODY)
        )
    for named in tree.frames:
        jid = joint_of[named.body]
        placement = pin.SE3(body_in_joint[named.body] @ named.placement)
        frames[named.name] = model.addFrame(
            pin.Frame(named.name, jid, parent_frame.get(jid, 0), placement, pin.FrameType.OP_FRAME)
        )
    idx_q: dict[str, int] = {}
    idx_v: dict[str, int] = {}
    for jid in range(1, model.njoints):
        idx_q[model.names[jid]] = int(model.joints[jid].idx_q)
        idx_v[model.names[jid]] = int(model.joints[jid].idx_v)
    lower = np.array(model.lowerPositionLimit)
    upper = np.array(model.upperPositionLimit)
    for name, lo, hi in limits:
        if lo is not None:
            lower[idx_q[name]] = lo
        if hi is not None:
            upper[idx_q[name]] = hi
    model.lowerPositionLimit = lower
    model.upperPositionLimit = upper
    loops = []
    for loop in tree.loops:

        def to_joint(body: int, point: Matrix) -> Matrix:
            off = body_in_joint[body]
            return np.asarray(off[:3, :3] @ point + off[:3, 3], dtype=float)

        loops.append(
            LoopAnchor(
                loop.name,
                joint_of[loop.body_a],
                to_joint(loop.body_a, loop.point_a),
                joint_of[loop.body_b],
                to_joint(loop.body_b, loop.point_b),
            )
        )
    q_ref = np.array(pin.neutral(model))
    robot = PinocchioRobot(
        tree, model, model.createData(), idx_q, idx_v, frames, tuple(loops), q_ref
    )
    if tree.bodies and tree.bodies[0].joint.kind == "free":
        robot.q_ref = robot.set_root(q_ref, root_pose)
    return robot
