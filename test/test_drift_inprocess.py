"""The robot's own estimate on real runs: the lateral controller's own heading, derived
the same from a bag, drifting within the envelope the sensor model predicts."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from rosbags.highlevel import AnyReader

from unicycle_analysis.drift import DriftModel, own_estimate, own_heading, run_drift
from unicycle_analysis.summary import judge_run
from unicycle_bag.bag_reader import load_run
from unicycle_model.config import load_robot_params
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import resolve_scenario
from unicycle_sim import run as sim_run
from unicycle_sim.inprocess import run_inprocess

FILES = default_params_files()
ROBOT = load_robot_params(FILES)


class _ControllerHeading:
    """Records the lateral controller's heading estimate after every step."""

    def __init__(self) -> None:
        self.heading: list[float] = []

    def start(self, robot, period_ns, scenario) -> None:
        del robot, period_ns, scenario

    def step(self, stamp_ns: int, raw, truth, values: Mapping[str, Any],
             cores: Mapping[str, Any], last: bool) -> None:
        self.heading.append(cores['lateral_controller'].core.heading_estimate)


def _scenario(name: str, seed: int):
    return dataclasses.replace(resolve_scenario(name), seed=seed)


def test_the_own_estimate_is_the_lateral_controllers_heading_and_drifts_within_the_envelope():
    seen = _ControllerHeading()
    scenario = _scenario('heading_drift', 1)
    run = run_inprocess(FILES, scenario, observer=seen).series()
    # one estimator, one source: the analysis's estimate is the controller's, bit for bit
    # (at the controller's period 1/f_s; the stamps' integer-ns grid differs by < 1e-8)
    assert own_heading(run, period=ROBOT.sample_period_s).tolist() == seen.heading
    assert np.max(np.abs(own_heading(run) - np.array(seen.heading))) < 1e-9
    d = run_drift(run, DriftModel.from_params(ROBOT))
    assert d.heading_inside and d.position_inside
    # it drifted (the bias alone gives b0 t = 6.9 deg at 60 s), and the truth's error says
    # so while the error of the estimate does not
    m, v = judge_run(scenario, run)
    assert v.passed, v.reasons
    assert abs(m.heading_drift_final) > math.radians(2.0)
    assert m.heading_error_rms > m.estimate_heading_error_rms


@pytest.mark.parametrize('seed', [2, 3])
def test_recorded_drift_stays_within_the_envelope(seed):
    run = run_inprocess(FILES, _scenario('heading_drift', seed)).series()
    model = DriftModel.from_params(ROBOT)
    d = run_drift(run, model)
    assert d.heading_inside, float(np.max(np.abs(d.heading_error)))
    assert d.position_inside, float(np.max(d.position_error))
    # and the random part is of the predicted size: |z| < 3 at the end
    z = (d.heading_error[-1] - model.heading_mean(d.t[-1])) / model.heading_sigma(d.t[-1])
    assert abs(float(z)) < 3.0


def test_the_bias_alone_drifts_linearly_on_the_plant():
    """Noise off: only the initial bias b0 = 0.002 rad/s stays; the heading error is b0 t
    up to the lag while the robot turns and the sampled integration of its yaw motion
    (0.1-0.2 deg here, left out of the envelope: docs/results/drift.md)."""
    run = run_inprocess(FILES, _scenario('heading_drift', 1),
                        plant_overrides={'plant.noise': False}).series()
    model = DriftModel.from_params(ROBOT, noise=False)
    d = run_drift(run, model)
    residual = d.heading_error - model.heading_mean(d.t)
    assert model.heading_mean(d.t[-1]) == pytest.approx(0.002 * d.t[-1])
    allowance = model.heading_allowance(run.imu['yaw_rate'])
    assert np.all(np.abs(residual) <= allowance + math.radians(0.5))
    assert float(np.max(np.abs(residual))) > math.radians(1.0)     # the turns: the lag
    assert abs(float(residual[-1])) < math.radians(0.5)            # does not accumulate


def test_a_bag_gives_the_same_estimate_and_its_odometry_is_that_estimate(tmp_path, capsys):
    bag = tmp_path / 'bag'
    assert sim_run.main(['--scenario', 'straight', '--bag', str(bag)]) == 0
    capsys.readouterr()
    from_bag = load_run(bag)
    direct = run_inprocess(FILES, resolve_scenario('straight')).series()
    assert own_heading(from_bag).tolist() == own_heading(direct).tolist()
    est = own_estimate(from_bag, ROBOT.wheel.radius)
    yaw, x, y = [], [], []
    with AnyReader([bag]) as reader:
        conns = [c for c in reader.connections if c.topic == '/unicycle/odom']
        for conn, _t, raw in reader.messages(connections=conns):
            msg = reader.deserialize(raw, conn.msgtype)
            q = msg.pose.pose.orientation
            yaw.append(2.0 * math.atan2(q.z, q.w))
            x.append(msg.pose.pose.position.x)
            y.append(msg.pose.pose.position.y)
    assert len(yaw) == from_bag.steps
    wrapped = (est.heading - np.array(yaw) + math.pi) % (2.0 * math.pi) - math.pi
    # the view integrates at the stamps' period, the analysis at the run's: < 1e-8 apart
    assert np.max(np.abs(wrapped)) < 1e-7
    assert np.max(np.abs(est.x - np.array(x))) < 1e-6
    assert np.max(np.abs(est.y - np.array(y))) < 1e-6
