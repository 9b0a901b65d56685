"""Base class and ``main`` runner shared by every node of the graph.

:class:`GraphNode` declares the graph-wide parameters (``graph.*``), publishes health on
``/diagnostics`` and lets a node ask to stop with an exit status.  :func:`run_node` owns
the rclpy life cycle: start-up errors in parameters or files are reported with the
parameter/file, the value and the problem, and give exit status 2; a node never crashes
on a malformed message (each node catches per message and reports it).

SIGINT and SIGTERM mean the same: stop spinning, close the node while its context is still
valid (the time source writes its "interrupted" report), exit.  rclpy's own handlers are
not installed: they shut the context down under a running callback ("publisher's context
is invalid" tracebacks).  The time source exits ``128 + signal`` (130, 143) when a signal
cut its run -- a run that did not end by itself is never reported as complete; the other
nodes exit 0 (being stopped is how their run ends).  A node whose class sets
``DRAIN_ON_STOP`` (one off the step path, which may lag a fast lockstep run) first handles
what is still queued (:func:`drain`).

``/diagnostics``: :meth:`GraphNode.diagnose` publishes on change; a 1 Hz wall-clock timer
(as ``diagnostic_updater``) re-publishes the node's last status message unchanged -- same
stamp, same bytes -- so ``ros2 topic echo /diagnostics --once`` returns on a healthy graph,
nothing runs on the per-step path, and the recorder, which records a byte-identical
re-delivery once, writes the same bag as without it (lockstep bags stay deterministic).

Start-up readiness (:mod:`unicycle_lockstep.readiness`): every node but the time source reports
the DDS match counts of its own publishers and subscriptions on ``/diagnostics`` (key
``matched``) every :data:`READY_PERIOD` while they change and every
:data:`READY_REPEAT` otherwise, from the moment a time master's ``/clock`` writer is matched
(nobody else listens) until the first ``/clock`` arrives; the time master starts step 0
once every edge of the topology is matched at both ends.
"""

from __future__ import annotations

import os
import signal
import sys
import time
import traceback
from collections.abc import Callable
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy_impl
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rclpy.task import Future
from rclpy.time import Time
from rosgraph_msgs.msg import Clock as ClockMsg

from unicycle_lockstep.graph_params import GraphParams
from unicycle_lockstep.readiness import IGNORED_TOPICS, MATCHED_KEY, format_matched, startup_trace
from unicycle_lockstep.rt_settings import after_startup
from unicycle_model.config import ConfigError, node_parameters
from unicycle_model.paramset import ParameterError
from unicycle_scenario.topics import DIAGNOSTICS

from .convert import to_time
from .params import declare_params
from .qos import CLOCK_QOS, DIAGNOSTICS_QOS

__all__ = ['GraphNode', 'run_node', 'EXIT_OK', 'EXIT_BAD_CONFIG', 'EXIT_STALLED', 'EXIT_FAILED',
           'Profiler', 'PROFILE_ENV', 'spin_turn']

EXIT_OK = 0
EXIT_FAILED = 1        # the run ended with a failure verdict (fall, ...)
EXIT_BAD_CONFIG = 2    # start-up refused: bad parameter or file
EXIT_STALLED = 3       # lockstep stalled: a participant stopped answering

#: period [s, wall] of the re-published last status on ``/diagnostics`` (diagnostic_updater)
DIAGNOSTICS_PERIOD = 1.0
#: start-up: match counts are checked this often, and reported when they changed [s wall]
READY_PERIOD = 0.02
#: start-up: unchanged match counts are reported again this often [s wall] (a report lost
#: to the time master's own late match of ``/diagnostics`` is repeated)
READY_REPEAT = 0.25

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR


class GraphNode(Node):
    """A node of the unicycle graph.

    :param name: node name (the launch / runner puts it in namespace ``/unicycle``).
    :param owns_time: the node is the time source (publishes ``/clock`` in lockstep and
        runs on the wall clock itself, ``use_sim_time: false``)
    """

    def __init__(self, name: str, owns_time: bool = False) -> None:
        super().__init__(name)
        self.graph: GraphParams = declare_params(self, GraphParams, 'graph').value
        self.lockstep = self.graph.mode == 'lockstep'
        sim_time = self.get_parameter('use_sim_time').value
        if self.lockstep and not owns_time and not sim_time:
            self.get_logger().warning('graph.mode is lockstep but use_sim_time is false')
        elif owns_time and sim_time:
            self.get_logger().warning('the time source has use_sim_time true: it would wait '
                                      'for its own /clock')
        self.owns_time = owns_time
        self.exit_code: int | None = None
        #: done when the node asked to exit (ends :func:`spin_node`'s executor call early)
        self.exit_future: Future = Future()
        self._diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        self._last_diag: tuple[int, str] | None = None
        self._last_diag_msg: DiagnosticArray | None = None
        # wall clock (steady): fires in lockstep too, whatever /clock does
        self._diag_timer = self.create_timer(DIAGNOSTICS_PERIOD, self._republish_diagnostics,
                                             clock=Clock(clock_type=ClockType.STEADY_TIME))
        # start-up readiness (module docstring); the time source's master reads its own
        self._ready_last: tuple[str, float] | None = None
        self._ready_done = owns_time
        self._ready_timer = None if owns_time else self.create_timer(
            READY_PERIOD, self._report_matched, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self._ready_clock = None if owns_time else self.create_subscription(
            ClockMsg, '/clock', self._first_clock, CLOCK_QOS)

    # ------------------------------------------------------------- start-up readiness
    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        pub = super().create_publisher(*args, **kwargs)
        self.__dict__.setdefault('_graph_pubs', []).append(pub)
        return pub

    def create_subscription(self, *args: Any, **kwargs: Any) -> Any:
        sub = super().create_subscription(*args, **kwargs)
        self.__dict__.setdefault('_graph_subs', []).append(sub)
        return sub

    def destroy_subscription(self, subscription: Any) -> bool:
        subs = self.__dict__.get('_graph_subs', [])
        if subscription in subs:        # a destroyed endpoint is no longer reported
            subs.remove(subscription)
        return bool(super().destroy_subscription(subscription))

    def destroy_publisher(self, publisher: Any) -> bool:
        pubs = self.__dict__.get('_graph_pubs', [])
        if publisher in pubs:
            pubs.remove(publisher)
        return bool(super().destroy_publisher(publisher))

    def matched_counts(self) -> str:
        """This node's endpoints and what DDS has matched to each, as the value of
        :data:`~unicycle_lockstep.readiness.MATCHED_KEY` (publishers: matched subscriptions;
        subscriptions: matched publishers; several on one topic: the smallest)."""
        counts: dict[tuple[str, str], int] = {}
        for kind, ends, count in (('pub', self.__dict__.get('_graph_pubs', []),
                                   'get_subscription_count'),
                                  ('sub', self.__dict__.get('_graph_subs', []),
                                   'get_publisher_count')):
            for end in ends:
                try:
                    topic = end.topic_name
                    n = getattr(end, count)()
                except Exception:  # noqa: BLE001 - a destroyed endpoint counts nothing
                    continue
                if topic in IGNORED_TOPICS or end is self.__dict__.get('_ready_clock'):
                    continue
                key = (kind, topic)
                counts[key] = min(n, counts.get(key, n))
        return format_matched((k, t, n) for (k, t), n in counts.items())

    def _report_matched(self) -> None:
        if self._ready_done:
            timer, self._ready_timer = self._ready_timer, None
            sub, self._ready_clock = self._ready_clock, None
            if timer is not None:
                self.destroy_timer(timer)
            if sub is not None:
                self.destroy_subscription(sub)
            return
        clock = self._ready_clock
        if clock is not None and clock.get_publisher_count() < 1:
            return                # no time master to hear it yet (or a node run alone)
        text, now = self.matched_counts(), time.monotonic()
        last = self._ready_last
        if last is not None and last[0] == text and now - last[1] < READY_REPEAT:
            return
        self._ready_last = (text, now)
        status = DiagnosticStatus(level=OK, name=self.get_fully_qualified_name(),
                                  message='start-up: endpoints matched so far',
                                  hardware_id='unicycle',
                                  values=[KeyValue(key=MATCHED_KEY, value=text)])
        arr = DiagnosticArray()
        arr.status = [status]
        self._diag_pub.publish(arr)

    def _first_clock(self, _msg: Any) -> None:
        """Stepping has started: the readiness reports end (at the timer's next turn)."""
        if not self._ready_done:
            startup_trace('first_clock', self.get_fully_qualified_name())
        self._ready_done = True

    def follow_step_clock(self) -> bool:
        """Lockstep, ``use_sim_time``: drop rclpy's own ``/clock`` subscription (its time
        source's); the node then sets its ROS clock from the stamps of the step it
        computes (:meth:`set_step_time`) -- the same simulated time, one delivery per step
        less.  A node that never reads its clock needs nothing else.

        :returns: whether the node must call :meth:`set_step_time` (``False``: its clock
            is rclpy's, as usual)
        """
        source = getattr(self, '_time_source', None)      # rclpy 7.1: Node._time_source
        if not (self.lockstep and source is not None
                and source.ros_time_is_active and getattr(source, '_clock_sub', None)):
            return False
        self.destroy_subscription(source._clock_sub)
        source._clock_sub = None
        return True

    def set_step_time(self, stamp_ns: int) -> None:
        """Set the node's ROS clock to ``stamp_ns`` [ns] (after :meth:`follow_step_clock`)."""
        self._clock.set_ros_time_override(Time(nanoseconds=stamp_ns))

    def diagnose(self, level: int, message: str, stamp_ns: int, force: bool = False,
                 **values: object) -> None:
        """Publish this node's health on ``/diagnostics``.

        Repeats of the same level and message are suppressed unless ``force``.

        :param level: ``DiagnosticStatus.OK``, ``WARN`` or ``ERROR``.
        :param message: one-line summary.
        :param stamp_ns: time of the event [ns] (simulated time in lockstep).
        :param values: key/value details.
        """
        key = (level, message)
        if not force and key == self._last_diag:
            return
        self._last_diag = key
        status = DiagnosticStatus(level=bytes([level]) if isinstance(level, int) else level,
                                  name=self.get_fully_qualified_name(), message=message,
                                  hardware_id='unicycle')
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        arr = DiagnosticArray()
        arr.header.stamp = to_time(stamp_ns)
        arr.status = [status]
        self._last_diag_msg = arr
        self._diag_pub.publish(arr)

    def _republish_diagnostics(self) -> None:
        """The 1 Hz repeat of the last status (unchanged: see the module docstring)."""
        if self._last_diag_msg is not None:
            self._diag_pub.publish(self._last_diag_msg)

    def request_exit(self, code: int) -> None:
        """Ask :func:`run_node` to stop spinning and exit with ``code``."""
        if self.exit_code is None:
            self.exit_code = code
            if not self.exit_future.done():
                self.exit_future.set_result(code)


def _make_executor(kind: str):
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def spin_turn(executor: Any, kind: str, until: Future | None, timeout: float = 0.1) -> None:
    """One turn of a node's spin loop: at most ``timeout`` [s wall].

    EventsExecutor: every event of the turn is handled inside one executor call
    (``spin_until_future_complete``: it idles, unlike its ``spin()``, which busy-loops in
    rclpy 7.1.6), ending early when ``until`` completes; otherwise (SingleThreadedExecutor,
    or no future to wait for) one event per ``spin_once`` call, from Python.
    """
    if kind == 'events' and until is not None:
        executor.spin_until_future_complete(until, timeout_sec=timeout)
    else:
        executor.spin_once(timeout_sec=timeout)


class StopSignals:
    """SIGINT and SIGTERM recorded (not raised): the spin loop ends at its next turn.

    :attr:`signum` is the first signal received (``None``: none).
    """

    SIGNALS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.signum: int | None = None

    def install(self) -> None:
        for sig in self.SIGNALS:
            signal.signal(sig, self._handle)

    def _handle(self, signum: int, _frame: Any) -> None:
        if self.signum is None:
            self.signum = signum


#: environment variable: a directory; when set, :func:`run_node` profiles the node's spin
#: (cProfile) and writes ``<dir>/<node>.<pid>.pstats`` at exit
#: (``docs/performance.md#profiling-a-node``)
PROFILE_ENV = 'UNICYCLE_PROFILE'


class Profiler:
    """Opt-in cProfile of a node's spin loop (:data:`PROFILE_ENV`); inert when unset.

    :param name: node name (file name of the stats)
    """

    def __init__(self, name: str) -> None:
        self.directory = os.environ.get(PROFILE_ENV, '')
        self.name = name
        self._prof: Any = None

    def start(self) -> None:
        if not self.directory:
            return
        import cProfile
        import time
        # CPU time, not wall: on a loaded machine preemption is not the node's cost, and
        # the executor's idle wait shows as what it costs (next to nothing)
        self._prof = cProfile.Profile(time.process_time)
        self._prof.enable()

    def stop(self) -> str | None:
        """Stop and write the stats; their path (``None``: not profiling)."""
        if self._prof is None:
            return None
        self._prof.disable()
        os.makedirs(self.directory, exist_ok=True)
        path = os.path.join(self.directory, f'{self.name}.{os.getpid()}.pstats')
        self._prof.dump_stats(path)
        self._prof = None
        return path


def run_node(factory: Callable[[], GraphNode], args: list[str] | None = None) -> int:
    """Create the node, spin it until it asks to exit or a signal stops it; return the
    exit status (see the module docstring for signals)."""
    files = [a for prev, a in zip(args or [], (args or [])[1:]) if prev == '--params-file']
    where = f' (params files: {", ".join(files)})' if files else ''
    name = getattr(factory, 'NODE_NAME', 'node')
    startup_trace('imported', name)
    stop = StopSignals()
    stop.install()
    try:
        # rcl's own parse error says neither the line nor the problem: check first.
        node_parameters(files, '/_')
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    except (ConfigError, _rclpy_impl.RCLError) as err:
        print(f'[{name}] start-up refused: {err}', file=sys.stderr, flush=True)
        return EXIT_BAD_CONFIG
    node: GraphNode | None = None
    code = EXIT_OK
    profiler = Profiler(name)
    try:
        node = factory()
        startup_trace('constructed', node.get_fully_qualified_name())
        after_startup(node)     # gc.freeze(), graph.rt_priority / cpu_affinity
        executor = _make_executor(node.graph.executor)
        executor.add_node(node)
        profiler.start()
        kind = node.graph.executor
        while rclpy.ok() and node.exit_code is None and stop.signum is None:
            spin_turn(executor, kind, node.exit_future)
        if stop.signum is not None and getattr(node, 'DRAIN_ON_STOP', False):
            drain(executor, node)
        if node.exit_code is not None:
            code = node.exit_code
        elif stop.signum is not None and node.owns_time:
            code = 128 + stop.signum       # the run was cut, not complete
    except (ParameterError, ConfigError) as err:
        print(f'[{name}] start-up refused: {err}{where}', file=sys.stderr, flush=True)
        code = EXIT_BAD_CONFIG
    except (KeyboardInterrupt, ExternalShutdownException):
        code = node.exit_code if node is not None and node.exit_code is not None else EXIT_OK
    except Exception:  # noqa: BLE001 - report any crash with its traceback and a status
        traceback.print_exc()
        code = EXIT_FAILED
    finally:
        profiler.stop()
        try:
            if node is not None:
                if hasattr(node, 'close'):
                    node.close()
                node.destroy_node()
        except Exception:  # noqa: BLE001 - a failing close must not hide the exit status
            traceback.print_exc()
        rclpy.try_shutdown()
    return code


#: a node that drains on stop handles queued steps until none came for this long [s wall]
DRAIN_QUIET = 0.2
#: ... and for at most this long [s wall]
DRAIN_LIMIT = 2.0


def drain(executor: Any, node: Any) -> None:
    """After a stop signal: handle what is still queued -- spin until ``node.steps`` has
    not moved for :data:`DRAIN_QUIET`, at most :data:`DRAIN_LIMIT` -- so that a node off
    the step path that lags a fast lockstep run still publishes the run's last steps (the
    recorder drains likewise).  For nodes whose class sets ``DRAIN_ON_STOP``."""
    deadline = time.monotonic() + DRAIN_LIMIT
    quiet_since, seen = time.monotonic(), getattr(node, 'steps', 0)
    while rclpy.ok() and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.02)
        steps = getattr(node, 'steps', 0)
        if steps != seen:
            quiet_since, seen = time.monotonic(), steps
        elif time.monotonic() - quiet_since > DRAIN_QUIET:
            break


def main_for(factory: Callable[[], GraphNode]) -> Callable[[], None]:
    """A console-script ``main`` for a node factory."""
    def main() -> None:
        sys.exit(run_node(factory, sys.argv))
    return main
