# Recovery envelope of the initial roll error vs wheel speed (ch 5: "initial roll errors
# beyond 6-8 deg may not be recovered").  Grid: 5 speeds x 7 initial rolls, 3 seeds each;
# 12 s straight ahead from the initial roll; failure = fall.  Nonlinear three-body plant
# (plant.fidelity): on the linear plant the robot recovers every initial roll up to the
# 20 deg fall angle (measured: 14 deg at 1 and 3 rad/s), the linearization has no limit.
name: initial_roll
description: >
  Initial roll 2-14 deg at wheel speeds 1-5 rad/s, straight ahead, 12 s, nonlinear plant;
  failure = fall (thesis: beyond 6-8 deg may not be recovered).
base: straight
seed: 6
runs: 105
failure: [fall]
metrics: [max_abs_roll_deg, max_abs_turntable_speed, turntable_saturation_time]
factors:
  - {name: speed, target: initial.wheel_speed, grid: [1.0, 2.0, 3.0, 4.0, 5.0]}
  - {name: roll0_deg, target: initial.roll_deg, grid: [2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0]}
  - {name: duration, target: duration, value: 12.0}
  - {name: fidelity, target: parameters.plant.plant.fidelity, value: nonlinear}
