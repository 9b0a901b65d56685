"""What a live setpoint source asks for, and the conversions from the standard inputs.

An :class:`OperatorCommand` is one source's demand at one instant: a wheel speed [rad/s]
and either an absolute heading [rad] or a heading rate [rad/s] (integrated by the
commander into the heading setpoint).  Converters from ``geometry_msgs/Twist`` (``cmd_vel``,
e.g. ``teleop_twist_keyboard`` or a nav stack) and ``unicycle_msgs/Setpoint``
(``setpoint_in``) take plain floats, so this module has no ROS dependency; every
converter refuses non-finite input with a reason instead of passing it on.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = ['OperatorCommand', 'Refusal', 'twist_command', 'setpoint_command']


@dataclass(frozen=True, slots=True)
class OperatorCommand:
    """One live source's demand.

    :param wheel_speed: wheel speed demanded [rad/s] (before limits and slew limits).
    :param heading: absolute heading demanded [rad], CCW positive; ``None``: use
        ``heading_rate``.
    :param heading_rate: heading rate demanded [rad/s], CCW positive (when ``heading`` is
        ``None``).
    """

    wheel_speed: float
    heading: float | None = None
    heading_rate: float = 0.0


@dataclass(frozen=True, slots=True)
class Refusal:
    """An input that was not passed on, and why (for the log, diagnostics and counters)."""

    reason: str


def _finite(**values: float) -> str:
    bad = [f'{k}={v!r}' for k, v in values.items() if not math.isfinite(v)]
    return ', '.join(bad)


def twist_command(linear_x: float, angular_z: float,
                  wheel_radius: float) -> OperatorCommand | Refusal:
    """``cmd_vel`` (REP 103 base frame) as a demand: Omega = v_x / r_w, heading rate = w_z.

    The other Twist fields have no meaning for a unicycle and are ignored.

    :param linear_x: forward speed [m/s].
    :param angular_z: yaw rate [rad/s], CCW positive.
    :param wheel_radius: r_w [m] (``robot.wheel.radius``).
    """
    bad = _finite(linear_x=linear_x, angular_z=angular_z)
    if bad:
        return Refusal(f'cmd_vel refused: non-finite {bad}')
    return OperatorCommand(wheel_speed=linear_x / wheel_radius, heading_rate=angular_z)


def setpoint_command(wheel_speed: float, heading: float,
                     heading_limit: float = math.inf) -> OperatorCommand | Refusal:
    """``setpoint_in`` (absolute setpoints for programs) as a demand.

    :param wheel_speed: wheel speed [rad/s].
    :param heading: heading [rad], CCW positive; refused beyond ``heading_limit`` (a 1e6
        rad heading is a typo, not a command to spin 159 155 turns).
    :param heading_limit: largest accepted |heading| [rad] (``teleop.shaping.heading_limit``).
    """
    bad = _finite(wheel_speed=wheel_speed, heading=heading)
    if bad:
        return Refusal(f'setpoint_in refused: non-finite {bad}')
    if abs(heading) > heading_limit:
        return Refusal(f'setpoint_in refused: heading = {heading:g} rad outside '
                       f'[{-heading_limit:g}, {heading_limit:g}] rad '
                       f'(teleop.shaping.heading_limit)')
    return OperatorCommand(wheel_speed=wheel_speed, heading=heading)
