"""Reading a run's bag with rosbags: its messages, raw records, run metadata and report, and
the run as a :class:`~unicycle_bag.run_series.RunSeries` (:func:`load_run`).

rosbags is a reader independent of our writer: the message types are registered from the
``ros2msg`` schemas stored in the bag itself (no ROS install needed), so a bag that reads
here is self-describing.  Topics are those of the graph (docs/design.md) under a namespace,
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

__all__ = ['BagReadError', 'BagMessages', 'RawTopic', 'RawBag', 'MCAP_MAGIC', 'bag_files',
           'McapScan', 'scan_mcap',
           'read_raw', 'read_bag',
           'load_run', 'read_run_metadata', 'embedded_scenario_text', 'scenario_from_bag',
           'read_run_report']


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
    #: why the bag was read only to its last whole record, per file cut short (empty:
    #: every file whole)
    problems: tuple[str, ...] = ()


def read_bag(path: str | Path, topics: Iterable[str] | None = None) -> BagMessages:
    """All messages of the bag (or of ``topics``), deserialized with rosbags.

    A bag whose file does not end in the MCAP magic (its writer was killed, or the file
    was cut), or without ``metadata.yaml``, is read linearly to its last whole record
    (:func:`read_raw`; :attr:`BagMessages.problems` says where it stopped).

    :param path: bag directory (``metadata.yaml`` optional) or an MCAP file
    :param topics: topics to read; default every topic
    :raises BagReadError: when the path is not a bag (:func:`bag_files`) or holds no message
    """
    from rosbags.interfaces import MessageDefinitionFormat
    from rosbags.rosbag2 import Reader
    from rosbags.rosbag2.errors import ReaderError
    from rosbags.serde import SerdeError
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    path = Path(path)
    wanted = set(topics) if topics is not None else None
    store = get_typestore(Stores.EMPTY)
    files = bag_files(path)
    if path.is_file() or not (path / 'metadata.yaml').is_file() or \
            not all(_intact(f) for f in files):
        return _read_bag_linear(path, wanted, store)
    out: dict[str, list[tuple[int, Any]]] = {}
    types: dict[str, str] = {}
    definitions: dict[str, str] = {}
    try:
        with Reader(path) as reader:
            if reader.message_count == 0:
                raise BagReadError(f'{path}: the bag holds no message (empty)')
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
        # rosbags needs an intact file (or an index); a file cut inside a record, or a
        # directory without metadata.yaml, still reads linearly up to the cut
        try:
            return _read_bag_linear(path, wanted, store)
        except BagReadError:
            pass
        raise BagReadError(f'{path}: cannot read the bag: {err} (a bag whose recorder was '
                           f'killed can be repaired with: bag_recover {path})') from None
    return BagMessages(path, types, out, _custom_data(path), definitions)


@dataclass(frozen=True)
class RawTopic:
    """A topic of a bag as recorded.

    :param name: fully qualified name
    :param type: ``pkg/msg/Type``
    :param definition: the ``ros2msg`` schema text ('' when the file has none)
    :param qos_profiles: the offered QoS profiles as rosbag2 stores them (dicts)
    """

    name: str
    type: str
    definition: str
    qos_profiles: tuple[dict[str, Any], ...]


@dataclass(frozen=True)
class RawBag:
    """Every message of a bag as serialized bytes, in log-time order.

    :param path: the bag directory (or MCAP file)
    :param topics: ``name -> RawTopic``
    :param messages: ``(topic, log_time_ns, cdr bytes)`` sorted by log time (stable)
    :param complete: every MCAP file read to its end
    :param problems: why reading stopped early, per file cut short
    """

    path: Path
    topics: dict[str, RawTopic]
    messages: list[tuple[str, int, bytes]]
    complete: bool
    problems: tuple[str, ...]


def _profiles(value: Any) -> tuple[dict[str, Any], ...]:
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value) or []
        except yaml.YAMLError:
            value = []
    return tuple(v for v in (value or []) if isinstance(v, dict))


#: the 8 bytes every MCAP file starts (and, when closed, ends) with
MCAP_MAGIC = b'\x89MCAP0\r\n'


def _mcap_files(path: Path) -> list[Path]:
    if path.is_file():
        return [path]
    try:
        doc = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        rel = doc['rosbag2_bagfile_information']['relative_file_paths']
        files = [path / Path(r).name for r in rel]
        if all(f.exists() for f in files):
            return files
    except (OSError, KeyError, TypeError, yaml.YAMLError):
        pass
    return sorted(path.glob('*.mcap'))


def bag_files(path: str | Path) -> list[Path]:
    """The MCAP files of a bag, each checked to be one: it exists, starts with the MCAP
    magic and holds a record beyond it.  Every tool opens a bag through this, so that a
    text file, a file of only the magic bytes or a directory without a bag is refused with
    the same message.

    :param path: bag directory (``metadata.yaml`` optional) or an MCAP file
    :raises BagReadError: naming the path and what it is instead
    """
    path = Path(path)
    if not path.exists():
        raise BagReadError(f'{path}: cannot read the bag: no such file or directory')
    files = _mcap_files(path)
    if not files:
        raise BagReadError(f'{path}: not a bag: no MCAP file in it')
    for file in files:
        with open(file, 'rb') as f:
            head = f.read(len(MCAP_MAGIC) + 9)       # the magic and a record's opcode+length
        if not head.startswith(MCAP_MAGIC):
            raise BagReadError(f'{file}: not an MCAP file (it starts with {head[:8]!r}, not '
                               f'the MCAP magic)')
        if len(head) < len(MCAP_MAGIC) + 9:
            raise BagReadError(f'{file}: an MCAP file of {file.stat().st_size} bytes: no '
                               'record after the magic (empty)')
    return files


def _intact(file: Path) -> bool:
    """The file ends with the MCAP magic (its writer closed it)."""
    with open(file, 'rb') as f:
        f.seek(0, 2)
        if f.tell() < 2 * len(MCAP_MAGIC):
            return False
        f.seek(-len(MCAP_MAGIC), 2)
        return f.read() == MCAP_MAGIC


@dataclass(frozen=True)
class McapScan:
    """Every whole record of one MCAP file, in file order, and where reading stopped."""

    records: list[Any]
    messages: int
    complete: bool
    problem: str


#: MCAP opcodes (the MCAP specification): a record is opcode (1 byte), length (uint64 LE),
#: content
_OPCODES = {0x01: 'Header', 0x02: 'Footer', 0x03: 'Schema', 0x04: 'Channel', 0x05: 'Message',
            0x06: 'Chunk', 0x07: 'MessageIndex', 0x08: 'ChunkIndex', 0x09: 'Attachment',
            0x0A: 'AttachmentIndex', 0x0B: 'Statistics', 0x0C: 'Metadata',
            0x0D: 'MetadataIndex', 0x0E: 'SummaryOffset', 0x0F: 'DataEnd'}
_CHUNK = 0x06
_FOOTER = 0x02
_PRIVATE = 0x80         # opcodes 0x80-0xFF: application records a reader skips


def _parse_record(body: bytes) -> list[Any]:
    """The records of one top-level MCAP record (a chunk: the records in it), CRCs checked.

    :raises Exception: any parse, decompression or CRC error of a damaged record
    """
    import io

    from mcap.exceptions import EndOfFile
    from mcap.stream_reader import StreamReader

    stream = io.BytesIO(body)
    out: list[Any] = []
    try:
        for record in StreamReader(stream, skip_magic=True, validate_crcs=True).records:
            out.append(record)
    except EndOfFile:
        if stream.tell() < len(body):
            raise
    return out


def _resync(data: bytes, start: int) -> int | None:
    """The offset of the next chunk after ``start`` that parses whole (``None``: none)."""
    pos = data.find(bytes([_CHUNK]), start)
    while pos != -1:
        length = int.from_bytes(data[pos + 1:pos + 9], 'little')
        if pos + 9 + length <= len(data):
            try:
                if _parse_record(data[pos:pos + 9 + length]):
                    return pos
            except Exception:  # noqa: BLE001 - not a chunk here: look further
                pass
        pos = data.find(bytes([_CHUNK]), pos + 1)
    return None


def scan_mcap(file: Path) -> McapScan:
    """Every whole record of ``file``, read linearly (no index needed): a record cut by the
    end of the file ends the reading; a damaged one (a chunk whose CRC or compression
    fails, a record header that is not one) is skipped and reading goes on at the next
    record (or the next chunk that parses whole), so that every intact chunk is kept."""
    import io

    from mcap.records import Message
    from mcap.stream_reader import StreamReader

    data = file.read_bytes()
    try:                       # a whole file: one pass (record by record only after a fault)
        records = list(StreamReader(io.BytesIO(data), validate_crcs=True).records)
        return McapScan(records, sum(isinstance(r, Message) for r in records), True, '')
    except Exception:  # noqa: BLE001 - cut or damaged: find every whole record below
        pass
    records = []
    damaged: list[str] = []
    cut = ''
    pos, n = len(MCAP_MAGIC), len(data)
    while pos < n:
        op = data[pos]
        length = int.from_bytes(data[pos + 1:pos + 9], 'little')
        end = pos + 9 + length
        if op in _OPCODES and end > n:
            nxt = _resync(data, pos + 1)        # a damaged length, or the end of the file
            if nxt is None:
                cut = (f'the file ends inside a {_OPCODES[op]} record at byte {pos} of '
                       f'{n} (cut short)')
                break
            damaged.append(f'a damaged {_OPCODES[op]} at byte {pos} skipped (its length '
                           'runs past the end of the file)')
            pos = nxt
            continue
        if op >= _PRIVATE and end <= n:          # a private record: skipped, as the spec asks
            pos = end
            continue
        if op == _FOOTER:
            if data[end:] != MCAP_MAGIC:
                cut = f'the file ends {n - end} bytes after its footer, not with the MCAP magic'
            break
        try:
            if op not in _OPCODES:
                raise ValueError(f'opcode {op:#04x} is not an MCAP record')
            records.extend(_parse_record(data[pos:end]))
            pos = end
        except Exception as err:  # noqa: BLE001 - a damaged record: skip it
            why = f'{type(err).__name__}: {err}' if str(err) else type(err).__name__
            name = _OPCODES.get(op, 'record')
            nxt = end if op in _OPCODES and end <= n else _resync(data, pos + 1)
            if nxt is None:
                cut = f'a damaged {name} at byte {pos} ({why}), no whole chunk after it'
                break
            damaged.append(f'a damaged {name} at byte {pos} skipped ({why})')
            pos = nxt
    else:
        cut = f'the file ends at byte {n} without a footer (cut short)'
    messages = sum(isinstance(r, Message) for r in records)
    problems = [*damaged, *([cut] if cut else [])]
    if not problems:
        return McapScan(records, messages, True, '')
    return McapScan(records, messages, False,
                 f'{file.name} ({n} bytes): {"; ".join(problems)}; read every whole record: '
                 f'{messages} messages')


def read_raw(path: str | Path, topics: Iterable[str] | None = None) -> RawBag:
    """The serialized messages of a bag, read linearly with the ``mcap`` stream reader:
    no index needed, so a bag whose writer was killed -- even one cut inside a record --
    gives every message before the cut (``complete`` false, ``problems`` say where).

    The QoS profiles come from each channel's ``offered_qos_profiles`` (rosbag2's MCAP
    channel metadata), else from ``metadata.yaml``; a topic listed in ``metadata.yaml``
    without a channel in the file (no message written) is listed with no definition.

    :param path: bag directory (rosbag2 layout, or any directory of ``.mcap`` files) or an
        MCAP file
    :param topics: topics to keep (default: all)
    :raises BagReadError: when the path holds no MCAP file (:func:`bag_files`) or no
        message at all
    """
    from mcap.records import Channel, Message, Schema

    path = Path(path)
    files = bag_files(path)
    wanted = set(topics) if topics is not None else None
    out_topics: dict[str, RawTopic] = {}
    messages: list[tuple[str, int, int, bytes]] = []
    problems: list[str] = []
    total = 0
    for file in files:
        schemas: dict[int, Any] = {}
        channels: dict[int, Any] = {}
        scan = scan_mcap(file)
        total += scan.messages
        if not scan.complete:
            problems.append(scan.problem)
        for record in scan.records:
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                channels[record.id] = record
                if wanted is None or record.topic in wanted:
                    schema = schemas.get(record.schema_id)
                    out_topics.setdefault(record.topic, RawTopic(
                        record.topic, schema.name if schema else '',
                        schema.data.decode('utf-8') if schema else '',
                        _profiles(record.metadata.get('offered_qos_profiles'))))
            elif isinstance(record, Message):
                channel = channels.get(record.channel_id)
                if channel is not None and channel.topic in out_topics:
                    messages.append((channel.topic, record.log_time,
                                     len(messages), bytes(record.data)))
    if total == 0:
        raise BagReadError(f'{path}: the bag holds no message'
                           + (f' ({"; ".join(problems)})' if problems else ' (empty)'))
    try:
        doc = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        listed = doc['rosbag2_bagfile_information'].get('topics_with_message_count', [])
    except (OSError, KeyError, TypeError, AttributeError, yaml.YAMLError):
        listed = []
    for entry in listed:
        tm = entry.get('topic_metadata', {})
        name = tm.get('name')
        if not name or (wanted is not None and name not in wanted):
            continue
        known = out_topics.get(name)
        profiles = _profiles(tm.get('offered_qos_profiles'))
        if known is None:
            out_topics[name] = RawTopic(name, tm.get('type', ''), '', profiles)
        elif not known.qos_profiles and profiles:
            out_topics[name] = RawTopic(name, known.type, known.definition, profiles)
    messages.sort(key=lambda m: (m[1], m[2]))
    return RawBag(path, out_topics, [(t, s, d) for t, s, _, d in messages], not problems,
                  tuple(problems))


def _read_bag_linear(path: Path, wanted: set[str] | None, store: Any) -> BagMessages:
    """:func:`read_bag` through :func:`read_raw` (the fallback for a damaged file)."""
    from rosbags.typesys import get_types_from_msg

    raw = read_raw(path, wanted)
    registered: set[str] = set()
    out: dict[str, list[tuple[int, Any]]] = {name: [] for name in raw.topics}
    for topic in raw.topics.values():
        if topic.definition and topic.type not in registered:
            store.register(get_types_from_msg(topic.definition, topic.type))
            registered.add(topic.type)
    for name, stamp, data in raw.messages:
        msgtype = raw.topics[name].type
        if msgtype in registered:
            out[name].append((stamp, _deserialize(store, data, msgtype)))
    custom = _custom_data(path)
    if raw.problems:
        custom.setdefault(BAG_STATE_KEY, BAG_STATE_RECORDING)
    return BagMessages(path, {n: t.type for n, t in raw.topics.items()}, out, custom,
                       {t.type: t.definition for t in raw.topics.values() if t.definition},
                       raw.problems)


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


def _listed_counts(path: Path) -> dict[str, int]:
    """``metadata.yaml``'s message count per topic (``{}`` when unreadable)."""
    try:
        doc = yaml.safe_load((path / 'metadata.yaml').read_text(encoding='utf-8'))
        return {e['topic_metadata']['name']: int(e['message_count'])
                for e in doc['rosbag2_bagfile_information']['topics_with_message_count']}
    except (OSError, KeyError, TypeError, ValueError, yaml.YAMLError):
        return {}


def read_run_metadata(path: str | Path, name: str = RUN_METADATA_NAME) -> dict[str, str]:
    """The MCAP metadata record ``name`` of the bag (merged if repeated); ``{}`` if none.

    Found wherever it is in the file: through the summary of a closed file, else by
    reading the file linearly to its last whole record (a file cut short, a writer
    killed); ``metadata.yaml`` is not needed.

    :raises BagReadError: when the path is not a bag (:func:`bag_files`)
    """
    from mcap.reader import make_reader
    from mcap.records import Metadata

    out: dict[str, str] = {}
    for file in bag_files(path):
        if _intact(file):
            try:
                with open(file, 'rb') as f:
                    for record in make_reader(f).iter_metadata():
                        if record.name == name:
                            out.update(record.metadata)
                continue
            except Exception:  # noqa: BLE001 - a damaged summary: read the file linearly
                pass
        for record in scan_mcap(file).records:
            if isinstance(record, Metadata) and record.name == name:
                out.update(record.metadata)
    return out


def read_run_report(path: str | Path) -> RunReport | None:
    """The time source's end-of-run report the recorder stored in the bag
    (:data:`~unicycle_scenario.bag_format.RUN_REPORT_METADATA_NAME`); ``None`` when the bag
    has none (recorder killed, or it never saw the final status).

    :raises BagReadError: when the path is not a bag or the stored report is not one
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
    for problem in bag.problems:
        warnings.append(f'{problem}; its last step read is at t = {t[-1]:.2f} s')
    state = bag.custom_data.get(BAG_STATE_KEY)
    if state == BAG_STATE_RECORDING and not bag.problems:
        warnings.append('the recorder did not close this bag (killed?): its last second '
                        'or so is missing')
    listed = _listed_counts(path)
    short = {t: (len(bag.messages.get(t, [])), n) for t, n in listed.items()
             if t in bag.messages and len(bag.messages[t]) < n}
    if short and not bag.problems:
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

