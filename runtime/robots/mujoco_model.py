"""The MuJoCo model (``mujoco.MjSpec``) of a :class:`~stride.runtime.robots.tree.KinematicTree`.

Bodies are added in the tree's depth-first order, which is also MuJoCo's body order, so the
joint layout matches the Pinocchio model's (:func:`qpos_from_pinocchio` converts between them:
only quaternions differ, MuJoCo ``w, x, y, z`` against Pinocchio ``x, y, z, w``). Each loop
closure becomes a ``connect`` equality between two sites, one on each body, that coincide when
the loop is closed. Every SDF link frame gets a site of the same name (group 5, not drawn), so
both models can be compared frame by frame.

Visual shapes become mesh geoms that neither collide nor add mass (group 1); collision shapes
become collision geoms (group 3, not drawn by default) with the given ``contype`` and
``conaffinity`` bits. Mass properties come from the SDF inertials (``explicitinertial``).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np
from stride.runtime.robots.assets import resolve_uri
from stride.runtime.robots.sdf import Shape
from stride.runtime.robots.transforms import Matrix, quat_matrix, quat_wxyz
from stride.runtime.robots.tree import KinematicTree

VISUAL_GROUP = 1
COLLISION_GROUP = 3
SITE_GROUP = 5
DEFAULT_RGBA = (0.6, 0.6, 0.65, 1.0)


@dataclass(frozen=True)
class RobotInSpec:
    """Names of what :func:`add_robot` created (all carry ``prefix``)."""

    prefix: str
    bodies: tuple[str, ...]
    joints: tuple[str, ...]
    sites: tuple[str, ...]
    equalities: tuple[str, ...]
    root_joint: str | None


def _mesh_name(
    spec: mujoco.MjSpec, path: Path, scale: tuple[float, float, float], prefix: str
) -> str:
    name = f"{prefix}{path.stem}"
    if scale != (1.0, 1.0, 1.0):
        name += "_" + "_".join(f"{s:g}" for s in scale)
    if spec.mesh(name) is None:
        spec.add_mesh(name=name, file=str(path), scale=list(scale))
    return name


def _add_geom(
    spec: mujoco.MjSpec,
    body: mujoco.MjsBody,
    shape: Shape,
    name: str,
    *,
    base_dir: Path | None,
    prefix: str,
    visual: bool,
    contype: int,
    conaffinity: int,
) -> None:
    geom = body.add_geom(name=name)
    geom.pos = shape.pose[:3, 3]
    geom.quat = quat_wxyz(shape.pose[:3, :3])
    g = shape.geometry
    if g.kind == "mesh":
        if g.mesh is None:
            raise ValueError(f"shape {shape.name!r} has no mesh URI")
        path = resolve_uri(g.mesh, relative_to=base_dir)
        geom.type = mujoco.mjtGeom.mjGEOM_MESH
        geom.meshname = _mesh_name(spec, path, g.scale, prefix)
    elif g.kind == "box":
        geom.type = mujoco.mjtGeom.mjGEOM_BOX
        geom.size = [s / 2 for s in g.size]
    elif g.kind == "cylinder":
        geom.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        geom.size = [g.size[0], g.size[1] / 2, 0.0]
    elif g.kind == "sphere":
        geom.type = mujoco.mjtGeom.mjGEOM_SPHERE
        geom.size = [g.size[0], 0.0, 0.0]
    else:
        raise ValueError(f"shape {shape.name!r}: unsupported geometry {g.kind!r}")
    geom.rgba = list(shape.rgba or DEFAULT_RGBA)
    if visual:
        geom.group, geom.contype, geom.conaffinity = VISUAL_GROUP, 0, 0
        geom.density = 0.0
    else:
        geom.group, geom.contype, geom.conaffinity = COLLISION_GROUP, contype, conaffinity
        geom.rgba = [0.9, 0.4, 0.2, 0.5]


def add_robot(
    spec: mujoco.MjSpec,
    tree: KinematicTree,
    *,
    prefix: str = "",
    root_pose: Matrix | None = None,
    contype: int = 2,
    conaffinity: int = 1,
    loops: bool = True,
) -> RobotInSpec:
    """Add ``tree`` to ``spec`` under the world body, every name prefixed with ``prefix``.

    ``root_pose`` (4x4, world) replaces the root's reference placement; with a free root it
    is the initial pose (``qpos0``)."""
    created: list[mujoco.MjsBody] = []
    bodies, joints, sites, equalities = [], [], [], []
    root_joint = None
    for i, tb in enumerate(tree.bodies):
        parent = spec.worldbody if tb.parent < 0 else created[tb.parent]
        placement = tb.placement if (i > 0 or root_pose is None) else root_pose
        body = parent.add_body(name=f"{prefix}{tb.name}")
        body.pos = placement[:3, 3]
        body.quat = quat_wxyz(placement[:3, :3])
        body.mass = max(tb.mass, 1e-9)
        body.ipos = tb.com
        inertia = tb.inertia
        body.fullinertia = [
            inertia[0, 0],
            inertia[1, 1],
            inertia[2, 2],
            inertia[0, 1],
            inertia[0, 2],
            inertia[1, 2],
        ]
        body.explicitinertial = True
        created.append(body)
        bodies.append(body.name)
        tj = tb.joint
        jname = f"{prefix}{tj.name}"
        if tj.kind == "free":
            joint = body.add_freejoint(name=jname)
            root_joint = jname
        elif tj.kind != "fixed":
            joint = body.add_joint(name=jname)
            joint.type = {
                "revolute": mujoco.mjtJoint.mjJNT_HINGE,
                "prismatic": mujoco.mjtJoint.mjJNT_SLIDE,
                "ball": mujoco.mjtJoint.mjJNT_BALL,
            }[tj.kind]
            if tj.axis is not None:
                joint.axis = list(tj.axis)
            if tj.limited:
                joint.limited = mujoco.mjtLimited.mjLIMITED_TRUE
                joint.range = [float(tj.lower), float(tj.upper)]  # type: ignore[arg-type]
            else:
                joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
            # MuJoCo 4 takes polynomial coefficients; the first is the linear term
            joint.damping = [tj.damping, 0.0, 0.0]
            joint.stiffness = [tj.stiffness, 0.0, 0.0]
            joint.springref = tj.springref
        if tj.kind != "fixed":
            joints.append(jname)
        site = body.add_site(name=f"{prefix}{tb.name}")
        site.pos = tb.link_in_body[:3, 3]
        site.quat = quat_wxyz(tb.link_in_body[:3, :3])
        site.group = SITE_GROUP
        sites.append(site.name)
        for k, shape in enumerate(tb.visuals):
            _add_geom(
                spec,
                body,
                shape,
                f"{prefix}{tb.name}/visual{k}",
                base_dir=tree.base_dir,
                prefix=prefix,
                visual=True,
                contype=0,
                conaffinity=0,
            )
        for k, shape in enumerate(tb.collisions):
            _add_geom(
                spec,
                body,
                shape,
                f"{prefix}{tb.name}/collision{k}",
                base_dir=tree.base_dir,
                prefix=prefix,
                visual=False,
                contype=contype,
                conaffinity=conaffinity,
            )
    for named in tree.frames:
        site = created[named.body].add_site(name=f"{prefix}{named.name}")
        site.pos = named.placement[:3, 3]
        site.quat = quat_wxyz(named.placement[:3, :3])
        site.group = SITE_GROUP
        sites.append(site.name)
    if loops:
        for loop in tree.loops:
            names = []
            for end, (body_index, point) in (
                ("a", (loop.body_a, loop.point_a)),
                ("b", (loop.body_b, loop.point_b)),
            ):
                site = created[body_index].add_site(name=f"{prefix}{loop.name}/{end}")
                site.pos = point
                site.group = SITE_GROUP
                names.append(site.name)
            eq = spec.add_equality(name=f"{prefix}{loop.name}")
            eq.type = mujoco.mjtEq.mjEQ_CONNECT
            eq.objtype = mujoco.mjtObj.mjOBJ_SITE
            eq.name1, eq.name2 = names
            eq.solref = [0.005, 1.0]
            equalities.append(eq.name)
    return RobotInSpec(
        prefix, tuple(bodies), tuple(joints), tuple(sites), tuple(equalities), root_joint
    )


def build_mjspec(
    tree: KinematicTree, *, loops: bool = True, keyframes: Mapping[str, Matrix] | None = None
) -> mujoco.MjSpec:
    """A spec holding only the robot (no floor, no light: see :mod:`.scene` for those), with
    optional keyframes given as Pinocchio configurations."""
    spec = mujoco.MjSpec()
    spec.modelname = tree.name
    add_robot(spec, tree, loops=loops)
    for name, q in (keyframes or {}).items():
        key = spec.add_key(name=name)
        key.qpos = qpos_from_pinocchio(tree, q)
    return spec


def _joint_sizes(tree: KinematicTree, size: int, what: str) -> list[tuple[str, int]]:
    sizes = {"free": 7, "ball": 4, "revolute": 1, "prismatic": 1}
    out = [(b.joint.kind, sizes[b.joint.kind]) for b in tree.bodies if b.joint.kind != "fixed"]
    total = sum(n for _, n in out)
    if size != total:
        raise ValueError(f"{what} has {size} entries; robot {tree.name!r} has {total}")
    return out


def qpos_from_pinocchio(tree: KinematicTree, q: Matrix) -> Matrix:
    """MuJoCo ``qpos`` (for this robot's joints) of the Pinocchio configuration ``q``."""
    q = np.asarray(q, dtype=float)
    out = np.empty_like(q)
    i = 0
    for kind, size in _joint_sizes(tree, q.size, "configuration"):
        if kind == "free":
            out[i : i + 3] = q[i : i + 3]
            out[i + 3], out[i + 4 : i + 7] = q[i + 6], q[i + 3 : i + 6]
        elif kind == "ball":
            out[i], out[i + 1 : i + 4] = q[i + 3], q[i : i + 3]
        else:
            out[i] = q[i]
        i += size
    return out


def pinocchio_from_qpos(tree: KinematicTree, qpos: Matrix) -> Matrix:
    """Inverse of :func:`qpos_from_pinocchio`."""
    qpos = np.asarray(qpos, dtype=float)
    out = np.empty_like(qpos)
    i = 0
    for kind, size in _joint_sizes(tree, qpos.size, "qpos"):
        if kind == "free":
            out[i : i + 3] = qpos[i : i + 3]
            out[i + 3 : i + 6], out[i + 6] = qpos[i + 4 : i + 7], qpos[i + 3]
        elif kind == "ball":
            out[i : i + 3], out[i + 3] = qpos[i + 1 : i + 4], qpos[i]
        else:
            out[i] = qpos[i]
        i += size
    return out


def qvel_from_pinocchio(tree: KinematicTree, q: Matrix, v: Matrix) -> Matrix:
    """MuJoCo ``qvel`` of a Pinocchio velocity: a free joint's linear velocity is in the body
    frame for Pinocchio and in the world frame for MuJoCo; everything else matches."""
    out = np.array(v, dtype=float)
    if tree.bodies and tree.bodies[0].joint.kind == "free":
        q = np.asarray(q, dtype=float)
        rotation = quat_matrix(np.array([q[6], q[3], q[4], q[5]]))
        out[:3] = rotation @ out[:3]
    return out
