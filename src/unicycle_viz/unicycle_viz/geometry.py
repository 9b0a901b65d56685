"""The robot's shape, derived from its physical parameters (``robot.*``, one source).

Three bodies, as the three-body model has them (:mod:`unicycle_model.threebody_derive`):
the wheel (a disk of radius ``r_w`` spinning about the axle), the frame (pitching about
the axle) and the turntable (the yaw reaction mass, spinning about the frame's vertical
axis).  Everything here comes from :class:`unicycle_model.params.RobotParams`:

* heights: the axle is ``r_w`` above the contact point; the frame's and the turntable's
  centres of mass are ``com_height - r_w`` above the axle;
* the turntable is the uniform disk with its mass and inertias: ``I_z = m R^2 / 2`` gives
  the radius, ``I_xy = m (3 R^2 + h^2) / 12`` the thickness (0.30 m and 0.05 m for
  ``config/robot.yaml``);
* the frame is drawn as the uniform box with its mass and principal inertias about its
  centre of mass (``I_x = m (b^2 + c^2) / 12`` ..., solved for depth ``a``, width ``b``,
  height ``c``: 0.20 x 0.16 x 0.75 m) -- the inertia-equivalent box, not a CAD shape;
* the wheel's width is not a parameter of the model (a thin disk: knife-edge contact);
  it is drawn :data:`WHEEL_WIDTH` wide.

No ROS import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.params import RobotParams

__all__ = ['WHEEL_WIDTH', 'MAST_RADIUS', 'RobotGeometry', 'robot_geometry']

#: drawn width of the wheel [m]: the model's wheel is a thin disk (no width); a display
#: choice, not a parameter of the physics
WHEEL_WIDTH = 0.05
#: drawn radius of the mast joining the frame box to the turntable [m] (display only)
MAST_RADIUS = 0.02


@dataclass(frozen=True)
class RobotGeometry:
    """Dimensions [m] and mass properties [kg, kg·m²] of the three bodies.

    Heights are above the axle (``base_link``'s origin) unless named ``*_above_ground``.

    :param wheel_radius: rolling radius r_w [m]
    :param wheel_mass: [kg]
    :param wheel_spin_inertia: about the axle (y) [kg·m²]
    :param wheel_diametral_inertia: about a diameter (x, z) [kg·m²]
    :param frame_mass: [kg]
    :param frame_com: frame centre of mass above the axle [m]
    :param frame_inertia: (I_x, I_y, I_z) about the frame's centre of mass [kg·m²]
    :param frame_box: (depth x, width y, height z) of the inertia-equivalent box [m]
    :param turntable_mass: [kg]
    :param turntable_height: turntable centre (its joint) above the axle [m]
    :param turntable_inertia: (I_xy, I_z) about its centre [kg·m²]
    :param turntable_radius: radius of the equivalent disk [m]
    :param turntable_thickness: thickness of the equivalent disk [m]
    """

    wheel_radius: float
    wheel_mass: float
    wheel_spin_inertia: float
    wheel_diametral_inertia: float
    frame_mass: float
    frame_com: float
    frame_inertia: tuple[float, float, float]
    frame_box: tuple[float, float, float]
    turntable_mass: float
    turntable_height: float
    turntable_inertia: tuple[float, float]
    turntable_radius: float
    turntable_thickness: float


def _box(mass: float, ix: float, iy: float, iz: float) -> tuple[float, float, float]:
    """Sides (a along x, b along y, c along z) [m] of the uniform box of ``mass`` [kg] with
    principal inertias ``ix, iy, iz`` [kg·m²] about its centre."""
    # I_x = m (b² + c²)/12, I_y = m (a² + c²)/12, I_z = m (a² + b²)/12
    sx, sy, sz = (12.0 * i / mass for i in (ix, iy, iz))
    a2 = 0.5 * (sy + sz - sx)
    b2 = 0.5 * (sx + sz - sy)
    c2 = 0.5 * (sx + sy - sz)
    if min(a2, b2, c2) <= 0.0:
        raise ValueError(f'frame inertias ({ix}, {iy}, {iz}) kg m^2 of a {mass} kg frame '
                         'violate the triangle inequality of a rigid body\'s principal '
                         'inertias: no box has them')
    return math.sqrt(a2), math.sqrt(b2), math.sqrt(c2)


def _disk(mass: float, i_xy: float, i_z: float) -> tuple[float, float]:
    """Radius and thickness [m] of the uniform disk of ``mass`` [kg] with spin inertia
    ``i_z`` and diametral inertia ``i_xy`` [kg·m²]; thickness 0 when ``i_xy`` is below a
    flat disk's ``m R² / 4``."""
    radius = math.sqrt(2.0 * i_z / mass)
    h2 = 12.0 * i_xy / mass - 3.0 * radius ** 2
    return radius, math.sqrt(h2) if h2 > 0.0 else 0.0


def robot_geometry(robot: RobotParams) -> RobotGeometry:
    """The geometry of the robot with parameters ``robot``.

    :raises ValueError: when the frame's inertias fit no box
    """
    r = robot.wheel.radius
    f, t = robot.frame, robot.turntable      # above the axle: RobotParams.validate
    radius, thickness = _disk(t.mass, t.inertia_xy, t.inertia_z)
    return RobotGeometry(
        wheel_radius=r, wheel_mass=robot.wheel.mass,
        wheel_spin_inertia=robot.wheel.spin_inertia,
        wheel_diametral_inertia=robot.wheel.diametral_inertia,
        frame_mass=f.mass, frame_com=f.com_height - r,
        frame_inertia=(f.inertia_x, f.inertia_y, f.inertia_z),
        frame_box=_box(f.mass, f.inertia_x, f.inertia_y, f.inertia_z),
        turntable_mass=t.mass, turntable_height=t.com_height - r,
        turntable_inertia=(t.inertia_xy, t.inertia_z),
        turntable_radius=radius, turntable_thickness=thickness)
