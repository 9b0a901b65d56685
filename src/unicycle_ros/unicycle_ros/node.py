"""Base class and ``main`` runner shared by every node of the graph.

:class:`GraphNode` declares the graph-wide parameters (``graph.*``), publishes health on
``/diagnostics`` and lets a node ask to stop with an exit status.  :func:`run_node` owns
the rclpy life cycle: start-up errors in parameters or files are reported with the
parameter/file, the value and the problem, and give exit status 2; a node never crashes
on a malformed message (each node catches per message and reports it).
"""

from __future__ import annotations

import sys
import traceback
from collections.abc import Callable

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy_impl
from rclpy.node import Node

from unicycle_model.config import ConfigError, node_parameters
from unicycle_model.paramset import ParameterError
from unicycle_scenario.topics import DIAGNOSTICS

from .convert import to_time
from .graph import GraphParams
from .params import declare_params
from .qos import DIAGNOSTICS_QOS

__all__ = ['GraphNode', 'run_node', 'EXIT_OK', 'EXIT_BAD_CONFIG', 'EXIT_STALLED', 'EXIT_FAILED']

EXIT_OK = 0
EXIT_FAILED = 1        # the run ended with a failure verdict (fall, ...)
EXIT_BAD_CONFIG = 2    # start-up refused: bad parameter or file
EXIT_STALLED = 3       # lockstep stalled: a participant stopped answering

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
        self.exit_code: int | None = None
        self._diag_pub = self.create_publisher(DiagnosticArray, DIAGNOSTICS, DIAGNOSTICS_QOS)
        self._last_diag: tuple[int, str] | None = None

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
        self._diag_pub.publish(arr)

    def request_exit(self, code: int) -> None:
        """Ask :func:`run_node` to stop spinning and exit with ``code``."""
        if self.exit_code is None:
            self.exit_code = code


def _make_executor(kind: str):
    if kind == 'events':
        from rclpy.experimental import EventsExecutor
        return EventsExecutor()
    return SingleThreadedExecutor()


def run_node(factory: Callable[[], GraphNode], args: list[str] | None = None) -> int:
    """Create the node, spin it until it asks to exit or is shut down; return exit status."""
    files = [a for prev, a in zip(args or [], (args or [])[1:]) if prev == '--params-file']
    where = f' (params files: {", ".join(files)})' if files else ''
    name = getattr(factory, 'NODE_NAME', 'node')
    try:
        # rcl's own parse error says neither the line nor the problem: check first.
        node_parameters(files, '/_')
        rclpy.init(args=args)
    except (ConfigError, _rclpy_impl.RCLError) as err:
        print(f'[{name}] start-up refused: {err}', file=sys.stderr, flush=True)
        return EXIT_BAD_CONFIG
    node: GraphNode | None = None
    code = EXIT_OK
    try:
        node = factory()
        executor = _make_executor(node.graph.executor)
        executor.add_node(node)
        while rclpy.ok() and node.exit_code is None:
            executor.spin_once(timeout_sec=0.1)
        code = node.exit_code if node.exit_code is not None else EXIT_OK
    except (ParameterError, ConfigError) as err:
        print(f'[{name}] start-up refused: {err}{where}', file=sys.stderr, flush=True)
        code = EXIT_BAD_CONFIG
    except (KeyboardInterrupt, ExternalShutdownException):
        code = node.exit_code if node is not None and node.exit_code is not None else EXIT_OK
    except Exception:  # noqa: BLE001 - report any crash with its traceback and a status
        traceback.print_exc()
        code = EXIT_FAILED
    finally:
        if node is not None:
            if hasattr(node, 'close'):
                node.close()
            node.destroy_node()
        rclpy.try_shutdown()
    return code


def main_for(factory: Callable[[], GraphNode]) -> Callable[[], None]:
    """A console-script ``main`` for a node factory."""
    def main() -> None:
        sys.exit(run_node(factory, sys.argv))
    return main
