"""Pass or fail: a scenario's :class:`~unicycle_scenario.criteria.PassCriteria` on a run's
:class:`~unicycle_analysis.metrics.RunMetrics`.  No ROS dependency.

Every criterion the scenario sets is checked; a failed one is stated with its value and
its bound.  A value that cannot be computed (NaN: e.g. no settled samples to judge a
tracking error on) fails its criterion.  A run shorter than the scenario (it stopped
early) fails too.

The heading criteria come in two kinds: ``max_heading_error`` judges the truth (control
error plus the drift of the robot's heading estimate), ``max_estimate_heading_error`` the
robot's own estimate (what the controller can know); the drift itself is a figure of
:class:`~unicycle_analysis.metrics.RunMetrics`, reported, not judged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_scenario.criteria import PassCriteria

from .metrics import RunMetrics

__all__ = ['Check', 'Verdict', 'evaluate']


@dataclass(frozen=True)
class Check:
    """One criterion: what was measured against what bound.

    :param name: criterion key of the scenario file, e.g. ``'max_abs_roll'``
    :param label: human-readable name, e.g. ``'max |roll|'``
    :param value: measured value (display units)
    :param bound: the bound (display units)
    :param unit: display unit
    :param passed: the criterion holds
    """

    name: str
    label: str
    value: float
    bound: float
    unit: str
    passed: bool

    def text(self) -> str:
        """``'max |roll| 6.20 deg > bound 5.00 deg'`` (``<=`` when passed)."""
        rel = '<=' if self.passed else '>'
        if math.isnan(self.value):
            return f'{self.label}: not measurable (bound {self.bound:.3g} {self.unit})'
        return f'{self.label} {self.value:.3g} {self.unit} {rel} bound {self.bound:.3g} {self.unit}'


@dataclass(frozen=True)
class Verdict:
    """Result of :func:`evaluate`.

    :param passed: every criterion holds
    :param reasons: one sentence per failed criterion, with value and bound
    :param checks: every criterion checked
    """

    passed: bool
    reasons: list[str]
    checks: tuple[Check, ...]


_DEG = 180.0 / math.pi


def evaluate(criteria: PassCriteria, metrics: RunMetrics,
             expected_duration: float | None = None) -> Verdict:
    """Check ``criteria`` on ``metrics``.

    :param criteria: the scenario's pass criteria
    :param metrics: the run's figures
    :param expected_duration: the scenario's duration [s]; a run covering less than it
        (by more than half a period) fails
    """
    checks: list[Check] = []
    reasons: list[str] = []

    def bound(name: str, label: str, value: float, limit: float | None, unit: str,
              scale: float = 1.0) -> None:
        if limit is None:
            return
        ok = math.isfinite(value) and value <= limit
        check = Check(name, label, value * scale, limit * scale, unit, ok)
        checks.append(check)
        if not ok:
            reasons.append(check.text())

    if expected_duration is not None:
        ok = metrics.duration >= expected_duration - 0.5 * metrics.period
        checks.append(Check('duration', 'run length', metrics.duration, expected_duration,
                            's', ok))
        if not ok:
            reasons.append(f'run ended early: {metrics.duration:.2f} s of '
                           f'{expected_duration:.2f} s')
    if criteria.no_fall:
        checks.append(Check('no_fall', 'fall', float(metrics.fell), 0.0, '', not metrics.fell))
        if metrics.fell:
            reasons.append(f'the robot fell at t = {metrics.fall_time:.2f} s')
    bound('max_abs_roll', 'max |roll|', metrics.max_abs_roll, criteria.max_abs_roll, 'deg',
          _DEG)
    bound('max_rms_roll', 'RMS roll', metrics.rms_roll, criteria.max_rms_roll, 'deg', _DEG)
    bound('max_wheel_speed_error', 'max |wheel-speed error|', metrics.wheel_speed_error_max,
          criteria.max_wheel_speed_error, 'rad/s')
    bound('max_rms_wheel_speed_error', 'RMS wheel-speed error', metrics.wheel_speed_error_rms,
          criteria.max_rms_wheel_speed_error, 'rad/s')
    bound('max_heading_error', 'max |heading error|', metrics.heading_error_max,
          criteria.max_heading_error, 'deg', _DEG)
    bound('max_rms_heading_error', 'RMS heading error', metrics.heading_error_rms,
          criteria.max_rms_heading_error, 'deg', _DEG)
    bound('max_estimate_heading_error', 'max |heading error of the own estimate|',
          metrics.estimate_heading_error_max, criteria.max_estimate_heading_error, 'deg', _DEG)
    bound('max_rms_estimate_heading_error', 'RMS heading error of the own estimate',
          metrics.estimate_heading_error_rms, criteria.max_rms_estimate_heading_error, 'deg',
          _DEG)
    bound('max_abs_turntable_speed', 'max |turntable speed|', metrics.max_abs_turntable_speed,
          criteria.max_abs_turntable_speed, 'rad/s')
    bound('max_saturation_time', 'pitch-motor saturation', metrics.wheel_saturation_time,
          criteria.max_saturation_time, 's')
    bound('max_saturation_time', 'yaw-motor saturation', metrics.turntable_saturation_time,
          criteria.max_saturation_time, 's')
    bound('max_overspeed_time', 'turntable over-speed', metrics.turntable_overspeed_time,
          criteria.max_overspeed_time, 's')
    bound('max_distance_from_start', 'max distance from the start',
          metrics.max_distance_from_start, criteria.max_distance_from_start, 'm')
    return Verdict(not reasons, reasons, tuple(checks))
