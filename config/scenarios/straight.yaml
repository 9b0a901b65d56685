# Straight line at constant speed: balance only, no setpoint change.
name: straight
description: Upright start at 3.3 rad/s, heading 0, held for 30 s.
duration: 30.0                 # s
seed: 2
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
setpoints: []
criteria:
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.5   # rad/s
  max_heading_error_deg: 5.0
  max_saturation_time: 1.0     # s per actuator
