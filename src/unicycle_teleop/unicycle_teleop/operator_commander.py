"""The commander's core: live sources over the scenario timeline, shaped, with a failsafe.

Every sample the :class:`OperatorCommander` picks the setpoint source
(:class:`~unicycle_teleop.source_mux.SourceMux`: the live source of highest priority,
else the scenario timeline), and passes every live demand through the
:class:`SetpointShaper`:

* the wheel speed is clamped to the setpoint limits (0.5-5.7 rad/s, ch 5) and slew
  limited relative to itself, ``-down <= Omegadot/Omega <= up`` (the form of chapter 4's
  bound on the scheduling rate, eq 4.116-4.120), i.e. per sample of length T
  ``Omega e^(-down T) <= Omega' <= Omega e^(up T)``;
* the heading changes by at most ``heading_rate_limit * T`` per sample and stays within
  ``+-heading_limit``; a heading-rate demand is integrated from the present setpoint.

**Failsafe.** The robot cannot stop (roll is uncontrollable at zero wheel speed, ch 2).
When the live source is lost (timed out, or its dead-man released) and no other live
source is there, the heading setpoint is held and the wheel speed ramps, at the slew
limits, to ``failsafe.cruise_speed``; it stays so until a live source is back (or, with
``failsafe.resume_timeline``, the timeline takes over, reached at the slew limits).

The scenario timeline itself passes unshaped: it is the scripted experiment (the chapter 4
speed-change figures exceed the bound on purpose).  No ROS dependency; times in seconds.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint

from .operator_command import OperatorCommand
from .source_mux import SourceMux, SourceSpec
from .teleop_params import ShapingParams, TeleopParams

__all__ = ['SetpointShaper', 'OperatorCommander', 'CommanderStatus', 'MODES', 'TIMELINE']

#: ``mode`` of :class:`CommanderStatus`.
MODES = ('timeline', 'live', 'failsafe')
#: Source name of the scenario timeline (lowest priority, never stale).
TIMELINE = 'timeline'


class SetpointShaper:
    """Limits and slew limits of live commands.

    :param shaping: ``teleop.shaping.*``.
    :param limits: the accepted wheel-speed range (``setpoint_limits.*``).
    """

    def __init__(self, shaping: ShapingParams, limits: SetpointLimits) -> None:
        self.shaping = shaping
        self.limits = limits

    def shape(self, current: Setpoint, wheel_speed: float, heading: float,
              dt: float) -> Setpoint:
        """The next setpoint toward a demand.

        :param current: the setpoint now (the slew limits start here).
        :param wheel_speed: demanded wheel speed [rad/s] (clamped to the limits first).
        :param heading: demanded heading [rad].
        :param dt: time to the next setpoint [s], > 0.
        """
        s, lim = self.shaping, self.limits
        target = min(lim.max_wheel_speed, max(lim.min_wheel_speed, wheel_speed))
        base = max(current.wheel_speed, lim.min_wheel_speed)
        lo = base * math.exp(-s.speed_rate_down * dt)
        hi = base * math.exp(s.speed_rate_up * dt)
        speed = min(hi, max(lo, target))
        step = s.heading_rate_limit * dt
        psi = current.heading + min(step, max(-step, heading - current.heading))
        psi = min(s.heading_limit, max(-s.heading_limit, psi))
        return Setpoint(speed, psi)


@dataclass(frozen=True, slots=True)
class CommanderStatus:
    """One sample of the commander.

    :param setpoint: the setpoint to publish.
    :param mode: ``'timeline'``, ``'live'`` or ``'failsafe'``.
    :param source: the source in charge (a live source's name, ``'timeline'``, or the lost
        source while in failsafe).
    :param event: what changed at this sample (``''`` when nothing did), for the log and
        ``/diagnostics``.
    """

    setpoint: Setpoint
    mode: str
    source: str
    event: str


class OperatorCommander:
    """Live sources (joy, cmd_vel, setpoint_in) over the timeline, shaped, with failsafe.

    :param params: ``teleop.*``.
    :param limits: ``setpoint_limits.*``.
    :param initial: the setpoint before the first sample (the scenario's initial one).
    """

    def __init__(self, params: TeleopParams, limits: SetpointLimits, initial: Setpoint) -> None:
        self.params = params
        src = params.sources
        self.mux = SourceMux([SourceSpec('joy', src.joy_priority, src.joy_timeout),
                              SourceSpec('cmd_vel', src.cmd_vel_priority, src.cmd_vel_timeout),
                              SourceSpec('setpoint_in', src.setpoint_in_priority,
                                         src.setpoint_in_timeout)])
        self.shaper = SetpointShaper(params.shaping, limits)
        self._sp = initial
        self._mode = 'timeline'
        self._source = TIMELINE
        self._catching_up = False
        #: refused inputs per source (counted, never passed on)
        self.refused: Counter[str] = Counter()

    @property
    def setpoint(self) -> Setpoint:
        """The last setpoint given."""
        return self._sp

    def offer(self, source: str, t: float, command: OperatorCommand) -> None:
        """A valid demand from a live source at time ``t`` [s]."""
        self.mux.offer(source, t, command)

    def withdraw(self, source: str, reason: str) -> None:
        """A live source stops now (dead-man released)."""
        self.mux.withdraw(source, reason)

    def refuse(self, source: str) -> None:
        """Count a refused input of ``source`` (the previous valid demand stays)."""
        self.refused[source] += 1

    def step(self, t: float, dt: float, timeline: Setpoint) -> CommanderStatus:
        """The setpoint for time ``t`` [s].

        :param t: time of this sample [s] (the clock of :meth:`offer`).
        :param dt: sample period [s], > 0.
        :param timeline: the scenario timeline's setpoint at ``t``.
        """
        event = ''
        active = self.mux.active(t)
        if active is not None:
            name, cmd = active
            if self._mode != 'live' or self._source != name:
                event = f'{name} in charge'
            self._mode, self._source = 'live', name
            heading = cmd.heading if cmd.heading is not None \
                else self._sp.heading + cmd.heading_rate * dt
            self._sp = self.shaper.shape(self._sp, cmd.wheel_speed, heading, dt)
        elif self._mode != 'timeline' and not self.params.failsafe.resume_timeline:
            if self._mode == 'live':
                lost = self.mux.why_not_live(self._source, t)
                why = lost.reason if lost is not None else 'lost'
                event = (f'failsafe: {self._source} {why}; holding heading '
                         f'{self._sp.heading:.4g} rad, wheel speed to '
                         f'{self.params.failsafe.cruise_speed:g} rad/s')
                self._mode = 'failsafe'
            self._sp = self.shaper.shape(self._sp, self.params.failsafe.cruise_speed,
                                         self._sp.heading, dt)
        else:
            if self._mode != 'timeline':
                lost = self.mux.why_not_live(self._source, t)
                event = (f'{self._source} {lost.reason if lost else "lost"}; back to the '
                         f'scenario timeline')
                self._catching_up = True
                self._mode, self._source = 'timeline', TIMELINE
            if self._catching_up:
                sp = self.shaper.shape(self._sp, timeline.wheel_speed, timeline.heading, dt)
                # reached: the timeline as the limits let it be (one outside them, e.g.
                # 0 rad/s, is clamped by the controllers as by the shaper)
                lim = self.shaper.limits
                target = min(lim.max_wheel_speed, max(lim.min_wheel_speed, timeline.wheel_speed))
                self._catching_up = (abs(sp.wheel_speed - target) > 1e-9
                                     or abs(sp.heading - timeline.heading) > 1e-9)
                self._sp = sp if self._catching_up else timeline
            else:
                self._sp = timeline
        return CommanderStatus(self._sp, self._mode, self._source, event)
