"""Reference models of the full-lateral and turntable MRAC (eq 3.48-3.69, 3.71-3.88).

Both are discretized by Euler over one sample dT (as eq 3.10) and reset to the measured
state every z samples (eq 3.97; z = 0: never reset after the first sample).  The
yaw-only model (eq 3.8, 3.11) is :class:`unicycle_friction.yaw_model.YawReferenceModel`.

* :class:`LateralReferenceModel` -- eq 3.48 ``xdot_m = A(Omega) x_m + B Gamma_gs`` with
  ``x = [roll rate, roll, yaw rate]`` and A(Omega), B of eq 4.84-4.85 from
  :func:`unicycle_model.lateral.lateral_coefficients` (the thesis's five-state vector
  adds heading and its integral, which friction does not touch and which no sensor
  measures).  Deviation: eq 3.49 closes the model's loop with the gain-scheduled law
  ``Gamma_gs = -G(Omega)(x_m - x_ref)``; the compensator does not know G, so the model
  is driven by the Gamma_gs the controller sent.  With the reset every sample (z = 1, the
  thesis's implementation) x_m(k) = x_p(k) and the two are the same.
* :class:`TurntableReferenceModel` -- eq 3.71: frame
  ``(I3f + I3w) psiddot_m + I2w Omega phidot = -f psidot_m + f_eta etadot_m + n_t Gamma_gs``
  and turntable ``I3t (etaddot_m + psiddot_m) = -f_eta etadot_m - n_t Gamma_a``, with
  Gamma_a the tire-compensated command (eq 3.71b's ``- n_t Gamma_gs - F_hat_f``: the
  turntable receives the reaction of the whole command but the drive-train cancellation).
  I3f + I3w = frame yaw + wheel diametral inertia, I3t = turntable spin inertia,
  f_eta = ``robot.drive.turntable_joint_damping``; the yaw-motor rotor's inertia is left
  out, as in the thesis (0.85 %, :mod:`unicycle_model.lateral`).
"""

from __future__ import annotations

from unicycle_model.lateral import lateral_coefficients
from unicycle_model.params import RobotParams

__all__ = ['LateralReferenceModel', 'TurntableReferenceModel']


def _check_z(reset_every: int) -> int:
    if reset_every < 0:
        raise ValueError(f'reset_every (z of eq 3.97) = {reset_every!r}: must be >= 0 '
                         '(0: never reset)')
    return int(reset_every)


class LateralReferenceModel:
    """Eq 3.48 (open-loop form, module doc) by Euler with eq 3.97's reset.

    :param robot: physical parameters.
    :param period: sample period dT [s].
    :param reset_every: z [samples] >= 0.
    """

    def __init__(self, robot: RobotParams, period: float, reset_every: int = 1) -> None:
        c = lateral_coefficients(robot)
        self._k1g_m11 = c.k1g / c.m11
        self._k2_m11 = c.k2 / c.m11
        self._i2w_m22 = c.i2w / c.m22
        self._f_m22 = c.f / c.m22
        #: B3 = n_t/m22 [rad/s^2 per N*m motor shaft] (eq 4.85/4.100)
        self.b3 = c.n_t / c.m22
        self.period = float(period)
        self.reset_every = _check_z(reset_every)
        self._ref: tuple[float, float, float] | None = None
        self._count = 0

    @property
    def reference(self) -> tuple[float, float, float] | None:
        """Reference ``[roll rate, roll, yaw rate]`` predicted for the coming sample."""
        return self._ref

    def reset(self) -> None:
        """Forget the propagated state."""
        self._ref = None
        self._count = 0

    def derivative(self, x: tuple[float, float, float], omega: float,
                   gamma_gs: float) -> tuple[float, float, float]:
        """``A(Omega) x + B Gamma_gs`` (eq 4.84-4.85) [rad/s^2, rad/s, rad/s^2]."""
        p, r, y = x
        return (self._k1g_m11 * r + self._k2_m11 * omega * y,
                p,
                -self._i2w_m22 * omega * p - self._f_m22 * y + self.b3 * gamma_gs)

    def step(self, x_meas: tuple[float, float, float], omega: float,
             gamma_gs: float) -> tuple[float, float, float]:
        """Propagate one sample from the measurement (reset due) or the own state.

        :param x_meas: measured ``[roll rate, roll, yaw rate]`` at t_k.
        :param omega: wheel speed [rad/s].
        :param gamma_gs: gain-scheduled command [N*m, motor shaft].
        :returns: the reference state at t_{k+1}.
        """
        z = self.reset_every
        start = x_meas if self._ref is None or (z > 0 and self._count % z == 0) else self._ref
        self._count += 1
        d = self.derivative(start, omega, gamma_gs)
        dt = self.period
        self._ref = (start[0] + d[0] * dt, start[1] + d[1] * dt, start[2] + d[2] * dt)
        return self._ref


class TurntableReferenceModel:
    """Eq 3.71 (module doc) by Euler with eq 3.97's reset.

    :param robot: physical parameters.
    :param period: sample period dT [s].
    :param reset_every: z [samples] >= 0.
    """

    def __init__(self, robot: RobotParams, period: float, reset_every: int = 1) -> None:
        c = lateral_coefficients(robot)
        #: I3f + I3w [kg*m^2] (0.181): with the turntable speed a state of the model the
        #: frame's inertia is frame + wheel; the reflected rotor (the 0.0088 kg*m^2 that
        #: makes m22 = 0.1898 of the yaw-only model) belongs to the turntable joint and is
        #: left out as in the thesis (module doc)
        self.frame_inertia = c.frame_inertia
        #: I3t [kg*m^2]
        self.turntable_inertia = robot.turntable.inertia_z
        self._f = c.f
        self._f_eta = robot.drive.turntable_joint_damping
        self._i2w = c.i2w
        self._n_t = c.n_t
        self.period = float(period)
        self.reset_every = _check_z(reset_every)
        self._ref: tuple[float, float] | None = None
        self._count = 0

    @property
    def reference(self) -> tuple[float, float] | None:
        """Reference ``[yaw rate, turntable speed]`` predicted for the coming sample."""
        return self._ref

    def reset(self) -> None:
        """Forget the propagated state."""
        self._ref = None
        self._count = 0

    def accelerations(self, yaw_rate: float, turntable_speed: float, roll_rate: float,
                      omega: float, gamma_gs: float, gamma_a: float) -> tuple[float, float]:
        """``(psiddot_m, etaddot_m)`` of eq 3.71 [rad/s^2]."""
        psidd = ((self._n_t * gamma_gs - self._f * yaw_rate + self._f_eta * turntable_speed
                  - self._i2w * omega * roll_rate) / self.frame_inertia)
        etadd = ((-self._f_eta * turntable_speed - self._n_t * gamma_a)
                 / self.turntable_inertia - psidd)
        return psidd, etadd

    def step(self, yaw_rate: float, turntable_speed: float, roll_rate: float, omega: float,
             gamma_gs: float, gamma_a: float) -> tuple[float, float]:
        """Propagate one sample.

        :param yaw_rate: measured psidot_k [rad/s].
        :param turntable_speed: measured etadot_k [rad/s].
        :param roll_rate: measured phidot_k [rad/s].
        :param omega: wheel speed [rad/s].
        :param gamma_gs: gain-scheduled command [N*m, motor shaft].
        :param gamma_a: tire-compensated command [N*m, motor shaft].
        :returns: the reference ``(psidot, etadot)`` at t_{k+1}.
        """
        z = self.reset_every
        if self._ref is None or (z > 0 and self._count % z == 0):
            y, t = yaw_rate, turntable_speed
        else:
            y, t = self._ref
        self._count += 1
        a_y, a_t = self.accelerations(y, t, roll_rate, omega, gamma_gs, gamma_a)
        dt = self.period
        self._ref = (y + a_y * dt, t + a_t * dt)
        return self._ref
