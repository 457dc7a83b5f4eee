"""One kinematic tree, from which both the Pinocchio model and the MuJoCo spec are built.

An SDF model is a graph of links and joints that may hold closed loops (Cassie has four: the
achilles rods and the plantar rods). :func:`tree_from_sdf` picks a spanning tree rooted at one
link by breadth-first search (the shortest chain of joints to every link, following the SDF's
parent-to-child direction wherever it can), orders the bodies depth-first, and turns every
joint left out of the tree into a :class:`LoopClosure`: a point (ball-joint) constraint
``p_a(q) = p_b(q)`` between two bodies. At the reference configuration every loop is closed
by construction, since both anchor points come from the same SDF joint frame.

Body frames are joint frames: a body's origin is its joint's origin and a hinge's axis is
expressed in the body frame. ``link_in_body`` maps the SDF link frame into the body frame, and
inertials and shapes are re-expressed in the body frame.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from stride.runtime.robots.sdf import Joint, SdfError, SdfModel, Shape
from stride.runtime.robots.transforms import Matrix, inverse, transform

JOINT_KINDS = ("free", "fixed", "revolute", "prismatic", "ball")


@dataclass(frozen=True)
class TreeJoint:
    """The joint between a body and its parent; ``axis`` is in the body frame.

    ``stiffness``/``springref`` model a passive spring (MuJoCo only); ``locked`` asks the
    inverse kinematics to keep the joint at ``springref`` (a stiff spring)."""

    name: str
    kind: str
    axis: tuple[float, float, float] | None = None
    lower: float | None = None
    upper: float | None = None
    damping: float = 0.0
    stiffness: float = 0.0
    springref: float = 0.0
    locked: bool = False

    @property
    def limited(self) -> bool:
        return self.lower is not None and self.upper is not None


@dataclass(frozen=True)
class TreeBody:
    """One rigid body. ``placement`` is the body frame in its parent body's frame at the
    reference configuration (for the root: in the world). Mass properties are in the body
    frame: ``com`` the centre of mass, ``inertia`` the tensor about it."""

    name: str
    parent: int
    joint: TreeJoint
    placement: Matrix
    link_in_body: Matrix
    mass: float
    com: Matrix
    inertia: Matrix
    visuals: tuple[Shape, ...]
    collisions: tuple[Shape, ...]


@dataclass(frozen=True)
class LoopClosure:
    """A ball-joint loop constraint: point ``point_a`` of body ``body_a`` coincides with point
    ``point_b`` of body ``body_b`` (both in their body frames)."""

    name: str
    body_a: int
    point_a: Matrix
    body_b: int
    point_b: Matrix


@dataclass(frozen=True)
class NamedFrame:
    """An extra frame (a foot sole, a sensor) fixed to a body, given in the body frame."""

    name: str
    body: int
    placement: Matrix


@dataclass(frozen=True)
class KinematicTree:
    """Bodies in depth-first order (every parent before its children), loop closures, named
    frames, and the directory that relative mesh paths are resolved against."""

    name: str
    bodies: tuple[TreeBody, ...]
    loops: tuple[LoopClosure, ...] = ()
    frames: tuple[NamedFrame, ...] = ()
    base_dir: Path | None = None

    def index(self, body: str) -> int:
        for i, b in enumerate(self.bodies):
            if b.name == body:
                return i
        raise KeyError(f"robot {self.name!r} has no body {body!r}")

    @property
    def mass(self) -> float:
        return float(sum(b.mass for b in self.bodies))

    def with_frames(self, frames: tuple[NamedFrame, ...]) -> KinematicTree:
        return replace(self, frames=self.frames + frames)

    def with_joints(self, **changes: dict[str, object]) -> KinematicTree:
        """Change joint attributes by joint name: ``with_joints(knee={"stiffness": 1500.0})``."""
        bodies = list(self.bodies)
        names = {b.joint.name: i for i, b in enumerate(bodies)}
        for joint_name, attrs in changes.items():
            if joint_name not in names:
                raise KeyError(f"robot {self.name!r} has no tree joint {joint_name!r}")
            i = names[joint_name]
            bodies[i] = replace(bodies[i], joint=replace(bodies[i].joint, **attrs))  # type: ignore[arg-type]
        return replace(self, bodies=tuple(bodies))

    def reference_poses(self) -> list[Matrix]:
        """World transform of every body frame at the reference configuration."""
        poses: list[Matrix] = []
        for body in self.bodies:
            parent = np.eye(4) if body.parent < 0 else poses[body.parent]
            poses.append(parent @ body.placement)
        return poses


def _reexpress(shapes: tuple[Shape, ...], link_in_body: Matrix) -> tuple[Shape, ...]:
    return tuple(replace(s, pose=link_in_body @ s.pose) for s in shapes)


def tree_from_sdf(
    model: SdfModel,
    root: str,
    *,
    floating: bool = True,
    joint_types: dict[str, str] | None = None,
    base_dir: Path | None = None,
) -> KinematicTree:
    """Build the spanning tree of ``model`` rooted at link ``root``.

    ``floating`` gives the root a free joint (else it is fixed to the world at its SDF pose).
    ``joint_types`` overrides SDF joint types by name (Cassie's rods are ball-ball on the real
    robot, whereas the SDF makes some of their ends revolute). Joints that close a loop must be
    ball joints (after overrides); a tree joint traversed against its SDF direction must be a
    ball or fixed joint, whose meaning does not depend on direction.
    """
    overrides = dict(joint_types or {})
    unknown = sorted(set(overrides) - {j.name for j in model.joints})
    if unknown:
        raise KeyError(f"{model.path}: joint_types names unknown joints {unknown}")
    joints = [replace(j, type=overrides.get(j.name, j.type)) for j in model.joints]
    links = {link.name: link for link in model.links}
    if root not in links:
        raise KeyError(f"{model.path}: no root link {root!r}")

    adjacency: dict[str, list[tuple[Joint, str]]] = {name: [] for name in links}
    for joint in joints:
        adjacency[joint.parent].append((joint, joint.child))
        adjacency[joint.child].append((joint, joint.parent))

    # Breadth-first along the SDF's own parent -> child direction first, so that a tree joint
    # keeps its SDF meaning; only links left over are then reached against a joint's direction.
    tree_edge: dict[str, tuple[Joint, str]] = {}  # link -> (joint, parent link)
    used: set[str] = set()
    seen = {root}
    for directed in (True, False):
        queue = deque(name for name in links if name in seen)
        while queue:
            here = queue.popleft()
            for joint, other in adjacency[here]:
                if other in seen or (directed and joint.child != other):
                    continue
                seen.add(other)
                used.add(joint.name)
                tree_edge[other] = (joint, here)
                queue.append(other)
    missing = [name for name in links if name not in seen]
    if missing:
        raise SdfError(
            model.path,
            links[missing[0]].line,
            f"links {missing} are not connected to root link {root!r}",
        )

    children: dict[str, list[str]] = {name: [] for name in links}
    for link_name in links:  # file order keeps the depth-first order deterministic
        if link_name in tree_edge:
            children[tree_edge[link_name][1]].append(link_name)
    order: list[str] = []
    stack = [root]
    while stack:
        current = stack.pop()
        order.append(current)
        stack.extend(reversed(children[current]))

    world: dict[str, Matrix] = {}  # body frame in the model frame
    bodies: list[TreeBody] = []
    index: dict[str, int] = {}
    for name in order:
        link = links[name]
        if name == root:
            frame = link.pose
            tj = TreeJoint(
                name="root_joint" if floating else f"{name}_fixed",
                kind="free" if floating else "fixed",
            )
            parent_index = -1
            placement = frame
        else:
            joint, parent = tree_edge[name]
            reversed_edge = joint.child != name
            if reversed_edge:
                if joint.type not in ("ball", "fixed"):
                    raise SdfError(
                        model.path,
                        joint.line,
                        f"joint {joint.name!r} ({joint.type}) would be used from child "
                        f"to parent; only ball or fixed joints can be reversed",
                    )
                point = (links[joint.child].pose @ joint.pose)[:3, 3]
                frame = transform(link.pose[:3, :3], point)
            else:
                frame = link.pose @ joint.pose
            kind = joint.type
            if kind not in JOINT_KINDS:
                raise SdfError(model.path, joint.line, f"joint {joint.name!r}: kind {kind!r}")
            axis = joint.axis if kind in ("revolute", "prismatic") else None
            tj = TreeJoint(joint.name, kind, axis, joint.lower, joint.upper, joint.damping)
            parent_index = index[parent]
            placement = inverse(world[parent]) @ frame
        world[name] = frame
        link_in_body = inverse(frame) @ link.pose
        if link.inertial is not None:
            com_frame = link_in_body @ link.inertial.pose
            rot = com_frame[:3, :3]
            mass, com = link.inertial.mass, com_frame[:3, 3].copy()
            inertia = rot @ link.inertial.inertia @ rot.T
        else:
            mass, com, inertia = 0.0, np.zeros(3), np.zeros((3, 3))
        index[name] = len(bodies)
        bodies.append(
            TreeBody(
                name,
                parent_index,
                tj,
                placement,
                link_in_body,
                mass,
                com,
                inertia,
                _reexpress(link.visuals, link_in_body),
                _reexpress(link.collisions, link_in_body),
            )
        )

    loops: list[LoopClosure] = []
    for joint in joints:
        if joint.name in used:
            continue
        if joint.type != "ball":
            raise SdfError(
                model.path,
                joint.line,
                f"joint {joint.name!r} ({joint.type}) closes a kinematic loop; only ball "
                f"closures are supported (override it with joint_types)",
            )
        point = np.append((links[joint.child].pose @ joint.pose)[:3, 3], 1.0)
        a, b = index[joint.child], index[joint.parent]
        loops.append(
            LoopClosure(
                joint.name,
                a,
                (inverse(world[joint.child]) @ point)[:3],
                b,
                (inverse(world[joint.parent]) @ point)[:3],
            )
        )
    return KinematicTree(model.name, tuple(bodies), tuple(loops), (), base_dir)
