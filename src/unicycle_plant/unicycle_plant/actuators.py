"""The two DC motors with their current amplifiers and torque output filters (ch 2).

Per motor, each 55 ms period (the command is held, zero-order hold):

1. a non-finite command (NaN, inf) is replaced by 0 and flagged (a NaN never reaches an
   actuator);
2. the amplifier saturates it to ``±torque_limit`` [N*m, motor shaft] and flags that;
3. the 2nd-order Butterworth output filter (50 Hz, ch 2) smooths it.  Its input is
   constant over the whole period, so the zero-order-hold discretization at the plant
   sub-step ``h`` (and at ``h/2``, for the integrator's mid-point) is exact;
4. a torque-loss fault (:mod:`unicycle_plant.disturbances`) scales the delivered torque by
   :attr:`Motor.gain` (1 - the lost fraction); the saturation flag refers to the command.

The motors are torque sources (current amplifiers, ch 2): the filtered torque is the
torque at the motor shaft.  The gear ratios (72:1 belt, 25:1 spur gears) belong to the
mechanism: the rigid-body models of :mod:`unicycle_model` carry them in their input
matrices (together with the rotor inertias they reflect), so the dynamics take motor-shaft
torques and applying the ratio here as well would count it twice.
:attr:`Motor.gear_ratio` and :meth:`Motor.joint_torque` give the torque at the joint for
reporting.
"""

from __future__ import annotations

import math

from .filters import DiscreteFilter2, butterworth2

__all__ = ['Motor']


class Motor:
    """One motor: command sanitizing, amplifier saturation, output filter.

    :param name: motor name for messages, e.g. ``'pitch'`` or ``'yaw'``.
    :param torque_limit: amplifier saturation [N*m, motor shaft], > 0.
    :param gear_ratio: reduction from motor to joint [1] (reporting only, see module doc).
    :param filter_hz: output-filter cut-off [Hz]; ``None`` disables the filter (the held
        command is applied directly; tests).
    :param substep: plant integration sub-step [s].
    """

    __slots__ = ('name', 'torque_limit', 'gear_ratio', 'substep', 'filtered', '_full',
                 '_half', '_x1', '_x2', '_u', 'saturated', 'nonfinite', 'last_command', 'gain')

    def __init__(self, name: str, torque_limit: float, gear_ratio: float,
                 filter_hz: float | None, substep: float) -> None:
        if not (math.isfinite(torque_limit) and torque_limit > 0.0):
            raise ValueError(f'{name} motor: torque_limit = {torque_limit!r} must be > 0 N*m')
        self.name = name
        self.torque_limit = float(torque_limit)
        self.gear_ratio = float(gear_ratio)
        self.substep = float(substep)
        self.filtered = filter_hz is not None
        if filter_hz is not None:
            system = butterworth2(filter_hz)
            self._full: DiscreteFilter2 | None = DiscreteFilter2(system, substep, 'zoh')
            self._half: DiscreteFilter2 | None = DiscreteFilter2(system, 0.5 * substep, 'zoh')
        else:
            self._full = self._half = None
        self._x1 = self._x2 = 0.0
        self._u = 0.0
        self.saturated = False
        self.nonfinite = False
        self.last_command = 0.0
        #: fraction of the torque the motor delivers (1 - torque loss fault) [1]
        self.gain = 1.0

    def reset(self) -> None:
        """Zero command, filter at rest, flags cleared, no torque loss."""
        self._x1 = self._x2 = 0.0
        self._u = 0.0
        self.saturated = False
        self.nonfinite = False
        self.last_command = 0.0
        self.gain = 1.0

    def command(self, value: object) -> float:
        """Accept the command held over the next period.

        :param value: commanded torque [N*m, motor shaft]; may be anything float-like.
        :returns: the torque the amplifier actually demands (0 for a non-finite command,
            saturated to ``±torque_limit``) [N*m, motor shaft].
        """
        try:
            u = float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            u = math.nan
        self.last_command = u
        self.nonfinite = not math.isfinite(u)
        if self.nonfinite:
            u = 0.0
        limit = self.torque_limit
        self.saturated = u > limit or u < -limit
        if u > limit:
            u = limit
        elif u < -limit:
            u = -limit
        self._u = u
        return u

    @property
    def demand(self) -> float:
        """Sanitized, saturated command being applied to the filter [N*m, motor shaft]."""
        return self._u

    @property
    def torque(self) -> float:
        """Torque the motor delivers now, after limit, filter and any torque loss
        [N*m, motor shaft]."""
        return self.gain * (self._x1 if self.filtered else self._u)

    def joint_torque(self) -> float:
        """:attr:`torque` times the gear ratio [N*m, at the joint]."""
        return self.gear_ratio * self.torque

    def advance_many(self, n: int) -> list[tuple[float, float, float]]:
        """:meth:`advance` ``n`` times (one period of sub-steps with the gain held): the same
        numbers, one Python call.

        :param n: number of sub-steps.
        :returns: per sub-step, the shaft torque [N*m] at its start, middle and end.
        """
        u = self._u
        g = self.gain
        if self._full is None or self._half is None:
            u *= g
            return [(u, u, u)] * n
        half, full = self._half, self._full
        ha11, ha12, hb1u = half.a11, half.a12, half.b1 * u
        fa11, fa12, fa21, fa22 = full.a11, full.a12, full.a21, full.a22
        fb1u, fb2u = full.b1 * u, full.b2 * u
        x1, x2 = self._x1, self._x2
        out = []
        scaled = g != 1.0
        for _ in range(n):
            y_mid = ha11 * x1 + ha12 * x2 + hb1u
            n1 = fa11 * x1 + fa12 * x2 + fb1u
            n2 = fa21 * x1 + fa22 * x2 + fb2u
            out.append((g * x1, g * y_mid, g * n1) if scaled else (x1, y_mid, n1))
            x1, x2 = n1, n2
        self._x1, self._x2 = x1, x2
        return out

    def advance(self) -> tuple[float, float, float]:
        """Advance the filter by one sub-step.

        :returns: shaft torque [N*m] at the sub-step's start, middle and end (exact: the
            filter input is constant).
        """
        u = self._u
        g = self.gain
        if self._full is None or self._half is None:     # (both or neither)
            u *= g
            return u, u, u
        x1, x2 = self._x1, self._x2
        half, full = self._half, self._full
        y_mid = half.a11 * x1 + half.a12 * x2 + half.b1 * u
        n1 = full.a11 * x1 + full.a12 * x2 + full.b1 * u
        n2 = full.a21 * x1 + full.a22 * x2 + full.b2 * u
        self._x1, self._x2 = n1, n2
        if g != 1.0:
            return g * x1, g * y_mid, g * n1
        return x1, y_mid, n1
