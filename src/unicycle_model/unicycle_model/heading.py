"""Heading estimate from the yaw-rate gyro (the robot has no heading sensor, ch 2): the
lateral controller's and the robot view's dead reckoning (one integration, one source).

The estimate integrates the measured yaw rate with the trapezoidal rule, so it drifts with
the gyro's slowly varying bias exactly as on the real robot (ch 3).
"""

from __future__ import annotations

import math

__all__ = ['HeadingEstimator']


class HeadingEstimator:
    """``psi(k) = psi(k-1) + T/2 (r(k-1) + r(k))``, r the measured yaw rate.

    :param period: sample period T [s].
    :param heading: initial heading [rad] (CCW positive).
    """

    def __init__(self, period: float, heading: float = 0.0) -> None:
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f'period = {period!r} must be a positive finite number [s]')
        self._half_period = 0.5 * period
        self.reset(heading)

    @property
    def heading(self) -> float:
        """Current heading estimate [rad], not wrapped."""
        return self._heading

    def reset(self, heading: float = 0.0) -> None:
        """Restart the integration at ``heading`` [rad].

        :raises ValueError: when ``heading`` is not finite.
        """
        if not math.isfinite(heading):
            raise ValueError(f'heading = {heading!r} must be finite [rad]')
        self._heading = float(heading)
        self._last_rate: float | None = None

    def update(self, yaw_rate: float) -> float:
        """Integrate one sample of measured yaw rate [rad/s]; return the heading [rad].

        The first sample after :meth:`reset` only starts the integration.  A non-finite
        rate is skipped (heading held, integration restarts at the next good sample).
        """
        if not math.isfinite(yaw_rate):
            self._last_rate = None
            return self._heading
        last = self._last_rate
        if last is not None:
            self._heading += self._half_period * (last + yaw_rate)
        self._last_rate = yaw_rate
        return self._heading
