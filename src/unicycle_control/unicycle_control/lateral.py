"""Lateral controller core: gain-scheduled LQ servo on heading with roll stabilization.

Law ``thesis_schedule`` (eq 2.15 structure)::

    Gamma_gs = -[K_rr, K_r, K_yr, K_h, K_i](Omega) . [phidot, phi, psidot, wrap(psi - psi_ref), iota]

scheduled continuously on the measured wheel speed (clamped to the schedule range); inner
gains from eq 2.6-2.8, outer gains from the LQR design of
:mod:`unicycle_control.lateral_design` (computed once at construction).  The heading comes
from integrating the measured yaw rate (:class:`~unicycle_control.heading.HeadingEstimator`).
:meth:`LateralController.step` evaluates the polynomials by Horner's rule on floats.
"""

from __future__ import annotations

import math

import numpy as np

from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, Setpoint

from .heading import HeadingEstimator
from .lateral_design import (ROLL_GAIN_EQ_2_7, ROLL_RATE_GAIN_EQ_2_6, YAW_RATE_GAIN_EQ_2_8,
                             OuterGainSchedule, design_outer_gains)
from .params import LateralParams

__all__ = ['LateralController']

_TWO_PI = 2.0 * math.pi


def _horner(coeffs: tuple[float, ...], x: float) -> float:
    acc = 0.0
    for c in coeffs:
        acc = acc * x + c
    return acc


class LateralController:
    """Yaw-motor torque Gamma_gs from roll rate, roll, yaw rate and the heading estimate.

    The heading error ``psi - psi_ref`` is wrapped to ``[-pi, pi)`` (shortest turn).
    Anti-windup: ``|iota|`` is clamped to ``params.integrator_limit`` and does not integrate
    while the output saturates in the direction the error would push it.

    :param robot: physical parameters.
    :param params: design parameters (``lateral.`` in ``config/control.yaml``).
    """

    def __init__(self, robot: RobotParams, params: LateralParams) -> None:
        if params.law != 'thesis_schedule':  # pragma: no cover - guarded by ParamSet choices
            raise ValueError(f'lateral.law = {params.law!r}: only thesis_schedule is available')
        self._params = params
        self._schedule = design_outer_gains(robot, params)
        self._c_rr = tuple(float(c) for c in ROLL_RATE_GAIN_EQ_2_6)
        self._c_r = tuple(float(c) for c in ROLL_GAIN_EQ_2_7)
        self._c_yr = tuple(float(c) for c in YAW_RATE_GAIN_EQ_2_8)
        self._c_h = self._schedule.heading_coeffs
        self._c_i = self._schedule.integrator_coeffs
        self._w_min = params.schedule_min_speed
        self._w_max = params.schedule_max_speed
        self._period = robot.sample_period
        self._limit = robot.actuators.yaw_torque_limit
        self._int_limit = params.integrator_limit
        self._estimator = HeadingEstimator(self._period)
        self.reset()

    # ----------------------------------------------------------------- design
    @property
    def schedule(self) -> OuterGainSchedule:
        """The outer-gain LQR design points and fits."""
        return self._schedule

    def scheduling_speed(self, omega: float) -> float:
        """``omega`` [rad/s] clamped to the schedule range (what :meth:`step` uses)."""
        return min(max(omega, self._w_min), self._w_max)

    def gains_at(self, omega: float) -> np.ndarray:
        """Scheduled gains at wheel speed ``omega`` [rad/s] (clamped as in :meth:`step`).

        :returns: ``[K_roll_rate, K_roll, K_yaw_rate, K_heading, K_integrator]`` (5,)
            [N*m per rad/s, rad, rad/s, rad, rad*s] (motor shaft).
        """
        w = self.scheduling_speed(float(omega))
        return np.array([_horner(self._c_rr, w), _horner(self._c_r, w), _horner(self._c_yr, w),
                         _horner(self._c_h, w), _horner(self._c_i, w)])

    # ----------------------------------------------------------------- state
    @property
    def heading_estimate(self) -> float:
        """Heading estimate psi [rad] (integrated yaw-rate gyro, not wrapped)."""
        return self._estimator.heading

    @property
    def heading_error(self) -> float:
        """Last wrapped heading error ``psi - psi_ref`` [rad]."""
        return self._heading_error

    @property
    def integrator(self) -> float:
        """Heading-error integral iota [rad*s]."""
        return self._integrator

    @property
    def saturated(self) -> bool:
        """``True`` when the last output was clipped to the torque limit."""
        return self._saturated

    @property
    def fault(self) -> str:
        """Why the last step held its previous output (``''`` when it did not)."""
        return self._fault

    @property
    def fault_count(self) -> int:
        """Number of steps that held their output since :meth:`reset`."""
        return self._fault_count

    def reset(self, heading: float = 0.0) -> None:
        """Restart at heading estimate ``heading`` [rad]; zero integrator and held output."""
        self._estimator.reset(heading)
        self._integrator = 0.0
        self._heading_error = 0.0
        self._last = 0.0
        self._saturated = False
        self._fault = ''
        self._fault_count = 0

    # ----------------------------------------------------------------- step
    def step(self, meas: Measurement, setpoint: Setpoint) -> float:
        """One control period.

        :param meas: measurement (uses roll_rate, roll, yaw_rate, wheel_speed).
        :param setpoint: heading [rad] (its wheel_speed is not used: the schedule follows
            the measured wheel speed).
        :returns: Gamma_gs [N*m, yaw-motor shaft] within ``+-yaw_torque_limit``; on a
            non-finite input the previous output is held and :attr:`fault` says why.
        """
        rr = meas.roll_rate
        roll = meas.roll
        yr = meas.yaw_rate
        speed = meas.wheel_speed
        ref = setpoint.heading
        if not (math.isfinite(rr) and math.isfinite(roll) and math.isfinite(yr)
                and math.isfinite(speed) and math.isfinite(ref)):
            if math.isfinite(yr):
                self._estimator.update(yr)     # keep integrating a good yaw rate
            return self._hold(f'non-finite input: roll_rate={rr!r}, roll={roll!r}, '
                              f'yaw_rate={yr!r}, wheel_speed={speed!r}, '
                              f'setpoint.heading={ref!r}')
        w = self._w_min if speed < self._w_min else (self._w_max if speed > self._w_max
                                                      else speed)
        heading = self._estimator.update(yr)
        err = (heading - ref + math.pi) % _TWO_PI - math.pi
        k_i = _horner(self._c_i, w)
        u = -(_horner(self._c_rr, w) * rr + _horner(self._c_r, w) * roll
              + _horner(self._c_yr, w) * yr + _horner(self._c_h, w) * err
              + k_i * self._integrator)
        if not math.isfinite(u):  # pragma: no cover - finite inputs and gains give finite u
            return self._hold('non-finite torque computed')
        limit = self._limit
        saturated = u > limit or u < -limit
        out = limit if u > limit else (-limit if u < -limit else u)
        di = self._period * err
        if not (saturated and -k_i * di * u > 0.0):
            i = self._integrator + di
            lim = self._int_limit
            self._integrator = lim if i > lim else (-lim if i < -lim else i)
        self._heading_error = err
        self._saturated = saturated
        self._fault = ''
        self._last = out
        return out

    def _hold(self, reason: str) -> float:
        self._fault = reason
        self._fault_count += 1
        return self._last
