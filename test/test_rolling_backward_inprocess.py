"""Rolling backward on the emulated plants: the mirrored schedule balances the robot.

In-process runs (the graph's cores, noise, friction, the turntable) at a constant wheel
speed of -3 rad/s and, for comparison, +3 rad/s, on the linear and the nonlinear
three-body plant: no fall, roll as small backward as forward (the unmirrored schedule's
backward instability: ``src/unicycle_control/test/test_rolling_both_ways.py``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_model.signals import Setpoint
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import parse_scenario
from unicycle_scenario.timeline import SetpointTimeline
from unicycle_sim.inprocess import run_inprocess

SCENARIO = """\
name: backward
description: constant wheel speed, heading 0
duration: 20.0
seed: 3
initial: {wheel_speed: 3.0, heading_deg: 0.0, roll_deg: 1.0}
setpoints: []
criteria: {no_fall: true}
"""


def _run(speed: float, fidelity: str):
    sc = parse_scenario(SCENARIO)
    sc = dataclasses.replace(sc, initial=dataclasses.replace(sc.initial, wheel_speed=speed),
                             timeline=SetpointTimeline(Setpoint(speed, 0.0)))
    return run_inprocess(default_params_files(), sc, plant_overrides={'plant.fidelity': fidelity})


@pytest.mark.parametrize('fidelity', ['linear', 'nonlinear'])
def test_backward_balances_like_forward(fidelity):
    rms = {}
    for speed in (3.0, -3.0):
        run = _run(speed, fidelity)
        assert not run.fell and run.sim_time >= 20.0
        w = np.array([s.wheel_speed for s in run.truth])
        assert np.all(np.sign(w[18:]) == math.copysign(1.0, speed))     # rolled that way
        roll = np.array([s.roll for s in run.truth])
        rms[speed] = float(np.sqrt(np.mean(roll[91:] ** 2)))           # after 5 s
        assert np.max(np.abs(roll)) < math.radians(4.0)
    assert rms[-3.0] < 2.0 * rms[3.0] + math.radians(0.2)
