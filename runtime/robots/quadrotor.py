"""The quadrotor: example-robot-data's ``hector_description`` with a free-flyer root.

The URDF is one rigid body (1.477 kg, arms of 0.40 m). Its visual mesh is COLLADA, which MuJoCo
does not read, so the STL of the same shape (the collision mesh) is used for both. A
``quadrotor-center`` frame sits at the body origin.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
from stride.runtime.robots.assets import robot_file, robots_dir
from stride.runtime.robots.tree import KinematicTree, NamedFrame, tree_from_sdf
from stride.runtime.robots.urdf import read_urdf

DESCRIPTION = "hector_description"
URDF_FILE = "robots/quadrotor_base.urdf"
ROOT = "base_link"
CENTER_FRAME = "quadrotor-center"
RGBA = (0.2, 0.3, 0.8, 1.0)


@lru_cache(maxsize=1)
def quadrotor_tree() -> KinematicTree:
    """The quadrotor's kinematic tree: one body on a free joint."""
    model = read_urdf(robot_file(DESCRIPTION, URDF_FILE))
    links = []
    for link in model.links:
        visuals = tuple(
            replace(v, geometry=replace(v.geometry, mesh=v.geometry.mesh[:-4] + ".stl"), rgba=RGBA)
            if v.geometry.mesh and v.geometry.mesh.lower().endswith(".dae")
            else v
            for v in link.visuals
        )
        links.append(replace(link, visuals=visuals))
    model = replace(model, links=tuple(links))
    tree = tree_from_sdf(model, ROOT, floating=True, base_dir=robots_dir())
    return tree.with_frames((NamedFrame(CENTER_FRAME, 0, np.eye(4)),))
