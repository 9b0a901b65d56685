"""Rigid-body dynamics of wheel, frame and turntable: the interface and the linear model.

The rest of the plant (friction, actuators, sensors) sees the mechanics only through
:class:`RigidBodyDynamics`, so a full nonlinear three-body model can replace
:class:`LinearizedDynamics` (``plant.fidelity``) without touching them.

Interface contract (all torques SI, signs of :mod:`unicycle_model.conventions`):

* inputs are the two motor-shaft torques (the gear ratios and reflected rotor inertias
  are part of the mechanics) and the *Coulomb/stiction* friction torques of the two
  yaw-axis contacts, tire-floor and turntable drive train, as torques acting on the frame
  and on the turntable about +z.  Smooth viscous terms belong to the dynamics.
* a contact can be *locked*: its slip velocity (frame yaw rate over the floor, turntable
  speed relative to the frame) is then held at exactly zero, as a constraint, and
  :meth:`RigidBodyDynamics.hold_torques` gives the friction torque the constraint needs.
  The stick-slip decisions themselves live in :mod:`unicycle_plant.friction`.
* :meth:`RigidBodyDynamics.advance` integrates a segment with the friction torques
  constant and the motor torques given at the segment's start, middle and end.

:class:`LinearizedDynamics` -- the coupled linearized model, linear parameter varying:

* lateral, eq 4.84-4.85 with A(Omega) scheduled on the *current* true wheel speed, taken
  from :func:`unicycle_model.lateral.lateral_matrices` (roll row) and
  :func:`unicycle_model.lateral.lateral_coefficients` (yaw row), extended by the fourth
  lateral state the thesis omits, the turntable speed relative to the frame.  Yaw axis,
  generalized coordinates ``psi`` (heading) and ``beta`` (turntable relative to frame),
  kinetic energy ``I_fw psidot^2/2 + I_t (psidot + betadot)^2/2 + J_r betadot^2/2``
  (``I_fw`` frame + wheel, ``I_t`` turntable spin inertia, ``J_r`` yaw rotor reflected to
  the turntable joint)::

      [I_fw + I_t, I_t      ] [psiddot ]   [F_tire - f psidot - I2w Omega phidot ]
      [I_t,        I_t + J_r] [betaddot] = [-n_t Gamma + T_tt - c_t betadot      ]

  Eliminating ``betaddot`` for a free, frictionless turntable gives exactly eq 3.8 /
  eq 4.85's yaw row with ``m22`` of :mod:`unicycle_model.lateral` and the input gain
  ``n_t/m22 * I_t/(I_t + J_r)`` (``lateral_matrices(..., rotor_input_loss=True)``: the
  plant is the exact model, the thesis's B = 131.72 the design model).  ``I_fw`` is
  recovered from ``m22``, so the coefficients have one source.  A locked turntable
  (``betadot = 0``) adds ``I_t`` to the frame's yaw inertia and makes ``n_t Gamma``
  internal; a locked tire (``psidot = 0``) removes the yaw degree of freedom.
* longitudinal: :func:`unicycle_model.longitudinal.longitudinal_model` state space,
  ``x = [Omega, thetadot, theta]``; wheel angle ``alphadot = Omega``;
* kinematics: heading ``psidot``, turntable angle ``betadot``, contact point
  ``xdot = r_w (Omega + thetadot) cos psi``, ``ydot = r_w (Omega + thetadot) sin psi``
  (absolute wheel spin = relative spin + pitch rate).

Left out at this fidelity (the nonlinear model's job): the gyroscopic coupling of a
spinning turntable into roll and pitch, large-angle terms, and any lateral-longitudinal
coupling other than the scheduling on Omega.

Integration: classical 4th-order Runge-Kutta on plain floats over each segment, the
motor torques evaluated exactly at the stages (start, middle, end).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from unicycle_model.lateral import lateral_coefficients, lateral_matrices
from unicycle_model.longitudinal import longitudinal_model
from unicycle_model.params import RobotParams

__all__ = ['RigidBodyState', 'RigidBodyDynamics', 'LinearizedDynamics', 'make_dynamics',
           'FIDELITIES']

#: Values of ``plant.fidelity`` with a dynamics implementation.
FIDELITIES = ('linear', 'nonlinear')


@dataclass(frozen=True, slots=True)
class RigidBodyState:
    """Configuration and velocities of the three bodies (SI, radians).

    :param roll: frame roll phi [rad]
    :param pitch: frame pitch theta [rad]
    :param heading: heading psi [rad] (continuous, not wrapped)
    :param roll_rate: [rad/s]
    :param pitch_rate: [rad/s]
    :param yaw_rate: frame yaw rate over the floor [rad/s]
    :param wheel_angle: wheel angle relative to the frame [rad]
    :param wheel_speed: wheel speed Omega relative to the frame [rad/s]
    :param turntable_angle: turntable angle relative to the frame [rad]
    :param turntable_speed: turntable speed relative to the frame [rad/s]
    :param x: contact point, world x [m]
    :param y: contact point, world y [m]
    """

    roll: float = 0.0
    pitch: float = 0.0
    heading: float = 0.0
    roll_rate: float = 0.0
    pitch_rate: float = 0.0
    yaw_rate: float = 0.0
    wheel_angle: float = 0.0
    wheel_speed: float = 0.0
    turntable_angle: float = 0.0
    turntable_speed: float = 0.0
    x: float = 0.0
    y: float = 0.0


class RigidBodyDynamics:
    """What the plant needs from a rigid-body model (see the module docstring): the base
    class of both models, every method to be overridden."""

    #: contact point, world frame [m] (read every sub-step for the ground map)
    x: float
    y: float

    @property
    def wheel_speed(self) -> float:
        """Wheel speed Omega relative to the frame [rad/s]."""
        raise NotImplementedError

    @property
    def yaw_rate(self) -> float:
        """Slip velocity of the tire contact: frame yaw rate over the floor [rad/s]."""
        raise NotImplementedError

    @property
    def turntable_speed(self) -> float:
        """Slip velocity of the drive train: turntable speed relative to the frame [rad/s]."""
        raise NotImplementedError

    def reset(self, state: RigidBodyState) -> None:
        """Set the whole state."""
        raise NotImplementedError

    def state(self) -> RigidBodyState:
        """Snapshot of the state."""
        raise NotImplementedError

    def save(self) -> tuple[float, ...]:
        """Opaque snapshot for :meth:`restore` (cheap)."""
        raise NotImplementedError

    def restore(self, snapshot: tuple[float, ...]) -> None:
        """Return to a :meth:`save` snapshot."""
        raise NotImplementedError

    def tilt(self) -> tuple[float, float]:
        """``(roll, pitch)`` [rad], for fall detection."""
        raise NotImplementedError

    def sensor_signals(self) -> tuple[float, float, float, float, float, float, float]:
        """What the sensors see: body roll, pitch, yaw rates [rad/s], roll, pitch [rad],
        wheel speed and turntable speed relative to the frame [rad/s]."""
        raise NotImplementedError

    def hold_torques(self, turntable_motor_torque: float, yaw_locked: bool,
                     turntable_locked: bool, yaw_friction: float,
                     turntable_friction: float) -> tuple[float, float]:
        """Friction torques that keep the locked contacts at zero slip acceleration.

        :param turntable_motor_torque: yaw-motor torque [N*m, motor shaft].
        :param yaw_locked: tire contact locked.
        :param turntable_locked: turntable locked to the frame.
        :param yaw_friction: tire friction of a sliding tire [N*m on the frame, +z].
        :param turntable_friction: drive-train friction of a sliding turntable [N*m on the
            turntable, +z].
        :returns: ``(tire hold torque, turntable hold torque)``; for an unlocked contact
            its given friction torque is returned.
        """
        raise NotImplementedError

    def advance(self, duration: float, wheel_torque: tuple[float, float, float],
                turntable_torque: tuple[float, float, float], yaw_locked: bool,
                turntable_locked: bool, yaw_friction: float,
                turntable_friction: float) -> None:
        """Integrate ``duration`` [s].

        :param wheel_torque: pitch-motor torque at the segment's start, middle, end
            [N*m, motor shaft].
        :param turntable_torque: yaw-motor torque at start, middle, end [N*m, motor shaft].
        :param yaw_locked: hold the frame yaw rate at exactly zero.
        :param turntable_locked: hold the turntable speed relative to the frame at zero.
        :param yaw_friction: tire friction torque on the frame [N*m, +z] (when sliding).
        :param turntable_friction: drive-train friction torque on the turntable [N*m, +z].
        """
        raise NotImplementedError

    def stop_slip(self, contact: int) -> None:
        """Set a slip velocity to exactly zero (0 = tire yaw rate, 1 = turntable speed)."""
        raise NotImplementedError

    def apply_velocity_increments(self, d_roll_rate: float, d_pitch_rate: float,
                                  d_wheel_speed: float) -> None:
        """Add generalized-speed increments [rad/s] (a push's impulse or rolling resistance
        over a sub-step, computed by the plant from the upright inertias)."""
        raise NotImplementedError


class LinearizedDynamics(RigidBodyDynamics):
    """Coupled linearized rigid-body dynamics, scheduled on the current wheel speed.

    :param robot: physical parameters.
    :param turntable_joint_damping: viscous drive-train friction c_t [N*m*s/rad at the
        turntable]; ``None``: ``robot.drive.turntable_joint_damping`` (fig 3.7).
    :param prescribed_wheel_speed: ``True`` freezes the longitudinal states (Omega, pitch
        rate, pitch) at their reset values: the wheel speed becomes an exogenous
        scheduling parameter as in the thesis's lateral analysis (tests, lateral studies).
    """

    def __init__(self, robot: RobotParams, *, turntable_joint_damping: float | None = None,
                 prescribed_wheel_speed: bool = False) -> None:
        lat = lateral_coefficients(robot)
        a0, b0 = lateral_matrices(robot, 0.0, rotor_input_loss=True)
        a1 = lateral_matrices(robot, 1.0, rotor_input_loss=True)[0] - a0
        # roll row of eq 4.85: phiddot = (k1g/m11) phi + (k2/m11) Omega psidot
        expected_zero = (a0[0, 0], a0[0, 2], a1[0, 0], a1[0, 1])
        if any(v != 0.0 for v in expected_zero):  # pragma: no cover - model invariant
            raise RuntimeError('unexpected structure of the lateral roll row')
        self._k_phi = float(a0[0, 1])
        self._k_r = float(a1[0, 2])
        # yaw axis with the turntable (module docstring)
        i_t, j_r = lat.turntable_spin_inertia, lat.yaw_rotor_reflected
        i_fw = lat.m22 - i_t * j_r / (i_t + j_r)
        self._a = i_fw + i_t
        self._b = i_t
        self._d = i_t + j_r
        det = self._a * self._d - self._b * self._b
        self._det = det
        self._f = lat.f
        self._i2w = lat.i2w
        self._nt = lat.n_t
        self._ct = (robot.drive.turntable_joint_damping if turntable_joint_damping is None
                    else float(turntable_joint_damping))
        if not (math.isfinite(self._ct) and self._ct >= 0.0):
            raise ValueError(f'turntable_joint_damping = {self._ct!r} must be >= 0 N*m*s/rad')
        # cross-check the reduction against unicycle_model's yaw row (one source of truth)
        free_gain = self._b * self._nt / det
        for got, want in ((-self._f * self._d / det, a0[2, 2]),
                          (-self._i2w * self._d / det, a1[2, 0]), (free_gain, b0[2, 0])):
            if abs(got - want) > 1e-9 * max(1.0, abs(want)):  # pragma: no cover
                raise RuntimeError(f'yaw model reduction {got} != lateral model {want}')
        # mode coefficients: (psiddot, betaddot) = C @ (Q_psi, Q_beta), per (tire locked,
        # turntable locked)
        self._modes = {
            (False, False): (self._d / det, -self._b / det, -self._b / det, self._a / det),
            (True, False): (0.0, 0.0, 0.0, 1.0 / self._d),
            (False, True): (1.0 / self._a, 0.0, 0.0, 0.0),
            (True, True): (0.0, 0.0, 0.0, 0.0),
        }
        self._mode_free = self._modes[(False, False)]
        self._mode_yaw = self._modes[(True, False)]
        self._mode_tt = self._modes[(False, True)]
        self._mode_both = self._modes[(True, True)]
        lon_a, lon_b = longitudinal_model(robot).state_space()
        self.prescribed_wheel_speed = bool(prescribed_wheel_speed)
        if self.prescribed_wheel_speed:
            lon_a = np.zeros((3, 3))
            lon_b = np.zeros((3, 1))
        self._lon = tuple(float(v) for v in lon_a.ravel())
        self._lon_b = tuple(float(v) for v in lon_b.ravel())
        self._rw = robot.wheel.radius
        # what advance() reads, one float each (``-n_t`` negated once: ``(-n_t) * Gamma``
        # is the product the yaw row always computed)
        (self._l00, self._l01, self._l02, self._l10, self._l11, self._l12, self._l20,
         self._l21, self._l22) = self._lon
        self._lb0, self._lb1, self._lb2 = self._lon_b
        self._mnt = -self._nt
        # state
        self.p = self.phi = self.r = self.psi = 0.0
        self.wt = self.beta = 0.0
        self.omega = self.q = self.theta = self.alpha = 0.0
        self.x = self.y = 0.0

    # ------------------------------------------------------------------ coefficients
    @property
    def yaw_mass_matrix(self) -> np.ndarray:
        """Mass matrix of ``(psi, beta)`` [kg*m^2] (module docstring)."""
        return np.array([[self._a, self._b], [self._b, self._d]])

    @property
    def turntable_joint_damping(self) -> float:
        """Viscous drive-train friction c_t in use [N*m*s/rad]."""
        return self._ct

    # ------------------------------------------------------------------ state access
    @property
    def wheel_speed(self) -> float:
        return self.omega

    @property
    def yaw_rate(self) -> float:
        return self.r

    @property
    def turntable_speed(self) -> float:
        return self.wt

    def reset(self, state: RigidBodyState) -> None:
        s = state
        values = (s.roll_rate, s.roll, s.yaw_rate, s.heading, s.turntable_speed,
                  s.turntable_angle, s.wheel_speed, s.pitch_rate, s.pitch, s.wheel_angle,
                  s.x, s.y)
        if not all(math.isfinite(float(v)) for v in values):
            raise ValueError(f'non-finite initial rigid-body state: {state!r}')
        self.restore(tuple(float(v) for v in values))

    def state(self) -> RigidBodyState:
        return RigidBodyState(roll=self.phi, pitch=self.theta, heading=self.psi,
                              roll_rate=self.p, pitch_rate=self.q, yaw_rate=self.r,
                              wheel_angle=self.alpha, wheel_speed=self.omega,
                              turntable_angle=self.beta, turntable_speed=self.wt,
                              x=self.x, y=self.y)

    def save(self) -> tuple[float, ...]:
        return (self.p, self.phi, self.r, self.psi, self.wt, self.beta, self.omega, self.q,
                self.theta, self.alpha, self.x, self.y)

    def restore(self, snapshot: tuple[float, ...]) -> None:
        (self.p, self.phi, self.r, self.psi, self.wt, self.beta, self.omega, self.q,
         self.theta, self.alpha, self.x, self.y) = snapshot

    def tilt(self) -> tuple[float, float]:
        return self.phi, self.theta

    def sensor_signals(self) -> tuple[float, float, float, float, float, float, float]:
        # linearized: body rates equal the Euler-angle rates
        return self.p, self.q, self.r, self.phi, self.theta, self.omega, self.wt

    def apply_velocity_increments(self, d_roll_rate: float, d_pitch_rate: float,
                                  d_wheel_speed: float) -> None:
        self.p += d_roll_rate
        self.q += d_pitch_rate
        self.omega += d_wheel_speed

    def stop_slip(self, contact: int) -> None:
        if contact == 0:
            self.r = 0.0
        else:
            self.wt = 0.0

    # ------------------------------------------------------------------ mechanics
    def hold_torques(self, turntable_motor_torque: float, yaw_locked: bool,
                     turntable_locked: bool, yaw_friction: float,
                     turntable_friction: float) -> tuple[float, float]:
        gyro = self._i2w * self.omega * self.p          # I2w Omega phidot
        if yaw_locked and turntable_locked:
            return gyro, self._nt * turntable_motor_torque
        if yaw_locked:
            q_beta = (-self._nt * turntable_motor_torque + turntable_friction
                      - self._ct * self.wt)
            return gyro + self._b / self._d * q_beta, turntable_friction
        if turntable_locked:
            q_psi = yaw_friction - self._f * self.r - gyro
            return yaw_friction, self._nt * turntable_motor_torque + self._b / self._a * q_psi
        return yaw_friction, turntable_friction

    def advance(self, duration: float, wheel_torque: tuple[float, float, float],
                turntable_torque: tuple[float, float, float], yaw_locked: bool,
                turntable_locked: bool, yaw_friction: float,
                turntable_friction: float) -> None:
        h = duration
        if h <= 0.0:
            return
        if yaw_locked:
            cry, crb, cwy, cwb = self._mode_both if turntable_locked else self._mode_yaw
        else:
            cry, crb, cwy, cwb = self._mode_tt if turntable_locked else self._mode_free
        l00, l01, l02, l10, l11, l12 = (self._l00, self._l01, self._l02, self._l10, self._l11,
                                        self._l12)
        l20, l21, l22, lb0, lb1, lb2 = (self._l20, self._l21, self._l22, self._lb0, self._lb1,
                                        self._lb2)
        kphi, kr, fv, iw, mnt, ct, rw = (self._k_phi, self._k_r, self._f, self._i2w, self._mnt,
                                         self._ct, self._rw)
        fy, ft = yaw_friction, turntable_friction
        tw0, twm, tw1 = wheel_torque
        g0, gm, g1 = turntable_torque
        p0, phi0, r0, psi0, wt0, be0 = self.p, self.phi, self.r, self.psi, self.wt, self.beta
        W0, q0, th0, al0, x0, y0 = self.omega, self.q, self.theta, self.alpha, self.x, self.y
        hh = 0.5 * h
        # input terms shared by stages 2 and 3 (the same products, computed once)
        u0m, u1m, u2m = lb0 * twm, lb1 * twm, lb2 * twm
        qbm = mnt * gm + ft

        # stage 1
        k1W = l00 * W0 + l01 * q0 + l02 * th0 + lb0 * tw0
        k1q = l10 * W0 + l11 * q0 + l12 * th0 + lb1 * tw0
        k1th = l20 * W0 + l21 * q0 + l22 * th0 + lb2 * tw0
        k1p = kphi * phi0 + kr * W0 * r0
        qp = fy - fv * r0 - iw * W0 * p0
        qb = mnt * g0 + ft - ct * wt0
        k1r = cry * qp + crb * qb
        k1wt = cwy * qp + cwb * qb
        v = rw * (W0 + q0)
        k1x, k1y = v * math.cos(psi0), v * math.sin(psi0)
        # stage 2
        p, phi, r, psi = p0 + hh * k1p, phi0 + hh * p0, r0 + hh * k1r, psi0 + hh * r0
        wt, W, q, th = wt0 + hh * k1wt, W0 + hh * k1W, q0 + hh * k1q, th0 + hh * k1th
        k2W = l00 * W + l01 * q + l02 * th + u0m
        k2q = l10 * W + l11 * q + l12 * th + u1m
        k2th = l20 * W + l21 * q + l22 * th + u2m
        k2p = kphi * phi + kr * W * r
        qp = fy - fv * r - iw * W * p
        qb = qbm - ct * wt
        k2r = cry * qp + crb * qb
        k2wt = cwy * qp + cwb * qb
        v = rw * (W + q)
        k2x, k2y = v * math.cos(psi), v * math.sin(psi)
        k2phi, k2psi, k2be, k2al = p, r, wt, W
        # stage 3
        p, phi, r, psi = p0 + hh * k2p, phi0 + hh * k2phi, r0 + hh * k2r, psi0 + hh * k2psi
        wt, W, q, th = wt0 + hh * k2wt, W0 + hh * k2W, q0 + hh * k2q, th0 + hh * k2th
        k3W = l00 * W + l01 * q + l02 * th + u0m
        k3q = l10 * W + l11 * q + l12 * th + u1m
        k3th = l20 * W + l21 * q + l22 * th + u2m
        k3p = kphi * phi + kr * W * r
        qp = fy - fv * r - iw * W * p
        qb = qbm - ct * wt
        k3r = cry * qp + crb * qb
        k3wt = cwy * qp + cwb * qb
        v = rw * (W + q)
        k3x, k3y = v * math.cos(psi), v * math.sin(psi)
        k3phi, k3psi, k3be, k3al = p, r, wt, W
        # stage 4
        p, phi, r, psi = p0 + h * k3p, phi0 + h * k3phi, r0 + h * k3r, psi0 + h * k3psi
        wt, W, q, th = wt0 + h * k3wt, W0 + h * k3W, q0 + h * k3q, th0 + h * k3th
        k4W = l00 * W + l01 * q + l02 * th + lb0 * tw1
        k4q = l10 * W + l11 * q + l12 * th + lb1 * tw1
        k4th = l20 * W + l21 * q + l22 * th + lb2 * tw1
        k4p = kphi * phi + kr * W * r
        qp = fy - fv * r - iw * W * p
        qb = mnt * g1 + ft - ct * wt
        k4r = cry * qp + crb * qb
        k4wt = cwy * qp + cwb * qb
        v = rw * (W + q)
        k4x, k4y = v * math.cos(psi), v * math.sin(psi)
        k4phi, k4psi, k4be, k4al = p, r, wt, W

        h6 = h / 6.0
        self.p = p0 + h6 * (k1p + 2.0 * (k2p + k3p) + k4p)
        self.phi = phi0 + h6 * (p0 + 2.0 * (k2phi + k3phi) + k4phi)
        self.r = 0.0 if yaw_locked else r0 + h6 * (k1r + 2.0 * (k2r + k3r) + k4r)
        self.psi = psi0 + h6 * (r0 + 2.0 * (k2psi + k3psi) + k4psi)
        self.wt = 0.0 if turntable_locked else wt0 + h6 * (k1wt + 2.0 * (k2wt + k3wt) + k4wt)
        self.beta = be0 + h6 * (wt0 + 2.0 * (k2be + k3be) + k4be)
        self.omega = W0 + h6 * (k1W + 2.0 * (k2W + k3W) + k4W)
        self.q = q0 + h6 * (k1q + 2.0 * (k2q + k3q) + k4q)
        self.theta = th0 + h6 * (k1th + 2.0 * (k2th + k3th) + k4th)
        self.alpha = al0 + h6 * (W0 + 2.0 * (k2al + k3al) + k4al)
        self.x = x0 + h6 * (k1x + 2.0 * (k2x + k3x) + k4x)
        self.y = y0 + h6 * (k1y + 2.0 * (k2y + k3y) + k4y)


def make_dynamics(fidelity: str, robot: RobotParams, *,
                  turntable_joint_damping: float | None = None,
                  prescribed_wheel_speed: bool = False) -> RigidBodyDynamics:
    """The rigid-body model selected by ``plant.fidelity``.

    :param fidelity: one of :data:`FIDELITIES`.
    :raises ValueError: for an unknown fidelity.
    """
    if fidelity == 'linear':
        return LinearizedDynamics(robot, turntable_joint_damping=turntable_joint_damping,
                                  prescribed_wheel_speed=prescribed_wheel_speed)
    if fidelity == 'nonlinear':
        from .nonlinear import NonlinearDynamics  # here: nonlinear imports this module
        return NonlinearDynamics(robot, turntable_joint_damping=turntable_joint_damping,
                                 prescribed_wheel_speed=prescribed_wheel_speed)
    raise ValueError(f'plant.fidelity = {fidelity!r}: expected one of {FIDELITIES}')
