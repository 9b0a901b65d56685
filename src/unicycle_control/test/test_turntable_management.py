"""Turntable spin-up management (beyond the thesis): the heading reference offset
by ``lateral.turntable_speed_gain`` times the measured turntable speed.

Total yaw momentum ``H = (J_f + J_t) psidot + J_t omega_t`` changes only by the floor's
yaw torque on the tire, so a turntable spun up to ``omega_t`` while the robot goes straight
stores what the floor's friction pushed in; only a slow turn *with* the turntable's sense
(the friction then opposes it) takes it out.  Offsetting the heading reference by
``k omega_t`` asks for that turn through the heading servo alone, leaving the roll loop's
gains unchanged.
"""

import dataclasses
import math

import pytest
import yaml

from unicycle_control.lateral import LateralController
from unicycle_model.signals import Measurement, Setpoint
from unicycle_scenario.locate import default_params_files
from unicycle_scenario.spec import parse_scenario
from unicycle_sim.inprocess import run_inprocess


def meas(turntable_speed: float, wheel_speed: float = 3.3) -> Measurement:
    return Measurement(roll_rate=0.01, pitch_rate=0.0, yaw_rate=0.0, roll=0.02, pitch=0.0,
                       wheel_speed=wheel_speed, turntable_speed=turntable_speed)


def test_the_gain_offsets_the_heading_reference_by_k_times_the_turntable_speed(robot,
                                                                                lat_params):
    off = LateralController(robot, lat_params)
    on = LateralController(robot, dataclasses.replace(lat_params, turntable_speed_gain=0.1))
    sp = Setpoint(3.3, 0.0)
    u_off, u_on = off.step(meas(10.0), sp), on.step(meas(10.0), sp)
    k_heading = off.gains_at(3.3)[3]
    # err = psi - (psi_ref + k omega_t): 1 rad less error, K_h more torque (CCW: turns the
    # frame with the turntable's sense, so the floor's friction takes momentum out)
    assert u_on - u_off == pytest.approx(k_heading * 0.1 * 10.0, rel=1e-12)
    assert on.heading_error == pytest.approx(-1.0)
    assert LateralController(robot, dataclasses.replace(
        lat_params, turntable_speed_gain=0.1)).step(meas(0.0), sp) == u_off


def test_off_the_turntable_speed_is_not_read_on_a_bad_value_is_refused(robot, lat_params):
    off = LateralController(robot, lat_params)
    ref = LateralController(robot, lat_params).step(meas(0.0), Setpoint(3.3, 0.0))
    assert off.step(meas(math.nan), Setpoint(3.3, 0.0)) == ref and off.fault == ''
    on = LateralController(robot, dataclasses.replace(lat_params, turntable_speed_gain=0.1))
    out = on.step(meas(math.inf), Setpoint(3.3, 0.0))
    assert out == 0.0 and 'turntable_speed' in on.fault


PARKING = """\
name: parking_spinup
duration: 30.0
seed: 1621645557031009676
initial: {wheel_speed: 3.3, roll_deg: -1.296}
setpoints: []
speed_profile: {kind: sinusoid, t: 3.0, mean: 2.7405, amplitude: 1.0918, frequency_hz: 0.0384}
surface: {initial: dry_asphalt}
parameters:
  plant: {plant.fidelity: nonlinear}
  # the thesis's robot (baseline eq 2.14, no turntable model) spins the turntable up here;
  # the default MRAC with the turntable model keeps it under 6 rad/s on this run by itself
  friction_compensator: {friction.method: baseline, friction.turntable_model: false}
criteria: {no_fall: true}
"""


def test_parking_lot_run_that_spins_the_turntable_up_stays_bounded_with_the_term():
    """One of table 5.1's runs (campaign parking_lot's wander, nonlinear plant): off, the
    turntable passes the 15 rad/s over-speed limit; with k = 0.1 rad/(rad/s) it stays
    under half of it, the robot stays up and max |roll| grows by less than 2 deg."""
    files = default_params_files()
    results = {}
    for k in (0.0, 0.1):
        doc = yaml.safe_load(PARKING)
        doc['parameters']['lateral_controller'] = {'lateral.turntable_speed_gain': k}
        run = run_inprocess(files, parse_scenario(yaml.safe_dump(doc)))
        results[k] = (run.fell, max(abs(t.turntable_speed) for t in run.truth),
                      max(abs(t.roll) for t in run.truth))
    assert results[0.0][1] > 15.0 and not results[0.0][0]
    fell, turntable, roll = results[0.1]
    assert not fell and turntable < 7.5
    assert math.degrees(roll - results[0.0][2]) < 2.0


# ---------------------------------------------------------------- the designed law
from scipy.stats import norm  # noqa: E402

from unicycle_control.turntable_management import (  # noqa: E402
    MIN_SEPARATION,
    TurntableManagement,
    design_turntable_management,
    heading_loop_rates,
)

DESIGN = dict(allowed_speed=15.0, speed_fraction=0.5, horizon=600.0, bias_quantile=0.99,
              hold_speed=4.0)


def test_the_design_cancels_the_quantile_bias_within_the_fraction_of_the_limit(robot,
                                                                               lat_params):
    schedule = LateralController(robot, lat_params).schedule
    d = design_turntable_management(robot, schedule, **DESIGN)
    s = robot.sensors
    bias = abs(s.yaw_gyro_bias_initial) + norm.ppf(0.995) * s.yaw_gyro_bias_walk * 600 ** 0.5
    assert d.bias_bound == pytest.approx(bias, rel=1e-12)
    # the equilibrium omega_0 + b/k_i sits at the fraction of the limit from omega_0
    assert d.bias_bound / d.integral_gain == pytest.approx(0.5 * 15.0, rel=1e-12)
    assert d.hold_speed + d.excursion < 15.0
    assert d.max_reference_rate == pytest.approx(d.integral_gain * 15.0)
    # a slow outer loop: at least a decade below the heading loop's slowest eigenvalue
    assert d.separation >= MIN_SEPARATION
    assert d.heading_rate == pytest.approx(min(heading_loop_rates(robot, schedule)))
    # a longer horizon (larger bias walk) needs a larger gain
    longer = design_turntable_management(robot, schedule, **{**DESIGN, 'horizon': 1200.0})
    assert longer.integral_gain > d.integral_gain


def test_heading_loop_rates_are_the_outer_lqr_closed_loop_eigenvalues(robot, lat_params):
    import numpy as np

    from unicycle_control.lateral_design import inner_loop_dc_gain
    schedule = LateralController(robot, lat_params).schedule
    rates = heading_loop_rates(robot, schedule)
    t = robot.sample_period_s
    i = 5
    g = inner_loop_dc_gain(robot, float(schedule.design_speeds[i]))
    a = np.array([[1.0, 0.0], [t, 1.0]]) - np.array([[t * g], [0.0]]) @ \
        schedule.design_gains[i][None, :]
    z = np.linalg.eigvals(a)
    assert np.all(np.abs(z) < 1.0)                    # the heading loop is stable
    assert rates[i] == pytest.approx(min(-np.log(np.abs(z))) / t, rel=1e-9)


def test_the_design_refuses_a_gain_too_fast_for_the_heading_loop_or_a_hold_too_high(
        robot, lat_params):
    schedule = LateralController(robot, lat_params).schedule
    with pytest.raises(ValueError, match='slower than the heading loop'):
        design_turntable_management(robot, schedule, **{**DESIGN, 'speed_fraction': 0.25})
    with pytest.raises(ValueError, match='hold_speed'):
        design_turntable_management(robot, schedule, **{**DESIGN, 'hold_speed': 8.0})
    with pytest.raises(ValueError, match='bias_quantile'):
        design_turntable_management(robot, schedule, **{**DESIGN, 'bias_quantile': 1.0})


def test_the_law_turns_the_reference_with_the_excess_turntable_speed():
    law = TurntableManagement(0.05, 0.0, 0.01, hold_speed=4.0)
    offsets = [law.offset(10.0) for _ in range(100)]
    assert offsets[0] == 0.0                          # integrates after use
    assert law.integral == pytest.approx(100 * 0.05 * 0.01 * 6.0)
    assert all(b > a for a, b in zip(offsets, offsets[1:]))
    before = law.integral
    law.offset(4.0)                                   # at the hold speed: holds
    assert law.integral == before
    law.reset()
    assert law.integral == 0.0
    with pytest.raises(ValueError, match='integral_gain'):
        TurntableManagement(0.05, 0.0, math.nan)


def test_on_the_controller_refuses_a_non_finite_turntable_speed(robot, lat_params):
    on = LateralController(robot, dataclasses.replace(lat_params, turntable_management=True))
    assert on.turntable_management is not None
    assert LateralController(robot, lat_params).turntable_management is None
    on.step(meas(4.0), Setpoint(3.3, 0.0))
    out = on.step(meas(math.nan), Setpoint(3.3, 0.0))
    assert math.isfinite(out) and 'turntable_speed' in on.fault


def test_a_two_minute_run_with_a_large_gyro_bias_keeps_the_turntable_at_its_equilibrium(
        robot, lat_params):
    """120 s of ``long_run`` with an initial gyro bias of 0.02 rad/s (inside the design's
    bias bound): off, the turntable passes the 15 rad/s over-speed limit; on, it stays
    below, settling at the designed equilibrium omega_0 + b/k_i of the bias it saw."""
    import numpy as np

    files = default_params_files()
    from unicycle_scenario.locate import config_dir
    base = yaml.safe_load((config_dir() / 'scenarios' / 'long_run.yaml').read_text())
    out = {}
    for on in (False, True):
        doc = dict(base, duration=120.0)
        doc['parameters'] = {'plant': {'robot.sensors.yaw_gyro_bias_initial': 0.02},
                             'lateral_controller': {'lateral.turntable_management': on}}
        run = run_inprocess(files, parse_scenario(yaml.safe_dump(doc)))
        assert not run.fell
        out[on] = run
    speed = {on: np.array([t.turntable_speed for t in r.truth]) for on, r in out.items()}
    assert np.max(np.abs(speed[False])) > 15.0
    assert np.max(np.abs(speed[True])) < 15.0
    d = LateralController(robot, dataclasses.replace(
        lat_params, turntable_management=True)).turntable_management
    assert d is not None
    tail = slice(-int(20 * 18.2), None)
    # the bias the management cancels: the gyro's, as the truth gives it, over the last 20 s
    bias = float(np.mean([t.yaw_gyro_bias for t in out[True].truth[tail]]))
    predicted = d.hold_speed + bias / d.integral_gain
    assert float(np.mean(speed[True][tail])) == pytest.approx(predicted, abs=0.5)
