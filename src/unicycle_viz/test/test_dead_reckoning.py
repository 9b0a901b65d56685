"""Dead reckoning from the sensors alone."""

from __future__ import annotations

import math

import pytest

from unicycle_model.heading import HeadingEstimator
from unicycle_model.signals import Measurement, TruthState
from unicycle_viz.dead_reckoning import DeadReckoning

T = 1 / 18.2
R = 0.2476617


def _m(wheel_speed=0.0, pitch_rate=0.0, yaw_rate=0.0):
    return Measurement(0.0, pitch_rate, yaw_rate, 0.0, 0.0, wheel_speed, 0.0)


def test_rolling_straight_covers_r_times_the_wheel_and_frame_angle():
    """v = r_w (thetadot + Omega): 100 samples at Omega = 3.3 and a 0.1 rad/s pitch rate."""
    dr = DeadReckoning(T, R)
    for _ in range(100):
        pose = dr.update(_m(3.3, 0.1))
    assert pose.x == pytest.approx(R * 3.4 * 99 * T, rel=1e-12)
    assert pose.y == 0.0 and pose.heading == 0.0
    assert pose.speed == pytest.approx(R * 3.4)


def test_a_constant_yaw_rate_drives_a_circle_of_radius_v_over_omega():
    v_wheel, w = 3.0, 0.3
    dr = DeadReckoning(T, R, heading=0.2)
    n = 400
    for _ in range(n):
        pose = dr.update(_m(v_wheel, 0.0, w))
    v = R * v_wheel
    assert pose.heading == pytest.approx(0.2 + w * (n - 1) * T, rel=1e-12)
    # exact circle from (0, 0) with initial heading 0.2
    cx, cy = -v / w * math.sin(0.2), v / w * math.cos(0.2)
    assert math.hypot(pose.x - cx, pose.y - cy) == pytest.approx(v / w, rel=2e-3)


def test_the_heading_is_the_lateral_controller_s_estimate_bit_for_bit():
    rates = [0.01 * math.sin(0.1 * k) + 0.002 for k in range(300)]
    dr, est = DeadReckoning(T, R, heading=0.5), HeadingEstimator(T, heading=0.5)
    for r in rates:
        assert dr.update(_m(2.0, 0.0, r)).heading == est.update(r)


def test_a_non_finite_sample_holds_the_position():
    dr = DeadReckoning(T, R)
    dr.update(_m(3.0))
    before = dr.update(_m(3.0))
    held = dr.update(_m(math.nan))
    assert (held.x, held.y) == (before.x, before.y)
    after = dr.update(_m(3.0))
    assert after.x == before.x           # integration restarts at the next good sample
    assert math.isfinite(dr.update(_m(3.0)).x)


def test_bad_parameters_are_refused_naming_them():
    with pytest.raises(ValueError, match='wheel_radius'):
        DeadReckoning(T, 0.0)
    with pytest.raises(ValueError, match='period'):
        DeadReckoning(0.0, R)


def test_the_estimate_uses_the_sensors_never_the_truth(robot):
    """Two runs of the view with the same measurements and different truths give the same
    odometry (the truth moves only the truth's frames)."""
    from unicycle_model.environment import Environment
    from unicycle_viz.view import RobotView
    a, b = RobotView(robot, Environment(), T), RobotView(robot, Environment(), T)
    for k in range(50):
        m = _m(3.0, 0.01, 0.05)
        sa = a.step(k * T, m, TruthState(x=0.1 * k), 0.0)
        sb = b.step(k * T, m, TruthState(x=-5.0, y=2.0 * k, heading=1.0), 0.0)
        assert sa.odometry == sb.odometry
        assert sa.transforms[-1] == sb.transforms[-1]     # odom -> base_footprint_estimate
        assert sa.transforms[0] != sb.transforms[0]       # odom -> base_footprint: truth
