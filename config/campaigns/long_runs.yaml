# Ten-minute runs at constant speed, with and without the turntable spin-up management
# (unicycle_control.turntable_management): a 600 s copy of `straight` (linear plant, the
# default compensator) at each speed of the range, beside the 40 s run of the same speed
# (the reference for roll RMS).  Three runs per cell (each its own seed of the sensor noise and
# gyro-bias walk).  A pass: no fall, |turntable speed| below the 15 rad/s over-speed
# limit (plant.turntable_overspeed_limit), no over-speed time.  The judged table (roll RMS
# against the 40 s run's, heading cost): docs/results/long_runs.md.
#
# 5.7 rad/s is the wheel-speed A/D limit (ch 5): the tachometer saturates there, so a
# setpoint at the limit is one the speed loop cannot see exceeded.
name: long_runs
description: >
  600 s (and 40 s) at constant 0.5-5.7 rad/s, linear plant, spin-up management off and
  on; pass = no fall, |turntable speed| < 15 rad/s, no over-speed time.
base: long_run
seed: 24
runs: 72
failure: [fall, criteria]
metrics: [end_time, rms_roll_deg, max_abs_roll_deg, max_abs_turntable_speed,
          turntable_overspeed_time, heading_error_max_deg]
envelope: {x: speed, y: management, panels: duration}
factors:
  - {name: speed, target: initial.wheel_speed, grid: [0.5, 1.5, 3.3, 5.0, 5.5, 5.7]}
  - {name: duration, target: duration, grid: [40.0, 600.0]}
  - {name: management, target: parameters.lateral_controller.lateral.turntable_management,
     grid: [false, true]}
