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

Not modelled here (documented deviations): the Papadopoulos sideslip/scrubbing terms
(the robot operates near zero yaw rate where Coulomb dominates, ch 3), the gear-angle
dependent high spot and the asymmetric stall torques of fig 3.6 (8.75 / 13 N*m at a
10 N*m command).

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

__all__ = ['TireYawFriction', 'TurntableDriveFriction', 'StickSlipContact', 'YawAxisFriction']


class TireYawFriction:
    """Levels of the tire-floor yaw friction (Coulomb with stiction, ch 3).

    :param tire: ``robot.tire`` (one surface preset).
    """

    __slots__ = ('coefficient', 'maximum', 'stiction_ratio')

    def __init__(self, tire: TireFrictionParams) -> None:
        self.coefficient = tire.coulomb_coefficient
        self.maximum = tire.coulomb_max
        self.stiction_ratio = tire.stiction_ratio

    def sliding_level(self, wheel_speed: float) -> float:
        """Coulomb level ``min(coulomb_max, coulomb_coefficient/|Omega|)`` [N*m] (eq 3.124 split).

        :param wheel_speed: wheel speed Omega relative to the frame [rad/s].
        """
        speed = abs(wheel_speed)
        if speed * self.maximum > self.coefficient:
            return self.coefficient / speed
        return self.maximum

    def breakaway_level(self, wheel_speed: float) -> float:
        """Break-away (stiction) torque ``stiction_ratio * c(Omega)`` [N*m]."""
        return self.stiction_ratio * self.sliding_level(wheel_speed)


class TurntableDriveFriction:
    """Levels of the turntable drive-train friction at the turntable axis (fig 3.6-3.7).

    :param friction: ``robot.turntable_friction``.
    :raises ParameterError: when the sliding level exceeds the break-away (dead band).
    """

    __slots__ = ('breakaway', 'sliding')

    def __init__(self, friction: TurntableFrictionParams) -> None:
        if friction.coulomb > friction.deadband:
            raise ParameterError(
                f'robot.turntable_friction.coulomb = {friction.coulomb!r} exceeds '
                f'robot.turntable_friction.deadband = {friction.deadband!r}: the sliding '
                f'level must not exceed the break-away torque (allowed [0, deadband] N*m)')
        self.breakaway = friction.deadband
        self.sliding = friction.coulomb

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


class YawAxisFriction:
    """The two coupled contacts of the yaw axis and their mode logic.

    :param tire: tire-floor law, ``None`` for no tire friction (tests).
    :param turntable: turntable drive-train law, ``None`` for none (tests).
    """

    __slots__ = ('yaw', 'turntable', '_sliding_yaw', '_sliding_tt', '_break_yaw',
                 '_break_tt')

    def __init__(self, tire: TireYawFriction | None,
                 turntable: TurntableDriveFriction | None) -> None:
        self.yaw = StickSlipContact(tire)
        self.turntable = StickSlipContact(turntable)
        self._sliding_yaw = self._sliding_tt = 0.0
        self._break_yaw = self._break_tt = 0.0

    def reset(self, yaw_rate: float, turntable_speed: float) -> None:
        """Modes for a new run: a contact at exactly zero slip velocity starts stuck."""
        self.yaw.reset(yaw_rate)
        self.turntable.reset(turntable_speed)

    def select(self, dynamics: 'RigidBodyDynamics',
               turntable_motor_torque: float) -> tuple[bool, bool, float, float]:
        """Modes and sliding friction torques for the next integration segment.

        Stuck contacts whose hold torque exceeds break-away are released one at a time
        (largest excess first, the other's hold torque re-evaluated), so the decision is
        deterministic.

        :param dynamics: the rigid body, at the segment start.
        :param turntable_motor_torque: yaw-motor torque at the segment start [N*m, shaft].
        :returns: ``(yaw_locked, turntable_locked, yaw_friction, turntable_friction)``;
            the friction torques [N*m, acting on the frame / turntable about +z] are those
            of the sliding contacts (0 for locked ones: the dynamics hold them).
        """
        yaw, tt = self.yaw, self.turntable
        wheel_speed = dynamics.wheel_speed
        if yaw.law is not None:
            sy = yaw.law.sliding_level(wheel_speed)
            by = yaw.law.breakaway_level(wheel_speed)
        else:
            sy = by = 0.0
        if tt.law is not None:
            st = tt.law.sliding_level(wheel_speed)
            bt = tt.law.breakaway_level(wheel_speed)
        else:
            st = bt = 0.0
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
        fy = 0.0 if yaw.stuck else -yaw.direction * sy
        ft = 0.0 if tt.stuck else -tt.direction * st
        while yaw.stuck or tt.stuck:
            hy, ht = dynamics.hold_torques(turntable_motor_torque, yaw.stuck, tt.stuck, fy, ft)
            over_y = _excess(hy, by) if yaw.stuck else 0.0
            over_t = _excess(ht, bt) if tt.stuck else 0.0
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
                tt.direction = -1.0 if ht > 0.0 else 1.0
                ft = -tt.direction * st
        if not yaw.stuck:
            yaw.torque = fy
        if not tt.stuck:
            tt.torque = ft
        return yaw.stuck, tt.stuck, fy, ft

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
