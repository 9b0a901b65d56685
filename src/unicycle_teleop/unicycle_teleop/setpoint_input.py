"""Setpoint sources of the commander, and the shaping every live setpoint passes (pure).

Sources, highest priority first (:data:`SOURCES`; issue 10's ``joy`` and ``cmd_vel``
slot in above ``scenario`` with their own timeouts):

* ``setpoint_in`` -- absolute setpoints from programs or ``ros2 topic pub``; once one was
  accepted it holds until the next (no timeout);
* ``scenario`` -- the scenario's timeline (the lowest priority, always there).

A live setpoint is checked before it is used (refused ones are counted, the reason kept,
the previous one held):

* finite wheel speed and heading;
* wheel speed within ``setpoint_limits`` (clamped, as the controllers do);
* |heading| <= ``max_abs_heading`` [rad] (refused beyond: a 1e6 rad heading is a typo,
  not a command to spin 159 155 turns);
* the wheel speed follows a changed live setpoint at most ``max_speed_rate_ratio``·Ω
  [rad/s per s] (a slew limit relative to the speed: eq 4.120 bounds Ω̇/Ω within
  [-5.67, 3.85] 1/s for the feedback-LTI'd law without its Ω̇ term -- the circle
  criterion, our ``design`` command -- and the smaller magnitude, 3.85 1/s, is used both
  ways).  The scenario timeline is passed on unshaped: scripted experiments reproduce
  the thesis's steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.paramset import ParamSet, param
from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint

__all__ = ['SOURCES', 'SetpointInputParams', 'SetpointInput']

#: setpoint sources, highest priority first
SOURCES = ('setpoint_in', 'scenario')


@dataclass(frozen=True)
class SetpointInputParams(ParamSet):
    """Shaping of live setpoints (``commander.*``)."""

    max_abs_heading: float = param('rad', 0.0, 1e3, doc='largest |heading| a live setpoint may '
                                   'ask for (refused beyond)',
                                   source='design choice: one turn either way (2 pi)',
                                   default=2 * math.pi)
    max_speed_rate_ratio: float = param('1/s', 0.0, 100.0,
                                        doc='slew limit of the wheel speed of live setpoints: '
                                            '|dOmega/dt| <= ratio * Omega',
                                        source='eq 4.120: Omegadot/Omega in [-5.67, 3.85] 1/s',
                                        default=3.85)


class SetpointInput:
    """The commander's choice among its sources, and the shaping of live setpoints.

    :param params: shaping parameters
    :param limits: the controllers' wheel-speed range
    :param period_s: step period [s]
    """

    def __init__(self, params: SetpointInputParams, limits: SetpointLimits,
                 period_s: float) -> None:
        self.params = params
        self.limits = limits
        self.period_s = period_s
        self.live: Setpoint | None = None     # the newest accepted live setpoint (target)
        self.output: Setpoint | None = None   # the last setpoint given out
        self.source = 'scenario'
        self.refused = 0
        self.last_problem = ''

    def offer(self, sp: Setpoint) -> str | None:
        """A ``setpoint_in`` message: accept it as the live target, or return why not."""
        problem = self._check(sp)
        if problem is not None:
            self.refused += 1
            self.last_problem = problem
            return problem
        lo, hi = self.limits.min_wheel_speed, self.limits.max_wheel_speed
        self.live = Setpoint(min(hi, max(lo, sp.wheel_speed)), sp.heading)
        return None

    def _check(self, sp: Setpoint) -> str | None:
        if not (math.isfinite(sp.wheel_speed) and math.isfinite(sp.heading)):
            return (f'setpoint_in refused: non-finite value (wheel_speed={sp.wheel_speed!r}, '
                    f'heading={sp.heading!r})')
        if abs(sp.heading) > self.params.max_abs_heading:
            return (f'setpoint_in refused: heading = {sp.heading:g} rad outside '
                    f'[-{self.params.max_abs_heading:g}, {self.params.max_abs_heading:g}] rad '
                    '(commander.max_abs_heading)')
        return None

    def step(self, scenario: Setpoint) -> Setpoint:
        """The setpoint of the next step, given the scenario's for that step."""
        if self.live is None:
            self.source = 'scenario'
            self.output = scenario
            return scenario
        self.source = 'setpoint_in'
        last = self.output or self.live
        target = self.live.wheel_speed
        room = self.params.max_speed_rate_ratio * max(last.wheel_speed,
                                                     self.limits.min_wheel_speed) * self.period_s
        speed = min(target, last.wheel_speed + room) if target > last.wheel_speed \
            else max(target, last.wheel_speed - room)
        self.output = Setpoint(speed, self.live.heading)
        return self.output
