# Fig 4.13 on the robot: a first-order speed change with the feedback-LTI'd law.  The thesis
# goes 0.5 -> 10 rad/s in simulation (tau 2, 0.33, 0.033 s); the robot's range ends at
# 5.7 rad/s (A/D) and 0.5 rad/s is inside the yaw-friction cap, so 1.5 -> 5.0 rad/s here
# (from 1.0 rad/s the start-up transient alone reached 18 deg of roll on one seed).
name: fig4_13_first_order
description: >
  feedback_lti lateral law. 1.5 rad/s, then at 8 s a first-order change to 5.0 rad/s with
  tau = 0.33 s (fig 4.13's middle case); hold to 30 s. Heading 0 throughout.
duration: 30.0                 # s
seed: 4
initial:
  wheel_speed: 1.5             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
speed_profile: {kind: first_order, t: 8.0, target: 5.0, tau: 0.33}
parameters:
  lateral_controller:
    lateral.law: feedback_lti
criteria:
  no_fall: true
  settling_time: 6.0
  max_abs_roll_deg: 9.0        # measured 5.5-7.1 deg (seeds 1-4) just after the change: to
                               # accelerate the wheel first backs up (pitch, non-minimum phase)
  max_wheel_speed_error: 0.6   # rad/s, once settled
  # heading not judged: at 1.5 rad/s eq 2.14's fixed compensation cannot hold it (ch 3)
  max_saturation_time: 1.0
  max_abs_turntable_speed: 15.0
