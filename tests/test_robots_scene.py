"""Scenes from plain geometry, and their collision check."""

from __future__ import annotations

import mujoco
import numpy as np
import pytest
from stride.runtime.robots import cassie, quadrotor, scene
from stride.runtime.robots.pinocchio_model import build_pinocchio
from stride.runtime.robots.transforms import transform


@pytest.fixture(scope="module")
def layout() -> scene.Scene:
    q = cassie.standing_pose(build_pinocchio(cassie.cassie_tree())).q
    geometry = scene.SceneGeometry(
        floor_size=(6.0, 6.0),
        walls=[scene.Box("east", (1.5, 0.0, 1.0), (0.2, 3.0, 2.0))],
        stairs=[scene.Stair("step1", (0.0, 1.2), (0.6, 0.6), 0.1)],
        doors=[scene.Door("gate", (1.5, -2.5), 1.0)],
        obstacles=[scene.MovingObstacle("rover", (-1.5, 0.0))],
        agents=[
            scene.Agent("cassie", cassie.cassie_tree(), q=q),
            scene.Agent("quad", quadrotor.quadrotor_tree(), pose=transform(None, (0.5, 0.5, 2.0))),
        ],
    )
    return scene.build_scene(geometry)


def test_layout_builds(layout: scene.Scene) -> None:
    model = layout.model
    names = {model.geom(i).name for i in range(model.ngeom)}
    assert {"floor", "wall/east", "stair/step1", "door/gate/slab", "obstacle/rover"} <= names
    assert model.body("cassie/pelvis").id > 0 and model.body("quad/base_link").id > 0
    assert model.neq == 4  # Cassie's loops
    data = layout.make_data()
    assert data.qpos[model.joint("cassie/root_joint").qposadr[0] + 2] == pytest.approx(0.985)
    stair = model.geom("stair/step1")
    assert model.geom_size[stair.id][2] * 2 == pytest.approx(0.1)
    assert layout.collisions(data) == []  # feet on the floor are support, not collisions


def test_obstacle_and_wall_collisions_are_found(layout: scene.Scene) -> None:
    data = layout.make_data()
    layout.set_obstacle(data, "rover", 0.1, 0.0)
    mujoco.mj_forward(layout.model, data)
    hits = layout.collisions(data)
    assert hits and {h.other for h in hits} == {"obstacle/rover"}
    assert all(h.agent == "cassie" and h.depth > 1e-3 for h in hits)
    data = layout.make_data()
    q = cassie.standing_pose(build_pinocchio(cassie.cassie_tree())).q.copy()
    q[0] = 1.45  # walk Cassie into the wall
    layout.set_agent(data, "cassie", q)
    mujoco.mj_forward(layout.model, data)
    assert "wall/east" in {h.other for h in layout.collisions(data)}


def test_door_opens(layout: scene.Scene) -> None:
    data = layout.make_data()
    slab = layout.model.geom("door/gate/slab").id
    closed = data.geom_xpos[slab].copy()
    layout.set_door(data, "gate", np.pi / 2)
    mujoco.mj_kinematics(layout.model, data)
    assert closed == pytest.approx([2.0, -2.5, 1.0])
    assert data.geom_xpos[slab] == pytest.approx([1.5, -2.0, 1.0])


def test_bad_geometry_is_rejected() -> None:
    with pytest.raises(ValueError, match="stair 's' needs a positive size and height"):
        scene.build_scene(scene.SceneGeometry(stairs=[scene.Stair("s", (0, 0), (1, 1), 0.0)]))
    with pytest.raises(ValueError, match="two walls are named 'w'"):
        wall = scene.Box("w", (0, 0, 0.5), (1, 1, 1))
        scene.build_scene(scene.SceneGeometry(walls=[wall, wall]))
