"""Stick-slip friction of the yaw axis: tire on floor, turntable drive train (chapter 3).

Two frictional contacts act on the yaw axis, both modelled as Coulomb friction with
stiction (Karnopp-style switched model, exact at the fixed sub-step):

* **tire-floor yaw friction** (ch 3, "Tire friction model"): the thesis found Coulomb
  friction with stiction to dominate near zero yaw rate, where the robot lives
  (eq 3.107-3.109 preferred over the Papadopoulos model of eq 3.1-3.7).  Sliding level
  ``c(Omega) = min(coulomb_max, coulomb_coefficient/|Omega|)`` [N*m about the vertical].
  The MRAC estimates of fig 3.17 follow ``5.5/Omega`` (eq 3.124) for everything that
  opposes the commanded yaw torque; the tire gets ``coulomb_coefficient/Omega`` of it, the
  turntable's sliding friction the rest (split in config/robot.yaml); the cap keeps the
  level finite at rest.  Break-away torque ``stiction_ratio * c(Omega)``.  ``Omega`` is the
  wheel speed relative to the frame, the quantity the thesis fitted against.
* **turntable drive train** (fig 3.6-3.7): the spur gears need ``deadband`` = 2.5 N*m at
  the turntable to start moving (the ±2.5 N*m dead band of fig 3.6); once moving they
  slide with ``coulomb`` [N*m, turntable axis]; the small viscous term of fig 3.7
  (``robot.drive.turntable_joint_damping``) is a linear term of the rigid-body dynamics
  (it is smooth, so the integrator handles it).  While the turntable is stuck it turns
  with the frame: its yaw inertia adds to the frame's, and the motor torque is internal
  (nothing reaches the yaw axis -- the small correcting torques lost in the dead band
  that eq 2.14 compensates).

Surfaces and tire pressure (:mod:`unicycle_plant.surfaces`) scale the tire levels by
``TireYawFriction.scale`` (set by the plant every sub-step from the ground map).

**Papadopoulos tire** (``plant.tire_model: papadopoulos``, eq 3.1-3.7; the default stays
``coulomb``).  In continuous time, with ``Omega' = max(|Omega|, papadopoulos_min_speed)``::

    t1 = l_fp / (Omega' r_w)                          (eq 3.3)
    alpha = psi(t) - psi(t - t1)                      (eq 3.4, sideslip estimate)
    F = -(K1 alpha + K2 psidot / Omega')              (eq 3.7, acting on the frame)
    |F| <= c(Omega)                                   (eq 3.1: Coulomb plateau)

with the plateau ``c(Omega)`` the Coulomb level of the ``coulomb`` model (so both models
give the same sliding friction, the eq 3.124 fit). The camber term of eq 3.1 (``K2 phi``,
roll angle) is dropped as the thesis does for eq 3.7 (wheel nominally vertical); the
curvature is ``kappa = psidot/(Omega r_w)`` (eq 3.2), with ``|Omega|`` so the scrubbing
opposes the yaw rate whichever way the wheel rolls. Surface and pressure factors multiply
K1, K2 and the plateau alike, so a surface change does not move ``psidot_lin`` below; tire
pressure also scales the footprint length ``l_fp`` and so does move it. The heading history
is kept at the sub-step (linear interpolation between sub-step instants) -- eq 3.5/3.6's
integer number of controller samples is the thesis's *estimate* of alpha inside the
controller; the plant uses the continuous delay. At low frequency ``alpha ~ t1 psidot``,
so the linear region is a damper ``D = (K1 l_fp/r_w + K2)/Omega'`` and the plateau is
reached at ``psidot_lin = c(Omega)/D = coulomb_coefficient/(K1 l_fp/r_w + K2)``,
independent of Omega: the defaults K1 = 133 N*m/rad, K2 = 21.5 N*m, l_fp = 0.04 m split
the damping equally between sideslip and scrubbing and put ``psidot_lin`` at 0.1 rad/s
(assumption: the thesis gives no numbers; fig 3.5 shows a second-order yaw response whose
damping falls with speed; "Coulomb with stiction dominates near zero yaw rate", so the
linear range must be narrow). The friction torque is held over each integration segment
(explicit); ``papadopoulos_min_speed`` bounds ``D h / I_yaw`` (<= 0.6 at 1 rad/s and the
2.5 ms sub-step). This model never sticks exactly: a rolling tire creeps in yaw under a
sustained torque below the plateau, ``psidot = T/D``.

**Turntable stall torques** (``plant.turntable_stall_model: asymmetric``, fig 3.6).  The
figure: the drive train held stationary at the high spot, commanded turntable torque
10 N*m; the *stall torque in the direction of the command* is 8.75 N*m -- the external
torque that just holds the turntable while the motor pushes (impending motion along the
motor torque: the friction helps the holder, ``10 - F_with = 8.75``, ``F_with = 1.25``);
*in the opposite direction* it is 13 N*m -- the torque that just overpowers the motor and
back-drives it (impending motion against the motor torque: ``13 - 10 = F_against = 3``).
At zero command both are the 2.5 N*m dead band.  Model: with ``T = n_t |Gamma|`` the motor
torque at the turntable, the break-away level is
``F_with(T) = D + (1.25 - D) T/10`` when the (impending) motion is along the motor torque
and ``F_against(T) = D + (3.0 - D) T/10`` when against it (linear between the two points
fig 3.6 gives, clipped at 0); the sliding level scales by the same factor
``F/D``.  Alternative reading (not used): a symmetric friction 2.125 N*m and a motor
torque constant 8.75 % high, ``10.875 -/+ 2.125``; both reproduce the two measured
numbers, the asymmetric-friction reading also keeps the 2.5 N*m dead band at zero load.

**Gear high spot** (``plant.turntable_high_spot_depth``): the spur-gear mesh is tight at
one turntable angle (ch 3, "significant high spot, resulting in drive train friction
dependent upon rotation angle"; fig 3.6 was measured *at* the high spot).  All drive-train
levels are multiplied by
``1 - depth (1 - exp(-d^2/(2 w^2)))``, ``d`` the wrapped angle from the high spot, ``w``
its width: the full fig 3.6 values at the high spot, ``(1 - depth)`` of them elsewhere;
once per turntable revolution (the large gear turns with the turntable).  Default depth 0
(angle independent, today's behaviour).

External yaw torque (pushes, :mod:`unicycle_plant.disturbances`): an external torque
about +z on the frame enters the tire channel: a sliding tire passes ``friction +
external`` to the dynamics; a stuck tire must hold ``hold - external``.

Method (Karnopp with exact sticking).  A contact is either *stuck* -- its slip velocity is
held at exactly zero by the dynamics (a constraint, not a stiff spring) and the friction
torque is whatever holds it (the *hold torque*, computed by the dynamics) -- or *sliding*,
with the friction torque at the sliding level opposing the slip (constant over a
sub-step).  At the start of every sub-step segment a stuck contact breaks away when its
hold torque exceeds the break-away level; a sliding contact whose slip velocity reaches
zero inside a sub-step is caught there (the plant locates the crossing, integrates to it,
sets the slip velocity to exactly zero) and sticks, unless the hold torque at that instant
exceeds break-away (then it reverses).  With break-away >= sliding level there is no
chatter: a stuck contact stays exactly stuck, ``psidot = 0.0`` and ``psiddot = 0``.

Signs: friction torques are the torques *acting on* the body about +z: the tire torque on
the robot (frame), the drive-train torque on the turntable (the frame receives the
opposite).  A sliding friction torque is ``-level * sign(slip velocity)``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from unicycle_model.params import TireFrictionParams, TurntableFrictionParams
from unicycle_model.paramset import ParameterError

if TYPE_CHECKING:  # pragma: no cover
    from .dynamics import RigidBodyDynamics

__all__ = ['TireYawFriction', 'TurntableDriveFriction', 'StickSlipContact', 'YawAxisFriction',
           'PapadopoulosTire', 'STALL_WITH_AT_10', 'STALL_AGAINST_AT_10']

#: Fig 3.6 at a 10 N*m commanded turntable torque: friction when the motion is along the
#: motor torque (10 - 8.75) and against it (13 - 10) [N*m, turntable axis].
STALL_WITH_AT_10 = 10.0 - 8.75
STALL_AGAINST_AT_10 = 13.0 - 10.0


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
        speed = abs(wheel_speed)
        if speed * self.maximum > self.coefficient:
            return self.scale * self.coefficient / speed
        return self.scale * self.maximum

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
        d = math.remainder(angle - self.spot, 2.0 * math.pi)
        return 1.0 - self.depth * (1.0 - math.exp(-0.5 * (d / self.width) ** 2))

    def load_factor(self, direction: float, motor_torque: float) -> float:
        """Fig 3.6 factor ``F/D`` for a (impending) motion ``direction`` (+1/-1) under the
        yaw-motor torque ``motor_torque`` [N*m, motor shaft, acting on the frame; the
        turntable receives ``-n_t * motor_torque``]."""
        if not self.asymmetric or self.breakaway <= 0.0:
            return 1.0
        on_turntable = -self.gear_ratio * motor_torque
        load = abs(on_turntable) / 10.0
        d = self.breakaway
        if direction * on_turntable > 0.0:       # moving along the motor torque
            level = d + (STALL_WITH_AT_10 - d) * load
        else:                                    # against it (back-driving the motor)
            level = d + (STALL_AGAINST_AT_10 - d) * load
        return max(0.0, level) / d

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
        self._n = int(math.ceil(footprint / (min_speed * radius) / substep)) + 3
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
        return self.footprint / (max(abs(wheel_speed), self.min_speed) * self.radius)

    def torque(self, yaw_rate: float, wheel_speed: float, heading: float) -> float:
        """Friction torque on the frame about +z [N*m] (eq 3.7, clipped at the plateau).

        :param yaw_rate: frame yaw rate [rad/s].
        :param wheel_speed: Omega [rad/s].
        :param heading: current heading psi [rad].
        """
        w = max(abs(wheel_speed), self.min_speed)
        s = self.footprint / (w * self.radius) / self.h
        j = int(s)
        frac = s - j
        buf, n, i = self._buf, self._n, self._i
        a = buf[(i - 1 - j) % n]
        b = buf[(i - 2 - j) % n]
        past = a + frac * (b - a)
        alpha = heading - past
        self.sideslip = alpha
        law = self.plateau
        f = -law.scale * (self.k1 * alpha + self.k2 * yaw_rate / w)
        c = law.sliding_level(wheel_speed)
        return c if f > c else (-c if f < -c else f)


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

    def select(self, dynamics: 'RigidBodyDynamics', turntable_motor_torque: float,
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
        yaw, tt = self.yaw, self.turntable
        wheel_speed = dynamics.wheel_speed
        ext = external_yaw
        if yaw.law is not None:
            sy = yaw.law.sliding_level(wheel_speed)
            by = yaw.law.breakaway_level(wheel_speed)
        else:
            sy = by = 0.0
        ttlaw = tt.law
        if not yaw.stuck:
            v = dynamics.yaw_rate
            if v > 0.0:
                yaw.direction = 1.0
            elif v < 0.0:
                yaw.direction = -1.0
        if not tt.stuck:
            v = dynamics.turntable_speed
            if v > 0.0:
                tt.direction = 1.0
            elif v < 0.0:
                tt.direction = -1.0
        if self.papadopoulos is not None:
            fy = self.papadopoulos.torque(dynamics.yaw_rate, wheel_speed, heading)
        else:
            fy = 0.0 if yaw.stuck else -yaw.direction * sy
        if ttlaw is None:
            st = 0.0
        elif isinstance(ttlaw, TurntableDriveFriction):
            st = ttlaw.levels(tt.direction, turntable_motor_torque, turntable_angle)[0]
        else:  # pragma: no cover - only drive-train laws act on the turntable
            st = ttlaw.sliding_level(wheel_speed)
        ft = 0.0 if tt.stuck else -tt.direction * st
        while yaw.stuck or tt.stuck:
            hy, ht = dynamics.hold_torques(turntable_motor_torque, yaw.stuck, tt.stuck,
                                           fy + ext, ft)
            if yaw.stuck:
                hy -= ext
            over_y = _excess(hy, by) if yaw.stuck else 0.0
            if tt.stuck:
                impending = -1.0 if ht > 0.0 else 1.0
                bt = (ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[1]
                      if isinstance(ttlaw, TurntableDriveFriction) else 0.0)
                over_t = _excess(ht, bt)
            else:
                impending = tt.direction
                over_t = 0.0
            if over_y <= 0.0 and over_t <= 0.0:
                if yaw.stuck:
                    yaw.torque = hy
                if tt.stuck:
                    tt.torque = ht
                break
            if over_y >= over_t:      # release the tire; it slides away from its hold torque
                yaw.stuck = False
                yaw.direction = -1.0 if hy > 0.0 else 1.0
                fy = -yaw.direction * sy
            else:
                tt.stuck = False
                tt.direction = impending
                st = (ttlaw.levels(impending, turntable_motor_torque, turntable_angle)[0]
                      if isinstance(ttlaw, TurntableDriveFriction) else 0.0)
                ft = -tt.direction * st
        if not yaw.stuck:
            yaw.torque = fy
        if not tt.stuck:
            tt.torque = ft
        return yaw.stuck, tt.stuck, (0.0 if yaw.stuck else fy + ext), ft

    def crossing(self, yaw_rate_start: float, turntable_speed_start: float,
                 yaw_rate_end: float, turntable_speed_end: float) -> tuple[float, int] | None:
        """Earliest zero crossing of a sliding contact's slip velocity over a segment.

        :returns: ``(fraction of the segment in [0, 1], contact)`` with contact 0 = tire,
            1 = turntable; ``None`` when no sliding contact reached zero slip.
        """
        best: tuple[float, int] | None = None
        for index, contact, v0, v1 in ((0, self.yaw, yaw_rate_start, yaw_rate_end),
                                       (1, self.turntable, turntable_speed_start,
                                        turntable_speed_end)):
            if contact.stuck or contact.law is None:
                continue
            d = contact.direction
            if v1 * d > 0.0:
                continue
            a0 = v0 * d
            if a0 <= 0.0:
                fraction = 0.0 if v1 != 0.0 else 1.0
            else:
                fraction = a0 / (a0 - v1 * d)
            if best is None or fraction < best[0]:
                best = (fraction, index)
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
