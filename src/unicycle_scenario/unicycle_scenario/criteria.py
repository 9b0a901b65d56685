"""Pass criteria of a scenario: what a run must achieve (bounds on roll, tracking, ...)."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['PassCriteria']


@dataclass(frozen=True)
class PassCriteria:
    """What a run must achieve to pass; ``None`` bounds are not checked.

    Roll bounds apply to the whole run; tracking-error bounds only where the setpoint has
    settled (see :meth:`SetpointTimeline.unsettled_intervals`).

    :param no_fall: the robot must not fall (roll or pitch beyond the plant's limit)
    :param settling_time: time after the start and after each setpoint change during
        which tracking errors are not judged [s]
    :param max_abs_roll: bound on max |roll| [rad]
    :param max_rms_roll: bound on RMS roll [rad]
    :param max_wheel_speed_error: bound on max |true - setpoint wheel speed| [rad/s]
    :param max_rms_wheel_speed_error: bound on its RMS [rad/s]
    :param max_heading_error: bound on max |true - setpoint heading| [rad] (control error
        plus the drift of the robot's heading estimate)
    :param max_rms_heading_error: bound on its RMS [rad]
    :param max_abs_turntable_speed: bound on max |turntable speed| [rad/s]
    :param max_saturation_time: bound on the time each actuator spends saturated [s]
    :param max_overspeed_time: bound on the time the turntable spends over
        ``plant.turntable_overspeed_limit`` [s] (sustained over-speed: the plant
        reports it on ``/diagnostics`` and ``truth.turntable_overspeed``)
    :param max_estimate_heading_error: bound on max |own estimate - setpoint heading| [rad]:
        the heading the controller can know, its yaw-gyro integral
        (:func:`unicycle_analysis.drift.own_heading`)
    :param max_rms_estimate_heading_error: bound on its RMS [rad]
    :param max_distance_from_start: bound on the largest distance of the true contact
        point from where it started [m] (station keeping)
    """

    no_fall: bool = True
    settling_time: float = 0.0
    max_abs_roll: float | None = None
    max_rms_roll: float | None = None
    max_wheel_speed_error: float | None = None
    max_rms_wheel_speed_error: float | None = None
    max_heading_error: float | None = None
    max_rms_heading_error: float | None = None
    max_abs_turntable_speed: float | None = None
    max_saturation_time: float | None = None
    max_overspeed_time: float | None = None
    max_estimate_heading_error: float | None = None
    max_rms_estimate_heading_error: float | None = None
    max_distance_from_start: float | None = None
