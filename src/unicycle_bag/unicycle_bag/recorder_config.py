"""Configuration of the recorder: its parameters, topic entries, and the run metadata.

Pure (no rclpy): :mod:`unicycle_bag.recorder_node` declares these on the node and the
tests use them directly.

Parameters of node ``recorder`` (all read-only):

``recorder.output_dir`` (string)
    bag directory to create (must not exist, or be empty).
``recorder.topics`` (string array, optional)
    empty or absent (the default): every topic of the graph,
    :meth:`unicycle_scenario.graph.Graph.recorded_topics`, with the recorder's QoS of each
    topic's QoS class (:data:`RECORDER_QOS`, :func:`graph_topic_entries`); the topics of
    the classes :data:`PACED_CLASSES` (one message a step) hold the bag's reorder buffer
    until each has reached the log time being written.  Given, it
    overrides that list: one entry per topic, ``"name:pkg/msg/Type"`` or
    ``"name:pkg/msg/Type:qos"``; ``qos`` is
    a comma-separated list of ``reliable | best_effort``, ``volatile | transient_local``,
    ``keep_last | keep_all``, ``depth=N``.  Defaults: reliable, volatile, keep_last,
    depth 100.  The depth is the recorder's queue: keep it deep even for a latched
    (``transient_local``, publisher depth 1) setpoint, or a busy recorder drops messages
    (measurement in ``docs/design.md#bags``).  Relative
    names resolve in the recorder's namespace, e.g. ``"truth:unicycle_msgs/msg/PlantTruth"``
    becomes ``/unicycle/truth``.
``recorder.metadata_files`` (string array)
    files whose exact text goes into the bag's run metadata record
    (:data:`~unicycle_scenario.bag_format.RUN_METADATA_NAME`: the params files and the
    scenario of the run).
``recorder.run_info`` (string array)
    extra ``"key=value"`` entries of that record (e.g. ``"seed=1"``, ``"mode=lockstep"``).
``recorder.chunk_size``, ``recorder.reorder_window``, ``recorder.max_hold``,
``recorder.compression``
    see :class:`RecorderParams`.

At close the recorder also stores the time source's end-of-run report (the
:data:`~unicycle_scenario.bag_format.RUN_REPORT_KEY` value of its last ``/diagnostics``
status, :func:`run_report_text`) as the record
:data:`~unicycle_scenario.bag_format.RUN_REPORT_METADATA_NAME`.
"""

from __future__ import annotations

import datetime as _dt
import os
import platform
import subprocess
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError, ParamSet, param
from unicycle_scenario.bag_format import FILE_KEY_PREFIX, RUN_REPORT_KEY
from unicycle_scenario.graph import DEFAULT_GRAPH, Graph

from .bag_writer import QosSpec
from .msg_definitions import MessageDefinitionError, normalize_type

__all__ = ['RecorderParams', 'TopicEntry', 'parse_topic_entry', 'parse_run_info', 'run_metadata',
           'RECORDER_QOS', 'PACED_CLASSES', 'graph_topic_entries', 'topic_entries',
           'run_report_text']

#: The recorder's subscription QoS for each QoS class of :data:`unicycle_scenario.graph.QOS_CLASS`:
#: the class's reliability and durability, and ``keep_all`` history so that the recorder may
#: lag behind a fast lockstep run without losing a message (why: docs/design.md#bags); it
#: drains its queue on SIGINT before closing the bag.
RECORDER_QOS: dict[str, QosSpec] = {
    'stream': QosSpec(reliability='reliable', durability='volatile', history='keep_all',
                      depth=100),
    'clock': QosSpec(reliability='reliable', durability='volatile', history='keep_all',
                     depth=100),
    'diagnostics': QosSpec(reliability='reliable', durability='volatile', history='keep_all',
                           depth=100),
    'setpoint': QosSpec(reliability='reliable', durability='transient_local',
                        history='keep_all', depth=100),
    'operator': QosSpec(reliability='reliable', durability='volatile', history='keep_all',
                        depth=100),
    'latched': QosSpec(reliability='reliable', durability='transient_local',
                       history='keep_all', depth=100),
}

#: The QoS classes whose topics carry one message a step (``/clock``, the setpoint, every
#: ``stream``): the bag writer's paced topics (:class:`~unicycle_bag.bag_writer.BagWriter`),
#: so that a node off the step path lagging behind (the robot view) is still written at
#: its stamps.
PACED_CLASSES = frozenset({'clock', 'setpoint', 'stream'})


@dataclass(frozen=True)
class RecorderParams(ParamSet):
    """Scalar parameters of the recorder (``recorder.*``); defaults are the writer's design."""

    output_dir: str = param('', doc='bag directory to create (must not exist or be empty); '
                                    "'' = a fresh runs/recorder-<timestamp>/bag",
                            source='run layout runs/<scenario>-<timestamp>/')
    chunk_size: int = param('bytes', 1024, 16 * 2**20, default=32 * 1024,
                            doc='MCAP chunk size: at most this much is lost when the '
                                'recorder is killed',
                            source='design: ~1 s of the robot topics')
    reorder_window: float = param('s', 0.0, 60.0, default=1.0,
                                  doc='messages are held this long (log time) and written '
                                      'in stamp order',
                                  source='design: a few lockstep periods of slack')
    max_hold: float = param('s', 0.0, 600.0, default=15.0,
                            doc='while a topic published every step lags, messages are '
                                'held up to this long (log time) for it; at least '
                                'reorder_window',
                            source='design: beyond the 10 s a late message keeps its stamp '
                                   '(recorder_node.LOG_WINDOW_BEHIND)')
    compression: str = param('', doc='MCAP chunk compression', source='design',
                             choices=('zstd', 'lz4', 'none'), default='zstd')

    def validate(self) -> None:
        if self.max_hold < self.reorder_window:
            raise ParameterError(f'max_hold = {self.max_hold} s: expected >= reorder_window '
                                 f'= {self.reorder_window} s')


@dataclass(frozen=True)
class TopicEntry:
    """One ``recorder.topics`` entry: topic name as given, message type, QoS."""

    name: str
    type: str
    qos: QosSpec
    #: one message a step (a :data:`PACED_CLASSES` topic of the graph)
    paced: bool = False


def parse_topic_entry(entry: str, key: str = 'recorder.topics') -> TopicEntry:
    """Parse ``"name:pkg/msg/Type[:qos,...]"`` (see the module docstring).

    :raises ConfigError: naming ``key``, the entry and the problem
    """
    parts = entry.strip().split(':')
    if len(parts) not in (2, 3) or not parts[0] or not parts[1]:
        raise ConfigError(f'{key}: entry {entry!r}: expected "name:pkg/msg/Type" or '
                          f'"name:pkg/msg/Type:qos"')
    name, type_name = parts[0].strip(), parts[1].strip()
    try:
        type_name = normalize_type(type_name)
    except MessageDefinitionError as err:
        raise ConfigError(f'{key}: entry {entry!r}: {err}') from None
    settings = {'reliability': 'reliable', 'durability': 'volatile', 'history': 'keep_last'}
    depth: int | None = None
    tokens = [t.strip() for t in parts[2].split(',')] if len(parts) == 3 else []
    groups = {'reliable': 'reliability', 'best_effort': 'reliability',
              'volatile': 'durability', 'transient_local': 'durability',
              'keep_last': 'history', 'keep_all': 'history'}
    for token in tokens:
        if token in groups:
            settings[groups[token]] = token
        elif token.startswith('depth='):
            try:
                depth = int(token[len('depth='):])
            except ValueError:
                depth = -1
            if depth < 1:
                raise ConfigError(f'{key}: entry {entry!r}: {token!r}: depth must be an '
                                  'integer >= 1')
        else:
            raise ConfigError(f'{key}: entry {entry!r}: unknown QoS setting {token!r}; '
                              f'allowed: {", ".join(groups)}, depth=N')
    if depth is None:
        depth = 100
    return TopicEntry(name, type_name, QosSpec(depth=depth, **settings))


def graph_topic_entries(graph: Graph = DEFAULT_GRAPH) -> list[TopicEntry]:
    """One entry per topic of ``graph`` (:meth:`~unicycle_scenario.graph.Graph.recorded_topics`),
    with the recorder's QoS of the topic's class (:data:`RECORDER_QOS`)."""
    return [TopicEntry(name, normalize_type(type_name), RECORDER_QOS[qos_class],
                       qos_class in PACED_CLASSES)
            for name, type_name, qos_class in graph.recorded_topics()]


def topic_entries(override: Sequence[str] = (), graph: Graph = DEFAULT_GRAPH,
                  key: str = 'recorder.topics') -> list[TopicEntry]:
    """The topics to record: ``override`` parsed (:func:`parse_topic_entry`) when given,
    else every topic of ``graph`` (:func:`graph_topic_entries`)."""
    if override:
        return [parse_topic_entry(e, key) for e in override]
    return graph_topic_entries(graph)


def run_report_text(statuses: Iterable[tuple[str, Mapping[str, str]]]) -> str | None:
    """The run report carried by a ``/diagnostics`` message: the value of
    :data:`~unicycle_scenario.bag_format.RUN_REPORT_KEY` in the first status that has it.

    :param statuses: ``(status name, {key: value})`` of each status of the message
    :returns: the report's YAML text, ``None`` when no status carries one
    """
    for _name, values in statuses:
        if RUN_REPORT_KEY in values:
            return values[RUN_REPORT_KEY]
    return None


def parse_run_info(entries: Sequence[str], key: str = 'recorder.run_info') -> dict[str, str]:
    """``["seed=1", "mode=lockstep"]`` → ``{'seed': '1', 'mode': 'lockstep'}``.

    :raises ConfigError: on an entry without ``=`` or with an empty key
    """
    out: dict[str, str] = {}
    for entry in entries:
        k, sep, v = entry.partition('=')
        if not sep or not k.strip():
            raise ConfigError(f'{key}: entry {entry!r}: expected "key=value"')
        out[k.strip()] = v
    return out


def _git_describe(where: Path) -> str:
    try:
        done = subprocess.run(['git', '-C', str(where), 'describe', '--always', '--dirty',
                               '--tags'], capture_output=True, text=True, timeout=5)
    except (OSError, subprocess.SubprocessError):
        return ''
    return done.stdout.strip() if done.returncode == 0 else ''


def run_metadata(files: Iterable[str | Path], run_info: Mapping[str, str] | None = None,
                 topics: Sequence[str] = ()) -> dict[str, str]:
    """The run metadata record (:data:`RUN_METADATA_NAME`): the exact text of ``files``
    and run facts.

    Keys: ``file:<absolute path>`` (:data:`~unicycle_scenario.bag_format.FILE_KEY_PREFIX`;
    text of each file), ``files`` (their paths, one a
    line), ``created_utc``, ``host``, ``git_describe`` (of the first file's checkout, when
    it is one), ``topics`` (one a line), and the ``run_info`` entries.

    :raises ConfigError: when a file cannot be read (naming it)
    """
    out: dict[str, str] = {}
    paths = [Path(f).resolve() for f in files]
    for path in paths:
        try:
            out[f'{FILE_KEY_PREFIX}{path}'] = path.read_text(encoding='utf-8')
        except OSError as err:
            raise ConfigError(f'recorder.metadata_files: {path}: cannot read: '
                              f'{err.strerror or err}') from None
    out['files'] = '\n'.join(str(p) for p in paths)
    out['created_utc'] = _dt.datetime.now(_dt.UTC).isoformat(timespec='seconds')
    out['host'] = platform.node()
    out['git_describe'] = _git_describe(paths[0].parent if paths else Path(os.getcwd()))
    out['topics'] = '\n'.join(topics)
    out.update(run_info or {})
    return out
