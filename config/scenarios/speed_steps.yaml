# Gain-schedule exercise: wheel-speed steps and a ramp across the controllable range
# (0.5-5.7 rad/s, ch 2 / ch 5) at constant heading.
name: speed_steps
description: >
  Start at 3.3 rad/s; step down to 1.5 rad/s at 10 s, ramp up to 5.0 rad/s over
  20-30 s, step to 3.3 rad/s at 40 s; hold to 50 s. Heading 0 throughout.
duration: 50.0                 # s
seed: 3
initial:
  wheel_speed: 3.3             # rad/s
  heading_deg: 0.0
setpoints:
  - t: 10.0
    wheel_speed: 1.5
    label: step down to 1.5 rad/s
  - t: 20.0
    wheel_speed: 5.0
    ramp: 10.0                 # s, linear 1.5 -> 5.0 rad/s over 20-30 s
    label: ramp to 5.0 rad/s
  - t: 40.0
    wheel_speed: 3.3
    label: step to 3.3 rad/s
criteria:
  no_fall: true
  settling_time: 6.0           # s after start and after each change
  max_abs_roll_deg: 5.0
  max_wheel_speed_error: 0.5   # rad/s, once settled
  max_heading_error_deg: 5.0
  max_saturation_time: 1.0     # s per actuator
