"""The time histories of one run, sampled at the plant's steps: :class:`RunSeries`.

Built either from a bag (:func:`unicycle_bag.bag_reader.load_run`) or, by the
in-process runner, from the cores' own signals (:meth:`RunSeries.from_samples`), so the
metrics, verdicts and plots are the same for both.  Every series is a numpy array of one
value per plant step (the ``truth`` samples); other topics are aligned to them by stamp
with a zero-order hold (the value in force at the step), NaN before their first message.
No ROS dependency.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from unicycle_model.signals import Setpoint, TruthState

__all__ = ['RunSeries', 'TRUTH_FIELDS', 'TRUTH_FLAGS', 'FRICTION_FIELDS', 'IMU_FIELDS',
           'JOINT_FIELDS', 'hold_on']

#: Numeric fields of :class:`TruthState` / ``unicycle_msgs/PlantTruth`` (float series).
TRUTH_FIELDS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(TruthState) if f.type in ('float', float))
#: Boolean fields of :class:`TruthState` (bool series).
TRUTH_FLAGS: tuple[str, ...] = tuple(
    f.name for f in dataclasses.fields(TruthState) if f.type in ('bool', bool))
#: Numeric fields of ``unicycle_msgs/FrictionState`` kept as series.
FRICTION_FIELDS = ('gamma_gs', 'gamma_out', 'friction_estimate', 'reference_yaw_rate',
                   'tracking_error')
#: Measured body rates of ``sensor_msgs/Imu`` [rad/s] (roll, pitch, yaw rate gyros).
IMU_FIELDS = ('roll_rate', 'pitch_rate', 'yaw_rate')
#: Tachometer speeds of ``sensor_msgs/JointState`` [rad/s].
JOINT_FIELDS = ('wheel_speed', 'turntable_speed')


def hold_on(sample_t: np.ndarray, source_t: np.ndarray, source_v: np.ndarray) -> np.ndarray:
    """Zero-order hold of ``(source_t, source_v)`` at times ``sample_t``.

    :param sample_t: times to sample at (any units, ascending)
    :param source_t: times of the source values (ascending, same units)
    :param source_v: source values; float or bool
    :returns: the last source value at or before each sample time; NaN (False for bool
        sources) before the first one
    """
    sample_t = np.asarray(sample_t)
    source_v = np.asarray(source_v)
    idx = np.searchsorted(np.asarray(source_t), sample_t, side='right') - 1
    if source_v.dtype == bool:
        out = np.zeros(sample_t.shape, dtype=bool)
    else:
        out = np.full(sample_t.shape, np.nan)
    ok = idx >= 0
    if source_v.size:
        out[ok] = source_v[idx[ok]]
    return out


@dataclass(frozen=True)
class RunSeries:
    """Time histories of one run, one sample per plant step.

    :param t: sample times [s] since the first plant step (``start_stamp_ns``)
    :param truth: every numeric (float array) and flag (bool array) field of
        :class:`~unicycle_model.signals.TruthState`, by field name
    :param setpoint_wheel_speed: wheel-speed setpoint in force [rad/s]
    :param setpoint_heading: heading setpoint in force [rad]
    :param wheel_torque_cmd: pitch-motor command [N*m, motor shaft]
    :param turntable_torque_cmd: yaw-motor command [N*m, motor shaft]
    :param lateral_torque_gs: linear lateral (gain-scheduled) command Gamma_gs [N*m]
    :param friction: ``FrictionState`` series (:data:`FRICTION_FIELDS`)
    :param imu: measured rates [rad/s] (:data:`IMU_FIELDS`)
    :param joints: tachometer speeds [rad/s] (:data:`JOINT_FIELDS`)
    :param period: plant period [s] (median sample spacing)
    :param start_stamp_ns: stamp of the first plant step [ns]
    :param metadata: the bag's ``unicycle_run`` record (files, run facts); empty otherwise
    :param warnings: what the reader noticed (e.g. a bag whose recorder did not close it)
    """

    t: np.ndarray
    truth: Mapping[str, np.ndarray]
    setpoint_wheel_speed: np.ndarray
    setpoint_heading: np.ndarray
    wheel_torque_cmd: np.ndarray
    turntable_torque_cmd: np.ndarray
    lateral_torque_gs: np.ndarray
    friction: Mapping[str, np.ndarray]
    imu: Mapping[str, np.ndarray]
    joints: Mapping[str, np.ndarray]
    period: float
    start_stamp_ns: int = 0
    metadata: Mapping[str, str] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        n = len(self.t)
        series = {'setpoint_wheel_speed': self.setpoint_wheel_speed,
                  'setpoint_heading': self.setpoint_heading,
                  'wheel_torque_cmd': self.wheel_torque_cmd,
                  'turntable_torque_cmd': self.turntable_torque_cmd,
                  'lateral_torque_gs': self.lateral_torque_gs}
        for group in ('truth', 'friction', 'imu', 'joints'):
            series.update({f'{group}.{k}': v for k, v in getattr(self, group).items()})
        for name, values in series.items():
            if len(values) != n:
                raise ValueError(f'RunSeries.{name}: {len(values)} samples, t has {n}')
        missing = [k for k in (*TRUTH_FIELDS, *TRUTH_FLAGS) if k not in self.truth]
        if missing:
            raise ValueError(f'RunSeries.truth lacks {", ".join(missing)}')

    @property
    def steps(self) -> int:
        """Number of plant steps."""
        return len(self.t)

    @classmethod
    def from_samples(cls, t: Sequence[float], truths: Sequence[TruthState],
                     setpoints: Sequence[Setpoint], wheel_torque_cmd: Sequence[float],
                     turntable_torque_cmd: Sequence[float], *,
                     lateral_torque_gs: Sequence[float] | None = None,
                     friction: Mapping[str, Sequence[float]] | None = None,
                     imu: Mapping[str, Sequence[float]] | None = None,
                     joints: Mapping[str, Sequence[float]] | None = None,
                     period: float | None = None, start_stamp_ns: int = 0,
                     metadata: Mapping[str, str] | None = None) -> RunSeries:
        """Build from the in-process runner's per-step signals (one entry per step).

        :param t: step times [s] since the start
        :param truths: true state at each step
        :param setpoints: setpoint at each step
        :param wheel_torque_cmd: pitch-motor command at each step [N*m]
        :param turntable_torque_cmd: yaw-motor command at each step [N*m]
        :param lateral_torque_gs: Gamma_gs at each step [N*m] (NaN when omitted)
        :param friction: optional ``FrictionState`` series by field name
        :param imu: optional measured rates by :data:`IMU_FIELDS` name
        :param joints: optional tachometer speeds by :data:`JOINT_FIELDS` name
        :param period: plant period [s]; default the median spacing of ``t``
        """
        tt = np.asarray(t, dtype=float)
        n = len(tt)
        for name, seq in (('truths', truths), ('setpoints', setpoints),
                          ('wheel_torque_cmd', wheel_torque_cmd),
                          ('turntable_torque_cmd', turntable_torque_cmd)):
            if len(seq) != n:
                raise ValueError(f'from_samples: {name} has {len(seq)} entries, t has {n}')
        truth: dict[str, np.ndarray] = {
            k: np.array([getattr(s, k) for s in truths], dtype=float) for k in TRUTH_FIELDS}
        truth.update({k: np.array([bool(getattr(s, k)) for s in truths], dtype=bool)
                      for k in TRUTH_FLAGS})
        nan = np.full(n, np.nan)

        def group(values: Mapping[str, Sequence[float]] | None,
                  names: Sequence[str]) -> dict[str, np.ndarray]:
            values = values or {}
            return {k: np.asarray(values[k], dtype=float) if k in values else nan.copy()
                    for k in names}

        return cls(
            t=tt, truth=truth,
            setpoint_wheel_speed=np.array([s.wheel_speed for s in setpoints], dtype=float),
            setpoint_heading=np.array([s.heading for s in setpoints], dtype=float),
            wheel_torque_cmd=np.asarray(wheel_torque_cmd, dtype=float),
            turntable_torque_cmd=np.asarray(turntable_torque_cmd, dtype=float),
            lateral_torque_gs=(np.asarray(lateral_torque_gs, dtype=float)
                               if lateral_torque_gs is not None else nan.copy()),
            friction=group(friction, FRICTION_FIELDS), imu=group(imu, IMU_FIELDS),
            joints=group(joints, JOINT_FIELDS),
            period=float(period) if period is not None else median_period(tt),
            start_stamp_ns=int(start_stamp_ns), metadata=dict(metadata or {}))


def median_period(t: np.ndarray) -> float:
    """Median spacing of ``t`` [s]; NaN with fewer than two samples."""
    return float(np.median(np.diff(t))) if len(t) >= 2 else float('nan')
