"""The drift envelope's formulas on known cases, and the own estimate of a synthetic run."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from unicycle_analysis.drift import DriftModel, own_estimate, own_heading, run_drift
from unicycle_analysis.metrics import compute_metrics
from unicycle_analysis.verdict import evaluate
from unicycle_bag.run_series import RunSeries
from unicycle_model.config import load_robot_params
from unicycle_model.heading import HeadingEstimator
from unicycle_model.signals import Setpoint, TruthState
from unicycle_scenario.criteria import PassCriteria
from unicycle_scenario.locate import default_params_files

from synthetic_runs import PERIOD

R_W = 0.25
_IDEAL = dict(period=PERIOD, bias_initial=0.0, bias_walk=0.0, rate_noise=0.0,
              speed_noise=0.0, wheel_radius=R_W, antialias_hz=8.0)


def _model(**kw: float) -> DriftModel:
    return DriftModel(**{**_IDEAL, **kw})


def _run(n: int, yaw_rate, truth_heading, speed: float = 3.0,
         setpoint_heading=lambda t: 0.0) -> RunSeries:
    """A straight run along x at wheel speed ``speed`` [rad/s] whose gyro reads
    ``yaw_rate(t)`` while the truth heads ``truth_heading(t)``."""
    t = [k * PERIOD for k in range(n)]
    v = R_W * speed
    truths = [TruthState(heading=truth_heading(x), wheel_speed=speed, x=v * x) for x in t]
    sps = [Setpoint(speed, setpoint_heading(x)) for x in t]
    zero = [0.0] * n
    return RunSeries.from_samples(
        t, truths, sps, zero, zero, period=PERIOD,
        imu={'roll_rate': zero, 'pitch_rate': zero, 'yaw_rate': [yaw_rate(x) for x in t]},
        joints={'wheel_speed': [speed] * n, 'turntable_speed': zero})


def test_pure_bias_gives_b_t_and_its_cross_track_error_v_b_t2_over_2():
    b = 0.004
    run = _run(400, yaw_rate=lambda t: b, truth_heading=lambda t: 0.0)
    model = _model(bias_initial=b)
    d = run_drift(run, model)
    t = d.t
    # the first sample only starts the integration: psi_hat(t_k) = b t_k exactly
    assert d.heading_error == pytest.approx(b * t, abs=1e-12)
    assert model.heading_mean(t) == pytest.approx(b * t)
    assert np.all(model.heading_sigma(t) == 0.0)
    assert d.heading_inside and d.position_inside
    v = R_W * 3.0
    # believed path bends by b t while the truth runs straight: y_hat = v (1 - cos(bt))/b
    expected = v * b * t[-1] ** 2 / 2.0
    assert d.position_error[-1] == pytest.approx(expected, rel=2e-3)
    assert model.position_mean(t[-1], v) == pytest.approx(expected)
    # a heading error of the wrong sign leaves the envelope
    wrong = run_drift(_run(400, yaw_rate=lambda t: -b, truth_heading=lambda t: 0.0), model)
    assert not wrong.heading_inside


def test_a_turn_is_no_drift_and_the_estimate_starts_at_the_placement():
    rate = 0.3
    run = _run(200, yaw_rate=lambda t: rate, truth_heading=lambda t: 0.5 + rate * t)
    est = own_heading(run)
    assert est[0] == 0.5 and est[-1] == pytest.approx(0.5 + rate * run.t[-1])
    assert own_heading(run, initial_heading=0.0)[-1] == pytest.approx(rate * run.t[-1])
    pose = own_estimate(run, R_W)
    assert pose.heading == pytest.approx(est)
    # the lag allowance covers a turn: (tau + T) |r|, tau = sqrt(2)/(2 pi 8 Hz) = 28.1 ms
    model = _model()
    assert model.lag == pytest.approx(0.028135, rel=1e-4)
    assert model.heading_allowance(run.imu['yaw_rate']) == pytest.approx(
        (model.lag + PERIOD) * rate)


def _trapezoid_finals(rates: np.ndarray) -> np.ndarray:
    """Final heading of HeadingEstimator over each row of ``rates`` (the estimator itself)."""
    out = []
    for row in rates:
        est = HeadingEstimator(PERIOD)
        for r in row.tolist():
            est.update(r)
        out.append(est.heading)
    return np.array(out)


def test_angle_random_walk_matches_white_noise_through_the_trapezoid():
    sigma, n, draws = 0.01, 200, 1500
    rng = np.random.default_rng(3)
    finals = _trapezoid_finals(sigma * rng.standard_normal((draws, n)))
    t = (n - 1) * PERIOD
    predicted = _model(rate_noise=sigma).heading_terms(t)['angle_random_walk']
    assert predicted == pytest.approx(sigma * PERIOD * math.sqrt(n - 1 - 0.5))
    assert float(np.std(finals)) == pytest.approx(float(predicted), rel=0.08)
    # quantization is the same white term with sigma = step / sqrt(12)
    q = _model(rate_step=sigma * math.sqrt(12.0)).heading_terms(t)['quantization']
    assert q == pytest.approx(predicted)


def test_rate_random_walk_grows_as_t_to_the_three_halves():
    q, n, draws = 0.002, 300, 1500
    rng = np.random.default_rng(4)
    steps = q * math.sqrt(PERIOD) * rng.standard_normal((draws, n))
    bias = np.cumsum(steps, axis=1) - steps     # b[0] = 0, b[k+1] = b[k] + q sqrt(T) w_k
    finals = _trapezoid_finals(bias)
    model = _model(bias_walk=q)
    t = (n - 1) * PERIOD
    assert float(np.std(finals)) == pytest.approx(q * t ** 1.5 / math.sqrt(3.0), rel=0.08)
    ratio = model.heading_sigma(4.0 * t) / model.heading_sigma(t)
    assert float(ratio) == pytest.approx(8.0)           # (4)^(3/2)


def test_position_terms_at_known_values():
    model = _model(bias_walk=0.001, rate_noise=0.002, speed_noise=0.01)
    terms = model.position_terms(100.0, 1.0)
    assert terms['cross_rate_random_walk'] == pytest.approx(0.001 * math.sqrt(1e10 / 20.0))
    assert terms['cross_angle_random_walk'] == pytest.approx(
        0.002 * math.sqrt(PERIOD * 1e6 / 3.0))
    assert terms['along_speed_noise'] == pytest.approx(
        R_W * math.sqrt((0.002 ** 2 + 0.01 ** 2) * PERIOD * 100.0))
    assert model.position_bound(0.0, 1.0) == pytest.approx(model.lag)


def test_model_parameters_come_from_the_sensor_parameters_and_are_checked():
    robot = load_robot_params(default_params_files())
    s = robot.sensors
    model = DriftModel.from_params(robot, rate_step=0.001)
    assert (model.period, model.bias_initial, model.bias_walk, model.rate_noise,
            model.speed_noise, model.wheel_radius, model.antialias_hz, model.rate_step) == (
        1.0 / s.sample_rate, s.yaw_gyro_bias_initial, s.yaw_gyro_bias_walk,
        s.rate_gyro_noise, s.tachometer_noise, robot.wheel.radius, s.antialias_hz, 0.001)
    quiet = DriftModel.from_params(robot, noise=False)
    assert quiet.bias_initial == s.yaw_gyro_bias_initial
    assert quiet.bias_walk == quiet.rate_noise == quiet.speed_noise == 0.0
    with pytest.raises(ValueError, match='period'):
        _model(period=0.0)
    with pytest.raises(ValueError, match=r'bias_walk = -0\.1'):
        _model(bias_walk=-0.1)
    with pytest.raises(ValueError, match='bias_initial'):
        _model(bias_initial=math.nan)
    with pytest.raises(ValueError, match='rate_step'):
        dataclasses.replace(model, rate_step=math.inf)


def test_a_run_without_a_recorded_yaw_rate_has_no_estimate():
    run = _run(50, yaw_rate=lambda t: math.nan, truth_heading=lambda t: 0.0)
    assert np.all(np.isnan(own_heading(run)))
    with pytest.raises(ValueError, match='no recorded imu yaw rate'):
        run_drift(run, _model())
    m = compute_metrics(run)
    assert math.isnan(m.estimate_heading_error_max) and math.isnan(m.heading_drift_final)
    crit = PassCriteria(settling_time=0.0, max_estimate_heading_error=0.1)
    v = evaluate(crit, m)
    assert not v.passed and 'not measurable' in v.reasons[0]


def test_criteria_judge_the_estimate_and_metrics_report_the_drift():
    """The controller holds its own estimate on the setpoint while the truth drifts away
    by the gyro bias: judged on the estimate the run passes, on the truth it fails."""
    b, target = 0.01, 0.2
    # the estimate integrates r_true + b = 0: it stays at the setpoint; the truth turns -b t
    run = _run(728, yaw_rate=lambda t: 0.0, truth_heading=lambda t: target - b * t,
               setpoint_heading=lambda t: target)
    # placed at the setpoint heading
    m = compute_metrics(run, settling_time=1.0)
    assert m.estimate_heading_error_max == pytest.approx(0.0, abs=1e-12)
    assert m.heading_error_max == pytest.approx(b * run.t[-1])
    assert m.heading_drift_final == pytest.approx(b * run.t[-1])
    assert m.heading_drift_max == pytest.approx(b * run.t[-1])
    on_estimate = PassCriteria(settling_time=1.0, max_estimate_heading_error=math.radians(1.0),
                               max_rms_estimate_heading_error=math.radians(0.5))
    on_truth = PassCriteria(settling_time=1.0, max_heading_error=math.radians(1.0))
    v = evaluate(on_estimate, m)
    assert v.passed
    assert {c.name for c in v.checks} >= {'max_estimate_heading_error',
                                           'max_rms_estimate_heading_error'}
    bad = evaluate(on_truth, m)
    assert not bad.passed and 'max |heading error|' in bad.reasons[0]
    # a controller off its own estimate fails the estimate criterion
    off = _run(728, yaw_rate=lambda t: 0.0, truth_heading=lambda t: 0.0,
               setpoint_heading=lambda t: target)
    v_off = evaluate(on_estimate, compute_metrics(off, settling_time=1.0))
    assert not v_off.passed
    assert 'heading error of the own estimate' in v_off.reasons[0]


def test_a_scenario_sets_the_estimate_criteria_in_degrees_with_a_settling_time():
    from unicycle_scenario.spec import parse_scenario

    base = ('name: s\nduration: 10.0\nseed: 1\ninitial: {wheel_speed: 3.3}\nsetpoints: []\n'
            'criteria: {%s}\n')
    sc = parse_scenario(base % 'settling_time: 2.0, max_estimate_heading_error_deg: 5.0, '
                              'max_rms_estimate_heading_error: 0.01')
    assert sc.criteria.max_estimate_heading_error == pytest.approx(math.radians(5.0))
    assert sc.criteria.max_rms_estimate_heading_error == 0.01
    with pytest.raises(ValueError, match='settling_time'):
        parse_scenario(base % 'max_estimate_heading_error_deg: 5.0')
