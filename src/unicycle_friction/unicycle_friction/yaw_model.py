"""Discrete yaw reference model (eq 3.8, 3.10-3.11), error reset (eq 3.97) and the friction
teacher from the yaw-rate residual (eq 3.12).

Pure and small: the MRAC laws (:mod:`unicycle_friction.mrac`) and the neural network's
teacher build on it.

The yaw equation of motion (eq 3.8)::

    -F(psidot, Omega) + n_t Gamma = f psidot + I2w Omega phidot + (I3f + I3w) psiddot

with F the friction model [N*m about the yaw axis] (the sign of the motion, as
:mod:`unicycle_model.friction_laws`), Gamma the yaw-motor command [N*m at the motor
shaft], f the viscous yaw friction [N*m*s/rad], I2w the wheel spin inertia [kg*m^2],
phidot the roll rate [rad/s] and I3f + I3w the yaw inertia, here ``m22`` of
:func:`unicycle_model.lateral.lateral_coefficients` (0.1898 kg*m^2, eq 4.100; the third
row of eq 4.84-4.85's A and B).  Euler integration over one sample dT (eq 3.10) gives
``psidot(k+1) = psidot(k) + psiddot(k) dT``; without F it is the reference model the
gain-scheduled controller expects (eq 3.11).  With the measured ``psidot(k+1)`` the
constant friction acting over the sample is (eq 3.12)::

    F_k = (I3f + I3w) ((psidot_{k+1})_des - (psidot_{k+1})_measured) / dT

Which Gamma: eq 3.11 takes the command actually applied over the sample (zero-order
hold), so ``gamma`` below is the turntable command Gamma sent, compensation included;
then F_k is the whole friction acting (tire + drive train), the value a law that learns
F (the neural network, eq 3.23) is trained on.  A compensator that wants only the
friction left over after its own cancellation passes ``gamma_gs`` instead.

API (kept stable for the neural network's teacher):

* :class:`YawModel` -- the coefficients and the one-step formulas
  (:meth:`YawModel.acceleration`, :meth:`YawModel.predict` eq 3.10/3.11,
  :meth:`YawModel.friction_from_residual` eq 3.12);
* :func:`friction_teacher` -- eq 3.12 from one sample pair;
* :class:`YawReferenceModel` -- the stateful reference model with error reset every z
  samples (eq 3.97; z = 1: the reference is propagated one sample from the measurement;
  z = 0: never reset, propagated from its own state forever, fig 3.12);
* :class:`FrictionTeacher` -- stateful eq 3.12: give it each sample as it arrives, it
  returns the friction that acted over the previous sample (NaN on the first sample or
  after a refused one).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.lateral import lateral_coefficients
from unicycle_model.params import RobotParams

__all__ = ['YawModel', 'YawReferenceModel', 'FrictionTeacher', 'friction_teacher']


@dataclass(frozen=True, slots=True)
class YawModel:
    """The linear yaw equation of motion (eq 3.8) discretized by Euler (eq 3.10-3.11).

    :param inertia: I3f + I3w, effective yaw inertia [kg*m^2] (m22, eq 4.100: 0.1898).
    :param viscous: f, viscous yaw friction [N*m*s/rad] (eq 4.100: 0.0245).
    :param wheel_spin_inertia: I2w [kg*m^2] (0.0893).
    :param gear_ratio: n_t, yaw motor to turntable [1] (25).
    :param period: sample period dT [s] (1/18.2 s, ch 2).
    :raises ValueError: when inertia, gear ratio or period is not finite and > 0, or the
        viscous coefficient / wheel inertia is not finite and >= 0.
    """

    inertia: float
    viscous: float
    wheel_spin_inertia: float
    gear_ratio: float
    period: float

    def __post_init__(self) -> None:
        for name in ('inertia', 'gear_ratio', 'period'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'YawModel.{name} = {value!r}: must be finite and > 0')
        for name in ('viscous', 'wheel_spin_inertia'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'YawModel.{name} = {value!r}: must be finite and >= 0')

    @classmethod
    def from_robot(cls, robot: RobotParams, period: float | None = None) -> YawModel:
        """The model of this robot: m22, f, I2w, n_t from
        :func:`~unicycle_model.lateral.lateral_coefficients` (eq 4.85) and dT from
        ``robot.sensors.sample_rate``.

        :param robot: physical parameters (``config/robot.yaml``).
        :param period: sample period [s]; ``None``: 1/``robot.sensors.sample_rate``.
        """
        c = lateral_coefficients(robot)
        dt = 1.0 / robot.sensors.sample_rate if period is None else period
        return cls(inertia=c.m22, viscous=c.f, wheel_spin_inertia=c.i2w,
                   gear_ratio=c.n_t, period=dt)

    def acceleration(self, yaw_rate: float, roll_rate: float, wheel_speed: float,
                     gamma: float, friction: float = 0.0) -> float:
        """Yaw acceleration from eq 3.8 [rad/s^2].

        :param yaw_rate: psidot [rad/s].
        :param roll_rate: phidot [rad/s].
        :param wheel_speed: Omega [rad/s].
        :param gamma: yaw-motor command Gamma [N*m, motor shaft].
        :param friction: F [N*m, yaw axis] (0: the reference model, eq 3.11).
        """
        return ((-friction + self.gear_ratio * gamma - self.viscous * yaw_rate
                 - self.wheel_spin_inertia * wheel_speed * roll_rate) / self.inertia)

    def predict(self, yaw_rate: float, roll_rate: float, wheel_speed: float,
                gamma: float, friction: float = 0.0) -> float:
        """Yaw rate one sample later, ``psidot + psiddot dT`` (eq 3.10; eq 3.11 with
        ``friction = 0``) [rad/s].  Arguments as :meth:`acceleration`.
        """
        return yaw_rate + self.acceleration(yaw_rate, roll_rate, wheel_speed, gamma,
                                            friction) * self.period

    def friction_from_residual(self, predicted: float, measured: float) -> float:
        """Constant friction over one sample from the yaw-rate residual (eq 3.12)
        [N*m, yaw axis]: ``(I3f + I3w) (predicted - measured) / dT``.

        :param predicted: (psidot_{k+1})_des of eq 3.11 [rad/s].
        :param measured: psidot_{k+1} measured [rad/s].
        """
        return self.inertia * (predicted - measured) / self.period


def friction_teacher(model: YawModel, yaw_rate: float, roll_rate: float,
                     wheel_speed: float, gamma: float, next_yaw_rate: float) -> float:
    """The eq 3.12 friction estimate for sample k, available at k+1 [N*m, yaw axis].

    :param model: the yaw model.
    :param yaw_rate: psidot_k measured [rad/s].
    :param roll_rate: phidot_k measured [rad/s].
    :param wheel_speed: Omega_k measured [rad/s].
    :param gamma: command applied over the sample [N*m, motor shaft] (see module doc).
    :param next_yaw_rate: psidot_{k+1} measured [rad/s].
    :returns: F_k; NaN when any input is not finite.
    """
    predicted = model.predict(yaw_rate, roll_rate, wheel_speed, gamma)
    value = model.friction_from_residual(predicted, next_yaw_rate)
    return value if math.isfinite(value) else math.nan


class YawReferenceModel:
    """The yaw reference model of eq 3.11 propagated by Euler, reset every z samples
    (eq 3.97).

    Each :meth:`step` takes the sample k measurement and the command applied over it and
    returns the reference yaw rate for k+1.  The state the model propagates from is the
    measured yaw rate when a reset is due (every ``reset_every`` samples; z = 1: every
    sample, so the reference follows the measurement and the tracking error covers one
    sample only), else its own previous reference.  ``reset_every = 0`` never resets
    after the first sample (error propagated forever, fig 3.12).

    :param model: the yaw model.
    :param reset_every: z [samples] >= 0 (eq 3.97; 1 in the thesis).
    :raises ValueError: when ``reset_every`` is negative.
    """

    def __init__(self, model: YawModel, reset_every: int = 1) -> None:
        if reset_every < 0:
            raise ValueError(f'reset_every (z of eq 3.97) = {reset_every!r}: must be >= 0 '
                             '(0: never reset)')
        self.model = model
        self.reset_every = int(reset_every)
        self._reference = math.nan
        self._count = 0

    @property
    def reference(self) -> float:
        """The reference yaw rate predicted for the coming sample [rad/s] (NaN before
        the first step)."""
        return self._reference

    def reset(self) -> None:
        """Forget the propagated reference (the next step starts from the measurement)."""
        self._reference = math.nan
        self._count = 0

    def tracking_error(self, yaw_rate: float) -> float:
        """Measured minus reference yaw rate ``e = psidot - psidot_ref`` [rad/s] at the
        sample the last :meth:`step` predicted (NaN before the first step).

        :param yaw_rate: measured psidot at that sample [rad/s].
        """
        return yaw_rate - self._reference

    def step(self, yaw_rate: float, roll_rate: float, wheel_speed: float,
             gamma: float) -> float:
        """Propagate one sample (eq 3.11 with eq 3.97's reset).

        :param yaw_rate: measured psidot_k [rad/s].
        :param roll_rate: measured phidot_k [rad/s].
        :param wheel_speed: measured Omega_k [rad/s].
        :param gamma: command applied over the sample [N*m, motor shaft].
        :returns: the reference psidot_{k+1} [rad/s].
        """
        z = self.reset_every
        if math.isnan(self._reference) or (z > 0 and self._count % z == 0):
            start = yaw_rate
        else:
            start = self._reference
        self._count += 1
        self._reference = self.model.predict(start, roll_rate, wheel_speed, gamma)
        return self._reference


class FrictionTeacher:
    """Stateful eq 3.12: the friction over the previous sample from each new sample.

    :param model: the yaw model.
    """

    def __init__(self, model: YawModel) -> None:
        self.model = model
        self._predicted = math.nan

    def reset(self) -> None:
        """Forget the previous sample."""
        self._predicted = math.nan

    def update(self, yaw_rate: float, roll_rate: float, wheel_speed: float,
               gamma: float) -> float:
        """Give sample k and the command applied over it; get F_{k-1} [N*m, yaw axis].

        :param yaw_rate: measured psidot_k [rad/s].
        :param roll_rate: measured phidot_k [rad/s].
        :param wheel_speed: measured Omega_k [rad/s].
        :param gamma: command applied from t_k to t_{k+1} [N*m, motor shaft].
        :returns: the eq 3.12 friction over sample k-1; NaN on the first sample, after
            :meth:`reset`, or when this or the previous sample was not finite (a
            non-finite sample is refused: the next one yields NaN too, then it recovers).
        """
        predicted = self._predicted
        value = (self.model.friction_from_residual(predicted, yaw_rate)
                 if math.isfinite(predicted) and math.isfinite(yaw_rate) else math.nan)
        if not math.isfinite(value):
            value = math.nan
        nxt = self.model.predict(yaw_rate, roll_rate, wheel_speed, gamma)
        self._predicted = nxt if math.isfinite(nxt) else math.nan
        return value
