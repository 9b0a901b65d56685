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

**Hold here.**  A hold request (the Joy hold button, a ``setpoint_in`` with ``hold``
set, or ``teleop.station_keeping.hold_at_start``) makes the commander keep station at the
robot's own estimated position (dead reckoning of the sensors it is given with
:meth:`OperatorCommander.observe`): the figure-eight of
:mod:`unicycle_teleop.station_keeping`, entered at the present setpoint and passed through
the shaper, so neither entry nor exit moves the setpoint by more than the slew limits.
The hold is latched: it ends when the source that asked for it lets go (the hold button
again, a ``setpoint_in`` without ``hold``), or when a live source of higher priority is
in charge; the commander then continues, shaped, from the present setpoint.

The scenario timeline itself passes unshaped: it is the scripted experiment (the chapter 4
speed-change figures exceed the bound on purpose).  No ROS dependency; times in seconds.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass

from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Measurement, Setpoint
from unicycle_viz.dead_reckoning import DeadReckoning, OdometryPose

from .operator_command import OperatorCommand
from .source_mux import SourceMux, SourceSpec
from .station_keeping import StationKeeper, design_figure_eight
from .teleop_params import ShapingParams, TeleopParams

__all__ = ['SetpointShaper', 'OperatorCommander', 'CommanderStatus', 'MODES', 'TIMELINE']

#: ``mode`` of :class:`CommanderStatus`.
MODES = ('timeline', 'live', 'failsafe', 'hold')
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

    @staticmethod
    def _side(current: Setpoint) -> float:
        return -1.0 if current.wheel_speed < 0.0 else 1.0

    def reachable(self, current: Setpoint, wheel_speed: float) -> float:
        """The wheel speed a demand settles at from ``current`` [rad/s]: clamped to the
        limits and to ``|Omega| >= shaping.min_live_speed`` on the side of zero ``current``
        is on (backward when it is negative).  The slew bound is relative (``Omegadot /
        Omega``, eq 4.120): it holds away from zero only, and a live command does not
        cross it (a timeline can, :mod:`unicycle_control.periodic_stability`)."""
        sign, lim = self._side(current), self.limits
        top = lim.max_wheel_speed if sign > 0 else -lim.min_wheel_speed
        floor = self.shaping.min_live_speed
        return sign * min(max(top, floor), max(floor, sign * wheel_speed))

    def shape(self, current: Setpoint, wheel_speed: float, heading: float,
              dt: float) -> Setpoint:
        """The next setpoint toward a demand.

        :param current: the setpoint now (the slew limits start here).
        :param wheel_speed: demanded wheel speed [rad/s] (clamped to the limits first).
        :param heading: demanded heading [rad].
        :param dt: time to the next setpoint [s], > 0.
        """
        s = self.shaping
        sign = self._side(current)
        target = sign * self.reachable(current, wheel_speed)
        base = max(sign * current.wheel_speed, s.min_live_speed)     # |Omega|, floored
        lo = base * math.exp(-s.speed_rate_down * dt)
        hi = base * math.exp(s.speed_rate_up * dt)
        speed = sign * min(hi, max(lo, target))
        step = s.heading_rate_limit * dt
        psi = current.heading + min(step, max(-step, heading - current.heading))
        psi = min(s.heading_limit, max(-s.heading_limit, psi))
        return Setpoint(speed, psi)


@dataclass(frozen=True, slots=True)
class CommanderStatus:
    """One sample of the commander.

    :param setpoint: the setpoint to publish.
    :param mode: ``'timeline'``, ``'live'``, ``'failsafe'`` or ``'hold'``.
    :param source: the source in charge (a live source's name, ``'timeline'``, the lost
        source while in failsafe, the source that asked for the hold).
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
    :param period: sample period T [s] of :meth:`observe`; with ``wheel_radius`` it
        enables the hold mode (without, a hold request is refused).
    :param wheel_radius: r_w [m] (``robot.wheel.radius``) of the dead reckoning.
    """

    def __init__(self, params: TeleopParams, limits: SetpointLimits, initial: Setpoint,
                 period: float | None = None, wheel_radius: float | None = None) -> None:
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
        self._priority = {'joy': src.joy_priority, 'cmd_vel': src.cmd_vel_priority,
                          'setpoint_in': src.setpoint_in_priority, TIMELINE: 0}
        self.odometry: DeadReckoning | None = None
        self.keeper: StationKeeper | None = None
        self.pose: OdometryPose | None = None
        self._turntable_speed = math.nan            # measured, for the hold's centring
        if period is not None and wheel_radius is not None:
            self.odometry = DeadReckoning(period, wheel_radius, initial.heading)
            self.keeper = StationKeeper(design_figure_eight(
                params.station_keeping, params.shaping.heading_rate_limit, wheel_radius),
                period)
        self._hold_request: str | None = None      # source asking, until the next step
        self._hold_owner: str | None = None        # source that holds
        if params.station_keeping.hold_at_start and self.keeper is not None:
            self._hold_request = TIMELINE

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

    def observe(self, m: Measurement) -> OdometryPose | None:
        """The sensors of one sample, in order (every sample, holding or not): the dead
        reckoning the hold mode starts from and steers by.  ``None`` without hold mode."""
        if self.odometry is None:
            return None
        self.pose = self.odometry.update(m)
        self._turntable_speed = m.turntable_speed
        return self.pose

    def request_hold(self, source: str) -> bool:
        """``source`` asks to hold here (from the next step on); ``False`` (and nothing
        changes) when the commander has no hold mode."""
        if self.keeper is None:
            return False
        if self._hold_owner is None:
            self._hold_request = source
        return True

    def release_hold(self, source: str) -> None:
        """``source`` lets go of its hold (another source's hold stays)."""
        if self._hold_request == source:
            self._hold_request = None
        if self._hold_owner == source:
            self._hold_owner = None

    @property
    def holding(self) -> str | None:
        """The source whose hold is on (or asked for), ``None`` when not holding."""
        return self._hold_owner or self._hold_request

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
        owner = self._hold_owner
        if owner is not None and active is not None \
                and self._priority[active[0]] > self._priority[owner]:
            self._hold_owner = owner = None
        if owner is None and self._hold_request is not None:
            assert self.keeper is not None
            x, y = (self.pose.x, self.pose.y) if self.pose is not None else (0.0, 0.0)
            self.keeper.enter(x, y, self._sp)
            owner = self._hold_owner = self._hold_request
            self._hold_request = None
            event = f'hold here: x {x:.3f} m, y {y:.3f} m (estimate), asked by {owner}'
        if owner is not None:
            assert self.keeper is not None
            self._mode, self._source = 'hold', owner
            pose = self.pose
            demand = self.keeper.step(*((pose.x, pose.y, pose.speed) if pose is not None
                                        else (0.0, 0.0, math.nan)),
                                      turntable_speed=self._turntable_speed)
            self._sp = self.shaper.shape(self._sp, demand.wheel_speed, demand.heading, dt)
            self._catching_up = False
            return CommanderStatus(self._sp, self._mode, self._source, event)
        if self._mode == 'hold':
            event = f'hold by {self._source} ended'
            if active is None:
                # no live source to take over: as after a lost one
                if self.params.failsafe.resume_timeline:
                    self._mode, self._source, self._catching_up = 'timeline', TIMELINE, True
                else:
                    self._mode = 'failsafe'
                    event += (f'; failsafe: holding heading {self._sp.heading:.4g} rad, '
                              f'wheel speed to {self.params.failsafe.cruise_speed:g} rad/s')
        if active is not None:
            name, cmd = active
            if self._mode != 'live' or self._source != name:
                event = f'{event}; {name} in charge' if event else f'{name} in charge'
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
                # reached: the timeline as the shaper lets it be (one below
                # shaping.min_live_speed or across zero is handed over from there)
                target = self.shaper.reachable(self._sp, timeline.wheel_speed)
                self._catching_up = (abs(sp.wheel_speed - target) > 1e-9
                                     or abs(sp.heading - timeline.heading) > 1e-9)
                self._sp = sp if self._catching_up else timeline
            else:
                self._sp = timeline
        return CommanderStatus(self._sp, self._mode, self._source, event)
