# Live operator session (make teleop): the timeline only holds the start; the operator
# drives with teleop_keyboard, a joystick (joy), cmd_vel or setpoint_in.
name: teleop
description: Start at 3 rad/s, heading 0, 1 deg of roll; the operator drives for up to 10 min.
duration: 600.0                # s; Ctrl-C or q in the keyboard driver ends it sooner
seed: 1
initial:
  wheel_speed: 3.0             # rad/s (= teleop.failsafe.cruise_speed)
  heading_deg: 0.0
  roll_deg: 1.0                # excites the lateral loop (see straight.yaml)
setpoints: []
criteria:                      # tracking errors are not judged: the operator moves the setpoint
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 15.0
  max_saturation_time: 5.0     # s per actuator
