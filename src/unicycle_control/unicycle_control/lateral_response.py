"""The lateral controller core against the linear lateral model: step responses.

:func:`heading_step_response` drives a :class:`~unicycle_control.lateral.LateralController`
(its ``step()``, as the node runs it, at the robot's 18.2 Hz) against the ZOH
discretization of eq 4.85's lateral model (states roll rate, roll, yaw rate, and the
heading as the integral of the yaw rate: the first four states of
:func:`~unicycle_control.lateral_design.lateral_discrete_model`) at a fixed wheel
speed -- the chapter-2 heading step of the tests and the results page.  Pure numerics, no
ROS.
"""

from __future__ import annotations

import numpy as np

from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint

from .lateral import LateralController
from .lateral_design import lateral_discrete_model

__all__ = ['heading_step_response']


def heading_step_response(robot: RobotParams, ctrl: LateralController, omega: float,
                          ref: float, seconds: float = 15.0) -> np.ndarray:
    """The response to a heading setpoint ``ref`` [rad] from rest at wheel speed ``omega``
    [rad/s], for ``seconds`` [s].

    :returns: one row per sample (after each step): heading [rad], roll [rad], yaw-motor
        command [N*m, motor shaft]; the controller is reset first.
    """
    ad5, bd5 = lateral_discrete_model(robot, omega)     # the heading states, not iota
    ad, bd = ad5[:4, :4], bd5[:4]
    ctrl.reset()
    x = np.zeros(4)
    n = int(round(seconds / robot.sample_period_s))
    out = np.empty((n, 3))
    for k in range(n):
        m = Measurement(roll_rate=x[0], pitch_rate=0.0, yaw_rate=x[2], roll=x[1], pitch=0.0,
                        wheel_speed=omega, turntable_speed=0.0)
        u = ctrl.step(m, Setpoint(wheel_speed=omega, heading=ref))
        x = ad @ x + bd[:, 0] * u
        out[k] = (x[3], x[1], u)
    return out
