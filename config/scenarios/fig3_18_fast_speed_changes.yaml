# Fig 3.18a/b (ch 3, "Fast Changes in Parameters"): fast operating-condition changes --
# wheel speed between 1 and 5.5 rad/s in 2 s ramps -- need the friction level to change
# from 5.5 to 1 N m (eq 3.124) faster than the original update law (eq 3.112) adapts: it
# degrades (fig 3.18a); the nominal model 5.5/Omega plus an adapted error (eq 3.120-3.123,
# fig 3.18b) keeps roll bounded.  Figures: unicycle_experiments.friction_figures.  Format:
# unicycle_teleop/scenario.py.
name: fig3_18_fast_speed_changes
description: >
  Start at 1.0 rad/s; ramps of 2 s to 5.5, 1.0, 5.5, 1.0, 5.5 rad/s every 6 s; hold to 40 s.
  Heading 0.
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 1.0             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints:
  - {t: 6.0, wheel_speed: 5.5, ramp: 2.0}
  - {t: 12.0, wheel_speed: 1.0, ramp: 2.0}
  - {t: 18.0, wheel_speed: 5.5, ramp: 2.0}
  - {t: 24.0, wheel_speed: 1.0, ramp: 2.0}
  - {t: 30.0, wheel_speed: 5.5, ramp: 2.0}
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  max_abs_roll_deg: 6.0
  max_saturation_time: 1.0     # s per actuator
