"""The robot's frames (REP 105) from the emulator's true state: pure kinematics.

Frames and what moves them (the rotations of :mod:`unicycle_model.threebody_derive`):

``odom``
    the floor, world-fixed (REP 105's odometry frame; here it never drifts: the emulator
    knows where the robot is).  x, y as the truth's contact point.
``base_footprint``
    the contact point on the floor, rotated by the heading psi about ``odom``'s z: the
    heading frame A of the model.  ``odom -> base_footprint`` is the EMULATOR'S GROUND
    TRUTH (``PlantTruth.x, y, heading``), not an estimate.
``base_link``
    the frame body, origin on the axle: A rotated by the roll phi about A.x (B), then by the
    pitch theta about B.y (F).  Its origin is ``r_w`` from the contact point along B.z,
    ``r_w (0, -sin phi, cos phi)`` in A.
``wheel_link``
    the wheel, rotated by the wheel angle alpha (relative to the frame) about the axle y.
``turntable_link``
    the turntable's centre, ``turntable_height`` above the axle on F.z, rotated by the
    turntable angle beta (relative to the frame) about F.z.
``base_footprint_estimate``
    what the robot believes (:mod:`unicycle_viz.dead_reckoning`): a separate frame, so the
    estimate never fights the truth in the tf tree.

Quaternions are ``(w, x, y, z)``; rotations compose right to left in the body sense.
No ROS import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.signals import TruthState

from .geometry import RobotGeometry

__all__ = ['ODOM', 'BASE_FOOTPRINT', 'BASE_LINK', 'WHEEL_LINK', 'TURNTABLE_LINK',
           'FOOTPRINT_ESTIMATE', 'WHEEL_JOINT', 'TURNTABLE_JOINT', 'FOOTPRINT_JOINT',
           'Quaternion', 'Vector', 'Transform', 'quat_multiply', 'quat_about_x',
           'quat_about_y', 'quat_about_z', 'rotate', 'frame_orientation', 'axle_offset',
           'frame_point', 'robot_transforms', 'planar_transform']

ODOM = 'odom'
BASE_FOOTPRINT = 'base_footprint'
BASE_LINK = 'base_link'
WHEEL_LINK = 'wheel_link'
TURNTABLE_LINK = 'turntable_link'
FOOTPRINT_ESTIMATE = 'base_footprint_estimate'
#: joint names of the URDF (``wheel_joint``, ``turntable_joint``: as ``joint_states``)
WHEEL_JOINT = 'wheel_joint'
TURNTABLE_JOINT = 'turntable_joint'
FOOTPRINT_JOINT = 'base_footprint_joint'

Quaternion = tuple[float, float, float, float]
Vector = tuple[float, float, float]


@dataclass(frozen=True)
class Transform:
    """``parent -> child``: the child's origin in the parent [m] and its orientation."""

    parent: str
    child: str
    translation: Vector
    rotation: Quaternion


def quat_multiply(a: Quaternion, b: Quaternion) -> Quaternion:
    """Hamilton product ``a b`` (rotate by ``b`` in ``a``'s rotated frame)."""
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return (aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw)


def quat_about_x(angle: float) -> Quaternion:
    """Rotation by ``angle`` [rad] about x."""
    return math.cos(0.5 * angle), math.sin(0.5 * angle), 0.0, 0.0


def quat_about_y(angle: float) -> Quaternion:
    """Rotation by ``angle`` [rad] about y."""
    return math.cos(0.5 * angle), 0.0, math.sin(0.5 * angle), 0.0


def quat_about_z(angle: float) -> Quaternion:
    """Rotation by ``angle`` [rad] about z."""
    return math.cos(0.5 * angle), 0.0, 0.0, math.sin(0.5 * angle)


def rotate(q: Quaternion, v: Vector) -> Vector:
    """``v`` rotated by the unit quaternion ``q``."""
    w, x, y, z = q
    vx, vy, vz = v
    # v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
    cx, cy, cz = y * vz - z * vy, z * vx - x * vz, x * vy - y * vx
    return (vx + 2.0 * (w * cx + y * cz - z * cy),
            vy + 2.0 * (w * cy + z * cx - x * cz),
            vz + 2.0 * (w * cz + x * cy - y * cx))


def frame_orientation(roll: float, pitch: float) -> Quaternion:
    """The frame F in the heading frame A: roll about A.x, then pitch about B.y."""
    return quat_multiply(quat_about_x(roll), quat_about_y(pitch))


def axle_offset(roll: float, wheel_radius: float) -> Vector:
    """The axle (``base_link``'s origin) from the contact point, in A [m]:
    ``r_w`` along B.z."""
    return 0.0, -wheel_radius * math.sin(roll), wheel_radius * math.cos(roll)


def frame_point(roll: float, pitch: float, height: float, wheel_radius: float) -> Vector:
    """The point of the frame's axis (F.z through the axle) ``height`` [m] above the
    ground when upright, in A, from the contact point [m]."""
    up = rotate(frame_orientation(roll, pitch), (0.0, 0.0, height - wheel_radius))
    ax = axle_offset(roll, wheel_radius)
    return ax[0] + up[0], ax[1] + up[1], ax[2] + up[2]


def planar_transform(parent: str, child: str, x: float, y: float, heading: float) -> Transform:
    """A pose on the floor: ``(x, y)`` [m] and a heading [rad] about z."""
    return Transform(parent, child, (x, y, 0.0), quat_about_z(heading))


def robot_transforms(truth: TruthState, geometry: RobotGeometry) -> tuple[Transform, ...]:
    """The four moving transforms of the robot from its true state: ``odom ->
    base_footprint`` (contact point, heading), ``base_footprint -> base_link`` (roll,
    pitch), ``base_link -> wheel_link`` (wheel angle), ``base_link -> turntable_link``
    (turntable angle)."""
    return (
        planar_transform(ODOM, BASE_FOOTPRINT, truth.x, truth.y, truth.heading),
        Transform(BASE_FOOTPRINT, BASE_LINK, axle_offset(truth.roll, geometry.wheel_radius),
                  frame_orientation(truth.roll, truth.pitch)),
        Transform(BASE_LINK, WHEEL_LINK, (0.0, 0.0, 0.0), quat_about_y(truth.wheel_angle)),
        Transform(BASE_LINK, TURNTABLE_LINK, (0.0, 0.0, geometry.turntable_height),
                  quat_about_z(truth.turntable_angle)),
    )
