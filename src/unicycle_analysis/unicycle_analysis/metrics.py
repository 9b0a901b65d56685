"""Figures of merit of one run: :func:`compute_metrics` → :class:`RunMetrics`.

Roll figures cover the whole run.  Tracking errors (true minus setpoint) are judged only
once the setpoint has settled: outside the first ``settling_time`` of the run and outside
``[start, end + settling_time)`` of every setpoint change (a step has ``start == end``).
The intervals come from the scenario's timeline when given
(:meth:`~unicycle_scenario.timeline.SetpointTimeline.unsettled_intervals`), otherwise from
the changes found in the recorded setpoint.

The controller cannot know its true heading: it tracks its own estimate, the yaw-rate gyro
integrated (:func:`unicycle_analysis.drift.own_heading`, the lateral controller's
estimator on the recorded ``imu`` samples).  So the heading is judged twice: against the
estimate (``estimate_heading_error_*``: what the controller can know) and against the
truth (``heading_error_*``: control error plus the estimate's drift); the drift itself,
estimate minus truth, is a figure of its own (``heading_drift_*``).  No ROS dependency.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from unicycle_bag.run_series import RunSeries

from .drift import own_heading

__all__ = ['RunMetrics', 'compute_metrics', 'setpoint_change_intervals', 'settled_mask',
           'wrap_angle']


def wrap_angle(a: np.ndarray) -> np.ndarray:
    """Angles wrapped to [-pi, pi) [rad]; non-finite angles (a NaN or infinite setpoint
    that was recorded) give NaN, without numpy's "invalid value" warning."""
    a = np.asarray(a, dtype=float)
    finite = np.isfinite(a)
    return np.where(finite, (np.where(finite, a, 0.0) + np.pi) % (2.0 * np.pi) - np.pi,
                    np.nan)


@dataclass(frozen=True)
class RunMetrics:
    """Figures of merit of one run (SI units, radians).

    :param steps: number of plant steps
    :param period: plant period [s]
    :param duration: time covered by the steps, ``steps * period`` [s]
    :param fell: the robot fell
    :param fall_time: time of the first step flagged fallen [s], ``None`` if it did not fall
    :param max_abs_roll: max |roll| [rad]
    :param rms_roll: RMS roll [rad]
    :param max_abs_pitch: max |pitch| [rad]
    :param settling_time: settling time used for the tracking errors [s]
    :param settled_steps: steps judged for tracking
    :param wheel_speed_error_rms: RMS of true - setpoint wheel speed once settled [rad/s]
    :param wheel_speed_error_max: max |true - setpoint wheel speed| once settled [rad/s]
    :param heading_error_rms: RMS of true - setpoint heading once settled [rad]
    :param heading_error_max: max |true - setpoint heading| once settled [rad]
    :param max_abs_turntable_speed: max |turntable speed relative to the frame| [rad/s]
    :param wheel_saturation_time: time the pitch motor was saturated [s]
    :param turntable_saturation_time: time the yaw motor was saturated [s]
    :param turntable_overspeed_time: time the turntable was over its speed limit [s]
    :param adc_saturation_time: time either tachometer A/D channel was at its limit [s]
        (the wheel-speed channel saturates at 5.7 rad/s, ch 5)
    :param estimate_heading_error_rms: RMS of the robot's own heading estimate - setpoint
        once settled [rad] (NaN without a recorded yaw rate)
    :param estimate_heading_error_max: max |own estimate - setpoint heading| once settled [rad]
    :param heading_drift_final: own heading estimate - true heading at the last step [rad]
    :param heading_drift_max: max |own heading estimate - true heading| over the run [rad]
    :param max_distance_from_start: largest distance of the true contact point from its
        first sample [m]
    """

    steps: int
    period: float
    duration: float
    fell: bool
    fall_time: float | None
    max_abs_roll: float
    rms_roll: float
    max_abs_pitch: float
    settling_time: float
    settled_steps: int
    wheel_speed_error_rms: float
    wheel_speed_error_max: float
    heading_error_rms: float
    heading_error_max: float
    max_abs_turntable_speed: float
    wheel_saturation_time: float
    turntable_saturation_time: float
    turntable_overspeed_time: float
    adc_saturation_time: float = 0.0
    estimate_heading_error_rms: float = math.nan
    estimate_heading_error_max: float = math.nan
    heading_drift_final: float = math.nan
    heading_drift_max: float = math.nan
    max_distance_from_start: float = math.nan


def setpoint_change_intervals(run: RunSeries, tolerance: float = 1e-9
                              ) -> tuple[tuple[float, float], ...]:
    """``(start, end)`` [s] of the setpoint changes seen in the recorded setpoint.

    A step is one sample whose setpoint differs from the previous one; a ramp is a run of
    such samples, from the sample before the first to the last.
    """
    sp = np.vstack([run.setpoint_wheel_speed, run.setpoint_heading])
    if sp.shape[1] < 2:
        return ()
    d = np.nan_to_num(np.abs(np.diff(sp, axis=1)), nan=0.0)
    changed = np.any(d > tolerance, axis=0)          # changed[j]: sample j+1 differs from j
    t = run.t
    out: list[tuple[float, float]] = []
    j, n = 0, len(changed)
    while j < n:
        if not changed[j]:
            j += 1
            continue
        m = j
        while m + 1 < n and changed[m + 1]:
            m += 1
        if m == j:                                   # a step at sample j+1
            out.append((float(t[j + 1]), float(t[j + 1])))
        else:                                        # a ramp from sample j to sample m+1
            out.append((float(t[j]), float(t[m + 1])))
        j = m + 1
    return tuple(out)


def settled_mask(t: np.ndarray, unsettled: Sequence[tuple[float, float]]) -> np.ndarray:
    """``True`` at the samples outside every ``[a, b)`` of ``unsettled``."""
    t = np.asarray(t)
    mask = np.ones(t.shape, dtype=bool)
    for a, b in unsettled:
        mask &= ~((t >= a) & (t < b))
    return mask


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else math.nan


def _max_abs(x: np.ndarray) -> float:
    return float(np.max(np.abs(x))) if x.size else math.nan


def compute_metrics(run: RunSeries, settling_time: float = 0.0,
                    unsettled_intervals: Sequence[tuple[float, float]] | None = None
                    ) -> RunMetrics:
    """Figures of merit of a run.

    :param run: the run
    :param settling_time: settling time [s] (reported; and used to build the intervals
        when ``unsettled_intervals`` is not given)
    :param unsettled_intervals: ``[a, b)`` intervals [s] where tracking errors are not
        judged, settling included (the scenario's
        ``timeline.unsettled_intervals(settling_time, duration)``); default: the first
        ``settling_time`` of the run and ``settling_time`` after each change found in the
        recorded setpoint
    """
    if settling_time < 0 or not math.isfinite(settling_time):
        raise ValueError(f'settling_time = {settling_time!r}; expected a finite value >= 0')
    t = run.t
    n = len(t)
    period = run.period if math.isfinite(run.period) else 0.0
    truth = run.truth
    fallen = truth['fallen']
    fell = bool(np.any(fallen))
    fall_time = float(t[np.argmax(fallen)]) if fell else None
    if unsettled_intervals is None:
        t0 = float(t[0]) if n else 0.0
        unsettled = [(t0, t0 + settling_time)] + [
            (a, b + settling_time) for a, b in setpoint_change_intervals(run)]
    else:
        unsettled = list(unsettled_intervals)
    ws_err = truth['wheel_speed'] - run.setpoint_wheel_speed
    hd_err = wrap_angle(truth['heading'] - run.setpoint_heading)
    settled = settled_mask(t, unsettled)
    judged = settled & np.isfinite(ws_err) & np.isfinite(hd_err)
    own = own_heading(run)
    est_err = wrap_angle(own - run.setpoint_heading)
    est_judged = settled & np.isfinite(est_err)
    drift = own - truth['heading']
    drift = drift[np.isfinite(drift)]
    return RunMetrics(
        steps=n, period=period, duration=n * period, fell=fell, fall_time=fall_time,
        max_abs_roll=_max_abs(truth['roll']), rms_roll=_rms(truth['roll']),
        max_abs_pitch=_max_abs(truth['pitch']),
        settling_time=float(settling_time), settled_steps=int(np.count_nonzero(judged)),
        wheel_speed_error_rms=_rms(ws_err[judged]),
        wheel_speed_error_max=_max_abs(ws_err[judged]),
        heading_error_rms=_rms(hd_err[judged]), heading_error_max=_max_abs(hd_err[judged]),
        max_abs_turntable_speed=_max_abs(truth['turntable_speed']),
        wheel_saturation_time=float(np.count_nonzero(truth['wheel_saturated'])) * period,
        turntable_saturation_time=float(np.count_nonzero(truth['turntable_saturated'])) * period,
        turntable_overspeed_time=float(np.count_nonzero(truth['turntable_overspeed'])) * period,
        adc_saturation_time=float(np.count_nonzero(truth['adc_wheel_saturated']
                                                   | truth['adc_turntable_saturated'])) * period,
        estimate_heading_error_rms=_rms(est_err[est_judged]),
        estimate_heading_error_max=_max_abs(est_err[est_judged]),
        heading_drift_final=float(drift[-1]) if drift.size else math.nan,
        heading_drift_max=_max_abs(drift),
        max_distance_from_start=_max_abs(np.hypot(truth['x'] - truth['x'][0],
                                                  truth['y'] - truth['y'][0])) if n else math.nan,
    )
