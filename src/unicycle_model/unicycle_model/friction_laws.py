"""Yaw friction laws of chapters 2 and 3, shared by the plant's truth and the compensators.

Pure functions, no state.  The plant (:mod:`unicycle_plant.friction`) builds its tire and
turntable friction from them; the compensators (:mod:`unicycle_friction`) build their
cancellation terms and MRAC regressors (the "friction distribution matrix" L = dF/dxi of
eq 3.54) from the same functions, so truth and model cannot drift apart silently.

Units and signs
---------------
* Torques are [N*m] **about the vertical (yaw) axis**, at the tire-floor contact or at
  the turntable, the axis of the yaw equation eq 3.8
  ``-F(psidot, Omega) + n_t Gamma = f psidot + I2w Omega phidot + I3 psiddot``.  The one
  exception is :func:`baseline_command`, whose result is [N*m at the yaw motor shaft]:
  a yaw-axis torque divided by n_t = 25 (eq 2.14).
* ``F`` is the friction *model* of the thesis: it has the sign of the motion and enters
  eq 3.8 with a minus sign; the torque the friction exerts on the moving body is ``-F``.
* Speeds [rad/s]: wheel speed Omega (relative to the frame), yaw rate psidot; angles [rad].
* ``sgn(0) = 0`` (:func:`sgn`), so a law at rest (or a zero command) gives exactly 0.

Laws: Coulomb ``c sgn(v)`` (eq 3.98, 3.107, 3.110), its inverse-speed level ``k/|Omega|``
(eq 3.124 nominal ``5.5/Omega``; the plant's tire share ``min(c_max, k/|Omega|)`` and the
lumped tire + drive-train split ``k/|Omega| + c_t``), the baseline cancellation (eq 2.14),
the Papadopoulos tire (eq 3.1-3.7, with 3.108-3.109 relating it to Coulomb), and the
turntable drive train's stall torques and gear high spot (fig 3.6-3.7).  The floating-point
operations and their order are part of the contract: the plant's bags are reproduced bit
for bit (see ``src/unicycle_plant/README.md``).
"""

from __future__ import annotations

import math

__all__ = [
    'BASELINE_C', 'BASELINE_OMEGA', 'NOMINAL_COEFFICIENT', 'STALL_COMMAND',
    'STALL_WITH_AT_10', 'STALL_AGAINST_AT_10',
    'sgn', 'coulomb', 'coulomb_regressor', 'baseline_command',
    'inverse_speed_level', 'nominal_friction', 'capped_inverse_speed_level',
    'lumped_sliding_level',
    'footprint_time', 'sideslip_samples', 'sideslip_estimate', 'papadopoulos',
    'papadopoulos_regressor', 'plateau',
    'stall_level', 'high_spot_factor',
]

#: Baseline Coulomb compensation level C [N*m, yaw axis] (eq 2.14), tuned at
#: :data:`BASELINE_OMEGA` on the tiled laboratory floor at 55 psi (ch 2).  The running
#: value is ``friction.baseline_c`` (config/friction.yaml); this is the thesis's number.
BASELINE_C = 1.25
#: Wheel speed at which eq 2.14 was tuned [rad/s] (ch 2).
BASELINE_OMEGA = 4.0
#: Coefficient of the nominal friction parameter xi_nom(Omega) = 5.5/Omega [N*m*rad/s]
#: (eq 3.124, curve fit of the MRAC estimates of fig 3.17, tiled floor).
NOMINAL_COEFFICIENT = 5.5
#: Commanded turntable torque at which fig 3.6 quotes the stall torques [N*m, turntable].
STALL_COMMAND = 10.0
#: Fig 3.6 at a 10 N*m commanded turntable torque: friction when the motion is along the
#: motor torque (10 - 8.75) and against it (13 - 10) [N*m, turntable axis].
STALL_WITH_AT_10 = 10.0 - 8.75
STALL_AGAINST_AT_10 = 13.0 - 10.0


def sgn(x: float) -> float:
    """Signum with ``sgn(0) = 0`` (eq 2.14, 3.107); NaN stays NaN.

    :param x: any value.
    :returns: 1.0, -1.0, 0.0 (for +-0.0) or NaN.
    """
    if x > 0.0:
        return 1.0
    if x < 0.0:
        return -1.0
    return 0.0 if x == 0.0 else math.nan


def coulomb(level: float, velocity: float) -> float:
    """Coulomb friction model ``F = c sgn(v)`` (eq 3.98, 3.107, 3.110).

    :param level: Coulomb level c [N*m, yaw axis]; an estimate c-hat may be of either sign
        (eq 3.112 before the bound c-hat >= 0 of fig 3.14).
    :param velocity: slip velocity v [rad/s] (yaw rate for the tire, turntable speed
        relative to the frame for the drive train), or any signal whose sign is used
        (eq 2.14 uses the linear command).
    :returns: F [N*m], the sign of the motion; the torque on the body is ``-F``.
    """
    return level * sgn(velocity)


def coulomb_regressor(velocity: float) -> float:
    """Regressor of the Coulomb model, ``dF/dc = sgn(v)`` (eq 3.55 first entry, 3.112).

    :param velocity: slip velocity [rad/s].
    :returns: sgn(v) [1].
    """
    return sgn(velocity)


def baseline_command(gamma_gs: float, level: float, gear_ratio: float) -> tuple[float, float]:
    """Baseline friction compensation ``Gamma = Gamma_gs + (C/n_t) sgn(Gamma_gs)`` (eq 2.14).

    The friction is assumed to oppose the linear command (ch 3 introduction), so the
    Coulomb law is applied to the sign of ``gamma_gs``; a zero command stays zero.

    :param gamma_gs: gain-scheduled command [N*m, yaw motor shaft] (eq 2.15).
    :param level: C [N*m, yaw axis] (:data:`BASELINE_C` in the thesis).
    :param gear_ratio: n_t, yaw motor to turntable [1] (25).
    :returns: ``(Gamma [N*m, motor shaft] before saturation, C sgn(Gamma_gs) [N*m, yaw
        axis])``.
    """
    estimate = coulomb(level, gamma_gs)
    return gamma_gs + estimate / gear_ratio, estimate


def inverse_speed_level(coefficient: float, wheel_speed: float) -> float:
    """Coulomb level falling as the inverse of wheel speed, ``k/|Omega|`` [N*m].

    The form of eq 3.124 ("as predicted by [Papadopoulos], the friction parameter ...
    depends on the inverse of wheelspeed").

    :param coefficient: k [N*m*rad/s].
    :param wheel_speed: Omega [rad/s], nonzero.
    :raises ValueError: at Omega = 0, where the law has no value (eq 3.124: Omega != 0).
    """
    speed = abs(wheel_speed)
    if speed == 0.0:
        raise ValueError(f'inverse_speed_level: wheel_speed = {wheel_speed!r}; the law '
                         'k/|Omega| needs Omega != 0 (eq 3.124)')
    return coefficient / speed


def nominal_friction(wheel_speed: float, coefficient: float = NOMINAL_COEFFICIENT) -> float:
    """Nominal friction parameter ``xi_nom(Omega) = 5.5/Omega`` [N*m] (eq 3.124).

    The lumped Coulomb level c of eq 3.107 (tire plus drive train) that the MRAC with the
    nominal-plus-deviation update (eq 3.120-3.123) starts from at each operating point.

    :param wheel_speed: Omega [rad/s], nonzero.
    :param coefficient: fit coefficient [N*m*rad/s] (:data:`NOMINAL_COEFFICIENT`).
    """
    return inverse_speed_level(coefficient, wheel_speed)


def capped_inverse_speed_level(coefficient: float, maximum: float, wheel_speed: float,
                               scale: float = 1.0) -> float:
    """The plant's tire Coulomb level ``scale * min(c_max, k/|Omega|)`` [N*m, at the tire].

    The tire's share of the eq 3.124 law, capped at the pivot friction of a tire at rest
    so that the level stays finite as Omega -> 0.  Continuous in Omega (the two branches
    meet at ``|Omega| = k/c_max``), even in Omega.  Evaluated as ``scale * k / |Omega|``
    or ``scale * c_max``, in this order.

    :param coefficient: k [N*m*rad/s] (``robot.tire.coulomb_coefficient``).
    :param maximum: c_max [N*m] (``robot.tire.coulomb_max``).
    :param wheel_speed: Omega [rad/s], any value.
    :param scale: surface x tire-pressure factor [1] (1: tile, 55 psi).
    """
    speed = abs(wheel_speed)
    if speed * maximum > coefficient:
        return scale * coefficient / speed
    return scale * maximum


def lumped_sliding_level(tire_coefficient: float, turntable_coulomb: float,
                         wheel_speed: float) -> float:
    """Lumped sliding friction opposing the yaw torque, tire + drive train [N*m, yaw axis].

    ``k/|Omega| + c_t``: what the MRAC estimate of eq 3.107/3.112 sees (fig 3.17), to be
    compared with the nominal ``5.5/Omega`` (eq 3.124) and, at Omega = 4 rad/s, with the
    baseline C = 1.25 N*m (eq 2.14).  config/robot.yaml splits it as 4.3/Omega + 0.35.

    :param tire_coefficient: k [N*m*rad/s] (``robot.tire.coulomb_coefficient``).
    :param turntable_coulomb: drive-train sliding level c_t [N*m, turntable axis]
        (``robot.turntable_friction.coulomb``).
    :param wheel_speed: Omega [rad/s], nonzero.
    """
    return inverse_speed_level(tire_coefficient, wheel_speed) + turntable_coulomb


def footprint_time(footprint: float, wheel_speed: float, radius: float) -> float:
    """Contact time of a tread block ``t1 = l_fp/(Omega R)`` [s] (eq 3.3).

    :param footprint: effective (non-sliding) footprint length l_fp [m].
    :param wheel_speed: Omega [rad/s], > 0 (callers floor |Omega|).
    :param radius: wheel radius R [m].
    """
    return footprint / (wheel_speed * radius)


def sideslip_samples(contact_time: float, period: float) -> int:
    """Samples in the sideslip estimate ``n = max(1, floor(t1/dT))`` (eq 3.6).

    :param contact_time: t1 [s] (:func:`footprint_time`).
    :param period: controller sample period dT [s].
    """
    return max(1, math.floor(contact_time / period))


def sideslip_estimate(heading: float, past_heading: float) -> float:
    """Sideslip ``alpha = psi(t) - psi(t - t1)`` [rad] (eq 3.4; eq 3.5 at samples).

    :param heading: psi(t) [rad].
    :param past_heading: psi(t - t1) [rad] (psi(k - n) in eq 3.5).
    """
    return heading - past_heading


def papadopoulos(sideslip_coefficient: float, scrub_coefficient: float, sideslip: float,
                 yaw_rate: float, wheel_speed: float) -> float:
    """Papadopoulos tire model in its linear range ``F = K1 alpha + K2 psidot/Omega``
    [N*m, at the tire] (eq 3.7; eq 3.1 with the camber term dropped, kappa of eq 3.2).

    For small yaw rates it plays the role of ``c sgn(psidot)`` (eq 3.108-3.109).  Outside
    the linear range the friction is Coulomb: clip with :func:`plateau` (eq 3.1).

    :param sideslip_coefficient: K1 [N*m/rad].
    :param scrub_coefficient: K2 [N*m].
    :param sideslip: alpha [rad] (:func:`sideslip_estimate`).
    :param yaw_rate: psidot [rad/s] (footprint yaw rate = frame yaw rate).
    :param wheel_speed: Omega [rad/s], > 0 (callers floor |Omega|).
    :returns: F [N*m], the sign of the motion.
    """
    return sideslip_coefficient * sideslip + scrub_coefficient * yaw_rate / wheel_speed


def papadopoulos_regressor(sideslip: float, yaw_rate: float,
                           wheel_speed: float) -> tuple[float, float]:
    """Regressor of :func:`papadopoulos`, ``(dF/dK1, dF/dK2) = (alpha, psidot/Omega)``
    (eq 3.66-3.69, whose K2 absorbs the 1/Omega).

    :returns: ``(alpha [rad], psidot/Omega [1])``.
    """
    return sideslip, yaw_rate / wheel_speed


def plateau(torque: float, level: float) -> float:
    """Clip a torque to the Coulomb plateau ``|F| <= c`` (eq 3.1, "otherwise Coulomb").

    Odd in ``torque``; the identity inside ``[-c, c]``.

    :param torque: friction torque or model value [N*m].
    :param level: plateau c >= 0 [N*m].
    """
    return level if torque > level else (-level if torque < -level else torque)


def stall_level(deadband: float, load: float, along: bool) -> float:
    """Break-away level of the turntable drive train under load (fig 3.6) [N*m, turntable].

    Linear from the dead band D at zero command to the fig 3.6 point at a 10 N*m command:
    ``D + (1.25 - D) load`` when the (impending) motion is along the motor torque (the
    stall torque 8.75 N*m in the command's direction), ``D + (3.0 - D) load`` against it
    (13 N*m); clipped at 0.

    :param deadband: D [N*m, turntable axis] (2.5 N*m, fig 3.6).
    :param load: |motor torque at the turntable| / 10 N*m [1].
    :param along: the motion is in the direction of the motor torque.
    """
    if along:
        level = deadband + (STALL_WITH_AT_10 - deadband) * load
    else:
        level = deadband + (STALL_AGAINST_AT_10 - deadband) * load
    return max(0.0, level)


def high_spot_factor(angle: float, spot: float, depth: float, width: float) -> float:
    """Gear high-spot factor on every drive-train level (ch 3, fig 3.6) [1].

    ``1 - depth (1 - exp(-d^2/(2 w^2)))`` with d the wrapped angle from the high spot:
    1 at the high spot (where fig 3.6 was measured), ``1 - depth`` far from it; even in d,
    period 2 pi.

    :param angle: turntable angle [rad].
    :param spot: high-spot angle [rad].
    :param depth: depth in [0, 1) [1].
    :param width: Gaussian sigma w [rad].
    """
    d = math.remainder(angle - spot, 2.0 * math.pi)
    return 1.0 - depth * (1.0 - math.exp(-0.5 * (d / width) ** 2))
