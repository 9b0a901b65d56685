"""A rosbag2 bag writer (MCAP storage) that survives being killed.

The bag is what ``ros2 bag record -s mcap`` writes on Jazzy: a directory holding
``metadata.yaml`` (rosbag2 metadata version 9) and one MCAP file ``<dir>_0.mcap`` with the
``ros2`` profile, one ``ros2msg`` schema per message type (the full definition with its
dependencies, :mod:`unicycle_bag.msg_definitions`), one channel per topic (``cdr``
encoding, channel metadata ``offered_qos_profiles`` and ``topic_type_hash``) and the
serialized messages as they came off the wire.  No ROS dependency.

Surviving a kill (SIGKILL, power cut aside):

* chunks are small (``chunk_size``, default 32 KiB: about one second of the robot's topics)
  and each one goes to the file as soon as it is complete;
* each chunk (and each metadata record) is written together with a provisional end of
  file -- a DataEnd record, a Footer without summary, and the closing magic -- in one
  ``write`` call at the end of the data, overwriting the previous provisional end.  At
  any moment the file on disk is therefore a complete, valid MCAP file ending after the
  last complete chunk; readers fall back to scanning it from the start (rosbags and the
  ``mcap`` package do: the tests kill a writer and read its bag with both);
* ``metadata.yaml`` is written when the bag opens and rewritten after every chunk with the
  message counts on disk (``custom_data``: :data:`~unicycle_scenario.bag_format.BAG_STATE_KEY`
  = ``recording``), so a killed
  bag's directory is a readable rosbag2 bag; :meth:`BagWriter.close` writes the MCAP
  summary (indexes, statistics) and the final ``metadata.yaml`` (``bag_state: closed``);
* the file is always in log-time order, so that every prefix of it -- a killed bag -- is
  read by an unindexed reader (rosbags refuses "Unindexed MCAP messages are not in
  timestamp order"): messages pass through a short reorder buffer (``reorder_window_ns``
  of log time, default 1 s), and a message that arrives older than one already written
  (later than the window: a stamp from the past, e.g. a status stamped at its event, or a
  foreign publisher's stamp) is written with the newest log time written so far -- its
  receipt position -- while its publish time keeps its own stamp
  (:attr:`BagWriter.late_messages` counts them);
* a topic published once a step by a node off the step path (``paced_topics``: the robot
  view's ``/tf``, whose node nobody waits for) can fall behind the others by more than the
  window -- in a lockstep run 1 s of log time is a few tens of milliseconds of wall time,
  one descheduling of that node.  So the buffer is also held until every paced topic has
  reached the log time being written (a watermark), for at most ``max_hold_ns`` behind the
  newest message (a paced topic not heard yet or gone quiet -- its node not started or
  dead, the run over -- holds no longer).

What a kill loses: the messages of the chunk being filled and of the reorder buffer, i.e.
up to ``chunk_size`` bytes plus ``reorder_window_ns`` of log time (``max_hold_ns`` while
a paced topic lags).  The process dying
inside the one ``write`` call of a chunk (microseconds) can leave a file cut short;
:func:`unicycle_bag.recover.recover_bag` (console script ``bag_recover``) repairs any such
bag, and rewrites it fully indexed.  Data is not fsync'ed before :meth:`BagWriter.close`: a
killed process loses nothing the kernel has, a power cut may.
"""

from __future__ import annotations

import heapq
import os
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any, cast

import yaml
from mcap.data_stream import RecordBuilder
from mcap.records import DataEnd, Footer
from mcap.writer import MCAP0_MAGIC, CompressionType, Writer
from mcap.writer import __version__ as _mcap_version

from unicycle_scenario.bag_format import (
    BAG_STATE_CLOSED,
    BAG_STATE_KEY,
    BAG_STATE_RECORDING,
)

from .msg_definitions import message_definition, normalize_type, type_description_hash

__all__ = ['QosSpec', 'TopicSpec', 'BagWriter', 'BagWriterError', 'ROSBAG2_VERSION']

#: rosbag2 metadata version written by Jazzy (read by rosbags 0.11.9: versions <= 9).
ROSBAG2_VERSION = 9
#: RMW "infinite" duration as rosbag2 writes it in the QoS of metadata.yaml.
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
_LIBRARY = f'unicycle_bag.bag_writer; mcap-python {_mcap_version}'
#: custom_data key telling whether the writer closed the bag ('closed') or not.
STATE_KEY = BAG_STATE_KEY


class BagWriterError(RuntimeError):
    """Wrong use of a :class:`BagWriter` (unknown topic, closed bag, existing directory)."""


@dataclass(frozen=True)
class QosSpec:
    """QoS of a recorded topic, as rosbag2 stores the publishers' offered QoS.

    :param reliability: ``'reliable'`` or ``'best_effort'``
    :param durability: ``'volatile'`` or ``'transient_local'``
    :param history: ``'keep_last'`` or ``'keep_all'``
    :param depth: history depth (messages)
    """

    reliability: str = 'reliable'
    durability: str = 'volatile'
    history: str = 'keep_last'
    depth: int = 100

    def __post_init__(self) -> None:
        choices = {'reliability': ('reliable', 'best_effort'),
                   'durability': ('volatile', 'transient_local'),
                   'history': ('keep_last', 'keep_all')}
        for name, allowed in choices.items():
            if getattr(self, name) not in allowed:
                raise ValueError(f'QoS {name} = {getattr(self, name)!r}; allowed: '
                                 f'{", ".join(allowed)}')
        if isinstance(self.depth, bool) or not isinstance(self.depth, int) or self.depth < 0:
            raise ValueError(f'QoS depth = {self.depth!r}; expected an integer >= 0')

    def to_rosbag2(self) -> dict[str, Any]:
        """One entry of ``offered_qos_profiles`` (rosbag2 metadata version 9)."""
        return {
            'history': self.history, 'depth': self.depth, 'reliability': self.reliability,
            'durability': self.durability, 'deadline': dict(_INFINITE),
            'lifespan': dict(_INFINITE), 'liveliness': 'automatic',
            'liveliness_lease_duration': dict(_INFINITE),
            'avoid_ros_namespace_conventions': False,
        }

    @classmethod
    def from_rosbag2(cls, entry: Mapping[str, Any]) -> QosSpec:
        """Inverse of :meth:`to_rosbag2` (names or rmw enum numbers)."""
        def name(key: str, names: Sequence[str], default: str) -> str:
            value = entry.get(key, default)
            if isinstance(value, int):
                return names[value] if 0 <= value < len(names) else default
            return str(value).lower()
        return cls(reliability=name('reliability', ('system_default', 'reliable', 'best_effort'),
                                    'reliable'),
                   durability=name('durability', ('system_default', 'transient_local',
                                                  'volatile'), 'volatile'),
                   history=name('history', ('system_default', 'keep_last', 'keep_all'),
                                'keep_last'),
                   depth=int(entry.get('depth', 100)))


@dataclass(frozen=True)
class TopicSpec:
    """A topic to record.

    :param name: fully qualified topic name, e.g. ``'/unicycle/truth'``
    :param type: message type, ``'pkg/msg/Type'`` (``'pkg/Type'`` accepted)
    :param qos: the QoS it is published with
    :param definition: ``ros2msg`` schema text; ``None``: looked up in the ament index
    :param type_hash: RIHS01 type hash; ``None``: looked up in the ament index
    """

    name: str
    type: str
    qos: QosSpec = field(default_factory=QosSpec)
    definition: str | None = None
    type_hash: str | None = None

    def __post_init__(self) -> None:
        if not self.name.startswith('/'):
            raise ValueError(f'topic {self.name!r}: expected a fully qualified name (/...)')
        object.__setattr__(self, 'type', normalize_type(self.type))


class _CheckpointFile:
    """The MCAP writer's output stream: buffers what it writes, lands it with the end.

    :meth:`commit` writes the buffered bytes followed by the provisional end of file in
    one ``write`` at the end of the committed data, so between commits the file on disk
    is always a complete MCAP file; the next commit overwrites the provisional end.  Only
    a process dying inside that one ``write`` call (a few microseconds per chunk) can
    leave a file without its end (:func:`recover_bag` repairs it).  Deliberately not an
    ``io.RawIOBase``: the MCAP writer would wrap that in its own buffer.
    """

    def __init__(self, path: Path) -> None:
        # noqa SIM115: the stream owns the file for the recording; close() closes it
        self.f = open(path, 'w+b', buffering=0)  # noqa: SIM115
        self.buffer = bytearray()
        self.committed = 0          # file offset where the buffered bytes will go
        self.writes = 0             # non-empty write calls of the MCAP writer

    def write(self, data: Any) -> int:
        if len(data):
            self.writes += 1
            self.buffer += data
        return len(data)

    def tell(self) -> int:
        return self.committed + len(self.buffer)

    def flush(self) -> None:
        """Called by the MCAP writer; the data lands at the next :meth:`commit`."""

    def commit(self, end: bytes) -> None:
        """Write the buffered bytes and ``end`` at the committed offset, in one write."""
        data = bytes(self.buffer) + end
        self.f.seek(self.committed)
        view = memoryview(data)
        while view:                        # regular files: one call unless interrupted
            view = view[self.f.write(view):]
        self.committed += len(self.buffer)
        self.buffer.clear()

    def close(self) -> None:
        self.commit(b'')
        self.f.truncate(self.committed)
        os.fsync(self.f.fileno())
        self.f.close()


def _provisional_end() -> bytes:
    builder = RecordBuilder()
    DataEnd(0).write(builder)
    Footer(summary_start=0, summary_offset_start=0, summary_crc=0).write(builder)
    return builder.end() + MCAP0_MAGIC


_PROVISIONAL_END = _provisional_end()
_Dumper = getattr(yaml, 'CSafeDumper', yaml.SafeDumper)   # libyaml: ~10x faster


class BagWriter:
    """Write a rosbag2 bag (MCAP storage) of serialized messages; see the module docstring.

    :param directory: the bag directory; created; must not exist or be empty
    :param topics: the topics that will be written (fully qualified names)
    :param chunk_size: MCAP chunk size [bytes] (what a kill may lose)
    :param compression: chunk compression ``'zstd'``, ``'lz4'`` or ``'none'``
    :param reorder_window_ns: messages are held until a message ``reorder_window_ns``
        younger (log time) arrives, and written in log-time order [ns]; 0 writes at once
    :param paced_topics: topics with one message a step (among ``topics``): messages are
        also held until each of them has reached their log time
    :param max_hold_ns: ... but never longer than until a message ``max_hold_ns`` younger
        arrives [ns]; at least ``reorder_window_ns``
    :param prefixes: ament prefixes to look definitions up in (default ``AMENT_PREFIX_PATH``)
    :param storage_name: MCAP file name (default ``<directory name>_0.mcap``)
    :param custom_data: rosbag2 ``custom_data`` entries of ``metadata.yaml``
    :raises BagWriterError: when the directory exists and is not empty
    :raises MessageDefinitionError: when a topic's message definition is not found
    """

    def __init__(self, directory: str | Path, topics: Sequence[TopicSpec], *,
                 chunk_size: int = 32 * 1024, compression: str = 'zstd',
                 reorder_window_ns: int = 1_000_000_000,
                 paced_topics: Iterable[str] = (), max_hold_ns: int = 15_000_000_000,
                 prefixes: Sequence[str | Path] | None = None, storage_name: str | None = None,
                 custom_data: Mapping[str, str] | None = None) -> None:
        self.directory = Path(directory)
        if self.directory.exists() and any(self.directory.iterdir()):
            raise BagWriterError(f'{self.directory}: bag directory exists and is not empty')
        names = [t.name for t in topics]
        if len(set(names)) != len(names):
            raise BagWriterError(f'duplicate topics in {names}')
        if chunk_size < 1024:
            raise BagWriterError(f'chunk_size = {chunk_size} bytes; expected >= 1024')
        if reorder_window_ns < 0:
            raise BagWriterError(f'reorder_window_ns = {reorder_window_ns}; expected >= 0')
        if max_hold_ns < reorder_window_ns:
            raise BagWriterError(f'max_hold_ns = {max_hold_ns}; expected >= reorder_window_ns '
                                 f'= {reorder_window_ns}')
        paced = set(paced_topics)
        if not paced <= set(names):
            raise BagWriterError(f'paced topics {sorted(paced - set(names))} are not among '
                                 f'the topics')
        compressions = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                        'none': CompressionType.NONE}
        if compression not in compressions:
            raise BagWriterError(f'compression = {compression!r}; allowed: zstd, lz4, none')
        self.topics: tuple[TopicSpec, ...] = tuple(
            TopicSpec(t.name, t.type, t.qos,
                      t.definition if t.definition is not None
                      else message_definition(t.type, prefixes),
                      t.type_hash if t.type_hash is not None
                      else type_description_hash(t.type, prefixes))
            for t in topics)
        self.reorder_window_ns = int(reorder_window_ns)
        self.max_hold_ns = int(max_hold_ns)
        #: newest log time of each paced topic (-1: none yet); the watermark is their minimum
        self._paced_newest: dict[str, int] = dict.fromkeys(sorted(paced), -1)
        self.custom_data = dict(custom_data or {})
        self.directory.mkdir(parents=True, exist_ok=True)
        self.storage_path = self.directory / (storage_name or f'{self.directory.name}_0.mcap')
        self.metadata_path = self.directory / 'metadata.yaml'

        self._stream = _CheckpointFile(self.storage_path)
        # the MCAP writer duck-types its output: write, tell, flush are all it calls
        self._writer = Writer(cast(IO[bytes], self._stream), chunk_size=chunk_size,
                              compression=compressions[compression])
        self._writer.start(profile='ros2', library=_LIBRARY)
        self._channel: dict[str, int] = {}
        schema_ids: dict[str, int] = {}
        for t in self.topics:
            if t.type not in schema_ids:
                schema_ids[t.type] = self._writer.register_schema(
                    t.type, 'ros2msg', (t.definition or '').encode('utf-8'))
            qos_text = yaml.safe_dump([t.qos.to_rosbag2()], sort_keys=False).strip()
            self._channel[t.name] = self._writer.register_channel(
                t.name, 'cdr', schema_ids[t.type],
                {'offered_qos_profiles': qos_text, 'topic_type_hash': t.type_hash or ''})
        self._heap: list[tuple[int, int, str, bytes, int]] = []
        self._sequence = 0
        self._newest = -1
        self._last_written = -1
        self._written: dict[str, int] = {t.name: 0 for t in self.topics}
        self._on_disk: dict[str, int] = dict(self._written)
        self._time_range = [2**63 - 1, -1]       # [min, max] log time written
        self._on_disk_range = [2**63 - 1, -1]
        self._late = 0
        self._topic_yaml: list[str] | None = None
        self._writes_seen = self._stream.writes
        self._closed = False
        self._checkpoint(chunk_written=True)

    # ------------------------------------------------------------------ writing
    def write(self, topic: str, cdr: bytes, log_time_ns: int,
              publish_time_ns: int | None = None) -> None:
        """Add one serialized message.

        :param topic: fully qualified topic name (one of ``topics``)
        :param cdr: the CDR bytes as received (encapsulation header included)
        :param log_time_ns: log time [ns] (the graph uses the header stamp: simulated time)
        :param publish_time_ns: publish time [ns]; default ``log_time_ns``
        :raises BagWriterError: on an unknown topic, a negative time or a closed bag
        """
        if self._closed:
            raise BagWriterError(f'{self.directory}: bag is closed')
        if topic not in self._channel:
            raise BagWriterError(f'topic {topic!r} was not declared; declared: '
                                 f'{", ".join(self._channel)}')
        log_time_ns = int(log_time_ns)
        if log_time_ns < 0:
            raise BagWriterError(f'{topic}: log time {log_time_ns} ns is negative')
        publish = log_time_ns if publish_time_ns is None else int(publish_time_ns)
        self._sequence += 1
        heapq.heappush(self._heap, (log_time_ns, self._sequence, topic, bytes(cdr), publish))
        if log_time_ns > self._newest:
            self._newest = log_time_ns
        paced = self._paced_newest
        if paced.get(topic, log_time_ns) < log_time_ns:
            paced[topic] = log_time_ns
        up_to = self._newest - self.reorder_window_ns
        if paced:
            up_to = max(min(up_to, min(paced.values())), self._newest - self.max_hold_ns)
        self._release(up_to)

    def add_metadata(self, name: str, data: Mapping[str, str]) -> None:
        """Write an MCAP metadata record (at once, outside the chunks).

        :param name: record name, e.g. :data:`~unicycle_scenario.bag_format.RUN_METADATA_NAME`
        :param data: string keys and values (e.g. the text of the params files used)
        """
        if self._closed:
            raise BagWriterError(f'{self.directory}: bag is closed')
        record = {str(k): str(v) for k, v in data.items()}
        self._writer.add_metadata(name, record)
        self._checkpoint(chunk_written=False)

    def close(self) -> None:
        """Write every held message, the MCAP summary and the final ``metadata.yaml``.

        Idempotent.
        """
        if self._closed:
            return
        self._release(2**63)
        self._closed = True
        self.custom_data[STATE_KEY] = BAG_STATE_CLOSED
        info = self._bag_information(self._written, self._time_range)
        self._writer.add_metadata('rosbag2', {
            'serialized_metadata': yaml.safe_dump(info, sort_keys=False),
            'ROS_DISTRO': 'jazzy'})
        self._writer.finish()
        self._stream.close()
        self._write_metadata_yaml(self._written, self._time_range)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # --------------------------------------------------------------- inspection
    @property
    def message_counts(self) -> dict[str, int]:
        """Messages handed to the MCAP writer, per topic (held ones excluded)."""
        return dict(self._written)

    @property
    def held_messages(self) -> int:
        """Messages waiting in the reorder buffer."""
        return len(self._heap)

    @property
    def late_messages(self) -> int:
        """Messages that arrived older than one already written: written at the newest
        log time so far (their own stamp is their publish time)."""
        return self._late

    @property
    def closed(self) -> bool:
        return self._closed

    # ---------------------------------------------------------------- internals
    def _release(self, up_to_ns: int) -> None:
        heap, writer, stream = self._heap, self._writer, self._stream
        while heap and heap[0][0] <= up_to_ns:
            log_time, seq, topic, data, publish = heapq.heappop(heap)
            if log_time < self._last_written:
                self._late += 1            # keep the file in log-time order
                log_time = self._last_written
            else:
                self._last_written = log_time
            writer.add_message(self._channel[topic], log_time, data, publish, seq)
            self._written[topic] += 1
            rng = self._time_range
            if log_time < rng[0]:
                rng[0] = log_time
            if log_time > rng[1]:
                rng[1] = log_time
            if stream.writes != self._writes_seen:      # a chunk went to the file
                self._checkpoint(chunk_written=True)

    def _checkpoint(self, chunk_written: bool) -> None:
        """Land the written data with the provisional end of file; refresh metadata.yaml.

        :param chunk_written: a chunk was just written, so every message handed to the
            MCAP writer is on disk (after a metadata record, the chunk being filled is not)
        """
        self._stream.commit(_PROVISIONAL_END)
        self._writes_seen = self._stream.writes
        if chunk_written:
            self._on_disk = dict(self._written)
            self._on_disk_range = list(self._time_range)
        self.custom_data.setdefault(STATE_KEY, BAG_STATE_RECORDING)
        self._write_metadata_yaml(self._on_disk, self._on_disk_range)

    def _bag_information(self, counts: Mapping[str, int],
                         time_range: Sequence[int]) -> dict[str, Any]:
        total = sum(counts.values())
        start = time_range[0] if total else 0
        duration = max(0, time_range[1] - time_range[0]) if total else 0
        name = self.storage_path.name
        return {
            'version': ROSBAG2_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': total,
            'topics_with_message_count': [
                {'topic_metadata': {'name': t.name, 'type': t.type,
                                    'serialization_format': 'cdr',
                                    'offered_qos_profiles': [t.qos.to_rosbag2()],
                                    'type_description_hash': t.type_hash or ''},
                 'message_count': counts[t.name]}
                for t in self.topics],
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [name],
            'files': [{'path': name, 'starting_time': {'nanoseconds_since_epoch': start},
                       'duration': {'nanoseconds': duration}, 'message_count': total}],
            'custom_data': dict(self.custom_data) or None,
            'ros_distro': 'jazzy',
        }

    def _metadata_text(self, counts: Mapping[str, int], time_range: Sequence[int]) -> str:
        """``metadata.yaml`` text; equal to dumping :meth:`_bag_information`, but the
        static topic blocks are rendered once (yaml's emitter costs ~5 ms per call)."""
        if self._topic_yaml is None:
            info = self._bag_information(counts, time_range)
            self._topic_yaml = [
                _indent(yaml.dump(e['topic_metadata'], Dumper=_Dumper, sort_keys=False), 6)
                for e in info['topics_with_message_count']]
        total = sum(counts.values())
        start = time_range[0] if total else 0
        duration = max(0, time_range[1] - time_range[0]) if total else 0
        name = yaml.dump(self.storage_path.name, Dumper=_Dumper).replace('\n...', '').strip()
        topics = ''.join(f'  - topic_metadata:\n{block}    message_count: {counts[t.name]}\n'
                         for t, block in zip(self.topics, self._topic_yaml))
        custom = (_indent(yaml.dump(dict(self.custom_data), Dumper=_Dumper, sort_keys=False), 4)
                  if self.custom_data else None)
        return (
            'rosbag2_bagfile_information:\n'
            f'  version: {ROSBAG2_VERSION}\n'
            '  storage_identifier: mcap\n'
            f'  duration:\n    nanoseconds: {duration}\n'
            f'  starting_time:\n    nanoseconds_since_epoch: {start}\n'
            f'  message_count: {total}\n'
            '  topics_with_message_count:\n' + (topics or '') +
            "  compression_format: ''\n"
            "  compression_mode: ''\n"
            f'  relative_file_paths:\n  - {name}\n'
            f'  files:\n  - path: {name}\n'
            f'    starting_time:\n      nanoseconds_since_epoch: {start}\n'
            f'    duration:\n      nanoseconds: {duration}\n'
            f'    message_count: {total}\n' +
            (f'  custom_data:\n{custom}' if custom else '  custom_data: null\n') +
            '  ros_distro: jazzy\n')

    def _write_metadata_yaml(self, counts: Mapping[str, int],
                             time_range: Sequence[int]) -> None:
        tmp = self.metadata_path.with_name('.metadata.yaml.tmp')
        tmp.write_text(self._metadata_text(counts, time_range), encoding='utf-8')
        os.replace(tmp, self.metadata_path)


def _indent(text: str, n: int) -> str:
    pad = ' ' * n
    return ''.join(pad + line + '\n' for line in text.splitlines())
