# Chapter 4 on the robot: fast speed changes across the range with the feedback-LTI'd law
# (fig 4.13 does 0.5 -> 10 rad/s in simulation; the robot's range is 0.5-5.7 rad/s, ch 5).
name: speed_changes
description: >
  feedback_lti lateral law (eq 4.99-4.102, the Omega-dot term on). Start at 2.0 rad/s;
  ramp to 5.0 rad/s in 1 s at 5 s; down to 1.5 rad/s in 2 s at 13 s; up to 3.5 rad/s
  in 0.5 s at 21 s; hold to 30 s. Heading 0 throughout.
duration: 30.0                 # s
seed: 5
initial:
  wheel_speed: 2.0             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0                # excites the lateral loop (the emulator has no floor bumps)
setpoints:
  - t: 5.0
    wheel_speed: 5.0
    ramp: 1.0
    label: ramp to 5.0 rad/s in 1 s
  - t: 13.0
    wheel_speed: 1.5
    ramp: 2.0
    label: ramp to 1.5 rad/s in 2 s
  - t: 21.0
    wheel_speed: 3.5
    ramp: 0.5
    label: ramp to 3.5 rad/s in 0.5 s
parameters:
  lateral_controller:
    lateral.law: feedback_lti  # any of unicycle_control.params.LATERAL_LAWS
criteria:
  no_fall: true
  settling_time: 6.0           # s after start and after each change
  max_abs_roll_deg: 6.0
  max_wheel_speed_error: 0.6   # rad/s, once settled
  # Heading is not judged: as in speed_steps, the fixed eq 2.14 compensation cannot hold
  # heading at 1.5 rad/s (ch 3's adaptive compensators can).
  max_saturation_time: 1.0     # s per actuator
  max_abs_turntable_speed: 15.0  # rad/s = plant.turntable_overspeed_limit
