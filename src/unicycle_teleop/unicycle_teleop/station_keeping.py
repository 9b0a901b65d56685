"""Station keeping while always rolling: a figure-eight held on a point of the floor.

The robot cannot stop (roll is uncontrollable at zero wheel speed, ch 2), and it cannot
circle for long either: every radian of heading it turns is paid for by the turntable
(the yaw reaction torque), so a steady orbit spins the turntable up without bound (on the
nonlinear plant at 1 rad/s wheel speed and 0.1-0.2 rad/s heading rate, about 0.7 rad/s of
turntable speed per second).  A path whose heading swings back and forth instead keeps the
turntable bounded.  The strategy here is the smallest closed such path at constant speed:

**Nominal figure-eight.**  With the wheel speed held at Omega_h (contact speed
``v = r_w Omega_h``) and the heading ``psi(t) = psi_0 + a sin(theta)``, ``theta = w t +
theta_0``, the mean velocity over a period is ``v J_0(a)`` along ``psi_0`` and zero across
it (the Jacobi-Anger expansion: ``cos(a sin theta) = J_0(a) + 2 sum J_2k(a) cos 2k theta``,
``sin(a sin theta) = 2 sum J_2k+1(a) sin (2k+1) theta``).  With ``a = j_0,1 = 2.4048`` (the
first zero of J_0) the path closes: a figure-eight (x at 2w, y at w, a 1:2 Lissajous curve)
about the point it crosses itself at ``theta = pi/2``.  The robot enters there, at the
present heading, so its heading setpoint is continuous and at rest on entry.

**Frequency from the heading-rate limit.**  The heading setpoint's rate peaks at
``w (a + e_1 + 2 e_2)`` with the corrections below at their bound ``e``; it is held to a
fraction of ``teleop.shaping.heading_rate_limit`` (the rate the lateral loop is asked to
follow): ``w = fraction * limit / (a + 3 e)``.  The figure's size follows, ``~v / w``
(half-width ``2 J_1(a) v / w``, half-length ``J_2(a) v / w`` to first harmonic);
:attr:`FigureEightDesign.radius` is the nominal path's largest distance from its centre,
integrated numerically.

**Centre correction from the estimate.**  The figure's centre is estimated from the
robot's own dead reckoning: ``c = P + (p_est - p_nom)``, ``P`` the hold point (the
estimated position at entry) and ``p_nom`` the nominal path integrated with the estimated
speed and the nominal heading, so that only the heading's departure from its profile moves
the estimated centre.  It is steered back to P by two heading corrections,
``psi = psi_nom + e_1 sin(theta) + e_2 cos(2 theta)``: averaged over a period (small e)
they move the centre at ``v (-J_1(a) e_1, J_2(a) e_2)`` in the figure's axes (along
``psi_0``, across it), independently.  Each axis is then a double integrator (centre
error and its integral: the integral rejects a steady drift, e.g. a heading-loop lag that
shortens the swing), closed by pole placement at a natural frequency
``2 pi / (N * period)`` -- N periods, so the averaging holds -- with damping 0.8.  The
placement is :func:`place_poles`, Ackermann's formula: the commander designs at
start-up, and ``scipy.signal`` would cost its process 0.7-2 s of import (a test checks
it against :func:`scipy.signal.place_poles`).  The corrections are clamped to ``+-e``
and the integral stops while clamped.

Inputs are the robot's own estimate only (:class:`unicycle_viz.dead_reckoning.OdometryPose`
fields: position, heading unused, speed), never the truth; outputs a wheel-speed and a
heading demand.  No ROS import.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass

import numpy as np
from scipy.special import jn_zeros, jv

from unicycle_model.paramset import ParamSet, param
from unicycle_model.signals import Setpoint

__all__ = ['StationKeepingParams', 'FigureEightDesign', 'design_figure_eight',
           'StationKeeper', 'place_poles', 'SWING', 'DAMPING']

#: Heading swing a [rad]: the first zero of J_0, so the figure-eight has no mean drift.
SWING = float(jn_zeros(0, 1)[0])
#: Damping ratio of the centre-correction loop [1].
DAMPING = 0.8


@dataclass(frozen=True)
class StationKeepingParams(ParamSet):
    """``teleop.station_keeping.*``: the hold mode's figure-eight."""

    wheel_speed: float = param('rad/s', 0.5, 5.7, doc='wheel speed held while station keeping',
                               source='low end of the 0.5-5.7 rad/s range (ch 5): the '
                                      'figure scales with it')
    rate_fraction: float = param('', 0.1, 1.0,
                                 doc='peak heading-setpoint rate, as a fraction of '
                                     'teleop.shaping.heading_rate_limit',
                                 source='design margin below the limit')
    max_correction: float = param('rad', 0.0, 0.5,
                                  doc='bound on each centre-correction amplitude e_1, e_2',
                                  source='small against the swing a = 2.405 rad (averaging)')
    centre_periods: float = param('', 1.0, 20.0,
                                  doc='centre-correction loop: natural period in figure '
                                      'periods',
                                  source='averaging: slower than one figure')
    hold_at_start: bool = param('', doc='hold from step 0 (a scenario of the hold mode)',
                                source='scenario switch', default=False)


@dataclass(frozen=True)
class FigureEightDesign:
    """The figure-eight and its centre loop, designed from the parameters.

    :param wheel_speed: Omega_h [rad/s]
    :param speed: nominal contact speed v = r_w Omega_h [m/s]
    :param swing: heading swing a [rad] (:data:`SWING`)
    :param frequency: w [rad/s]
    :param period: 2 pi / w [s]
    :param max_correction: bound e on e_1, e_2 [rad]
    :param peak_heading_rate: w (a + 3 e) [rad/s]
    :param radius: largest distance of the nominal path from its centre [m]
    :param half_width: largest distance across the figure's axis [m]
    :param half_length: largest distance along it [m]
    :param gains: ``(k_e, k_i)`` of ``u = -k_e err - k_i integral`` [1/s, 1/s^2] (the
        centre's velocity demand per axis)
    :param centre_frequency: natural frequency of the centre loop [rad/s]
    """

    wheel_speed: float
    speed: float
    swing: float
    frequency: float
    period: float
    max_correction: float
    peak_heading_rate: float
    radius: float
    half_width: float
    half_length: float
    gains: tuple[float, float]
    centre_frequency: float


def place_poles(a: np.ndarray, b: np.ndarray, poles: list[complex]) -> np.ndarray:
    """State feedback ``K`` (``u = -K x``) placing the poles of ``A - B K`` of a
    single-input system (Ackermann's formula: ``K = [0 ... 1] C^-1 phi(A)``, ``C`` the
    controllability matrix, ``phi`` the desired characteristic polynomial).

    :param a: A (n, n)
    :param b: B (n, 1)
    :param poles: the n poles (complex ones in conjugate pairs)
    :raises ValueError: for an uncontrollable pair
    """
    n = a.shape[0]
    ctrb = np.hstack([np.linalg.matrix_power(a, i) @ b for i in range(n)])
    if np.linalg.matrix_rank(ctrb) < n:
        raise ValueError('place_poles: (A, B) is not controllable')
    coeffs = np.real(np.poly(poles))
    phi = sum(c * np.linalg.matrix_power(a, n - i) for i, c in enumerate(coeffs))
    last = np.zeros((1, n))
    last[0, -1] = 1.0
    return np.asarray(last @ np.linalg.solve(ctrb, phi))


def _nominal_path(speed: float, swing: float, frequency: float,
                  samples: int = 4096) -> np.ndarray:
    """One period of the nominal path from the crossing point, figure axes [m], (n, 2)."""
    theta = math.pi / 2 + np.linspace(0.0, 2 * math.pi, samples + 1)
    psi = swing * np.sin(theta)
    dt = 2 * math.pi / frequency / samples
    vel = speed * np.column_stack([np.cos(psi), np.sin(psi)])
    steps = 0.5 * dt * (vel[1:] + vel[:-1])
    return np.vstack([np.zeros(2), np.cumsum(steps, axis=0)])


def design_figure_eight(params: StationKeepingParams, heading_rate_limit: float,
                        wheel_radius: float) -> FigureEightDesign:
    """The figure-eight for these parameters.

    :param params: ``teleop.station_keeping.*``
    :param heading_rate_limit: ``teleop.shaping.heading_rate_limit`` [rad/s]
    :param wheel_radius: r_w [m] (``robot.wheel.radius``)
    :raises ValueError: for a non-positive limit or radius
    """
    if not (math.isfinite(heading_rate_limit) and heading_rate_limit > 0.0):
        raise ValueError(f'heading_rate_limit = {heading_rate_limit!r} must be a positive '
                         'finite number [rad/s]')
    if not (math.isfinite(wheel_radius) and wheel_radius > 0.0):
        raise ValueError(f'wheel_radius = {wheel_radius!r} must be a positive finite number [m]')
    e = params.max_correction
    peak = params.rate_fraction * heading_rate_limit
    w = peak / (SWING + 3.0 * e)
    v = wheel_radius * params.wheel_speed
    path = _nominal_path(v, SWING, w)
    # the crossing point is the centre (the path is point-symmetric about it)
    wn = w / params.centre_periods          # natural period: centre_periods figures
    re = -DAMPING * wn
    im = wn * math.sqrt(1.0 - DAMPING ** 2)
    # state (integral of the error, error), input: the centre's velocity
    a = np.array([[0.0, 1.0], [0.0, 0.0]])
    b = np.array([[0.0], [1.0]])
    k = place_poles(a, b, [complex(re, im), complex(re, -im)])[0]
    return FigureEightDesign(
        wheel_speed=params.wheel_speed, speed=v, swing=SWING, frequency=w,
        period=2 * math.pi / w, max_correction=e, peak_heading_rate=w * (SWING + 3.0 * e),
        radius=float(np.max(np.hypot(path[:, 0], path[:, 1]))),
        half_width=float(np.max(np.abs(path[:, 1]))),
        half_length=float(np.max(np.abs(path[:, 0]))),
        gains=(float(k[1]), float(k[0])), centre_frequency=wn)


class StationKeeper:
    """The hold mode's figure-eight about the estimated position at entry.

    :param design: :func:`design_figure_eight`
    :param period: sample period T [s]
    """

    def __init__(self, design: FigureEightDesign, period: float) -> None:
        if not (math.isfinite(period) and period > 0.0):
            raise ValueError(f'period = {period!r} must be a positive finite number [s]')
        self.design = design
        self.period = period
        d = design
        # centre velocity per unit correction, figure axes: (-v J1(a), v J2(a))
        self._authority = (-d.speed * float(jv(1, d.swing)), d.speed * float(jv(2, d.swing)))
        self._active = False
        self.hold_point = (0.0, 0.0)
        self._axis = 0.0
        self._k = 0
        self._nominal = np.zeros(2)
        self._last_nominal_velocity: np.ndarray | None = None
        self._integral = np.zeros(2)
        self._window: deque[np.ndarray] = deque()
        self._window_sum = np.zeros(2)
        self._window_len = max(1, round(design.period / period))
        self.corrections = (0.0, 0.0)

    @property
    def active(self) -> bool:
        """Holding."""
        return self._active

    def enter(self, x: float, y: float, setpoint: Setpoint) -> None:
        """Start holding at the estimated position ``(x, y)`` [m] from the present setpoint
        (its heading is the figure's crossing heading: no heading jump)."""
        self._active = True
        self.hold_point = (x, y)
        self._axis = setpoint.heading - self.design.swing
        self._k = 0
        self._nominal = np.zeros(2)
        self._last_nominal_velocity = None
        self._integral = np.zeros(2)
        self._window.clear()
        self._window_sum = np.zeros(2)
        self.corrections = (0.0, 0.0)

    def leave(self) -> None:
        """Stop holding (the commander takes over from the present setpoint)."""
        self._active = False

    def centre_error(self, x: float, y: float) -> tuple[float, float]:
        """The estimated figure centre minus the hold point, figure axes [m]."""
        c, s = math.cos(self._axis), math.sin(self._axis)
        dx = x - self.hold_point[0] - (c * self._nominal[0] - s * self._nominal[1])
        dy = y - self.hold_point[1] - (s * self._nominal[0] + c * self._nominal[1])
        return c * dx + s * dy, -s * dx + c * dy

    def step(self, x: float, y: float, speed: float) -> Setpoint:
        """The demand for the next sample from this sample's estimate.

        :param x: estimated position x [m, odom]
        :param y: estimated position y [m, odom]
        :param speed: estimated contact speed [m/s] (a non-finite one counts as the
            nominal speed)
        :raises RuntimeError: when not holding
        """
        if not self._active:
            raise RuntimeError('StationKeeper.step while not holding: call enter() first')
        d, T = self.design, self.period
        theta = math.pi / 2 + d.frequency * self._k * T
        # nominal path, trapezoidal as the dead reckoning
        v = speed if math.isfinite(speed) else d.speed
        vel = v * np.array([math.cos(d.swing * math.sin(theta)),
                            math.sin(d.swing * math.sin(theta))])
        if self._last_nominal_velocity is not None:
            self._nominal += 0.5 * T * (self._last_nominal_velocity + vel)
        self._last_nominal_velocity = vel
        if math.isfinite(x) and math.isfinite(y):
            sample = np.array(self.centre_error(x, y))
            self._window.append(sample)
            self._window_sum += sample
            if len(self._window) > self._window_len:
                self._window_sum -= self._window.popleft()
        err = self._window_sum / max(1, len(self._window))
        k_e, k_i = d.gains
        corr = [0.0, 0.0]
        for i in range(2):
            u = -k_e * err[i] - k_i * self._integral[i]       # centre velocity [m/s]
            e = u / self._authority[i]
            clamped = min(d.max_correction, max(-d.max_correction, e))
            if clamped == e:
                self._integral[i] += T * err[i]
            corr[i] = clamped
        self.corrections = (corr[0], corr[1])
        self._k += 1
        theta_next = math.pi / 2 + d.frequency * self._k * T
        heading = (self._axis + d.swing * math.sin(theta_next)
                   + corr[0] * math.sin(theta_next) + corr[1] * math.cos(2 * theta_next))
        return Setpoint(d.wheel_speed, heading)
