"""One in-process step's messages, built as the graph's nodes build them, serialized.

The in-process runner (:mod:`unicycle_sim`) has no ROS: when it records a bag, each step's
values -- the plant's raw measurement and truth, the published setpoint, the torque
commands and the compensator's state -- become the messages the plant, the commander, the
controllers and the compensator would publish (:mod:`unicycle_ros.convert`), serialized
with rclpy's serializer (no DDS, no ``rclpy.init``), by topic as the recorder receives them
(``/clock`` included, ``/diagnostics`` not), and the robot view that ``robot_state``
publishes (:class:`unicycle_viz.view_messages.ViewMessages`, the same code) -- a
``joint_states`` message cut to its end
(:func:`unicycle_lockstep.cdr.joint_state_size`: the serializer leaves alignment room
after the empty ``effort``, which the DDS wire does not carry and rosbags refuses).  This is
the only ROS code an in-process run touches, and only when a bag is asked for.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from rclpy.serialization import serialize_message
from rosgraph_msgs.msg import Clock

from unicycle_lockstep.cdr import joint_state_size
from unicycle_model.signals import Measurement, Setpoint, TruthState
from unicycle_msgs.msg import FrictionState
from unicycle_ros.convert import (
    measurement_to_msgs,
    setpoint_to_msg,
    to_time,
    torque_msg,
    truth_to_msg,
)
from unicycle_scenario import topics as T
from unicycle_viz.view_messages import ViewMessages

__all__ = ['StepEncoder']


class StepEncoder:
    """Serialized messages of one step, by fully qualified topic.

    :param roll_pitch_variance: the ``imu`` orientation covariance diagonal [rad²]
    :param rate_variance: the ``imu`` angular-velocity covariance diagonal [(rad/s)²]
    :param namespace: the graph's namespace (``/clock`` stays global)
    :param view: the robot view's messages (``None``: no ``robot_state`` in the graph)
    """

    def __init__(self, roll_pitch_variance: float, rate_variance: float,
                 namespace: str = T.NAMESPACE, view: ViewMessages | None = None) -> None:
        self.rp_var = roll_pitch_variance
        self.rate_var = rate_variance
        self.namespace = namespace
        self.view = view

    def latched(self, stamp_ns: int) -> list[tuple[str, bytes]]:
        """The view's latched messages (``/robot_description``, ``/tf_static``), as
        ``robot_state`` publishes them at start-up (none without a view)."""
        if self.view is None:
            return []
        return [(self._topic(topic), serialize_message(msg))
                for topic, msg in self.view.latched(stamp_ns).items()]

    def _topic(self, name: str) -> str:
        return T.resolve(name, self.namespace)

    def setpoint(self, sp: Setpoint, stamp_ns: int) -> tuple[str, bytes]:
        """The commander's ``setpoint`` stamped ``stamp_ns``."""
        return self._topic(T.SETPOINT), serialize_message(setpoint_to_msg(sp, stamp_ns))

    def step(self, stamp_ns: int, measurement: Measurement, truth: TruthState,
             setpoint: Setpoint, wheel: tuple[float, bool], gamma_gs: tuple[float, bool],
             turntable: tuple[float, bool], friction: Any | None, method: str = '',
             estimates: tuple[Sequence[str], Sequence[float], Sequence[str]] = ((), (), ())
             ) -> list[tuple[str, bytes]]:
        """Every message of step k: ``/clock``, ``imu``, ``joint_states``, ``truth``,
        ``setpoint``, the three torque topics ``(torque [N·m], saturated)``,
        ``friction/state`` and, with a view, ``/tf``, ``odom`` and ``markers`` (none for a
        step whose true pose is not finite, as ``robot_state`` publishes none).

        :param measurement: the plant's raw measurement (what its ``imu`` carries)
        :param friction: the compensator core's output of the step (``None``: no
            compensator: an empty state)
        :param estimates: ``(names, values, fixes)`` of the compensator's adapted parameters
        """
        imu, js = measurement_to_msgs(measurement, stamp_ns, self.rp_var, self.rate_var)
        clk = Clock()
        clk.clock = to_time(stamp_ns)
        state = FrictionState()
        state.header.stamp = to_time(stamp_ns)
        state.method = method
        state.gamma_gs = float(gamma_gs[0])
        if friction is not None:
            state.gamma_out = friction.gamma
            state.friction_estimate = friction.friction_estimate
            state.reference_yaw_rate = friction.reference_yaw_rate
            state.tracking_error = friction.tracking_error
        names, values, fixes = estimates
        state.parameters = list(values)
        state.parameter_names = list(names)
        state.fixes = list(fixes)
        out = {
            T.CLOCK: clk, T.IMU: imu, T.JOINT_STATES: js,
            T.TRUTH: truth_to_msg(truth, stamp_ns),
            T.SETPOINT: setpoint_to_msg(setpoint, stamp_ns),
            T.WHEEL_TORQUE_CMD: torque_msg(wheel[0], stamp_ns, wheel[1]),
            T.LATERAL_TORQUE_GS: torque_msg(gamma_gs[0], stamp_ns, gamma_gs[1]),
            T.TURNTABLE_TORQUE_CMD: torque_msg(turntable[0], stamp_ns, turntable[1]),
            T.FRICTION_STATE: state,
        }
        encoded = [(self._topic(topic), serialize_message(msg)) for topic, msg in out.items()]
        topic, data = encoded[2]                 # joint_states: cut to the message's end
        size = joint_state_size(data)
        encoded[2] = (topic, data[:size] if size is not None else data)
        if self.view is not None:
            try:
                view = self.view.step(stamp_ns, stamp_ns * 1e-9, measurement, truth,
                                      setpoint.heading)
            except ValueError:
                view = {}
            encoded += [(self._topic(topic), serialize_message(msg))
                        for topic, msg in view.items()]
        return encoded
