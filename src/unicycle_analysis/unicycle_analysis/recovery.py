"""Recovery from an event (a push, the initial roll, a surface switch): how long until the
roll is back for good, how far it went, how far the heading strayed; and a campaign's
criteria (:class:`~unicycle_scenario.campaign.CampaignCriteria`) judged on them.

*Recovered* means: from some time on to the end of the run, |roll| stays within the band;
the recovery time is that time minus the event's (0 if |roll| never left the band after
the event).  A run whose last sample is outside the band, or that fell, has not recovered
(NaN).  No ROS dependency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from unicycle_bag.run_series import RunSeries
from unicycle_scenario.campaign import CampaignCriteria

from .metrics import wrap_angle

__all__ = ['Recovery', 'recovery', 'judge_recovery']


@dataclass(frozen=True)
class Recovery:
    """A run's recovery from an event.

    :param event_time: the event [s]
    :param recovery_time: from the event until |roll| stays within the band [s]; NaN:
        fell, not back by the end, or no band given
    :param peak_roll: max |roll| from the event on [rad] (NaN: the run ended before it)
    :param heading_error_max: max |heading error| from the event on [rad] (NaN: none
        measurable)
    :param fell: the robot fell
    """

    event_time: float
    recovery_time: float
    peak_roll: float
    heading_error_max: float
    fell: bool


def recovery(series: RunSeries, event_time: float, band: float | None) -> Recovery:
    """The recovery of ``series`` from the event at ``event_time`` [s].

    :param band: the recovered band of |roll| [rad], ``None``: no recovery time
    """
    t = series.t
    roll = np.abs(series.truth['roll'])
    fell = bool(np.any(series.truth['fallen']))
    after = t >= event_time
    peak = float(np.max(roll[after])) if np.any(after) else math.nan
    hd = np.abs(wrap_angle(series.truth['heading'] - series.setpoint_heading))[after]
    hd = hd[np.isfinite(hd)]
    heading = float(np.max(hd)) if hd.size else math.nan
    rec = math.nan
    if band is not None and not fell and np.any(after):
        outside = np.nonzero(after & (roll > band))[0]
        if not outside.size:
            rec = 0.0
        elif outside[-1] < len(t) - 1:
            rec = float(t[outside[-1] + 1]) - event_time
    return Recovery(float(event_time), rec, peak, heading, fell)


def judge_recovery(criteria: CampaignCriteria, rec: Recovery) -> list[str]:
    """The campaign's criteria on a run's recovery: the reasons it fails them (an empty
    list: it passes).  A fall is judged before (the outcome ``fall``)."""
    reasons = []
    if rec.fell:
        reasons.append('the robot fell')
    if criteria.recovered_within_s is not None:
        if not math.isfinite(rec.recovery_time):
            reasons.append(f'|roll| not back within {criteria.recovered_roll_deg:g}° by the end')
        elif rec.recovery_time > criteria.recovered_within_s:
            reasons.append(f'recovered {rec.recovery_time:.2f} s after the event, later than '
                           f'{criteria.recovered_within_s:g} s')
    if criteria.max_heading_error_deg is not None:
        deg = math.degrees(rec.heading_error_max)
        if not deg <= criteria.max_heading_error_deg:       # NaN fails
            reasons.append(f'max |heading error| {deg:.1f}° after the event > '
                           f'{criteria.max_heading_error_deg:g}°')
    return reasons
