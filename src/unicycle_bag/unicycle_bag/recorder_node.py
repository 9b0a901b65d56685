"""The ``recorder`` node: every topic of the graph, as serialized bytes, into a rosbag2/MCAP bag.

The topics are :meth:`unicycle_scenario.graph.Graph.recorded_topics` (QoS by topic class,
:data:`~unicycle_bag.recorder_config.RECORDER_QOS`) unless ``recorder.topics`` lists
others.
Subscribes with ``raw=True`` (no deserialization) and hands the CDR bytes to
:class:`~unicycle_bag.bag_writer.BagWriter` with log time = the message's own stamp
(simulated time in lockstep), read from the bytes by
:func:`~unicycle_lockstep.cdr.stamp_ns` (for ``/tf`` and markers, a sequence of stamped
messages: the first one's, :func:`~unicycle_lockstep.cdr.first_element_stamp_ns`), when
that stamp lies in the current step's window (:func:`log_time_ns`: from
:data:`LOG_WINDOW_BEHIND` before to :data:`LOG_WINDOW_AHEAD` after the newest ``/clock``
stamp received); otherwise -- a
far-future or wall-clock stamp of a foreign publisher, a stamp of 0 -- and for messages
without a leading stamp, the receive time on the graph's clock (the newest ``/clock`` stamp;
before the first, the node clock, a stamp near 0 -- lockstep's start -- kept; in a realtime
run, ``recorder.run_info`` saying ``mode=realtime``, the system clock: ROS time), so that
no message can stretch the bag.  The message itself is recorded as
received, its stamp unchanged.
Every message is recorded as received, except a byte-identical repeat of one of the last
:data:`REPEAT_WINDOW` messages on a graph topic: a lockstep re-delivery (a step
re-published, answered from a cache) or the 1 Hz repeat of a node's last ``/diagnostics``
status, recorded once -- distinct messages with one stamp (a foreign publisher's) are all
kept.  The operator inputs (``joy``, ``cmd_vel``, ``setpoint_in``:
:data:`unicycle_scenario.topics.OPERATOR_INPUTS`) are recorded every one, repeats included
(a joystick repeats its state; each message refreshes its source's timeout), with the
receive time as log time (their stamps are the sender's clock).
The parameters are those of :mod:`unicycle_bag.recorder_config`; the run metadata record
(:data:`~unicycle_scenario.bag_format.RUN_METADATA_NAME`) holds the exact text of
``recorder.metadata_files``.  The last run report seen on ``/diagnostics`` (the time
source's status value :data:`~unicycle_scenario.bag_format.RUN_REPORT_KEY`) is written as
the record :data:`~unicycle_scenario.bag_format.RUN_REPORT_METADATA_NAME` when the bag
closes.

On SIGINT or SIGTERM the node stops spinning, takes what is still queued (until the
topics have been quiet for 0.2 s -- at most :data:`DRAIN_TRICKLE` messages: a publisher
outside the graph still sending does not hold the close back --, at most 30 s), closes
the bag and exits 0.  A bad
parameter stops start-up with a message naming it, exit status 2.
"""

from __future__ import annotations

import importlib
import sys
import time
from collections import OrderedDict
from collections.abc import Sequence
from functools import partial
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.experimental import EventsExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.time import Time
from rclpy.timer import Timer

from unicycle_lockstep.cdr import first_element_stamp_ns
from unicycle_lockstep.cdr import stamp_ns as cdr_stamp_ns
from unicycle_lockstep.readiness import IGNORED_TOPICS, MATCHED_KEY, format_matched, startup_trace
from unicycle_model.config import ConfigError
from unicycle_model.paramset import ParameterError
from unicycle_ros.convert import to_time
from unicycle_ros.node import (
    READY_PERIOD,
    READY_REPEAT,
    Profiler,
    StopSignals,
    spin_turn,
    status_stamp_ns,
)
from unicycle_ros.params import declare_params
from unicycle_ros.qos import DIAGNOSTICS_QOS
from unicycle_scenario import topics as T
from unicycle_scenario.bag_format import RUN_METADATA_NAME, RUN_REPORT_KEY, RUN_REPORT_METADATA_NAME
from unicycle_scenario.graph import DEFAULT_GRAPH
from unicycle_scenario.run_params import new_run_dir

from .bag_writer import BagWriter, BagWriterError, QosSpec, TopicSpec
from .msg_definitions import (
    MessageDefinitionError,
    starts_with_stamp,
    starts_with_stamped_sequence,
)
from .recorder_config import (
    RecorderParams,
    parse_run_info,
    run_metadata,
    run_report_text,
    topic_entries,
)

__all__ = ['RecorderNode', 'main', 'RepeatFilter', 'REPEAT_WINDOW', 'LOG_WINDOW_AHEAD',
           'LOG_WINDOW_BEHIND', 'log_time_ns']

# readiness is checked every READY_PERIOD until stepping starts, reported when it changed
# and again, unchanged, every READY_REPEAT -- as every graph node does (unicycle_ros.node)
#: once stepping has started, the last status is re-published unchanged this often: the
#: time master's heartbeat of the recorder (realtime: silent for ``graph.dead_after`` it
#: ends the run naming the recorder) [s wall]
HEARTBEAT_PERIOD = 0.2
#: at the end, 0.2 s with at most this many messages is quiet: a queue being drained
#: delivers hundreds, a publisher outside the graph still sending (``ros2 topic pub -r
#: 10`` on a graph topic) a few -- it kept the close from its quiet until the runner's
#: SIGKILL, and the bag lost its last chunk
DRAIN_TRICKLE = 5
#: how many recent messages per topic a repeat is looked for in
REPEAT_WINDOW = 256
#: a message stamped up to this far after the newest /clock is logged at its stamp [ns]
#: (the commander's setpoint runs one step, 55 ms, ahead)
LOG_WINDOW_AHEAD = 250_000_000
#: ... and up to this far before it [ns]: a late message of a lagging participant (the
#: robot view, off the step path, can lag a fast lockstep run by the 100-message depth of
#: a stream, 5.5 s of steps; the bag writer holds its reorder buffer for it,
#: ``recorder.max_hold``), a status stamped at its event
LOG_WINDOW_BEHIND = 10_000_000_000


def log_time_ns(stamp_ns: int | None, clock_ns: int, also: Sequence[int] = ()) -> int:
    """The log time of a message stamped ``stamp_ns`` (``None``: no leading stamp)
    received when the graph's clock reads ``clock_ns`` [ns]: the stamp when it lies in
    ``[c - LOG_WINDOW_BEHIND, c + LOG_WINDOW_AHEAD]`` for ``c`` = ``clock_ns`` or one of
    ``also`` (before the first ``/clock``: the other possible time bases), else
    ``clock_ns``."""
    if stamp_ns is not None:
        for c in (clock_ns, *also):
            if c - LOG_WINDOW_BEHIND <= stamp_ns <= c + LOG_WINDOW_AHEAD:
                return stamp_ns
    return clock_ns


class RepeatFilter:
    """Byte-identical repeats among the last ``window`` messages of one topic.

    :param window: messages remembered (a repeat refreshes its entry)
    """

    def __init__(self, window: int = REPEAT_WINDOW) -> None:
        self.window = window
        self._seen: OrderedDict[bytes, None] = OrderedDict()

    def is_repeat(self, data: bytes) -> bool:
        """``True`` for a repeat (not to be recorded again); remembers ``data``."""
        if data in self._seen:
            self._seen.move_to_end(data)
            return True
        self._seen[data] = None
        if len(self._seen) > self.window:
            self._seen.popitem(last=False)
        return False

_ARRAYS = {
    'recorder.topics': 'topics to record instead of the graph\'s (empty: every topic of '
                       'the graph), "name:pkg/msg/Type[:qos]" (qos: reliable|'
                       'best_effort, volatile|transient_local, keep_last|keep_all, depth=N)',
    'recorder.metadata_files': 'files whose exact text is stored in the bag (params files, '
                               'scenario)',
    'recorder.run_info': 'extra "key=value" entries of the bag\'s run metadata record',
}


def qos_profile(spec: QosSpec) -> QoSProfile:
    """rclpy QoS of a :class:`QosSpec`."""
    return QoSProfile(
        reliability=(ReliabilityPolicy.RELIABLE if spec.reliability == 'reliable'
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if spec.durability == 'transient_local'
                    else DurabilityPolicy.VOLATILE),
        history=HistoryPolicy.KEEP_LAST if spec.history == 'keep_last' else HistoryPolicy.KEEP_ALL,
        depth=spec.depth)


def message_class(type_name: str) -> Any:
    """The generated Python class of ``pkg/msg/Type``.

    :raises ConfigError: when the interface package is not importable
    """
    pkg, _, name = type_name.split('/')
    try:
        return getattr(importlib.import_module(f'{pkg}.msg'), name)
    except (ImportError, AttributeError):
        raise ConfigError(f'recorder.topics: message type {type_name} is not available '
                          '(is its interface package built and sourced?)') from None


class RecorderNode(Node):
    """Records the graph's topics (or those of ``recorder.topics``) into the bag
    ``recorder.output_dir``."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__('recorder', **kwargs)
        params = declare_params(self, RecorderParams, 'recorder').value
        arrays = {name: self._declare_array(name, doc) for name, doc in _ARRAYS.items()}
        entries = topic_entries(arrays['recorder.topics'])
        run_info = parse_run_info(arrays['recorder.run_info'])

        self._subscriptions_by_topic: dict[str, Any] = {}
        specs: list[TopicSpec] = []
        paced: list[str] = []        # one message a step: they hold the reorder buffer
        self._stamped: dict[str, Any] = {}          # topic -> its stamp reader, or None
        self._repeats: dict[str, RepeatFilter | None] = {}
        self.repeats = 0
        self.run_report: str | None = None
        self._diagnostics_topic = self.resolve_topic_name(T.DIAGNOSTICS)
        self._diagnostics_cls = message_class(T.TOPIC_TYPES[T.DIAGNOSTICS])
        for entry in entries:
            cls = message_class(entry.type)
            try:
                topic = self.resolve_topic_name(entry.name)
            except Exception as err:  # noqa: BLE001 - rclpy raises several types here
                raise ConfigError(f'recorder.topics: {entry.name!r}: invalid topic name: '
                                  f'{err}') from None
            if topic in self._subscriptions_by_topic:
                raise ConfigError(f'recorder.topics: {entry.name!r} is listed twice '
                                  f'(resolves to {topic})')
            self._subscriptions_by_topic[topic] = self.create_subscription(
                cls, topic, partial(self._on_message, topic), qos_profile(entry.qos), raw=True)
            specs.append(TopicSpec(topic, entry.type, entry.qos))
            if entry.paced:
                paced.append(topic)
            external = entry.name in T.OPERATOR_INPUTS
            self._repeats[topic] = None if external else RepeatFilter()
            try:
                self._stamped[topic] = None if external else (
                    cdr_stamp_ns if starts_with_stamp(entry.type) else
                    first_element_stamp_ns if starts_with_stamped_sequence(entry.type)
                    else None)
            except MessageDefinitionError as err:
                raise ConfigError(f'recorder.topics: {err}') from None
        metadata = run_metadata(arrays['recorder.metadata_files'], run_info,
                                [f'{s.name} {s.type}' for s in specs])
        output_dir = params.output_dir or str(new_run_dir('runs', 'recorder') / 'bag')
        try:
            self.writer = BagWriter(output_dir, specs, chunk_size=params.chunk_size,
                                    compression=params.compression,
                                    reorder_window_ns=int(params.reorder_window * 1e9),
                                    paced_topics=paced,
                                    max_hold_ns=int(params.max_hold * 1e9))
        except (BagWriterError, MessageDefinitionError, OSError) as err:
            raise ConfigError(f'recorder.output_dir = {output_dir!r}: {err}') from None
        self.writer.add_metadata(RUN_METADATA_NAME, metadata)
        self.received = 0
        self.get_logger().info(f'recording {len(specs)} topics to {self.writer.directory}')
        # readiness (the time master waits for it, MasterConfig.ready_from): every graph
        # topic it records has matched its publisher, reported until the first /clock
        produced = set(DEFAULT_GRAPH.topics()) - {T.DIAGNOSTICS} - set(T.OPERATOR_INPUTS)
        self._await = {self.resolve_topic_name(t) for t in produced} & \
            set(self._subscriptions_by_topic)
        self._clock_topic = self.resolve_topic_name(T.CLOCK)
        self._clock_ns: int | None = None      # the newest /clock stamp received
        # before the first /clock: realtime stamps are ROS time (the recorder may run on
        # sim time, its clock 0 until then); lockstep ones simulated time from 0
        self._realtime = run_info.get('mode') == 'realtime'
        self._stepping = False
        self._last_status: DiagnosticArray | None = None
        self._ready_last: tuple[str, float] | None = None
        # use_sim_time: the recorder's own /clock subscription sets its ROS clock (the
        # receive time of unstamped messages); rclpy's second one is dropped (one delivery
        # per step less)
        self._own_clock = self._follow_own_clock() if self._clock_topic in \
            self._subscriptions_by_topic else False
        self._ready_pub = self.create_publisher(DiagnosticArray, T.DIAGNOSTICS, DIAGNOSTICS_QOS)
        self._ready_timer: Timer | None = self.create_timer(
            READY_PERIOD, self._report_ready, clock=Clock(clock_type=ClockType.STEADY_TIME))

    def _follow_own_clock(self) -> bool:
        source = getattr(self, '_time_source', None)      # rclpy 7.1: Node._time_source
        if not (source is not None and source.ros_time_is_active
                and getattr(source, '_clock_sub', None)):
            return False
        self.destroy_subscription(source._clock_sub)
        source._clock_sub = None
        return True

    def _report_ready(self) -> None:
        """``ready`` on ``/diagnostics`` (``unmatched``: topics without a matched publisher)
        until stepping starts; then the last status again, unchanged (same stamp, same bytes:
        recorded once), as a heartbeat."""
        if self._stepping and self._last_status is not None:
            if self._ready_timer is not None:      # from now on the slower heartbeat
                self.destroy_timer(self._ready_timer)
                self._ready_timer = None
                self.create_timer(HEARTBEAT_PERIOD, self._heartbeat,
                                  clock=Clock(clock_type=ClockType.STEADY_TIME))
            self._heartbeat()
            return
        counts = {t: sub.get_publisher_count()
                  for t, sub in self._subscriptions_by_topic.items() if t not in IGNORED_TOPICS}
        unmatched = sorted(t for t in self._await if counts[t] < 1)
        matched = format_matched(('sub', t, n) for t, n in counts.items())
        now = time.monotonic()
        last = self._ready_last
        if last is not None and last[0] == matched and now - last[1] < READY_REPEAT:
            return
        self._ready_last = (matched, now)
        status = DiagnosticStatus(level=DiagnosticStatus.OK if not unmatched
                                  else DiagnosticStatus.WARN,
                                  name=self.get_fully_qualified_name(), hardware_id='unicycle',
                                  message='recording: every topic matched' if not unmatched
                                  else f'waiting for publishers of {", ".join(unmatched)}')
        status.values = [KeyValue(key='ready', value='false' if unmatched else 'true'),
                         KeyValue(key='unmatched', value=','.join(unmatched)),
                         KeyValue(key=MATCHED_KEY, value=matched)]
        arr = DiagnosticArray()
        arr.header.stamp = to_time(status_stamp_ns(self._clock_ns or
                                                   self.get_clock().now().nanoseconds))
        arr.status = [status]
        self._last_status = arr
        self._ready_pub.publish(arr)

    def _heartbeat(self) -> None:
        """The last readiness status again, unchanged (same stamp, same bytes: recorded once)."""
        if self._last_status is not None:
            self._ready_pub.publish(self._last_status)

    # ----------------------------------------------------------------- params
    def _declare_array(self, name: str, doc: str) -> list[str]:
        self.declare_parameter(name, Parameter.Type.STRING_ARRAY,
                               ParameterDescriptor(description=doc, read_only=True))
        try:
            value = self.get_parameter(name).value
        except ParameterUninitializedException:
            return []
        return list(value or [])

    # --------------------------------------------------------------- messages
    def _on_message(self, topic: str, data: bytes) -> None:
        data = bytes(data)
        reader = self._stamped[topic]
        stamp = reader(data) if reader is not None else None
        if topic == self._clock_topic:
            if not self._stepping:
                self._stepping = True
                startup_trace('first_clock', self.get_fully_qualified_name())
            # the graph's clock moves forward a step at a time: a jump beyond the window is
            # a foreign /clock (the time master ends the run on a second one)
            if stamp is not None and (self._clock_ns is None or self._clock_ns < stamp
                                      <= self._clock_ns + LOG_WINDOW_AHEAD):
                self._clock_ns = stamp
            if self._own_clock and stamp is not None:
                self._clock.set_ros_time_override(Time(nanoseconds=stamp))
        repeats = self._repeats[topic]
        if repeats is not None and repeats.is_repeat(data):
            self.repeats += 1
            return
        if self._clock_ns is not None:
            log = log_time_ns(stamp, self._clock_ns)
        elif self._realtime:          # before the first /clock: ROS time
            log = log_time_ns(stamp, time.time_ns())
        else:                         # lockstep's stamps start at 0; the node's clock
            log = log_time_ns(stamp, self.get_clock().now().nanoseconds, (0,))
        self.writer.write(topic, data, log)
        self.received += 1
        if topic == self._diagnostics_topic and RUN_REPORT_KEY.encode() in data:
            self._take_run_report(data)

    def _take_run_report(self, data: bytes) -> None:
        """Keep the run report a ``/diagnostics`` message carries (the last one wins)."""
        msg = deserialize_message(data, self._diagnostics_cls)
        text = run_report_text((s.name, {kv.key: kv.value for kv in s.values})
                               for s in msg.status)
        if text is not None:
            self.run_report = text

    def close(self) -> None:
        """Close the bag (idempotent) and log what it holds."""
        if getattr(self, 'writer', None) is None or self.writer.closed:
            return
        if self.run_report is not None:
            self.writer.add_metadata(RUN_REPORT_METADATA_NAME, {RUN_REPORT_KEY: self.run_report})
        self.writer.close()
        counts = ', '.join(f'{t} {n}' for t, n in self.writer.message_counts.items())
        self.get_logger().info(f'bag closed: {self.writer.directory} ({counts}; '
                               f'{self.repeats} byte-identical repeats recorded once; '
                               f'{self.writer.late_messages} late messages at their receipt '
                               f'position; run '
                               f'report {"stored" if self.run_report else "not seen"})')


def main(argv: Sequence[str] | None = None) -> int:
    """Console script ``recorder`` (``ros2 run unicycle_bringup recorder --ros-args ...``)."""
    startup_trace('imported', 'recorder')
    # SIGINT, SIGTERM, the parent's death: stop (then drain) -- installed before rclpy.init,
    # so that a Ctrl-C during the middleware's start-up is a clean stop too
    stop = StopSignals()
    stop.install()
    rclpy.init(args=list(argv) if argv is not None else sys.argv,
               signal_handler_options=SignalHandlerOptions.NO)
    node: RecorderNode | None = None
    status = 0
    profiler = Profiler('recorder')
    try:
        node = RecorderNode()
        startup_trace('constructed', node.get_fully_qualified_name())
        executor = EventsExecutor()
        executor.add_node(node)
        profiler.start()
        never = Future()    # the loop ends on a signal: each turn is at most 0.1 s
        while not stop.requested and rclpy.ok():
            spin_turn(executor, 'events', never)
        # drain what is still queued (keep_all: a busy recorder lags a fast lockstep run):
        # until quiet for 0.2 s, at most 30 s
        deadline = time.monotonic() + 30.0
        window, seen = time.monotonic(), node.received
        while rclpy.ok() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            if time.monotonic() - window > 0.2:
                if node.received - seen <= DRAIN_TRICKLE:
                    break
                window, seen = time.monotonic(), node.received
    except (ConfigError, ParameterError, ParameterException) as err:
        print(f'recorder: {err}', file=sys.stderr)
        status = 2
    finally:
        profiler.stop()
        if node is not None:
            node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return status


if __name__ == '__main__':
    sys.exit(main())
