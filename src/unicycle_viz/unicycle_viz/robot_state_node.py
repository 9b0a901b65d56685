"""``robot_state``: the robot seen -- URDF, frames, dead reckoning, markers.

Off the step path: it subscribes to ``truth``, ``imu``, ``joint_states`` and ``setpoint``
and nobody in the step waits for what it publishes (the time master waits for it only at
start-up, as for every participant, so a bag holds its messages from step 0 on).  Per
step, stamped t_k (:mod:`unicycle_viz.view_messages`):

* ``/tf`` -- ``odom -> base_footprint`` (the emulator's TRUE contact point and heading:
  ground truth), ``base_footprint -> base_link`` (true roll, pitch), ``base_link ->
  wheel_link`` and ``base_link -> turntable_link`` (true joint angles), and ``odom ->
  base_footprint_estimate`` (dead reckoning);
* ``odom`` -- ``nav_msgs/Odometry``: the dead reckoning from the sensors alone (wheel
  tachometer, pitch- and yaw-rate gyros: what the robot believes);
* ``markers`` -- floor regions, true and believed paths, heading setpoint, pushes, the fall.

Once, latched (transient local, as robot_state_publisher): ``/robot_description`` (the
URDF generated from ``robot.*``) and ``/tf_static`` (its fixed joint).

Parameters: ``robot.*``, ``view.*`` (:class:`~unicycle_viz.view_params.ViewParams`),
``setpoint_limits.*``, ``graph.*``.  On SIGINT it first handles what is still queued, so a
bag's last steps carry the view too.
"""

from __future__ import annotations

from nav_msgs.msg import Odometry
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import MarkerArray

from unicycle_model.config import ConfigError
from unicycle_model.params import RobotParams
from unicycle_model.timebase import period_ns
from unicycle_msgs.msg import PlantTruth
from unicycle_ros.convert import truth_from_msg
from unicycle_ros.node import main_for
from unicycle_ros.params import declare_params
from unicycle_ros.qos import STREAM_QOS, qos_for
from unicycle_ros.step_node import Input, SensorStepNode
from unicycle_scenario import topics as T

from .view import RobotView
from .view_messages import ViewMessages
from .view_params import ViewParams

_TYPES = {T.ROBOT_DESCRIPTION: String, T.TF: TFMessage, T.TF_STATIC: TFMessage,
          T.ODOM: Odometry, T.MARKERS: MarkerArray}


class RobotStateNode(SensorStepNode):
    """Publishes the robot view of each step (see the module docstring)."""

    NODE_NAME = 'robot_state'
    #: on a stop signal, handle the queued steps before exiting (unicycle_ros.node)
    DRAIN_ON_STOP = True
    #: off the step path it may lag a fast lockstep run by as many steps as a stream
    #: holds; its backlog arrives one input after the other, so every lagging step is
    #: pending at once (with the participants' 16, a 40-step lag lost 5 steps' views)
    MAX_PENDING = STREAM_QOS.depth + 2
    #: ... and in lockstep it shows every step, in order, its backlog's inputs arriving in
    #: any order
    IN_ORDER = True

    def __init__(self) -> None:
        super().__init__(self.NODE_NAME, use_setpoint=True,
                         inputs={'truth': Input(T.TRUTH, PlantTruth)})
        robot = declare_params(self, RobotParams, 'robot').value
        params = declare_params(self, ViewParams, 'view').value
        self._period_ns = period_ns(robot.sensors.sample_rate)
        try:
            view = RobotView(robot, params.environment(), self._period_ns * 1e-9,
                             params.initial_heading)
        except ValueError as err:        # robot.* no robot can be drawn with: exit 2
            raise ConfigError(str(err)) from None
        self.messages = ViewMessages(view)
        self._pubs = {topic: self.create_publisher(cls, topic, qos_for(topic))
                      for topic, cls in _TYPES.items()}
        self._origin_ns: int | None = 0 if self.lockstep else None
        for topic, msg in self.messages.latched(self.get_clock().now().nanoseconds).items():
            self._pubs[topic].publish(msg)

    def compute(self, stamp_ns, meas, setpoint, inputs):
        if self._origin_ns is None:          # realtime: scenario time counts from step 0
            self._origin_ns = stamp_ns
        truth = truth_from_msg(inputs['truth'])
        heading = setpoint.heading if setpoint is not None else float('nan')
        t = (stamp_ns - self._origin_ns) * 1e-9
        out = self.messages.step(stamp_ns, t, meas, truth, heading)
        return [(self._pubs[topic], msg) for topic, msg in out.items()]


main = main_for(RobotStateNode)
