"""The SDF and URDF readers, the tree builder and asset lookup."""

from __future__ import annotations

import re

import numpy as np
import pytest
from stride.runtime.robots import assets
from stride.runtime.robots.sdf import SdfError, parse_sdf, read_sdf
from stride.runtime.robots.tree import tree_from_sdf
from stride.runtime.robots.urdf import parse_urdf

TWO_LINKS = """<sdf version="1.6"><model name="arm">
  <link name="base"><pose>0 0 1 0 0 0</pose>
    <inertial><mass>2</mass><inertia><ixx>1</ixx><iyy>1</iyy><izz>1</izz></inertia></inertial>
  </link>
  <link name="tip"><pose>1 0 1 0 0 1.5707963267948966</pose>
    <inertial><pose>0.5 0 0 0 0 0</pose><mass>1</mass></inertial>
    <collision name="c"><geometry><box><size>1 0.2 0.2</size></box></geometry></collision>
  </link>
  <joint name="hinge" type="revolute"><parent>base</parent><child>tip</child>
    <pose>0 0 0.5 0 0 0</pose>
    <axis><xyz>0 0 2</xyz><limit><lower>-1</lower><upper>1</upper></limit></axis>
  </joint>
</model></sdf>"""


def test_reads_links_joints_and_frame_semantics() -> None:
    model = parse_sdf(TWO_LINKS, path="arm.sdf")
    assert [link.name for link in model.links] == ["base", "tip"]
    assert model.mass == pytest.approx(3.0)
    joint = model.joints[0]
    assert joint.axis == pytest.approx((0.0, 0.0, 1.0))  # normalised
    assert (joint.lower, joint.upper) == (-1.0, 1.0)
    tree = tree_from_sdf(model, "base")
    tip = tree.bodies[tree.index("tip")]
    # the joint frame is the child link frame moved by the joint pose (in the child frame)
    world = tree.reference_poses()[tree.index("tip")]
    assert world[:3, 3] == pytest.approx([1.0, 0.0, 1.5])
    # the centre of mass, 0.5 m along the tip link's x axis (world y), then 0.5 m below
    com_world = world[:3, :3] @ tip.com + world[:3, 3]
    assert com_world == pytest.approx([1.0, 0.5, 1.0])
    box_world = world @ tip.collisions[0].pose
    assert box_world[:3, 3] == pytest.approx([1.0, 0.0, 1.0])


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("<sdf><model name='m'><link name='a'>", r"^x\.sdf:1: not well-formed XML"),
        (
            "<sdf><model name='m'>\n<link name='a'/>\n<joint name='j' type='revolute'>"
            "<parent>a</parent><child>b</child><axis><xyz>0 0 1</xyz></axis></joint></model></sdf>",
            r"^x\.sdf:3: joint 'j': child link 'b' is not defined",
        ),
        (
            "<sdf><model name='m'>\n<link name='a'><pose>0 0</pose></link></model></sdf>",
            r"^x\.sdf:2: <pose> needs 6 numbers, got 2",
        ),
        (
            "<sdf><model name='m'>\n<link name='a'><visual name='v'>\n<geometry><cone/></geometry>"
            "</visual></link></model></sdf>",
            r"^x\.sdf:3: unsupported geometry <cone>",
        ),
        (
            "<sdf><model name='m'>\n<link name='a'/><link name='b'/>\n<joint name='j' type='screw'>"
            "</joint></model></sdf>",
            r"^x\.sdf:3: joint 'j' has type 'screw'",
        ),
    ],
)
def test_errors_name_file_and_line(text: str, message: str) -> None:
    with pytest.raises(SdfError, match=message):
        parse_sdf(text, path="x.sdf")


def test_revolute_loop_closure_is_refused() -> None:
    text = """<sdf version="1.6"><model name="loop">
      <link name="a"/><link name="b"><pose>1 0 0 0 0 0</pose></link>
      <link name="c"><pose>1 1 0 0 0 0</pose></link>
      <joint name="ab" type="revolute"><parent>a</parent><child>b</child>
        <axis><xyz>0 0 1</xyz></axis></joint>
      <joint name="bc" type="revolute"><parent>b</parent><child>c</child>
        <axis><xyz>0 0 1</xyz></axis></joint>
      <joint name="ca" type="revolute"><parent>c</parent><child>a</child>
        <axis><xyz>0 0 1</xyz></axis></joint>
    </model></sdf>"""
    model = parse_sdf(text, path="loop.sdf")
    with pytest.raises(SdfError, match=r"^loop\.sdf:8: joint 'ca' \(revolute\) closes a kinematic"):
        tree_from_sdf(model, "a")
    tree = tree_from_sdf(model, "a", joint_types={"ca": "ball"})
    assert [loop.name for loop in tree.loops] == ["ca"]
    poses = tree.reference_poses()
    loop = tree.loops[0]
    pa = poses[loop.body_a][:3, :3] @ loop.point_a + poses[loop.body_a][:3, 3]
    pb = poses[loop.body_b][:3, :3] @ loop.point_b + poses[loop.body_b][:3, 3]
    assert np.linalg.norm(pa - pb) < 1e-12


def test_urdf_chains_origins() -> None:
    text = """<robot name="r"><link name="a"><inertial><mass value="1"/></inertial></link>
      <link name="b"><visual><origin xyz="0 0 0.1"/>
        <geometry><sphere radius="0.1"/></geometry></visual></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
        <origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/><axis xyz="1 0 0"/></joint></robot>"""
    model = parse_urdf(text, path="r.urdf")
    assert model.link("b").pose[:3, 3] == pytest.approx([0, 0, 1])
    assert model.joints[0].type == "revolute" and model.joints[0].lower is None


def test_assets_found_and_missing_reported() -> None:
    path = assets.robot_file("cassie_description", "robots/cassie_v2.sdf")
    assert path.is_file() and read_sdf(path).name == "cassie"
    with pytest.raises(assets.AssetError, match=r"no robot description 'nope_description'"):
        assets.robot_file("nope_description", "x.sdf")
    with pytest.raises(
        assets.AssetError, match=re.escape("cassie_description: no file 'robots/x.sdf'")
    ):
        assets.robot_file("cassie_description", "robots/x.sdf")
    uri = "model://example-robot-data/robots/cassie_description/meshes/foot.stl"
    assert assets.resolve_uri(uri).name == "foot.stl"
