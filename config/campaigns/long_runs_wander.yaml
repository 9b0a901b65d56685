# Ten-minute parking-lot wander (table 5.1's runs made long), with and without the
# turntable spin-up management: base long_run_wander (nonlinear plant, setpoint wandering
# 1.75-3.75 rad/s), 600 s beside 40 s (the reference for roll RMS), two runs per cell
# (own seeds).  Judged as long_runs; the table: docs/results/long_runs.md.
name: long_runs_wander
description: >
  600 s (and 40 s) parking-lot wander, nonlinear plant, spin-up management off and on;
  pass = no fall, |turntable speed| < 15 rad/s, no over-speed time.
base: long_run_wander
seed: 25
runs: 8
failure: [fall, criteria]
metrics: [end_time, rms_roll_deg, max_abs_roll_deg, max_abs_turntable_speed,
          turntable_overspeed_time, heading_error_max_deg, wheel_speed_min, wheel_speed_max]
envelope: {x: duration, y: management}
factors:
  - {name: duration, target: duration, grid: [40.0, 600.0]}
  - {name: management, target: parameters.lateral_controller.lateral.turntable_management,
     grid: [false, true]}
