# The largest sideways push recovered, vs wheel speed and the push's height (beyond the
# thesis, which reports none).  A 0.15 s lateral push 5 s into a 14 s straight run, to the
# left or the right at random; grid: 3 speeds x 8 forces x 2 heights, 2 runs each.
# Nonlinear three-body plant (large roll angles; see initial_roll.yaml).
name: push_envelope
description: >
  Sideways push (0.15 s, 50-400 N, at 0.6 or 0.9 m, left or right) at 1.5, 3.0 and
  4.5 rad/s, nonlinear plant; failure = fall.
base: straight
seed: 5
runs: 96
failure: [fall]
metrics: [max_abs_roll_deg, max_abs_turntable_speed, turntable_saturation_time]
factors:
  - {name: speed, target: initial.wheel_speed, grid: [1.5, 3.0, 4.5]}
  - {name: force, target: push.force, grid: [50.0, 100.0, 150.0, 200.0, 250.0, 300.0, 350.0, 400.0]}
  - {name: height, target: push.height, grid: [0.6, 0.9]}
  - {name: direction_deg, target: push.direction_deg, choice: [0.0, 180.0]}
  - {name: t_push, target: push.t, value: 5.0}
  - {name: duration, target: duration, value: 14.0}
  - {name: fidelity, target: parameters.plant.plant.fidelity, value: nonlinear}
