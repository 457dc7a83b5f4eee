"""A small URDF reader producing the same :class:`~stride.runtime.robots.sdf.SdfModel` as the
SDF reader, so URDF robots (example-robot-data's quadrotor) go through the same tree builder.

URDF places a joint's ``<origin>`` in its parent link frame and makes the child link frame the
joint frame; the reader chains the origins from the root to get SDF-style link poses in the
model frame (joint poses then are the identity in the child frame).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from stride.runtime.robots.sdf import (
    Geometry,
    Inertial,
    Joint,
    Link,
    SdfError,
    SdfModel,
    Shape,
    _Node,
    _parse_xml,
)
from stride.runtime.robots.transforms import Matrix, pose_matrix

_TYPES = {
    "revolute": "revolute",
    "continuous": "revolute",
    "prismatic": "prismatic",
    "fixed": "fixed",
}


def _floats(path: str, node: _Node, attr: str, count: int, default: str) -> tuple[float, ...]:
    text = node.attrs.get(attr, default)
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        message = f"<{node.tag} {attr}=...> must hold numbers: {text!r}"
        raise SdfError(path, node.line, message) from None
    if len(values) != count:
        raise SdfError(path, node.line, f"<{node.tag} {attr}=...> needs {count} numbers: {text!r}")
    return values


def _origin(path: str, parent: _Node) -> Matrix:
    node = parent.find("origin")
    if node is None:
        return np.eye(4)
    xyz = _floats(path, node, "xyz", 3, "0 0 0")
    rpy = _floats(path, node, "rpy", 3, "0 0 0")
    return pose_matrix(xyz, rpy)  # type: ignore[arg-type]


def _shape(path: str, node: _Node) -> Shape:
    geom = node.find("geometry")
    if geom is None or not geom.children:
        raise SdfError(path, node.line, f"<{node.tag}> has no geometry")
    kind = geom.children[0]
    if kind.tag == "mesh":
        if "filename" not in kind.attrs:
            raise SdfError(path, kind.line, "<mesh> needs a filename")
        scale = _floats(path, kind, "scale", 3, "1 1 1")
        geometry = Geometry("mesh", mesh=kind.attrs["filename"], scale=scale)  # type: ignore[arg-type]
    elif kind.tag == "box":
        geometry = Geometry("box", _floats(path, kind, "size", 3, ""))
    elif kind.tag == "cylinder":
        geometry = Geometry(
            "cylinder",
            (_floats(path, kind, "radius", 1, "")[0], _floats(path, kind, "length", 1, "")[0]),
        )
    elif kind.tag == "sphere":
        geometry = Geometry("sphere", _floats(path, kind, "radius", 1, ""))
    else:
        raise SdfError(path, kind.line, f"unsupported geometry <{kind.tag}>")
    return Shape(node.attrs.get("name", ""), _origin(path, node), geometry)


def parse_urdf(text: str, *, path: str = "<string>") -> SdfModel:
    """Parse URDF text into an :class:`SdfModel` (links posed in the model frame)."""
    robot = _parse_xml(text, path).find("robot")
    if robot is None:
        raise SdfError(path, 1, "the root element must be <robot>")
    raw: dict[str, _Node] = {}
    for node in robot.findall("link"):
        name = node.attrs.get("name")
        if not name or name in raw:
            raise SdfError(path, node.line, f"<link> needs a unique name, got {name!r}")
        raw[name] = node
    joints: list[tuple[_Node, str, str, Matrix]] = []
    parent_of: dict[str, tuple[str, Matrix]] = {}
    for node in robot.findall("joint"):
        parent = node.find("parent")
        child = node.find("child")
        if parent is None or child is None:
            raise SdfError(path, node.line, "<joint> needs <parent link=...> and <child link=...>")
        p, c = parent.attrs.get("link", ""), child.attrs.get("link", "")
        for end in (p, c):
            if end not in raw:
                raise SdfError(
                    path, node.line, f"joint {node.attrs.get('name')!r}: no link {end!r}"
                )
        if c in parent_of:
            raise SdfError(path, node.line, f"link {c!r} has two parent joints")
        origin = _origin(path, node)
        parent_of[c] = (p, origin)
        joints.append((node, p, c, origin))

    poses: dict[str, Matrix] = {}

    def pose_of(name: str, depth: int = 0) -> Matrix:
        if name not in poses:
            if depth > len(raw):
                raise SdfError(path, raw[name].line, f"link {name!r} is in a joint cycle")
            if name in parent_of:
                parent, origin = parent_of[name]
                poses[name] = pose_of(parent, depth + 1) @ origin
            else:
                poses[name] = np.eye(4)
        return poses[name]

    links = []
    for name, node in raw.items():
        inertial = None
        inode = node.find("inertial")
        if inode is not None:
            mass_node = inode.find("mass")
            if mass_node is None:
                raise SdfError(path, inode.line, f"link {name!r}: <inertial> needs <mass>")
            mass = _floats(path, mass_node, "value", 1, "")[0]
            tensor = np.zeros((3, 3))
            inertia = inode.find("inertia")
            if inertia is not None:
                g = {
                    k: _floats(path, inertia, k, 1, "0")[0]
                    for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
                }
                tensor = np.array(
                    [
                        [g["ixx"], g["ixy"], g["ixz"]],
                        [g["ixy"], g["iyy"], g["iyz"]],
                        [g["ixz"], g["iyz"], g["izz"]],
                    ]
                )
            inertial = Inertial(mass, _origin(path, inode), tensor)
        links.append(
            Link(
                name,
                pose_of(name),
                inertial,
                tuple(_shape(path, v) for v in node.findall("visual")),
                tuple(_shape(path, c) for c in node.findall("collision")),
                node.line,
            )
        )
    out_joints = []
    for node, p, c, _ in joints:
        kind = _TYPES.get(node.attrs.get("type", ""))
        if kind is None:
            raise SdfError(path, node.line, f"unsupported joint type {node.attrs.get('type')!r}")
        axis = None
        if kind != "fixed":
            axis_node = node.find("axis")
            vec = np.array(
                _floats(path, axis_node, "xyz", 3, "1 0 0") if axis_node is not None else (1, 0, 0),
                dtype=float,
            )
            vec /= np.linalg.norm(vec)
            axis = (float(vec[0]), float(vec[1]), float(vec[2]))
        lower = upper = None
        limit = node.find("limit")
        if limit is not None and node.attrs.get("type") != "continuous":
            lower = float(limit.attrs.get("lower", "0"))
            upper = float(limit.attrs.get("upper", "0"))
        out_joints.append(
            Joint(
                node.attrs.get("name", ""),
                kind,
                p,
                c,
                np.eye(4),
                axis,
                lower,
                upper,
                0.0,
                node.line,
            )
        )
    return SdfModel(robot.attrs.get("name", ""), tuple(links), tuple(out_joints), path)


def read_urdf(path: str | Path) -> SdfModel:
    """Read a URDF file (see :func:`parse_urdf`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SdfError(str(p), 0, f"cannot read: {exc.strerror}") from None
    return parse_urdf(text, path=str(p))
