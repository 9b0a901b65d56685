"""The URDF: parsed by urdf_parser_py (ROS's own parser), its numbers robot.yaml's."""

from __future__ import annotations

import dataclasses
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml
from urdf_parser_py.urdf import URDF

from unicycle_viz.geometry import robot_geometry
from unicycle_viz.urdf import robot_urdf, static_transforms

CONFIG = Path(__file__).resolve().parents[3] / 'config'


def _yaml_robot() -> dict:
    """robot.yaml read as plain YAML (not through our loader)."""
    return yaml.safe_load((CONFIG / 'robot.yaml').read_text())['/**']['ros__parameters']['robot']


def test_the_urdf_parses_and_its_numbers_are_robot_yaml_s(robot):
    y = _yaml_robot()
    model = URDF.from_xml_string(robot_urdf(robot))
    links = {link.name: link for link in model.links}
    joints = {j.name: j for j in model.joints}
    assert model.get_root() == 'base_footprint'
    assert set(links) == {'base_footprint', 'base_link', 'wheel_link', 'turntable_link',
                          'imu_link'}
    r = y['wheel']['radius']
    # masses
    assert links['wheel_link'].inertial.mass == y['wheel']['mass']
    assert links['base_link'].inertial.mass == y['frame']['mass']
    assert links['turntable_link'].inertial.mass == y['turntable']['mass']
    # inertias: wheel (axle along y), frame about its centre of mass, turntable disk
    wi = links['wheel_link'].inertial.inertia
    assert (wi.ixx, wi.iyy, wi.izz) == (y['wheel']['diametral_inertia'],
                                        y['wheel']['spin_inertia'],
                                        y['wheel']['diametral_inertia'])
    fi = links['base_link'].inertial.inertia
    assert (fi.ixx, fi.iyy, fi.izz) == (y['frame']['inertia_x'], y['frame']['inertia_y'],
                                        y['frame']['inertia_z'])
    ti = links['turntable_link'].inertial.inertia
    assert (ti.ixx, ti.iyy, ti.izz) == (y['turntable']['inertia_xy'],
                                        y['turntable']['inertia_xy'],
                                        y['turntable']['inertia_z'])
    assert (wi.ixy, wi.ixz, wi.iyz) == (0.0, 0.0, 0.0)
    # heights: the frame's centre of mass and the turntable above the axle, the axle r up
    assert links['base_link'].inertial.origin.xyz[2] == pytest.approx(
        y['frame']['com_height'] - r, abs=1e-15)
    assert joints['turntable_joint'].origin.xyz[2] == pytest.approx(
        y['turntable']['com_height'] - r, abs=1e-15)
    assert joints['base_footprint_joint'].origin.xyz == [0.0, 0.0, r]
    # the wheel is drawn with the rolling radius
    assert links['wheel_link'].visual.geometry.radius == r
    # joints: what moves them
    assert joints['wheel_joint'].type == 'continuous' and joints['wheel_joint'].axis == [0, 1, 0]
    assert joints['turntable_joint'].type == 'continuous'
    assert joints['turntable_joint'].axis == [0, 0, 1]
    assert joints['base_footprint_joint'].type == 'floating'
    assert joints['imu_joint'].type == 'fixed'
    assert (joints['wheel_joint'].parent, joints['turntable_joint'].parent) == \
        ('base_link', 'base_link')


def test_the_urdf_is_generated_from_the_parameters_not_kept_beside_them(robot):
    """Another wheel radius and turntable mass give another URDF with those numbers."""
    other = dataclasses.replace(robot, wheel=dataclasses.replace(robot.wheel, radius=0.3),
                                turntable=dataclasses.replace(robot.turntable, mass=20.0))
    model = URDF.from_xml_string(robot_urdf(other))
    links = {link.name: link for link in model.links}
    assert links['wheel_link'].visual.geometry.radius == 0.3
    assert links['turntable_link'].inertial.mass == 20.0
    assert robot_urdf(other) != robot_urdf(robot)


def test_the_drawn_bodies_have_the_bodies_mass_properties(robot):
    """The frame box and the turntable disk are the uniform bodies with the parameters'
    mass and inertias (so the drawing is not a guess): their inertias recomputed from the
    drawn dimensions equal the parameters."""
    g = robot_geometry(robot)
    a, b, c = g.frame_box
    m = robot.frame.mass
    assert m * (b * b + c * c) / 12 == pytest.approx(robot.frame.inertia_x, rel=1e-12)
    assert m * (a * a + c * c) / 12 == pytest.approx(robot.frame.inertia_y, rel=1e-12)
    assert m * (a * a + b * b) / 12 == pytest.approx(robot.frame.inertia_z, rel=1e-12)
    R, h, mt = g.turntable_radius, g.turntable_thickness, robot.turntable.mass
    assert mt * R * R / 2 == pytest.approx(robot.turntable.inertia_z, rel=1e-12)
    assert mt * (3 * R * R + h * h) / 12 == pytest.approx(robot.turntable.inertia_xy, rel=1e-9)
    assert pytest.approx(0.30, abs=1e-3) == R       # robot.yaml: "disc R = 0.30 m"
    assert pytest.approx(0.05, abs=1e-3) == h       # docs/design.md, the robot seen
    assert pytest.approx((0.20, 0.16, 0.75), abs=5e-3) == (a, b, c)


def test_the_urdf_is_well_formed_xml_with_one_parent_per_link(robot):
    root = ET.fromstring(robot_urdf(robot))
    children = [j.find('child').get('link') for j in root.iter('joint')]
    assert len(children) == len(set(children)) == len(list(root.iter('link'))) - 1


def test_a_frame_no_box_can_have_is_refused_naming_the_parameters(robot):
    bad = dataclasses.replace(robot, frame=dataclasses.replace(robot.frame, inertia_z=5.0))
    with pytest.raises(ValueError, match='triangle inequality'):
        robot_urdf(bad)


def test_the_static_transform_is_the_urdf_s_fixed_joint(robot):
    model = URDF.from_xml_string(robot_urdf(robot))
    imu = {j.name: j for j in model.joints}['imu_joint']
    (tr,) = static_transforms(robot)
    assert (tr.parent, tr.child) == (imu.parent, imu.child)
    assert list(tr.translation) == imu.origin.xyz
    assert math.isclose(sum(q * q for q in tr.rotation), 1.0)
