# The largest sideways push recovered, vs wheel speed and the push's height (beyond the
# thesis, which reports none).  A 0.15 s lateral push 5 s into a 14 s straight run, to the
# left or the right at random; grid: 3 speeds x 8 forces x 2 heights, 10 runs each (seeds
# of the sensor noise and gyro bias walk, and the push's side).  Nonlinear three-body plant
# (large roll angles; see initial_roll.yaml).
#
# A pass: recovered from the push -- |roll| back within 3 deg for good no later than 4 s
# after it.  3 deg is above the stiction limit cycle of the straight run (max |roll| over
# the 3 s before the push: 0.4-2.0 deg at 1.5-4.5 rad/s on this plant, measured), so a
# band that the unpushed robot already leaves does not count as a miss; 4 s after the push
# leaves 5 s of the run to show that it stays.  A fall is the failure; a run that neither
# falls nor is back in time is a criteria miss (a marginal recovery).
name: push_envelope
description: >
  Sideways push (0.15 s, 50-400 N, at 0.6 or 0.9 m, left or right) at 1.5, 3.0 and
  4.5 rad/s, nonlinear plant, 10 runs per cell; pass = recovered within 4 s, failure = fall.
base: straight
seed: 5
runs: 480
failure: [fall]
metrics: [peak_roll_deg, recovery_time, max_abs_turntable_speed, turntable_saturation_time]
criteria: {after: push, recovered_roll_deg: 3.0, recovered_within_s: 4.0}
envelope: {x: speed, y: force, panels: height}
factors:
  - {name: speed, target: initial.wheel_speed, grid: [1.5, 3.0, 4.5]}
  - {name: force, target: push.force, grid: [50.0, 100.0, 150.0, 200.0, 250.0, 300.0, 350.0, 400.0]}
  - {name: height, target: push.height, grid: [0.6, 0.9]}
  - {name: direction_deg, target: push.direction_deg, choice: [0.0, 180.0]}
  - {name: t_push, target: push.t, value: 5.0}
  - {name: duration, target: duration, value: 14.0}
  - {name: fidelity, target: parameters.plant.plant.fidelity, value: nonlinear}
