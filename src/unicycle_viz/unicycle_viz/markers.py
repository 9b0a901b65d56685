"""Marker geometry: the floor's surface regions, the path, the setpoint, pushes, the fall.

Pure descriptions (:class:`MarkerSpec`) that :mod:`unicycle_viz.view_messages` turns into
``visualization_msgs/Marker``; every position is in ``odom`` [m].  What is drawn:

``floor`` (id = region index)
    each region of the scenario's ground map (:class:`unicycle_model.environment.Region`)
    as a flat box 1 cm high at the floor, its infinite bounds cut at :data:`FLOOR_EXTENT`,
    coloured by surface (:data:`SURFACE_COLOURS`); ``floor_label``: its surface's name.
``path`` / ``path_estimate`` (id = chunk number)
    the contact point's true path and the dead-reckoned one, as line strips of
    :data:`TRAIL_CHUNK` samples each: a step re-sends only its chunk (a bag carries each
    sample about ``TRAIL_CHUNK`` times, not the whole path every step).
``setpoint`` (id 0)
    the heading setpoint: an arrow :data:`SETPOINT_ARROW_LENGTH` long from the contact point.
``push`` (id = the push's index among the scenario's pushes)
    while a push acts (its interval overlaps the step's ``[t_k, t_k + T)``, as the plant
    applies it, :mod:`unicycle_plant.disturbances`): a force as an arrow ending at its point
    of application (on the frame's axis, ``height`` above the floor when upright, leaning
    with the frame), :data:`FORCE_SCALE` long per newton; a torque (roll, pitch, yaw) as an
    arrow along its axis at the frame's centre of mass, :data:`TORQUE_SCALE` per N·m.
    Deleted when the push ends.
``fall`` (id 0)
    once the truth reports the fall: a red sphere at the contact point and the time.

No ROS import.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from unicycle_model.environment import Push, Region

from .frames import ODOM, Vector, quat_about_z, rotate

__all__ = ['FLOOR_EXTENT', 'TRAIL_CHUNK', 'SETPOINT_ARROW_LENGTH', 'FORCE_SCALE',
           'TORQUE_SCALE', 'PUSH_OVERLAP_MIN', 'SURFACE_COLOURS', 'Colour', 'MarkerSpec',
           'region_markers', 'Trail', 'path_trail', 'estimate_trail', 'setpoint_arrow',
           'push_active', 'push_arrows', 'push_delete', 'fall_markers']

#: infinite region bounds are drawn to this distance from the origin [m]
FLOOR_EXTENT = 50.0
#: samples per path chunk (about one second at 18.2 Hz)
TRAIL_CHUNK = 18
#: length of the heading setpoint arrow [m]
SETPOINT_ARROW_LENGTH = 1.0
#: push force arrow length per newton [m/N] (60 N: 0.6 m)
FORCE_SCALE = 0.01
#: push torque arrow length per N·m [m/(N·m)] (5 N·m: 0.5 m)
TORQUE_SCALE = 0.1

Colour = tuple[float, float, float, float]

#: floor colours by surface preset (:data:`unicycle_model.environment.SURFACES`)
SURFACE_COLOURS: dict[str, Colour] = {
    'tile': (0.85, 0.85, 0.8, 0.5), 'rubber_mat': (0.15, 0.15, 0.2, 0.6),
    'dry_asphalt': (0.35, 0.35, 0.35, 0.6), 'wet_asphalt': (0.2, 0.25, 0.35, 0.6),
    'pebbled_paving': (0.6, 0.5, 0.4, 0.6),
}
_OTHER_SURFACE: Colour = (0.5, 0.5, 0.5, 0.5)
_PATH: Colour = (0.1, 0.6, 0.1, 1.0)
_PATH_ESTIMATE: Colour = (0.9, 0.6, 0.0, 1.0)
_SETPOINT: Colour = (0.1, 0.4, 0.95, 0.9)
_PUSH: Colour = (0.9, 0.1, 0.6, 1.0)
_FALL: Colour = (0.95, 0.05, 0.05, 0.9)
_IDENTITY = (1.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class MarkerSpec:
    """One marker (``visualization_msgs/Marker`` fields; positions in ``frame`` [m]).

    :param ns: namespace
    :param id: id within it
    :param kind: ``cube``, ``sphere``, ``arrow``, ``line_strip`` or ``text``
    :param action: ``add`` or ``delete``
    :param position: pose position [m]
    :param orientation: pose orientation ``(w, x, y, z)``
    :param scale: marker scale [m] (arrow with points: shaft, head diameter, head length)
    :param colour: ``(r, g, b, a)`` in [0, 1]
    :param points: line strip or arrow points [m]
    :param text: text of a ``text`` marker
    :param frame: frame id
    """

    ns: str
    id: int
    kind: str
    action: str = 'add'
    position: Vector = (0.0, 0.0, 0.0)
    orientation: tuple[float, float, float, float] = _IDENTITY
    scale: Vector = (1.0, 1.0, 1.0)
    colour: Colour = (1.0, 1.0, 1.0, 1.0)
    points: tuple[Vector, ...] = ()
    text: str = ''
    frame: str = ODOM


def _clip(v: float) -> float:
    return max(-FLOOR_EXTENT, min(FLOOR_EXTENT, v))


def region_markers(ground_map: Sequence[Region]) -> list[MarkerSpec]:
    """The floor regions.  The plant takes the first region that contains the contact
    point, so where regions overlap the earlier one is drawn on top (1 mm higher)."""
    out: list[MarkerSpec] = []
    n = len(ground_map)
    for i, region in enumerate(ground_map):
        x0, x1 = _clip(region.x_min), _clip(region.x_max)
        y0, y1 = _clip(region.y_min), _clip(region.y_max)
        if not (x1 > x0 and y1 > y0):
            continue                   # wholly beyond the drawn extent
        z = 0.005 + 0.001 * (n - i)
        centre = (0.5 * (x0 + x1), 0.5 * (y0 + y1), z)
        out.append(MarkerSpec('floor', i, 'cube', position=centre,
                              scale=(x1 - x0, y1 - y0, 0.01),
                              colour=SURFACE_COLOURS.get(region.surface, _OTHER_SURFACE)))
        out.append(MarkerSpec('floor_label', i, 'text', position=(centre[0], centre[1], 0.05),
                              scale=(0.3, 0.3, 0.3), colour=(1.0, 1.0, 1.0, 1.0),
                              text=region.surface))
    return out


class Trail:
    """A path drawn as chunks of :data:`TRAIL_CHUNK` samples (see the module docstring).

    :param ns: marker namespace
    :param colour: line colour
    :param width: line width [m]
    """

    def __init__(self, ns: str, colour: Colour, width: float = 0.03) -> None:
        self.ns = ns
        self.colour = colour
        self.width = width
        self._chunk: list[Vector] = []
        self._index = 0
        self._count = 0

    def add(self, x: float, y: float) -> MarkerSpec:
        """Append a sample [m]; the marker of its chunk (which starts with the previous
        chunk's last sample, so the line has no gaps)."""
        point = (x, y, 0.02)
        if self._count and self._count % TRAIL_CHUNK == 0:
            self._index += 1
            self._chunk = self._chunk[-1:]
        self._chunk.append(point)
        self._count += 1
        return MarkerSpec(self.ns, self._index, 'line_strip', scale=(self.width, 0.0, 0.0),
                          colour=self.colour, points=tuple(self._chunk))


def path_trail() -> Trail:
    """The true contact-point path."""
    return Trail('path', _PATH)


def estimate_trail() -> Trail:
    """The dead-reckoned path."""
    return Trail('path_estimate', _PATH_ESTIMATE)


def setpoint_arrow(x: float, y: float, heading: float) -> MarkerSpec:
    """The heading setpoint [rad] as an arrow from the contact point ``(x, y)`` [m]."""
    tip = (x + SETPOINT_ARROW_LENGTH * math.cos(heading),
           y + SETPOINT_ARROW_LENGTH * math.sin(heading), 0.03)
    return MarkerSpec('setpoint', 0, 'arrow', scale=(0.03, 0.07, 0.1), colour=_SETPOINT,
                      points=((x, y, 0.03), tip))


#: a push is drawn on a step it covers for longer than this [s]: the step grid is integer
#: nanoseconds (54 945 055 ns, 0.45 ns longer than 1/18.2 s), so step 181 ends 10 ns after
#: 10 s and would otherwise show a push starting at 10 s
PUSH_OVERLAP_MIN = 1e-6


def push_active(push: Push, t: float, period: float) -> bool:
    """Whether ``push`` acts during the step ``[t, t + period)`` [s] (for longer than
    :data:`PUSH_OVERLAP_MIN`)."""
    return min(t + period, push.end) - max(t, push.t) > PUSH_OVERLAP_MIN


def push_arrows(index: int, push: Push, contact: Vector, heading: float,
                application: Vector, centre_of_mass: Vector) -> list[MarkerSpec]:
    """The arrows of one acting push (force and torque, see the module docstring).

    :param index: the push's index among the scenario's pushes (marker ids ``2 index``,
        ``2 index + 1``)
    :param contact: the contact point in ``odom`` [m]
    :param heading: the robot's heading [rad]
    :param application: the force's point of application from the contact point, in the
        heading frame [m] (:func:`unicycle_viz.frames.frame_point` at ``push.height``)
    :param centre_of_mass: the frame's centre of mass from the contact point, in the
        heading frame [m]
    """
    yaw = quat_about_z(heading)
    out: list[MarkerSpec] = []

    def world(v: Vector) -> Vector:
        w = rotate(yaw, v)
        return contact[0] + w[0], contact[1] + w[1], contact[2] + w[2]

    force = (push.longitudinal_force, push.lateral_force, 0.0)
    if any(force):
        tip = world(application)
        d = rotate(yaw, force)
        tail = (tip[0] - FORCE_SCALE * d[0], tip[1] - FORCE_SCALE * d[1],
                tip[2] - FORCE_SCALE * d[2])
        out.append(MarkerSpec('push', 2 * index, 'arrow', scale=(0.03, 0.07, 0.1),
                              colour=_PUSH, points=(tail, tip)))
    torque = (push.roll_torque, push.pitch_torque, push.yaw_torque)
    if any(torque):
        base = world(centre_of_mass)
        d = rotate(yaw, torque)
        tip = (base[0] + TORQUE_SCALE * d[0], base[1] + TORQUE_SCALE * d[1],
               base[2] + TORQUE_SCALE * d[2])
        out.append(MarkerSpec('push', 2 * index + 1, 'arrow', scale=(0.05, 0.1, 0.1),
                              colour=_PUSH, points=(base, tip)))
    return out


def push_delete(index: int) -> list[MarkerSpec]:
    """Delete the arrows of push ``index`` (it ended)."""
    return [MarkerSpec('push', 2 * index + k, 'arrow', action='delete') for k in (0, 1)]


def fall_markers(x: float, y: float, t: float) -> list[MarkerSpec]:
    """The fall at the contact point ``(x, y)`` [m] at time ``t`` [s]."""
    return [MarkerSpec('fall', 0, 'sphere', position=(x, y, 0.1), scale=(0.4, 0.4, 0.4),
                       colour=_FALL),
            MarkerSpec('fall', 1, 'text', position=(x, y, 0.6), scale=(0.25, 0.25, 0.25),
                       colour=_FALL, text=f'fell at {t:.2f} s')]
