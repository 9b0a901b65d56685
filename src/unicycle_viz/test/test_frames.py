"""Frames from the truth: checked against rotation matrices built independently (numpy)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from unicycle_model.signals import TruthState
from unicycle_viz.frames import (
    frame_point,
    quat_about_x,
    quat_about_y,
    quat_about_z,
    quat_multiply,
    robot_transforms,
    rotate,
)
from unicycle_viz.geometry import robot_geometry


def _rx(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _ry(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _rz(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _matrix(q):
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def _compose(transforms, parent, child):
    """Position and rotation matrix of ``child`` in ``parent`` from a chain of transforms."""
    by_child = {t.child: t for t in transforms}
    chain = []
    node = child
    while node != parent:
        t = by_child[node]
        chain.append(t)
        node = t.parent
    pos, rot = np.zeros(3), np.eye(3)
    for t in reversed(chain):
        pos = pos + rot @ np.array(t.translation)
        rot = rot @ _matrix(t.rotation)
    return pos, rot


ANGLES = [(0.0, 0.0, 0.0), (0.3, -0.2, 0.1), (-1.2, 0.4, -0.35), (2.5, -0.05, 0.6)]


@pytest.mark.parametrize('psi, phi, theta', ANGLES)
def test_frame_orientation_is_the_model_s_heading_roll_pitch_sequence(robot, psi, phi, theta):
    """base_link in odom is Rz(psi) Rx(phi) Ry(theta) (threebody_derive: A, B, F), its origin
    r_w from the contact point along B.z (the axle), and a point on the frame axis at height
    h is r_w B.z + (h - r_w) F.z from the contact point."""
    g = robot_geometry(robot)
    truth = TruthState(roll=phi, pitch=theta, heading=psi, x=1.5, y=-2.0, wheel_angle=0.7,
                       turntable_angle=-1.1)
    trs = robot_transforms(truth, g)
    pos, rot = _compose(trs, 'odom', 'base_link')
    r_nb = _rz(psi) @ _rx(phi)
    r_nf = r_nb @ _ry(theta)
    assert np.allclose(rot, r_nf, atol=1e-12)
    assert np.allclose(pos, [1.5, -2.0, 0.0] + r_nb @ [0, 0, g.wheel_radius], atol=1e-12)
    # the wheel spins about the axle, the turntable about F.z at its height
    wpos, wrot = _compose(trs, 'odom', 'wheel_link')
    assert np.allclose(wrot, r_nf @ _ry(0.7), atol=1e-12) and np.allclose(wpos, pos)
    tpos, trot = _compose(trs, 'odom', 'turntable_link')
    assert np.allclose(trot, r_nf @ _rz(-1.1), atol=1e-12)
    assert np.allclose(tpos, pos + r_nf @ [0, 0, g.turntable_height], atol=1e-12)
    # frame_point: in the heading frame
    h = 0.9
    p = frame_point(phi, theta, h, g.wheel_radius)
    expect = _rx(phi) @ [0, 0, g.wheel_radius] + _rx(phi) @ _ry(theta) @ [0, 0, h - g.wheel_radius]
    assert np.allclose(p, expect, atol=1e-12)


def test_roll_positive_puts_the_right_side_down_and_pitch_positive_the_top_forward(robot):
    """REP 103 and PlantTruth's convention: roll > 0 right side down, pitch > 0 nose down."""
    g = robot_geometry(robot)
    top_rolled = frame_point(0.2, 0.0, 1.3, g.wheel_radius)
    assert top_rolled[1] < 0.0               # leaning to the right (-y)
    top_pitched = frame_point(0.0, 0.2, 1.3, g.wheel_radius)
    assert top_pitched[0] > 0.0              # top forward (+x)


def test_quaternion_helpers_are_unit_rotations_about_their_axes():
    for q, m in ((quat_about_x(0.4), _rx(0.4)), (quat_about_y(-0.7), _ry(-0.7)),
                 (quat_about_z(2.0), _rz(2.0))):
        assert math.isclose(sum(c * c for c in q), 1.0)
        assert np.allclose(_matrix(q), m, atol=1e-12)
        assert np.allclose(rotate(q, (0.3, -0.2, 0.5)), m @ [0.3, -0.2, 0.5], atol=1e-12)
    ab = quat_multiply(quat_about_x(0.4), quat_about_y(-0.7))
    assert np.allclose(_matrix(ab), _rx(0.4) @ _ry(-0.7), atol=1e-12)


def test_the_footprint_is_the_truth_s_contact_point_and_heading(robot):
    g = robot_geometry(robot)
    odom = robot_transforms(TruthState(x=3.0, y=4.0, heading=0.5, roll=0.1), g)[0]
    assert (odom.parent, odom.child) == ('odom', 'base_footprint')
    assert odom.translation == (3.0, 4.0, 0.0)
    assert np.allclose(_matrix(odom.rotation), _rz(0.5))
