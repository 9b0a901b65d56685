"""A node that computes one step per sensor sample (controllers, compensator).

It subscribes to ``imu`` and ``joint_states`` (and optionally ``setpoint`` and further
stamped inputs), gates them by stamp (:class:`~unicycle_lockstep.stamp_gate.StampGate`), calls
:meth:`SensorStepNode.compute` once per stamp and publishes what it returns with the
same stamp.  A re-delivered step is answered from the cache, not recomputed.  A malformed
message never crashes the node: the last good value is used and the problem is reported
on ``/diagnostics``.  Stamps are snapped to the step grid or refused, reported (see
:mod:`unicycle_lockstep.stamp_gate`).

Hot path: ``imu`` and ``joint_states`` are taken serialized and read by
:func:`~unicycle_lockstep.step_inputs.measurement_from_cdr` (the same doubles as rclpy's
messages, without building them); in lockstep with ``use_sim_time`` the node's ROS clock
is set from the stamp of the step it computes, not by rclpy's own ``/clock`` subscription
(:meth:`~unicycle_ros.node.GraphNode.follow_step_clock`).

Setpoint: lockstep: the setpoint stamped t_k; realtime: the newest one stamped at or
before the sensors' t_k (a setpoint applies from its stamp on).  Without one the node
does not step: after ``graph.resend_after`` it warns (log and ``/diagnostics``) naming the
setpoint topic it waits for.

Run id: a message of ours carrying another run's ``run_id`` than ``graph.run_id`` is
refused and reported (a foreign setpoint with a hint to publish to ``setpoint_in``, the
commander's input for operators).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from math import isfinite
from typing import Any

from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.publisher import Publisher
from rclpy.serialization import deserialize_message
from sensor_msgs.msg import Imu, JointState

from unicycle_lockstep.cdr import stamp_ns as cdr_stamp_ns
from unicycle_lockstep.stamp_gate import DEFAULT_MAX_PENDING, FOREIGN_RUN, StampGate
from unicycle_lockstep.step_inputs import (
    measurement_from_cdr,
    measurement_from_msgs,
    setpoint_from_msg,
)
from unicycle_model.setpoints import SetpointLimits, validate_setpoint
from unicycle_model.signals import Measurement, Setpoint
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import Setpoint as SetpointMsg
from unicycle_scenario import topics as T

from .convert import from_time
from .node import ERROR, OK, WARN, GraphNode
from .params import declare_params
from .qos import qos_for

__all__ = ['SensorStepNode', 'Input']


def _finite(m: Measurement) -> bool:
    """:func:`unicycle_model.signals.all_finite` of a measurement, field by field (the
    generic one walks the dataclass fields: ≈ 5 µs a step)."""
    return (isfinite(m.roll_rate) and isfinite(m.pitch_rate) and isfinite(m.yaw_rate)
            and isfinite(m.roll) and isfinite(m.pitch) and isfinite(m.wheel_speed)
            and isfinite(m.turntable_speed))


class Input:
    """An extra stamped input: topic, message type and how to read it."""

    def __init__(self, topic: str, msg_type: type) -> None:
        self.topic = topic
        self.msg_type = msg_type


class SensorStepNode(GraphNode):
    """Base of the per-sample participants.

    :param name: node name.
    :param use_setpoint: subscribe to ``setpoint`` (validated against
        ``setpoint_limits.*``; refused/clamped setpoints are logged and diagnosed).
    :param inputs: further stamped inputs by name (e.g. ``{'gamma_gs': Input(...)}``).
    """

    #: most steps whose inputs are held at once (:class:`~unicycle_lockstep.stamp_gate.
    #: StampGate`); beyond it the farthest-future step is dropped.  A participant of the
    #: step holds one or two; an observer off the step path overrides it
    MAX_PENDING = DEFAULT_MAX_PENDING
    #: lockstep: fire every step in order, a newer complete one waiting for older ones
    #: (:class:`~unicycle_lockstep.stamp_gate.StampGate` ``in_order``), as an observer
    #: may; a participant's older incomplete step can never complete
    IN_ORDER = False

    def __init__(self, name: str, use_setpoint: bool = False,
                 inputs: dict[str, Input] | None = None) -> None:
        super().__init__(name)
        inputs = inputs or {}
        self._use_setpoint = use_setpoint
        exact: list[str] = [T.IMU, T.JOINT_STATES, *inputs]
        latest: list[str] = []
        if use_setpoint:
            self.setpoint_limits: SetpointLimits = declare_params(
                self, SetpointLimits, 'setpoint_limits').value
            (exact if self.lockstep else latest).append(T.SETPOINT)
        self._gate = StampGate(exact, self._on_step, latest=latest, on_repeat=self._on_repeat,
                               on_refuse=self._on_refuse, run_id=self.graph.run_id,
                               max_pending=self.MAX_PENDING,
                               in_order=self.IN_ORDER and self.lockstep)
        self._gridded = False
        self._refusals = 0
        self._cache: list[tuple[Publisher, Any]] = []
        self._meas: Measurement | None = None
        self._setpoint: Setpoint | None = None
        self._setpoint_problem = False
        self.steps = 0
        # the sensors arrive serialized (raw): the node reads the seven doubles it uses
        # (unicycle_lockstep.cdr) instead of rclpy building two messages per step
        self._subs = [
            self.create_subscription(cls, topic, self._raw_taker(topic, cls), qos_for(topic),
                                     raw=True)
            for topic, cls in ((T.IMU, Imu), (T.JOINT_STATES, JointState))]
        if use_setpoint:
            self._subs.append(self.create_subscription(
                SetpointMsg, T.SETPOINT, self._taker(T.SETPOINT, SetpointMsg),
                qos_for(T.SETPOINT), event_callbacks=SubscriptionEventCallbacks(
                    incompatible_qos=self._setpoint_qos_mismatch)))
        for key, inp in inputs.items():
            self._subs.append(self.create_subscription(inp.msg_type, inp.topic,
                                                       self._taker(key, inp.msg_type),
                                                       qos_for(inp.topic)))
        names = [T.IMU, T.JOINT_STATES, *([T.SETPOINT] if use_setpoint else []), *inputs]
        self._topic_of = {n: sub.topic_name for n, sub in zip(names, self._subs)}
        self._last_step_wall = time.monotonic()
        self._waiting = False
        self._own_clock = self.follow_step_clock()
        self._watch = self.create_timer(0.25, self._watch_inputs,
                                        clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ----------------------------------------------------------------- subclass API
    def compute(self, stamp_ns: int, meas: Measurement, setpoint: Setpoint | None,
                inputs: dict[str, Any]) -> Sequence[tuple[Publisher, Any]]:
        """One step: return the ``(publisher, message)`` pairs to publish (stamped), in
        order.  A message may be given as a zero-argument callable that builds it: it is
        called once the messages before it are out (an output nobody in the step waits
        for, built off the step's critical path)."""
        raise NotImplementedError

    # ------------------------------------------------------------------- internals
    def _taker(self, name: str, cls: type) -> Callable[[Any], None]:
        carries_run_id = hasattr(cls, 'run_id')     # ours: the run id is checked
        def take(msg: Any) -> None:
            try:
                stamp = from_time(msg.header.stamp)
            except Exception as err:  # noqa: BLE001 - malformed header
                self.get_logger().error(f'{name}: malformed message ignored: {err}')
                return
            if not self._gridded:
                self._set_grid()
            self._gate.put(name, stamp, msg, msg.run_id if carries_run_id else None)
        return take

    def _raw_taker(self, name: str, cls: type) -> Callable[[bytes], None]:
        """A serialized input: its stamp read from the bytes; the gate holds the bytes."""
        def take(data: bytes) -> None:
            stamp = cdr_stamp_ns(data)
            if stamp is None:        # not plain CDR (or a negative stamp): the slow way
                try:
                    stamp = from_time(deserialize_message(data, cls).header.stamp)
                except Exception as err:  # noqa: BLE001 - malformed bytes
                    self.get_logger().error(f'{name}: malformed message ignored: {err}')
                    return
            if not self._gridded:
                self._set_grid()
            self._gate.put(name, stamp, data)
        return take

    def _set_grid(self) -> None:
        self._gridded = True      # robot.* is declared by the subclass constructor
        self._gate.set_grid(period_ns(self.get_parameter('robot.sensors.sample_rate').value))

    def _on_refuse(self, name: str, stamp_ns: int, reason: str) -> None:
        self._refusals += 1
        text = f'{self._topic_of.get(name, name)} input refused: {reason}'
        if name == T.SETPOINT and reason.startswith(FOREIGN_RUN):
            text += (f' (to command the robot, publish to '
                     f'{self.resolve_topic_name(T.SETPOINT_IN)}: the '
                     'commander\'s input)')
        self.get_logger().warning(f'{text} ({self._refusals} refused in all)',
                                  throttle_duration_sec=1.0)
        self.diagnose(WARN, text, stamp_ns, refused=self._refusals)

    def _setpoint_qos_mismatch(self, info: Any) -> None:
        """A publisher on the setpoint topic with QoS this subscription cannot match (what
        ``ros2 topic pub`` offers by default: volatile): instead of rclpy's generic
        warning, say where to publish (the time master names the publisher itself)."""
        policy = getattr(info, 'last_policy_kind', '')
        policy = str(getattr(policy, 'name', policy)).removeprefix('RMW_QOS_POLICY_')
        self.get_logger().warning(
            f'a publisher on {self._topic_of[T.SETPOINT]} offers incompatible QoS '
            f'({policy}): none of its messages arrive; to command '
            f'the robot, publish to {self.resolve_topic_name(T.SETPOINT_IN)} (the '
            'commander\'s input, any QoS)', throttle_duration_sec=5.0)

    def _watch_inputs(self) -> None:
        """Lockstep: say on /diagnostics which inputs this node waits for (stall reports)."""
        # before the first step only once a step has begun to arrive (not while the time
        # source is still waiting for the graph to come up)
        if (self.steps == 0 and not self._gate.waiting) \
                or time.monotonic() - self._last_step_wall < self.graph.resend_after:
            return
        missing = self._gate.missing()
        topics = [self._topic_of[n] for n in missing]
        self._waiting = True
        text = 'waiting for ' + ', '.join(topics)
        if T.SETPOINT in missing and self._gate.waiting:
            text = (f'no setpoint on {self._topic_of[T.SETPOINT]}: not stepping (' + text + ')')
            self.get_logger().warning(text, throttle_duration_sec=2.0)
        self.diagnose(WARN, text, self._gate.last_stamp or 0, waiting_for=','.join(topics))

    def _on_repeat(self, stamp_ns: int) -> None:
        for pub, msg in self._cache:
            pub.publish(msg)

    def _on_step(self, stamp_ns: int, got: dict[str, Any]) -> None:
        self._last_step_wall = time.monotonic()
        if self._own_clock:
            self.set_step_time(stamp_ns)
        if self._waiting:
            self._waiting = False
            self.diagnose(OK, 'running', stamp_ns)
        out = self.step_outputs(stamp_ns, got)
        cache = []
        for pub, msg in out:
            if callable(msg):          # built once the earlier ones are out
                try:
                    msg = msg()
                except Exception as err:  # noqa: BLE001 - the step's other outputs are out
                    self.get_logger().error(f'step at {stamp_ns} ns: an output failed: {err!r}')
                    self.diagnose(ERROR, f'step output failed: {err!r}', stamp_ns)
                    continue
            pub.publish(msg)
            cache.append((pub, msg))
        self._cache = cache
        self.steps += 1

    def step_outputs(self, stamp_ns: int, got: dict[str, Any]) -> list[tuple[Publisher, Any]]:
        """The step's ``(publisher, message)`` pairs from its inputs ``got`` (by input
        name): the measurement and setpoint checked, then :meth:`compute`; a failed step
        holds the last outputs."""
        meas = self._measurement(stamp_ns, got[T.IMU], got[T.JOINT_STATES])
        setpoint = self._validated_setpoint(stamp_ns, got[T.SETPOINT]) \
            if self._use_setpoint else None
        try:
            return list(self.compute(stamp_ns, meas, setpoint, got))
        except Exception as err:  # noqa: BLE001 - never die in a step; report and hold
            self.get_logger().error(f'step at {stamp_ns} ns failed: {err!r}')
            self.diagnose(ERROR, f'step failed: {err!r}', stamp_ns)
            return list(self._cache)

    def _measurement(self, stamp_ns: int, imu: Any, js: Any) -> Measurement:
        """The step's measurement from its ``imu`` and ``joint_states`` (messages, or their
        serialized bytes); a refused one is replaced by the last good one (zeros before)."""
        try:
            meas = measurement_from_cdr(imu, js)
            if meas is None:     # not plain CDR: deserialize (same values)
                meas = measurement_from_msgs(deserialize_message(imu, Imu),
                                             deserialize_message(js, JointState))
            if not _finite(meas):
                raise ValueError(f'non-finite sensor value in {meas}')
        except Exception as err:  # noqa: BLE001 - malformed bytes never crash the node
            self.get_logger().warning(f'sensor input refused: {err}')
            self.diagnose(WARN, f'sensor input refused: {err}', stamp_ns)
            if self._meas is None:
                self._meas = Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            return self._meas
        self._meas = meas
        return meas

    def _validated_setpoint(self, stamp_ns: int, msg: SetpointMsg) -> Setpoint:
        received = setpoint_from_msg(msg)
        last = self._setpoint or Setpoint(self.setpoint_limits.rest_wheel_speed, 0.0)
        sp, problem = validate_setpoint(received, self.setpoint_limits, last)
        if problem:
            self.get_logger().warning(problem, throttle_duration_sec=1.0)
            self.diagnose(WARN, problem, stamp_ns)
        elif self._setpoint_problem:
            self.diagnose(OK, 'setpoint valid again', stamp_ns)
        self._setpoint_problem = problem is not None
        self._setpoint = sp
        return sp
