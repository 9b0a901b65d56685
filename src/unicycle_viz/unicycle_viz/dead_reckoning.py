"""Dead reckoning from the robot's own sensors: where the robot believes it is.

Inputs are the sensor model's outputs only (:class:`unicycle_model.signals.Measurement`:
what ``imu`` and ``joint_states`` carry), never the truth:

* heading: the yaw-rate gyro integrated by the lateral controller's own estimator
  (:class:`unicycle_model.heading.HeadingEstimator`, trapezoidal rule), so it drifts with
  the gyro bias exactly as the controller's heading does;
* speed over the floor: the contact point moves with ``v = r_w (thetadot + Omega)`` along
  the heading (rolling without slip, :mod:`unicycle_model.threebody_derive`), Omega the
  wheel tachometer (relative to the frame) and thetadot the pitch-rate gyro;
* position: ``x += T/2 (v_{k-1} cos psi_{k-1} + v_k cos psi_k)``, likewise y -- the same
  trapezoidal rule as the heading.

The robot starts where it was placed: at the floor's origin (the plant's start, x = y =
0), with the scenario's initial heading.  No ROS import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.heading import HeadingEstimator
from unicycle_model.signals import Measurement

__all__ = ['OdometryPose', 'DeadReckoning']


@dataclass(frozen=True)
class OdometryPose:
    """The believed pose and motion at one sample.

    :param x: [m, odom x]
    :param y: [m, odom y]
    :param heading: [rad, CCW, not wrapped]
    :param speed: contact-point speed along the heading [m/s]
    :param yaw_rate: the measured yaw rate [rad/s]
    """

    x: float
    y: float
    heading: float
    speed: float
    yaw_rate: float


class DeadReckoning:
    """Integrates the measured wheel speed, pitch rate and yaw rate.

    :param period: sample period T [s]
    :param wheel_radius: rolling radius r_w [m]
    :param heading: initial heading [rad]
    :raises ValueError: for a non-positive period or radius, a non-finite heading
    """

    def __init__(self, period: float, wheel_radius: float, heading: float = 0.0) -> None:
        if not (math.isfinite(wheel_radius) and wheel_radius > 0.0):
            raise ValueError(f'wheel_radius = {wheel_radius!r} must be a positive finite '
                             'number [m]')
        self._half_period = 0.5 * period
        self._radius = wheel_radius
        self._heading = HeadingEstimator(period, heading)
        self._x = 0.0
        self._y = 0.0
        self._last: tuple[float, float, float] | None = None    # (v cos psi, v sin psi, v)

    def update(self, m: Measurement) -> OdometryPose:
        """Integrate one sample; the pose after it.  A sample with a non-finite wheel speed
        or pitch rate holds the position (integration restarts at the next good one)."""
        heading = self._heading.update(m.yaw_rate)
        speed = self._radius * (m.pitch_rate + m.wheel_speed)
        if not math.isfinite(speed):
            self._last = None
            return OdometryPose(self._x, self._y, heading, 0.0, m.yaw_rate)
        vx, vy = speed * math.cos(heading), speed * math.sin(heading)
        if self._last is not None:
            self._x += self._half_period * (self._last[0] + vx)
            self._y += self._half_period * (self._last[1] + vy)
        self._last = (vx, vy, speed)
        return OdometryPose(self._x, self._y, heading, speed, m.yaw_rate)
