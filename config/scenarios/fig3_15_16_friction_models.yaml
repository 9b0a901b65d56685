# Fig 3.15a/b and 3.16 (ch 3, "Is Friction Compensation Enough?", "Use of Dither Signal"):
# MRAC with error reset and bounding, friction structure Coulomb c-hat sgn(psi-dot)
# (eq 3.107, fig 3.15a) or Papadopoulos K1 dpsi + K2 psi-dot (eq 3.108, fig 3.15b): the
# estimates converge to physically reasonable values (compared with the plant's true
# friction at 4 rad/s); with the adaptive dither / switching law (eq 3.114, a = 0, beta = 1,
# fig 3.16) roll is stiffer: lower roll RMS and a faster recovery from the same push.
# Figures: unicycle_experiments.friction_figures.  Format: unicycle_teleop/scenario.py.
name: fig3_15_16_friction_models
description: >
  Straight ahead at 4.0 rad/s (the baseline's tuning speed, eq 2.14) with 1 deg of initial
  roll; at 20 s a 60 N sideways push at 0.9 m for 0.15 s (as push.yaml); hold to 40 s.
duration: 40.0                 # s
seed: 1
initial:
  wheel_speed: 4.0             # rad/s
  heading_deg: 0.0
  roll_deg: 1.0
setpoints: []
disturbances:
  - {t: 20.0, kind: push, lateral_force: 60.0, height: 0.9, duration: 0.15,
     label: sideways push}
parameters:
  friction_compensator:
    # Papadopoulos scrubbing gain 4 x config/friction.yaml's 0.5 (only the papadopoulos
    # structure reads it): at 0.5 K2-hat still ramps after 40 s (1.5 -> 3.7 N m over
    # 120 s; trend 47 % of its mean over 10-40 s); at 2.0 it settles at ~2.6 N m (trend
    # 2 %); at 20-50 it keeps wandering.  The thesis prints no gains.
    friction.mrac.gain_k2: 2.0
criteria:
  # No turntable-speed bound: spin-up under sustained yaw torque is chapter 5's concern
  # (table 5.1); the chapter-3 figures judge balance.
  no_fall: true
  settling_time: 6.0           # s after start
  max_abs_roll_deg: 5.0
  max_rms_roll_deg: 1.5
  max_saturation_time: 1.0     # s per actuator
