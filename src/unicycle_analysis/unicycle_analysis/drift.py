"""The robot's own estimate of its heading and position, its drift from the truth, and the
drift the sensor model predicts.  No ROS dependency.

The robot has no heading or position sensor (ch 2): it integrates the yaw-rate gyro for
its heading and the wheel speed along that heading for its position
(:class:`unicycle_viz.dead_reckoning.DeadReckoning`, whose heading is the lateral
controller's own :class:`unicycle_model.heading.HeadingEstimator`).  :func:`own_estimate`
recomputes that estimate from a run's recorded sensor samples (``imu``, ``joint_states``):
the same class on the same samples gives the same numbers, so a bag judged twice is judged
the same (the live ``/unicycle/odom`` of the robot view is not waited for by the lockstep
master, so under heavy load it can miss a step; it stays a display).

:class:`DriftModel` predicts the estimate's error from the sensor model
(:class:`unicycle_model.params.SensorParams`, the plant's sensor lines,
``unicycle_plant.sensors``).  Heading error ``e = psi_hat - psi`` of the trapezoidal
integration of ``r_m = r + b + n`` over ``t = N T``:

* initial gyro bias ``b_0``: ``E[e] = b_0 t`` (linear growth);
* bias random walk ``b[k+1] = b[k] + q sqrt(T) w_k`` (rate random walk): the integral of a
  Wiener process, ``std = q t^(3/2) / sqrt(3)``;
* white rate noise of std ``sigma_r`` per sample (angle random walk): the trapezoid weights
  ``T/2, T, ..., T, T/2`` give ``std = sigma_r T sqrt(N - 1/2) ~ sigma_r sqrt(T t)``;
* rate quantization of step ``Delta_r`` (uniform, independent from sample to sample): as
  white noise of std ``Delta_r / sqrt(12)``;
* not accumulating: the 8 Hz anti-aliasing filter delays the measured rate by its group
  delay ``tau = sqrt(2) / (2 pi f_c)`` (2nd-order Butterworth at DC) and the sampling
  resolves a rate change to one period, so while the robot turns the estimate lags by up
  to ``(tau + T) |r|`` (an allowance from the run's own measured rate, :meth:`DriftModel.
  heading_allowance`).

Position error (contact point, metres), at speed ``v`` along the path: across the path the
heading error integrates, ``E = v b_0 t^2 / 2``, rate random walk ``std = v q sqrt(t^5/20)``,
angle random walk ``std = v sigma_r sqrt(T t^3 / 3)``; along the path the speed
``r_w (thetadot + Omega)`` carries the pitch-rate gyro's and the wheel tachometer's white
noise (and quantization), ``std = r_w sqrt((sigma_r^2 + sigma_w^2) T t)``; the filters'
lag on the speed is an allowance ``tau |v|``.  The envelope is the mean plus ``k`` standard
deviations plus the allowance (``k = 3`` by default).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from unicycle_bag.run_series import RunSeries
from unicycle_model.heading import HeadingEstimator
from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement
from unicycle_viz.dead_reckoning import DeadReckoning

__all__ = ['OwnEstimate', 'own_heading', 'own_estimate', 'DriftModel', 'RunDrift',
           'run_drift']

#: envelope width in standard deviations of the random terms
SIGMAS = 3.0


@dataclass(frozen=True)
class OwnEstimate:
    """The robot's own estimate at every plant step of a run.

    :param heading: believed heading [rad, CCW, not wrapped]
    :param x: believed contact-point x [m, floor frame] (NaN without a wheel radius)
    :param y: believed contact-point y [m, floor frame]
    """

    heading: np.ndarray
    x: np.ndarray
    y: np.ndarray


def own_heading(run: RunSeries, initial_heading: float | None = None,
                period: float | None = None) -> np.ndarray:
    """The heading the robot believes at every step [rad]: the recorded yaw-rate gyro
    integrated by :class:`~unicycle_model.heading.HeadingEstimator` (the lateral
    controller's estimator).

    :param run: the run (its ``imu['yaw_rate']``; a run without it gives NaN)
    :param initial_heading: where the robot was placed [rad]; default the truth's heading
        at the first step (the placement, as the robot view starts its dead reckoning)
    :param period: integration period [s]; default the run's sample spacing.  The lateral
        controller integrates at ``1 / sensors.sample_rate``
        (:attr:`~unicycle_model.params.RobotParams.sample_period_s`), the stamps lie on
        the integer-ns grid: the two differ by less than 1e-8 relative
    """
    n = run.steps
    if n == 0 or not np.any(np.isfinite(run.imu['yaw_rate'])):
        return np.full(n, np.nan)
    start = float(run.truth['heading'][0]) if initial_heading is None else initial_heading
    est = HeadingEstimator(run.period if period is None else period, start)
    return np.array([est.update(r) for r in run.imu['yaw_rate'].tolist()])


def own_estimate(run: RunSeries, wheel_radius: float, initial_heading: float | None = None,
                 period: float | None = None) -> OwnEstimate:
    """The robot's dead-reckoned pose at every step, from the recorded ``imu`` and
    ``joint_states`` samples (:class:`~unicycle_viz.dead_reckoning.DeadReckoning`).

    The estimate starts at the truth's position of the first step (the placement; the
    plant starts at the floor's origin) and at ``initial_heading`` (default the truth's).

    :param run: the run
    :param wheel_radius: rolling radius r_w [m] (``robot.wheel.radius``)
    :param initial_heading: where the robot was placed [rad]
    :param period: integration period [s] (:func:`own_heading`)
    """
    n = run.steps
    nan = np.full(n, np.nan)
    if n == 0 or not np.any(np.isfinite(run.imu['yaw_rate'])):
        return OwnEstimate(nan, nan.copy(), nan.copy())
    start = float(run.truth['heading'][0]) if initial_heading is None else initial_heading
    dr = DeadReckoning(run.period if period is None else period, wheel_radius, start)
    x0, y0 = float(run.truth['x'][0]), float(run.truth['y'][0])
    heading, x, y = np.empty(n), np.empty(n), np.empty(n)
    m = math.nan
    for k, (pr, yr, ws) in enumerate(zip(run.imu['pitch_rate'].tolist(),
                                         run.imu['yaw_rate'].tolist(),
                                         run.joints['wheel_speed'].tolist())):
        pose = dr.update(Measurement(m, pr, yr, m, m, ws, m))
        heading[k], x[k], y[k] = pose.heading, x0 + pose.x, y0 + pose.y
    return OwnEstimate(heading, x, y)


def _nonneg(name: str, value: float, unit: str) -> float:
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f'{name} = {value!r} must be a finite number >= 0 [{unit}]')
    return float(value)


@dataclass(frozen=True)
class DriftModel:
    """The predicted drift of the robot's own estimate (module docstring: the formulas).

    :param period: sample period T [s]
    :param bias_initial: initial yaw-gyro bias b_0 [rad/s] (signed)
    :param bias_walk: bias random-walk intensity q [rad/s/sqrt(s)]
    :param rate_noise: rate-gyro white noise sigma_r per sample [rad/s] (yaw and pitch)
    :param speed_noise: wheel tachometer white noise sigma_w per sample [rad/s]
    :param wheel_radius: rolling radius r_w [m]
    :param antialias_hz: anti-aliasing filter cut-off f_c [Hz]
    :param rate_step: rate-gyro A/D quantization step [rad/s] (0: none)
    :param speed_step: tachometer A/D quantization step [rad/s] (0: none)
    :raises ValueError: naming a parameter out of range
    """

    period: float
    bias_initial: float
    bias_walk: float
    rate_noise: float
    speed_noise: float
    wheel_radius: float
    antialias_hz: float
    rate_step: float = 0.0
    speed_step: float = 0.0

    def __post_init__(self) -> None:
        for name, unit in (('period', 's'), ('wheel_radius', 'm'), ('antialias_hz', 'Hz')):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                raise ValueError(f'{name} = {value!r} must be a positive finite number [{unit}]')
        if not math.isfinite(self.bias_initial):
            raise ValueError(f'bias_initial = {self.bias_initial!r} must be finite [rad/s]')
        _nonneg('bias_walk', self.bias_walk, 'rad/s/sqrt(s)')
        _nonneg('rate_noise', self.rate_noise, 'rad/s')
        _nonneg('speed_noise', self.speed_noise, 'rad/s')
        _nonneg('rate_step', self.rate_step, 'rad/s')
        _nonneg('speed_step', self.speed_step, 'rad/s')

    @classmethod
    def from_params(cls, robot: RobotParams, *, noise: bool = True, rate_step: float = 0.0,
                    speed_step: float = 0.0) -> DriftModel:
        """The model of the sensors ``robot.sensors`` (the plant's, one source).

        :param robot: the robot's parameters
        :param noise: ``plant.noise``: ``False`` leaves only the initial bias (the plant
            then draws neither white noise nor the bias walk)
        :param rate_step: ``plant.quantization_rate`` [rad/s]
        :param speed_step: ``plant.quantization_speed`` [rad/s]
        """
        s = robot.sensors
        return cls(period=1.0 / s.sample_rate, bias_initial=s.yaw_gyro_bias_initial,
                   bias_walk=s.yaw_gyro_bias_walk if noise else 0.0,
                   rate_noise=s.rate_gyro_noise if noise else 0.0,
                   speed_noise=s.tachometer_noise if noise else 0.0,
                   wheel_radius=robot.wheel.radius, antialias_hz=s.antialias_hz,
                   rate_step=rate_step, speed_step=speed_step)

    @property
    def lag(self) -> float:
        """Group delay at DC of the 2nd-order Butterworth filter, ``sqrt(2)/(2 pi f_c)`` [s]."""
        return math.sqrt(2.0) / (2.0 * math.pi * self.antialias_hz)

    def _white_rate_var(self) -> float:
        """Variance per sample of the white part of the yaw line [(rad/s)^2]."""
        return self.rate_noise ** 2 + self.rate_step ** 2 / 12.0

    # ------------------------------------------------------------------ heading
    def heading_mean(self, t: np.ndarray | float) -> np.ndarray:
        """Expected heading error ``b_0 t`` [rad] at time ``t`` [s]."""
        return self.bias_initial * np.asarray(t, dtype=float)

    def heading_terms(self, t: np.ndarray | float) -> dict[str, np.ndarray]:
        """Standard deviation of each random heading-error term [rad] at ``t`` [s]:
        ``rate_random_walk``, ``angle_random_walk``, ``quantization``."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        n = t / self.period
        trap = self.period * np.sqrt(np.maximum(n - 0.5, 0.0))    # sqrt of sum of weights^2
        return {'rate_random_walk': self.bias_walk * t ** 1.5 / math.sqrt(3.0),
                'angle_random_walk': self.rate_noise * trap,
                'quantization': self.rate_step / math.sqrt(12.0) * trap}

    def heading_sigma(self, t: np.ndarray | float) -> np.ndarray:
        """Standard deviation of the heading error [rad] at ``t`` [s] (the random terms
        are independent)."""
        terms = self.heading_terms(t)
        return np.sqrt(sum(v ** 2 for v in terms.values()))

    def heading_allowance(self, yaw_rate: np.ndarray) -> np.ndarray:
        """The non-accumulating lag of the estimate [rad]: ``(tau + T) |r|`` with ``r`` the
        largest measured yaw rate within two samples either side (the filter delays, the
        sampling resolves a change to one period).

        :param yaw_rate: measured yaw rate per sample [rad/s] (NaN counts as 0)
        """
        r: np.ndarray = np.abs(np.nan_to_num(np.asarray(yaw_rate, dtype=float), nan=0.0))
        if r.size == 0:
            return r
        padded = np.pad(r, 2, mode='edge')
        window: np.ndarray = np.max(np.stack([padded[i:i + r.size] for i in range(5)]), axis=0)
        return (self.lag + self.period) * window

    def heading_envelope(self, t: np.ndarray, yaw_rate: np.ndarray | None = None,
                         sigmas: float = SIGMAS) -> tuple[np.ndarray, np.ndarray]:
        """``(lower, upper)`` bounds of the heading error [rad] at times ``t`` [s]: the
        mean, ``sigmas`` standard deviations and, given the measured yaw rate at those
        samples, the lag allowance."""
        t = np.asarray(t, dtype=float)
        half = sigmas * self.heading_sigma(t)
        if yaw_rate is not None:
            half = half + self.heading_allowance(yaw_rate)
        mean = self.heading_mean(t)
        return mean - half, mean + half

    # ------------------------------------------------------------------ position
    def position_mean(self, t: np.ndarray | float, speed: float) -> np.ndarray:
        """Expected cross-track error ``v b_0 t^2 / 2`` [m] at ``t`` [s], speed ``v`` [m/s]."""
        t = np.asarray(t, dtype=float)
        return abs(speed) * self.bias_initial * t ** 2 / 2.0

    def position_terms(self, t: np.ndarray | float, speed: float) -> dict[str, np.ndarray]:
        """Standard deviation of each random position-error term [m] at ``t`` [s] and
        speed ``v`` [m/s]: ``cross_rate_random_walk``, ``cross_angle_random_walk`` (white
        rate noise and quantization), ``along_speed_noise``."""
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        v, T = abs(speed), self.period
        speed_var = self.rate_noise ** 2 + self.speed_noise ** 2 + (
            self.rate_step ** 2 + self.speed_step ** 2) / 12.0
        return {'cross_rate_random_walk': v * self.bias_walk * np.sqrt(t ** 5 / 20.0),
                'cross_angle_random_walk': v * np.sqrt(self._white_rate_var() * T * t ** 3 / 3.0),
                'along_speed_noise': self.wheel_radius * np.sqrt(speed_var * T * t)}

    def position_sigma(self, t: np.ndarray | float, speed: float) -> np.ndarray:
        """Standard deviation of the position error [m] (independent terms)."""
        terms = self.position_terms(t, speed)
        return np.sqrt(sum(v ** 2 for v in terms.values()))

    def position_bound(self, t: np.ndarray | float, speed: float,
                       sigmas: float = SIGMAS) -> np.ndarray:
        """Bound on the distance between the believed and the true position [m] at ``t``
        [s] and speed ``v`` [m/s]: mean + ``sigmas`` standard deviations + ``tau |v|``."""
        return (self.position_mean(t, speed) + sigmas * self.position_sigma(t, speed)
                + self.lag * abs(speed))


@dataclass(frozen=True)
class RunDrift:
    """A run's estimate against its truth, and the envelope of its sensor model.

    :param t: sample times [s]
    :param estimate: the robot's own estimate
    :param heading_error: ``psi_hat - psi`` [rad] (unwrapped: both integrate continuously)
    :param position_error: ``|p_hat - p|`` [m]
    :param heading_lower: lower heading envelope [rad]
    :param heading_upper: upper heading envelope [rad]
    :param position_bound: position envelope [m] at the run's mean speed
    :param speed: the run's mean contact-point speed over the floor [m/s] (truth)
    """

    t: np.ndarray
    estimate: OwnEstimate
    heading_error: np.ndarray
    position_error: np.ndarray
    heading_lower: np.ndarray
    heading_upper: np.ndarray
    position_bound: np.ndarray
    speed: float

    @property
    def heading_inside(self) -> bool:
        """Every sample's heading error within the envelope."""
        e = self.heading_error
        return bool(np.all((e >= self.heading_lower) & (e <= self.heading_upper)))

    @property
    def position_inside(self) -> bool:
        """Every sample's position error within the envelope."""
        return bool(np.all(self.position_error <= self.position_bound))


def run_drift(run: RunSeries, model: DriftModel, sigmas: float = SIGMAS) -> RunDrift:
    """The drift of ``run``'s own estimate and the envelope ``model`` predicts for it.

    :raises ValueError: when the run has no recorded yaw rate (no estimate to judge)
    """
    est = own_estimate(run, model.wheel_radius, period=model.period)
    if not np.any(np.isfinite(est.heading)):
        raise ValueError('run_drift: the run has no recorded imu yaw rate')
    truth = run.truth
    t = run.t - run.t[0] if run.steps else run.t
    heading_error = est.heading - truth['heading']
    position_error = np.hypot(est.x - truth['x'], est.y - truth['y'])
    path = float(np.sum(np.hypot(np.diff(truth['x']), np.diff(truth['y']))))
    duration = float(t[-1]) if run.steps > 1 else 0.0
    speed = path / duration if duration > 0.0 else 0.0
    lower, upper = model.heading_envelope(t, run.imu['yaw_rate'], sigmas)
    return RunDrift(t=t, estimate=est, heading_error=heading_error,
                    position_error=position_error, heading_lower=lower, heading_upper=upper,
                    position_bound=model.position_bound(t, speed, sigmas), speed=speed)
