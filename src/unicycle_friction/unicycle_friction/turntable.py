"""Turntable drive-train cancellation (fig 3.6-3.7): the fixed model under every yaw law.

The yaw motor drives the turntable (the reaction mass) through a 25:1 spur-gear train
whose friction is "essentially stiction plus a small viscous friction" (fig 3.7): a
break-away torque D (the +-2.5 N*m dead band of fig 3.6) while the turntable is stuck to
the frame, a sliding level c_t and a viscous term b*etadot while it turns.  While it is
stuck the motor torque is internal and nothing reaches the frame; while it slides the
frame receives ``n_t Gamma + c_t sgn(etadot) + b etadot`` (the friction on the turntable
is ``-c_t sgn(etadot) - b etadot``, its reaction acts on the frame; etadot = turntable
speed relative to the frame, :mod:`unicycle_model.conventions`).  The cancellation is
``Gamma = Gamma_a + F_t/n_t`` (fig 3.7 caption, eq 3.70) with

* stuck (``|etadot| <= stick_speed``): ``F_t = D sgn(Gamma_a)`` -- break the dead band in
  the direction the law asks for (a dead-zone inverse; a zero command stays zero);
* sliding: ``F_t = -(c_t sgn(etadot) + b etadot)`` -- so the frame receives
  ``n_t Gamma_a``.

Gamma_a is the yaw law's command [N*m, motor shaft]; F_t [N*m at the turntable axis].  D,
c_t and b are ``robot.turntable_friction.deadband``, ``robot.turntable_friction.coulomb``
and ``robot.drive.turntable_joint_damping`` (:meth:`TurntableModel.from_robot`, no
copies); the asymmetric stall torques and the gear high spot of fig 3.6 are not modelled
(the thesis's cancellation is fixed too; the MRAC with turntable dynamics, eq 3.70-3.88,
adapts the sliding level instead).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.friction_laws import sgn
from unicycle_model.params import RobotParams

__all__ = ['TurntableModel']


@dataclass(frozen=True, slots=True)
class TurntableModel:
    """Fixed drive-train friction model of fig 3.7.

    :param deadband: break-away torque D [N*m, turntable axis] (2.5, fig 3.6).
    :param coulomb: sliding level c_t [N*m, turntable axis].
    :param viscous: viscous coefficient b [N*m*s/rad, turntable axis].
    :param stick_speed: |turntable speed| at or below which the turntable is taken as
        stuck [rad/s] (above the tachometer noise).
    :raises ValueError: on a negative or non-finite value.
    """

    deadband: float
    coulomb: float
    viscous: float
    stick_speed: float

    def __post_init__(self) -> None:
        for name in ('deadband', 'coulomb', 'viscous', 'stick_speed'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f'TurntableModel.{name} = {value!r}: must be finite and >= 0')

    @classmethod
    def from_robot(cls, robot: RobotParams, stick_speed: float) -> TurntableModel:
        """The model from ``robot.turntable_friction`` and ``robot.drive``.

        :param robot: physical parameters (``config/robot.yaml``).
        :param stick_speed: ``friction.turntable_stick_speed`` [rad/s].
        """
        return cls(deadband=robot.turntable_friction.deadband,
                   coulomb=robot.turntable_friction.coulomb,
                   viscous=robot.drive.turntable_joint_damping, stick_speed=stick_speed)

    def stuck(self, turntable_speed: float) -> bool:
        """The turntable is taken as stuck to the frame.

        :param turntable_speed: measured etadot [rad/s].
        """
        return abs(turntable_speed) <= self.stick_speed

    def torque(self, gamma_a: float, turntable_speed: float, *,
               sliding_level: float | None = None, breakaway: bool = True) -> float:
        """Cancellation torque F_t [N*m, turntable axis]; add ``F_t/n_t`` to Gamma_a.

        :param gamma_a: the law's command [N*m, motor shaft].
        :param turntable_speed: measured etadot [rad/s].
        :param sliding_level: c_t to use [N*m] (``None``: :attr:`coulomb`; the MRAC with
            turntable dynamics passes its estimate, eq 3.87).
        :param breakaway: cancel the dead band while stuck (``False``: only the sliding
            and viscous terms).
        """
        if self.stuck(turntable_speed):
            return self.deadband * sgn(gamma_a) if breakaway else 0.0
        level = self.coulomb if sliding_level is None else sliding_level
        return -(level * sgn(turntable_speed) + self.viscous * turntable_speed)
