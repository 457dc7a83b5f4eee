"""MuJoCo scenes from plain geometry: floor, walls, stairs, doors, moving obstacles, agents.

The mission layer (later) turns a mission's grid into this geometry; this module knows nothing
of missions. :func:`build_scene` returns the ``MjSpec``, the compiled ``MjModel`` and the names
it created, and :meth:`Scene.collisions` reports, after ``mj_collision``, every contact between
a robot and a wall, door, obstacle or other robot (contacts with the floor and stair treads are
support, not collisions).

Collision bits: bit 0 static world (floor, walls, stairs, doors), bit 1 moving obstacles, bit
``2 + k`` agent ``k``. An agent collides with the world, the obstacles and other agents, never
with itself; world and obstacles do not collide with each other. Moving obstacles are mocap
bodies: set ``data.mocap_pos`` to move them. A door is a slab on a vertical hinge, its angle
``Door.angle`` read and set through its joint (``Scene.set_door``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import mujoco
import numpy as np
from stride.runtime.robots.mujoco_model import RobotInSpec, add_robot, qpos_from_pinocchio
from stride.runtime.robots.transforms import Matrix, quat_matrix, quat_wxyz, transform, yaw_matrix
from stride.runtime.robots.tree import KinematicTree

WORLD_BIT = 1
OBSTACLE_BIT = 2


@dataclass(frozen=True)
class Box:
    """An axis-aligned (up to ``yaw``) box: ``center`` (x, y, z) and full ``size``."""

    name: str
    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    rgba: tuple[float, float, float, float] = (0.75, 0.72, 0.68, 1.0)


@dataclass(frozen=True)
class Stair:
    """A block standing on the floor: footprint centre ``(x, y)``, footprint ``size`` and top
    ``height`` (its tread)."""

    name: str
    center: tuple[float, float]
    size: tuple[float, float]
    height: float
    rgba: tuple[float, float, float, float] = (0.55, 0.6, 0.7, 1.0)


@dataclass(frozen=True)
class Door:
    """A door slab hinged at ``hinge`` (x, y) on a vertical axis; closed it spans ``width``
    along heading ``yaw``; ``angle`` is its initial opening (radians, 0 = closed)."""

    name: str
    hinge: tuple[float, float]
    width: float
    height: float = 2.0
    thickness: float = 0.05
    yaw: float = 0.0
    angle: float = 0.0
    rgba: tuple[float, float, float, float] = (0.55, 0.35, 0.2, 1.0)


@dataclass(frozen=True)
class MovingObstacle:
    """A mobile robot as a cylinder (``radius``, ``height``) standing at ``position`` (x, y)."""

    name: str
    position: tuple[float, float]
    radius: float = 0.3
    height: float = 0.5
    rgba: tuple[float, float, float, float] = (0.8, 0.2, 0.2, 1.0)


@dataclass(frozen=True)
class Agent:
    """A robot placed in the scene: names are prefixed ``"<name>/"``; ``q`` is an optional
    initial Pinocchio configuration (its root pose wins over ``pose``)."""

    name: str
    tree: KinematicTree
    pose: Matrix = field(default_factory=lambda: np.eye(4))
    q: Matrix | None = None


@dataclass(frozen=True)
class SceneGeometry:
    """Everything a scene holds. ``floor_size`` is the floor's full (x, y) extent, centred at
    ``floor_center``."""

    floor_size: tuple[float, float] = (10.0, 10.0)
    floor_center: tuple[float, float] = (0.0, 0.0)
    walls: Sequence[Box] = ()
    stairs: Sequence[Stair] = ()
    doors: Sequence[Door] = ()
    obstacles: Sequence[MovingObstacle] = ()
    agents: Sequence[Agent] = ()
    timestep: float = 0.002
    markers: Sequence[Box] = ()
    """Visual-only boxes (places on the floor): drawn, never in contact."""


@dataclass(frozen=True)
class Contact:
    """A robot touching something it must not: the two geoms and the penetration depth."""

    agent: str
    geom: str
    other: str
    depth: float


@dataclass
class Scene:
    spec: mujoco.MjSpec
    model: mujoco.MjModel
    agents: dict[str, RobotInSpec]
    geometry: SceneGeometry
    _agent_of_geom: dict[int, str] = field(default_factory=dict, repr=False)
    _support_geoms: frozenset[int] = frozenset()

    def make_data(self) -> mujoco.MjData:
        """Fresh data at the initial state (keyframe ``initial``), kinematics computed."""
        data = mujoco.MjData(self.model)
        if self.model.nkey:
            mujoco.mj_resetDataKeyframe(self.model, data, 0)
        mujoco.mj_forward(self.model, data)
        return data

    def set_agent(self, data: mujoco.MjData, agent: str, q: Matrix) -> None:
        """Put agent ``agent`` at Pinocchio configuration ``q`` (no kinematics run)."""
        tree = self._tree(agent)
        qpos = qpos_from_pinocchio(tree, q)
        first = self.model.joint(self.agents[agent].joints[0]).qposadr[0]
        data.qpos[first : first + qpos.size] = qpos

    def set_obstacle(self, data: mujoco.MjData, name: str, x: float, y: float) -> None:
        body = self.model.body(f"obstacle/{name}")
        height = next(o.height for o in self.geometry.obstacles if o.name == name)
        data.mocap_pos[body.mocapid[0]] = (x, y, height / 2)

    def set_door(self, data: mujoco.MjData, name: str, angle: float) -> None:
        data.qpos[self.model.joint(f"door/{name}/hinge").qposadr[0]] = angle

    def _tree(self, agent: str) -> KinematicTree:
        for a in self.geometry.agents:
            if a.name == agent:
                return a.tree
        raise KeyError(f"scene has no agent {agent!r}; agents: {sorted(self.agents)}")

    def collisions(self, data: mujoco.MjData, tolerance: float = 1e-3) -> list[Contact]:
        """Contacts (from the last ``mj_collision``/``mj_forward``) where a robot penetrates a
        wall, door, obstacle or another robot by more than ``tolerance`` metres."""
        out = []
        for i in range(data.ncon):
            con = data.contact[i]
            g1, g2 = int(con.geom1), int(con.geom2)
            if -con.dist <= tolerance:
                continue
            for mine, other in ((g1, g2), (g2, g1)):
                agent = self._agent_of_geom.get(mine)
                if agent is None or other in self._support_geoms:
                    continue
                if self._agent_of_geom.get(other) is not None and mine > other:
                    continue  # an agent-agent contact is reported once
                out.append(
                    Contact(
                        agent,
                        self.model.geom(mine).name,
                        self.model.geom(other).name,
                        float(-con.dist),
                    )
                )
                break
        return out


def _static_box(
    body: mujoco.MjsBody,
    name: str,
    center: Sequence[float],
    size: Sequence[float],
    yaw: float,
    rgba: Sequence[float],
    conaffinity: int,
    contype: int = WORLD_BIT,
) -> None:
    geom = body.add_geom(name=name, type=mujoco.mjtGeom.mjGEOM_BOX)
    geom.pos = list(center)
    geom.quat = quat_wxyz(yaw_matrix(yaw))
    geom.size = [s / 2 for s in size]
    geom.rgba = list(rgba)
    geom.contype, geom.conaffinity = contype, conaffinity


def _check(geometry: SceneGeometry) -> None:
    names: set[str] = set()
    for kind, items in (
        ("wall", geometry.walls),
        ("marker", geometry.markers),
        ("stair", geometry.stairs),
        ("door", geometry.doors),
        ("obstacle", geometry.obstacles),
        ("agent", geometry.agents),
    ):
        for item in items:
            if "/" in item.name or not item.name:
                raise ValueError(f"{kind} name {item.name!r} must be non-empty without '/'")
            if (kind, item.name) in names:  # type: ignore[comparison-overlap]
                raise ValueError(f"two {kind}s are named {item.name!r}")
            names.add((kind, item.name))  # type: ignore[arg-type]
    for wall in geometry.walls:
        if min(wall.size) <= 0:
            raise ValueError(f"wall {wall.name!r} has a non-positive size {wall.size}")
    for stair in geometry.stairs:
        if stair.height <= 0 or min(stair.size) <= 0:
            raise ValueError(
                f"stair {stair.name!r} needs a positive size and height, got "
                f"size {stair.size}, height {stair.height}"
            )
    for door in geometry.doors:
        if door.width <= 0 or door.height <= 0 or door.thickness <= 0:
            raise ValueError(f"door {door.name!r} needs positive width, height and thickness")
    if len(geometry.agents) > 29:
        raise ValueError("at most 29 agents fit in MuJoCo's 32 collision bits")


def build_scene(geometry: SceneGeometry) -> Scene:
    """Build and compile the scene (see the module docstring)."""
    _check(geometry)
    spec = mujoco.MjSpec()
    spec.modelname = "stride-scene"
    spec.option.timestep = geometry.timestep
    agent_bits = sum(1 << (2 + k) for k in range(len(geometry.agents)))
    spec.visual.headlight.ambient = [0.35, 0.35, 0.35]
    spec.visual.headlight.diffuse = [0.5, 0.5, 0.5]
    spec.add_texture(
        name="grid",
        type=mujoco.mjtTexture.mjTEXTURE_2D,
        builtin=mujoco.mjtBuiltin.mjBUILTIN_CHECKER,
        width=256,
        height=256,
        rgb1=[0.82, 0.84, 0.86],
        rgb2=[0.7, 0.72, 0.75],
    )
    material = spec.add_material(name="floor", texrepeat=[1.0, 1.0], texuniform=True)
    material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    world = spec.worldbody
    light = world.add_light(name="sun", pos=[geometry.floor_center[0], geometry.floor_center[1], 8])
    light.dir = [0.2, 0.3, -1.0]
    light.castshadow = True
    floor = world.add_geom(name="floor", type=mujoco.mjtGeom.mjGEOM_PLANE)
    floor.size = [geometry.floor_size[0] / 2, geometry.floor_size[1] / 2, 0.05]
    floor.pos = [geometry.floor_center[0], geometry.floor_center[1], 0.0]
    floor.material = "floor"
    floor.contype, floor.conaffinity = WORLD_BIT, agent_bits
    support = ["floor"]
    for wall in geometry.walls:
        _static_box(
            world, f"wall/{wall.name}", wall.center, wall.size, wall.yaw, wall.rgba, agent_bits
        )
    for marker in geometry.markers:
        _static_box(world, f"marker/{marker.name}", marker.center, marker.size, marker.yaw,
                    marker.rgba, 0, contype=0)
    for stair in geometry.stairs:
        _static_box(
            world,
            f"stair/{stair.name}",
            (*stair.center, stair.height / 2),
            (*stair.size, stair.height),
            0.0,
            stair.rgba,
            agent_bits,
        )
        support.append(f"stair/{stair.name}")
    for door in geometry.doors:
        body = world.add_body(
            name=f"door/{door.name}", pos=[*door.hinge, 0.0], quat=quat_wxyz(yaw_matrix(door.yaw))
        )
        hinge = body.add_joint(
            name=f"door/{door.name}/hinge",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0, 0, 1],
            range=[-np.pi, np.pi],
        )
        hinge.damping = [5.0, 0.0, 0.0]
        hinge.ref = 0.0
        geom = body.add_geom(name=f"door/{door.name}/slab", type=mujoco.mjtGeom.mjGEOM_BOX)
        geom.pos = [door.width / 2, 0.0, door.height / 2]
        geom.size = [door.width / 2, door.thickness / 2, door.height / 2]
        geom.rgba = list(door.rgba)
        geom.contype, geom.conaffinity = WORLD_BIT, agent_bits
        geom.mass = 20.0
    for obstacle in geometry.obstacles:
        body = world.add_body(
            name=f"obstacle/{obstacle.name}",
            mocap=True,
            pos=[*obstacle.position, obstacle.height / 2],
        )
        geom = body.add_geom(name=f"obstacle/{obstacle.name}", type=mujoco.mjtGeom.mjGEOM_CYLINDER)
        geom.size = [obstacle.radius, obstacle.height / 2, 0.0]
        geom.rgba = list(obstacle.rgba)
        geom.contype, geom.conaffinity = OBSTACLE_BIT, agent_bits
    handles: dict[str, RobotInSpec] = {}
    for k, agent in enumerate(geometry.agents):
        bit = 1 << (2 + k)
        pose = agent.pose
        if agent.q is not None and agent.tree.bodies[0].joint.kind == "free":
            q = np.asarray(agent.q, dtype=float)
            pose = transform(_rotation_xyzw(q[3:7]), q[:3])
        handles[agent.name] = add_robot(
            spec,
            agent.tree,
            prefix=f"{agent.name}/",
            root_pose=pose,
            contype=bit,
            conaffinity=WORLD_BIT | OBSTACLE_BIT | (agent_bits & ~bit),
        )
    model = spec.compile()
    scene = Scene(spec, model, handles, geometry)
    _add_initial_key(scene)
    agent_of_geom: dict[int, str] = {}
    for name, handle in handles.items():
        for body_name in handle.bodies:
            body_id = model.body(body_name).id
            for g in range(model.ngeom):
                if model.geom_bodyid[g] == body_id and model.geom_contype[g]:
                    agent_of_geom[g] = name
    scene._agent_of_geom = agent_of_geom
    scene._support_geoms = frozenset(model.geom(n).id for n in support)
    return scene


def _rotation_xyzw(q: Matrix) -> Matrix:
    return quat_matrix(np.array([q[3], q[0], q[1], q[2]]))


def _add_initial_key(scene: Scene) -> None:
    """Record the initial state (agent configurations, door angles) as keyframe 0."""
    data = mujoco.MjData(scene.model)
    for agent in scene.geometry.agents:
        if agent.q is not None:
            scene.set_agent(data, agent.name, agent.q)
    for door in scene.geometry.doors:
        scene.set_door(data, door.name, door.angle)
    key = scene.spec.add_key(name="initial")
    key.qpos = data.qpos.copy()
    key.mpos = data.mocap_pos.flatten().copy()
    key.mquat = data.mocap_quat.flatten().copy()
    scene.model = scene.spec.compile()
