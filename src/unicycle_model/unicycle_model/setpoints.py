"""Setpoint validation: what the controllers accept from the commander.

A non-finite setpoint is refused (the last valid one is kept); a wheel speed outside the
accepted range is clamped into it.  The range is ``|Omega| <= 5.7 rad/s`` both ways (the
wheel-speed A/D limit, ch 5; the lateral model is mirrored by reversing the wheel,
:mod:`unicycle_control.lateral`).  It includes zero, where roll is uncontrollable (eq
4.88): the lateral loop recovers roll only for ``|Omega| >= lateral.schedule_min_speed``
(ch 5: stable from 0.5 rad/s), so a setpoint through zero must pass quickly
(:mod:`unicycle_control.periodic_stability`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .paramset import ParameterError, ParamSet, param
from .signals import Setpoint

__all__ = ['SetpointLimits', 'validate_setpoint']


@dataclass(frozen=True)
class SetpointLimits(ParamSet):
    """Accepted setpoint range (parameters ``setpoint_limits.*``)."""

    min_wheel_speed: float = param('rad/s', -20.0, 20.0,
                                   doc='lowest accepted wheel speed setpoint (negative: backward)',
                                   source='-5.7 rad/s, wheel-speed A/D saturation backward (ch 5)')
    max_wheel_speed: float = param('rad/s', -20.0, 20.0,
                                   doc='highest accepted wheel speed setpoint',
                                   source='5.7 rad/s, wheel-speed A/D saturation (ch 5)')

    def validate(self) -> None:
        """The range must not be empty."""
        if self.min_wheel_speed > self.max_wheel_speed:
            raise ParameterError(f'min_wheel_speed = {self.min_wheel_speed} exceeds '
                                 f'max_wheel_speed = {self.max_wheel_speed}')

    @property
    def rest_wheel_speed(self) -> float:
        """The accepted wheel speed nearest zero [rad/s]: the setpoint before any valid one."""
        return min(self.max_wheel_speed, max(self.min_wheel_speed, 0.0))


def validate_setpoint(sp: Setpoint, limits: SetpointLimits,
                      last_valid: Setpoint) -> tuple[Setpoint, str | None]:
    """The setpoint to use and, when the input was refused or clamped, the reason.

    :param sp: setpoint as received.
    :param limits: accepted range.
    :param last_valid: setpoint to keep when ``sp`` is refused.
    :returns: ``(setpoint, None)`` when accepted unchanged, else ``(setpoint, reason)``.
    """
    if not (math.isfinite(sp.wheel_speed) and math.isfinite(sp.heading)):
        return last_valid, (f'setpoint refused: non-finite value (wheel_speed={sp.wheel_speed!r}, '
                            f'heading={sp.heading!r}); keeping wheel_speed='
                            f'{last_valid.wheel_speed:g} rad/s, heading={last_valid.heading:g} rad')
    lo, hi = limits.min_wheel_speed, limits.max_wheel_speed
    if sp.wheel_speed < lo or sp.wheel_speed > hi:
        clamped = min(hi, max(lo, sp.wheel_speed))
        return Setpoint(clamped, sp.heading), (
            f'setpoint wheel_speed = {sp.wheel_speed:g} rad/s outside [{lo:g}, {hi:g}] rad/s; '
            f'clamped to {clamped:g}')
    return sp, None
