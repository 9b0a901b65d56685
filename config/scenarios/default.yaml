# Default scenario of `make run` (issue 2): balance, hold speed, turn, change speed.
# Format: unicycle_teleop/scenario.py.  The bounds are first guesses, to be tuned against
# the real closed loop.
name: default
description: >
  Upright start at 3.3 rad/s, heading 0; hold 10 s; heading step +20 deg; hold;
  wheel-speed step to 4.5 rad/s at 25 s; hold to 40 s.
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
  roll_deg: 0.0
  pitch_deg: 0.0
setpoints:
  - t: 10.0
    heading_deg: 20.0
    label: heading step +20 deg
  - t: 25.0
    wheel_speed: 4.5           # rad/s
    label: speed step to 4.5 rad/s
criteria:
  no_fall: true
  settling_time: 6.0           # s after start and after each change
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.5   # rad/s, once settled
  max_heading_error_deg: 5.0   # once settled
  max_saturation_time: 1.0     # s per actuator
