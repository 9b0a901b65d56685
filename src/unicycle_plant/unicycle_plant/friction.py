"""Stick-slip friction of the yaw axis: tire on floor, turntable drive train (chapter 3).

Two frictional contacts act on the yaw axis.  Their laws are the shared ones of
:mod:`unicycle_model.friction_laws` (the compensators use the same functions); this module
adds the stick-slip mode logic.  Torques [N*m] about +z: the tire torque acts on the frame
at the tire-floor contact, the drive-train torque on the turntable at the turntable axis
(the frame receives the opposite); a sliding friction torque is ``-level * sgn(slip
velocity)`` (eq 3.107 ``F = c sgn(v)`` entering eq 3.8 as ``-F``).

* **Tire, Coulomb with stiction** (``plant.tire_model: coulomb``, eq 3.107-3.109):
  sliding level ``c(Omega) = scale * min(coulomb_max, coulomb_coefficient/|Omega|)``, the
  tire's share of the lumped ``5.5/Omega`` of eq 3.124 (the drive train's sliding level is
  the rest, config/robot.yaml); break-away ``stiction_ratio * c(Omega)``.  ``Omega`` is the
  wheel speed relative to the frame; ``scale`` the surface x tire-pressure factor
  (:mod:`unicycle_plant.surfaces`, set by the plant every sub-step).
* **Tire, Papadopoulos** (``plant.tire_model: papadopoulos``, eq 3.1-3.7): torque on the
  frame ``-scale (K1 alpha + K2 psidot/Omega')`` with ``alpha = psi(t) - psi(t - t1)``,
  ``t1 = l_fp/(Omega' r_w)``, ``Omega' = max(|Omega|, papadopoulos_min_speed)``, clipped at
  the Coulomb plateau ``c(Omega)`` above; smooth (never sticks); heading history at the
  sub-step with linear interpolation.
* **Turntable drive train** (fig 3.6-3.7): break-away ``deadband`` (2.5 N*m), sliding
  ``coulomb``; optional asymmetric stall torques (``plant.turntable_stall_model:
  asymmetric``: 8.75 N*m with / 13 N*m against a 10 N*m command, fig 3.6) and gear high
  spot (``plant.turntable_high_spot_depth``).  The viscous term of fig 3.7 is a linear
  term of the rigid-body dynamics.  While stuck the turntable turns with the frame and
  the motor torque is internal.
* **External yaw torque** (pushes, :mod:`unicycle_plant.disturbances`) enters the tire
  channel: a sliding tire passes ``friction + external``, a stuck tire holds
  ``hold - external``.

Method: Karnopp-style switched model with exact sticking at the fixed sub-step.  A stuck
contact's slip velocity is held at exactly zero by the dynamics (a constraint) with the
hold torque the dynamics compute; it breaks away when that exceeds break-away.  A sliding
contact whose slip velocity reaches zero inside a sub-step is caught there and sticks
unless its hold torque exceeds break-away.  With break-away >= sliding there is no
chatter.  Readings of the figures, default values and their derivations:
``docs/thesis.md#chapter-3-friction-and-its-compensation``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from unicycle_model.friction_laws import (
    STALL_COMMAND,
    capped_inverse_speed_level,
    coulomb,
    footprint_time,
    high_spot_factor,
    papadopoulos,
    plateau,
    sideslip_estimate,
    stall_level,
)
from unicycle_model.params import TireFrictionParams, TurntableFrictionParams
from unicycle_model.paramset import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .dynamics import RigidBodyDynamics

__all__ = ['TireYawFriction', 'TurntableDriveFriction', 'StickSlipContact', 'YawAxisFriction',
           'PapadopoulosTire']


class TireYawFriction:
    """Levels of the tire-floor yaw friction (Coulomb with stiction, ch 3).

    :param tire: ``robot.tire`` (one surface preset).
    """

    __slots__ = ('coefficient', 'maximum', 'stiction_ratio', 'scale')

    def __init__(self, tire: TireFrictionParams, scale: float = 1.0) -> None:
        self.coefficient = tire.coulomb_coefficient
        self.maximum = tire.coulomb_max
        self.stiction_ratio = tire.stiction_ratio
        #: surface x tire-pressure factor on both levels [1] (1: tile, 55 psi)
        self.scale = float(scale)

    def sliding_level(self, wheel_speed: float) -> float:
        """Coulomb level ``scale * min(coulomb_max, coulomb_coefficient/|Omega|)`` [N*m]
        (eq 3.124 split).

        :param wheel_speed: wheel speed Omega relative to the frame [rad/s].
        """
        return capped_inverse_speed_level(self.coefficient, self.maximum, wheel_speed,
                                          self.scale)

    def breakaway_level(self, wheel_speed: float) -> float:
        """Break-away (stiction) torque ``stiction_ratio * c(Omega)`` [N*m]."""
        return self.stiction_ratio * self.sliding_level(wheel_speed)


class TurntableDriveFriction:
    """Levels of the turntable drive-train friction at the turntable axis (fig 3.6-3.7).

    :param friction: ``robot.turntable_friction``.
    :raises ParameterError: when the sliding level exceeds the break-away (dead band).
    """

    __slots__ = ('breakaway', 'sliding', 'asymmetric', 'gear_ratio', 'depth', 'spot', 'width',
                 'angle_dependent')

    def __init__(self, friction: TurntableFrictionParams, *, asymmetric: bool = False,
                 gear_ratio: float = 25.0, high_spot_depth: float = 0.0,
                 high_spot_angle: float = 0.0, high_spot_width: float = 0.5) -> None:
        if friction.coulomb > friction.deadband:
            raise ParameterError(
                f'robot.turntable_friction.coulomb = {friction.coulomb!r} exceeds '
                f'robot.turntable_friction.deadband = {friction.deadband!r}: the sliding '
                f'level must not exceed the break-away torque (allowed [0, deadband] N*m)')
        if not 0.0 <= high_spot_depth < 1.0:
            raise ParameterError(f'plant.turntable_high_spot_depth = {high_spot_depth!r} is '
                                 'out of range [0, 1)')
        self.breakaway = friction.deadband
        self.sliding = friction.coulomb
        self.asymmetric = bool(asymmetric)
        self.gear_ratio = float(gear_ratio)
        self.depth = float(high_spot_depth)
        self.spot = float(high_spot_angle)
        self.width = float(high_spot_width)
        self.angle_dependent = self.depth > 0.0

    def angle_factor(self, angle: float) -> float:
        """High-spot factor on every drive-train level at turntable angle ``angle`` [rad]:
        1 at the high spot, ``1 - depth`` far from it."""
        if not self.angle_dependent:
            return 1.0
        return high_spot_factor(angle, self.spot, self.depth, self.width)

    def load_factor(self, direction: float, motor_torque: float) -> float:
        """Fig 3.6 factor ``F/D`` for a (impending) motion ``direction`` (+1/-1) under the
        yaw-motor torque ``motor_torque`` [N*m, motor shaft, acting on the frame; the
        turntable receives ``-n_t * motor_torque``]."""
        if not self.asymmetric or self.breakaway <= 0.0:
            return 1.0
        on_turntable = -self.gear_ratio * motor_torque
        load = abs(on_turntable) / STALL_COMMAND
        d = self.breakaway
        # along: moving with the motor torque; else against it (back-driving the motor)
        return stall_level(d, load, direction * on_turntable > 0.0) / d

    def levels(self, direction: float, motor_torque: float,
               angle: float) -> tuple[float, float]:
        """``(sliding, break-away)`` levels [N*m, turntable axis] for a motion direction,
        the yaw-motor torque [N*m, shaft] and the turntable angle [rad]."""
        f = self.load_factor(direction, motor_torque) * self.angle_factor(angle)
        return f * self.sliding, f * self.breakaway

    def sliding_level(self, wheel_speed: float = 0.0) -> float:
        """Sliding friction [N*m, turntable axis] (independent of wheel speed)."""
        return self.sliding

    def breakaway_level(self, wheel_speed: float = 0.0) -> float:
        """Dead band: torque needed to start the turntable [N*m, turntable axis] (fig 3.6)."""
        return self.breakaway


class StickSlipContact:
    """Mode of one stick-slip contact: stuck, or sliding in a direction.

    :param law: friction levels, or ``None`` for a frictionless contact (never sticks).
    """

    __slots__ = ('law', 'stuck', 'direction', 'torque')

    def __init__(self, law: TireYawFriction | TurntableDriveFriction | None) -> None:
        self.law = law
        self.stuck = False
        #: slip direction while sliding (+1.0 / -1.0); meaningful when the velocity is 0
        self.direction = 1.0
        #: friction torque in effect (hold torque when stuck) [N*m, acting on the body]
        self.torque = 0.0

    def reset(self, velocity: float) -> None:
        """Stuck when ``velocity`` is exactly zero (and the contact has friction)."""
        self.stuck = self.law is not None and velocity == 0.0
        self.direction = -1.0 if velocity < 0.0 else 1.0
        self.torque = 0.0


class PapadopoulosTire:
    """Tire yaw friction of Papadopoulos with a Coulomb plateau (eq 3.1-3.7, module doc).

    :param plateau: the Coulomb law giving the plateau c(Omega) and the surface scale.
    :param sideslip: K1 [N*m/rad].
    :param scrub: K2 [N*m].
    :param footprint: effective footprint length l_fp [m] (already pressure-scaled).
    :param radius: wheel radius r_w [m].
    :param min_speed: |Omega| floor [rad/s].
    :param substep: heading-history interval [s] (the plant sub-step).
    """

    __slots__ = ('plateau', 'k1', 'k2', 'footprint', 'radius', 'min_speed', 'h', '_buf',
                 '_n', '_i', 'sideslip')

    def __init__(self, plateau: TireYawFriction, sideslip: float, scrub: float,
                 footprint: float, radius: float, min_speed: float, substep: float) -> None:
        for name, value in (('sideslip_coefficient', sideslip), ('scrub_coefficient', scrub)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ParameterError(f'plant.{name} = {value!r} is out of range [0, inf)')
        if not (footprint > 0.0 and radius > 0.0 and min_speed > 0.0 and substep > 0.0):
            raise ParameterError('Papadopoulos tire: footprint, radius, min_speed and substep '
                                 'must be > 0')
        self.plateau = plateau
        self.k1, self.k2 = float(sideslip), float(scrub)
        self.footprint, self.radius = float(footprint), float(radius)
        self.min_speed, self.h = float(min_speed), float(substep)
        self._n = int(math.ceil(footprint_time(footprint, min_speed, radius) / substep)) + 3
        self._buf = [0.0] * self._n
        self._i = 0
        #: sideslip estimate alpha of the last evaluation [rad]
        self.sideslip = 0.0

    def reset(self, heading: float) -> None:
        """History at rest on ``heading`` [rad] (a run starting in steady straight rolling)."""
        self._buf = [float(heading)] * self._n
        self._i = 0
        self.sideslip = 0.0

    def record(self, heading: float) -> None:
        """Heading [rad] at the start of the next sub-step."""
        self._buf[self._i] = heading
        self._i = (self._i + 1) % self._n

    def delay(self, wheel_speed: float) -> float:
        """t1 = l_fp/(Omega' r_w) [s] (eq 3.3)."""
        return footprint_time(self.footprint, max(abs(wheel_speed), self.min_speed), self.radius)

    def torque(self, yaw_rate: float, wheel_speed: float, heading: float) -> float:
        """Friction torque on the frame about +z [N*m] (eq 3.7, clipped at the plateau).

        :param yaw_rate: frame yaw rate [rad/s].
        :param wheel_speed: Omega [rad/s].
        :param heading: current heading psi [rad].
        """
        w = max(abs(wheel_speed), self.min_speed)
        s = footprint_time(self.footprint, w, self.radius) / self.h
        j = int(s)
        frac = s - j
        buf, n, i = self._buf, self._n, self._i
        a = buf[(i - 1 - j) % n]
        b = buf[(i - 2 - j) % n]
        past = a + frac * (b - a)
        alpha = sideslip_estimate(heading, past)
        self.sideslip = alpha
        law = self.plateau
        f = -law.scale * papadopoulos(self.k1, self.k2, alpha, yaw_rate, w)
        return plateau(f, law.sliding_level(wheel_speed))


class YawAxisFriction:
    """The two coupled contacts of the yaw axis and their mode logic.

    :param tire: tire-floor Coulomb law, ``None`` for no tire friction (tests) or for the
        Papadopoulos tire.
    :param turntable: turntable drive-train law, ``None`` for none (tests).
    :param papadopoulos: the smooth Papadopoulos tire (then ``tire`` must be ``None``).
    """

    __slots__ = ('yaw', 'turntable', 'papadopoulos')

    def __init__(self, tire: TireYawFriction | None,
                 turntable: TurntableDriveFriction | None,
                 papadopoulos: PapadopoulosTire | None = None) -> None:
        if tire is not None and papadopoulos is not None:
            raise ValueError('give either a Coulomb tire or a Papadopoulos tire')
        self.yaw = StickSlipContact(tire)
        self.turntable = StickSlipContact(turntable)
        self.papadopoulos = papadopoulos

    def reset(self, yaw_rate: float, turntable_speed: float) -> None:
        """Modes for a new run: a contact at exactly zero slip velocity starts stuck."""
        self.yaw.reset(yaw_rate)
        self.turntable.reset(turntable_speed)

    def select(self, dynamics: RigidBodyDynamics, turntable_motor_torque: float,
               external_yaw: float = 0.0, turntable_angle: float = 0.0,
               heading: float = 0.0) -> tuple[bool, bool, float, float]:
        """Modes and sliding friction torques for the next integration segment.

        Stuck contacts whose hold torque exceeds break-away are released one at a time
        (largest excess first, the other's hold torque re-evaluated), so the decision is
        deterministic.

        :param dynamics: the rigid body, at the segment start.
        :param turntable_motor_torque: yaw-motor torque at the segment start [N*m, shaft].
        :param external_yaw: external torque on the frame about +z (a push) [N*m].
        :param turntable_angle: turntable angle [rad] (gear high spot).
        :param heading: heading [rad] (Papadopoulos sideslip).
        :returns: ``(yaw_locked, turntable_locked, yaw_torque, turntable_friction)``;
            ``yaw_torque`` is the sliding tire friction plus ``external_yaw`` (0 for a
            locked tire: the dynamics hold it), the turntable friction that of a sliding
            turntable (0 when locked) [N*m, acting on the frame / turntable about +z].
        """
        # Hot path (every sub-step): the same floating-point operations as the laws'
        # methods (``breakaway_level`` is ``stiction_ratio * sliding_level``; a drive train
        # without asymmetric stall or high spot has the factor 1.0, and ``1.0 * level`` is
        # ``level``; the slip directions are exactly +-1.0, so ``coulomb(level, d)`` is
        # ``level * d``), with fewer Python calls (``test_friction.py`` pins the equality).
        yaw, tt = self.yaw, self.turntable
        wheel_speed = dynamics.wheel_speed
        ext = external_yaw
        ylaw = yaw.law
        if ylaw is None:
            sy = by = 0.0
        elif type(ylaw) is TireYawFriction:
            sy = capped_inverse_speed_level(ylaw.coefficient, ylaw.maximum, wheel_speed,
                                            ylaw.scale)
            by = ylaw.stiction_ratio * sy
        else:
            sy = ylaw.sliding_level(wheel_speed)
            by = ylaw.breakaway_level(wheel_speed)
        ttlaw = tt.law
        yaw_stuck, tt_stuck = yaw.stuck, tt.stuck
        if not yaw_stuck:
            v = dynamics.yaw_rate
            if v > 0.0:
                yaw.direction = 1.0
            elif v < 0.0:
                yaw.direction = -1.0
        if not tt_stuck:
            v = dynamics.turntable_speed
            if v > 0.0:
                tt.direction = 1.0
            elif v < 0.0:
                tt.direction = -1.0
        if self.papadopoulos is not None:
            fy = self.papadopoulos.torque(dynamics.yaw_rate, wheel_speed, heading)
        else:
            fy = 0.0 if yaw_stuck else -(sy * yaw.direction)
        plain = False           # drive train with constant levels (factor exactly 1.0)
        plain_breakaway = 0.0
        if isinstance(ttlaw, TurntableDriveFriction):
            if not (ttlaw.angle_dependent or (ttlaw.asymmetric and ttlaw.breakaway > 0.0)):
                plain = True
                st, plain_breakaway = ttlaw.sliding, ttlaw.breakaway
            else:
                st = ttlaw.levels(tt.direction, turntable_motor_torque, turntable_angle)[0]
        elif ttlaw is None:
            st = 0.0
        else:  # pragma: no cover - only drive-train laws act on the turntable
            st = ttlaw.sliding_level(wheel_speed)
        ft = 0.0 if tt_stuck else -(st * tt.direction)
        while yaw_stuck or tt_stuck:
            hy, ht = dynamics.hold_torques(turntable_motor_torque, yaw_stuck, tt_stuck,
                                           fy + ext, ft)
            if yaw_stuck:
                hy -= ext
            over_y = _excess(hy, by) if yaw_stuck else 0.0
            if tt_stuck:
                impending = -1.0 if ht > 0.0 else 1.0
                if plain:
                    bt = plain_breakaway
                elif isinstance(ttlaw, TurntableDriveFriction):
                    bt = ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[1]
                else:
                    bt = 0.0
                over_t = _excess(ht, bt)
            else:
                impending = tt.direction
                over_t = 0.0
            if over_y <= 0.0 and over_t <= 0.0:
                if yaw_stuck:
                    yaw.torque = hy
                if tt_stuck:
                    tt.torque = ht
                break
            if over_y >= over_t:      # release the tire; it slides away from its hold torque
                yaw.stuck = yaw_stuck = False
                yaw.direction = -1.0 if hy > 0.0 else 1.0
                fy = -coulomb(sy, yaw.direction)
            else:
                tt.stuck = tt_stuck = False
                tt.direction = impending
                st = (ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[0]
                      if isinstance(ttlaw, TurntableDriveFriction) else 0.0)
                ft = -coulomb(st, tt.direction)
        if not yaw_stuck:
            yaw.torque = fy
        if not tt_stuck:
            tt.torque = ft
        return yaw_stuck, tt_stuck, (0.0 if yaw_stuck else fy + ext), ft

    def crossing(self, yaw_rate_start: float, turntable_speed_start: float,
                 yaw_rate_end: float, turntable_speed_end: float) -> tuple[float, int] | None:
        """Earliest zero crossing of a sliding contact's slip velocity over a segment.

        :returns: ``(fraction of the segment in [0, 1], contact)`` with contact 0 = tire,
            1 = turntable; ``None`` when no sliding contact reached zero slip.
        """
        best: tuple[float, int] | None = None
        c = self.yaw
        if not c.stuck and c.law is not None:
            d = c.direction
            v1 = yaw_rate_end
            if not v1 * d > 0.0:
                a0 = yaw_rate_start * d
                best = ((0.0 if v1 != 0.0 else 1.0) if a0 <= 0.0 else a0 / (a0 - v1 * d), 0)
        c = self.turntable
        if not c.stuck and c.law is not None:
            d = c.direction
            v1 = turntable_speed_end
            if not v1 * d > 0.0:
                a0 = turntable_speed_start * d
                fraction = (0.0 if v1 != 0.0 else 1.0) if a0 <= 0.0 else a0 / (a0 - v1 * d)
                if best is None or fraction < best[0]:
                    best = (fraction, 1)
        return best

    def capture(self, contact: int) -> None:
        """Mark a contact stuck (its slip velocity has just been set to zero)."""
        (self.yaw if contact == 0 else self.turntable).stuck = True


def _excess(hold: float, breakaway: float) -> float:
    """Relative excess of a hold torque over break-away (> 0: it breaks away)."""
    magnitude = abs(hold)
    if breakaway > 0.0:
        return magnitude / breakaway - 1.0
    return math.inf if magnitude > 0.0 else 0.0
