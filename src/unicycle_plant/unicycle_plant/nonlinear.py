"""Nonlinear three-body rigid-body dynamics behind the plant's :class:`RigidBodyDynamics`.

``plant.fidelity: nonlinear``.  The equations of motion are those of
:mod:`unicycle_model.threebody_derive` (Kane's method: wheel rolling without slip on a
plane, frame, turntable; full large-angle 3D motion; coordinates, frames, sign conventions
and assumptions documented there), evaluated by the generated plain-float code of
:mod:`unicycle_model.threebody_generated`.

Mapping onto the interface of :mod:`unicycle_plant.dynamics` (same semantics as
:class:`~unicycle_plant.dynamics.LinearizedDynamics`):

* state: heading ``psi``, roll ``phi``, frame pitch ``theta`` (Euler angles z-x-y: heading
  about the vertical, roll about the rolling direction, pitch about the axle), wheel
  angle ``alpha`` and turntable angle ``beta`` relative to the frame, contact point
  ``(x, y)``, and the speeds ``(psidot, phidot, thetadot, Omega, betadot)``.
  :class:`~unicycle_plant.dynamics.RigidBodyState` ``roll_rate``, ``pitch_rate``,
  ``yaw_rate`` are the Euler-angle rates ``phidot, thetadot, psidot``.
* slip velocities: the tire's is the heading rate ``psidot`` (the frame's yaw rate over
  the floor), the drive train's ``betadot``.  The tire yaw friction torque is the
  generalized force of the heading (see the derivation module), the drive-train friction
  acts on the turntable about the frame's vertical axis with the reaction on the frame.
* a locked contact holds its speed at exactly zero (its row and column of the mass
  matrix replaced by the identity); :meth:`NonlinearDynamics.hold_torques` returns the
  generalized force the constraint needs, from the full mass matrix.  The pitch-motor
  torque that enters the hold torques (through the roll- and pitch-dependent coupling of
  the wheel into the yaw axis) is the one at the end of the last :meth:`advance` -- the
  plant asks for hold torques at a segment start, where the filtered motor torque is
  continuous, so this is the value at that instant.
* ``prescribed_wheel_speed``: the frame pitch rate and the wheel speed are held at their
  reset values (pitch and wheel speed become exogenous, as in the thesis's lateral
  analysis).
* sensors: the rate gyros see the frame's angular velocity in frame axes (not the Euler
  rates); the vertical gyro gives ``phi`` and ``theta``; the tachometers ``Omega`` and
  ``betadot``.

Integration: classical 4th-order Runge-Kutta with fixed steps on plain floats (the
generated ``rk4`` of :mod:`unicycle_model.threebody_generated`, acceleration code inlined),
the motor torques evaluated exactly at the stages (start, middle, end of the segment).
When :meth:`NonlinearDynamics.hold_torques` has just evaluated the same state, inputs and
modes (the plant asks at every segment start while a contact is stuck), the first stage
reuses that evaluation (bit-identical).  Error against ``scipy.integrate.solve_ivp``
(DOP853, rtol 1e-10) on a 10 s closed-loop reference run (``test_threebody_motion.py``):
2.8e-10 at the 2.5 ms sub-step, 6.7e-9 at 5.5 ms.

Cost (development machine, 2 shared cores): ~31 us per :meth:`~NonlinearDynamics.advance`
(linear model ~8.5 us), ~6.5 us per :meth:`~NonlinearDynamics.hold_torques`.
"""

from __future__ import annotations

import math
from typing import cast

from unicycle_model import threebody_generated as gen
from unicycle_model.params import RobotParams
from unicycle_model.threebody import ThreeBodyParams

from . import kernels
from .dynamics import RigidBodyDynamics, RigidBodyState

__all__ = ['NonlinearDynamics']


class NonlinearDynamics(RigidBodyDynamics):
    """Nonlinear three-body rigid-body dynamics (implements ``RigidBodyDynamics``).

    :param robot: physical parameters.
    :param turntable_joint_damping: viscous drive-train friction c_t [N*m*s/rad at the
        turntable]; ``None``: ``robot.drive.turntable_joint_damping`` (fig 3.7).
    :param prescribed_wheel_speed: ``True`` holds the frame pitch rate and the wheel speed
        at their reset values.
    :param params: model parameters overriding those derived from ``robot`` (analytic
        limits in tests); ``None``: :meth:`ThreeBodyParams.from_robot`.
    """

    def __init__(self, robot: RobotParams, *, turntable_joint_damping: float | None = None,
                 prescribed_wheel_speed: bool = False,
                 params: ThreeBodyParams | None = None) -> None:
        if turntable_joint_damping is not None:
            ct = float(turntable_joint_damping)
            if not (math.isfinite(ct) and ct >= 0.0):
                raise ValueError(f'turntable_joint_damping = {turntable_joint_damping!r} '
                                 f'must be >= 0 N*m*s/rad')
        if params is None:
            params = ThreeBodyParams.from_robot(robot,
                                                turntable_joint_damping=turntable_joint_damping)
        self.params = params
        self._k = gen.constants(*params.values())
        _, _, self._constrained, self._rk4 = gen.bind(self._k)
        #: the compiled rk4 and constrained (:mod:`unicycle_plant.kernels`, bit-identical);
        #: None: the generated Python
        self._kernel = kernels.KERNELS
        self._rw = params.r_w
        self.prescribed_wheel_speed = bool(prescribed_wheel_speed)
        self._free_lon = not self.prescribed_wheel_speed
        # state: angles, contact point, speeds
        self.psi = self.phi = self.theta = self.alpha = self.beta = 0.0
        self.x = self.y = 0.0
        self.u1 = self.u2 = self.u3 = self.u4 = self.u5 = 0.0
        #: pitch-motor torque at the end of the last advance [N*m, shaft] (hold torques)
        self.wheel_torque = 0.0
        # accelerations of the last hold_torques, keyed by everything they depend on: the
        # plant asks for hold torques at a segment start with the segment's inputs, so the
        # first RK4 stage can reuse them (identical numbers, one evaluation saved)
        self._hold_key: tuple[object, ...] | None = None
        self._hold_acc: tuple[float, float, float, float, float] | None = None

    # ------------------------------------------------------------------ state access
    @property
    def wheel_speed(self) -> float:
        return self.u4

    @property
    def yaw_rate(self) -> float:
        return self.u1

    @property
    def turntable_speed(self) -> float:
        return self.u5

    def reset(self, state: RigidBodyState) -> None:
        s = state
        values = (s.heading, s.roll, s.pitch, s.wheel_angle, s.turntable_angle, s.x, s.y,
                  s.yaw_rate, s.roll_rate, s.pitch_rate, s.wheel_speed, s.turntable_speed)
        if not all(math.isfinite(float(v)) for v in values):
            raise ValueError(f'non-finite initial rigid-body state: {state!r}')
        self.restore(tuple(float(v) for v in values) + (0.0,))

    def apply_velocity_increments(self, d_roll_rate: float, d_pitch_rate: float,
                                  d_wheel_speed: float) -> None:
        """Add generalized-speed increments [rad/s] (a push's impulse, computed by the plant
        from the upright inertias); keeps the cached wheel torque, unlike :meth:`reset`."""
        self.u2 += d_roll_rate
        self.u3 += d_pitch_rate
        self.u4 += d_wheel_speed

    def state(self) -> RigidBodyState:
        return RigidBodyState(roll=self.phi, pitch=self.theta, heading=self.psi,
                              roll_rate=self.u2, pitch_rate=self.u3, yaw_rate=self.u1,
                              wheel_angle=self.alpha, wheel_speed=self.u4,
                              turntable_angle=self.beta, turntable_speed=self.u5,
                              x=self.x, y=self.y)

    def vector(self) -> list[float]:
        """State as the 12-vector of :mod:`unicycle_model.threebody`."""
        return [self.psi, self.phi, self.theta, self.alpha, self.beta, self.x, self.y,
                self.u1, self.u2, self.u3, self.u4, self.u5]

    def save(self) -> tuple[float, ...]:
        return (self.psi, self.phi, self.theta, self.alpha, self.beta, self.x, self.y,
                self.u1, self.u2, self.u3, self.u4, self.u5, self.wheel_torque)

    def restore(self, snapshot: tuple[float, ...]) -> None:
        (self.psi, self.phi, self.theta, self.alpha, self.beta, self.x, self.y,
         self.u1, self.u2, self.u3, self.u4, self.u5, self.wheel_torque) = snapshot

    def tilt(self) -> tuple[float, float]:
        return self.phi, self.theta

    def sensor_signals(self) -> tuple[float, float, float, float, float, float, float]:
        phi, theta = self.phi, self.theta
        p, q, r = gen.body_rates(math.sin(phi), math.cos(phi), math.sin(theta),
                                 math.cos(theta), self.u1, self.u2, self.u3)
        return p, q, r, phi, theta, self.u4, self.u5

    def stop_slip(self, contact: int) -> None:
        if contact == 0:
            self.u1 = 0.0
        else:
            self.u5 = 0.0

    def energy(self) -> float:
        """Kinetic + potential energy [J] (tests)."""
        phi, theta = self.phi, self.theta
        trig = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta))
        speeds = (self.u1, self.u2, self.u3, self.u4, self.u5)
        # (mypy miscounts a variable-length tuple unpacked before other arguments)
        value = gen.energy(*self.params.values(), *trig, *speeds)  # type: ignore[call-arg]
        return cast(float, value)

    # ------------------------------------------------------------------ mechanics
    def hold_torques(self, turntable_motor_torque: float, yaw_locked: bool,
                     turntable_locked: bool, yaw_friction: float,
                     turntable_friction: float) -> tuple[float, float]:
        if not (yaw_locked or turntable_locked):
            return yaw_friction, turntable_friction
        phi, theta = self.phi, self.theta
        fy = 0.0 if yaw_locked else yaw_friction
        ft = 0.0 if turntable_locked else turntable_friction
        args = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta), self.u1,
                self.u2, self.u3, self.u4, self.u5, self.wheel_torque, turntable_motor_torque,
                fy, ft, not yaw_locked, self._free_lon, not turntable_locked)
        # the compiled closure when built (kernels.py: the same operations)
        kernel = self._kernel
        out = (kernel.constrained(self._k, *args) if kernel is not None
               else self._constrained(*args))
        self._hold_key = (phi, theta, self.u1, self.u2, self.u3, self.u4, self.u5,
                          self.wheel_torque, turntable_motor_torque, fy, ft, yaw_locked,
                          turntable_locked)
        self._hold_acc = out[:5]
        return (out[5] if yaw_locked else yaw_friction,
                out[6] if turntable_locked else turntable_friction)

    def advance(self, duration: float, wheel_torque: tuple[float, float, float],
                turntable_torque: tuple[float, float, float], yaw_locked: bool,
                turntable_locked: bool, yaw_friction: float,
                turntable_friction: float) -> None:
        h = duration
        if h <= 0.0:
            return
        fy = 0.0 if yaw_locked else yaw_friction
        ft = 0.0 if turntable_locked else turntable_friction
        tw0, twm, tw1 = wheel_torque
        g0, gm, g1 = turntable_torque
        start = None
        if self._hold_key is not None and self._hold_key == (
                self.phi, self.theta, self.u1, self.u2, self.u3, self.u4, self.u5, tw0, g0, fy,
                ft, yaw_locked, turntable_locked):
            start = self._hold_acc
        args = (h, self.psi, self.phi, self.theta, self.alpha, self.beta, self.x, self.y,
                self.u1, self.u2, self.u3, self.u4, self.u5, self._rw, tw0, twm, tw1, g0, gm, g1,
                fy, ft, not yaw_locked, self._free_lon, not turntable_locked, start)
        # the compiled closure when built (kernels.py: the same operations)
        kernel = self._kernel
        out = kernel.rk4(self._k, *args) if kernel is not None else self._rk4(*args)
        (self.psi, self.phi, self.theta, self.alpha, self.beta, self.x, self.y, u1, self.u2,
         self.u3, self.u4, u5) = out
        self.u1 = 0.0 if yaw_locked else u1
        self.u5 = 0.0 if turntable_locked else u5
        self.wheel_torque = tw1
