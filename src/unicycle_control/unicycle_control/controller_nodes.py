"""Controller nodes: the longitudinal and the lateral controller, each its own process.

``longitudinal_controller``: ``imu``, ``joint_states``, ``setpoint`` → ``wheel/torque_cmd``
(pitch motor torque [N*m, motor shaft]).  Parameters ``longitudinal.*``, ``robot.*``,
``setpoint_limits.*``, ``graph.*``.

``lateral_controller``: ``imu``, ``joint_states``, ``setpoint`` → ``lateral/torque_gs``
(the linear gain-scheduled command Γ_gs [N*m, yaw motor shaft], before friction
compensation).  Parameters ``lateral.*``, ``robot.*``, ``setpoint_limits.*``, ``graph.*``;
``lateral.law`` (read-only, chosen at start-up) selects thesis_schedule, lqr_schedule,
feedback_lti, feedback_linearized or lti_lqg -- same topics and messages for all
(:mod:`unicycle_control.lateral`).

Both publish with the stamp of their inputs; a non-finite core output is never published
(the core holds its last good output and the node reports it on ``/diagnostics``).
"""

from __future__ import annotations

import math

from unicycle_model.params import RobotParams
from unicycle_msgs.msg import TorqueCommand
from unicycle_ros.convert import refill_torque_msg, torque_msg
from unicycle_ros.node import ERROR, WARN, main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import qos_for
from unicycle_ros.step_node import SensorStepNode
from unicycle_scenario import topics as T

from .lateral import LateralController
from .longitudinal import LongitudinalController
from .params import LateralParams, LongitudinalParams


class _ControllerNode(SensorStepNode):
    """A controller core between the sensors + setpoint and one torque topic."""

    def __init__(self, name: str, topic: str) -> None:
        super().__init__(name, use_setpoint=True)
        self._pub = self.create_publisher(TorqueCommand, topic, qos_for(topic))
        self._last = 0.0
        self.core: LongitudinalController | LateralController | None = None
        # one message, refilled each step (it is serialized when published)
        self._msg = torque_msg(0.0, 0, run_id=self.graph.run_id)

    def _torque_out(self, torque: float, stamp_ns: int, saturated: bool = False):
        return refill_torque_msg(self._msg, torque, stamp_ns, saturated)

    def compute(self, stamp_ns, meas, setpoint, inputs):
        core = self.core
        assert core is not None, 'the subclass constructor sets the core'
        torque = float(core.step(meas, setpoint))
        if core.fault:
            self.diagnose(WARN, f'core held its output: {core.fault}', stamp_ns)
        if not math.isfinite(torque):  # defence in depth: the cores never return NaN
            self.diagnose(ERROR, f'core returned {torque!r}; holding {self._last:g} N*m', stamp_ns)
            torque = self._last
        self._last = torque
        return [(self._pub, self._torque_out(torque, stamp_ns, core.saturated))]


class LongitudinalControllerNode(_ControllerNode):
    """Wheel-speed servo with pitch stabilization (eq 2.3–2.4 structure)."""

    NODE_NAME = 'longitudinal_controller'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME, T.WHEEL_TORQUE_CMD)
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, LongitudinalParams, 'longitudinal').value
        self.core = LongitudinalController(robot, params)


class LateralControllerNode(_ControllerNode):
    """Heading servo with roll stabilization (eq 2.15 structure), law ``lateral.law``."""

    NODE_NAME = 'lateral_controller'

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME, T.LATERAL_TORQUE_GS)
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, LateralParams, 'lateral').value
        self.core = LateralController(robot, params)


longitudinal_main = main_for(LongitudinalControllerNode)
lateral_main = main_for(LateralControllerNode)
