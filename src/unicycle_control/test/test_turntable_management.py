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
