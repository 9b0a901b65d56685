"""Scripted disturbances and faults: pushes, sensor bias steps, stuck sensors, torque loss.

Issue 3 ("Disturbances and faults, scriptable from scenarios").  A run carries a list of
events (``plant.disturbances``, a YAML string parameter because ROS parameters are flat;
a scenario's ``disturbances:`` section is passed through unchanged).  Every event has a
start time ``t`` [s] and a ``kind``:

``push``
    external load on the robot for ``duration`` [s] (a short push; its impulse is the load
    times the duration).  Any of

    * ``roll_torque`` [N*m] about +x (roll > 0 = right side down), ``pitch_torque`` [N*m]
      about +y (pitch > 0 = leaning forward), both on the frame;
    * ``yaw_torque`` [N*m] about +z on the frame;
    * ``lateral_force`` [N] along +y (world left of a robot heading along +x) and/or
      ``longitudinal_force`` [N] along the heading, at ``height`` [m] above the ground on
      the frame (default 0.9 m, the centre of mass height of ch 5).

    A lateral force ``F`` at height ``z`` is the roll torque ``-z F`` about the contact
    point (``(0,0,z) x (0,F,0)``); a longitudinal force ``F`` is the generalized forces
    ``Q_alpha = F r_w``, ``Q_theta = F z`` of :mod:`unicycle_model.longitudinal`.
``bias_step``
    from ``t`` on, ``step`` is added to a sensor line (``line``, one of
    :data:`unicycle_plant.sensors.LINES`: a gyro bias step on ``roll_rate``, ``pitch_rate``,
    ``yaw_rate``, a vertical-gyro offset on ``roll``/``pitch``, a tachometer offset), ahead
    of the anti-aliasing filter like the yaw-gyro bias.
``stuck_sensor``
    the sampled value of ``line`` holds the value of its last sample before ``t``, for
    ``duration`` [s] (default: to the end of the run).
``torque_loss``
    the motor ``motor`` (``pitch`` or ``yaw``) delivers only ``1 - fraction`` of its torque
    for ``duration`` [s] (default: to the end of the run): a failing amplifier or winding;
    the saturation flag still refers to the command.

Initial roll/pitch offsets are the scenario's ``initial.roll``/``initial.pitch``
(``plant.initial_roll``/``initial_pitch``), not events.

Timing: pushes and torque loss are evaluated per integration sub-step (a push's load is
constant over a sub-step, weighted by the fraction of the sub-step it covers, so its
impulse is exact and its start and end are resolved to the 2.5 ms default sub-step);
bias steps apply from the sub-step in which they start, stuck sensors at the sample
instants.

Example (YAML flow style as in a scenario)::

    disturbances:
      - {t: 8.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.2}
      - {t: 15.0, kind: bias_step, line: yaw_rate, step: 0.01}
      - {t: 20.0, kind: stuck_sensor, line: roll_rate, duration: 0.5}
      - {t: 25.0, kind: torque_loss, motor: yaw, fraction: 0.3, duration: 5.0}
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from unicycle_model.lateral import lateral_coefficients
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.params import RobotParams
from unicycle_model.paramset import ParameterError

from .sensors import LINES
from .surfaces import parse_yaml_list

__all__ = ['KINDS', 'Push', 'BiasStep', 'StuckSensor', 'TorqueLoss', 'Event',
           'parse_disturbances', 'DisturbanceSchedule', 'GeneralizedLoads',
           'DEFAULT_PUSH_HEIGHT']

#: Event kinds.
KINDS = ('push', 'bias_step', 'stuck_sensor', 'torque_loss')
#: Height of a push force when the event gives none [m]: the nominal centre of mass (ch 5).
DEFAULT_PUSH_HEIGHT = 0.9
#: Largest push torque [N*m] / force [N] / duration [s] accepted (catches unit slips).
MAX_PUSH_TORQUE = 1000.0
MAX_PUSH_FORCE = 2000.0
MAX_PUSH_DURATION = 10.0
MAX_TIME = 24 * 3600.0
MOTORS = ('pitch', 'yaw')


@dataclass(frozen=True)
class Push:
    """External load on the frame over ``[t, t + duration)`` (see the module docstring)."""

    t: float
    duration: float
    roll_torque: float = 0.0
    pitch_torque: float = 0.0
    yaw_torque: float = 0.0
    lateral_force: float = 0.0
    longitudinal_force: float = 0.0
    height: float = DEFAULT_PUSH_HEIGHT

    @property
    def end(self) -> float:
        return self.t + self.duration


@dataclass(frozen=True)
class BiasStep:
    """From ``t`` [s] on, ``step`` [line unit] is added to sensor line ``line``."""

    t: float
    line: str
    step: float


@dataclass(frozen=True)
class StuckSensor:
    """Sensor ``line`` holds its last value over ``[t, t + duration)`` [s]."""

    t: float
    line: str
    duration: float = math.inf

    @property
    def end(self) -> float:
        return self.t + self.duration


@dataclass(frozen=True)
class TorqueLoss:
    """Motor ``motor`` delivers ``1 - fraction`` of its torque over ``[t, t + duration)``."""

    t: float
    motor: str
    fraction: float
    duration: float = math.inf

    @property
    def end(self) -> float:
        return self.t + self.duration


Event = Push | BiasStep | StuckSensor | TorqueLoss

_KEYS = {
    'push': ('t', 'kind', 'duration', 'roll_torque', 'pitch_torque', 'yaw_torque',
             'lateral_force', 'longitudinal_force', 'height', 'label'),
    'bias_step': ('t', 'kind', 'line', 'step', 'label'),
    'stuck_sensor': ('t', 'kind', 'line', 'duration', 'label'),
    'torque_loss': ('t', 'kind', 'motor', 'fraction', 'duration', 'label'),
}
_REQUIRED = {'push': ('t', 'kind', 'duration'), 'bias_step': ('t', 'kind', 'line', 'step'),
             'stuck_sensor': ('t', 'kind', 'line'),
             'torque_loss': ('t', 'kind', 'motor', 'fraction')}
_LINE_STEP_MAX = 1.0   # [rad/s | rad] largest bias step


def _num(item: dict, key: str, where: str, low: float, high: float, *,
         low_open: bool = False, unit: str = '') -> float:
    value = item[key]
    name = f'{where}.{key}'
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{name} = {value!r}: expected a number in '
                             f'{"(" if low_open else "["}{low!r}, {high!r}] {unit}'.rstrip())
    value = float(value)
    if not math.isfinite(value) or value > high or value < low or (low_open and value == low):
        raise ParameterError(f'{name} = {value!r} is out of range '
                             f'{"(" if low_open else "["}{low!r}, {high!r}] {unit}'.rstrip())
    return value


def _choice(item: dict, key: str, where: str, choices: Sequence[str]) -> str:
    value = item[key]
    if not isinstance(value, str) or value not in choices:
        raise ParameterError(f'{where}.{key} = {value!r} is not allowed; expected one of '
                             f'{", ".join(choices)}')
    return value


def parse_disturbances(text: Any, name: str = 'plant.disturbances') -> tuple[Event, ...]:
    """Validate an event list (YAML string or list of mappings).

    :raises ParameterError: naming the entry, the field, the value and the allowed range.
    """
    out: list[Event] = []
    for i, item in enumerate(parse_yaml_list(text, name)):
        where = f'{name}[{i}]'
        if not isinstance(item, dict):
            raise ParameterError(f'{where} = {item!r}: expected a mapping with t and kind')
        if 'kind' not in item:
            raise ParameterError(f'{where}.kind: missing key (one of {", ".join(KINDS)})')
        kind = _choice(item, 'kind', where, KINDS)
        unknown = [k for k in item if k not in _KEYS[kind]]
        if unknown:
            raise ParameterError(f'{where}.{unknown[0]}: unknown key for kind {kind}; '
                                 f'allowed: {", ".join(_KEYS[kind])}')
        for key in _REQUIRED[kind]:
            if key not in item:
                raise ParameterError(f'{where}.{key}: missing key (kind {kind})')
        if 'label' in item and not isinstance(item['label'], str):
            raise ParameterError(f'{where}.label = {item["label"]!r}: expected a string')
        t = _num(item, 't', where, 0.0, MAX_TIME, unit='s')
        if kind == 'push':
            loads = {}
            for key, limit, unit in (('roll_torque', MAX_PUSH_TORQUE, 'N*m'),
                                     ('pitch_torque', MAX_PUSH_TORQUE, 'N*m'),
                                     ('yaw_torque', MAX_PUSH_TORQUE, 'N*m'),
                                     ('lateral_force', MAX_PUSH_FORCE, 'N'),
                                     ('longitudinal_force', MAX_PUSH_FORCE, 'N')):
                if key in item:
                    loads[key] = _num(item, key, where, -limit, limit, unit=unit)
            if not any(loads.values()):
                raise ParameterError(f'{where}: a push needs a non-zero roll_torque, '
                                     'pitch_torque, yaw_torque, lateral_force or '
                                     'longitudinal_force')
            if 'height' in item:
                if not (loads.get('lateral_force') or loads.get('longitudinal_force')):
                    raise ParameterError(f'{where}.height: only meaningful with a force')
                loads['height'] = _num(item, 'height', where, 0.0, 2.0, low_open=True,
                                       unit='m')
            out.append(Push(t, _num(item, 'duration', where, 0.0, MAX_PUSH_DURATION,
                                    low_open=True, unit='s'), **loads))
        elif kind == 'bias_step':
            out.append(BiasStep(t, _choice(item, 'line', where, LINES),
                                _num(item, 'step', where, -_LINE_STEP_MAX, _LINE_STEP_MAX,
                                     unit='rad/s or rad')))
        elif kind == 'stuck_sensor':
            duration = (_num(item, 'duration', where, 0.0, MAX_TIME, low_open=True, unit='s')
                        if 'duration' in item else math.inf)
            out.append(StuckSensor(t, _choice(item, 'line', where, LINES), duration))
        else:
            duration = (_num(item, 'duration', where, 0.0, MAX_TIME, low_open=True, unit='s')
                        if 'duration' in item else math.inf)
            out.append(TorqueLoss(t, _choice(item, 'motor', where, MOTORS),
                                  _num(item, 'fraction', where, 0.0, 1.0), duration))
    return tuple(out)


class GeneralizedLoads:
    """External loads as velocity increments of the rigid body (pushes, rolling resistance).

    The rigid-body interface (:mod:`unicycle_plant.dynamics`) has no external-load input
    other than the yaw-axis friction torques, so roll and longitudinal loads are applied as
    generalized impulses ``Q*h`` at each sub-step start: ``delta qdot = M^-1 Q h`` with the
    upright mass matrices of the linear model -- roll: ``m11`` (eq 4.85, roll inertia about
    the contact, decoupled from yaw in the mass matrix); longitudinal: ``M`` of
    :mod:`unicycle_model.longitudinal` for ``q = [alpha, theta]``.  For the linear plant
    this is exact up to the O(h) splitting of a load that is constant over the sub-step;
    for a nonlinear plant it is the small-angle approximation of the same impulse (a
    dynamics-side external-load input would make it exact: patch request in the report).
    Yaw loads go through the tire channel instead (exact, see
    :meth:`unicycle_plant.friction.YawAxisFriction.select`).

    :param robot: physical parameters.
    """

    __slots__ = ('inv_m11', 'minv', 'radius')

    def __init__(self, robot: RobotParams) -> None:
        self.inv_m11 = 1.0 / lateral_coefficients(robot).m11
        minv = np.linalg.inv(longitudinal_model(robot).mass)
        self.minv = tuple(float(v) for v in minv.ravel())   # (a_aa, a_at, a_ta, a_tt)
        self.radius = robot.wheel.radius

    def increments(self, roll_torque: float, pitch_torque: float, q_alpha: float,
                   h: float) -> tuple[float, float, float]:
        """``(delta roll rate, delta wheel speed, delta pitch rate)`` of a load over ``h``.

        :param roll_torque: about +x on the frame [N*m].
        :param pitch_torque: generalized force on theta [N*m] (a torque on the frame about
            +y, plus ``F z`` of a longitudinal force).
        :param q_alpha: generalized force on the wheel angle alpha [N*m].
        :param h: duration [s].
        """
        aa, at, ta, tt = self.minv
        return (roll_torque * self.inv_m11 * h, (aa * q_alpha + at * pitch_torque) * h,
                (ta * q_alpha + tt * pitch_torque) * h)


class DisturbanceSchedule:
    """The events of a run, queried by the plant at sub-steps and sample instants.

    :param events: validated events (:func:`parse_disturbances`).
    :param wheel_radius: r_w [m] (longitudinal force -> Q_alpha).
    """

    def __init__(self, events: Sequence[Event], wheel_radius: float) -> None:
        self.events = tuple(events)
        self.pushes = tuple(e for e in self.events if isinstance(e, Push))
        self.bias_steps = tuple(sorted((e for e in self.events if isinstance(e, BiasStep)),
                                       key=lambda e: e.t))
        self.stuck = tuple(e for e in self.events if isinstance(e, StuckSensor))
        self.losses = tuple(e for e in self.events if isinstance(e, TorqueLoss))
        self.radius = wheel_radius
        self.push_end = max((p.end for p in self.pushes), default=-math.inf)

    def __bool__(self) -> bool:
        return bool(self.events)

    def loads(self, t: float, h: float) -> tuple[float, float, float, float]:
        """Mean loads of the pushes over the sub-step ``[t, t + h)`` [s]:
        ``(roll_torque, pitch generalized force, Q_alpha, yaw_torque)`` [N*m].

        Each push counts with the fraction of the sub-step it overlaps, so the impulse a
        push delivers is exactly its load times its duration, whatever the alignment of
        its start and end with the sub-step grid.
        """
        roll = pitch = q_alpha = yaw = 0.0
        end = t + h
        for p in self.pushes:
            overlap = min(end, p.end) - max(t, p.t)
            if overlap > 0.0:
                w = overlap / h
                roll += w * (p.roll_torque - p.height * p.lateral_force)
                pitch += w * (p.pitch_torque + p.height * p.longitudinal_force)
                q_alpha += w * self.radius * p.longitudinal_force
                yaw += w * p.yaw_torque
        return roll, pitch, q_alpha, yaw

    def sensor_offsets(self, t: float) -> tuple[float, ...]:
        """Sum of the bias steps started by ``t`` [s], per line of :data:`LINES`."""
        out = [0.0] * len(LINES)
        for e in self.bias_steps:
            if e.t <= t:
                out[LINES.index(e.line)] += e.step
        return tuple(out)

    def stuck_lines(self, t: float) -> tuple[bool, ...]:
        """Per line: held at its previous sample at ``t`` [s]."""
        out = [False] * len(LINES)
        for e in self.stuck:
            if e.t <= t < e.end:
                out[LINES.index(e.line)] = True
        return tuple(out)

    def torque_gains(self, t: float) -> tuple[float, float]:
        """``(pitch motor, yaw motor)`` fraction of the torque delivered at ``t`` [s]."""
        gains = {'pitch': 1.0, 'yaw': 1.0}
        for e in self.losses:
            if e.t <= t < e.end:
                gains[e.motor] *= 1.0 - e.fraction
        return gains['pitch'], gains['yaw']
