# Default scenario of `make run`: balance, hold speed, turn, change speed.
# Format: unicycle_teleop/scenario.py.  Bounds: from the in-process closed loop (baseline
# compensation eq 2.14, C = 1.25, tile, noise on), seeds 1-20; see the criteria comments.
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
  # Measured (baseline, seed 1 / median of seeds 1-20 / worst): max |roll| 2.3 / 2.3 / 2.5 deg,
  # RMS roll 0.44 / 0.42 / 0.88 deg, max heading error 7.3 / 7.4 / 20 deg, max wheel-speed
  # error 0.16 rad/s, max turntable speed 11.6 / 12.0 / 13.9 rad/s, no saturation.
  # Friction method `none`: max |roll| 4.2-7.3 deg, RMS roll 0.4-2.4 deg, heading error
  # 25-41 deg -- every seed fails.  A lateral loop that never turns: 20 deg heading error.
  no_fall: true
  settling_time: 6.0           # s after start and after each change
  max_abs_roll_deg: 5.0        # the required bound (baseline worst 2.5, `none` 4.2-7.3 deg)
  max_rms_roll_deg: 1.0        # baseline worst 0.88 deg, `none` median 2.2 deg
  max_wheel_speed_error: 0.25  # rad/s, once settled (measured 0.16: pitch loop + noise)
  # Heading (true, once settled) = control error + heading-estimate drift.  The robot has
  # no heading sensor: the estimate integrates the yaw gyro, whose bias starts at
  # 0.002 rad/s and random-walks (robot.sensors), i.e. 4.6 deg of drift by 40 s plus a
  # walk of ~4 deg (1 sigma; 14 deg on seed 6).  Control error: at 3.3 rad/s the lumped
  # friction 5.5/3.3 = 1.67 N m exceeds C = 1.25 (tuned for 4 rad/s), leaving a stiction
  # zone of (1.67 - 1.25)/(n_t |K_heading|) = 0.42/(25 * 0.156) = 0.11 rad = 6 deg.  Hence
  # 10 deg, not 5: the baseline passes it on 13 of seeds 1-20 (the others are the gyro-
  # drift tail or a hunting limit cycle through the 2.5 N m dead band).
  max_heading_error_deg: 10.0  # once settled
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
  max_saturation_time: 1.0     # s per actuator (measured 0)
