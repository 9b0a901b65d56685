"""A run's bag as a :class:`~unicycle_analysis.run_series.RunSeries` (one sample per
``truth`` message, every other topic held on the truth stamps), and the scenario embedded in
it.  The bag is read by :mod:`unicycle_bag.bag_reader` (rosbags, the bag's own schemas).
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from unicycle_bag.bag_reader import (
    BagReadError,
    embedded_scenario_text,
    listed_counts,
    read_bag,
    read_run_metadata,
)
from unicycle_model.conventions import TURNTABLE_JOINT, WHEEL_JOINT
from unicycle_scenario import topics as T
from unicycle_scenario.bag_format import BAG_STATE_KEY, BAG_STATE_RECORDING

from .run_series import (
    FRICTION_FIELDS,
    JOINT_FIELDS,
    TRUTH_FIELDS,
    TRUTH_FLAGS,
    RunSeries,
    hold_on,
    median_period,
)

if TYPE_CHECKING:       # the scenario parser is imported where it is used (pydantic)
    from unicycle_scenario.spec import Scenario

__all__ = ['load_run', 'scenario_from_bag']


def _series(samples: list[tuple[int, Any]], getter: Callable[[Any], float]
            ) -> tuple[np.ndarray, np.ndarray]:
    stamps = np.array([s for s, _ in samples], dtype=np.int64)
    values = np.array([getter(m) for _, m in samples], dtype=float)
    order = np.argsort(stamps, kind='stable')
    return stamps[order], values[order]


def _joint(name: str) -> Callable[[Any], float]:
    def get(msg: Any) -> float:
        try:
            return float(msg.velocity[list(msg.name).index(name)])
        except (ValueError, IndexError):
            return float('nan')
    return get


def load_run(path: str | Path, namespace: str = T.NAMESPACE) -> RunSeries:
    """Read a run's bag into a :class:`RunSeries` (one sample per ``truth`` message).

    :param path: bag directory
    :param namespace: namespace of the graph's topics
    :raises BagReadError: when the bag cannot be read or holds no ``truth`` messages
    """
    path = Path(path)
    name = {k: T.resolve(k, namespace) for k in (T.TRUTH, T.SETPOINT, T.WHEEL_TORQUE_CMD,
                                                 T.TURNTABLE_TORQUE_CMD, T.LATERAL_TORQUE_GS,
                                                 T.FRICTION_STATE, T.IMU, T.JOINT_STATES)}
    bag = read_bag(path, name.values())
    truth_msgs = sorted(bag.messages.get(name[T.TRUTH], []), key=lambda sm: sm[0])
    if not truth_msgs:
        raise BagReadError(f'{path}: no messages on {name[T.TRUTH]}: not a run of the '
                           f'unicycle graph (topics: {", ".join(sorted(bag.topics)) or "none"})')
    stamps = np.array([s for s, _ in truth_msgs], dtype=np.int64)
    start = int(stamps[0])
    t = (stamps - start) * 1e-9
    truth: dict[str, np.ndarray] = {
        k: np.array([float(getattr(m, k)) for _, m in truth_msgs]) for k in TRUTH_FIELDS}
    truth.update({k: np.array([bool(getattr(m, k)) for _, m in truth_msgs], dtype=bool)
                  for k in TRUTH_FLAGS})

    def aligned(topic: str, getter: Callable[[Any], float]) -> np.ndarray:
        samples = bag.messages.get(topic, [])
        if not samples:
            return np.full(len(t), np.nan)
        src_t, src_v = _series(samples, getter)
        return hold_on(stamps, src_t, src_v)

    def torque(topic: str) -> np.ndarray:
        return aligned(topic, lambda m: m.torque)

    friction = {k: aligned(name[T.FRICTION_STATE], operator.attrgetter(k))
                for k in FRICTION_FIELDS}
    imu = {'roll_rate': aligned(name[T.IMU], lambda m: m.angular_velocity.x),
           'pitch_rate': aligned(name[T.IMU], lambda m: m.angular_velocity.y),
           'yaw_rate': aligned(name[T.IMU], lambda m: m.angular_velocity.z)}
    joints = dict(zip(JOINT_FIELDS, (aligned(name[T.JOINT_STATES], _joint(WHEEL_JOINT)),
                                     aligned(name[T.JOINT_STATES], _joint(TURNTABLE_JOINT)))))
    warnings: list[str] = []
    state = bag.custom_data.get(BAG_STATE_KEY)
    if state == BAG_STATE_RECORDING:
        warnings.append('the recorder did not close this bag (killed?): its last second '
                        'or so is missing')
    listed = listed_counts(path)
    short = {t: (len(bag.messages.get(t, [])), n) for t, n in listed.items()
             if t in bag.messages and len(bag.messages[t]) < n}
    if short:
        topic, (got, n) = next(iter(short.items()))
        warnings.append(f'the file holds fewer messages than metadata.yaml lists (e.g. {topic}: '
                        f'{got} of {n}): cut short?')
    for key in (T.SETPOINT, T.WHEEL_TORQUE_CMD, T.TURNTABLE_TORQUE_CMD):
        if not bag.messages.get(name[key]):
            warnings.append(f'no messages on {name[key]}')
    try:
        metadata = read_run_metadata(path)
    except BagReadError:
        metadata = {}
    return RunSeries(
        t=t, truth=truth,
        setpoint_wheel_speed=aligned(name[T.SETPOINT], lambda m: m.wheel_speed),
        setpoint_heading=aligned(name[T.SETPOINT], lambda m: m.heading),
        wheel_torque_cmd=torque(name[T.WHEEL_TORQUE_CMD]),
        turntable_torque_cmd=torque(name[T.TURNTABLE_TORQUE_CMD]),
        lateral_torque_gs=torque(name[T.LATERAL_TORQUE_GS]),
        friction=friction, imu=imu, joints=joints, period=median_period(t),
        start_stamp_ns=start, metadata=metadata, warnings=tuple(warnings))


def scenario_from_bag(run: RunSeries, source: str = 'bag') -> Scenario | None:
    """The scenario embedded in the run's bag metadata, parsed; ``None`` when absent.

    :raises unicycle_model.config.ConfigError: when the embedded scenario is malformed
    """
    from unicycle_scenario.spec import parse_scenario

    found = embedded_scenario_text(dict(run.metadata))
    if found is None:
        return None
    key, text = found
    stem = Path(key[len('file:'):]).stem
    return parse_scenario(text, f'{source}:{key}', default_name=stem)

