# Station keeping (the commander's hold mode, config/scenarios/station_keeping.yaml) from
# an initial roll error and through a sideways push.  Grid: 4 initial rolls x 3 pushes
# (0.15 s at 0.9 m, 20 s into the hold, left or right at random), 3 runs each (seeds of
# the sensor noise and gyro bias walk, and the push's side).  Judged by the scenario's
# own criteria: no fall, the true contact point within R = 14.5 m of its start for the
# 120 s, max |roll| 5 deg, the turntable never over its 15 rad/s over-speed limit (a miss
# of any is a ``criteria`` failure).
name: station_keeping
description: >
  Hold at the start for 120 s (figure-eight at 2.5 rad/s) from an initial roll of 0-3 deg
  and through a 40-120 N sideways push at 20 s, nonlinear plant, 3 runs per cell; pass =
  within 14.5 m of the start, no fall, turntable under 15 rad/s.
base: station_keeping
seed: 24
runs: 36
failure: [fall, criteria]
metrics: [max_abs_roll_deg, distance, max_abs_turntable_speed, turntable_overspeed_time]
envelope: {x: roll0_deg, y: force}
factors:
  - {name: roll0_deg, target: initial.roll_deg, grid: [0.0, 1.0, 2.0, 3.0]}
  - {name: force, target: push.force, grid: [40.0, 80.0, 120.0]}
  - {name: direction_deg, target: push.direction_deg, choice: [0.0, 180.0]}
  - {name: t_push, target: push.t, value: 20.0}
