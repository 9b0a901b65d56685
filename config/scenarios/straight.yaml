# Straight line at constant speed: balance only, no setpoint change.
name: straight
description: Start at 3.3 rad/s with 1 deg of roll, heading 0, held for 30 s.
duration: 30.0                 # s
seed: 2
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  # the emulator has no floor disturbances: from an exactly upright start nothing would
  # ever move (roll stays 0, the tire stays stuck).  1 deg excites the lateral loop.
  roll_deg: 1.0
setpoints: []
criteria:
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.5   # rad/s
  # measured in-process (baseline eq 2.14): seed 2: 6.8 deg, seed 5: 6.5 deg; the stiction
  # zone and the gyro-bias drift of the heading estimate as in default.yaml
  max_heading_error_deg: 10.0
  max_saturation_time: 1.0     # s per actuator
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
