"""The robot view of one run: what ``robot_state`` publishes each step, as pure data.

:class:`RobotView` turns each step's inputs -- the emulator's truth, the sensors'
measurement, the commander's setpoint -- into the frames (:mod:`unicycle_viz.frames`), the
dead-reckoned pose (:mod:`unicycle_viz.dead_reckoning`, sensors only) and the markers
(:mod:`unicycle_viz.markers`).  The graph's ``robot_state`` node and the in-process
runner's bags (:mod:`unicycle_bag.step_messages`) both call it, through
:mod:`unicycle_viz.view_messages`, so a bag carries the same view whichever runner made
it.  Its output is a function of the steps so far only: lockstep bags stay deterministic.
No ROS import.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from unicycle_model.environment import Environment, Push
from unicycle_model.params import RobotParams
from unicycle_model.signals import Measurement, TruthState

from .dead_reckoning import DeadReckoning, OdometryPose
from .frames import (
    FOOTPRINT_ESTIMATE,
    ODOM,
    Transform,
    frame_point,
    planar_transform,
    robot_transforms,
)
from .geometry import robot_geometry
from .markers import (
    TRAIL_CHUNK,
    MarkerSpec,
    estimate_trail,
    fall_markers,
    path_trail,
    push_active,
    push_arrows,
    push_delete,
    region_markers,
    setpoint_arrow,
)
from .urdf import robot_urdf, static_transforms

__all__ = ['ViewStep', 'RobotView']


@dataclass(frozen=True)
class ViewStep:
    """The view of one step.

    :param transforms: ``/tf``: the truth's four frames and ``odom ->
        base_footprint_estimate``
    :param odometry: the dead-reckoned pose (``odom``)
    :param markers: the step's markers (the floor regions every :data:`TRAIL_CHUNK`
        steps, from step 0)
    """

    transforms: tuple[Transform, ...]
    odometry: OdometryPose
    markers: tuple[MarkerSpec, ...]


class RobotView:
    """State of the view over a run.

    :param robot: physical parameters (URDF, frame heights, wheel radius)
    :param environment: the scenario's floor and events (regions, pushes)
    :param period: sample period T [s]
    :param initial_heading: where the robot was placed [rad] (dead reckoning's start)
    :raises ValueError: for parameters no robot can be drawn with
        (:func:`~unicycle_viz.geometry.robot_geometry`)
    """

    def __init__(self, robot: RobotParams, environment: Environment, period: float,
                 initial_heading: float = 0.0) -> None:
        self.geometry = robot_geometry(robot)
        self.urdf = robot_urdf(robot)
        self.static = static_transforms(robot)
        self.period = period
        self._odometry = DeadReckoning(period, self.geometry.wheel_radius, initial_heading)
        self._pushes = [e for e in environment.events if isinstance(e, Push)]
        self._regions = tuple(region_markers(environment.ground_map))
        self._path = path_trail()
        self._estimate = estimate_trail()
        self._acting: set[int] = set()
        self._fallen = False
        self.steps = 0

    def step(self, t: float, measurement: Measurement, truth: TruthState,
             setpoint_heading: float) -> ViewStep:
        """The view of the step at scenario time ``t`` [s] (from the run's step 0).

        :param measurement: the step's sensor readings (dead reckoning uses them only)
        :param truth: the emulator's true state (frames, true path, pushes, fall)
        :param setpoint_heading: the commander's heading setpoint [rad] (not drawn when
            not finite)
        :raises ValueError: when the truth's pose is not finite (nothing is drawn, the
            state does not advance)
        """
        if not all(math.isfinite(v) for v in (truth.x, truth.y, truth.heading, truth.roll,
                                              truth.pitch, truth.wheel_angle,
                                              truth.turntable_angle)):
            raise ValueError(f'non-finite true pose at t = {t} s: {truth}')
        pose = self._odometry.update(measurement)
        transforms = (*robot_transforms(truth, self.geometry),
                      planar_transform(ODOM, FOOTPRINT_ESTIMATE, pose.x, pose.y, pose.heading))
        markers: list[MarkerSpec] = []
        if self.steps % TRAIL_CHUNK == 0:
            markers.extend(self._regions)
        markers.append(self._path.add(truth.x, truth.y))
        markers.append(self._estimate.add(pose.x, pose.y))
        if math.isfinite(setpoint_heading):
            markers.append(setpoint_arrow(truth.x, truth.y, setpoint_heading))
        markers.extend(self._push_markers(t, truth))
        if truth.fallen and not self._fallen:
            self._fallen = True
            markers.extend(fall_markers(truth.x, truth.y, t))
        self.steps += 1
        return ViewStep(transforms, pose, tuple(markers))

    def _push_markers(self, t: float, truth: TruthState) -> list[MarkerSpec]:
        out: list[MarkerSpec] = []
        r = self.geometry.wheel_radius
        for i, push in enumerate(self._pushes):
            if push_active(push, t, self.period):
                self._acting.add(i)
                application = frame_point(truth.roll, truth.pitch, push.height, r)
                com = frame_point(truth.roll, truth.pitch, self.geometry.frame_com + r, r)
                out.extend(push_arrows(i, push, (truth.x, truth.y, 0.0), truth.heading,
                                       application, com))
            elif i in self._acting:
                self._acting.discard(i)
                out.extend(push_delete(i))
        return out
