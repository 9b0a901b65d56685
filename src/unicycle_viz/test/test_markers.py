"""Marker geometry: floor regions, trails, setpoint, pushes, the fall."""

from __future__ import annotations

import math

import pytest

from unicycle_model.environment import Environment, Push, Region
from unicycle_model.signals import Measurement, TruthState
from unicycle_viz.frames import frame_point
from unicycle_viz.markers import (
    FLOOR_EXTENT,
    FORCE_SCALE,
    TRAIL_CHUNK,
    Trail,
    push_active,
    region_markers,
    setpoint_arrow,
)
from unicycle_viz.view import RobotView

T = 1 / 18.2
STILL = Measurement(0.0, 0.0, 0.0, 0.0, 0.0, 3.0, 0.0)


def test_regions_are_boxes_on_the_floor_cut_at_the_drawn_extent():
    boxes = [m for m in region_markers([Region('rubber_mat', x_min=11.0),
                                        Region('tile', x_min=-2.0, x_max=2.0, y_min=1.0,
                                               y_max=3.0)]) if m.kind == 'cube']
    half, small = boxes
    assert half.scale[:2] == (FLOOR_EXTENT - 11.0, 2 * FLOOR_EXTENT)
    assert half.position[:2] == (0.5 * (11.0 + FLOOR_EXTENT), 0.0)
    assert small.scale[:2] == (4.0, 2.0) and small.position[:2] == (0.0, 2.0)
    assert half.position[2] > small.position[2]       # the first region (the plant's) on top
    assert half.colour != small.colour


def test_the_trail_comes_in_chunks_that_join():
    trail = Trail('path', (1.0, 1.0, 1.0, 1.0))
    markers = [trail.add(0.1 * k, 0.0) for k in range(3 * TRAIL_CHUNK)]
    assert markers[TRAIL_CHUNK - 1].id == 0 and markers[TRAIL_CHUNK].id == 1
    first, second = markers[TRAIL_CHUNK - 1], markers[2 * TRAIL_CHUNK - 1]
    assert len(first.points) == TRAIL_CHUNK and len(second.points) == TRAIL_CHUNK + 1
    assert second.points[0] == first.points[-1]          # no gap
    assert max(len(m.points) for m in markers) == TRAIL_CHUNK + 1


def test_the_setpoint_arrow_points_along_the_heading_setpoint():
    arrow = setpoint_arrow(1.0, 2.0, math.radians(20))
    (x0, y0, _), (x1, y1, _) = arrow.points
    assert (x0, y0) == (1.0, 2.0)
    assert math.atan2(y1 - y0, x1 - x0) == pytest.approx(math.radians(20))


def test_a_push_acts_on_the_steps_its_interval_overlaps():
    push = Push(t=10.0, duration=0.15, lateral_force=60.0)
    steps = [k for k in range(300) if push_active(push, k * T, T)]
    # step 182 starts at 10.0 s; [10.11, 10.165) still overlaps [10.0, 10.15)
    assert steps == [182, 183, 184]
    # on the integer-ns grid step 181 ends 10 ns after 10 s: not a step the push acts on
    grid = [k for k in range(300) if push_active(push, k * 54_945_055e-9, 54_945_055e-9)]
    assert grid == [182, 183, 184]
    assert (181 + 1) * 54_945_055e-9 > 10.0


def test_a_push_is_drawn_at_its_point_of_application_while_it_acts(robot):
    """The push scenario's sideways push: an arrow along +y of the heading frame, its tip
    at 0.9 m on the leaning frame, 0.6 m long; deleted when it ends.  The fall: once."""
    env = Environment(events=(Push(t=10.0, duration=0.15, lateral_force=60.0, height=0.9),))
    view = RobotView(robot, env, T)
    drawn, deleted, falls = {}, [], []
    for k in range(200):
        truth = TruthState(roll=-0.05, heading=0.3, x=2.0, y=1.0, fallen=k >= 190)
        step = view.step(k * T, STILL, truth, 0.0)
        for m in step.markers:
            if m.ns == 'push' and m.action == 'add':
                drawn[k] = m
            elif m.ns == 'push':
                deleted.append((k, m))
            if m.ns == 'fall':
                falls.append(k)
    assert sorted(drawn) == [182, 183, 184]
    assert [k for k, _m in deleted] == [185, 185]
    tail, tip = drawn[183].points
    r = robot.wheel.radius
    app = frame_point(-0.05, 0.0, 0.9, r)
    c, s = math.cos(0.3), math.sin(0.3)
    assert tip == pytest.approx((2.0 + c * app[0] - s * app[1], 1.0 + s * app[0] + c * app[1],
                                 app[2]))
    d = [t - a for t, a in zip(tip, tail)]
    assert math.hypot(*d) == pytest.approx(60.0 * FORCE_SCALE)
    assert math.atan2(d[1], d[0]) == pytest.approx(0.3 + math.pi / 2)    # the heading's +y
    assert falls == [190, 190]                            # sphere and text, once


def test_regions_are_sent_at_step_0_and_then_every_chunk(robot):
    env = Environment(ground_map=(Region('rubber_mat', x_min=11.0),))
    view = RobotView(robot, env, T)
    with_floor = [k for k in range(60)
                  if any(m.ns == 'floor' for m in view.step(k * T, STILL, TruthState(), 0.0)
                         .markers)]
    assert with_floor == list(range(0, 60, TRAIL_CHUNK))


def test_a_non_finite_truth_is_refused_and_does_not_advance_the_view(robot):
    view = RobotView(robot, Environment(), T)
    with pytest.raises(ValueError, match='non-finite'):
        view.step(0.0, STILL, TruthState(x=math.nan), 0.0)
    assert view.steps == 0
