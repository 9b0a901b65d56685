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
about the point it crosses itself (``theta = pi/2``, a heading extreme).

**Entry: the swing centred on the turntable's rest point.**  The turntable's speed follows
the heading turned since it was at rest (the tire's yaw friction, measured on the
results page), so the swing is centred on the heading at entry: ``psi_0`` is the present
heading, ``theta = w t`` and the amplitude ramps in, ``a(t) = a s(t / T_r)``, ``s(u) = (1 -
cos(pi u)) / 2`` (``s = 1`` for ``u >= 1``), ``T_r = ramp_periods`` figure periods.  At
entry ``a(0) = a'(0) = 0``: the heading setpoint starts continuous and at rest.  During the
ramp ``J_0(a(t)) > 0``, so the path does not close: the robot runs ahead along ``psi_0`` by
``v int J_0(a(t)) dt`` and the lateral swing ends off its mean.  The ramp is compensated,
not left to the centre loop: :func:`design_figure_eight` integrates the nominal path
through the ramp and takes the centre of the figure it settles on
(:attr:`FigureEightDesign.centre_offset`, figure axes, from the entry point); that is the
point held (:attr:`FigureEightDesign.entry_distance`, the nominal path's largest distance
from the entry point, is what the scenario's bound is measured against).

**Turntable centring.**  Gyro bias and friction asymmetry move the turntable's rest point
off the swing's centre over a long hold.  The mean turntable speed over one figure period
``m`` obeys, about the centred figure, ``m = s_t (psi_0 - psi_rest)`` with ``s_t =
turntable_slope`` [rad/s per rad] (measured, negative).  The axis turns as
``psi_0' = -k_c m / s_t``, so ``m' = -k_c m``: a first-order loop of rate ``k_c =
w_n / centring_separation``, ``w_n`` the centre loop's natural frequency, so the two
loops are separated by that ratio in bandwidth (the centre loop sees the axis as a slow
rotation of its frame).  It acts once one period of turntable samples is there.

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

Inputs are the robot's own estimate and its yaw-motor tachometer only
(:class:`unicycle_viz.dead_reckoning.OdometryPose` fields: position, heading unused,
speed; the measured turntable speed), never the truth; outputs a wheel-speed and a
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
           'StationKeeper', 'place_poles', 'ramp', 'SWING', 'DAMPING']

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
    ramp_periods: float = param('', 0.05, 2.0,
                                doc='entry: the heading swing ramps in over this many figure '
                                    'periods',
                                source='short: the ramp moves the figure ahead by v int J0(a)')
    turntable_slope: float = param('rad/s per rad', -20.0, -0.5,
                                   doc='turntable speed per rad of heading turned, at the '
                                       'hold speed (the centring law\'s plant gain)',
                                   source='measured: docs/results/station_keeping.md, '
                                          'turntable table')
    centring_separation: float = param('', 2.0, 100.0,
                                       doc='centre loop natural frequency over the turntable '
                                           'centring rate',
                                       source='time-scale separation of the two loops')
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
    :param peak_heading_rate: w (a + 3 e), or more if the ramp turns faster [rad/s]
    :param radius: largest distance of the nominal path from its centre [m]
    :param half_width: largest distance across the figure's axis [m]
    :param half_length: largest distance along it [m]
    :param gains: ``(k_e, k_i)`` of ``u = -k_e err - k_i integral`` [1/s, 1/s^2] (the
        centre's velocity demand per axis)
    :param centre_frequency: natural frequency of the centre loop [rad/s]
    :param ramp_time: T_r, the swing's ramp-in time [s]
    :param centre_offset: centre of the figure the nominal path settles on after the ramp,
        from the entry point, figure axes (along ``psi_0``, across) [m]
    :param entry_distance: largest distance of the nominal path (ramp included) from the
        entry point [m]
    :param turntable_slope: s_t [rad/s per rad]
    :param centring_rate: k_c [1/s]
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
    ramp_time: float
    centre_offset: tuple[float, float]
    entry_distance: float
    turntable_slope: float
    centring_rate: float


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
    return _path(speed, swing * np.sin(theta), 2 * math.pi / frequency / samples)


def _path(speed: float, psi: np.ndarray, dt: float) -> np.ndarray:
    """The path from the origin at ``speed`` [m/s] along headings ``psi`` [rad] sampled
    every ``dt`` [s] (trapezoidal, as the dead reckoning), (n, 2) [m]."""
    vel = speed * np.column_stack([np.cos(psi), np.sin(psi)])
    return np.vstack([np.zeros(2), np.cumsum(0.5 * dt * (vel[1:] + vel[:-1]), axis=0)])


def ramp(u: float) -> float:
    """The swing's ramp-in factor s(u) [1] at ``u = t / T_r``: ``(1 - cos(pi u)) / 2`` on
    [0, 1], 0 before, 1 after (s(0) = s'(0) = 0, s(1) = 1, s'(1) = 0)."""
    if u <= 0.0:
        return 0.0
    if u >= 1.0:
        return 1.0
    return 0.5 * (1.0 - math.cos(math.pi * u))


def _entry_path(speed: float, swing: float, frequency: float, ramp_time: float,
                dt: float = 0.02) -> tuple[np.ndarray, np.ndarray, float]:
    """The nominal path from the entry point through the ramp and one steady period on,
    figure axes [m], (n, 2), the centre it settles on (the mean over that period) and the
    peak heading rate on the way [rad/s]."""
    period = 2 * math.pi / frequency
    t = np.arange(0.0, ramp_time + period + 0.5 * dt, dt)
    amp = swing * np.array([ramp(u) for u in t / ramp_time])
    psi = amp * np.sin(frequency * t)
    path = _path(speed, psi, dt)
    steady = path[t >= ramp_time]
    return path, steady[:-1].mean(axis=0), float(np.max(np.abs(np.diff(psi))) / dt)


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
    ramp_time = params.ramp_periods * 2 * math.pi / w
    entry, offset, entry_rate = _entry_path(v, SWING, w, ramp_time)
    return FigureEightDesign(
        wheel_speed=params.wheel_speed, speed=v, swing=SWING, frequency=w,
        period=2 * math.pi / w, max_correction=e,
        peak_heading_rate=max(w * SWING, entry_rate) + 3.0 * w * e,
        radius=float(np.max(np.hypot(path[:, 0], path[:, 1]))),
        half_width=float(np.max(np.abs(path[:, 1]))),
        half_length=float(np.max(np.abs(path[:, 0]))),
        gains=(float(k[1]), float(k[0])), centre_frequency=wn, ramp_time=ramp_time,
        centre_offset=(float(offset[0]), float(offset[1])),
        entry_distance=float(np.max(np.hypot(entry[:, 0], entry[:, 1]))),
        turntable_slope=params.turntable_slope,
        centring_rate=wn / params.centring_separation)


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
        self._window_len = max(1, round(design.period / period))
        self._active = False
        self.hold_point = (0.0, 0.0)
        self.enter(0.0, 0.0, Setpoint(d.wheel_speed, 0.0))
        self._active = False

    @property
    def active(self) -> bool:
        """Holding."""
        return self._active

    @property
    def axis(self) -> float:
        """The figure's axis psi_0 [rad]: the swing's centre heading."""
        return self._axis

    @property
    def turntable_mean(self) -> float:
        """Mean measured turntable speed over the last figure period [rad/s] (``nan``
        until a period of samples is there)."""
        if len(self._turntable) < self._window_len:
            return math.nan
        return self._turntable_sum / len(self._turntable)

    def enter(self, x: float, y: float, setpoint: Setpoint) -> None:
        """Start holding at the estimated position ``(x, y)`` [m] from the present setpoint:
        its heading is the swing's centre psi_0 (no heading jump), the swing ramps in."""
        self._active = True
        self.hold_point = (x, y)
        self._axis = setpoint.heading
        off = self.design.centre_offset
        c, s = math.cos(self._axis), math.sin(self._axis)
        # the centre held: where the nominal path through the ramp settles
        self._target = (x + c * off[0] - s * off[1], y + s * off[0] + c * off[1])
        self._k = 0
        self._nominal = np.zeros(2)
        self._last_nominal_velocity: np.ndarray | None = None
        self._integral = np.zeros(2)
        self._window: deque[np.ndarray] = deque()
        self._window_sum = np.zeros(2)
        self._turntable: deque[float] = deque()
        self._turntable_sum = 0.0
        self.corrections = (0.0, 0.0)

    def leave(self) -> None:
        """Stop holding (the commander takes over from the present setpoint)."""
        self._active = False

    def centre_error(self, x: float, y: float) -> tuple[float, float]:
        """The estimated figure centre minus the centre held, figure axes [m]."""
        c, s = math.cos(self._axis), math.sin(self._axis)
        off = self.design.centre_offset
        px, py = self._nominal[0] - off[0], self._nominal[1] - off[1]   # from the centre
        dx = x - self._target[0] - (c * px - s * py)
        dy = y - self._target[1] - (s * px + c * py)
        return c * dx + s * dy, -s * dx + c * dy

    def _centre_turntable(self, turntable_speed: float) -> None:
        """The centring law: one period's mean turntable speed turns the axis."""
        if not math.isfinite(turntable_speed):
            return
        self._turntable.append(turntable_speed)
        self._turntable_sum += turntable_speed
        if len(self._turntable) > self._window_len:
            self._turntable_sum -= self._turntable.popleft()
        mean = self.turntable_mean
        if math.isfinite(mean):
            d = self.design
            self._axis -= self.period * d.centring_rate * mean / d.turntable_slope

    def step(self, x: float, y: float, speed: float,
             turntable_speed: float = math.nan) -> Setpoint:
        """The demand for the next sample from this sample's estimate.

        :param x: estimated position x [m, odom]
        :param y: estimated position y [m, odom]
        :param speed: estimated contact speed [m/s] (a non-finite one counts as the
            nominal speed)
        :param turntable_speed: measured turntable speed relative to the frame [rad/s]
            (a non-finite one is left out of the centring law's mean)
        :raises RuntimeError: when not holding
        """
        if not self._active:
            raise RuntimeError('StationKeeper.step while not holding: call enter() first')
        d, T = self.design, self.period
        t = self._k * T
        theta = d.frequency * t
        amp = d.swing * ramp(t / d.ramp_time)
        # nominal path (figure axes), trapezoidal as the dead reckoning
        v = speed if math.isfinite(speed) else d.speed
        vel = v * np.array([math.cos(amp * math.sin(theta)), math.sin(amp * math.sin(theta))])
        if self._last_nominal_velocity is not None:
            self._nominal += 0.5 * T * (self._last_nominal_velocity + vel)
        self._last_nominal_velocity = vel
        if math.isfinite(x) and math.isfinite(y):
            sample = np.array(self.centre_error(x, y))
            self._window.append(sample)
            self._window_sum += sample
            if len(self._window) > self._window_len:
                self._window_sum -= self._window.popleft()
        self._centre_turntable(turntable_speed)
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
        t_next = self._k * T
        theta_next = d.frequency * t_next
        fade = ramp(t_next / d.ramp_time)       # the corrections ramp in with the swing
        heading = (self._axis + d.swing * fade * math.sin(theta_next)
                   + fade * (corr[0] * math.sin(theta_next)
                             + corr[1] * math.cos(2 * theta_next)))
        return Setpoint(d.wheel_speed, heading)
