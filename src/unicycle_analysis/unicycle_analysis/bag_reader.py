"""Reading a run's bag into a :class:`~unicycle_analysis.run_series.RunSeries`, with rosbags.

rosbags is a reader independent of our writer: the message types are registered from the
``ros2msg`` schemas stored in the bag itself (no ROS install needed), so a bag that reads
here is self-describing.  Topics are those of the graph (DESIGN §4) under a namespace,
``/unicycle`` by default; ``/clock`` and ``/diagnostics`` are global
(:mod:`unicycle_scenario.topics`).  The bag's run metadata record (params and scenario
files used) and its run report record (:mod:`unicycle_scenario.bag_format`) are read with
the ``mcap`` package (rosbags does not expose MCAP metadata records).
"""

from __future__ import annotations

import operator
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import yaml

from unicycle_model.conventions import TURNTABLE_JOINT, WHEEL_JOINT
from unicycle_scenario import topics as T
from unicycle_scenario.bag_format import (
    BAG_STATE_KEY,
    BAG_STATE_RECORDING,
    FILE_KEY_PREFIX,
    RUN_METADATA_NAME,
    RUN_REPORT_KEY,
    RUN_REPORT_METADATA_NAME,
)
from unicycle_scenario.report import RunReport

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

__all__ = ['BagReadError', 'BagMessages', 'read_bag', 'load_run', 'read_run_metadata',
           'embedded_scenario_text', 'scenario_from_bag', 'read_run_report',
           'RUN_METADATA_NAME']


class BagReadError(RuntimeError):
    """The bag cannot be read, or lacks what a run needs (the message says which)."""


@dataclass(frozen=True)
class BagMessages:
    """Deserialized messages of a bag, by topic: ``topic -> [(log_time_ns, message)]``."""

    path: Path
    topics: dict[str, str]                        # topic -> type
    messages: dict[str, list[tuple[int, Any]]]
    custom_data: dict[str, str]
    definitions: dict[str, str] = field(default_factory=dict)   # type -> ros2msg text


def read_bag(path: str | Path, topics: Iterable[str] | None = None) -> BagMessages:
    """All messages of the bag (or of ``topics``), deserialized with rosbags.

    :param path: bag directory (with ``metadata.yaml``)
    :param topics: topics to read; default every topic
    :raises BagReadError: when rosbags cannot open or read the bag
    """
    from rosbags.interfaces import MessageDefinitionFormat
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError
    from rosbags.serde import SerdeError
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    path = Path(path)
    wanted = set(topics) if topics is not None else None
    store = get_typestore(Stores.EMPTY)
    out: dict[str, list[tuple[int, Any]]] = {}
    types: dict[str, str] = {}
    definitions: dict[str, str] = {}
    try:
        with Reader(path) as reader:
            connections = []
            registered: set[str] = set()
            for conn in reader.connections:
                if wanted is not None and conn.topic not in wanted:
                    continue
                types[conn.topic] = conn.msgtype
                out.setdefault(conn.topic, [])
                if conn.msgdef.format != MessageDefinitionFormat.MSG:
                    continue      # no schema in the file (recorder killed before any data)
                definitions[conn.msgtype] = conn.msgdef.data
                if conn.msgtype not in registered:
                    store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
                    registered.add(conn.msgtype)
                connections.append(conn)
            if connections:
                for conn, stamp, raw in reader.messages(connections=connections):
                    out[conn.topic].append((stamp, _deserialize(store, raw, conn.msgtype)))
    except (ReaderError, FileNotFoundError, SerdeError) as err:
        raise BagReadError(f'{path}: cannot read the bag: {err} (a bag whose recorder was '
                           f'killed can be repaired with: bag_recover {path})') from None
    return BagMessages(path, types, out, _custom_data(path), definitions)


def _deserialize(store: Any, raw: bytes, msgtype: str) -> Any:
    """``store.deserialize_cdr``, tolerating trailing bytes after the message.

    ``rclpy.serialization.serialize_message`` (Fast-CDR 2.2, Jazzy wheels) returns buffers
    longer than the CDR they hold (measured: a ``sensor_msgs/JointState`` of 88 bytes on
    the wire comes back as 100), and rosbags 0.11.9 refuses more than 3 trailing bytes
    ("CDR message size mismatch").  Bags recorded from the wire are exact; bags written
    from ``serialize_message`` output (tests, in-process tools) are not.  Only on that
    error, decode with the same rosbags routine without the length check.
    """
    from rosbags.serde import SerdeError

    try:
        return store.deserialize_cdr(raw, msgtype)
    except SerdeError as err:
        if 'size mismatch' not in str(err):
            raise
        msgdef = store.get_msgdef(msgtype)
        func = msgdef.deserialize_cdr_le if raw[1] else msgdef.deserialize_cdr_be
        return func(raw[4:], 0, msgdef.cls, store)[0]


def _custom_data(path: Path) -> dict[str, str]:
    try:
        doc = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        return dict(doc['rosbag2_bagfile_information'].get('custom_data') or {})
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        return {}


def read_run_metadata(path: str | Path, name: str = RUN_METADATA_NAME) -> dict[str, str]:
    """The MCAP metadata record ``name`` of the bag (merged if repeated); ``{}`` if none."""
    from mcap.reader import make_reader

    path = Path(path)
    try:
        doc = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        files = doc['rosbag2_bagfile_information']['relative_file_paths']
    except (OSError, KeyError, TypeError, yaml.YAMLError) as err:
        raise BagReadError(f'{path}: no readable metadata.yaml: {err}') from None
    out: dict[str, str] = {}
    for rel in files:
        try:
            with open(path / Path(rel).name, 'rb') as f:
                for record in make_reader(f).iter_metadata():
                    if record.name == name:
                        out.update(record.metadata)
        except Exception:  # noqa: BLE001 - a truncated file: keep what was read
            continue
    return out


def read_run_report(path: str | Path) -> RunReport | None:
    """The time source's end-of-run report the recorder stored in the bag
    (:data:`~unicycle_scenario.bag_format.RUN_REPORT_METADATA_NAME`); ``None`` when the bag
    has none (recorder killed, or it never saw the final status).

    :raises BagReadError: when the bag has no readable ``metadata.yaml`` or the stored
        report is not one
    """
    text = read_run_metadata(path, RUN_REPORT_METADATA_NAME).get(RUN_REPORT_KEY)
    if text is None:
        return None
    try:
        return RunReport.from_yaml(text)
    except ValueError as err:
        raise BagReadError(f'{path}: {RUN_REPORT_METADATA_NAME}.{RUN_REPORT_KEY}: {err}') \
            from None


def embedded_scenario_text(metadata: dict[str, str]) -> tuple[str, str] | None:
    """``(key, text)`` of the scenario file embedded in the run metadata record.

    The scenario is the embedded file (``file:<path>`` keys) whose YAML is a mapping with
    ``setpoints`` and ``criteria`` keys; ``None`` when there is none.
    """
    for key, text in metadata.items():
        if not key.startswith(FILE_KEY_PREFIX):
            continue
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError:
            continue
        if isinstance(doc, dict) and 'setpoints' in doc and 'criteria' in doc:
            return key, text
    return None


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

