"""The commander's live setpoint input: range checks and the slew limit (issue 8, item 9)."""

import math

from unicycle_model.setpoints import SetpointLimits
from unicycle_model.signals import Setpoint
from unicycle_teleop.setpoint_input import SetpointInput, SetpointInputParams

T = 1 / 18.2


def make():
    return SetpointInput(SetpointInputParams(), SetpointLimits(0.5, 5.7), T)


def test_scenario_passes_unshaped_until_a_live_setpoint_arrives():
    s = make()
    assert s.step(Setpoint(3.3, 0.0)) == Setpoint(3.3, 0.0) and s.source == 'scenario'
    assert s.step(Setpoint(0.5, 0.2)) == Setpoint(0.5, 0.2)      # a scripted step stays a step


def test_huge_or_non_finite_heading_is_refused_with_a_reason_and_the_last_held():
    s = make()
    s.step(Setpoint(3.3, 0.0))
    assert 'heading = 1e+06 rad outside' in s.offer(Setpoint(3.3, 1e6))
    assert 'non-finite' in s.offer(Setpoint(3.3, math.nan))
    assert s.refused == 2 and s.step(Setpoint(3.3, 0.0)).heading == 0.0


def test_clamp_from_minus_3_to_0_5_is_ramped_within_the_eq_4_120_bound():
    s = make()
    s.step(Setpoint(3.3, 0.0))
    assert s.offer(Setpoint(-3.0, 0.0)) is None                  # clamped to 0.5, accepted
    speeds = [s.step(Setpoint(3.3, 0.0)).wheel_speed for _ in range(40)]
    prev = [3.3, *speeds[:-1]]
    ratios = [(p - v) / p / T for p, v in zip(prev, speeds)]
    assert max(ratios) <= 3.85 + 1e-9 and speeds[0] > 2.5        # no step
    assert speeds[-1] == 0.5 and s.source == 'setpoint_in'
    # at the bound 3.3 (1 - 3.85 T)^n = 0.5: n = 7.9 periods (0.43 s) above 0.5 rad/s
    assert sum(1 for v in speeds if v > 0.5) == 7
