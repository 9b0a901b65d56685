"""The robot's URDF, generated from its parameters (:mod:`unicycle_viz.geometry`).

Links and joints (frame names of :mod:`unicycle_viz.frames`)::

    base_footprint --floating (roll, pitch; r_w up)--> base_link   (frame body)
    base_link --continuous about y--> wheel_link                    (wheel_joint)
    base_link --continuous about z, turntable_height up--> turntable_link  (turntable_joint)
    base_link --fixed, frame_com up--> imu_link

Every number is the parameters': masses and inertias of the three bodies (``robot.wheel``,
``robot.frame``, ``robot.turntable``: each inertial at its centre of mass), the wheel
radius, the joint heights.  ``base_footprint -> base_link`` has two degrees of freedom
(roll about the contact point, then pitch about the axle), which URDF has no joint type
for: it is ``floating``, as robot_state_publisher leaves it to the node that knows the
pose (``robot_state`` publishes it on ``/tf``).  ``imu_link`` is where the gyros are
drawn: the thesis does not say where on the frame they sit, and their readings (the
frame's rates and attitude) are the same anywhere on it; it is the one fixed joint, so
``/tf_static`` carries it.  No ROS import.
"""

from __future__ import annotations

from xml.sax.saxutils import quoteattr

from unicycle_model.params import RobotParams

from .frames import (
    BASE_FOOTPRINT,
    BASE_LINK,
    FOOTPRINT_JOINT,
    TURNTABLE_JOINT,
    TURNTABLE_LINK,
    WHEEL_JOINT,
    WHEEL_LINK,
    Transform,
)
from .geometry import MAST_RADIUS, WHEEL_WIDTH, RobotGeometry, robot_geometry

__all__ = ['ROBOT_NAME', 'IMU_LINK', 'IMU_JOINT', 'robot_urdf', 'static_transforms']

ROBOT_NAME = 'unicycle'
IMU_LINK = 'imu_link'
IMU_JOINT = 'imu_joint'

_MATERIALS = {'wheel': (0.1, 0.1, 0.1, 1.0), 'frame': (0.55, 0.6, 0.65, 1.0),
              'turntable': (0.85, 0.45, 0.1, 1.0), 'mast': (0.4, 0.4, 0.45, 1.0)}


def _f(x: float) -> str:
    """A number as URDF text: ``repr`` of the float (round-trips exactly)."""
    return repr(float(x))


def _xyz(*v: float) -> str:
    return ' '.join(_f(x) for x in v)


def _inertial(mass: float, z: float, ixx: float, iyy: float, izz: float) -> str:
    return (f'    <inertial>\n      <origin xyz="{_xyz(0, 0, z)}" rpy="0 0 0"/>\n'
            f'      <mass value="{_f(mass)}"/>\n'
            f'      <inertia ixx="{_f(ixx)}" ixy="0.0" ixz="0.0" iyy="{_f(iyy)}" iyz="0.0" '
            f'izz="{_f(izz)}"/>\n    </inertial>\n')


def _visual(geometry: str, material: str, xyz: tuple[float, float, float] = (0.0, 0.0, 0.0),
            rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)) -> str:
    return (f'    <visual>\n      <origin xyz="{_xyz(*xyz)}" rpy="{_xyz(*rpy)}"/>\n'
            f'      <geometry>{geometry}</geometry>\n'
            f'      <material name={quoteattr(material)}/>\n    </visual>\n')


def _joint(name: str, kind: str, parent: str, child: str, xyz: tuple[float, float, float],
           axis: tuple[float, float, float] | None = None) -> str:
    out = (f'  <joint name={quoteattr(name)} type={quoteattr(kind)}>\n'
           f'    <parent link={quoteattr(parent)}/>\n    <child link={quoteattr(child)}/>\n'
           f'    <origin xyz="{_xyz(*xyz)}" rpy="0 0 0"/>\n')
    if axis is not None:
        out += f'    <axis xyz="{_xyz(*axis)}"/>\n'
    return out + '  </joint>\n'


def robot_urdf(robot: RobotParams) -> str:
    """The URDF (XML text) of the robot with parameters ``robot``.

    :raises ValueError: as :func:`~unicycle_viz.geometry.robot_geometry`
    """
    g = robot_geometry(robot)
    box = g.frame_box
    box_top = g.frame_com + 0.5 * box[2]
    tt_bottom = g.turntable_height - 0.5 * g.turntable_thickness
    mast = max(tt_bottom - box_top, 0.0)
    half_pi = 1.5707963267948966
    materials = ''.join(f'  <material name="{name}"><color rgba="{_xyz(*rgba)}"/></material>\n'
                        for name, rgba in _MATERIALS.items())
    wheel = (f'  <link name="{WHEEL_LINK}">\n'
             + _inertial(g.wheel_mass, 0.0, g.wheel_diametral_inertia, g.wheel_spin_inertia,
                         g.wheel_diametral_inertia)
             + _visual(f'<cylinder radius="{_f(g.wheel_radius)}" length="{_f(WHEEL_WIDTH)}"/>',
                       'wheel', rpy=(half_pi, 0.0, 0.0))
             + _collision_cylinder(g.wheel_radius, WHEEL_WIDTH)
             + '  </link>\n')
    frame_visuals = _visual(f'<box size="{_xyz(*box)}"/>', 'frame', xyz=(0.0, 0.0, g.frame_com))
    if mast > 0.0:
        frame_visuals += _visual(f'<cylinder radius="{_f(MAST_RADIUS)}" length="{_f(mast)}"/>',
                                 'mast', xyz=(0.0, 0.0, box_top + 0.5 * mast))
    frame = (f'  <link name="{BASE_LINK}">\n'
             + _inertial(g.frame_mass, g.frame_com, *g.frame_inertia)
             + frame_visuals + '  </link>\n')
    thickness = max(g.turntable_thickness, 0.005)
    turntable = (f'  <link name="{TURNTABLE_LINK}">\n'
                 + _inertial(g.turntable_mass, 0.0, g.turntable_inertia[0],
                             g.turntable_inertia[0], g.turntable_inertia[1])
                 + _visual(f'<cylinder radius="{_f(g.turntable_radius)}" '
                           f'length="{_f(thickness)}"/>', 'turntable')
                 + _visual(f'<box size="{_xyz(g.turntable_radius, 0.04, thickness * 1.2)}"/>',
                           'frame', xyz=(0.5 * g.turntable_radius, 0.0, 0.0))
                 + '  </link>\n')
    imu = _imu_transform(g)
    return (f'<?xml version="1.0"?>\n<robot name="{ROBOT_NAME}">\n'
            '  <!-- generated from robot.* by unicycle_viz.urdf: do not edit -->\n'
            + materials
            + f'  <link name="{BASE_FOOTPRINT}"/>\n'
            + frame + wheel + turntable
            + f'  <link name="{IMU_LINK}"/>\n'
            + _joint(FOOTPRINT_JOINT, 'floating', BASE_FOOTPRINT, BASE_LINK,
                     (0.0, 0.0, g.wheel_radius))
            + _joint(WHEEL_JOINT, 'continuous', BASE_LINK, WHEEL_LINK, (0.0, 0.0, 0.0),
                     (0.0, 1.0, 0.0))
            + _joint(TURNTABLE_JOINT, 'continuous', BASE_LINK, TURNTABLE_LINK,
                     (0.0, 0.0, g.turntable_height), (0.0, 0.0, 1.0))
            + _joint(IMU_JOINT, 'fixed', BASE_LINK, IMU_LINK, imu.translation)
            + '</robot>\n')


def _collision_cylinder(radius: float, length: float) -> str:
    return (f'    <collision>\n      <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>\n'
            f'      <geometry><cylinder radius="{_f(radius)}" length="{_f(length)}"/>'
            '</geometry>\n    </collision>\n')


def _imu_transform(g: RobotGeometry) -> Transform:
    return Transform(BASE_LINK, IMU_LINK, (0.0, 0.0, g.frame_com), (1.0, 0.0, 0.0, 0.0))


def static_transforms(robot: RobotParams) -> tuple[Transform, ...]:
    """The URDF's fixed joints as transforms (``/tf_static``): ``base_link -> imu_link``."""
    return (_imu_transform(robot_geometry(robot)),)
