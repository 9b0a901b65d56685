"""Sign conventions of unicycle_model.conventions, checked on the linear models."""

from __future__ import annotations

import numpy as np

from unicycle_model import conventions
from unicycle_model.lateral import lateral_matrices
from unicycle_model.longitudinal import longitudinal_model


def test_joint_names():
    assert conventions.WHEEL_JOINT == 'wheel_joint'
    assert conventions.TURNTABLE_JOINT == 'turntable_joint'


def test_positive_yaw_torque_gives_positive_yaw_acceleration(robot):
    a, b = lateral_matrices(robot, 2.0)
    xdot = a @ np.zeros(3) + b[:, 0] * 0.1
    assert xdot[2] > 0.0 and xdot[0] == 0.0


def test_gravity_destabilizes_roll_in_the_positive_direction(robot):
    a, _ = lateral_matrices(robot, 2.0)
    xdot = a @ np.array([0.0, 0.01, 0.0])        # leaning right side down
    assert xdot[0] > 0.0                         # falls further right


def test_left_turn_pushes_roll_positive(robot):
    """Centrifugal force and wheel precession of a left turn roll the robot right side down."""
    a, _ = lateral_matrices(robot, 2.0)
    assert (a @ np.array([0.0, 0.0, 0.1]))[0] > 0.0
    a_back, _ = lateral_matrices(robot, -2.0)     # rolling backwards: opposite
    assert (a_back @ np.array([0.0, 0.0, 0.1]))[0] < 0.0


def test_forward_wheel_torque_accelerates_wheel_forward_and_pitches_frame_back(robot):
    a, b = longitudinal_model(robot).state_space()
    xdot = b[:, 0] * 1.0                          # x = [Omega, thetadot, theta]
    assert xdot[0] > 0.0 and xdot[1] < 0.0


def test_gravity_destabilizes_pitch_forward(robot):
    a, _ = longitudinal_model(robot).state_space()
    xdot = a @ np.array([0.0, 0.0, 0.01])         # leaning forward
    assert xdot[1] > 0.0                          # falls further forward
