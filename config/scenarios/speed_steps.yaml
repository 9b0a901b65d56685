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
  roll_deg: 1.0                # excites the lateral loop (the emulator has no floor bumps)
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
  # Heading is not judged here.  With the baseline compensation (eq 2.14, C = 1.25 N m tuned
  # for 4 rad/s) the robot cannot hold heading at 1.5 rad/s, where the yaw friction is
  # ~3.2 N m: measured 40-61 deg of heading error (seeds 2, 3, 5).  That is the thesis's
  # case for adaptive friction compensation (ch 3).  This scenario checks
  # balance and the wheel-speed servo across the gain schedule.
  max_saturation_time: 1.0     # s per actuator
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
