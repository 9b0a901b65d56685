"""Friction compensator node: ``lateral/torque_gs`` + sensors → ``turntable/torque_cmd``.

Subscribes ``imu``, ``joint_states``, ``lateral/torque_gs``; publishes
``turntable/torque_cmd`` (unicycle_msgs/TorqueCommand, N*m at the yaw motor shaft) and
``friction/state`` (unicycle_msgs/FrictionState) with the stamp of its inputs.
Parameters: ``friction.*`` (method and gains, changeable while running; apply at the next
step), ``robot.*`` (gear ratio, motor limit), ``graph.*``.
"""

from __future__ import annotations

from unicycle_model.params import RobotParams
from unicycle_msgs.msg import FrictionState, TorqueCommand
from unicycle_ros.convert import refill_torque_msg, set_stamp, torque_msg
from unicycle_ros.node import OK, WARN, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_ros.step_node import Input, SensorStepNode
from unicycle_scenario import topics as T

from .compensator import CompensatorParams, FrictionCompensator


class FrictionCompensatorNode(SensorStepNode):
    """The yaw friction compensator between the lateral controller and the yaw motor."""

    NODE_NAME = 'friction_compensator'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME,
                         inputs={'gamma_gs': Input(T.LATERAL_TORQUE_GS, TorqueCommand)})
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, CompensatorParams, 'friction',
                                on_change=lambda p: self.core.set_params(p))
        self.core = FrictionCompensator(params.value, robot.drive.yaw_gear_ratio,
                                        robot.actuators.yaw_torque_limit, robot)
        self._warned = False
        self._cmd_pub = self.create_publisher(TorqueCommand, T.TURNTABLE_TORQUE_CMD,
                                              qos_for(T.TURNTABLE_TORQUE_CMD))
        self._state_pub = self.create_publisher(FrictionState, T.FRICTION_STATE,
                                                qos_for(T.FRICTION_STATE))

        # messages allocated once, refilled each step (serialized when published)
        rid = self.graph.run_id
        self._cmd = torque_msg(0.0, 0, run_id=rid)
        self._state = FrictionState(run_id=rid)

    def _out(self, torque: float, stamp_ns: int, saturated: bool = False):
        """The step's command and (stamped) friction state messages."""
        set_stamp(self._state.header.stamp, stamp_ns)
        return refill_torque_msg(self._cmd, torque, stamp_ns, saturated), self._state

    def compute(self, stamp_ns, meas, setpoint, inputs):
        gamma_gs = float(inputs['gamma_gs'].torque)
        out = self.core.step(meas, gamma_gs)
        if out.refused:
            self.get_logger().warning(out.refused)
            self.diagnose(WARN, out.refused, stamp_ns)
            self._warned = True
        elif out.status:
            self.diagnose(WARN, out.status, stamp_ns, method=self.core.params.method)
            self._warned = True
        elif self._warned:  # back to normal after a warning (no OK traffic otherwise)
            self.diagnose(OK, 'adapting normally', stamp_ns, method=self.core.params.method)
            self._warned = False
        cmd, state = self._out(out.gamma, stamp_ns, out.saturated)

        def friction_state() -> FrictionState:
            """Filled once the command is out (the plant waits for the command only)."""
            state.method = self.core.params.method
            state.gamma_gs = gamma_gs
            state.gamma_out = out.gamma
            state.friction_estimate = out.friction_estimate
            state.reference_yaw_rate = out.reference_yaw_rate
            state.tracking_error = out.tracking_error
            state.parameters = self.core.estimates()
            state.parameter_names = self.core.estimate_names
            state.fixes = list(self.core.fixes)
            return state
        return [(self._cmd_pub, cmd), (self._state_pub, friction_state)]


main = main_for(FrictionCompensatorNode)
