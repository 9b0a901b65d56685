# Recovery envelope of the initial roll error vs wheel speed (ch 5: "initial roll errors
# beyond 6-8 deg may not be recovered").  Grid: 5 speeds x 7 initial rolls, 6 seeds each;
# 12 s straight ahead from the initial roll; failure = fall.  A pass: recovered from the
# initial roll -- |roll| back within 3 deg for good within 4 s of the start (the band and
# the time as push_envelope.yaml: above the straight run's limit cycle, which reaches
# 2 deg at 5 rad/s).  Nonlinear three-body plant
# (plant.fidelity): on the linear plant the robot recovers every initial roll up to the
# 20 deg fall angle (measured: 14 deg at 1 and 3 rad/s), the linearization has no limit.
name: initial_roll
description: >
  Initial roll 2-14 deg at wheel speeds 1-5 rad/s, straight ahead, 12 s, nonlinear plant,
  6 runs per cell; pass = recovered within 4 s, failure = fall.
base: straight
seed: 6
runs: 210
failure: [fall]
metrics: [peak_roll_deg, recovery_time, max_abs_turntable_speed, turntable_saturation_time]
criteria: {after: start, recovered_roll_deg: 3.0, recovered_within_s: 4.0}
envelope: {x: speed, y: roll0_deg}
thesis:
  source: ch 5, robot performance capabilities
  says: if the roll errors are initially greater than 6 to 8 deg, even with very small roll
    rates (< 0.1 rad/s), the system may not recover; more so at low speed
  band: {factor: roll0_deg, range: [6.0, 8.0]}
factors:
  - {name: speed, target: initial.wheel_speed, grid: [1.0, 2.0, 3.0, 4.0, 5.0]}
  - {name: roll0_deg, target: initial.roll_deg, grid: [2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0]}
  - {name: duration, target: duration, value: 12.0}
  - {name: fidelity, target: parameters.plant.plant.fidelity, value: nonlinear}
