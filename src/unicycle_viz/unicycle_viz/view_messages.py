"""The robot view as ROS messages: the one place they are built.

``robot_state`` publishes them (:mod:`unicycle_viz.robot_state_node`) and the in-process
runner's bags carry the same (:mod:`unicycle_bag.step_messages`), both from
:class:`ViewMessages`, so a graph bag and an in-process bag of one scenario hold the same
bytes on the view's topics.

* ``/robot_description``: ``std_msgs/String``, the URDF (:mod:`unicycle_viz.urdf`);
* ``/tf_static``: ``tf2_msgs/TFMessage``, the URDF's fixed joints, stamped at the run's
  first step;
* ``/tf``: ``tf2_msgs/TFMessage``, the step's transforms (:class:`~unicycle_viz.view.ViewStep`),
  stamped t_k;
* ``odom``: ``nav_msgs/Odometry``, frame ``odom``, child ``base_footprint_estimate``: the
  dead-reckoned pose, the speed along the heading (``twist.linear.x``) and the measured
  yaw rate (``twist.angular.z``), in the child frame; covariances are zero (not
  estimated);
* ``markers``: ``visualization_msgs/MarkerArray`` (:mod:`unicycle_viz.markers`), stamped
  t_k, lifetime 0 (kept until replaced or deleted).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from geometry_msgs.msg import Point, TransformStamped
from nav_msgs.msg import Odometry
from std_msgs.msg import String
from tf2_msgs.msg import TFMessage
from visualization_msgs.msg import Marker, MarkerArray

from unicycle_model.signals import Measurement, TruthState
from unicycle_ros.convert import to_time
from unicycle_scenario import topics as T

from .dead_reckoning import OdometryPose
from .frames import FOOTPRINT_ESTIMATE, ODOM, Transform, quat_about_z
from .markers import MarkerSpec
from .view import RobotView

__all__ = ['ViewMessages', 'tf_message', 'odometry_message', 'marker_array']

_KINDS = {'cube': Marker.CUBE, 'sphere': Marker.SPHERE, 'arrow': Marker.ARROW,
          'line_strip': Marker.LINE_STRIP, 'text': Marker.TEXT_VIEW_FACING}
_ACTIONS = {'add': Marker.ADD, 'delete': Marker.DELETE}


def tf_message(transforms: Iterable[Transform], stamp_ns: int) -> TFMessage:
    """``tf2_msgs/TFMessage`` of transforms, all stamped ``stamp_ns`` [ns]."""
    stamp = to_time(stamp_ns)
    out = []
    for tr in transforms:
        msg = TransformStamped()
        msg.header.stamp = stamp
        msg.header.frame_id = tr.parent
        msg.child_frame_id = tr.child
        t = msg.transform.translation
        t.x, t.y, t.z = tr.translation
        q = msg.transform.rotation
        q.w, q.x, q.y, q.z = tr.rotation
        out.append(msg)
    return TFMessage(transforms=out)


def odometry_message(pose: OdometryPose, stamp_ns: int) -> Odometry:
    """``nav_msgs/Odometry`` of a dead-reckoned pose stamped ``stamp_ns`` [ns]."""
    msg = Odometry()
    msg.header.stamp = to_time(stamp_ns)
    msg.header.frame_id = ODOM
    msg.child_frame_id = FOOTPRINT_ESTIMATE
    p = msg.pose.pose.position
    p.x, p.y = pose.x, pose.y
    q = msg.pose.pose.orientation
    q.w, q.x, q.y, q.z = quat_about_z(pose.heading)
    msg.twist.twist.linear.x = pose.speed
    msg.twist.twist.angular.z = pose.yaw_rate
    return msg


def marker_array(specs: Iterable[MarkerSpec], stamp_ns: int) -> MarkerArray:
    """``visualization_msgs/MarkerArray`` of marker descriptions stamped ``stamp_ns`` [ns]."""
    stamp = to_time(stamp_ns)
    out = []
    for s in specs:
        m = Marker()
        m.header.stamp = stamp
        m.header.frame_id = s.frame
        m.ns = s.ns
        m.id = s.id
        m.type = _KINDS[s.kind]
        m.action = _ACTIONS[s.action]
        if s.action == 'add':
            m.pose.position.x, m.pose.position.y, m.pose.position.z = s.position
            o = m.pose.orientation
            o.w, o.x, o.y, o.z = s.orientation
            m.scale.x, m.scale.y, m.scale.z = s.scale
            m.color.r, m.color.g, m.color.b, m.color.a = s.colour
            m.points = [Point(x=x, y=y, z=z) for x, y, z in s.points]
            m.text = s.text
        out.append(m)
    return MarkerArray(markers=out)


class ViewMessages:
    """The view's messages of a run, by topic (:data:`unicycle_scenario.topics.VIEW_TOPICS`).

    :param view: the run's view (its state advances with each :meth:`step`)
    """

    def __init__(self, view: RobotView) -> None:
        self.view = view

    def latched(self, stamp_ns: int) -> dict[str, Any]:
        """``/robot_description`` and ``/tf_static`` (published once, latched)."""
        return {T.ROBOT_DESCRIPTION: String(data=self.view.urdf),
                T.TF_STATIC: tf_message(self.view.static, stamp_ns)}

    def step(self, stamp_ns: int, t: float, measurement: Measurement, truth: TruthState,
             setpoint_heading: float) -> dict[str, Any]:
        """``/tf``, ``odom`` and ``markers`` of the step stamped ``stamp_ns`` [ns] at
        scenario time ``t`` [s] (:meth:`unicycle_viz.view.RobotView.step`)."""
        s = self.view.step(t, measurement, truth, setpoint_heading)
        return {T.TF: tf_message(s.transforms, stamp_ns),
                T.ODOM: odometry_message(s.odometry, stamp_ns),
                T.MARKERS: marker_array(s.markers, stamp_ns)}
