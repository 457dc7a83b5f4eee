"""Cassie from example-robot-data's ``cassie_v2.sdf``: one kinematic tree with four loops.

The SDF's graph has two closed loops per leg:

* the achilles rod joins the hip-pitch link (ball joint) to the heel spring (revolute in the
  SDF); on the robot both ends are ball joints, so the heel end becomes the rod's tree joint
  (ball) and the hip end a loop closure;
* the plantar rod joins the foot crank (revolute in the SDF) to the foot (ball joint); the crank
  end becomes a ball tree joint and the foot end a loop closure.

Ball-ball rods leave one spin of each rod about its own axis unconstrained; it moves no other
body, the inverse kinematics damps it and MuJoCo gives it a little joint damping.

The knee spring (``*-knee-shin-joint``) and heel spring (``*-tarsus-spring-joint``) are passive
springs: stiff springs in MuJoCo, locked at zero deflection in the inverse kinematics. The
actuated joints are hip roll, yaw and pitch, knee and the foot crank (``*-tarsus-crank-joint``);
the tarsus (``*-shin-tarsus-joint``) and foot (``*-foot-op``) follow from the loops.

A ``*-sole`` frame is added on each foot: on the bottom of the foot plate, under the middle of
its contact line, with z out of the sole (up when the foot is flat) and x along the foot toward
the toe. Its placement comes from the foot's collision cylinder in the SDF (axis along the
foot at yaw ``-0.695`` in the foot frame, radius 0.0168 m), matching the foot mesh.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from stride.runtime.robots.assets import robot_file, robots_dir
from stride.runtime.robots.ik import IkResult, IkTargets, InverseKinematics, flat_pose
from stride.runtime.robots.pinocchio_model import PinocchioRobot
from stride.runtime.robots.sdf import read_sdf
from stride.runtime.robots.transforms import Matrix, transform, yaw_matrix
from stride.runtime.robots.tree import KinematicTree, NamedFrame, tree_from_sdf

DESCRIPTION = "cassie_description"
SDF_FILE = "robots/cassie_v2.sdf"
ROOT = "pelvis"
SIDES = ("left", "right")

#: Real Cassie: knee spring about 1500 N m/rad, heel spring about 1250 N m/rad.
KNEE_SPRING_STIFFNESS = 1500.0
HEEL_SPRING_STIFFNESS = 1250.0
ROD_DAMPING = 0.01

#: Foot geometry in the foot link frame, from the SDF's foot collision cylinder.
_FOOT_AXIS_YAW = -0.695
_FOOT_CENTRE = np.array([0.01, 0.045, 0.0])
_FOOT_RADIUS = 0.0168
FOOT_LENGTH = 0.18


def ball_joint_overrides() -> dict[str, str]:
    """The SDF joints that are ball joints on the robot but not in the file."""
    return {
        f"{side}-{joint}": "ball"
        for side in SIDES
        for joint in ("achilles-spring-joint", "crank-rod-joint")
    }


def sole_placement() -> Matrix:
    """The sole frame in the foot link frame (see the module docstring)."""
    along = np.array([np.cos(_FOOT_AXIS_YAW), np.sin(_FOOT_AXIS_YAW), 0.0])
    down = np.array([-along[1], along[0], 0.0])  # from the ankle toward the sole
    centre = _FOOT_CENTRE + _FOOT_RADIUS * down
    z = -down
    x = -along  # toe direction: points forward (+x) when Cassie stands
    y = np.cross(z, x)
    return transform(np.column_stack([x, y, z]), centre)


def sole_frame(side: str) -> str:
    if side not in SIDES:
        raise ValueError(f"Cassie has sides {SIDES}, not {side!r}")
    return f"{side}-sole"


def spring_joints() -> tuple[str, ...]:
    return tuple(
        f"{side}-{j}" for side in SIDES for j in ("knee-shin-joint", "tarsus-spring-joint")
    )


def actuated_joints() -> tuple[str, ...]:
    return tuple(
        f"{side}-{j}"
        for side in SIDES
        for j in ("roll-op", "yaw-op", "pitch-op", "knee-op", "tarsus-crank-joint")
    )


@lru_cache(maxsize=1)
def cassie_tree() -> KinematicTree:
    """Cassie's kinematic tree (floating pelvis, 22 bodies, 4 ball loop closures, soles)."""
    path = robot_file(DESCRIPTION, SDF_FILE)
    model = read_sdf(path)
    tree = tree_from_sdf(
        model, ROOT, floating=True, joint_types=ball_joint_overrides(), base_dir=robots_dir()
    )
    springs: dict[str, dict[str, object]] = {}
    for side in SIDES:
        springs[f"{side}-knee-shin-joint"] = {"stiffness": KNEE_SPRING_STIFFNESS, "locked": True}
        springs[f"{side}-tarsus-spring-joint"] = {
            "stiffness": HEEL_SPRING_STIFFNESS,
            "locked": True,
        }
        springs[f"{side}-achilles-spring-joint"] = {"damping": ROD_DAMPING}
        springs[f"{side}-crank-rod-joint"] = {"damping": ROD_DAMPING}
    tree = tree.with_joints(**springs)
    soles = []
    for side in SIDES:
        foot = tree.index(f"{side}-foot")
        soles.append(
            NamedFrame(sole_frame(side), foot, tree.bodies[foot].link_in_body @ sole_placement())
        )
    return tree.with_frames(tuple(soles))


#: Standing height of the pelvis frame: the planner's apex height h_apex (thesis table 3.1).
STANDING_HEIGHT = 0.985
#: Lateral position of each sole under the pelvis when standing (the legs' planes).
STANCE_HALF_WIDTH = 0.1305


def standing_targets(
    height: float = STANDING_HEIGHT, x: float = 0.0, y: float = 0.0, yaw: float = 0.0
) -> IkTargets:
    """Both soles flat on the ground beside ``(x, y)``, the CoM above their midpoint and the
    pelvis at ``height``."""
    rot = yaw_matrix(yaw)
    feet = {}
    for side, sign in (("left", 1.0), ("right", -1.0)):
        offset = rot @ np.array([0.0, sign * STANCE_HALF_WIDTH, 0.0])
        feet[sole_frame(side)] = flat_pose((x + offset[0], y + offset[1], 0.0), yaw)
    return IkTargets(feet=feet, com=np.array([x, y]), root_height=height)


def seed_configuration(robot: PinocchioRobot) -> Matrix:
    """A configuration with bent knees and the foot joints inside their limits, from which the
    inverse kinematics finds standing and walking poses (the SDF's zero pose has the foot and
    crank joints outside their ranges)."""
    q = robot.q_ref.copy()
    for side in SIDES:
        q[robot.idx_q[f"{side}-tarsus-crank-joint"]] = -1.3
        q[robot.idx_q[f"{side}-foot-op"]] = -1.3
        q[robot.idx_q[f"{side}-knee-op"]] = -0.6
        q[robot.idx_q[f"{side}-pitch-op"]] = 0.5
    return q


def cassie_ik(robot: PinocchioRobot, *, max_iterations: int = 60) -> InverseKinematics:
    """The inverse kinematics set up for Cassie: pelvis as root, soles as line contacts."""
    return InverseKinematics(
        robot,
        root_frame=ROOT,
        line_contact=[sole_frame(s) for s in SIDES],
        max_iterations=max_iterations,
    )


def standing_pose(robot: PinocchioRobot, height: float = STANDING_HEIGHT) -> IkResult:
    """Cassie standing (see :func:`standing_targets`), solved from :func:`seed_configuration`."""
    return cassie_ik(robot).solve(standing_targets(height), seed_configuration(robot))
