"""Figures of merit of the yaw friction compensators (chapter 3): :func:`friction_metrics`.

What the thesis judges its compensators by (fig 3.10-3.18) and what the compensator
comparison table (``friction_table``) reports, computed from one run's series
(:class:`~unicycle_bag.run_series.RunSeries`) or from plain arrays:

* falls, roll RMS [rad], heading error max / RMS [rad] once settled (:mod:`.metrics`);
* yaw-rate limit-cycle amplitude [rad/s] (:func:`limit_cycle_amplitude`): half the
  5-95 % spread of the true yaw rate over the settled samples -- a sinusoid of amplitude
  A gives 0.988 A, a run that rests gives ~0 (fig 3.15 "poor roll stiffness", the
  baseline's +-20 deg/s hunting through the dead band);
* yaw-motor chatter [1/s] (:func:`sign_changes_per_second`): sign changes of the
  turntable command per second (eq 2.14 flips +-C/n_t with every sign of Gamma_gs);
* recovery time after a push [s] (:func:`recovery_time`, fig 3.16);
* statistics of a friction estimate over a window (:func:`estimate_stats`, fig 3.15) and
  the fit c-hat(Omega) = c/Omega (:func:`fit_inverse_speed`, fig 3.17, eq 3.124).

No ROS dependency; SI units, radians.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from unicycle_bag.run_series import RunSeries

from .metrics import compute_metrics, settled_mask

__all__ = ['FrictionMetrics', 'EstimateStats', 'InverseSpeedFit', 'friction_metrics',
           'limit_cycle_amplitude', 'sign_changes_per_second', 'recovery_time',
           'estimate_stats', 'fit_inverse_speed', 'window_mask']


def window_mask(t: np.ndarray, start: float, end: float = math.inf) -> np.ndarray:
    """``True`` at the samples with ``start <= t < end`` [s]."""
    t = np.asarray(t, dtype=float)
    return (t >= start) & (t < end)


def limit_cycle_amplitude(x: np.ndarray, mask: np.ndarray | None = None) -> float:
    """Amplitude of a sustained oscillation: half the 5-95 % spread of ``x``.

    Robust to a few outliers (a push, a step) where max - min is not; a sinusoid of
    amplitude A gives A sin(0.45 pi) = 0.988 A.

    :param x: samples (e.g. yaw rate [rad/s]); non-finite ones are ignored.
    :param mask: samples to use (default all).
    :returns: amplitude in the units of ``x``; NaN without finite samples.
    """
    v = np.asarray(x, dtype=float)
    if mask is not None:
        v = v[np.asarray(mask, dtype=bool)]
    v = v[np.isfinite(v)]
    if not v.size:
        return math.nan
    lo, hi = np.percentile(v, [5.0, 95.0])
    return float(hi - lo) / 2.0


def sign_changes_per_second(x: np.ndarray, period: float, deadband: float = 0.0,
                            mask: np.ndarray | None = None) -> float:
    """Chatter: sign changes of ``x`` per second.

    Samples with ``|x| <= deadband`` carry no sign and are skipped (a command that rests
    at zero does not chatter); a change is counted between consecutive signed samples of
    opposite sign.

    :param x: samples (e.g. the yaw-motor command [N*m]).
    :param period: sample period [s], > 0.
    :param deadband: magnitude below which a sample has no sign (units of ``x``), >= 0.
    :param mask: samples to use (default all); the rate is per second of used samples.
    :raises ValueError: for a period <= 0 or a negative deadband.
    """
    if not period > 0.0 or not math.isfinite(period):
        raise ValueError(f'period = {period!r} s; expected a finite value > 0')
    if not deadband >= 0.0:
        raise ValueError(f'deadband = {deadband!r}; expected >= 0')
    v = np.asarray(x, dtype=float)
    if mask is not None:
        v = v[np.asarray(mask, dtype=bool)]
    if not v.size:
        return math.nan
    s = np.sign(np.where(np.isfinite(v) & (np.abs(v) > deadband), v, 0.0))
    signed = s[s != 0.0]
    changes = int(np.count_nonzero(signed[1:] != signed[:-1])) if signed.size > 1 else 0
    return changes / (v.size * period)


def recovery_time(t: np.ndarray, x: np.ndarray, event: float, band: float,
                  hold: float = 1.0) -> float:
    """Time from ``event`` until ``|x|`` enters ``band`` and stays there for ``hold``.

    :param t: sample times [s], ascending.
    :param x: samples (e.g. roll [rad]).
    :param event: time of the disturbance [s].
    :param band: the recovered band, ``|x| <= band`` (units of ``x``), > 0.
    :param hold: how long it must stay in the band [s] (a run that ends in the band
        counts as recovered if at least ``hold`` remains after entering, or it ends there).
    :returns: recovery time [s] (0 if never out of the band); ``inf`` if not recovered.
    :raises ValueError: for ``band <= 0`` or ``hold < 0``.
    """
    if not band > 0.0:
        raise ValueError(f'band = {band!r}; expected > 0')
    if not hold >= 0.0:
        raise ValueError(f'hold = {hold!r} s; expected >= 0')
    t = np.asarray(t, dtype=float)
    v = np.abs(np.asarray(x, dtype=float))
    after = t >= event
    ta, va = t[after], v[after]
    if not ta.size:
        return math.inf
    outside = ~(va <= band)                          # NaN counts as outside
    for i in range(ta.size):
        if outside[i]:
            continue
        j = int(np.searchsorted(ta, ta[i] + hold, side='left'))
        if not np.any(outside[i:j]):
            return float(ta[i] - event)
    return math.inf


@dataclass(frozen=True)
class EstimateStats:
    """A friction estimate over a window.

    :param mean: mean [units of the estimate]
    :param std: standard deviation
    :param minimum: smallest value
    :param maximum: largest value
    :param final: last finite value
    :param samples: finite samples in the window
    """

    mean: float
    std: float
    minimum: float
    maximum: float
    final: float
    samples: int


def estimate_stats(t: np.ndarray, estimate: np.ndarray, start: float = 0.0,
                   end: float = math.inf) -> EstimateStats:
    """Statistics of ``estimate`` over ``start <= t < end`` (non-finite samples skipped).

    :param t: sample times [s].
    :param estimate: the estimate's samples (e.g. c-hat [N*m]).
    :param start: window start [s].
    :param end: window end [s].
    """
    v = np.asarray(estimate, dtype=float)[window_mask(t, start, end)]
    v = v[np.isfinite(v)]
    if not v.size:
        nan = math.nan
        return EstimateStats(nan, nan, nan, nan, nan, 0)
    return EstimateStats(float(np.mean(v)), float(np.std(v)), float(np.min(v)),
                         float(np.max(v)), float(v[-1]), int(v.size))


@dataclass(frozen=True)
class InverseSpeedFit:
    """Least-squares fit ``level = c/Omega`` through the points (eq 3.124 form).

    :param c: the coefficient [N*m*rad/s] (thesis: 5.5, eq 3.124)
    :param rms_residual: RMS of level - c/Omega [N*m]
    :param relative_rms: RMS of (level - c/Omega)/level [1]
    :param points: points used
    """

    c: float
    rms_residual: float
    relative_rms: float
    points: int


def fit_inverse_speed(speed: Sequence[float] | np.ndarray,
                      level: Sequence[float] | np.ndarray) -> InverseSpeedFit:
    """Fit ``level = c/|Omega|`` by least squares (the thesis's "curve fitting through
    the experimentally obtained parameter estimate data", fig 3.17): c minimizes
    sum(level - c/Omega)^2, i.e. ``c = sum(level/Omega) / sum(1/Omega^2)``.

    :param speed: wheel speeds Omega [rad/s], nonzero.
    :param level: estimates at those speeds [N*m].
    :raises ValueError: for fewer than one finite point, a zero speed or unequal lengths.
    """
    w = np.abs(np.asarray(speed, dtype=float))
    y = np.asarray(level, dtype=float)
    if w.shape != y.shape:
        raise ValueError(f'fit_inverse_speed: {w.size} speeds, {y.size} levels')
    ok = np.isfinite(w) & np.isfinite(y)
    w, y = w[ok], y[ok]
    if not w.size:
        raise ValueError('fit_inverse_speed: no finite (speed, level) point')
    if np.any(w == 0.0):
        raise ValueError('fit_inverse_speed: a wheel speed of 0 rad/s (c/Omega needs '
                         'Omega != 0, eq 3.124)')
    x = 1.0 / w
    c = float(np.sum(y * x) / np.sum(x * x))
    r = y - c * x
    with np.errstate(divide='ignore', invalid='ignore'):
        rel = r / y
    return InverseSpeedFit(c, float(np.sqrt(np.mean(r * r))),
                           float(np.sqrt(np.mean(rel * rel))), int(w.size))


@dataclass(frozen=True)
class FrictionMetrics:
    """The comparison-table figures of one run (``friction_table``).

    :param fell: the robot fell
    :param fall_time: first fallen sample [s] (``None``: no fall)
    :param rms_roll: RMS roll over the run [rad]
    :param max_abs_roll: max |roll| [rad]
    :param heading_error_max: max |heading error| once settled [rad]
    :param heading_error_rms: RMS heading error once settled [rad]
    :param limit_cycle: yaw-rate limit-cycle amplitude once settled [rad/s]
    :param chatter: sign changes of the yaw-motor command per second once settled [1/s]
    """

    fell: bool
    fall_time: float | None
    rms_roll: float
    max_abs_roll: float
    heading_error_max: float
    heading_error_rms: float
    limit_cycle: float
    chatter: float


def friction_metrics(run: RunSeries, settling_time: float = 0.0,
                     unsettled_intervals: Sequence[tuple[float, float]] | None = None,
                     chatter_deadband: float = 1e-6) -> FrictionMetrics:
    """The comparison-table figures of a run.

    Limit cycle and chatter use the same settled samples as the tracking errors
    (:func:`unicycle_analysis.metrics.compute_metrics`): outside ``settling_time`` after the
    start and after every setpoint change.

    :param run: the run
    :param settling_time: settling time [s]
    :param unsettled_intervals: ``[a, b)`` intervals [s] not judged (default as
        :func:`~unicycle_analysis.metrics.compute_metrics`)
    :param chatter_deadband: |command| [N*m] below which it has no sign
    """
    m = compute_metrics(run, settling_time, unsettled_intervals)
    t = run.t
    if unsettled_intervals is None:
        t0 = float(t[0]) if t.size else 0.0
        unsettled = [(t0, t0 + settling_time)]
    else:
        unsettled = list(unsettled_intervals)
    mask = settled_mask(t, unsettled)
    period = run.period if math.isfinite(run.period) and run.period > 0 else 1.0
    return FrictionMetrics(
        fell=m.fell, fall_time=m.fall_time, rms_roll=m.rms_roll, max_abs_roll=m.max_abs_roll,
        heading_error_max=m.heading_error_max, heading_error_rms=m.heading_error_rms,
        limit_cycle=limit_cycle_amplitude(run.truth['yaw_rate'], mask),
        chatter=sign_changes_per_second(run.turntable_torque_cmd, period, chatter_deadband,
                                        mask))
