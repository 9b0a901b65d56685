"""Scripted disturbances and faults as the plant simulates them.

The events (:class:`unicycle_model.environment.Push`, ``BiasStep``, ``StuckSensor``,
``TorqueLoss``) and their validation are :mod:`unicycle_model.environment`.  Here:
:class:`DisturbanceSchedule` answers the plant's queries at sub-steps and sample instants,
:class:`GeneralizedLoads` turns loads into velocity increments of the rigid body.

Timing: pushes and torque loss are evaluated per integration sub-step (a push's load is
constant over a sub-step, weighted by the fraction of the sub-step it covers, so its
impulse is exact and its start and end are resolved to the 2.5 ms default sub-step);
bias steps apply from the sub-step in which they start, stuck sensors at the sample
instants.  A lateral force ``F`` at height ``z`` is the roll torque ``-z F`` about the
contact point; a longitudinal force ``F`` is ``Q_alpha = F r_w``, ``Q_theta = F z``
(:mod:`unicycle_model.longitudinal`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from unicycle_model.environment import LINES, BiasStep, Event, Push, StuckSensor, TorqueLoss
from unicycle_model.lateral import lateral_coefficients
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.params import RobotParams

__all__ = ['DisturbanceSchedule', 'GeneralizedLoads']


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

    :param events: validated events (:func:`unicycle_model.environment.parse_disturbances`).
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
