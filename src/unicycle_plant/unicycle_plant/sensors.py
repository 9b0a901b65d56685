"""The seven sensor lines: rate gyros, vertical gyro, tachometers, filters and A/D (ch 2).

Per line, in signal order:

1. the physical sensor: three rate gyros (roll, pitch, yaw rate; Watson ARS-C131-1A), the
   vertical gyro (roll, pitch; Humphrey VG24), tachometers on the two motors (wheel and
   turntable speed relative to the frame).  The yaw-rate gyro carries a slowly drifting
   bias (ch 3): a random walk ``b[k+1] = b[k] + yaw_gyro_bias_walk * sqrt(T) * N(0, 1)``,
   piecewise constant over a period, starting at ``yaw_gyro_bias_initial``;
2. the 2nd-order Butterworth anti-aliasing filter, 8 Hz on every line (ch 2), run on the
   continuous signal at the plant sub-step: first-order-hold discretization
   (:func:`scipy.signal.cont2discrete`, ``'foh'``), exact for a signal linear between
   sub-step instants;
3. white noise added at the sample, with the per-sample standard deviations of
   ``robot.sensors`` (``rate_gyro_noise``, ``vertical_gyro_noise``, ``tachometer_noise``):
   those are the noise levels *as sampled*, so they are not filtered again;
4. the A/D converter: saturation of the wheel-speed channel at ``wheel_speed_limit``
   (5.7 rad/s, ch 5) and of the turntable-speed channel at ``turntable_speed_limit``;
   optional quantization with a least significant bit per channel kind (0 = off).

Faults (:mod:`unicycle_plant.disturbances`; line names and order:
:data:`unicycle_model.environment.LINES`): :attr:`SensorSuite.offsets` adds a constant
per line ahead of the filter (bias steps), :attr:`SensorSuite.stuck` holds a line at its
previous sample.  A/D saturation of the two tachometer channels is reported per sample in
:attr:`SensorSuite.adc_saturated` (the rate gyros and the vertical gyro have no A/D limit
in ``robot.sensors``).

All randomness comes from the plant's one ``numpy.random.Generator`` (PCG64): per period
one draw of 8 standard normals (7 lines + the bias walk), in a fixed order.
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

from unicycle_model.params import SensorParams
from unicycle_model.signals import Measurement

from .filters import DiscreteFilter2, butterworth2

__all__ = ['SensorSuite', 'Quantization']


class Quantization:
    """A/D quantization steps (least significant bit) per channel kind; 0 disables.

    :param rate: rate-gyro channels [rad/s].
    :param angle: vertical-gyro channels [rad].
    :param speed: tachometer channels [rad/s].
    """

    __slots__ = ('steps',)

    def __init__(self, rate: float = 0.0, angle: float = 0.0, speed: float = 0.0) -> None:
        for name, value in (('rate', rate), ('angle', angle), ('speed', speed)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'quantization {name} = {value!r} must be >= 0')
        self.steps = (rate, rate, rate, angle, angle, speed, speed)


class SensorSuite:
    """The sensor lines of the robot, sampled once per period.

    :param sensors: ``robot.sensors``.
    :param substep: plant integration sub-step [s] (the filters' discretization step).
    :param noise: ``False`` turns off the white noise and the bias random walk (the
        initial bias stays: it is a calibration offset, set it to 0 for ideal sensors).
    :param antialias: ``False`` bypasses the anti-aliasing filters (tests).
    :param quantization: A/D quantization, ``None`` for none.
    """

    def __init__(self, sensors: SensorParams, substep: float, *, noise: bool = True,
                 antialias: bool = True, quantization: Quantization | None = None) -> None:
        self.period_s = 1.0 / sensors.sample_rate
        self.noise = bool(noise)
        self.antialias = bool(antialias)
        self._filter = (DiscreteFilter2(butterworth2(sensors.antialias_hz), substep, 'foh')
                        if antialias else None)
        self._sigma = (sensors.rate_gyro_noise,) * 3 + (sensors.vertical_gyro_noise,) * 2 \
            + (sensors.tachometer_noise,) * 2
        self._bias_initial = sensors.yaw_gyro_bias_initial
        self._bias_step = sensors.yaw_gyro_bias_walk * math.sqrt(self.period_s)
        self._wheel_limit = sensors.wheel_speed_limit
        self._turntable_limit = sensors.turntable_speed_limit
        self._lsb = (quantization or Quantization()).steps
        self._rng: np.random.Generator | None = None
        self.bias = self._bias_initial
        #: yaw-gyro bias contained in the latest sample [rad/s]
        self.sampled_bias = self._bias_initial
        self._u = [0.0] * 7          # line inputs at the current instant
        self._x = [0.0] * 14         # filter states, two per line
        #: constant added to each line ahead of the filter (bias-step faults) [line unit]
        self.offsets = [0.0] * 7
        self._offset = False
        #: lines held at their previous sample (stuck-sensor faults)
        self.stuck = [False] * 7
        self._last: list[float] | None = None
        #: ``(wheel_speed, turntable_speed)`` channel saturated at the latest sample
        self.adc_saturated = (False, False)

    def set_offsets(self, offsets: Iterable[float]) -> None:
        """Per-line constants [line units: rad/s or rad] added ahead of the filters from the
        next sub-step on."""
        self.offsets = [float(v) for v in offsets]
        self._offset = any(v != 0.0 for v in self.offsets)

    def reset(self, signals: tuple[float, ...], rng: np.random.Generator) -> None:
        """Start a run: bias at its initial value, filters at rest on the current signals.

        :param signals: the dynamics' :meth:`sensor_signals` at t_0.
        :param rng: the plant's random generator.
        """
        self._rng = rng
        self.bias = self.sampled_bias = self._bias_initial
        self.offsets = [0.0] * 7
        self._offset = False
        self.stuck = [False] * 7
        self._last = None
        self.adc_saturated = (False, False)
        self._u = self._inputs(signals)
        if self._filter is not None:
            for i, u in enumerate(self._u):
                self._x[2 * i], self._x[2 * i + 1] = self._filter.steady_state(u)

    def _inputs(self, signals: tuple[float, ...]) -> list[float]:
        u = list(signals)
        u[2] += self.bias
        if self._offset:
            for i, v in enumerate(self.offsets):
                u[i] += v
        return u

    def substep(self, signals: tuple[float, ...]) -> None:
        """Advance the anti-aliasing filters over one sub-step.

        :param signals: the dynamics' :meth:`sensor_signals` at the sub-step's end.
        """
        flt = self._filter
        u_new = list(signals)
        u_new[2] += self.bias
        if self._offset:
            for i, v in enumerate(self.offsets):
                u_new[i] += v
        if flt is not None:
            # the 7 lines unrolled (same operations, in the same order, as
            # DiscreteFilter2.step per line)
            a11, a12, a21, a22, b1, b2 = flt.a11, flt.a12, flt.a21, flt.a22, flt.b1, flt.b2
            (x0, x1, x2, x3, x4, x5, x6, x7, x8, x9, x10, x11, x12, x13) = self._x
            u0, u1, u2, u3, u4, u5, u6 = self._u
            self._x = [
                a11 * x0 + a12 * x1 + b1 * u0, a21 * x0 + a22 * x1 + b2 * u0,
                a11 * x2 + a12 * x3 + b1 * u1, a21 * x2 + a22 * x3 + b2 * u1,
                a11 * x4 + a12 * x5 + b1 * u2, a21 * x4 + a22 * x5 + b2 * u2,
                a11 * x6 + a12 * x7 + b1 * u3, a21 * x6 + a22 * x7 + b2 * u3,
                a11 * x8 + a12 * x9 + b1 * u4, a21 * x8 + a22 * x9 + b2 * u4,
                a11 * x10 + a12 * x11 + b1 * u5, a21 * x10 + a22 * x11 + b2 * u5,
                a11 * x12 + a12 * x13 + b1 * u6, a21 * x12 + a22 * x13 + b2 * u6,
            ]
        self._u = u_new

    def filtered(self) -> tuple[float, ...]:
        """Anti-aliasing filter outputs at the current instant (no noise, no A/D)."""
        u = self._u
        flt = self._filter
        if flt is None:
            return tuple(u)
        x = self._x
        c1, c2, d = flt.c1, flt.c2, flt.d
        return tuple(c1 * x[2 * i] + c2 * x[2 * i + 1] + d * u[i] for i in range(7))

    def sample(self) -> Measurement:
        """The measurement at the current instant (filters, noise, A/D saturation and
        quantization); then the yaw-gyro bias takes its random-walk step for the next
        period.  Call exactly once per sample instant (the plant does)."""
        y = list(self.filtered())
        self.sampled_bias = self.bias
        if self.noise:
            assert self._rng is not None
            draws = self._rng.standard_normal(8).tolist()   # Python floats, same values
            sigma = self._sigma
            for i in range(7):
                y[i] += sigma[i] * draws[i]
            # new bias enters the yaw line with the next sub-step's signal (a ramp over
            # one sub-step under the first-order hold)
            self.bias += self._bias_step * draws[7]
        lim = self._wheel_limit
        sat_w = not -lim <= y[5] <= lim
        y[5] = lim if y[5] > lim else (-lim if y[5] < -lim else y[5])
        lim = self._turntable_limit
        sat_t = not -lim <= y[6] <= lim
        y[6] = lim if y[6] > lim else (-lim if y[6] < -lim else y[6])
        self.adc_saturated = (sat_w, sat_t)
        lsb = self._lsb
        for i in range(7):
            if lsb[i] > 0.0:
                y[i] = math.floor(y[i] / lsb[i] + 0.5) * lsb[i]
        last = self._last
        if last is not None:
            stuck = self.stuck
            for i in range(7):
                if stuck[i]:
                    y[i] = last[i]
        self._last = y
        return Measurement(*y)
