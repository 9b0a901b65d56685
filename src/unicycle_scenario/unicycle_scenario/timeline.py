"""The setpoint timeline of a scenario: initial setpoint, steps, ramps, speed profiles.

Times in seconds from the scenario start, wheel speed [rad/s], heading [rad].  No ROS.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field

from unicycle_model.signals import Setpoint

__all__ = ['InitialSetup', 'SetpointChange', 'SpeedProfile', 'SPEED_PROFILE_KINDS',
           'SetpointTimeline']


@dataclass(frozen=True)
class InitialSetup:
    """Initial condition of the plant, and the setpoint before the first change.

    :param wheel_speed: wheel speed relative to the frame [rad/s] (also the first setpoint)
    :param heading: heading [rad], CCW positive (also the first heading setpoint)
    :param roll: roll [rad], positive = right side down
    :param pitch: pitch [rad], positive = leaning forward
    """

    wheel_speed: float
    heading: float = 0.0
    roll: float = 0.0
    pitch: float = 0.0


@dataclass(frozen=True)
class SetpointChange:
    """One change of the setpoint: a step (``ramp == 0``) or a linear ramp.

    :param time: start of the change [s since the scenario start]
    :param ramp: ramp duration [s]; 0 for a step
    :param wheel_speed: new wheel-speed setpoint [rad/s], ``None`` to keep the current one
    :param heading: new heading setpoint [rad], ``None`` to keep the current one
    :param label: short text for plots and reports
    """

    time: float
    ramp: float = 0.0
    wheel_speed: float | None = None
    heading: float | None = None
    label: str = ''

    @property
    def end(self) -> float:
        """Time the new setpoint is reached [s]."""
        return self.time + self.ramp


class _Channel:
    """Piecewise-linear, right-continuous function of time from knots ``(t, value)``."""

    __slots__ = ('times', 'values')

    def __init__(self, initial: float) -> None:
        self.times: list[float] = [0.0]
        self.values: list[float] = [initial]

    def add(self, start: float, ramp: float, target: float) -> None:
        current = self.values[-1]
        self.times += [start, start + ramp]
        self.values += [current, target]

    def value(self, t: float) -> float:
        times, values = self.times, self.values
        i = bisect_right(times, t)
        if i == 0:
            return values[0]
        if i == len(times):
            return values[-1]
        v0, v1 = values[i - 1], values[i]
        if v0 == v1:
            return v0
        t0 = times[i - 1]
        return v0 + (v1 - v0) * (t - t0) / (times[i] - t0)


SPEED_PROFILE_KINDS = ('sinusoid', 'first_order')


@dataclass(frozen=True)
class SpeedProfile:
    """A continuous wheel-speed setpoint from ``start`` on (chapter 4's speed profiles).

    * ``sinusoid``: ``mean + amplitude sin(2 pi frequency (t - start) + phase)`` (fig
      4.14-4.16; with mean 0, the fore-aft oscillation of station keeping);
    * ``first_order``: from the setpoint at ``start`` towards ``target`` with time constant
      ``tau``, ``v0 + (target - v0)(1 - exp(-(t - start)/tau))`` (fig 4.13).

    :param kind: one of :data:`SPEED_PROFILE_KINDS`
    :param start: start [s]
    :param mean: sinusoid mean [rad/s]
    :param amplitude: sinusoid amplitude [rad/s], >= 0
    :param frequency: sinusoid frequency [Hz], >= 0
    :param phase: sinusoid phase at ``start`` [rad] (pi/2: start at the crest)
    :param target: first-order final value [rad/s]
    :param tau: first-order time constant [s], > 0
    """

    kind: str
    start: float = 0.0
    mean: float = 0.0
    amplitude: float = 0.0
    frequency: float = 0.0
    target: float = 0.0
    tau: float = 1.0
    phase: float = 0.0

    def value(self, t: float, v0: float) -> float:
        """Wheel-speed setpoint [rad/s] at ``t >= start``; ``v0`` is the setpoint at start."""
        dt = t - self.start
        if self.kind == 'sinusoid':
            return self.mean + self.amplitude * math.sin(2.0 * math.pi * self.frequency * dt
                                                         + self.phase)
        return v0 + (self.target - v0) * (1.0 - math.exp(-dt / self.tau))

    def unsettled(self, duration: float | None) -> tuple[float, float]:
        """``(start, end)`` of the profile's transient: a sinusoid never settles; a
        first-order change settles after 5 tau (0.7 % left)."""
        if self.kind == 'sinusoid':
            return (self.start, math.inf if duration is None else duration)
        return (self.start, self.start + 5.0 * self.tau)


@dataclass(frozen=True)
class SetpointTimeline:
    """The setpoint as a function of time: the initial setpoint, then steps and ramps.

    :param initial: setpoint from ``t = 0`` until the first change
    :param changes: changes in increasing :attr:`SetpointChange.time`; changes of one
        channel (wheel speed or heading) must not overlap
    :param speed_profile: optional continuous wheel-speed profile; from its start it
        replaces the wheel-speed channel (no wheel-speed change may start after it)
    :raises ValueError: when the changes are out of order or overlap
    """

    initial: Setpoint
    changes: tuple[SetpointChange, ...] = ()
    speed_profile: SpeedProfile | None = None
    _wheel: _Channel = field(init=False, repr=False, compare=False)
    _heading: _Channel = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        wheel = _Channel(self.initial.wheel_speed)
        heading = _Channel(self.initial.heading)
        previous = -math.inf
        for change in self.changes:
            if not change.time > previous or change.time < 0.0 or change.ramp < 0.0:
                raise ValueError(f'setpoint change at t = {change.time} s: times must start at '
                                 f'0 and increase, ramps must be >= 0')
            previous = change.time
            for channel, target in ((wheel, change.wheel_speed), (heading, change.heading)):
                if target is None:
                    continue
                if change.time < channel.times[-1]:
                    raise ValueError(f'setpoint change at t = {change.time} s starts before the '
                                     f'previous ramp of the same setpoint ends '
                                     f'({channel.times[-1]} s)')
                channel.add(change.time, change.ramp, target)
        prof = self.speed_profile
        if prof is not None and wheel.times[-1] > prof.start:
            raise ValueError(f'the speed profile starts at {prof.start} s, before the last '
                             f'wheel-speed change ends ({wheel.times[-1]} s)')
        object.__setattr__(self, 'changes', tuple(self.changes))
        object.__setattr__(self, '_wheel', wheel)
        object.__setattr__(self, '_heading', heading)

    def at(self, t: float) -> Setpoint:
        """Setpoint at time ``t`` [s] (right-continuous at steps; held after the last change).

        Cheap (two bisections): the commander calls it every step.

        :raises ValueError: when ``t`` is not finite.
        """
        if not math.isfinite(t):
            raise ValueError(f'setpoint time t = {t!r} is not finite')
        prof = self.speed_profile
        if prof is not None and t >= prof.start:
            speed = prof.value(t, self._wheel.value(prof.start))
        else:
            speed = self._wheel.value(t)
        return Setpoint(speed, self._heading.value(t))

    @property
    def change_times(self) -> tuple[float, ...]:
        """Start times of the setpoint changes [s]."""
        return tuple(c.time for c in self.changes)

    @property
    def change_intervals(self) -> tuple[tuple[float, float], ...]:
        """``(start, end)`` of every change [s] (``start == end`` for a step)."""
        return tuple((c.time, c.end) for c in self.changes)

    def unsettled_intervals(self, settling_time: float, duration: float | None = None, *,
                            include_start: bool = True) -> tuple[tuple[float, float], ...]:
        """Intervals ``[a, b)`` [s] in which tracking errors are not judged.

        Each change is followed by ``settling_time`` after its end; with ``include_start``
        the first ``settling_time`` of the run is excluded too (the controllers' start-up).

        :param settling_time: settling time after each change [s], >= 0
        :param duration: run length [s]; intervals are clipped to it when given
        """
        out = [(0.0, settling_time)] if include_start and settling_time > 0 else []
        out += [(c.time, c.end + settling_time) for c in self.changes]
        if self.speed_profile is not None:
            a, b = self.speed_profile.unsettled(duration)
            out.append((a, b + settling_time))
        if duration is not None:
            out = [(a, min(b, duration)) for a, b in out if a < duration]
        return tuple(out)
