# Fig 3.17 (ch 3, "Fast Changes in Parameters"): the MRAC Coulomb estimate (update law
# eq 3.112) operated over the range of wheel speeds; a fit c-hat(Omega) = c/Omega gives the
# nominal model of eq 3.124 (thesis: c = 5.5 N m).  Here the plant's lumped law is
# 4.3/Omega + 0.35 N m (config/robot.yaml).  Each speed is held 8 s; the estimate is
# averaged over the last 4 s of each hold (unicycle_experiments.friction_figures, figure 3.17).
# Heading steps of +-5 deg at each speed keep the yaw loop moving (excitation).
name: fig3_17_wheel_speed_sweep
description: >
  Wheel speed 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 5.0, 5.5 rad/s, 8 s each (80 s),
  alternating heading 0 / 5 deg at every speed change.
duration: 80.0                 # s
seed: 1
initial:
  wheel_speed: 1.0             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints:
  - {t: 8.0, wheel_speed: 1.5, heading_deg: 5.0, ramp: 1.0}
  - {t: 16.0, wheel_speed: 2.0, heading_deg: 0.0, ramp: 1.0}
  - {t: 24.0, wheel_speed: 2.5, heading_deg: 5.0, ramp: 1.0}
  - {t: 32.0, wheel_speed: 3.0, heading_deg: 0.0, ramp: 1.0}
  - {t: 40.0, wheel_speed: 3.5, heading_deg: 5.0, ramp: 1.0}
  - {t: 48.0, wheel_speed: 4.0, heading_deg: 0.0, ramp: 1.0}
  - {t: 56.0, wheel_speed: 4.5, heading_deg: 5.0, ramp: 1.0}
  - {t: 64.0, wheel_speed: 5.0, heading_deg: 0.0, ramp: 1.0}
  - {t: 72.0, wheel_speed: 5.5, heading_deg: 5.0, ramp: 1.0}
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  max_abs_roll_deg: 6.0
  max_saturation_time: 1.0     # s per actuator
