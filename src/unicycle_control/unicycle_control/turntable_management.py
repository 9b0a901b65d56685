"""Turntable spin-up management (beyond the thesis): a slow outer loop that turns the heading
reference with the stored turntable momentum, and its design.

Why the turntable spins up (ch 2, 4-5: the turntable is the yaw actuator).  About the
vertical axis the only external torque on the robot is the floor's on the tire, so the total
yaw momentum ``H = I_f psidot + J_t (psidot + omega_t)`` (frame + wheel ``I_f``, turntable
``J_t``; ``omega_t`` the turntable speed relative to the frame; the two-body yaw model of eq
3.71) obeys ``Hdot = tau_floor`` (less the small viscous and wheel-gyroscopic terms). The
heading servo holds the *estimated* heading, the integral of a rate gyro whose bias ``b``
drifts (a random walk, ``robot.sensors.yaw_gyro_bias_*``): the true heading then turns at
``-b`` on average, the tire's yaw friction (Coulomb, ``robot.tire.coulomb_coefficient /
Omega``) opposes that turn all the time, and its torque integrates into the turntable's
speed -- the motor has to push the turntable the other way to keep the frame turning against
the floor.  A steady heading rate, a friction bias or a gyro bias all become a ramp in
``omega_t``; no proportional term can stop a ramp (the offset ``k omega_t`` of
``lateral.turntable_speed_gain`` only divides its slope).

The law (one integrator)::

    delta(k+1) = delta(k) + T k_i (omega_t(k) - omega_0),   psi_ref' = psi_ref + k_p omega_t + delta

``k_p`` = ``lateral.turntable_speed_gain`` (the proportional offset, hand-set, default 0),
``k_i`` designed here, ``omega_0`` = ``lateral.turntable_management_hold_speed``.  The
heading reference turns at ``k_i (omega_t - omega_0)``, *with* the turntable's excess
momentum: the floor then takes it out.  The heading loop is of type 2 (its integrator), so
it follows that ramp, and the true heading rate averages ``k_i (omega_t - omega_0) - b``.
Momentum stops growing when that is zero: the equilibrium is ``omega_t* = omega_0 + b/k_i``,
where the reference turns with the gyro's bias.  Off the equilibrium the floor's Coulomb
torque moves the momentum towards it at up to ``C(Omega) / J_t`` rad/s^2 (about 1 rad/s^2 at
3.3 rad/s): the momentum loop is fast and the slow part is the reference ramp.

Why a hold speed ``omega_0`` off zero: the turntable joint's own friction
(``robot.turntable_friction.coulomb``, 0.35 N*m, internal: it does not change ``H``) acts on
the frame with the sign of ``omega_t``.  Held at zero, the turntable speed ripples through
zero (about +-2 rad/s at 5 rad/s wheel speed) and that torque flips sign many times a
minute, a disturbance the roll loop feels; held at a few rad/s it keeps one sign (measured:
``docs/results/long_runs.md``). The same effect is why a run whose turntable has spun up
rolls *more quietly* than its first minute (``docs/results/long_runs.md``).

Design (:func:`design_turntable_management`): ``k_i`` is the smallest gain for which the
equilibrium's excursion ``|b|/k_i`` stays below ``speed_fraction`` of the allowed turntable
speed for a gyro bias at the two-sided quantile ``bias_quantile`` of the sensor model over
``horizon`` seconds, ``|b| <= |b_0| + z_q sigma_w sqrt(horizon)``
(:func:`scipy.special.ndtri`, the standard normal quantile; not :mod:`scipy.stats`, too slow
to import for a node's start-up).  The smallest, because every rad/s of turntable speed then
asks the heading servo for ``k_i`` rad/s of turn: a slow outer loop.  Its bandwidth
separation is checked, not assumed: ``separation = lambda_h / k_i``, the heading loop's
slowest closed-loop eigenvalue over the schedule (``lambda_h``, the outer LQR design of
:mod:`unicycle_control.lateral_design`) over the management integrator's rate; the design
refuses below ``min_separation``.  It also refuses a hold speed for which ``omega_0 +
|b|/k_i`` reaches the allowed speed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.special import ndtri

from unicycle_model.params import RobotParams

from .lateral_design import OuterGainSchedule, inner_loop_dc_gain

__all__ = ['MIN_SEPARATION', 'TurntableManagementDesign', 'design_turntable_management',
           'heading_loop_rates', 'TurntableManagement']

#: Smallest ratio of the heading loop's slowest closed-loop rate to ``k_i`` accepted: a
#: decade, the usual time-scale separation of a cascade.
MIN_SEPARATION = 10.0


@dataclass(frozen=True)
class TurntableManagementDesign:
    """The designed integral gain and the numbers behind it.

    :param integral_gain: k_i [rad/s of heading-reference turn per rad/s of turntable
        speed] = [1/s]
    :param bias_bound: gyro-bias magnitude designed for [rad/s]
    :param hold_speed: omega_0 [rad/s]
    :param excursion: distance of the equilibrium from omega_0 at that bias,
        ``bias_bound / k_i`` [rad/s]
    :param max_reference_rate: heading-reference rate at the allowed turntable speed
        [rad/s]
    :param heading_rate: slowest closed-loop eigenvalue magnitude of the heading loop over
        the schedule [rad/s]
    :param separation: ``heading_rate / integral_gain`` [1]
    """

    integral_gain: float
    bias_bound: float
    hold_speed: float
    excursion: float
    max_reference_rate: float
    heading_rate: float
    separation: float


def heading_loop_rates(robot: RobotParams, schedule: OuterGainSchedule) -> np.ndarray:
    """Slowest closed-loop eigenvalue magnitude [rad/s] of the residualized heading loop
    at each design speed of ``schedule`` (its 2-state model ``[psi - psi_ref, iota]``,
    discrete at the controller's rate, mapped to continuous time by ``log(z)/T``)."""
    period = robot.sample_period_s
    a = np.array([[1.0, 0.0], [period, 1.0]])
    rates = np.empty(schedule.design_speeds.size)
    for i, (omega, k) in enumerate(zip(schedule.design_speeds, schedule.design_gains)):
        g = inner_loop_dc_gain(robot, float(omega))
        b = np.array([[period * g], [0.0]])
        z = np.linalg.eigvals(a - b @ k[None, :])
        rates[i] = float(np.min(np.abs(np.log(z.astype(complex))))) / period
    return rates


def design_turntable_management(robot: RobotParams, schedule: OuterGainSchedule, *,
                                allowed_speed: float, speed_fraction: float, horizon: float,
                                bias_quantile: float, hold_speed: float = 0.0,
                                min_separation: float = MIN_SEPARATION
                                ) -> TurntableManagementDesign:
    """Design ``k_i`` (module docstring).

    :param robot: physical parameters (the gyro-bias model ``robot.sensors``).
    :param schedule: the heading loop's outer-gain design (for the separation check).
    :param allowed_speed: largest turntable speed allowed [rad/s] (the over-speed limit).
    :param speed_fraction: fraction of ``allowed_speed`` the equilibrium may use (0, 1].
    :param horizon: run length designed for [s] (the bias walk grows as its square root).
    :param bias_quantile: two-sided quantile of the bias designed for, in (0, 1).
    :param hold_speed: omega_0 [rad/s].
    :param min_separation: smallest acceptable ``heading_rate / k_i``.
    :raises ValueError: on an argument out of range or a design below ``min_separation``.
    """
    for name, value, ok in (('allowed_speed', allowed_speed, allowed_speed > 0.0),
                            ('speed_fraction', speed_fraction, 0.0 < speed_fraction <= 1.0),
                            ('horizon', horizon, horizon > 0.0),
                            ('bias_quantile', bias_quantile, 0.0 < bias_quantile < 1.0),
                            ('hold_speed', hold_speed, True),
                            ('min_separation', min_separation, min_separation > 0.0)):
        if not (math.isfinite(value) and ok):
            raise ValueError(f'turntable management design: {name} = {value!r} out of range')
    s = robot.sensors
    z = float(ndtri(0.5 + 0.5 * bias_quantile))     # standard normal quantile
    bias = abs(s.yaw_gyro_bias_initial) + z * s.yaw_gyro_bias_walk * math.sqrt(horizon)
    if bias <= 0.0:
        raise ValueError('turntable management design: the gyro-bias model is zero '
                         '(robot.sensors.yaw_gyro_bias_*): nothing to design for')
    excursion = speed_fraction * allowed_speed
    k_i = bias / excursion
    if abs(hold_speed) + excursion >= allowed_speed:
        raise ValueError(f'turntable management design: hold_speed = {hold_speed:g} rad/s plus '
                         f'the excursion {excursion:.3g} rad/s at the design bias reaches the '
                         f'allowed speed {allowed_speed:g} rad/s')
    heading_rate = float(np.min(heading_loop_rates(robot, schedule)))
    separation = heading_rate / k_i
    if separation < min_separation:
        raise ValueError(f'turntable management design: k_i = {k_i:.4g} 1/s is only '
                         f'{separation:.3g} x slower than the heading loop ({heading_rate:.3g} '
                         f'rad/s); need {min_separation:g} (raise speed_fraction or shorten '
                         'horizon)')
    return TurntableManagementDesign(integral_gain=k_i, bias_bound=bias,
                                     hold_speed=hold_speed, excursion=excursion,
                                     max_reference_rate=k_i * allowed_speed,
                                     heading_rate=heading_rate, separation=separation)


class TurntableManagement:
    """The law, per control period: heading-reference offset from the turntable speed.

    :param period: sample period T [s].
    :param proportional_gain: k_p [rad per rad/s].
    :param integral_gain: k_i [1/s].
    :param hold_speed: omega_0, the turntable speed the integrator drives towards [rad/s].
    """

    def __init__(self, period: float, proportional_gain: float, integral_gain: float,
                 hold_speed: float = 0.0) -> None:
        for name, value in (('period', period), ('proportional_gain', proportional_gain),
                            ('integral_gain', integral_gain), ('hold_speed', hold_speed)):
            if not math.isfinite(value):
                raise ValueError(f'turntable management: {name} = {value!r} must be finite')
        if period <= 0.0:
            raise ValueError(f'turntable management: period = {period!r} must be > 0 [s]')
        self._period = period
        self.proportional_gain = proportional_gain
        self.integral_gain = integral_gain
        self.hold_speed = hold_speed
        self.reset()

    @property
    def integral(self) -> float:
        """The integrated offset delta [rad]."""
        return self._delta

    def reset(self) -> None:
        """Zero the integrated offset."""
        self._delta = 0.0

    def offset(self, turntable_speed: float) -> float:
        """Heading-reference offset [rad] for this period's turntable speed [rad/s]
        (finite; the caller refuses a non-finite one), then integrate it."""
        out = self.proportional_gain * turntable_speed + self._delta
        self._delta += self._period * self.integral_gain * (turntable_speed - self.hold_speed)
        return out
