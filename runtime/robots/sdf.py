"""A small SDFormat reader (stdlib expat) for the robot models stride uses.

The PyPI Pinocchio has no SDFormat parser, so this reads the subset of SDF 1.4-1.7 that
example-robot-data's ``cassie_v2.sdf`` uses: ``<model>`` with ``<link>`` (pose, inertial,
visual and collision with box/cylinder/sphere/mesh geometry, material colour) and ``<joint>``
(revolute, prismatic, ball, fixed; parent, child, pose, axis with limits and damping).

Frame semantics of SDF <= 1.6, which the file declares (``version="1.6"``):

* a link's ``<pose>`` is its frame in the *model* frame, at the reference configuration
  (every joint at zero);
* a joint's ``<pose>`` is the joint frame in the *child link* frame;
* ``<axis><xyz>`` is expressed in the joint frame unless ``use_parent_model_frame`` is true,
  in which case it is in the model frame;
* an inertial's, visual's or collision's ``<pose>`` is in its link frame (``frame=""``).

Every element carries its source line, and malformed input raises :class:`SdfError` naming the
file, the line and what was expected.
"""

from __future__ import annotations

import xml.parsers.expat
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from stride.runtime.robots.transforms import Matrix, pose_matrix

JOINT_TYPES = ("revolute", "continuous", "prismatic", "ball", "fixed")


class SdfError(ValueError):
    """Malformed or unsupported SDF, with the file and line it was found at."""

    def __init__(self, path: str, line: int, message: str) -> None:
        super().__init__(f"{path}:{line}: {message}")
        self.path = path
        self.line = line
        self.message = message


@dataclass
class _Node:
    tag: str
    attrs: dict[str, str]
    line: int
    children: list[_Node] = field(default_factory=list)
    text: str = ""

    def find(self, tag: str) -> _Node | None:
        for child in self.children:
            if child.tag == tag:
                return child
        return None

    def findall(self, tag: str) -> list[_Node]:
        return [c for c in self.children if c.tag == tag]


def _parse_xml(text: str, path: str) -> _Node:
    parser = xml.parsers.expat.ParserCreate()
    root = _Node("#document", {}, 1)
    stack = [root]

    def start(tag: str, attrs: dict[str, str]) -> None:
        node = _Node(tag, dict(attrs), parser.CurrentLineNumber)
        stack[-1].children.append(node)
        stack.append(node)

    def end(_tag: str) -> None:
        stack.pop()

    def chars(data: str) -> None:
        stack[-1].text += data

    parser.StartElementHandler = start
    parser.EndElementHandler = end
    parser.CharacterDataHandler = chars
    try:
        parser.Parse(text, True)
    except xml.parsers.expat.ExpatError as exc:
        raise SdfError(path, exc.lineno, f"not well-formed XML: {exc}") from None
    return root


@dataclass(frozen=True)
class Geometry:
    """A shape: ``kind`` is box (``size`` = full extents), cylinder (radius, length), sphere
    (radius) or mesh (``mesh`` = resolved URI text, ``scale``)."""

    kind: str
    size: tuple[float, ...] = ()
    mesh: str | None = None
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class Shape:
    """A visual or collision element: geometry placed in its link frame."""

    name: str
    pose: Matrix
    geometry: Geometry
    rgba: tuple[float, float, float, float] | None = None


@dataclass(frozen=True)
class Inertial:
    """Mass, centre of mass frame in the link frame, and the inertia tensor about the centre of
    mass expressed in that frame."""

    mass: float
    pose: Matrix
    inertia: Matrix


@dataclass(frozen=True)
class Link:
    name: str
    pose: Matrix  # in the model frame at the reference configuration
    inertial: Inertial | None
    visuals: tuple[Shape, ...]
    collisions: tuple[Shape, ...]
    line: int


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    pose: Matrix  # joint frame in the child link frame
    axis: tuple[float, float, float] | None  # unit vector in the joint frame
    lower: float | None
    upper: float | None
    damping: float
    line: int


@dataclass(frozen=True)
class SdfModel:
    """One ``<model>``: links and joints in file order, and the file they came from."""

    name: str
    links: tuple[Link, ...]
    joints: tuple[Joint, ...]
    path: str

    def link(self, name: str) -> Link:
        for link in self.links:
            if link.name == name:
                return link
        raise KeyError(f"{self.path}: model {self.name!r} has no link {name!r}")

    @property
    def mass(self) -> float:
        return sum(link.inertial.mass for link in self.links if link.inertial is not None)


class _Reader:
    def __init__(self, path: str) -> None:
        self.path = path

    def error(self, node: _Node, message: str) -> SdfError:
        return SdfError(self.path, node.line, message)

    def floats(self, node: _Node, count: int | None = None) -> tuple[float, ...]:
        try:
            values = tuple(float(v) for v in node.text.split())
        except ValueError:
            raise self.error(
                node, f"<{node.tag}> must hold numbers, got {node.text.strip()!r}"
            ) from None
        if count is not None and len(values) != count:
            raise self.error(
                node,
                f"<{node.tag}> needs {count} numbers, got {len(values)}: {node.text.strip()!r}",
            )
        return values

    def scalar(self, parent: _Node, tag: str, default: float | None = None) -> float:
        node = parent.find(tag)
        if node is None:
            if default is None:
                raise self.error(parent, f"<{parent.tag}> needs a <{tag}>")
            return default
        return self.floats(node, 1)[0]

    def pose(self, parent: _Node) -> Matrix:
        node = parent.find("pose")
        if node is None:
            return np.eye(4)
        if node.attrs.get("frame") or node.attrs.get("relative_to"):
            raise self.error(node, "poses relative to a named frame are not supported")
        values = self.floats(node, 6)
        return pose_matrix(values[:3], values[3:])  # type: ignore[arg-type]

    def geometry(self, shape: _Node) -> Geometry:
        geom = shape.find("geometry")
        if geom is None or not geom.children:
            raise self.error(
                shape, f"<{shape.tag}> {shape.attrs.get('name', '')!r} has no geometry"
            )
        kind = geom.children[0]
        if kind.tag == "box":
            size_node = kind.find("size")
            if size_node is None:
                raise self.error(kind, "<box> needs a <size>")
            return Geometry("box", self.floats(size_node, 3))
        if kind.tag == "cylinder":
            return Geometry("cylinder", (self.scalar(kind, "radius"), self.scalar(kind, "length")))
        if kind.tag == "sphere":
            return Geometry("sphere", (self.scalar(kind, "radius"),))
        if kind.tag == "mesh":
            uri = kind.find("uri")
            if uri is None or not uri.text.strip():
                raise self.error(kind, "<mesh> needs a <uri>")
            scale_node = kind.find("scale")
            scale = self.floats(scale_node, 3) if scale_node is not None else (1.0, 1.0, 1.0)
            return Geometry("mesh", mesh=uri.text.strip(), scale=scale)  # type: ignore[arg-type]
        raise self.error(
            kind, f"unsupported geometry <{kind.tag}>; use box, cylinder, sphere, mesh"
        )

    def shape(self, node: _Node) -> Shape:
        rgba = None
        material = node.find("material")
        if material is not None:
            colour = material.find("diffuse") or material.find("ambient")
            if colour is not None:
                values = self.floats(colour)
                if len(values) not in (3, 4):
                    raise self.error(colour, "a colour needs 3 or 4 numbers")
                rgba = (*values[:3], values[3] if len(values) == 4 else 1.0)
        return Shape(node.attrs.get("name", ""), self.pose(node), self.geometry(node), rgba)  # type: ignore[arg-type]

    def inertial(self, link: _Node) -> Inertial | None:
        node = link.find("inertial")
        if node is None:
            return None
        mass = self.scalar(node, "mass")
        if mass <= 0:
            raise self.error(node, f"link {link.attrs.get('name')!r} has non-positive mass {mass}")
        tensor = np.zeros((3, 3))
        inertia = node.find("inertia")
        if inertia is not None:
            get = {
                k: self.scalar(inertia, k, 0.0) for k in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz")
            }
            tensor = np.array(
                [
                    [get["ixx"], get["ixy"], get["ixz"]],
                    [get["ixy"], get["iyy"], get["iyz"]],
                    [get["ixz"], get["iyz"], get["izz"]],
                ]
            )
        return Inertial(mass, self.pose(node), tensor)

    def link(self, node: _Node) -> Link:
        name = node.attrs.get("name")
        if not name:
            raise self.error(node, "<link> needs a name")
        return Link(
            name,
            self.pose(node),
            self.inertial(node),
            tuple(self.shape(v) for v in node.findall("visual")),
            tuple(self.shape(c) for c in node.findall("collision")),
            node.line,
        )

    def joint(self, node: _Node, links: dict[str, Link]) -> Joint:
        name = node.attrs.get("name")
        kind = node.attrs.get("type")
        if not name:
            raise self.error(node, "<joint> needs a name")
        if kind not in JOINT_TYPES:
            raise self.error(node, f"joint {name!r} has type {kind!r}; supported: {JOINT_TYPES}")
        ends = []
        for tag in ("parent", "child"):
            end = node.find(tag)
            if end is None or not end.text.strip():
                raise self.error(node, f"joint {name!r} needs a <{tag}>")
            if end.text.strip() not in links:
                raise self.error(
                    end, f"joint {name!r}: {tag} link {end.text.strip()!r} is not defined"
                )
            ends.append(end.text.strip())
        pose = self.pose(node)
        axis = lower = upper = None
        damping = 0.0
        axis_node = node.find("axis")
        if axis_node is not None:
            xyz_node = axis_node.find("xyz")
            if xyz_node is None:
                raise self.error(axis_node, f"joint {name!r}: <axis> needs an <xyz>")
            vec = np.array(self.floats(xyz_node, 3))
            norm = float(np.linalg.norm(vec))
            if norm < 1e-12:
                raise self.error(xyz_node, f"joint {name!r} has a zero axis")
            vec /= norm
            flag = axis_node.find("use_parent_model_frame")
            if flag is not None and flag.text.strip().lower() in ("1", "true"):
                # model frame -> joint frame: R_joint^T R_model, with R_joint = R_child * R_pose
                joint_rot = links[ends[1]].pose[:3, :3] @ pose[:3, :3]
                vec = joint_rot.T @ vec
            axis = (float(vec[0]), float(vec[1]), float(vec[2]))
            limit = axis_node.find("limit")
            if limit is not None:
                lower = self.scalar(limit, "lower") if limit.find("lower") is not None else None
                upper = self.scalar(limit, "upper") if limit.find("upper") is not None else None
                if lower is not None and upper is not None and lower > upper:
                    raise self.error(limit, f"joint {name!r}: lower limit {lower} > upper {upper}")
            dynamics = axis_node.find("dynamics")
            if dynamics is not None:
                damping = self.scalar(dynamics, "damping", 0.0)
        if kind in ("revolute", "continuous", "prismatic") and axis is None:
            raise self.error(node, f"{kind} joint {name!r} needs an <axis>")
        if kind == "continuous":
            kind, lower, upper = "revolute", None, None
        return Joint(name, kind, ends[0], ends[1], pose, axis, lower, upper, damping, node.line)


def parse_sdf(text: str, *, path: str = "<string>", model: str | None = None) -> SdfModel:
    """Parse SDF text; ``model`` picks one ``<model>`` by name when the file holds several."""
    reader = _Reader(path)
    document = _parse_xml(text, path)
    sdf = document.find("sdf")
    if sdf is None:
        raise SdfError(path, 1, "the root element must be <sdf>")
    models = sdf.findall("model")
    if model is not None:
        models = [m for m in models if m.attrs.get("name") == model]
    if len(models) != 1:
        names = [m.attrs.get("name") for m in sdf.findall("model")]
        raise reader.error(
            sdf, f"expected one <model>{f' named {model!r}' if model else ''}, found {names}"
        )
    node = models[0]
    links: dict[str, Link] = {}
    for link_node in node.findall("link"):
        link = reader.link(link_node)
        if link.name in links:
            raise reader.error(link_node, f"link {link.name!r} is defined twice")
        links[link.name] = link
    joints: list[Joint] = []
    seen: set[str] = set()
    for joint_node in node.findall("joint"):
        joint = reader.joint(joint_node, links)
        if joint.name in seen:
            raise reader.error(joint_node, f"joint {joint.name!r} is defined twice")
        seen.add(joint.name)
        joints.append(joint)
    return SdfModel(node.attrs.get("name", ""), tuple(links.values()), tuple(joints), path)


def read_sdf(path: str | Path, *, model: str | None = None) -> SdfModel:
    """Read an SDF file (see :func:`parse_sdf`)."""
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except OSError as exc:
        raise SdfError(str(p), 0, f"cannot read: {exc.strerror}") from None
    return parse_sdf(text, path=str(p), model=model)
