"""Nonlinear three-body unicycle: parameters and a convenient (non-hot-path) interface.

The equations come from :mod:`unicycle_model.threebody_derive` (Kane's method; coordinates,
frames, signs, assumptions documented there) through the generated module
:mod:`unicycle_model.threebody_generated`.  This module maps
:class:`~unicycle_model.params.RobotParams` onto the model's parameters and offers the
state derivative, energy, body rates and a numerical Jacobian for analysis and tests.
The plant's fixed-step integrator (``unicycle_plant.nonlinear``) calls the generated
functions directly.

State vector (12, SI units, radians)::

    X = (psi, phi, theta, alpha, beta, x, y, u1, u2, u3, u4, u5)

heading, roll, frame pitch, wheel angle relative to the frame, turntable angle relative to
the frame, contact point on the floor, and the speeds ``u = (psidot, phidot, thetadot,
Omega = alphadot, betadot)``.  Inputs ``(Gamma_w, Gamma_t, T_y, T_t)``: pitch- and yaw-motor
torques [N*m, motor shafts], tire yaw friction on the heading [N*m, +z], drive-train
friction on the turntable [N*m, +z].
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import cast

import numpy as np

from . import threebody_generated as gen
from .params import RobotParams
from .paramset import ParamSet, param

__all__ = ['ThreeBodyParams', 'ThreeBodyModel', 'STATE_NAMES', 'upright_rolling_state']

#: names of the 12 state components
STATE_NAMES = ('psi', 'phi', 'theta', 'alpha', 'beta', 'x', 'y', 'u1', 'u2', 'u3', 'u4', 'u5')

_DERIVED = 'derived from RobotParams (ThreeBodyParams.from_robot)'


@dataclass(frozen=True)
class ThreeBodyParams(ParamSet):
    """Parameters of the three-body model (symbols of :mod:`unicycle_model.threebody_derive`).

    Zero masses and inertias are allowed (analytic limits such as the rolling disk); the
    mass matrix must then be regular on the speeds left free.
    """

    g: float = param('m/s^2', 0.0, 20.0, doc='gravitational acceleration', source=_DERIVED)
    r_w: float = param('m', 1e-3, 2.0, doc='wheel rolling radius', source=_DERIVED)
    m_w: float = param('kg', 0.0, 500.0, doc='wheel mass', source=_DERIVED)
    I_ws: float = param('kg*m^2', 0.0, 100.0, doc='wheel spin inertia (axle)', source=_DERIVED)
    I_wd: float = param('kg*m^2', 0.0, 100.0, doc='wheel diametral inertia', source=_DERIVED)
    m_f: float = param('kg', 0.0, 500.0, doc='frame mass', source=_DERIVED)
    l_f: float = param('m', -5.0, 5.0, doc='frame centre of mass above the axle',
                       source=_DERIVED)
    I_fx: float = param('kg*m^2', 0.0, 100.0, doc='frame roll inertia (own c.o.m.)',
                        source=_DERIVED)
    I_fy: float = param('kg*m^2', 0.0, 100.0, doc='frame pitch inertia (own c.o.m.)',
                        source=_DERIVED)
    I_fz: float = param('kg*m^2', 0.0, 100.0, doc='frame yaw inertia (own c.o.m.)',
                        source=_DERIVED)
    m_t: float = param('kg', 0.0, 500.0, doc='turntable mass', source=_DERIVED)
    l_t: float = param('m', -5.0, 5.0, doc='turntable centre of mass above the axle',
                       source=_DERIVED)
    I_txy: float = param('kg*m^2', 0.0, 100.0, doc='turntable inertia about a horizontal '
                         'axis through its c.o.m.', source=_DERIVED)
    I_tz: float = param('kg*m^2', 0.0, 100.0, doc='turntable spin inertia', source=_DERIVED)
    J_p: float = param('kg*m^2', 0.0, 100.0, doc='pitch rotor reflected to the wheel joint '
                       '(n_p^2 I_rotor)', source=_DERIVED)
    J_y: float = param('kg*m^2', 0.0, 100.0, doc='yaw rotor reflected to the turntable joint '
                       '(n_t^2 I_rotor)', source=_DERIVED)
    n_p: float = param('1', 0.0, 1000.0, doc='pitch gear ratio (72)', source=_DERIVED)
    n_t: float = param('1', 0.0, 1000.0, doc='yaw gear ratio (25)', source=_DERIVED)
    c_w: float = param('N*m*s/rad', 0.0, 100.0, doc='wheel-joint viscous damping',
                       source=_DERIVED)
    c_t: float = param('N*m*s/rad', 0.0, 100.0, doc='turntable-joint viscous damping',
                       source=_DERIVED)
    f_y: float = param('N*m*s/rad', 0.0, 100.0, doc='viscous yaw friction on heading rate',
                       source=_DERIVED)

    @classmethod
    def from_robot(cls, robot: RobotParams, *,
                   turntable_joint_damping: float | None = None) -> ThreeBodyParams:
        """The model parameters of this robot (``config/robot.yaml``).

        Heights in :class:`RobotParams` are above the ground; here above the axle.

        :param robot: physical parameters.
        :param turntable_joint_damping: c_t [N*m*s/rad]; ``None``:
            ``robot.drive.turntable_joint_damping``.
        """
        w, fr, tt, dr = robot.wheel, robot.frame, robot.turntable, robot.drive
        c_t = dr.turntable_joint_damping if turntable_joint_damping is None \
            else float(turntable_joint_damping)
        return cls(g=robot.gravity, r_w=w.radius, m_w=w.mass, I_ws=w.spin_inertia,
                   I_wd=w.diametral_inertia, m_f=fr.mass, l_f=fr.com_height - w.radius,
                   I_fx=fr.inertia_x, I_fy=fr.inertia_y, I_fz=fr.inertia_z, m_t=tt.mass,
                   l_t=tt.com_height - w.radius, I_txy=tt.inertia_xy, I_tz=tt.inertia_z,
                   J_p=dr.pitch_gear_ratio ** 2 * dr.pitch_rotor_inertia,
                   J_y=dr.yaw_gear_ratio ** 2 * dr.yaw_rotor_inertia,
                   n_p=dr.pitch_gear_ratio, n_t=dr.yaw_gear_ratio,
                   c_w=dr.wheel_joint_damping, c_t=c_t, f_y=dr.yaw_viscous_friction)

    def values(self) -> tuple[float, ...]:
        """Values in the order of ``threebody_generated.PARAMETERS``."""
        return tuple(float(getattr(self, name)) for name in gen.PARAMETERS)


def upright_rolling_state(omega: float, *, heading: float = 0.0) -> np.ndarray:
    """State of straight upright rolling at wheel speed ``omega`` [rad/s] (12-vector)."""
    x = np.zeros(12)
    x[0] = heading
    x[10] = omega
    return x


class ThreeBodyModel:
    """The nonlinear three-body model with numpy conveniences (analysis, tests).

    :param params: model parameters (:meth:`ThreeBodyParams.from_robot`).
    """

    def __init__(self, params: ThreeBodyParams) -> None:
        self.params = params
        self._values = params.values()
        #: parameter-only coefficients of the generated code
        self.k = gen.constants(*self._values)
        (self._mass_forcing, self._accelerations, self._constrained,
         self._rk4) = gen.bind(self.k)

    def steady_wheel_torque(self, omega: float) -> float:
        """Pitch-motor torque [N*m, shaft] that keeps upright rolling at ``omega`` steady
        (it balances the wheel-joint damping): ``c_w * omega / n_p``."""
        p = self.params
        return p.c_w * omega / p.n_p if p.n_p > 0.0 else 0.0

    def mass_forcing(self, state: Sequence[float],
                     inputs: Sequence[float] = (0.0, 0.0, 0.0, 0.0)
                     ) -> tuple[np.ndarray, np.ndarray]:
        """``(M, f)`` of ``M udot = f`` at ``state`` [kg*m^2, N*m]."""
        phi, theta = state[1], state[2]
        out = self._mass_forcing(math.sin(phi), math.cos(phi), math.sin(theta),
                               math.cos(theta), *state[7:12], *inputs)
        m = np.zeros((5, 5))
        idx = 0
        for i in range(5):
            for j in range(i, 5):
                m[i, j] = m[j, i] = out[idx]
                idx += 1
        return m, np.array(out[15:20], dtype=float)

    def accelerations(self, state: Sequence[float] | np.ndarray,
                      inputs: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0, 0.0),
                      free: Sequence[bool] = (True, True, True)) -> tuple[float, ...]:
        """``udot`` [rad/s^2].

        :param free: ``(heading rate, pitch rate and wheel speed, turntable speed)``; a held
            group (false) keeps zero acceleration (roll is always free).
        """
        phi, theta = state[1], state[2]
        return cast(tuple[float, ...],
                    self._accelerations(math.sin(phi), math.cos(phi), math.sin(theta),
                                        math.cos(theta), *state[7:12], *inputs, *free))

    def derivative(self, state: Sequence[float] | np.ndarray,
                   inputs: Sequence[float] | np.ndarray = (0.0, 0.0, 0.0, 0.0),
                   free: Sequence[bool] = (True, True, True)) -> np.ndarray:
        """``Xdot`` of the 12-vector state (see the module docstring)."""
        u = state[7:12]
        acc = self.accelerations(state, inputs, free)
        v = self.params.r_w * (u[2] + u[3])
        psi = state[0]
        return np.array([u[0], u[1], u[2], u[3], u[4], v * math.cos(psi), v * math.sin(psi),
                         *acc])

    def hold_forces(self, state: Sequence[float], inputs: Sequence[float],
                    free: Sequence[bool]) -> tuple[float, float]:
        """Generalized forces ``(heading, turntable)`` [N*m] that keep held speeds at zero
        acceleration (0 for a free one); ``inputs`` should exclude the held contact's torque."""
        phi, theta = state[1], state[2]
        out = self._constrained(math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta),
                                *state[7:12], *inputs, *free)
        return out[5], out[6]

    def rk4_step(self, state: Sequence[float], h: float,
                 wheel_torque: Sequence[float] = (0.0, 0.0, 0.0),
                 turntable_torque: Sequence[float] = (0.0, 0.0, 0.0),
                 friction: Sequence[float] = (0.0, 0.0),
                 free: Sequence[bool] = (True, True, True)) -> list[float]:
        """One classical RK4 step [s] (the plant's integrator), motor torques at the step's
        start, middle and end, friction ``(T_y, T_t)`` constant."""
        x = [float(v) for v in state]      # plain floats: numpy scalars are ~10x slower
        return list(self._rk4(float(h), *x, self.params.r_w, *map(float, wheel_torque),
                              *map(float, turntable_torque), *map(float, friction), *free))

    def simulate(self, state: Sequence[float], duration: float, h: float,
                 wheel_torque: float = 0.0, turntable_torque: float = 0.0,
                 every: int = 1) -> np.ndarray:
        """Fixed-step RK4 with constant torques; rows: the state every ``every`` steps,
        the initial state first."""
        n = int(round(duration / h))
        h = float(h)
        x = [float(v) for v in state]      # plain floats: numpy scalars are ~10x slower
        out = [list(x)]
        w, g = (float(wheel_torque),) * 3, (float(turntable_torque),) * 3
        for i in range(1, n + 1):
            x = list(self._rk4(h, *x, self.params.r_w, *w, *g, 0.0, 0.0, True, True, True))
            if i % every == 0:
                out.append(x)
        return np.array(out)

    def energy(self, state: Sequence[float]) -> float:
        """Kinetic (rotors included) + potential energy [J]."""
        phi, theta = state[1], state[2]
        trig = (math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta))
        # (mypy miscounts a variable-length tuple unpacked before other arguments)
        value = gen.energy(*self._values, *trig, *state[7:12])  # type: ignore[call-arg]
        return cast(float, value)

    def body_rates(self, state: Sequence[float]) -> tuple[float, float, float]:
        """Frame angular velocity in frame axes (rate gyros) [rad/s]."""
        phi, theta = state[1], state[2]
        return cast(tuple[float, float, float],
                    gen.body_rates(math.sin(phi), math.cos(phi), math.sin(theta),
                                   math.cos(theta), state[7], state[8], state[9]))

    def jacobian(self, state: Sequence[float], inputs: Sequence[float] = (0.0, 0.0, 0.0, 0.0),
                 free: Sequence[bool] = (True, True, True), *, step: float = 1e-6
                 ) -> tuple[np.ndarray, np.ndarray]:
        """Numerical (central-difference) Jacobians ``(dXdot/dX 12x12, dXdot/dinputs 12x4)``."""
        x0 = np.asarray(state, dtype=float)
        u0 = np.asarray(inputs, dtype=float)
        a = np.zeros((12, 12))
        b = np.zeros((12, 4))
        for i in range(12):
            d = np.zeros(12)
            d[i] = step
            a[:, i] = (self.derivative(x0 + d, u0, free) - self.derivative(x0 - d, u0, free)) \
                / (2.0 * step)
        for i in range(4):
            d = np.zeros(4)
            d[i] = step
            b[:, i] = (self.derivative(x0, u0 + d, free) - self.derivative(x0, u0 - d, free)) \
                / (2.0 * step)
        return a, b
